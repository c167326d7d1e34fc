"""twolink.plan_query: one query without a roadmap, from a Scene (no C-space grid unless the draws
run out) or a CSpace; every path checked densely by the exact geometry; seeded; reasons."""

import numpy as np
import pytest

import twolink

SCENE = twolink.Scene(
    obstacles=[
        twolink.Obstacle.circle([0.6, 0.1], 0.06),
        twolink.Obstacle.rect([-0.3, 0.5], [0.3, 0.08], angle_deg=20.0),
        twolink.Obstacle.circle([0.2, -0.7], 0.07),
    ]
)
QUERIES = [([-1.2, 0.3], [1.0, -0.4]), ([2.5, 0.5], [-2.0, -1.0]), ([-2.5, 2.0], [-0.3, -2.0])]


def dense_free(cs: twolink.CSpace, w: np.ndarray, step: float = np.radians(0.05)) -> bool:
    pts = [w[:1]]
    for a, b in zip(w[:-1], w[1:]):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        pts.append(a + (np.arange(1, n + 1)[:, None] / n) * (b - a))
    return bool(np.all(cs.is_free_exact(np.concatenate(pts))))


@pytest.mark.parametrize("start,goal", QUERIES)
def test_direct_paths_are_free_everywhere_from_a_scene_and_a_cspace(start, goal):
    cs = SCENE.cspace()
    for source in (SCENE, cs):
        p = twolink.plan_query(source, start, goal)
        w = np.asarray(p.waypoints)
        assert p.source in ("direct", "grid")
        np.testing.assert_array_equal(w[0], start)
        np.testing.assert_array_equal(w[-1], goal)
        assert dense_free(cs, w)
        # never longer than its own raw tree path, and measured as the waypoints say
        assert p.joint_length_rad <= np.sum(np.hypot(*np.diff(np.asarray(p.raw), axis=0).T)) + 1e-9
        assert p.joint_length_rad == pytest.approx(np.sum(np.hypot(*np.diff(w, axis=0).T)), abs=1e-12)


def test_seeded_and_the_grid_method():
    s, g = QUERIES[1]
    a = twolink.plan_query(SCENE, s, g, seed=3)
    b = twolink.plan_query(SCENE, s, g, seed=3)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    grid = twolink.plan_query(SCENE, s, g, method="grid")
    assert grid.source == "grid"
    ref = twolink.plan_grid(SCENE.cspace(), s, g)
    np.testing.assert_array_equal(grid.waypoints, ref.waypoints)


def test_reasons_and_bad_arguments():
    with pytest.raises(twolink.CollisionError, match=r"start .* is in collision: link [12] hits obstacles\[0\]"):
        twolink.plan_query(SCENE, [0.17, 0.0], [1.0, -0.4])
    with pytest.raises(ValueError, match="method"):
        twolink.plan_query(SCENE, [0.0, 1.0], [1.0, 1.0], method="astar")
    with pytest.raises(TypeError, match="scene_or_cspace"):
        twolink.plan_query("scene.toml", [0.0, 1.0], [1.0, 1.0])


def test_separated_regions_fall_back_to_the_grid_proof():
    # a post within link 1's reach splits the C-space (no wrap-around): no path, said by the grid
    scene = twolink.Scene(obstacles=[twolink.Obstacle.circle([0.0, 0.3], 0.05)], resolution_deg=2.0)
    with pytest.raises(twolink.NoPathError, match="no path exists"):
        twolink.plan_query(scene, [0.0, 0.5], [2.6, 0.5])
