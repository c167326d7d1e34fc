"""twolink.simulate: the closed loop on the ideal and the lab plant, its columns, and the MCAP log
read back with the `mcap` package."""


import numpy as np
import pytest
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from mcap.reader import make_reader

import twolink

LAB_PATH = [[0.0, 0.0], [2 * np.pi / 3, -np.pi / 2]]  # the thesis' lab scenario (SPEC §6)


@pytest.fixture(scope="module")
def short():
    return twolink.Trajectory(LAB_PATH, duration_s=2.0)


def test_ideal_plant_follows_the_reference(short):
    run = twolink.simulate(short, plant="ideal", gains="sim")
    assert list(run)[:7] == ["t_s", "q1_rad", "qd1_rad_s", "qdd1_rad_s2", "q2_rad", "qd2_rad_s", "qdd2_rad_s2"]
    assert {"q1_meas_rad", "q1_true_rad", "e1_rad", "u1", "sat2", "tau2_nm", "tip_x_m", "tip_y_m"} <= set(run)
    n = len(run["t_s"])
    assert n == 2001 and all(len(v) == n for v in run.values())
    np.testing.assert_allclose(run["t_s"], np.arange(n) * 1e-3, atol=1e-12)
    # the reference columns are the trajectory's table (the run's times are k·step, the table's
    # k/rate: equal to the last bit or two)
    table = short.table()
    for k in table:
        np.testing.assert_allclose(run[k], table[k], rtol=0, atol=1e-9)
    # e = reference − true angle; the ideal plant measures exactly
    np.testing.assert_allclose(run["e1_rad"], run["q1_rad"] - run["q1_true_rad"], atol=1e-15)
    np.testing.assert_array_equal(run["q2_meas_rad"], run["q2_true_rad"])
    # the tip is FK of the true angles (the sim arm on the ideal plant)
    q = np.column_stack([run["q1_true_rad"], run["q2_true_rad"]])
    np.testing.assert_allclose(np.column_stack([run["tip_x_m"], run["tip_y_m"]]), twolink.Arm.sim().fk(q), atol=1e-12)
    # a 2 s move is too fast to follow closely; the thesis' 10 s one is followed within 0.1 rad
    slow = twolink.simulate(twolink.Trajectory(LAB_PATH), plant="ideal", gains="sim")
    assert np.abs(slow["e1_rad"]).max() < 0.1 and np.abs(slow["e2_rad"]).max() < 0.1


def test_lab_plant_is_seeded_and_quantised(short):
    a = twolink.simulate(short, seed=3)
    b = twolink.simulate(short, seed=3)
    c = twolink.simulate(short, seed=4)
    np.testing.assert_array_equal(a["q1_meas_rad"], b["q1_meas_rad"])
    assert not np.array_equal(a["q1_meas_rad"], c["q1_meas_rad"])
    # 22 800-count encoders zeroed at the start pose (0, 0): readings are whole counts
    counts = a["q1_meas_rad"] / (2 * np.pi / 22_800)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
    assert np.all(np.abs(a["u1"]) <= 3.14)  # the lab gains saturate at ±3.14
    slow = twolink.simulate(twolink.Trajectory(LAB_PATH))  # the lab arm, plant and gains
    assert np.abs(slow["e1_rad"]).max() < 0.05 and np.abs(slow["e2_rad"]).max() < 0.05
    ff = twolink.simulate(short, feedforward=True, seed=3)
    assert np.abs(ff["ff1_nm"]).max() > 0 and np.all(a["ff1_nm"] == 0)


def test_mcap_log_reads_back(tmp_path, short):
    path = tmp_path / "run.mcap"
    run = twolink.simulate(short, plant="lab", mcap_path=path)
    assert path.exists() and not (tmp_path / "run.mcap.partial").exists()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        counts = {}
        positions = []
        for _, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/joint_states":
                js = JointStates.FromString(message.data)
                assert [j.name for j in js.joints] == ["joint1", "joint2"]
                positions.append([j.position for j in js.joints])
    rows = len(run["t_s"])
    # the default rates: /control every 4th step, /joint_states and /tf every 10th (t = 0 included)
    assert counts["/control"] == -(-rows // 4)
    assert counts["/joint_states"] == counts["/tf"] == -(-rows // 10)
    assert summary.statistics.message_count == sum(counts.values())
    true = np.column_stack([run["q1_true_rad"], run["q2_true_rad"]])[::10]
    np.testing.assert_allclose(np.array(positions), true, atol=1e-12)


def test_simulate_errors(tmp_path, short):
    with pytest.raises(ValueError, match="plant: unknown variant `perfect`"):
        twolink.simulate(short, plant="perfect")
    with pytest.raises(FileNotFoundError):
        twolink.simulate(short, mcap_path=tmp_path / "no" / "such" / "dir" / "run.mcap")
    with pytest.raises(TypeError):
        twolink.simulate([[0, 0], [1, 1]])
