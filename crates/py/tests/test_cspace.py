"""twolink.Scene and twolink.CSpace: the free mask against is_free at random cells, is_free_exact
against a numpy model of the link bricks, the certified grid's promise, segment_free, explain."""

import numpy as np
import pytest

import twolink
from conftest import SCENES, free_exact_model

RNG = np.random.default_rng(4)
LO = np.radians(-175.0)


def cell_center(cs, i, j):
    return LO + cs.resolution_rad * np.array([i, j], dtype=float)


def test_shape_and_the_mask_against_is_free_at_random_cells(clutter_cs):
    cs = clutter_cs
    assert cs.shape == (351, 351)
    assert cs.resolution_rad == pytest.approx(np.radians(1.0))
    mask = cs.free_mask()
    assert mask.dtype == np.bool_ and mask.shape == (351, 351)
    assert mask.mean() == pytest.approx(cs.free_fraction, abs=1e-15)
    assert mask.sum() == cs.free_count
    cells = RNG.integers(0, 351, size=(2000, 2))
    q = np.array([cell_center(cs, i, j) for i, j in cells])
    np.testing.assert_array_equal(cs.is_free(q), mask[cells[:, 0], cells[:, 1]])
    # row ↔ q1: a point inside a cell (within Δ/2 of its centre) answers as that cell (cells on the
    # border reach beyond the joint limits, where nothing is free)
    inner = np.all((cells > 0) & (cells < 350), axis=1)
    cells, q = cells[inner], q[inner]
    jitter = q + RNG.uniform(-0.45, 0.45, size=q.shape) * cs.resolution_rad
    np.testing.assert_array_equal(cs.is_free(jitter), mask[cells[:, 0], cells[:, 1]])
    i, j = cells[0]
    assert cs.cell_of(q[0]) == (i, j)
    np.testing.assert_allclose(cs.center(int(i), int(j)), q[0], atol=1e-12)
    assert cs.is_free([3.1, 0.0]) is False  # beyond the ±175° limits
    assert cs.cell_of([3.1, 0.0]) is None


@pytest.mark.parametrize("scene", ["clutter.toml", "lab_bottle.toml", "thesis-boxes.toml"])
def test_is_free_exact_against_a_numpy_model_of_the_link_bricks(scene):
    s = twolink.Scene.from_toml(SCENES / scene)
    cs = s.cspace()
    q = RNG.uniform(-np.pi, np.pi, size=(1500, 2)) * 175 / 180
    got = cs.is_free_exact(q)
    want = np.array([free_exact_model(s.arm, s.obstacles, s.margin_m, x) for x in q])
    np.testing.assert_array_equal(got, want)
    assert 0.05 < got.mean() < 0.99, "the sample sees both answers"
    # the certified grid: a free cell is free by the exact geometry
    assert np.all(got[cs.is_free(q)])
    assert cs.certified


def test_explain_names_link_and_obstacle(clutter, clutter_cs):
    cs = clutter_cs
    q = RNG.uniform(-3, 3, size=(400, 2))
    for x, free in zip(q, cs.is_free_exact(q)):
        lines = cs.explain(x)
        assert (lines == []) == bool(free)
        for line in lines:
            assert line.startswith(("link 1 hits obstacles[", "link 2 hits obstacles["))
    # the arm straight out along x lies across c0 (0.4777, 0.1478), r 0.03? It passes below:
    names = [o.name for o in clutter.obstacles]
    hit = next(x for x, f in zip(q, cs.is_free_exact(q)) if not f)
    idx = int(cs.explain(hit)[0].split("obstacles[")[1].split("]")[0])
    assert f'"{names[idx]}"' in cs.explain(hit)[0]
    assert cs.clearance(hit) == 0.0
    free = next(x for x, f in zip(q, cs.is_free_exact(q)) if f)
    assert cs.clearance(free) > 0.0


def test_segment_free_is_the_supercover_of_free_cells(clutter_cs):
    cs = clutter_cs
    mask = cs.free_mask()
    a = RNG.uniform(-3, 3, size=(300, 2))
    b = a + RNG.uniform(-0.3, 0.3, size=a.shape)
    got = cs.segment_free(a, b)
    assert got.shape == (300,) and 0 < got.mean() < 1
    for x, y, g in zip(a, b, got):
        assert cs.segment_free(x, y) is bool(g)
        # a free segment: every sample along it lies in a free cell
        if g:
            t = np.linspace(0, 1, 200)[:, None]
            assert np.all(cs.is_free(x + t * (y - x)))
        # a segment with an end in a blocked cell is not free
        if not (cs.is_free(x) and cs.is_free(y)):
            assert not g
    assert mask.any()


def test_scene_built_in_code_matches_the_file():
    arm = twolink.Arm.sim()
    obstacles = [
        twolink.Obstacle.circle([0.45, 0.10], 0.04, name="bottle"),
        twolink.Obstacle.rect([0.0, 0.55], [0.30, 0.05], angle_deg=10.0),
        twolink.Obstacle.polygon([[0.3, -0.4], [0.5, -0.4], [0.4, -0.25]]),
        twolink.Obstacle.joint_box([0.5, -0.5], [1.0, 0.5]),
        twolink.Obstacle.taught_circle([[0.10, 1.20], [0.25, 1.00], [0.18, 0.80]]),
    ]
    s = twolink.Scene(arm=arm, obstacles=obstacles, resolution_deg=2.0, margin_m=0.01)
    assert s.arm == arm and s.obstacles == obstacles
    assert (s.resolution_deg, s.margin_m, s.collision, s.certified) == (2.0, 0.01, "full-link", True)
    again = twolink.Scene.from_str(s.to_toml())
    assert again.obstacles == obstacles
    a, b = s.cspace(), again.cspace()
    assert a.shape == (176, 176)
    assert a.fingerprint == b.fingerprint
    np.testing.assert_array_equal(a.free_mask(), b.free_mask())
    d = s.to_dict()
    assert d["cspace"]["resolution_deg"] == 2.0 and d["obstacles"][0] == obstacles[0].to_dict()
    assert obstacles[0].to_dict() == {"kind": "circle", "name": "bottle", "center_m": [0.45, 0.1], "radius_m": 0.04}
    assert (obstacles[3].kind, obstacles[0].name, obstacles[1].name) == ("joint-box", "bottle", None)


def test_collision_modes_and_the_default_scene(default_scene, default_cs):
    assert default_scene.arm == twolink.Arm.lab()
    assert default_cs.margin_m == 0.02 and default_cs.collision == "full-link"
    q = default_scene.queries[0]
    assert q["name"] == "around the bottle"
    np.testing.assert_allclose(q["goal_rad"], [2 * np.pi / 3, -np.pi / 2])
    assert q["goal_xy_m"] is None and q["waypoints_rad"] is None
    tip = twolink.Scene(obstacles=[twolink.Obstacle.circle([0.6, 0.0], 0.05)], collision="tip").cspace()
    full = twolink.Scene(obstacles=[twolink.Obstacle.circle([0.6, 0.0], 0.05)]).cspace()
    assert tip.collision == "tip"
    # the tip avoids what the links hit: the full-link grid blocks more (SPEC §4)
    assert full.free_fraction < tip.free_fraction
    assert not np.any(full.free_mask() & ~tip.free_mask())


def test_scene_errors_name_file_line_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[arm]\nlink_lengths_m = [0.5, -0.4]\n")
    with pytest.raises(twolink.SceneError) as e:
        twolink.Scene.from_toml(bad)
    assert str(e.value) == f"{bad}:2:24: arm.link_lengths_m[1] = -0.4 is out of range: must be positive"
    assert (e.value.path, e.value.line, e.value.column, e.value.field) == (str(bad), 2, 24, "arm.link_lengths_m[1]")
    with pytest.raises(FileNotFoundError) as e:
        twolink.Scene.from_toml(tmp_path / "missing.toml")
    assert e.value.filename == str(tmp_path / "missing.toml")
    with pytest.raises(twolink.SceneError, match="unknown field `nodez`"):
        twolink.Scene.from_str("[roadmap]\nnodez = 3\n")
    with pytest.raises(twolink.SceneError) as e:
        twolink.Scene(obstacles=[twolink.Obstacle.taught_circle([[0, 0], [0, 0], [0, 0]])])
    assert e.value.field == "obstacles[0].joints_rad" and e.value.line is None
    assert "collinear" in str(e.value)
    with pytest.raises(twolink.SceneError, match="resolution_deg"):
        twolink.Scene(resolution_deg=-1.0)
    with pytest.raises(ValueError, match="collision: unknown variant `links`"):
        twolink.Scene(collision="links")
    with pytest.raises(TypeError, match="obstacles"):
        twolink.Scene(obstacles=[1, 2])


def test_obstacle_constructors_check_their_numbers():
    with pytest.raises(twolink.ParameterError, match="^radius_m = -1 must be positive$"):
        twolink.Obstacle.circle([0, 0], -1)
    with pytest.raises(twolink.ParameterError, match=r"size_m\[1\] = 0 must be positive"):
        twolink.Obstacle.rect([0, 0], [1, 0])
    with pytest.raises(twolink.ParameterError, match=r"max_rad\[0\]"):
        twolink.Obstacle.joint_box([1, 0], [0, 1])
    with pytest.raises(twolink.ParameterError):
        twolink.Obstacle.polygon([[0, 0], [1, 1], [1, 0], [0, 1]])  # a bow tie
    with pytest.raises(ValueError, match="joints_rad: expected three joint readings"):
        twolink.Obstacle.taught_circle([[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="center_m: expected an array of shape"):
        twolink.Obstacle.circle([0, 0, 0], 1)
    with pytest.raises(ValueError, match="radius_m: expected a finite number, got nan"):
        twolink.Obstacle.circle([0, 0], float("nan"))
