"""Reads a twolink-sim MCAP log back with the Python `mcap` package.

The log is written by the Rust example `write_log` (crates/sim/examples/write_log.rs): the
thesis' lab path on the lab plant, 2 s of simulated time at 1 kHz, into pytest's tmp_path. The
test runs the debug build `cargo test` made of the example (`cargo test --no-run` at the
workspace root first, a no-op after `cargo test`): `cargo run -p twolink-sim --example` would
resolve the dependencies' features for twolink-sim alone and compile the tree again.
"""

import json
import os
import pathlib
import subprocess

import pytest
from mcap.reader import make_reader

REPO = pathlib.Path(__file__).resolve().parents[4]
DURATION_S = 2.0
ROWS = int(DURATION_S * 1000) + 1  # t = 0 .. 2 s inclusive

EXPECTED = {
    "/joint_states": ("twolink.JointState", ROWS),
    "/joint_states/measured": ("twolink.JointState", ROWS),
    "/reference": ("twolink.JointReference", ROWS),
    "/pid": ("twolink.PidState", ROWS),
    "/tip": ("twolink.TipPosition", ROWS),
    "/tf": ("foxglove.FrameTransforms", ROWS // 10 + 1),
    "/arm": ("foxglove.SceneUpdate", ROWS // 100 + 1 + 1),  # 10 Hz + the reference path
}


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    path = tmp_path_factory.mktemp("mcap") / "run_0.mcap"
    subprocess.run(["cargo", "test", "--quiet", "--locked", "--no-run"], cwd=REPO, check=True)
    write_log = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "debug" / "examples" / "write_log"
    out = subprocess.run(
        [write_log, str(path), str(DURATION_S)],
        cwd=REPO,
        check=True,
        capture_output=True,
        text=True,
    )
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert not path.with_name("run_0.mcap.partial").exists()
    return path, report


def read_all(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        messages = [(schema, channel, message) for schema, channel, message in reader.iter_messages()]
    return summary, messages


def test_channels_and_schemas(log):
    path, _ = log
    summary, _ = read_all(path)
    topics = {c.topic: c for c in summary.channels.values()}
    assert set(topics) == set(EXPECTED)
    for topic, (schema_name, _) in EXPECTED.items():
        channel = topics[topic]
        assert channel.message_encoding == "json"
        schema = summary.schemas[channel.schema_id]
        assert schema.name == schema_name
        assert schema.encoding == "jsonschema"
        assert json.loads(schema.data)["title"] == schema_name


def test_message_counts(log):
    path, report = log
    summary, messages = read_all(path)
    counts = {}
    for _, channel, _ in messages:
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert counts == {t: n for t, (_, n) in EXPECTED.items()}
    assert counts == report["messages"]
    assert summary.statistics.message_count == sum(counts.values())


def test_log_times_are_simulated_nanoseconds_and_monotonic(log):
    path, _ = log
    _, messages = read_all(path)
    last = {}
    for _, channel, message in messages:
        t = message.log_time
        prev = last.get(channel.topic)
        if prev is not None:
            # /arm carries the reference path and the first arm scene both at t = 0
            assert t > prev or (channel.topic == "/arm" and t == prev)
        last[channel.topic] = t
    assert last["/joint_states"] == int(DURATION_S * 1e9)
    times = [m.log_time for _, c, m in messages if c.topic == "/joint_states"]
    assert times[:3] == [0, 1_000_000, 2_000_000]


def test_payloads_decode(log):
    path, _ = log
    _, messages = read_all(path)
    first = {}
    for _, channel, message in messages:
        first.setdefault(channel.topic, json.loads(message.data))
    js = first["/joint_states"]
    assert js["name"] == ["joint1", "joint2"]
    assert js["timestamp"] == {"sec": 0, "nsec": 0}
    assert len(js["position"]) == len(js["velocity"]) == len(js["effort"]) == 2
    pid = first["/pid"]
    assert set(pid) >= {"p", "i", "d", "output", "saturated", "controlled"}
    tf = first["/tf"]["transforms"]
    assert [(t["parent_frame_id"], t["child_frame_id"]) for t in tf] == [
        ("world", "link1"),
        ("link1", "link2"),
        ("link2", "tip"),
    ]
    q = tf[0]["rotation"]
    assert abs(q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2 - 1.0) < 1e-12
