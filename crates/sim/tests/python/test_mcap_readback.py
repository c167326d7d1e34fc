"""Reads twolink's MCAP run logs back with the Python `mcap` package, decoding every message
through the official Foxglove schemas (`foxglove-schemas-protobuf`) and the derived one through
the schema in the file (`mcap-protobuf-support`).

Two logs, both from binaries `cargo test` built (`cargo test --no-run` at the workspace root
first, a no-op after `cargo test`: `cargo run` would resolve the dependencies' features for one
package alone and compile the tree again):
- the Rust example `write_log` (crates/sim/examples/write_log.rs): the thesis' lab path on the lab
  plant, 2 s of simulated time at 1 kHz, the arm alone;
- the debug `plan` binary on scenes/shapes.toml (one obstacle of each kind), its first query:
  the obstacles, the C-space image and the scene metadata, checked against the scene file.
"""

import json
import math
import os
import pathlib
import subprocess
import tomllib

import pytest
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.ImageAnnotations_pb2 import ImageAnnotations
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

REPO = pathlib.Path(__file__).resolve().parents[4]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / "debug"
DURATION_S = 2.0
ROWS = int(DURATION_S * 1000) + 1  # t = 0 .. 2 s inclusive
# the default LogOptions: /control every 4 steps, /joint_states and /tf every 10, the trails every 100
SIGNALS_EVERY, FRAMES_EVERY, SCENE_EVERY = 4, 10, 100


def every(n):
    """Messages of a topic written on steps 0, n, 2n, ... of ROWS steps."""
    return -(-ROWS // n)


OFFICIAL = {
    "foxglove.JointStates": JointStates,
    "foxglove.FrameTransforms": FrameTransforms,
    "foxglove.SceneUpdate": SceneUpdate,
    "foxglove.RawImage": RawImage,
    "foxglove.ImageAnnotations": ImageAnnotations,
}

# topic: (schema, messages in the 2 s log of the arm alone)
EXPECTED = {
    "/control": ("controlstate.ControlState", every(SIGNALS_EVERY)),
    "/joint_states": ("foxglove.JointStates", every(FRAMES_EVERY)),
    "/tf": ("foxglove.FrameTransforms", every(FRAMES_EVERY)),
    "/arm": ("foxglove.SceneUpdate", 1),
    "/scene": ("foxglove.SceneUpdate", 2),  # the reach annulus, then the reference tip path
    "/tip_paths": ("foxglove.SceneUpdate", every(SCENE_EVERY)),
}


@pytest.fixture(scope="module")
def built():
    subprocess.run(["cargo", "test", "--quiet", "--locked", "--no-run"], cwd=REPO, check=True)


@pytest.fixture(scope="module")
def log(built, tmp_path_factory):
    path = tmp_path_factory.mktemp("mcap") / "run_0.mcap"
    out = subprocess.run(
        [TARGET / "examples" / "write_log", str(path), str(DURATION_S)],
        cwd=REPO,
        check=True,
        capture_output=True,
        text=True,
    )
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert not path.with_name("run_0.mcap.partial").exists()
    return path, report


@pytest.fixture(scope="module")
def planned(built, tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "out"
    subprocess.run(
        [TARGET / "plan", "scenes/shapes.toml", "--out", str(out), "--no-figures", "--quiet"],
        cwd=REPO,
        check=True,
    )
    return out, json.loads((out / "summary.json").read_text())


def read_all(path):
    """The summary and every message, each decoded: official types for foxglove.*, the file's
    schema for the derived ones."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        messages = []
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            official = OFFICIAL.get(schema.name)
            if official is not None:
                typed = official.FromString(message.data)
                # the file's schema and the official one read the bytes the same way
                assert typed.SerializeToString(deterministic=True) == decoded.SerializeToString(deterministic=True)
                decoded = typed
            messages.append((schema, channel, message, decoded))
    return summary, messages


def test_channels_and_schemas(log):
    path, _ = log
    summary, _ = read_all(path)
    topics = {c.topic: c for c in summary.channels.values()}
    assert set(topics) == set(EXPECTED)
    for topic, (schema_name, _) in EXPECTED.items():
        channel = topics[topic]
        assert channel.message_encoding == "protobuf"
        schema = summary.schemas[channel.schema_id]
        assert (schema.name, schema.encoding) == (schema_name, "protobuf")


def test_message_counts(log):
    path, report = log
    summary, messages = read_all(path)
    counts = {}
    for _, channel, _, _ in messages:
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert counts == {t: n for t, (_, n) in EXPECTED.items()}
    assert counts == {t: n for t, n in report["messages"].items() if n}
    assert summary.statistics.message_count == sum(counts.values())


def test_log_times_are_simulated_nanoseconds_and_monotonic(log):
    path, _ = log
    _, messages = read_all(path)
    last = {}
    for _, channel, message, decoded in messages:
        t = message.log_time
        assert message.publish_time == t
        prev = last.get(channel.topic)
        if prev is not None:
            # the static /scene has two messages at t = 0; everything else moves on
            assert t > prev or (channel.topic == "/scene" and t == prev == 0)
        last[channel.topic] = t
        if channel.topic in ("/control", "/joint_states", "/tf"):
            stamp = decoded.transforms[0].timestamp if channel.topic == "/tf" else decoded.timestamp
            assert stamp.seconds * 1_000_000_000 + stamp.nanos == t
    assert last["/control"] == last["/joint_states"] == int(DURATION_S * 1e9)
    # one control step is 1 ms of simulated time
    for topic, n in (("/control", SIGNALS_EVERY), ("/joint_states", FRAMES_EVERY)):
        times = [m.log_time for _, c, m, _ in messages if c.topic == topic]
        assert times[:3] == [0, n * 1_000_000, 2 * n * 1_000_000]


def test_payloads_decode_to_what_the_run_computed(log):
    path, _ = log
    _, messages = read_all(path)
    first = {}
    for _, channel, _, decoded in messages:
        first.setdefault(channel.topic, decoded)
    js = first["/joint_states"]
    assert [j.name for j in js.joints] == ["joint1", "joint2"]
    assert all(j.HasField("position") and j.HasField("velocity") and j.HasField("effort") for j in js.joints)
    control = first["/control"]
    assert list(control.controlled) == [True, True]
    for field in ("q_rad", "qd_rad_s", "torque_nm", "measured_rad", "reference_rad", "reference_rad_s",
                  "reference_rad_s2", "error_rad", "p", "i", "d", "output", "saturated", "feedforward_nm", "command"):
        assert len(getattr(control, field)) == 2, field
    # /joint_states is the true state of the /control message of the same step (every 20th step
    # has both)
    same_step = {m.log_time: d for _, c, m, d in messages if c.topic == "/control"}
    both = 0
    for _, c, m, d in messages:
        if c.topic == "/joint_states" and m.log_time in same_step:
            ctl = same_step[m.log_time]
            assert [j.position for j in d.joints] == list(ctl.q_rad)
            assert [j.velocity for j in d.joints] == list(ctl.qd_rad_s)
            assert [j.effort for j in d.joints] == list(ctl.torque_nm)
            both += 1
    assert both == -(-ROWS // 20)
    tf = first["/tf"].transforms
    assert [(t.parent_frame_id, t.child_frame_id) for t in tf] == [
        ("world", "link1"),
        ("link1", "link2"),
        ("link2", "tip"),
    ]
    q = tf[0].rotation
    assert abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1.0) < 1e-12
    # the lab arm: a1 = 0.45 m, a2 = 0.30 m; the tips of /control are FK of its angles, to rounding
    assert tf[1].translation.x == 0.45 and tf[2].translation.x == 0.30
    last = [d for _, c, _, d in messages if c.topic == "/control"][-1]

    def fk(q1, q2):
        return 0.45 * math.cos(q1) + 0.30 * math.cos(q1 + q2), 0.45 * math.sin(q1) + 0.30 * math.sin(q1 + q2)

    for tip, angles in ((last.tip_m, last.q_rad), (last.tip_measured_m, last.measured_rad),
                        (last.tip_reference_m, last.reference_rad)):
        x, y = fk(*angles)
        assert abs(tip.x - x) < 1e-12 and abs(tip.y - y) < 1e-12
    rx, ry = fk(*last.reference_rad)
    assert abs(last.tip_error_m - math.hypot(last.tip_m.x - rx, last.tip_m.y - ry)) < 1e-12
    arm = {e.id: e for e in first["/arm"].entities}
    assert set(arm) == {"base", "link1", "link2"} and arm["link1"].frame_locked


def circle_through(p, q, r):
    """The circle through three points (centre, radius)."""
    ax, ay = p
    bx, by = q
    cx, cy = r
    d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    ux = ((ax**2 + ay**2) * (by - cy) + (bx**2 + by**2) * (cy - ay) + (cx**2 + cy**2) * (ay - by)) / d
    uy = ((ax**2 + ay**2) * (cx - bx) + (bx**2 + by**2) * (ax - cx) + (cx**2 + cy**2) * (bx - ax)) / d
    return (ux, uy), math.hypot(ax - ux, ay - uy)


def test_the_scene_is_in_the_log(planned):
    out, summary = planned
    scene = tomllib.loads((REPO / "scenes" / "shapes.toml").read_text())
    reader_summary, messages = read_all(out / "run_0.mcap")
    by_topic = {}
    for _, channel, message, decoded in messages:
        by_topic.setdefault(channel.topic, []).append((message, decoded))

    with open(out / "run_0.mcap", "rb") as f:
        reader = make_reader(f)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = {a.name: a.data for a in reader.iter_attachments()}
    a1, a2 = json.loads(metadata["twolink"]["link_lengths_m"])

    def tip(a, b):
        return a1 * math.cos(a) + a2 * math.cos(a + b), a1 * math.sin(a) + a2 * math.sin(a + b)

    # obstacle entities: one per obstacle of the scene, named as in it, with its geometry
    entities = {e.id: e for _, u in by_topic["/scene"] for e in u.entities}
    obstacles = {k: e for k, e in entities.items() if k.startswith("obstacle/")}
    assert sorted(obstacles) == sorted(f"obstacle/{o['name']}" for o in scene["obstacles"])
    for index, o in enumerate(scene["obstacles"]):
        e = obstacles[f"obstacle/{o['name']}"]
        meta = {kv.key: kv.value for kv in e.metadata}
        assert meta == {"name": o["name"], "kind": o["kind"], "index": str(index)}
        assert e.frame_id == "world" and not e.frame_locked
        if o["kind"] == "circle":
            (c,) = e.cylinders
            assert (c.pose.position.x, c.pose.position.y) == tuple(o["center_m"])
            assert c.size.x == c.size.y == 2 * o["radius_m"]
        elif o["kind"] == "taught-circle":
            tips = [tip(a, b) for a, b in o["joints_rad"]]
            (cx, cy), r = circle_through(*tips)
            (c,) = e.cylinders
            assert abs(c.pose.position.x - cx) < 1e-9 and abs(c.pose.position.y - cy) < 1e-9
            assert abs(c.size.x - 2 * r) < 1e-9
        elif o["kind"] == "rect":
            (b,) = e.cubes
            assert (b.pose.position.x, b.pose.position.y) == tuple(o["center_m"])
            assert (b.size.x, b.size.y) == tuple(o["size_m"])
            assert abs(2 * math.atan2(b.pose.orientation.z, b.pose.orientation.w) - math.radians(o["angle_deg"])) < 1e-12
        elif o["kind"] == "polygon":
            (t,) = e.triangles
            xs = {round(p.x, 12) for p in t.points}
            ys = {round(p.y, 12) for p in t.points}
            assert xs == {round(v[0], 12) for v in o["vertices_m"]} and ys == {round(v[1], 12) for v in o["vertices_m"]}
        # the margin as faint outlines
        assert e.lines and all(line.color.a < 0.5 for line in e.lines)
    # the reach annulus, the planned path through the summary's waypoints, the reference tip path
    reach = {kv.key: float(kv.value) for kv in entities["reach"].metadata}
    assert reach == {"reach_min_m": pytest.approx(abs(a1 - a2)), "reach_max_m": pytest.approx(a1 + a2)}
    waypoints = summary["queries"][0]["waypoints_rad"]
    spheres = entities["planned_path"].spheres
    assert len(spheres) == len(waypoints)
    for s, (a, b) in zip(spheres, waypoints):
        assert abs(s.pose.position.x - tip(a, b)[0]) < 1e-12 and abs(s.pose.position.y - tip(a, b)[1]) < 1e-12
    assert "reference_tip_path" in entities

    # the C-space image is cspace.npy, q1 to the right and q2 up
    import numpy as np

    grid = np.load(out / "cspace.npy")
    ((_, image),) = by_topic["/cspace"]
    assert (image.width, image.height, image.encoding) == (grid.shape[0], grid.shape[1], "rgb8")
    pixels = np.frombuffer(image.data, dtype=np.uint8).reshape(image.height, image.width, 3)
    assert np.array_equal(pixels[::-1, :, 0].T > 128, grid == 1)
    # the current configuration marked over time, inside the image
    marks = by_topic["/cspace/marks"]
    assert len(marks) == len(by_topic["/tip_paths"]) > 10
    for _, m in marks:
        for c in m.circles:
            assert 0 <= c.position.x <= image.width and 0 <= c.position.y <= image.height

    # the metadata says what produced the log
    assert metadata["scene"]["source"].endswith("shapes.toml")
    logged = tomllib.loads(metadata["scene"]["toml"])
    assert logged["obstacles"] == scene["obstacles"]
    assert logged["queries"][0]["goal_rad"] == scene["queries"][0]["goal_rad"]
    assert tomllib.loads(attachments["scene.toml"].decode()) == logged
    assert [o["name"] for o in json.loads(metadata["scene"]["obstacles"])] == [o["name"] for o in scene["obstacles"]]
    assert json.loads(metadata["twolink"]["cspace_shape"]) == list(grid.shape)
    assert reader_summary.statistics.message_count == sum(len(v) for v in by_topic.values())
