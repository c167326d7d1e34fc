"""Shared fixtures and the independent numpy models the binding is checked against.

Nothing here calls twolink to compute an expected value: forward kinematics, the link bricks and
their collision with circles, rectangles and joint boxes, and the quintic are written out in numpy
from SPEC.md and the crates' documented conventions.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import twolink

REPO = pathlib.Path(__file__).resolve().parents[3]
SCENES = REPO / "scenes"


# ---------------------------------------------------------------- kinematics (SPEC §2)
def fk(a1: float, a2: float, q: np.ndarray) -> np.ndarray:
    """Tip of a two-link arm: elbow + a2·(cos(q1+q2), sin(q1+q2))."""
    q = np.atleast_2d(q)
    q1, q12 = q[:, 0], q[:, 0] + q[:, 1]
    return np.stack([a1 * np.cos(q1) + a2 * np.cos(q12), a1 * np.sin(q1) + a2 * np.sin(q12)], axis=1)


def elbow(a1: float, q: np.ndarray) -> np.ndarray:
    q = np.atleast_2d(q)
    return np.stack([a1 * np.cos(q[:, 0]), a1 * np.sin(q[:, 0])], axis=1)


# ---------------------------------------------------------------- link bricks and obstacles
def link_boxes(arm: twolink.Arm, q: np.ndarray) -> list[np.ndarray]:
    """The corners (4, 2) of link 1 and link 2 at q: each link a rectangle x ∈ [-overhang,
    length], |y| ≤ width/2 in its own frame (origin at its joint axis, x along the link)."""
    a1 = arm.link_lengths_m[0]
    origins = [np.zeros(2), a1 * np.array([np.cos(q[0]), np.sin(q[0])])]
    angles = [q[0], q[0] + q[1]]
    out = []
    for k in range(2):
        x0, x1 = -arm.link_overhangs_m[k], arm.link_lengths_m[k]
        h = arm.link_widths_m[k] / 2
        local = np.array([[x0, -h], [x1, -h], [x1, h], [x0, h]])
        c, s = np.cos(angles[k]), np.sin(angles[k])
        rot = np.array([[c, -s], [s, c]])
        out.append(origins[k] + local @ rot.T)
    return out


def polygon_point_distance(poly: np.ndarray, p: np.ndarray) -> float:
    """Distance from a point to a convex polygon (counter-clockwise), 0 inside."""
    n = len(poly)
    inside = True
    best = np.inf
    for k in range(n):
        a, b = poly[k], poly[(k + 1) % n]
        e = b - a
        if e[0] * (p[1] - a[1]) - e[1] * (p[0] - a[0]) < 0:
            inside = False
        t = np.clip(np.dot(p - a, e) / np.dot(e, e), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(a + t * e - p)))
    return 0.0 if inside else best


def convex_overlap(p: np.ndarray, q: np.ndarray) -> bool:
    """Separating-axis test of two convex polygons (touching counts as overlapping)."""
    for poly in (p, q):
        for k in range(len(poly)):
            e = poly[(k + 1) % len(poly)] - poly[k]
            axis = np.array([-e[1], e[0]])
            pa, qa = p @ axis, q @ axis
            if pa.max() < qa.min() or qa.max() < pa.min():
                return False
    return True


def rect_corners(center, size, angle_deg) -> np.ndarray:
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    hx, hy = size[0] / 2, size[1] / 2
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return np.asarray(center) + local @ np.array([[c, -s], [s, c]]).T


def circumcircle(p: np.ndarray) -> tuple[np.ndarray, float]:
    """The circle through three points (SPEC §4's determinant formulas)."""
    m = np.column_stack([p[:, 0] ** 2 + p[:, 1] ** 2, p[:, 0], p[:, 1], np.ones(3)])
    a = np.linalg.det(m[:, [1, 2, 3]])
    b = -np.linalg.det(m[:, [0, 2, 3]])
    c = np.linalg.det(m[:, [0, 1, 3]])
    d = -np.linalg.det(m[:, [0, 1, 2]])
    center = np.array([-b / (2 * a), -c / (2 * a)])
    return center, float(np.sqrt((b * b + c * c - 4 * a * d) / (4 * a * a)))


def free_exact_model(arm: twolink.Arm, obstacles: list[twolink.Obstacle], margin_m: float, q) -> bool:
    """Whether the two link bricks at q keep `margin_m` from every obstacle (touching is a
    collision) and q lies in no joint box: circles, taught circles, rectangles and joint boxes."""
    q = np.asarray(q, dtype=float)
    boxes = link_boxes(arm, q)
    for o in obstacles:
        d = o.to_dict()
        kind = d["kind"]
        if kind == "joint-box":
            lo, hi = np.array(d["min_rad"]), np.array(d["max_rad"])
            if np.all(lo <= q) and np.all(q <= hi):
                return False
            continue
        if kind in ("circle", "taught-circle"):
            if kind == "circle":
                center, r = np.array(d["center_m"]), d["radius_m"]
            else:
                tips = fk(arm.link_lengths_m[0], arm.link_lengths_m[1], np.array(d["joints_rad"]))
                center, r = circumcircle(tips)
            if any(polygon_point_distance(b, center) <= r + margin_m for b in boxes):
                return False
        elif kind == "rect":
            assert margin_m == 0.0, "the rectangle model has no margin"
            corners = rect_corners(d["center_m"], d["size_m"], d.get("angle_deg", 0.0))
            if any(convex_overlap(b, corners) for b in boxes):
                return False
        else:
            raise NotImplementedError(kind)
    return True


# ---------------------------------------------------------------- the quintic (SPEC §3)
def quintic(q0: float, qf: float, duration: float, t: np.ndarray):
    """Rest-to-rest quintic: q0 + Δ·(10τ³ − 15τ⁴ + 6τ⁵), its velocity and acceleration."""
    tau = np.clip(t / duration, 0.0, 1.0)
    d = qf - q0
    q = q0 + d * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    qd = d * (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / duration
    qdd = d * (60 * tau - 180 * tau**2 + 120 * tau**3) / duration**2
    return q, qd, qdd


# ---------------------------------------------------------------- paths
def assert_path_free(cs: twolink.CSpace, waypoints: np.ndarray, start=None, goal=None) -> None:
    """Every waypoint exactly free, every segment accepted by the exact continuous check, and
    every point sampled densely (steps of at most Δ/4) free by the exact checker."""
    w = np.asarray(waypoints)
    assert w.ndim == 2 and w.shape[1] == 2 and len(w) >= 1
    if start is not None:
        np.testing.assert_array_equal(w[0], start)
    if goal is not None:
        np.testing.assert_array_equal(w[-1], goal)
    assert np.all(cs.is_free_exact(w))
    if len(w) > 1:
        assert np.all(cs.segment_free_exact(w[:-1], w[1:]))
    step = cs.resolution_rad / 4
    for a, b in zip(w[:-1], w[1:]):
        n = max(2, int(np.ceil(np.abs(b - a).max() / step)) + 1)
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        assert np.all(cs.is_free_exact(pts)), f"segment {a} -> {b} collides"


# ---------------------------------------------------------------- fixtures
@pytest.fixture(scope="session")
def clutter() -> twolink.Scene:
    return twolink.Scene.from_toml(SCENES / "clutter.toml")


@pytest.fixture(scope="session")
def clutter_cs(clutter) -> twolink.CSpace:
    return clutter.cspace()


@pytest.fixture(scope="session")
def clutter_rm(clutter_cs) -> twolink.Roadmap:
    return twolink.Roadmap.build(clutter_cs, nodes=1000, neighbors=15, seed=1)


@pytest.fixture(scope="session")
def default_scene() -> twolink.Scene:
    return twolink.Scene.default()


@pytest.fixture(scope="session")
def default_cs(default_scene) -> twolink.CSpace:
    return default_scene.cspace()
