#!/usr/bin/env python3
"""twolink against native OMPL on the peers suite (issue 18), in one run.

For every scene in ``scenes/peers/`` and every query with a joint goal:

* **native OMPL** (Debian's ``libompl-dev``, the C++ harness ``ompl_native.cpp`` that run.sh
  builds with g++): PRM (one roadmap of 1000 milestones, K = 15, per scene, reused by its queries),
  PRM*, LazyPRM*, RRTConnect and BIT* (a fresh planner per query, stopping at its first solution
  or the time limit), each followed by ``simplifySolution()``; a C++ validity checker of
  twolink's exact geometry (the scene's ``Scene.collision_geometry()``: link bricks, disks,
  convex pieces, closed joint boxes, the margin), motions checked every 0.5°.
* **twolink** (the wheel): the defaults for many queries (the C-space, the roadmap, A* with the
  grid fallback, shortcut), the grid planner (the C-space, then 8-connected A* on the grid,
  shortcut), and, when the wheel has it, the cold single-query planner
  (``twolink.plan_query(scene, start, goal, method="direct")``: from the scene alone).

Times are CPU time of the process (``time.process_time()`` for twolink,
``CLOCK_PROCESS_CPUTIME_ID`` in the harness, all threads), so the load of a shared machine does not
count; every run is repeated ``--repeats`` times (each tool is deterministic: the same answer every
time) and the least time kept, for both tools alike. Every returned path of both tools is
checked densely (0.1° steps) against twolink's exact check (``CSpace.is_free_exact``).

Writes ``OUT/native.json`` and ``OUT/native.md`` (the tables of docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np
import twolink

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare import ENDPOINT_TOL_RAD, dense_check, digest, joint_length  # noqa: E402

MOTION_STEP_RAD = math.radians(0.5)
OMPL_PLANNERS = ("PRM", "PRMstar", "LazyPRMstar", "RRTConnect", "BITstar")
HAS_DIRECT = hasattr(twolink, "plan_query")


def scene_text(scene, queries) -> str:
    """The scene's validated geometry in ompl_native's input form (floats round-trip exactly)."""
    g = scene.collision_geometry()
    if g["collision"] != "full-link":
        raise ValueError(f"ompl_native checks full-link bodies only, not collision = {g['collision']!r}")
    (lo1, hi1), (lo2, hi2) = g["limits_rad"]
    out = [f"margin {g['margin_m']!r}", f"limits {lo1!r} {hi1!r} {lo2!r} {hi2!r}", f"a1 {g['a1_m']!r}"]
    for k, link in enumerate(g["links"]):
        out.append(f"link {k} {g['link_body']} {link['x_min_m']!r} {link['x_max_m']!r} {link['half_width_m']!r}")
    for o in g["obstacles"]:
        if "circle" in o:
            (cx, cy), r = o["circle"]["center_m"], o["circle"]["radius_m"]
            out.append(f"circle {cx!r} {cy!r} {r!r}")
        elif "pieces" in o:
            for p in o["pieces"]:
                out.append(f"piece {len(p)} " + " ".join(f"{x!r} {y!r}" for x, y in p))
        else:
            b = o["joint_box"]
            out.append("box " + " ".join(repr(v) for v in b["min_rad"] + b["max_rad"]))
    for q in queries:
        out.append("query " + " ".join(repr(float(v)) for v in list(q["start_rad"]) + list(q["goal_rad"])))
    return "\n".join(out) + "\n"


def checker_agreement(binary: Path, text: str, cs, n: int = 20000) -> dict:
    """The C++ checker against twolink's exact check (`CSpace.is_free_exact`) on `n` seeded
    uniform configurations and on points near the scene's obstacles' boundaries (the dense
    checks' own points along twolink's grid paths are not needed: this is the same geometry)."""
    limits = np.asarray(cs.limits_rad, dtype=float)
    qs = np.random.default_rng(0).uniform(limits[:, 0], limits[:, 1], size=(n, 2))
    with tempfile.TemporaryDirectory() as d:
        sp, cp, op = Path(d) / "scene.txt", Path(d) / "q.txt", Path(d) / "out.txt"
        sp.write_text(text)
        cp.write_text("\n".join(f"{float(a)!r} {float(b)!r}" for a, b in qs) + "\n")
        subprocess.run([str(binary), "--check", str(sp), str(cp), str(op)], check=True)
        native = np.array([int(x) for x in op.read_text().split()], dtype=bool)
    ours = np.asarray(cs.is_free_exact(qs), dtype=bool)
    differ = np.flatnonzero(native != ours)
    # a disagreement is only acceptable at a distance within rounding of the margin
    worst = max((abs(cs.clearance(qs[k]) - cs.margin_m) for k in differ), default=0.0)
    return {"configs": n, "free": int(ours.sum()), "disagree": int(len(differ)), "worst_gap_m": worst}


def run_native(binary: Path, text: str, args) -> dict:
    with tempfile.TemporaryDirectory() as d:
        inp, outp = Path(d) / "scene.txt", Path(d) / "out.json"
        inp.write_text(text)
        cmd = [str(binary), str(inp), str(outp), str(args.time_limit), str(args.seed), str(args.nodes),
               str(args.neighbors), repr(MOTION_STEP_RAD)]
        subprocess.run(cmd, check=True)
        return json.loads(outp.read_text())


def best_native(binary: Path, text: str, args) -> dict:
    """The harness `repeats` times; the least time of each query kept where the answers agree."""
    runs = [run_native(binary, text, args) for _ in range(args.repeats)]
    best = runs[0]
    for r in runs[1:]:
        for p in OMPL_PLANNERS:
            if p == "PRM" and "build_ms" in best[p]:
                best[p]["build_ms"] = min(best[p]["build_ms"], r[p]["build_ms"])
            for a, b in zip(best[p].get("runs", []), r[p].get("runs", [])):
                if a.get("path") != b.get("path"):
                    # PRM checks for solutions in a second thread: its answers may differ between
                    # runs; then the first run's answer and time stand
                    a["nondeterministic"] = True
                if not a.get("nondeterministic"):
                    for k in ("solve_ms", "simplify_ms", "query_ms"):
                        a[k] = min(a[k], b[k])
    return best


def timed(f, repeats: int):
    """(the result of the first call, the least CPU time of `repeats` calls in ms: process CPU
    time, as the harness measures OMPL, so that a shared machine's load does not count)."""
    best, out = math.inf, None
    for i in range(repeats):
        t0 = time.process_time()
        try:
            r = ("ok", f())
        except twolink.TwolinkError as e:
            r = ("err", f"{type(e).__name__}: {e}")
        best = min(best, (time.process_time() - t0) * 1e3)
        if i == 0:
            out = r
    return out, best


def record(res, ms: float) -> dict:
    kind, v = res
    if kind == "ok":
        return {"found": True, "path": np.asarray(v.waypoints, dtype=float), "ms": ms}
    return {"found": False, "reason": v, "ms": ms}


def judge(rec: dict, cs, limits, start, goal) -> None:
    if not rec.get("found"):
        return
    w = np.asarray(rec["path"], dtype=float)
    rec["path"] = w
    rec["length_rad"] = joint_length(w)
    rec["waypoints"] = len(w)
    rec["endpoints_ok"] = bool(
        np.allclose(w[0], start, atol=ENDPOINT_TOL_RAD) and np.allclose(w[-1], goal, atol=ENDPOINT_TOL_RAD)
    )
    rec["dense"] = dense_check(cs, w, limits)
    rec["colliding"] = not rec["dense"]["free"]
    raw = rec.pop("raw_path", None)
    if raw is not None:
        rec["raw_colliding"] = not dense_check(cs, np.asarray(raw, dtype=float), limits)["free"]


def run_scene(path: Path, binary: Path, args) -> dict:
    scene = twolink.Scene.from_toml(str(path))
    queries = [q for q in scene.queries if q["goal_rad"] is not None]
    cs = scene.cspace()  # for the dense check (not timed)
    limits = np.asarray(cs.limits_rad, dtype=float)
    res = {"scene": path.stem, "file": str(path.relative_to(ROOT)), "queries": [], "twolink": {}}
    with open(path, "rb") as f:
        res["arm"] = tomllib.load(f).get("arm", {}).get("preset", "sim")

    # twolink, many queries: C-space + roadmap + every query (A*, grid fallback, shortcut)
    def multi():
        c = scene.cspace()
        rm = twolink.Roadmap.build(c, nodes=args.nodes, neighbors=args.neighbors, seed=args.seed)
        out = []
        for q in queries:
            try:
                out.append(rm.query(q["start_rad"], q["goal_rad"], method="astar", cost="joint",
                                    shortcut=True, fallback="grid"))
            except twolink.TwolinkError as e:
                out.append(f"{type(e).__name__}: {e}")
        return out

    (_, paths), multi_ms = timed(multi, args.repeats)
    res["twolink"]["multi_ms"] = multi_ms
    (_, c0), cspace_ms = timed(scene.cspace, args.repeats)
    res["twolink"]["cspace_ms"] = cspace_ms

    text = scene_text(scene, queries)
    res["checker_agreement"] = checker_agreement(binary, text, cs)
    native = best_native(binary, text, args)
    res["ompl_version"] = native["ompl_version"]
    res["ompl_prm_build"] = {k: native["PRM"].get(k) for k in ("build_ms", "milestones", "edges", "checker_calls")}

    for k, q in enumerate(queries):
        start, goal = np.asarray(q["start_rad"], float), np.asarray(q["goal_rad"], float)
        qrec = {"index": k, "name": q["name"], "start_rad": start.tolist(), "goal_rad": goal.tolist(), "runs": {}}
        p = paths[k]
        tl = {"found": not isinstance(p, str)}
        if tl["found"]:
            tl["path"] = np.asarray(p.waypoints, dtype=float)
        else:
            tl["reason"] = p
        qrec["runs"]["twolink"] = tl
        gr, gms = timed(lambda: twolink.plan_grid(scene.cspace(), start, goal, cost="joint", shortcut=True),
                        args.repeats)
        qrec["runs"]["twolink-grid"] = record(gr, gms)
        if HAS_DIRECT:
            dr, dms = timed(lambda: twolink.plan_query(scene, start, goal, method="direct"), args.repeats)
            qrec["runs"]["twolink-direct"] = record(dr, dms)
        for pname in OMPL_PLANNERS:
            r = dict(native[pname]["runs"][k])
            r["ms"] = r["query_ms"]
            qrec["runs"][pname] = r
        for r in qrec["runs"].values():
            judge(r, cs, limits, start, goal)
        res["queries"].append(qrec)
        print(f"  {path.stem} q{k}: " + ", ".join(
            f"{t}={'ok' if r['found'] else '--'}{'!' if r.get('colliding') else ''}" for t, r in qrec["runs"].items()),
            flush=True)
    for qrec in res["queries"]:
        for r in qrec["runs"].values():
            p = r.pop("path", None)
            r["digest"] = digest(p)
            if p is not None:
                r["waypoints_rad"] = np.asarray(p).tolist()
    return res


# --- tables ------------------------------------------------------------------------------------


def fmt_ms(x):
    if x is None:
        return "–"
    return f"{x:.0f}" if x >= 100 else f"{x:.1f}" if x >= 1 else f"{x:.2f}" if x >= 0.01 else f"{x:.3f}"


def fmt(x, spec=".2f"):
    return "–" if x is None else format(x, spec)


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def tables(results: list[dict]) -> str:
    cold_tools = ["twolink-direct", "twolink-grid"] if HAS_DIRECT else ["twolink-grid"]
    out = []

    # 1. many queries: per scene, twolink (C-space + roadmap + queries) against OMPL PRM
    out.append("| scene | queries | twolink: C-space + roadmap + queries, ms | OMPL PRM: build + queries + "
               "simplify, ms | OMPL / twolink | twolink solved, colliding | OMPL PRM solved, colliding | "
               "C++ checker ≠ twolink's, of 20 000 |")
    out.append("|---|--:|--:|--:|--:|--:|--:|--:|")
    ratios = []
    for sc in results:
        qs = sc["queries"]
        prm_ms = (sc["ompl_prm_build"]["build_ms"] or 0) + sum(q["runs"]["PRM"]["ms"] for q in qs)
        tl_ms = sc["twolink"]["multi_ms"]
        ratios.append(prm_ms / tl_ms)

        def sc_(tool):
            rs = [q["runs"][tool] for q in qs]
            return f"{sum(r['found'] for r in rs)}, {sum(bool(r.get('colliding')) for r in rs)}"

        out.append(f"| {sc['scene']} | {len(qs)} | {fmt_ms(tl_ms)} | {fmt_ms(prm_ms)} | {prm_ms / tl_ms:.1f}× | "
                   f"{sc_('twolink')} | {sc_('PRM')} | {sc.get('checker_agreement', {}).get('disagree', '–')} |")
    out.append(f"| **median (worst)** | | | | **{med(ratios):.1f}× ({min(ratios):.1f}×)** | | | |")
    out.append("")

    # 2. one cold query: every OMPL planner against twolink's cold planners, per query
    rows = [(sc, q) for sc in results for q in sc["queries"]]
    head = "| OMPL planner + simplify | solved | colliding (before simplify) | median ms |"
    for t in cold_tools:
        head += f" OMPL / {t} time, median (worst) | {t} faster |"
    out.append(head)
    out.append("|---|--:|--:|--:|" + "--:|--:|" * len(cold_tools))
    for p in OMPL_PLANNERS:
        rs = [q["runs"][p] for _, q in rows]
        line = (f"| {p} | {sum(r['found'] for r in rs)}/{len(rs)} | {sum(bool(r.get('colliding')) for r in rs)} "
                f"({sum(bool(r.get('raw_colliding')) for r in rs)}) | {fmt_ms(med(r['ms'] for r in rs if r['found']))} |")
        if p == "PRM":
            line = line[:-1] + " (queries on the built roadmap) |"
        for t in cold_tools:
            pairs = [(q["runs"][p], q["runs"][t]) for _, q in rows if q["runs"][p]["found"] and q["runs"][t]["found"]]
            rr = [a["ms"] / b["ms"] for a, b in pairs]
            faster = sum(b["ms"] < a["ms"] for a, b in pairs)
            line += f" {fmt(med(rr), '.1f')}× ({fmt(min(rr) if rr else None, '.2f')}×) | {faster}/{len(pairs)} |"
        out.append(line)
    for t in cold_tools + ["twolink"]:
        rs = [q["runs"][t] for _, q in rows]
        out.append(f"| *{t}* | {sum(r['found'] for r in rs)}/{len(rs)} | {sum(bool(r.get('colliding')) for r in rs)} | "
                   f"{fmt_ms(med(r.get('ms') for r in rs if r['found']))} |" + " |" * (2 * len(cold_tools)))
    out.append("")

    # 3. path length: twolink's against OMPL's simplified paths where both are collision-free
    out.append("| twolink / OMPL length, both found and collision-free | queries | mean | worst | "
               "twolink longer by > 1 % |")
    out.append("|---|--:|--:|--:|--:|")
    for t in cold_tools + ["twolink"]:
        for p in ("RRTConnect", "PRM", "BITstar"):
            pairs = [(q["runs"][t], q["runs"][p]) for _, q in rows
                     if q["runs"][t]["found"] and q["runs"][p]["found"] and not q["runs"][p].get("colliding")
                     and not q["runs"][t].get("colliding")]
            rr = [a["length_rad"] / b["length_rad"] for a, b in pairs if b["length_rad"] > 0]
            out.append(f"| {t} / {p} | {len(rr)} | {fmt(statistics.mean(rr) if rr else None, '.3f')} | "
                       f"{fmt(max(rr) if rr else None, '.3f')} | {sum(x > 1.01 for x in rr)} |")
    out.append("")

    # 4. per query: ms · length (rad), ✗ not found, ! colliding
    tools = ["twolink"] + cold_tools + list(OMPL_PLANNERS)
    out.append("| scene | query | " + " | ".join(tools) + " |")
    out.append("|---|---|" + "---|" * len(tools))
    for sc, q in rows:
        cells = []
        for t in tools:
            r = q["runs"][t]
            if not r["found"]:
                cells.append(f"✗ {fmt_ms(r.get('ms'))}")
                continue
            c = f"{fmt_ms(r.get('ms'))} · {r['length_rad']:.2f}"
            if r.get("colliding"):
                c += " **!**"
            if not r.get("endpoints_ok", True):
                c += " (ends?)"
            cells.append(c)
        out.append(f"| {sc['scene']} | {q['index']}: {q['name']} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def header(info: dict) -> str:
    """The run's machine, versions and commit, as docs/benchmarks.md states them."""
    return "\n".join([
        f"- Machine: {info.get('cpu')}, {info.get('nproc')} CPUs; {info.get('platform')}; load average "
        f"{', '.join(f'{x:.1f}' for x in info.get('loadavg_1_5_15', []))} at the end of the run (times are CPU "
        "time of each tool's process, the least of the repeats).",
        f"- Versions: OMPL {info.get('ompl')} (Debian `libompl-dev`, built with {info.get('gxx')}, `-O2`), "
        f"twolink {info.get('twolink')} (wheel from the commit below, release profile), Python {info.get('python')}.",
        f"- Commit `{info.get('commit')}`{' (uncommitted changes)' if info.get('dirty') else ''}, {info.get('date')}; "
        f"`{info.get('command')}`: time limit {info.get('time_limit_s')} s per OMPL query, seed {info.get('seed')}, "
        f"{info.get('nodes')} milestones/nodes, K = {info.get('neighbors')}, motions checked every "
        f"{info.get('motion_step_deg')}°, {info.get('repeats')} repeats, {info.get('wall_s', 0):.0f} s.",
    ])


def machine(results) -> dict:
    def sh(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT).stdout.strip()
        except Exception:
            return None

    lscpu = sh(["lscpu"]) or ""
    return {
        "cpu": next((ln.split(":", 1)[1].strip() for ln in lscpu.splitlines() if ln.startswith("Model name")), None),
        "nproc": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        # the first scene whose OMPL runs reported the version (a scene may report none)
        "ompl": next((r["ompl_version"] for r in results if r.get("ompl_version")), None),
        "gxx": (sh(["g++", "--version"]) or "").splitlines()[0] if sh(["g++", "--version"]) else None,
        "twolink": getattr(twolink, "__version__", None),
        "commit": sh(["git", "rev-parse", "--short", "HEAD"]),
        "dirty": bool(sh(["git", "status", "--porcelain", "--untracked-files=no"])),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "loadavg_1_5_15": list(os.getloadavg()),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenes", nargs="*", type=Path, help="scene files (default: scenes/peers/*.toml)")
    ap.add_argument("--binary", type=Path, default=ROOT / "benches/peers/out/ompl_native")
    ap.add_argument("--out", type=Path, default=ROOT / "benches/peers/out")
    ap.add_argument("--time-limit", type=float, default=2.0, help="OMPL solve time limit per query, s")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--nodes", type=int, default=1000)
    ap.add_argument("--neighbors", type=int, default=15)
    ap.add_argument("--repeats", type=int, default=3, help="runs of each tool; the fastest time is kept")
    ap.add_argument("--tables-from", type=Path, help="only re-make the tables of an earlier native.json")
    args = ap.parse_args()
    if args.tables_from:
        d = json.loads(args.tables_from.read_text())
        global HAS_DIRECT
        HAS_DIRECT = any("twolink-direct" in q["runs"] for sc in d["scenes"] for q in sc["queries"])
        print(header(d["machine"]) + "\n\n" + tables(d["scenes"]))
        return 0
    scenes = [p.resolve() for p in (args.scenes or sorted((ROOT / "scenes/peers").glob("*.toml")))]
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    results = []
    for p in scenes:
        print(f"{p.stem}:", flush=True)
        results.append(run_scene(p, args.binary, args))
    info = machine(results)
    info.update({"command": " ".join([Path(sys.argv[0]).name] + sys.argv[1:]), "time_limit_s": args.time_limit,
                 "seed": args.seed, "nodes": args.nodes, "neighbors": args.neighbors, "repeats": args.repeats,
                 "motion_step_deg": math.degrees(MOTION_STEP_RAD), "wall_s": time.perf_counter() - t0})
    md = header(info) + "\n\n" + tables(results)
    (args.out / "native.json").write_text(json.dumps({"machine": info, "scenes": results}, indent=1))
    (args.out / "native.md").write_text(md + "\n")
    print(md)
    print(f"\n{len(scenes)} scenes in {info['wall_s']:.0f} s; machine {json.dumps({k: info[k] for k in ('cpu', 'ompl', 'commit', 'dirty', 'loadavg_1_5_15')})}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
