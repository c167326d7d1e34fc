"""twolink.Trajectory: the thesis' check values (SPEC §3), the quintic by numpy, the table's
columns, sampling, timing policies."""

import numpy as np
import pytest

import twolink
from conftest import quintic

# the thesis' test path (SPEC §5), its waypoints on 1° grid cells
THESIS = np.radians([[135.0, 90.0], [85.0, -135.0], [-137.0, 146.0], [-90.0, -90.0]])
COLUMNS = ["t_s", "q1_rad", "qd1_rad_s", "qdd1_rad_s2", "q2_rad", "qd2_rad_s", "qdd2_rad_s2"]


def test_thesis_check_values():
    traj = twolink.Trajectory(THESIS)
    np.testing.assert_array_equal(traj.segment_durations_s, [2.5, 2.5, 2.5])  # sumTime/4 each
    t = traj.table()
    assert list(t) == COLUMNS
    assert len(t["t_s"]) == traj.sample_count == 10_001
    k1, k2 = 1, 2  # rows t = 0.001 s and 0.002 s
    assert t["t_s"][k1] == pytest.approx(0.001) and t["t_s"][k2] == pytest.approx(0.002)
    # as the thesis prints them: angles and accelerations to 4 decimals, velocities to 5 digits
    for col, fmt, want in [
        ("q1_rad", ".4f", "2.3562"),
        ("qd1_rad_s", ".4e", "-1.6742e-06"),
        ("qdd1_rad_s2", ".4f", "-0.0033"),
        ("q2_rad", ".4f", "1.5708"),
        ("qd2_rad_s", ".4e", "-7.5338e-06"),
        ("qdd2_rad_s2", ".4f", "-0.0151"),
    ]:
        assert format(t[col][k1], fmt) == want, col
    assert f"{t['qd1_rad_s'][k2]:.4e}" == "-6.6913e-06"
    assert f"{t['qd2_rad_s'][k2]:.4e}" == "-3.0111e-05"


def test_table_is_the_quintic_per_segment():
    traj = twolink.Trajectory(THESIS, duration_s=8.0, timing="equal", rate_hz=500)
    t = traj.table()
    assert traj.duration_s == 8.0 and traj.rate_hz == 500 and traj.timing == "equal" and traj.profile == "quintic"
    np.testing.assert_allclose(np.diff(t["t_s"]), 1 / 500, atol=1e-12)
    bounds = np.concatenate([[0.0], np.cumsum(traj.segment_durations_s)])
    for k, (a, b) in enumerate(zip(THESIS[:-1], THESIS[1:])):
        rows = (t["t_s"] >= bounds[k]) & (t["t_s"] < bounds[k + 1])
        tt = t["t_s"][rows] - bounds[k]
        for j, (q, qd, qdd) in enumerate([("q1_rad", "qd1_rad_s", "qdd1_rad_s2"), ("q2_rad", "qd2_rad_s", "qdd2_rad_s2")]):
            want = quintic(a[j], b[j], bounds[k + 1] - bounds[k], tt)
            np.testing.assert_allclose(t[q][rows], want[0], atol=1e-12)
            np.testing.assert_allclose(t[qd][rows], want[1], atol=1e-11)
            np.testing.assert_allclose(t[qdd][rows], want[2], atol=1e-10)
    np.testing.assert_allclose([t["q1_rad"][-1], t["q2_rad"][-1]], THESIS[-1])


def test_sample_scalar_and_array():
    traj = twolink.Trajectory([[0.0, 0.0], [1.0, -1.0]])
    s = traj.sample(2.5)  # thesis timing: one segment of 5 s, mid-way
    np.testing.assert_allclose(s["q"], [0.5, -0.5])
    assert s["t_s"] == 2.5 and s["qd"].shape == (2,)
    many = traj.sample(np.array([-1.0, 0.0, 2.5, 7.0]))
    np.testing.assert_allclose(many["q"], [[0, 0], [0, 0], [0.5, -0.5], [1, -1]])
    assert many["qdd"].shape == (4, 2)
    assert traj.motion_end_s == 5.0
    np.testing.assert_array_equal(traj.waypoints, [[0, 0], [1, -1]])


def test_linear_profile_and_limits_timing():
    lin = twolink.Trajectory([[0, 0], [1, 2]], profile="linear", timing="equal", duration_s=1.0, rate_hz=10)
    t = lin.table()
    np.testing.assert_allclose(t["q1_rad"], np.linspace(0, 1, 11), atol=1e-12)
    np.testing.assert_allclose(t["qd2_rad_s"][1:-1], 2.0)
    lim = twolink.Trajectory([[0, 0], [1, 0.5]], timing="limits", max_velocity_rad_s=[1.0, 1.0], max_acceleration_rad_s2=[2.0, 2.0])
    # the quintic's time for the slower joint: max(15Δ/(8v), sqrt((10/√3)Δ/a))
    want = max(15 / 8, np.sqrt(10 / np.sqrt(3) / 2.0))
    assert lim.duration_s == pytest.approx(want)
    t = lim.table()
    assert np.abs(t["qd1_rad_s"]).max() <= 1.0 + 1e-9 and np.abs(t["qdd1_rad_s2"]).max() <= 2.0 + 1e-9


def test_from_a_path_and_the_torques(clutter, clutter_cs, clutter_rm):
    q = clutter.queries[0]
    p = clutter_rm.query(q["start_rad"], q["goal_rad"])
    traj = twolink.Trajectory(p)
    np.testing.assert_array_equal(traj.waypoints, p.waypoints)
    tau = traj.torque(clutter.arm)
    t = traj.table()
    arm = clutter.arm
    k = np.array([0, 1234, 5000, 9999])
    qq = np.column_stack([t["q1_rad"], t["q2_rad"]])[k]
    qd = np.column_stack([t["qd1_rad_s"], t["qd2_rad_s"]])[k]
    qdd = np.column_stack([t["qdd1_rad_s2"], t["qdd2_rad_s2"]])[k]
    np.testing.assert_allclose(np.column_stack([tau["tau1_nm"], tau["tau2_nm"]])[k], arm.inverse_dynamics(qq, qd, qdd), atol=1e-12)


def test_bad_trajectories():
    with pytest.raises(twolink.ParameterError, match="at least 2 waypoints"):
        twolink.Trajectory([[0.0, 0.0]])
    with pytest.raises(ValueError, match="waypoints: expected an array of shape \\(n, 2\\)"):
        twolink.Trajectory([0.0, 0.0])
    with pytest.raises(twolink.ParameterError, match="trajectory.duration_s = -1 is out of range: must be positive"):
        twolink.Trajectory([[0, 0], [1, 1]], duration_s=-1)
    with pytest.raises(twolink.ParameterError, match="required when timing"):
        twolink.Trajectory([[0, 0], [1, 1]], timing="limits")
    with pytest.raises(ValueError, match="profile: unknown variant `cubic`"):
        twolink.Trajectory([[0, 0], [1, 1]], profile="cubic")
