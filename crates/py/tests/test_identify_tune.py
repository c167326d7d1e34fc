"""twolink.step_test, twolink.identify and twolink.tune (issue 17), each against something
independent of the code under test: the lab preset's documented constants (docs/control.md), a
replay of the logged commands through `twolink.Pid`, step metrics computed here with numpy, and
the plant and gains each function writes, read back by the functions that consume them."""

import numpy as np
import pytest

import twolink

# The thesis' test path (SPEC §5), timed as the thesis did: each segment ends at rest, so each
# waypoint has a stuck phase and a slip for the breakaway fit.
TEST_PATH_DEG = [[0.0, 0.0], [60.0, -70.0], [-20.0, 50.0], [30.0, -20.0]]

# The lab plant's constants, per joint (crates/sim/src/params.rs, docs/control.md): drive gain
# (N·m per unit of command: 10 V / 3.14 · A/V · N·m/A), reflected rotor inertia, viscous and
# Coulomb friction, breakaway torque.
LAB_TRUTH = {
    "torque_per_unit_nm": (1.0, 1.3296),
    "rotor_inertia_kg_m2": (0.020, 0.010),
    "viscous_nm_s_rad": (0.37, 0.41),
    "coulomb_nm": (0.45, 0.052),
    "breakaway_nm": (0.61, 0.13),
}


def overshoot_and_settling(t_s, y, target, band=0.02):
    """Overshoot (% of the step) and the 2 % settling time of a step from 0 to `target`."""
    e = np.abs(y - target)
    over = max(0.0, (np.max(y * np.sign(target)) - abs(target)) / abs(target) * 100.0)
    outside = np.nonzero(e > band * abs(target))[0]
    settle = None if len(outside) and outside[-1] == len(y) - 1 else (t_s[outside[-1] + 1] if len(outside) else t_s[0])
    return over, settle


@pytest.fixture(scope="module")
def lab_run():
    traj = twolink.Trajectory(np.radians(TEST_PATH_DEG))
    return twolink.simulate(traj, plant="lab", gains="lab", seed=11)


def test_step_test_is_the_pid_on_the_plant():
    run = twolink.step_test(1, np.pi / 4, plant="ideal", gains="sim", duration_s=3.0)
    t = run["t_s"]
    assert len(t) == 3001
    np.testing.assert_allclose(np.diff(t), 1e-3, atol=1e-12)
    # the ideal plant measures exactly; the other joint's controller holds it at its start angle,
    # against the reaction of the step (which swings it off at first)
    np.testing.assert_array_equal(run["measured_rad"], run["true_rad"])
    assert np.max(np.abs(run["other_true_rad"])) > 0.1 and abs(run["other_true_rad"][-1]) < 0.01
    # the command is the sim preset's PID on (target, measured), replayed here sample by sample
    pid = twolink.Pid.preset("sim", 0)  # joint 1 (the preset counts from 0)
    replay = pid.steps(np.full(len(t), np.pi / 4), run["measured_rad"])["u"]
    np.testing.assert_allclose(run["command"], replay, rtol=1e-12, atol=1e-12)
    # no friction: within 1 % of the target after 3 s, and still closing in
    e = np.abs(run["true_rad"] - np.pi / 4)
    assert e[-1] < 0.01 * np.pi / 4 and e[-1] < e[2000]


def test_step_test_rejects_bad_arguments():
    with pytest.raises(ValueError, match="joint"):
        twolink.step_test(3, 1.0)
    with pytest.raises(ValueError, match="other"):
        twolink.step_test(1, 1.0, other="loose")
    with pytest.raises(ValueError, match="target_rad"):
        twolink.step_test(1, float("nan"))


def test_identify_recovers_the_lab_plant(lab_run):
    got = twolink.identify(lab_run)
    for j in range(2):
        joint = got["joints"][j]
        for name, truth in LAB_TRUTH.items():
            rel = abs(joint[name] - truth[j]) / truth[j]
            assert rel <= 0.10, f"joint {j + 1} {name}: {joint[name]} vs {truth[j]}"
        assert joint["slips"] >= 1 and joint["samples"] > 1000


def test_identify_reads_a_plan_csv_as_its_columns(tmp_path):
    summary = twolink.plan(twolink.Scene.default(), tmp_path, figures=False)
    assert summary["queries"][0]["found"]
    csv = tmp_path / "trajectory_0.csv"
    from_file = twolink.identify(csv)
    names = ["t_s", "q1_meas_rad", "q2_meas_rad", "cmd1", "cmd2"]
    data = np.genfromtxt(csv, delimiter=",", names=True)
    from_columns = twolink.identify({k: data[k] for k in names})
    assert from_file["joints"] == from_columns["joints"]
    with pytest.raises(twolink.ParameterError, match="^log: .*at least 1 s"):
        twolink.identify({k: data[k][:10] for k in names})


def test_the_identified_plant_behaves_as_the_true_one(lab_run):
    got = twolink.identify(lab_run)
    # the [plant] table is one `plan` accepts: a scene with it loads
    scene = twolink.Scene.from_str(got["plant_toml"])
    assert scene is not None
    # and the identified plant answers a step as the lab plant does
    for joint, target in [(1, np.pi / 4), (2, np.pi / 2)]:
        true = twolink.step_test(joint, target, plant="lab", gains="lab")
        ident = twolink.step_test(joint, target, plant=got["plant"], gains="lab")
        assert np.max(np.abs(true["true_rad"] - ident["true_rad"])) < 0.03 * target


def test_tune_meets_its_specs_on_the_lab_plant(tmp_path):
    report = twolink.tune("lab", out_dir=tmp_path)
    assert (tmp_path / "control.toml").read_text() == report["control_toml"]
    targets = {1: np.pi / 4, 2: np.pi / 2}
    settling = {1: 1.5, 2: 1.0}
    # the tuner's step test lasts 2.5 times the settling spec (at least 2 s)
    duration = {j: max(2.5 * settling[j], 2.0) for j in settling}
    for joint in report["joints"]:
        j = joint["joint"]
        # the step the tuner judged, rerun with the gains it wrote, and judged here
        run = twolink.step_test(j, targets[j], plant="lab", gains=tmp_path / "control.toml", duration_s=duration[j])
        over, settle = overshoot_and_settling(run["t_s"], run["measured_rad"], targets[j])
        assert over == pytest.approx(joint["tuned"]["overshoot_pct"], abs=0.05)
        assert settle == pytest.approx(joint["tuned"]["settling_time_2pct_s"], abs=2e-3)
        assert joint["meets_spec"] == (over <= 5.0 and settle is not None and settle <= settling[j])
        assert joint["meets_spec"], f"joint {j}: overshoot {over:.2f} %, settling {settle}"
        # the thesis' lab gains on both joints, on the same plant and step, as reported
        base = twolink.step_test(j, targets[j], plant="lab", gains="lab", duration_s=duration[j])
        base_over, base_settle = overshoot_and_settling(base["t_s"], base["measured_rad"], targets[j])
        assert base_over == pytest.approx(joint["thesis"]["overshoot_pct"], abs=0.05)
        reported = joint["thesis"]["settling_time_2pct_s"]
        assert (base_settle is None) == (reported is None)
        if reported is not None:
            assert base_settle == pytest.approx(reported, abs=2e-3)
        assert joint["thesis"]["overshoot_pct"] > 5.0  # what the tuning improves on
        assert joint["robust"] and joint["worst_case"]["metrics"]["overshoot_pct"] <= 10.0
