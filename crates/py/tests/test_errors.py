"""Bad arguments: a wrong type is a TypeError, a wrong shape, NaN/inf or an unknown name a
ValueError, each naming the argument and what was expected; never a panic."""

import numpy as np
import pytest

import twolink


@pytest.fixture(scope="module")
def arm():
    return twolink.Arm.sim()


@pytest.mark.parametrize(
    "q,exc,message",
    [
        ([0.0, 0.0, 0.0], ValueError, r"q: expected an array of shape \(2,\) or \(n, 2\), got shape \(3,\)"),
        (np.zeros((2, 3)), ValueError, r"got shape \(2, 3\)"),
        (np.zeros((1, 2, 2)), ValueError, r"got shape \(1, 2, 2\)"),
        (1.5, ValueError, r"got shape \(\)"),
        ([float("nan"), 0.0], ValueError, r"q: expected an array of shape \(2,\) or \(n, 2\) of finite numbers, got nan at flat index 0"),
        ([[0.0, 0.0], [0.0, float("inf")]], ValueError, "got inf at flat index 3"),
        (None, TypeError, "q: expected an array of shape .*, got NoneType"),
        ({"q1": 0.0}, TypeError, "q: expected an array of shape .*, got dict"),
        (np.array([1 + 1j, 0]), TypeError, "q: expected .* of real numbers, got an array of dtype complex128"),
        (np.array(["a", "b"]), TypeError, "dtype <U1"),
        (np.array([True, False]), TypeError, "dtype bool"),
        (["a", "b"], ValueError, "q: expected an array of shape"),
        ([[0.0, 1.0], [2.0]], ValueError, "q: expected an array of shape"),
        ([2**2000, 0], ValueError, "q: expected"),
    ],
)
def test_bad_configurations(arm, q, exc, message):
    with pytest.raises(exc, match=message):
        arm.fk(q)


def test_accepted_array_forms(arm):
    want = arm.fk(np.array([0.5, -0.5]))
    for q in ([0.5, -0.5], (0.5, -0.5), np.array([0.5, -0.5], dtype=np.float32).astype(np.float64), np.float64([0.5, -0.5])):
        np.testing.assert_array_equal(arm.fk(q), want)
    np.testing.assert_array_equal(arm.fk(np.array([1, 2], dtype=np.int8)), arm.fk([1.0, 2.0]))
    np.testing.assert_array_equal(arm.fk(np.array([1, 2], dtype=np.uint64)), arm.fk([1.0, 2.0]))
    a = np.zeros((4, 2))[::2]  # not contiguous
    np.testing.assert_array_equal(arm.fk(a), arm.fk(np.zeros((2, 2))))
    np.testing.assert_array_equal(arm.fk(np.asfortranarray(np.ones((3, 2)))), arm.fk(np.ones((3, 2))))


def test_bad_numbers_and_names(clutter_cs, clutter_rm):
    cs, rm = clutter_cs, clutter_rm
    with pytest.raises(ValueError, match="nodes: expected a positive integer, got -3"):
        twolink.Roadmap.build(cs, nodes=-3)
    with pytest.raises(ValueError, match="seed: expected a non-negative integer below 2\\*\\*64"):
        twolink.Roadmap.build(cs, nodes=10, seed=2**80)
    with pytest.raises(TypeError, match="nodes: expected an integer, got float"):
        twolink.Roadmap.build(cs, nodes=10.5)
    with pytest.raises(TypeError, match="nodes: expected an integer, got bool"):
        twolink.Roadmap.build(cs, nodes=True)
    with pytest.raises(ValueError, match="method: unknown variant `dfs`, expected one of `astar`, `random-walk`, `grid`"):
        rm.query([0, 0], [1, 1], method="dfs")
    with pytest.raises(ValueError, match="goal: expected an array of shape \\(2,\\), got shape \\(3, 2\\)"):
        rm.query([0, 0], np.zeros((3, 2)))
    with pytest.raises(TypeError):
        rm.query([0, 0], [1, 1], shortcut="yes")
    with pytest.raises(TypeError, match="t_s: expected a real number, got str"):
        twolink.Trajectory([[0, 0], [1, 1]]).sample("1.0")
    with pytest.raises(ValueError, match="t_s: expected a finite number, got nan"):
        twolink.Trajectory([[0, 0], [1, 1]]).sample(float("nan"))
    with pytest.raises(ValueError, match="duration_s: expected a real number within the range of a float"):
        twolink.Trajectory([[0, 0], [1, 1]], duration_s=10**400)
    with pytest.raises(ValueError, match="b: expected the shape of a"):
        cs.segment_free(np.zeros((3, 2)), np.zeros((2, 2)))
    with pytest.raises(TypeError, match="path: expected a path"):
        twolink.Scene.from_toml(3)
    with pytest.raises(TypeError):
        twolink.Roadmap.build("not a cspace")


def test_panics_never_cross(clutter_cs):
    # a grid beyond the crates' limit is refused with a message, not a crash or a hang
    tiny = twolink.Scene(resolution_deg=1e-6)
    with pytest.raises(twolink.ParameterError, match="cspace.resolution_deg = 0.000001 would need"):
        tiny.cspace()
