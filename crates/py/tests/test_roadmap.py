"""twolink.Roadmap, Path, plan_grid and check_path: every returned path is checked with
segment_free and densely with the exact checker; determinism, reasons, save/load."""

import json

import numpy as np
import pytest

import twolink
from conftest import SCENES, assert_path_free, fk

RNG = np.random.default_rng(5)


def test_build_is_seeded_and_every_edge_is_free(clutter_cs, clutter_rm):
    cs, rm = clutter_cs, clutter_rm
    st = rm.stats
    assert (st["nodes"], st["requested"], st["neighbors"], st["connection"], st["seed"]) == (1000, 1000, 15, "knn", 1)
    nodes, edges = rm.nodes, rm.edges
    assert nodes.shape == (1000, 2) and edges.shape == (st["edges"], 2) and edges.dtype == np.int64
    assert np.all(cs.is_free(nodes))
    assert np.all(edges[:, 0] < edges[:, 1])
    assert np.all(cs.segment_free(nodes[edges[:, 0]], nodes[edges[:, 1]]))
    # nodes sit at cell centres
    k = (nodes - np.radians(-175.0)) / cs.resolution_rad
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)
    # connected components by numpy union-find agree with the stats
    parent = np.arange(len(nodes))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in edges:
        parent[find(a)] = find(b)
    roots = {find(x) for x in range(len(nodes))}
    assert len(roots) == st["components"]
    again = twolink.Roadmap.build(cs, nodes=1000, neighbors=15, seed=1)
    np.testing.assert_array_equal(again.nodes, nodes)
    np.testing.assert_array_equal(again.edges, edges)
    other = twolink.Roadmap.build(cs, nodes=1000, seed=2)
    assert not np.array_equal(other.nodes, nodes)


@pytest.mark.parametrize("method", ["astar", "random-walk", "grid"])
@pytest.mark.parametrize("cost", ["joint", "tip"])
def test_query_paths_are_free(clutter, clutter_cs, clutter_rm, method, cost):
    q = clutter.queries[0]
    try:
        p = clutter_rm.query(q["start_rad"], q["goal_rad"], method=method, cost=cost)
    except twolink.NoPathError as e:
        # the thesis' walk ranks its moves by the tip distance to the goal and dead-ends here;
        # the reason says so, and that A* finds a path on the same roadmap
        assert (method, cost) == ("random-walk", "tip")
        assert e.reason.startswith("the random walk found no path in 20 walks") and "A* on the same roadmap" in e.reason
        return
    # the thesis' walk dead-ends here (see above), and the default grid fallback answers
    assert p.source == ("grid" if (method, cost) == ("random-walk", "tip") else method)
    assert_path_free(clutter_cs, p.waypoints, q["start_rad"], q["goal_rad"])
    assert_path_free(clutter_cs, p.raw, q["start_rad"], q["goal_rad"])
    w = p.waypoints
    assert p.segments == len(w) - 1 == len(p) - 1
    assert p.joint_length_rad == pytest.approx(np.linalg.norm(np.diff(w, axis=0), axis=1).sum(), rel=1e-12)
    # the tip length: densely sampled tip path along the straight joint segments
    t = np.linspace(0, 1, 2001)[:, None]
    tip = sum(np.linalg.norm(np.diff(fk(0.5, 0.4, a + t * (b - a)), axis=0), axis=1).sum() for a, b in zip(w[:-1], w[1:]))
    assert p.tip_length_m == pytest.approx(tip, rel=1e-5)
    np.testing.assert_array_equal(p.start, q["start_rad"])
    np.testing.assert_array_equal(p.goal, q["goal_rad"])


def test_astar_is_deterministic_and_shortcut_shortens(clutter, clutter_cs, clutter_rm):
    q = clutter.queries[0]
    a = clutter_rm.query(q["start_rad"], q["goal_rad"])
    b = clutter_rm.query(q["start_rad"], q["goal_rad"])
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    raw = clutter_rm.query(q["start_rad"], q["goal_rad"], shortcut=False)
    np.testing.assert_array_equal(raw.waypoints, raw.raw)
    np.testing.assert_array_equal(a.raw, raw.waypoints)
    assert a.joint_length_rad <= raw.joint_length_rad + 1e-12
    # the random walk draws from the seed: the same seed, the same path
    w1 = clutter_rm.query(q["start_rad"], q["goal_rad"], method="random-walk", seed=3)
    w2 = clutter_rm.query(q["start_rad"], q["goal_rad"], method="random-walk", seed=3)
    np.testing.assert_array_equal(w1.waypoints, w2.waypoints)


def test_random_queries_are_free_or_say_why(clutter_cs, clutter_rm):
    cs = clutter_cs
    found = 0
    pairs = RNG.uniform(-3.0, 3.0, size=(400, 2, 2))
    both = cs.is_free(pairs[:, 0]) & cs.is_free(pairs[:, 1])
    for a, b in np.concatenate([pairs[both][:40], pairs[~both][:10]]):
        try:
            p = clutter_rm.query(a, b)
        except twolink.CollisionError as e:
            assert not (cs.is_free_exact(a) and cs.is_free_exact(b)), e.reason
            assert "collision" in e.reason
            continue
        except twolink.NoPathError as e:
            assert cs.is_free_exact(a) and cs.is_free_exact(b)
            assert e.reason
            continue
        found += 1
        assert_path_free(cs, p.waypoints, a, b)
    assert found >= 8  # the clutter scene's C-space is split into several free regions


def test_grid_planner_and_no_path():
    # a wall of joint space from q1 = -0.2 to 0.2 across every q2: no path from left to right
    wall = twolink.Obstacle.joint_box([-0.2, -3.1], [0.2, 3.1])
    cs = twolink.Scene(obstacles=[wall]).cspace()
    with pytest.raises(twolink.NoPathError) as e:
        twolink.plan_grid(cs, [-1.0, 0.0], [1.0, 0.0])
    assert not isinstance(e.value, twolink.CollisionError)
    assert e.value.reason.startswith("no path exists: start and goal lie in different free regions")
    rm = twolink.Roadmap.build(cs, nodes=300)
    with pytest.raises(twolink.NoPathError, match="different free regions"):
        rm.query([-1.0, 0.0], [1.0, 0.0])
    with pytest.raises(twolink.CollisionError, match="lies in obstacles"):
        twolink.plan_grid(cs, [0.0, 0.0], [1.0, 0.0])
    with pytest.raises(twolink.NoPathError, match="beyond the joint limits"):
        rm.query([3.1, 0.0], [1.0, 0.0])
    gap = twolink.Scene(obstacles=[twolink.Obstacle.joint_box([-0.2, -3.06], [0.2, 2.5])]).cspace()
    p = twolink.plan_grid(gap, [-1.0, 0.0], [1.0, 0.0], shortcut=False)
    assert p.source == "grid" and np.any(p.waypoints[:, 1] > 2.5)
    assert_path_free(gap, p.waypoints, [-1.0, 0.0], [1.0, 0.0])
    short = twolink.plan_grid(gap, [-1.0, 0.0], [1.0, 0.0])
    assert short.joint_length_rad <= p.joint_length_rad
    # a roadmap too sparse for the gap says so; with the grid fallback it answers the grid's path
    sparse = twolink.Roadmap.build(gap, nodes=10, seed=1)
    with pytest.raises(twolink.NoPathError, match="too sparse"):
        sparse.query([-1.0, 0.0], [1.0, 0.0], fallback="none")
    fb = sparse.query([-1.0, 0.0], [1.0, 0.0], fallback="grid")
    assert fb.source == "grid"
    np.testing.assert_array_equal(fb.waypoints, short.waypoints)
    with pytest.raises(twolink.NoPathError, match="different free regions"):
        rm.query([-1.0, 0.0], [1.0, 0.0], fallback="grid")
    with pytest.raises(ValueError, match="fallback: unknown variant"):
        rm.query([-1.0, 0.0], [1.0, 0.0], fallback="rrt")


def test_check_path_the_thesis_path():
    s = twolink.Scene.from_toml(SCENES / "thesis-boxes.toml")
    cs = s.cspace()
    q = s.queries[1]
    w = np.vstack([q["start_rad"], q["waypoints_rad"]])
    p = twolink.check_path(cs, w)
    assert p.source == "given" and p.segments == 3
    np.testing.assert_array_equal(p.waypoints, w)
    assert_path_free(cs, p.waypoints)
    # the thesis' test: the tip ends at (-0.4, -0.5) (SPEC §5)
    np.testing.assert_allclose(s.arm.fk(p.goal), [-0.4, -0.5], atol=1e-4)
    with pytest.raises(twolink.CollisionError, match=r"^segment 0 from .* is blocked near"):
        twolink.check_path(cs, [[2.0, 0.5], [0.0, 0.5]])


def test_save_and_load(tmp_path, clutter, clutter_cs, clutter_rm, default_cs):
    f = tmp_path / "roadmap.json"
    clutter_rm.save(f)
    assert json.loads(f.read_text())["version"] >= 1
    back = twolink.Roadmap.load(f, clutter_cs)
    np.testing.assert_array_equal(back.nodes, clutter_rm.nodes)
    np.testing.assert_array_equal(back.edges, clutter_rm.edges)
    with pytest.raises(twolink.TwolinkError, match="different scene"):
        twolink.Roadmap.load(f, default_cs)
    with pytest.raises(FileNotFoundError):
        twolink.Roadmap.load(tmp_path / "none.json", clutter_cs)
    (tmp_path / "junk.json").write_text("{")
    with pytest.raises(twolink.TwolinkError, match="not a roadmap file"):
        twolink.Roadmap.load(tmp_path / "junk.json", clutter_cs)
    # a roadmap keeps the C-space it was loaded for: its queries cannot run on another scene's
    assert back.cspace is clutter_cs and clutter_rm.cspace is clutter_cs
    q = clutter.queries[0]
    a, b = back.query(q["start_rad"], q["goal_rad"]), clutter_rm.query(q["start_rad"], q["goal_rad"])
    np.testing.assert_array_equal(a.waypoints, b.waypoints)


def test_seed_defaults_to_the_scene_default(tmp_path, clutter, clutter_cs):
    # one default for every seed not given: a scene's [roadmap] seed default (prm's RoadmapSpec)
    default = twolink.Scene.from_str("").to_dict()["roadmap"]["seed"]
    assert twolink.Roadmap.build(clutter_cs, nodes=50).stats["seed"] == default
    # a roadmap file does not record the seed it was built from: a loaded roadmap's queries draw
    # from the default, as plan --roadmap's draw from the scene's seed, whatever the build's was
    built = twolink.Roadmap.build(clutter_cs, nodes=1000, seed=7)
    f = tmp_path / "roadmap.json"
    built.save(f)
    back = twolink.Roadmap.load(f, clutter_cs)
    assert (built.stats["seed"], back.stats["seed"]) == (7, default)
    q = clutter.queries[0]
    walk = dict(method="random-walk", shortcut=False, fallback="none")
    loaded = back.query(q["start_rad"], q["goal_rad"], **walk)
    assert loaded.source == "random-walk"
    same = built.query(q["start_rad"], q["goal_rad"], seed=default, **walk)
    np.testing.assert_array_equal(loaded.waypoints, same.waypoints)
    # (the build's own seed draws another walk: the default is what decided the one above)
    own = built.query(q["start_rad"], q["goal_rad"], **walk)
    assert own.waypoints.shape != loaded.waypoints.shape or not np.array_equal(own.waypoints, loaded.waypoints)


def test_build_parameters(clutter_cs):
    star = twolink.Roadmap.build(clutter_cs, nodes=300, connection="prm-star", joint_weights=[1.0, 0.5])
    assert star.stats["connection"] == "prm-star" and star.stats["nodes"] == 300
    with pytest.raises(ValueError, match="nodes: expected a positive integer, got 0"):
        twolink.Roadmap.build(clutter_cs, nodes=0)
    with pytest.raises(twolink.ParameterError, match="roadmap.nodes = 100000000 must be at most"):
        twolink.Roadmap.build(clutter_cs, nodes=10**8)
    with pytest.raises(twolink.ParameterError, match="joint_weights"):
        twolink.Roadmap.build(clutter_cs, joint_weights=[1.0, -1.0])
    with pytest.raises(ValueError, match="connection: unknown variant"):
        twolink.Roadmap.build(clutter_cs, connection="all")
    few = twolink.Roadmap.build(clutter_cs, nodes=50, max_draws=10)
    assert few.stats["nodes"] < 50 == few.stats["requested"]
