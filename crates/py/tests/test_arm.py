"""twolink.Arm against numpy: FK by hand, IK both branches and the limits, the Jacobian by finite
differences, the dynamics from the brick masses."""

import numpy as np
import pytest

import twolink
from conftest import elbow, fk

RNG = np.random.default_rng(8)
LIM = np.radians(175.0)


@pytest.mark.parametrize("name,a1,a2", [("sim", 0.5, 0.4), ("lab", 0.45, 0.3)])
def test_presets(name, a1, a2):
    arm = twolink.Arm.preset(name)
    assert arm == getattr(twolink.Arm, name)() == twolink.Arm(name)
    np.testing.assert_array_equal(arm.link_lengths_m, [a1, a2])
    np.testing.assert_allclose(arm.joint_limits_rad, [[-LIM, LIM], [-LIM, LIM]], rtol=0, atol=1e-15)
    assert arm.reach_m == pytest.approx((a1 - a2, a1 + a2))
    assert twolink.Arm.preset("real") == twolink.Arm.lab()


def test_fk_by_hand_one_and_batch():
    arm = twolink.Arm.sim()
    q = RNG.uniform(-LIM, LIM, size=(500, 2))
    np.testing.assert_allclose(arm.fk(q), fk(0.5, 0.4, q), rtol=0, atol=1e-14)
    np.testing.assert_allclose(arm.elbow(q), elbow(0.5, q), rtol=0, atol=1e-14)
    one = arm.fk(q[0])
    assert one.shape == (2,)
    np.testing.assert_allclose(one, fk(0.5, 0.4, q[0])[0], rtol=0, atol=1e-14)
    # lists, tuples and integer arrays are accepted
    np.testing.assert_allclose(arm.fk([0, 0]), [0.9, 0.0])
    np.testing.assert_allclose(arm.fk((0.0, np.pi / 2)), [0.5, 0.4], atol=1e-15)
    np.testing.assert_allclose(arm.fk(np.zeros((3, 2), dtype=np.int32)), [[0.9, 0.0]] * 3)
    assert arm.fk(np.zeros((0, 2))).shape == (0, 2)


def test_ik_gives_both_branches_inside_the_limits():
    arm = twolink.Arm.sim()
    for q in RNG.uniform(-LIM, LIM, size=(300, 2)):
        xy = fk(0.5, 0.4, q)[0]
        sols = arm.ik(xy)
        assert sols.shape[1] == 2 and 1 <= len(sols) <= 2
        np.testing.assert_allclose(fk(0.5, 0.4, sols), np.tile(xy, (len(sols), 1)), atol=1e-9)
        assert np.all(np.abs(sols) <= LIM + 1e-12)
        assert np.any(np.all(np.abs(sols - q) < 1e-7, axis=1)), "the configuration itself is a solution"
        if len(sols) == 2:
            assert sols[0, 1] > 0 > sols[1, 1]
        closest = arm.ik_closest(xy, q)
        np.testing.assert_allclose(closest, q, atol=1e-7)


def test_ik_edge_cases():
    arm = twolink.Arm.sim()
    assert arm.ik([1.2, 0.0]).shape == (0, 2)
    assert arm.ik([0.05, 0.0]).shape == (0, 2)  # inside the inner circle |a1 - a2| = 0.1
    sols = arm.ik([0.9, 0.0])  # the outer circle: one solution
    np.testing.assert_allclose(sols, [[0.0, 0.0]], atol=1e-7)
    # a point whose only solutions need q1 ≈ ±180°, beyond the ±175° limits
    assert arm.ik([-0.9, 0.0]).shape == (0, 2)
    with pytest.raises(twolink.UnreachableError, match="beyond the joint limits"):
        arm.ik_closest([-0.9, 0.0], [0.0, 0.0])
    with pytest.raises(twolink.UnreachableError, match="outside the reachable annulus"):
        arm.ik_closest([1.2, 0.0], [0.0, 0.0])


def test_within_limits():
    arm = twolink.Arm.lab()
    assert arm.within_limits([0.0, 3.0]) is True
    assert arm.within_limits([0.0, 3.1]) is False
    np.testing.assert_array_equal(arm.within_limits([[0, 0], [3.1, 0]]), [True, False])


def test_jacobian_matches_finite_differences():
    arm = twolink.Arm.lab()
    h = 1e-6
    for q in RNG.uniform(-3, 3, size=(20, 2)):
        j = arm.jacobian(q)
        num = np.column_stack([(arm.fk(q + h * e) - arm.fk(q - h * e)) / (2 * h) for e in np.eye(2)])
        np.testing.assert_allclose(j, num, atol=1e-8)


def brick(length, width, overhang, height, density):
    long = length + overhang
    m = density * width * long * height
    return m, 0.5 * (length - overhang), m * (long**2 + width**2) / 12


def test_dynamics_from_the_brick_masses():
    # the sim preset: 10 × 10 cm bricks at 1000 kg/m³, no overhang (SPEC §1)
    arm = twolink.Arm.sim()
    (m1, c1, i1), (m2, c2, i2) = brick(0.5, 0.1, 0, 0.1, 1000), brick(0.4, 0.1, 0, 0.1, 1000)
    np.testing.assert_allclose(arm.link_masses_kg, [m1, m2])
    a1 = 0.5
    p1 = i1 + m1 * c1**2 + i2 + m2 * (a1**2 + c2**2)
    p2, p3 = m2 * a1 * c2, i2 + m2 * c2**2
    for q, qd, qdd in RNG.uniform(-2, 2, size=(20, 3, 2)):
        c, s = np.cos(q[1]), np.sin(q[1])
        m = np.array([[p1 + 2 * p2 * c, p3 + p2 * c], [p3 + p2 * c, p3]])
        np.testing.assert_allclose(arm.mass_matrix(q), m, rtol=1e-12)
        h = -p2 * s
        cor = np.array([h * (2 * qd[0] * qd[1] + qd[1] ** 2), -h * qd[0] ** 2])
        tau = arm.inverse_dynamics(q, qd, qdd)
        np.testing.assert_allclose(tau, m @ qdd + cor, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(arm.forward_dynamics(q, qd, tau), qdd, atol=1e-9)
    batch = RNG.uniform(-1, 1, size=(3, 7, 2))
    assert arm.inverse_dynamics(*batch).shape == (7, 2)
    with pytest.raises(ValueError, match="qd: expected the shape of q"):
        arm.inverse_dynamics(batch[0], batch[1][:3], batch[2])


def test_custom_arm_and_its_errors():
    arm = twolink.Arm("lab", link_widths_m=[0.1, 0.1], joint_limits_deg=[[-90, 90], [-120, 120]])
    np.testing.assert_array_equal(arm.link_widths_m, [0.1, 0.1])
    np.testing.assert_allclose(arm.joint_limits_rad, np.radians([[-90, 90], [-120, 120]]))
    assert arm != twolink.Arm.lab()
    with pytest.raises(twolink.ParameterError, match=r"link_lengths_m\[1\] = -0.4 is out of range"):
        twolink.Arm(link_lengths_m=[0.5, -0.4])
    with pytest.raises(ValueError, match="preset: unknown variant `robot`"):
        twolink.Arm("robot")
    with pytest.raises(twolink.ParameterError, match="lower limit"):
        twolink.Arm(joint_limits_deg=[[10, -10], [-90, 90]])
