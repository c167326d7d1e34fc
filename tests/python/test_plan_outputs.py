"""Reads the outputs of the `plan` binary with the tools their users have: numpy for cspace.npy
and the CSVs, the `mcap` package for the run logs.

The test runs the debug `plan` binary on the committed thesis scene, whose second query is the
thesis' own path given by hand, into pytest's tmp_path. It takes the binary `cargo test` built
(`cargo test --no-run` first, a no-op after `cargo test`): `cargo run --bin plan` would resolve
the dependencies' features without the dev-dependencies and compile the whole tree again.
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from mcap.reader import make_reader

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "out"
    subprocess.run(["cargo", "test", "--quiet", "--locked", "--no-run"], cwd=REPO, check=True)
    plan = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "debug" / "plan"
    subprocess.run(
        [plan, "scenes/thesis-boxes.toml", "--out", str(out), "--no-svg", "--quiet"],
        cwd=REPO,
        check=True,
    )
    return out


@pytest.fixture(scope="module")
def summary(out):
    return json.loads((out / "summary.json").read_text())


def test_cspace_npy_is_a_uint8_grid_matching_the_summary(out, summary):
    grid = np.load(out / "cspace.npy")
    assert grid.dtype == np.uint8
    assert list(grid.shape) == summary["cspace"]["shape"] == [351, 351]
    assert set(np.unique(grid)) <= {0, 1}
    assert abs(grid.mean() - summary["cspace"]["free_fraction"]) < 1e-12
    # the "upper" box covers q1 in [0.2, 1.3] rad, q2 in [0, 1.5] rad: (0.6, 1.2) is blocked, row ↔ q1
    lo, step = np.radians(-175.0), np.radians(1.0)
    i, j = round((0.6 - lo) / step), round((1.2 - lo) / step)
    assert grid[i, j] == 0
    assert grid[round((-2.5 - lo) / step), round((0.0 - lo) / step)] == 1


def test_trajectory_csv_has_the_fixed_columns_then_the_run(out, summary):
    q = summary["queries"][1]
    assert q["found"] and q["kind"] == "waypoints_rad"
    path = out / "trajectory_1.csv"
    header = path.read_text().splitlines()[0].split(",")
    assert header[:7] == ["t_s", "q1_rad", "qd1_rad_s", "qdd1_rad_s2", "q2_rad", "qd2_rad_s", "qdd2_rad_s2"]
    assert "q1_meas_rad" in header and "u1" in header
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (q["trajectory"]["samples"], len(header))
    assert np.allclose(np.diff(data[:, 0]), 0.001)
    # the reference ends at the goal and the run's error column is reference − true angle
    assert np.allclose(data[-1, [1, 4]], q["waypoints_rad"][-1])
    e1 = header.index("e1_rad")
    assert np.allclose(data[:, 1] - data[:, header.index("q1_true_rad")], data[:, e1])
    assert abs(np.abs(data[:, e1]).max() - q["run"]["max_abs_error_rad"][0]) < 1e-12


def test_run_log_reads_back(out, summary):
    samples = summary["queries"][1]["trajectory"]["samples"]
    counts = {}
    with open(out / "run_1.mcap", "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/joint_states" and counts[channel.topic] == 1:
                assert schema.name == "foxglove.JointStates"
                assert len(JointStates.FromString(message.data).joints) == 2
    # the default rates: /control every 4th step, /joint_states and /tf every 10th (t = 0 included)
    assert counts["/control"] == -(-samples // 4)
    assert counts["/joint_states"] == counts["/tf"] == -(-samples // 10)
    assert {"/arm", "/scene", "/tip_paths", "/cspace", "/cspace/marks"} <= counts.keys()
