#!/usr/bin/env python3
"""twolink against OMPL on the peers suite (issue 9).

For every scene in ``scenes/peers/`` and every query with a joint goal, in one process:

* **twolink**: the scene's C-space (``Scene.cspace()``), ``Roadmap.build`` (1000 nodes, K = 15,
  seed 1), then ``Roadmap.query`` (A*, joint-space cost, shortcut), timed as build and query,
  also with ``fallback="grid"`` (the grid planner answers where the roadmap finds nothing);
  and ``plan_grid`` (A* on the 8-connected grid, shortcut), twolink's resolution-complete planner.
* **OMPL** (the PyPI wheel's Python bindings): PRM (a roadmap of 1000 milestones, K = 15, grown
  by ``growRoadmap`` once per scene and reused by its queries, as twolink's is; each ``solve``
  may grow and expand it further, as OMPL's PRM does), PRM* and RRTConnect (a fresh planner per
  query), each followed by ``SimpleSetup.simplifySolution()``, on ``RealVectorStateSpace(2)``
  bounded by the joint limits (no wrap-around), with a Python state validity checker on the same
  geometry in three variants:

  - ``grid``: a lookup of the nearest cell in twolink's C-space grid (``CSpace.free_mask()``),
    motions checked every 0.5° (Euclidean, in joint space);
  - ``exact``: ``CSpace.is_free_exact`` (the link bodies against the obstacles, parry, no
    grid), motions checked every 0.5°;
  - ``exact-coarse``: the same checker with OMPL's default motion resolution (1 % of the
    space's maximum extent, 4.95° here), what a user who sets nothing gets.

Every returned path of both tools is then checked densely, at 0.1° steps along each segment,
against the exact geometry (``CSpace.is_free_exact``), and its joint-space length compared with
the grid optimum: ``plan_grid(cs, start, goal, cost="joint", shortcut=False)``, the shortest
8-connected path on the grid.

The raw results go to ``OUT/results.json`` and ``OUT/results.csv``, the tables of
docs/benchmarks.md to ``OUT/summary.md``. Run through ``benches/peers/run.sh`` (``make peers``).
"""

from __future__ import annotations

import argparse
import csv
import datetime
import hashlib
import importlib.metadata
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import twolink
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

ROOT = Path(__file__).resolve().parents[2]
DENSE_STEP_RAD = math.radians(0.1)
MOTION_STEP_RAD = math.radians(0.5)
ENDPOINT_TOL_RAD = 1e-6
PLANNERS = ("PRM", "PRMstar", "RRTConnect")
# (name, checker, motion step in rad; None = OMPL's default fraction of the maximum extent)
VARIANTS = (("grid", "grid", MOTION_STEP_RAD), ("exact", "exact", MOTION_STEP_RAD), ("exact-coarse", "exact", None))


# --- paths -------------------------------------------------------------------------------------


def joint_length(w: np.ndarray) -> float:
    """Joint-space length of a polyline (m, 2), radians (unit weights, as twolink's cost)."""
    return float(np.sum(np.hypot(*np.diff(w, axis=0).T))) if len(w) > 1 else 0.0


def dense_points(w: np.ndarray, step: float = DENSE_STEP_RAD) -> np.ndarray:
    """Every waypoint and points at most `step` apart (joint-space distance) along each segment."""
    pts = [w[:1]]
    for a, b in zip(w[:-1], w[1:]):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / step))
        t = np.arange(1, n + 1)[:, None] / n
        pts.append(a + t * (b - a))
    return np.concatenate(pts)


def dense_check(cs, w: np.ndarray, limits: np.ndarray) -> dict:
    """The exact check of a path at 0.1° steps: free?, points checked, the first hit explained."""
    pts = dense_points(w)
    inside = np.all((pts >= limits[:, 0] - 1e-12) & (pts <= limits[:, 1] + 1e-12), axis=1)
    free = np.asarray(cs.is_free_exact(pts), dtype=bool) & inside
    out = {"free": bool(free.all()), "points": len(pts), "colliding_points": int((~free).sum())}
    if not out["free"]:
        # the longest run of colliding points, as an angle along the path (≤ 0.1° a step)
        runs = np.diff(np.flatnonzero(np.diff(np.concatenate([[0], (~free).astype(np.int8), [0]]))))[::2]
        out["longest_colliding_run_deg"] = float(runs.max()) * math.degrees(DENSE_STEP_RAD)
        k = int(np.argmin(free))
        q = pts[k]
        out["first_hit_rad"] = [float(q[0]), float(q[1])]
        out["first_hit"] = "beyond the joint limits" if not inside[k] else "; ".join(cs.explain(q))
    return out


def digest(w: np.ndarray | None) -> str | None:
    """A short hash of the waypoints (for reproducibility checks)."""
    if w is None:
        return None
    return hashlib.sha1(np.round(np.asarray(w, dtype=np.float64), 12).tobytes()).hexdigest()[:12]


# --- checkers ----------------------------------------------------------------------------------


def grid_checker(cs, counter: list[int]):
    """OMPL validity callback: the nearest cell of twolink's grid (twolink's own rounding)."""
    mask = np.asarray(cs.free_mask(), dtype=bool)
    n1, n2 = mask.shape
    flat = mask.ravel().tolist()
    lim = np.asarray(cs.limits_rad, dtype=float)
    lo1, hi1, lo2, hi2 = float(lim[0, 0]), float(lim[0, 1]), float(lim[1, 0]), float(lim[1, 1])
    inv = 1.0 / cs.resolution_rad

    def valid(s) -> bool:
        counter[0] += 1
        q1, q2 = s[0], s[1]
        if not (lo1 <= q1 <= hi1 and lo2 <= q2 <= hi2):
            return False
        i = min(int((q1 - lo1) * inv + 0.5), n1 - 1)
        j = min(int((q2 - lo2) * inv + 0.5), n2 - 1)
        return flat[i * n2 + j]

    return valid


def exact_checker(cs, counter: list[int]):
    """OMPL validity callback: twolink's exact link-body check (one binding call per state)."""
    is_free_exact = cs.is_free_exact

    def valid(s) -> bool:
        counter[0] += 1
        return bool(is_free_exact((s[0], s[1])))

    return valid


def make_checker(kind: str, cs, counter: list[int]):
    return grid_checker(cs, counter) if kind == "grid" else exact_checker(cs, counter)


# --- OMPL --------------------------------------------------------------------------------------


class OmplSpace:
    """RealVectorStateSpace(2) over the joint limits with one validity checker."""

    def __init__(self, limits: np.ndarray, valid, motion_step_rad: float | None):
        self.space = ob.RealVectorStateSpace(2)
        b = ob.RealVectorBounds(2)
        for d in range(2):
            b.setLow(d, float(limits[d, 0]))
            b.setHigh(d, float(limits[d, 1]))
        self.space.setBounds(b)
        self.ss = og.SimpleSetup(self.space)
        self.ss.setStateValidityChecker(valid)
        self.si = self.ss.getSpaceInformation()
        if motion_step_rad is not None:
            self.si.setStateValidityCheckingResolution(motion_step_rad / self.space.getMaximumExtent())
        self.motion_step_rad = (
            motion_step_rad if motion_step_rad is not None else 0.01 * self.space.getMaximumExtent()
        )

    def state(self, q):
        s = self.space.allocState()
        s[0], s[1] = float(q[0]), float(q[1])
        return s

    def set_query(self, start, goal):
        pdef = self.ss.getProblemDefinition()
        pdef.clearSolutionPaths()
        self.ss.setStartAndGoalStates(self.state(start), self.state(goal))

    def solution(self) -> np.ndarray:
        p = self.ss.getSolutionPath()
        return np.array([[s[0], s[1]] for s in p.getStates()], dtype=float)


def make_planner(name: str, si, neighbors: int):
    if name == "PRM":
        p = og.PRM(si)
        p.setMaxNearestNeighbors(neighbors)
    elif name == "PRMstar":
        p = og.PRMstar(si)
    else:
        p = og.RRTConnect(si)
    return p


def ompl_solve(osp: OmplSpace, planner, start, goal, time_limit_s: float, counter: list[int]) -> dict:
    """One query: solve within the time limit, then simplifySolution(); times in ms."""
    osp.set_query(start, goal)
    calls0 = counter[0]
    t0 = time.perf_counter()
    status = osp.ss.solve(time_limit_s)
    t1 = time.perf_counter()
    exact = bool(osp.ss.haveExactSolutionPath())
    rec = {"status": status.asString(), "found": exact}
    raw = None
    if exact:
        raw = osp.solution()
        osp.ss.simplifySolution()
    t2 = time.perf_counter()
    rec["solve_ms"] = (t1 - t0) * 1e3
    rec["simplify_ms"] = (t2 - t1) * 1e3
    rec["query_ms"] = (t2 - t0) * 1e3
    rec["checker_calls"] = counter[0] - calls0
    if exact:
        rec["raw_waypoints"] = len(raw)
        rec["raw_length_rad"] = joint_length(raw)
        rec["raw_path"] = raw
        rec["path"] = osp.solution()
    return rec


# --- twolink -----------------------------------------------------------------------------------


def twolink_query(rm, cs, start, goal, fallback: str = "none") -> dict:
    t0 = time.perf_counter()
    try:
        p = rm.query(start, goal, method="astar", cost="joint", shortcut=True, fallback=fallback)
        rec = {"found": True, "path": np.asarray(p.waypoints, dtype=float)}
    except twolink.TwolinkError as e:  # NoPathError, CollisionError: a reason, not a crash
        rec = {"found": False, "reason": f"{type(e).__name__}: {e}"}
    rec["query_ms"] = (time.perf_counter() - t0) * 1e3
    return rec


def grid_query(cs, start, goal, shortcut: bool) -> dict:
    t0 = time.perf_counter()
    try:
        p = twolink.plan_grid(cs, start, goal, cost="joint", shortcut=shortcut)
        rec = {"found": True, "path": np.asarray(p.waypoints, dtype=float)}
    except twolink.TwolinkError as e:
        rec = {"found": False, "reason": f"{type(e).__name__}: {e}"}
    rec["query_ms"] = (time.perf_counter() - t0) * 1e3
    return rec


# --- the overhead of a Python callback ---------------------------------------------------------


def callback_costs(cs, limits: np.ndarray) -> dict:
    """The best of three measurements of each cost (the machine may be shared)."""
    runs = [callback_costs_once(cs, limits) for _ in range(3)]
    return {k: min(r[k] for r in runs) for k in runs[0]}


def callback_costs_once(cs, limits: np.ndarray, reps: int = 200_000) -> dict:
    """ns per validity call as OMPL makes it, split into the C++ → Python crossing and the
    checker's Python body, and what the same check costs natively (no Python)."""
    rng = np.random.default_rng(0)
    qs = rng.uniform(limits[:, 0], limits[:, 1], size=(reps, 2))
    # the crossing: OMPL calling a trivial Python callback along one long motion
    osp = OmplSpace(limits, lambda s: True, None)
    osp.si.setStateValidityCheckingResolution(1e-7)
    osp.si.setup()
    a, b = osp.state(limits[:, 0]), osp.state(limits[:, 1])
    n = osp.space.validSegmentCount(a, b)
    t0 = time.perf_counter()
    osp.si.checkMotion(a, b)
    crossing_ns = (time.perf_counter() - t0) / n * 1e9
    out = {"crossing_ns": crossing_ns}
    st = osp.space.allocState()
    sub = qs[:20_000].tolist()
    t0 = time.perf_counter()
    for q1, q2 in sub:
        st[0] = q1
        st[1] = q2
    base = time.perf_counter() - t0
    dummy = [0]
    for kind in ("grid", "exact"):
        f = make_checker(kind, cs, dummy)
        t0 = time.perf_counter()
        for q1, q2 in sub:
            st[0] = q1
            st[1] = q2
            f(st)
        body_ns = (time.perf_counter() - t0 - base) / len(sub) * 1e9
        out[f"{kind}_body_ns"] = body_ns
    # native: the grid as a numpy gather (an upper bound for a C++ array lookup), the exact check
    # as one batched binding call (Rust, no per-state Python)
    mask = np.asarray(cs.free_mask(), dtype=bool)
    inv = 1.0 / cs.resolution_rad
    t0 = time.perf_counter()
    idx = np.minimum(((qs - limits[:, 0]) * inv + 0.5).astype(np.int64), np.array(mask.shape) - 1)
    _ = mask[idx[:, 0], idx[:, 1]]
    out["grid_native_ns"] = (time.perf_counter() - t0) / reps * 1e9
    t0 = time.perf_counter()
    cs.is_free_exact(qs)
    out["exact_native_ns"] = (time.perf_counter() - t0) / reps * 1e9
    return out


# --- the run -----------------------------------------------------------------------------------


def strip(rec: dict) -> dict:
    """A record for JSON: the path as a list, its digest kept."""
    r = dict(rec)
    p = r.pop("path", None)
    if p is not None:
        r["waypoints_rad"] = np.asarray(p).tolist()
    r["digest"] = digest(p)
    return r


def judge(rec: dict, cs, limits, start, goal, grid_opt: float | None) -> None:
    """Adds the dense exact check, endpoint check and length ratio to a found record."""
    if not rec.get("found"):
        return
    w = rec["path"]
    rec["waypoints"] = len(w)
    rec["length_rad"] = joint_length(w)
    rec["endpoints_ok"] = bool(
        np.allclose(w[0], start, atol=ENDPOINT_TOL_RAD) and np.allclose(w[-1], goal, atol=ENDPOINT_TOL_RAD)
    )
    rec["dense"] = dense_check(cs, w, limits)
    rec["colliding"] = not rec["dense"]["free"]
    raw = rec.pop("raw_path", None)
    if raw is not None:  # OMPL's path before simplifySolution()
        rec["raw_colliding"] = not dense_check(cs, raw, limits)["free"]
    rec["length_ratio"] = rec["length_rad"] / grid_opt if grid_opt else None


def run_scene(path: Path, args, costs_out: dict) -> dict:
    scene = twolink.Scene.from_toml(str(path))
    t0 = time.perf_counter()
    cs = scene.cspace()
    t1 = time.perf_counter()
    rm = twolink.Roadmap.build(cs, nodes=args.nodes, neighbors=args.neighbors, seed=args.seed)
    t2 = time.perf_counter()
    limits = np.asarray(cs.limits_rad, dtype=float)
    stats = rm.stats
    res = {
        "scene": path.stem,
        "file": str(path.relative_to(ROOT)),
        "name": scene.name,
        "cspace_shape": list(cs.shape),
        "resolution_deg": math.degrees(cs.resolution_rad),
        "free_fraction": cs.free_fraction,
        "margin_m": cs.margin_m,
        "twolink_build": {
            "cspace_ms": (t1 - t0) * 1e3,
            "roadmap_ms": (t2 - t1) * 1e3,
            "nodes": int(stats["nodes"]) if "nodes" in stats else None,
            "edges": int(stats["edges"]) if "edges" in stats else None,
        },
        "queries": [],
        "ompl_build": {},
    }
    if path.stem == args.calibrate_on:
        costs_out.update(callback_costs(cs, limits))
    queries = [q for q in scene.queries if q["goal_rad"] is not None]
    res["skipped_queries"] = len(scene.queries) - len(queries)

    # twolink and the grid first (deterministic), then OMPL
    for k, q in enumerate(queries):
        start, goal = np.asarray(q["start_rad"], float), np.asarray(q["goal_rad"], float)
        opt = grid_query(cs, start, goal, shortcut=False)
        grid_opt = joint_length(opt["path"]) if opt["found"] else None
        qrec = {
            "index": k,
            "name": q["name"],
            "start_rad": start.tolist(),
            "goal_rad": goal.tolist(),
            "grid_optimum_rad": grid_opt,
            "grid_optimum_ms": opt["query_ms"],
            "grid_optimum_reason": opt.get("reason"),
            "exact_start_free": bool(cs.is_free_exact(start)),
            "exact_goal_free": bool(cs.is_free_exact(goal)),
            "grid_start_free": bool(cs.is_free(start)),
            "grid_goal_free": bool(cs.is_free(goal)),
            "runs": {},
        }
        tl = twolink_query(rm, cs, start, goal)
        judge(tl, cs, limits, start, goal, grid_opt)
        qrec["runs"]["twolink"] = tl
        fb = twolink_query(rm, cs, start, goal, fallback="grid")
        judge(fb, cs, limits, start, goal, grid_opt)
        qrec["runs"]["twolink-fallback"] = fb
        gr = grid_query(cs, start, goal, shortcut=True)
        judge(gr, cs, limits, start, goal, grid_opt)
        qrec["runs"]["twolink-grid"] = gr
        res["queries"].append(qrec)

    for vname, kind, step in VARIANTS:
        counter = [0]
        valid = make_checker(kind, cs, counter)
        # PRM: one roadmap of `nodes` milestones per scene, reused by every query
        osp = OmplSpace(limits, valid, step)
        prm = make_planner("PRM", osp.si, args.neighbors)
        osp.ss.setPlanner(prm)
        if not queries:
            continue
        # PRM's setup wants a problem; the first query's (replaced before each solve)
        osp.set_query(queries[0]["start_rad"], queries[0]["goal_rad"])
        osp.ss.setup()
        c0 = counter[0]
        # the roadmap as twolink's is built: uniform samples, each joined to its K nearest by
        # checked straight motions (PRM's growRoadmap; solve() later also grows and expands it);
        # re-seeded so that the build is the same in every run
        ou.RNG.setSeed(args.seed)
        t0 = time.perf_counter()
        prm.growRoadmapPtc(ob.PlannerTerminationCondition(lambda: prm.milestoneCount() >= args.nodes))
        build_ms = (time.perf_counter() - t0) * 1e3
        res["ompl_build"][f"PRM/{vname}"] = {
            "build_ms": build_ms,
            "milestones": prm.milestoneCount(),
            "edges": prm.edgeCount(),
            "checker_calls": counter[0] - c0,
            "motion_step_deg": math.degrees(osp.motion_step_rad),
        }
        for k, q in enumerate(queries):
            start, goal = np.asarray(q["start_rad"], float), np.asarray(q["goal_rad"], float)
            qrec = res["queries"][k]
            grid_opt = qrec["grid_optimum_rad"]
            prm.clearQuery()
            r = ompl_solve(osp, prm, start, goal, args.time_limit, counter)
            r["milestones_after"] = prm.milestoneCount()
            judge(r, cs, limits, start, goal, grid_opt)
            qrec["runs"][f"PRM/{vname}"] = r
            for pname in ("PRMstar", "RRTConnect"):
                # a fresh planner from a re-seeded generator: its samples do not depend on what
                # ran before (RNG.setSeed re-seeds the generator that seeds new RNG instances)
                ou.RNG.setSeed(args.seed)
                o2 = OmplSpace(limits, valid, step)
                pl = make_planner(pname, o2.si, args.neighbors)
                o2.ss.setPlanner(pl)
                r = ompl_solve(o2, pl, start, goal, args.time_limit, counter)
                if pname == "PRMstar":
                    r["milestones_after"] = pl.milestoneCount()
                judge(r, cs, limits, start, goal, grid_opt)
                r["motion_step_deg"] = math.degrees(o2.motion_step_rad)
                qrec["runs"][f"{pname}/{vname}"] = r
            print(
                f"  {path.stem} q{k} {vname}: "
                + ", ".join(
                    f"{p}={'ok' if qrec['runs'][f'{p}/{vname}']['found'] else '--'}"
                    f"{'!' if qrec['runs'][f'{p}/{vname}'].get('colliding') else ''}"
                    for p in PLANNERS
                ),
                flush=True,
            )
    for qrec in res["queries"]:
        qrec["runs"] = {k: strip(v) for k, v in qrec["runs"].items()}
    return res


# --- reporting ---------------------------------------------------------------------------------


def tools() -> list[str]:
    return ["twolink", "twolink-fallback", "twolink-grid"] + [f"{p}/{v}" for v, _, _ in VARIANTS for p in PLANNERS]


def build_ms(scene: dict, tool: str) -> float:
    """What a tool builds before its first query: twolink the C-space and the roadmap, its grid
    planner the C-space, OMPL's PRM its roadmap; the grid checker's OMPL runs also need twolink's
    C-space (counted). RRTConnect and PRM* have no separate build."""
    b = scene["twolink_build"]
    if tool in ("twolink", "twolink-fallback"):
        return b["cspace_ms"] + b["roadmap_ms"]
    if tool == "twolink-grid":
        return b["cspace_ms"]
    ms = b["cspace_ms"] if tool.endswith("/grid") else 0.0
    if tool.startswith("PRM/"):
        ms += scene["ompl_build"][tool]["build_ms"]
    return ms


def single_query_ms(scene: dict, tool: str, run: dict) -> float:
    """What one query costs from nothing: the build plus the query."""
    return build_ms(scene, tool) + run["query_ms"]


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def fmt(x, spec=".1f", none="–"):
    return none if x is None else format(x, spec)


def fmt_ms(x):
    if x is None:
        return "–"
    return f"{x:.0f}" if x >= 100 else f"{x:.1f}" if x >= 1 else f"{x:.2f}"


def summarize(results: list[dict], costs: dict) -> tuple[str, list[dict]]:
    """The summary table, the per-query table and the flat CSV rows."""
    rows = []
    for sc in results:
        for q in sc["queries"]:
            solvable = q["grid_optimum_rad"] is not None
            tl = q["runs"]["twolink"]
            tl_single = single_query_ms(sc, "twolink", tl)
            for tool in tools():
                r = q["runs"][tool]
                single = single_query_ms(sc, tool, r)
                rows.append(
                    {
                        "scene": sc["scene"],
                        "query": q["index"],
                        "query_name": q["name"],
                        "tool": tool,
                        "found": r["found"],
                        "solvable_on_grid": solvable,
                        "colliding": r.get("colliding"),
                        "raw_colliding": r.get("raw_colliding"),
                        "colliding_run_deg": (r.get("dense") or {}).get("longest_colliding_run_deg"),
                        "endpoints_ok": r.get("endpoints_ok"),
                        "status": r.get("status") or r.get("reason") or "",
                        "build_ms": build_ms(sc, tool),
                        "query_ms": r["query_ms"],
                        "single_query_ms": single,
                        "ratio_query": r["query_ms"] / tl["query_ms"],
                        "ratio_single": single / tl_single,
                        "checker_calls": r.get("checker_calls"),
                        "length_rad": r.get("length_rad"),
                        "grid_optimum_rad": q["grid_optimum_rad"],
                        "length_ratio": r.get("length_ratio"),
                        "waypoints": r.get("waypoints"),
                        "digest": r.get("digest"),
                    }
                )
    md = [
        "| tool | checker, motion step | solved (of the solvable) | of them collision-free | "
        "colliding (before simplify) | no-path queries | median build ms | median query ms | "
        "median single-query ms | × twolink, single query | × twolink, query | "
        "length / grid optimum (median, max) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    n_solvable = sum(1 for sc in results for q in sc["queries"] if q["grid_optimum_rad"] is not None)
    for tool in tools():
        rs = [r for r in rows if r["tool"] == tool]
        solv = [r for r in rs if r["solvable_on_grid"]]
        unsolv = [r for r in rs if not r["solvable_on_grid"]]
        found_solv = sum(r["found"] for r in solv)
        clean = sum(r["found"] and not r["colliding"] for r in solv)
        coll = sum(bool(r["colliding"]) for r in rs)
        raw_coll = sum(bool(r["raw_colliding"]) for r in rs)
        coll_s = f"{coll}" if tool.startswith("twolink") else f"{coll} ({raw_coll})"
        bad_ends = sum(r["found"] and not r["endpoints_ok"] for r in rs)
        if bad_ends:
            coll_s += f", {bad_ends} with wrong ends"
        if tool.startswith("twolink"):
            said = sum("no path" in r["status"] for r in unsolv if not r["found"])
            nopath = f"{said}/{len(unsolv)} proved, {fmt_ms(median(r['query_ms'] for r in unsolv))} ms"
        else:
            found_u = sum(r["found"] for r in unsolv)
            nopath = f"{len(unsolv) - found_u}/{len(unsolv)} time out" + (f", {found_u} found" if found_u else "")
        lr = [r["length_ratio"] for r in rs if r["found"] and r["length_ratio"] is not None]
        if tool.startswith("twolink"):
            chk = "certified grid, supercover segments"
        else:
            chk = {
                "grid": "grid lookup, 0.5°",
                "exact": "exact (parry), 0.5°",
                "exact-coarse": "exact (parry), 4.95° (OMPL default)",
            }[tool.split("/")[1]]
        name = {
            "twolink": "twolink PRM + A*",
            "twolink-fallback": "twolink PRM + A*, grid fallback",
            "twolink-grid": "twolink grid A*",
        }.get(tool, tool.split("/")[0])
        md.append(
            f"| {name} | {chk} | {found_solv}/{n_solvable} | {clean} | {coll_s} | {nopath} | "
            f"{fmt_ms(median(r['build_ms'] for r in rs))} | {fmt_ms(median(r['query_ms'] for r in solv))} | "
            f"{fmt_ms(median(r['single_query_ms'] for r in solv))} | "
            f"{fmt(median(r['ratio_single'] for r in solv), '.1f')} | "
            f"{fmt(median(r['ratio_query'] for r in solv), '.0f')} | "
            f"{fmt(median(lr), '.3f')}, {fmt(max(lr) if lr else None, '.3f')} |"
        )
    summary = "\n".join(md)

    # per scene: builds
    b = [
        "| scene | arm | grid | free | twolink C-space ms | twolink roadmap ms (nodes, edges) | "
        "OMPL PRM build ms, grid checker | exact checker | exact, 4.95° |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for sc in results:
        tb = sc["twolink_build"]
        ob_ = sc["ompl_build"]

        def pb(key):
            x = ob_.get(key)
            return "–" if not x else f"{fmt_ms(x['build_ms'])} ({x['milestones']}, {x['edges']})"

        b.append(
            f"| {sc['scene']} | {sc.get('arm', '')} | {sc['cspace_shape'][0]}² at {sc['resolution_deg']:g}° | "
            f"{sc['free_fraction']:.2f} | {fmt_ms(tb['cspace_ms'])} | "
            f"{fmt_ms(tb['roadmap_ms'])} ({tb['nodes']}, {tb['edges']}) | {pb('PRM/grid')} | {pb('PRM/exact')} | "
            f"{pb('PRM/exact-coarse')} |"
        )
    builds = "\n".join(b)

    # per query: one cell per tool, "query ms · length ratio", ✗ not found, ! colliding
    cols = tools()
    head = ["scene", "query", "grid opt. rad"] + [c.replace("/", " ") for c in cols]
    t = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for sc in results:
        for q in sc["queries"]:
            cells = [sc["scene"], f"{q['index']}: {q['name']}", fmt(q["grid_optimum_rad"], ".2f", "none")]
            for c in cols:
                r = q["runs"][c]
                if r["found"]:
                    cell = f"{fmt_ms(r['query_ms'])} · {fmt(r.get('length_ratio'), '.2f')}"
                    if r.get("colliding"):
                        cell += " **!**"
                    if not r.get("endpoints_ok", True):
                        cell += " (ends?)"
                else:
                    cell = f"✗ {fmt_ms(r['query_ms'])}"
                cells.append(cell)
            t.append("| " + " | ".join(cells) + " |")
    per_query = "\n".join(t)

    overhead = []
    if costs:
        overhead.append(
            f"One validity call from OMPL's C++ into Python costs {costs['crossing_ns']:.0f} ns before the "
            f"checker does anything; the grid lookup's Python body adds {costs['grid_body_ns']:.0f} ns "
            f"(natively, as a numpy gather: {costs['grid_native_ns']:.1f} ns), the exact check's "
            f"{costs['exact_body_ns']:.0f} ns (the same check batched in Rust: {costs['exact_native_ns']:.0f} ns)."
        )
    return summary + "\n\n" + builds + "\n\n" + per_query + "\n\n" + "\n".join(overhead), rows


def overhead_table(results: list[dict], costs: dict) -> str:
    """OMPL's time spent in Python validity callbacks (calls × measured cost per call), and an
    estimate of its time with the same check made natively. Solvable queries only."""
    lines = [
        "| OMPL run | checker | checker calls (median) | Python share (median) | median ms | "
        "estimated ms without Python (median) | estimate × twolink (its build; its build + query) |",
        "|---|---|---|---|---|---|---|",
    ]
    for stage in ["PRM build"] + list(PLANNERS):
        for v, kind, _ in VARIANTS:
            per_call = (costs["crossing_ns"] + costs[f"{kind}_body_ns"]) * 1e-6
            native = costs[f"{kind}_native_ns"] * 1e-6
            calls, shares, ms, est, ratio = [], [], [], [], []
            for sc in results:
                tl_build = sc["twolink_build"]["cspace_ms"] + sc["twolink_build"]["roadmap_ms"]
                items = []
                if stage == "PRM build":
                    x = sc["ompl_build"][f"PRM/{v}"]
                    items.append((x["checker_calls"], x["build_ms"], tl_build))
                else:
                    for q in sc["queries"]:
                        if q["grid_optimum_rad"] is None:
                            continue
                        r = q["runs"][f"{stage}/{v}"]
                        tl = tl_build + q["runs"]["twolink"]["query_ms"]
                        items.append((r.get("checker_calls") or 0, r["query_ms"], tl))
                for c, t, tl in items:
                    calls.append(c)
                    shares.append(min(1.0, c * per_call / t) if t > 0 else None)
                    ms.append(t)
                    e = max(0.0, t - c * per_call) + c * native
                    est.append(e)
                    ratio.append(e / tl)
            if stage == "PRMstar":
                e_s, r_s = "n/a: runs to its time limit", "–"
            else:
                e_s, r_s = fmt_ms(median(est)), fmt(median(ratio), ".1f")
            lines.append(
                f"| {stage} | {v} | {median(calls):.0f} | {100 * median(shares):.0f} % | {fmt_ms(median(ms))} | "
                f"{e_s} | {r_s} |"
            )
    return "\n".join(lines)


def head_to_head(rows: list[dict]) -> str:
    """Each OMPL run against twolink (PRM + A*) on the queries both solved without collision:
    where OMPL's path is shorter, and where it is faster (a single query from nothing)."""
    by = {(r["scene"], r["query"], r["tool"]): r for r in rows}
    lines = [
        "| OMPL run | both solved, collision-free | OMPL shorter | length OMPL / twolink (median, min) | "
        "OMPL faster, single query | OMPL faster than twolink's query alone |",
        "|---|---|---|---|---|---|",
    ]
    for tool in [t for t in tools() if not t.startswith("twolink")]:
        pairs = []
        for (sc, q, t), r in by.items():
            if t != tool:
                continue
            tl = by[(sc, q, "twolink")]
            if r["found"] and not r["colliding"] and tl["found"] and not tl["colliding"]:
                pairs.append((r, tl))
        ratios = [r["length_rad"] / tl["length_rad"] for r, tl in pairs]
        shorter = sum(x < 1 - 1e-9 for x in ratios)
        faster = sum(r["single_query_ms"] < tl["single_query_ms"] for r, tl in pairs)
        faster_q = sum(r["single_query_ms"] < tl["query_ms"] for r, tl in pairs)
        lines.append(
            f"| {tool.replace('/', ', ')} | {len(pairs)} | {shorter} | {fmt(median(ratios), '.3f')}, "
            f"{fmt(min(ratios) if ratios else None, '.3f')} | {faster} | {faster_q} |"
        )
    return "\n".join(lines)


def machine() -> dict:
    def sh(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT).stdout.strip()
        except Exception:
            return None

    lscpu = sh(["lscpu"]) or ""
    model = next((line.split(":", 1)[1].strip() for line in lscpu.splitlines() if line.startswith("Model name")), None)
    return {
        "cpu": model,
        "nproc": os.cpu_count(),
        "lscpu": lscpu,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "ompl": importlib.metadata.version("ompl"),
        "twolink": getattr(twolink, "__version__", None),
        "numpy": np.__version__,
        "commit": sh(["git", "rev-parse", "--short", "HEAD"]),
        "dirty": bool(sh(["git", "status", "--porcelain", "--untracked-files=no"])),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "loadavg_1_5_15": list(os.getloadavg()),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", nargs="*", type=Path, help="scene files (default: scenes/peers/*.toml)")
    ap.add_argument("--out", type=Path, default=ROOT / "benches/peers/out")
    ap.add_argument("--time-limit", type=float, default=2.0, help="OMPL solve time limit per query, s")
    ap.add_argument("--seed", type=int, default=1, help="twolink's roadmap seed and OMPL's RNG.setSeed")
    ap.add_argument("--nodes", type=int, default=1000, help="roadmap nodes / PRM milestones")
    ap.add_argument("--neighbors", type=int, default=15, help="K for twolink and OMPL PRM")
    ap.add_argument("--calibrate-on", default="clutter", help="scene used to measure the callback costs")
    ap.add_argument("--tables-from", type=Path, help="only re-make the tables of an earlier results.json")
    args = ap.parse_args()
    if args.tables_from:
        d = json.loads(args.tables_from.read_text())
        costs = d["machine"]["callback_costs_ns"]
        tables, rows = summarize(d["scenes"], costs)
        tables += "\n\n" + head_to_head(rows)
        if costs:
            tables += "\n\n" + overhead_table(d["scenes"], costs)
        print(tables)
        return 0

    # OMPL's seed is global: it seeds the generator that seeds each new RNG instance. It is set
    # again before each new planner, which OMPL reports as an error ("random number generation
    # already started"): hence no OMPL log at all (the planner status is recorded per query)
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(args.seed)
    scenes = args.scenes or sorted((ROOT / "scenes/peers").glob("*.toml"))
    scenes = [p.resolve() for p in scenes]
    args.out.mkdir(parents=True, exist_ok=True)
    load_before = list(os.getloadavg())
    t_start = time.perf_counter()
    results, costs = [], {}
    for p in scenes:
        print(f"{p.stem}:", flush=True)
        sc = run_scene(p, args, costs)
        with open(p, "rb") as f:
            sc["arm"] = tomllib.load(f).get("arm", {}).get("preset", "sim")
        results.append(sc)
    wall_s = time.perf_counter() - t_start
    info = machine()
    info.update(
        {
            "command": " ".join([Path(sys.argv[0]).name] + sys.argv[1:]),
            "time_limit_s": args.time_limit,
            "seed": args.seed,
            "nodes": args.nodes,
            "neighbors": args.neighbors,
            "motion_step_deg": math.degrees(MOTION_STEP_RAD),
            "dense_step_deg": math.degrees(DENSE_STEP_RAD),
            "wall_s": wall_s,
            "loadavg_before": load_before,
            "callback_costs_ns": costs,
        }
    )
    tables, rows = summarize(results, costs)
    tables += "\n\n" + head_to_head(rows)
    if costs:
        tables += "\n\n" + overhead_table(results, costs)
    (args.out / "results.json").write_text(json.dumps({"machine": info, "scenes": results}, indent=1))
    with open(args.out / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    (args.out / "summary.md").write_text(tables + "\n")
    print(tables)
    print(f"\n{len(scenes)} scenes in {wall_s:.0f} s; results in {args.out}", flush=True)
    sys.stdout.flush()
    sys.stderr.flush()
    # nanobind reports OMPL objects still referenced at interpreter exit as leaks (harmless, but
    # noisy); leave without the interpreter's teardown once everything is written
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
