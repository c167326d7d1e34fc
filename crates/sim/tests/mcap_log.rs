//! The MCAP log, read back with the `mcap` crate's reader: channels, schemas, counts, times, and
//! the protobuf payloads decoded by hand (the wire format, independent of the SDK's encoder).

use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI};

use twolink_ctrl::{PidParams, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos, Point2};
use twolink_sim::{
    CSpaceImage, JointControl, LogOptions, LogScene, McapLog, ObstacleShape, PlantParams, Reference,
    RunOptions, SceneObstacle, Topic, run,
};

fn reference() -> Reference {
    let goal = JointPos::new(2.0 * PI / 3.0, -FRAC_PI_2);
    Reference::Trajectory(Trajectory::new(&[JointPos::ZERO, goal], &TrajectorySpec::default()).unwrap())
}

/// A minimal protobuf reader: the fields of one message as (number, wire type, value bytes or
/// varint / fixed value).
#[derive(Debug)]
enum Field<'a> {
    Varint(u64),
    Fixed64(u64),
    Bytes(&'a [u8]),
    Fixed32(u32),
}

fn varint(b: &[u8], at: &mut usize) -> u64 {
    let mut v = 0u64;
    let mut shift = 0;
    loop {
        let byte = b[*at];
        *at += 1;
        v |= u64::from(byte & 0x7f) << shift;
        if byte & 0x80 == 0 {
            return v;
        }
        shift += 7;
    }
}

fn fields(b: &[u8]) -> Vec<(u32, Field<'_>)> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < b.len() {
        let key = varint(b, &mut at);
        let (number, wire) = ((key >> 3) as u32, key & 7);
        let f = match wire {
            0 => Field::Varint(varint(b, &mut at)),
            1 => {
                let v = u64::from_le_bytes(b[at..at + 8].try_into().unwrap());
                at += 8;
                Field::Fixed64(v)
            }
            2 => {
                let n = varint(b, &mut at) as usize;
                let s = &b[at..at + n];
                at += n;
                Field::Bytes(s)
            }
            5 => {
                let v = u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
                at += 4;
                Field::Fixed32(v)
            }
            w => panic!("wire type {w}"),
        };
        out.push((number, f));
    }
    out
}

fn sub(b: &[u8], number: u32) -> Vec<&[u8]> {
    fields(b)
        .into_iter()
        .filter_map(|(n, f)| match (n == number, f) {
            (true, Field::Bytes(s)) => Some(s),
            _ => None,
        })
        .collect()
}

fn double(b: &[u8], number: u32) -> Option<f64> {
    fields(b).into_iter().find_map(|(n, f)| match (n == number, f) {
        (true, Field::Fixed64(v)) => Some(f64::from_bits(v)),
        _ => None,
    })
}

/// A repeated double field, packed (one length-delimited field) or not (one fixed64 each).
fn doubles(b: &[u8], number: u32) -> Vec<f64> {
    let mut out = Vec::new();
    for (n, f) in fields(b) {
        match (n == number, f) {
            (true, Field::Fixed64(v)) => out.push(f64::from_bits(v)),
            (true, Field::Bytes(s)) => {
                out.extend(s.chunks(8).map(|c| f64::from_bits(u64::from_le_bytes(c.try_into().unwrap()))))
            }
            _ => {}
        }
    }
    out
}

fn string(b: &[u8], number: u32) -> Option<String> {
    sub(b, number).first().map(|s| String::from_utf8(s.to_vec()).unwrap())
}

/// `foxglove.Timestamp` (sec, nsec as varints) in nanoseconds.
fn stamp_ns(b: &[u8]) -> u64 {
    let mut t = 0;
    for (n, f) in fields(b) {
        if let Field::Varint(v) = f {
            t += if n == 1 { v * 1_000_000_000 } else { v };
        }
    }
    t
}

#[test]
fn log_reads_back_with_channels_schemas_counts_and_monotonic_times() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run_0.mcap");
    let arm = Arm::lab();
    let mut log = McapLog::create(&path, &arm, &LogOptions::default()).unwrap();
    assert!(!path.exists(), "nothing under the final name while writing");
    assert!(dir.path().join("run_0.mcap.partial").exists());
    let joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Pid(PidParams::lab(1))];
    let opts = RunOptions { duration_s: 1.0, ..RunOptions::default() };
    let out = run(&arm, &PlantParams::lab(), &reference(), joints, &opts, Some(&mut log)).unwrap();
    let summary = log.finish().unwrap();
    assert!(path.exists() && !dir.path().join("run_0.mcap.partial").exists());
    let rows = out.samples.len() as u64; // 1001
    let every = |n: u32| rows.div_ceil(u64::from(n));
    let o = LogOptions::default();
    for (topic, n) in [
        (Topic::Control, every(o.signals_every)),
        (Topic::JointStates, every(o.frames_every)),
        (Topic::Tf, every(o.frames_every)),
        (Topic::Arm, 1),
        (Topic::Scene, 2),
        (Topic::TipPaths, every(o.scene_every)),
        (Topic::CSpace, 0),
        (Topic::CSpaceMarks, 0),
    ] {
        assert_eq!(summary.count(topic), n, "{topic:?}");
    }

    let bytes = std::fs::read(&path).unwrap();
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut last_time: BTreeMap<String, u64> = BTreeMap::new();
    let (mut k, mut c) = (0, 0);
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        let topic = m.channel.topic.clone();
        assert_eq!(m.channel.message_encoding, "protobuf");
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "protobuf");
        let t = Topic::ALL
            .iter()
            .find(|t| t.name() == topic)
            .unwrap_or_else(|| panic!("unexpected topic {topic}"));
        assert_eq!(schema.name, t.schema_name());
        if let Some(prev) = last_time.get(&topic) {
            // strictly increasing per topic, except /scene, whose reach annulus and reference
            // tip path are both at t = 0
            if topic == "/scene" {
                assert!(m.log_time == *prev && m.log_time == 0, "{topic}");
            } else {
                assert!(m.log_time > *prev, "{topic}: log times increase");
            }
        }
        assert_eq!(m.log_time, m.publish_time);
        if topic == "/control" {
            // controlstate.ControlState, fields numbered in declaration order: the logged sample
            // of every `signals_every`-th step, bit for bit
            let s = &out.samples[c * o.signals_every as usize];
            assert_eq!(stamp_ns(sub(&m.data, 1)[0]), m.log_time);
            let r = &s.reference;
            for (number, want) in [
                (2, [s.q.q1, s.q.q2]),
                (3, [s.qd.x, s.qd.y]),
                (4, [s.torque_nm.x, s.torque_nm.y]),
                (5, [s.measured.q1, s.measured.q2]),
                (6, [r.q.q1, r.q.q2]),
                (7, [r.qd.x, r.qd.y]),
                (8, [r.qdd.x, r.qdd.y]),
                (10, [r.q.q1 - s.measured.q1, r.q.q2 - s.measured.q2]),
                (14, [s.feedback[0].u, s.feedback[1].u]),
                (17, s.command),
            ] {
                assert_eq!(doubles(&m.data, number), want, "field {number} at step {}", c);
            }
            // tip_m = 18 (foxglove.Point3: x = 1, y = 2; proto3 leaves out a zero)
            let tip = sub(&m.data, 18)[0];
            let xy = (double(tip, 1).unwrap_or(0.0), double(tip, 2).unwrap_or(0.0));
            assert_eq!(xy, (s.tip_m.x, s.tip_m.y));
            c += 1;
        }
        if topic == "/joint_states" {
            // foxglove.JointStates: timestamp = 1, joints = 2 (name 1, position 2, velocity 3,
            // effort 5): the logged sample of every `frames_every`-th step, bit for bit
            let s = &out.samples[k * o.frames_every as usize];
            assert_eq!(stamp_ns(sub(&m.data, 1)[0]), m.log_time);
            let js = sub(&m.data, 2);
            assert_eq!(js.len(), 2);
            for (j, b) in js.iter().enumerate() {
                assert_eq!(string(b, 1).unwrap(), ["joint1", "joint2"][j]);
                assert_eq!(double(b, 2), Some(s.q[j]));
                assert_eq!(double(b, 3), Some(s.qd[j]));
                assert_eq!(double(b, 5), Some(s.torque_nm[j]));
            }
            k += 1;
        }
        last_time.insert(topic.clone(), m.log_time);
        *counts.entry(topic).or_default() += 1;
    }
    assert_eq!((c as u64, k as u64), (every(o.signals_every), every(o.frames_every)));
    for t in Topic::ALL {
        assert_eq!(counts.get(t.name()).copied().unwrap_or(0), summary.count(t), "{t:?}");
    }
    // log times are simulated nanoseconds: the last row is t = 1 s
    assert_eq!(last_time["/control"], 1_000_000_000);
    assert_eq!(last_time["/joint_states"], 1_000_000_000);

    let index = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = index.stats.unwrap();
    assert_eq!(stats.message_count, summary.messages.iter().sum::<u64>());
    assert_eq!((stats.message_start_time, stats.message_end_time), summary.time_range_ns.unwrap());
    assert!(!index.chunk_indexes.is_empty());
    assert!(index.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    assert_eq!(index.metadata_indexes.len(), 1);
}

#[test]
fn frames_compose_to_the_forward_kinematics() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.mcap");
    let arm = Arm::sim();
    let every_step = LogOptions { frames_every: 1, signals_every: 1, ..LogOptions::default() };
    let mut log = McapLog::create(&path, &arm, &every_step).unwrap();
    let joints = [JointControl::Pid(PidParams::sim(0)), JointControl::Pid(PidParams::sim(1))];
    let opts = RunOptions { duration_s: 0.5, ..RunOptions::default() };
    let out = run(&arm, &PlantParams::ideal(), &reference(), joints, &opts, Some(&mut log)).unwrap();
    let summary = log.finish().unwrap();
    // the full rate on request: one /control and one /joint_states per step
    let rows = out.samples.len() as u64;
    assert_eq!((summary.count(Topic::Control), summary.count(Topic::JointStates)), (rows, rows));
    let bytes = std::fs::read(&path).unwrap();
    let mut k = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        if m.channel.topic != "/tf" {
            continue;
        }
        // foxglove.FrameTransform: translation = 4 (Vector3 x = 1), rotation = 5 (z = 3, w = 4)
        let t = sub(&m.data, 1);
        let angle = |i: usize| {
            let r = sub(t[i], 5)[0];
            2.0 * double(r, 3).unwrap_or(0.0).atan2(double(r, 4).unwrap_or(0.0))
        };
        let x = |i: usize| double(sub(t[i], 4)[0], 1).unwrap_or(0.0);
        let (q1, q2, a1, a2) = (angle(0), angle(1), x(1), x(2));
        let tip = [a1 * q1.cos() + a2 * (q1 + q2).cos(), a1 * q1.sin() + a2 * (q1 + q2).sin()];
        let fk = arm.tip(out.samples[k].q);
        assert!((tip[0] - fk.x).abs() < 1e-12 && (tip[1] - fk.y).abs() < 1e-12);
        k += 1;
    }
    assert_eq!(k, out.samples.len());
}

#[test]
fn the_scene_goes_into_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.mcap");
    let arm = Arm::sim();
    let obstacles = [
        SceneObstacle {
            name: "post".into(),
            kind: "circle".into(),
            index: 0,
            shape: ObstacleShape::Circle { center: Point2::new(0.55, 0.35), radius_m: 0.05 },
        },
        SceneObstacle {
            name: "box".into(),
            kind: "joint-box".into(),
            index: 1,
            shape: ObstacleShape::JointBox { min: JointPos::new(0.2, 0.0), max: JointPos::new(1.3, 1.5) },
        },
    ];
    // a 4 × 3 grid over [-2, 2] × [-1.5, 1.5] rad with cell (i = 3, j = 0) blocked
    let mut free = vec![1u8; 12];
    free[3 * 3] = 0;
    let planned = [JointPos::new(-1.0, 0.5), JointPos::new(1.0, -0.5)];
    let scene = LogScene {
        obstacles: &obstacles,
        margin_m: 0.01,
        planned_path: &planned,
        cspace: Some(CSpaceImage {
            free: &free,
            shape: [4, 3],
            q1_range_rad: [-2.0, 2.0],
            q2_range_rad: [-1.5, 1.5],
        }),
        scene_toml: Some("name = \"test\"\n"),
        scene_source: Some("test.toml"),
    };
    let mut log = McapLog::create_with_scene(&path, &arm, &scene, &LogOptions::default()).unwrap();
    let joints = [JointControl::Pid(PidParams::sim(0)), JointControl::Pid(PidParams::sim(1))];
    let opts = RunOptions { duration_s: 0.25, ..RunOptions::default() };
    run(&arm, &PlantParams::ideal(), &reference(), joints, &opts, Some(&mut log)).unwrap();
    let summary = log.finish().unwrap();
    // the image once; the marks at 10 Hz and at the last step, like the tip path
    assert_eq!(summary.count(Topic::CSpace), 1);
    assert_eq!(summary.count(Topic::CSpaceMarks), 4);
    assert_eq!(summary.count(Topic::TipPaths), 4);

    let bytes = std::fs::read(&path).unwrap();
    let mut ids = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        match m.channel.topic.as_str() {
            "/scene" => {
                // SceneUpdate.entities = 2; SceneEntity.id = 3
                for e in sub(&m.data, 2) {
                    ids.push(string(e, 3).unwrap());
                }
            }
            "/cspace" => {
                // RawImage: width = 2, height = 3 (fixed32), encoding = 4, data = 6
                let f = fields(&m.data);
                let fixed = |n: u32| {
                    f.iter().find_map(|(k, v)| match (k, v) {
                        (k, Field::Fixed32(x)) if *k == n => Some(*x),
                        _ => None,
                    })
                };
                assert_eq!((fixed(2), fixed(3)), (Some(4), Some(3)));
                assert_eq!(string(&m.data, 4).unwrap(), "rgb8");
                let data = sub(&m.data, 6)[0];
                assert_eq!(data.len(), 36);
                // cell (3, 0) is the bottom-right pixel: row 2, column 3
                for (px, rgb) in data.chunks(3).enumerate() {
                    assert_eq!(rgb[0] < 128, px == 2 * 4 + 3, "pixel {px}");
                }
            }
            _ => {}
        }
    }
    // the joint box is no workspace entity
    assert_eq!(ids, ["obstacle/post", "reach", "planned_path", "reference_tip_path"]);
    let index = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(index.metadata_indexes.len(), 2);
    assert_eq!(index.attachment_indexes.len(), 1);
    assert_eq!(index.attachment_indexes[0].name, "scene.toml");
}

#[test]
fn an_unfinished_log_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.mcap");
    {
        let log = McapLog::create(&path, &Arm::sim(), &LogOptions::default()).unwrap();
        assert!(dir.path().join("broken.mcap.partial").exists());
        drop(log);
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    let e = McapLog::create(dir.path().join("no/such/dir/x.mcap"), &Arm::sim(), &LogOptions::default())
        .unwrap_err();
    assert!(e.to_string().contains("x.mcap.partial"), "{e}");
    let bad = [1u8; 5];
    let scene = LogScene {
        cspace: Some(CSpaceImage {
            free: &bad,
            shape: [2, 3],
            q1_range_rad: [0.0, 1.0],
            q2_range_rad: [0.0, 1.0],
        }),
        ..LogScene::default()
    };
    let e = McapLog::create_with_scene(&path, &Arm::sim(), &scene, &LogOptions::default()).unwrap_err();
    assert_eq!(e.to_string(), "scene.cspace.free: 5 bytes for a 2 × 3 grid");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn the_layout_names_topics_and_fields_the_log_has() {
    // docs/foxglove-layout.json: every plotted path and every 3-D or image topic is in the log
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/foxglove-layout.json");
    let layout: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let names: Vec<&str> = Topic::ALL.iter().map(|t| t.name()).collect();
    let control = <twolink_sim::foxglove::ControlState as foxglove::Encode>::get_schema().unwrap();
    let mut seen = 0;
    for (id, panel) in layout["configById"].as_object().unwrap() {
        for p in panel["paths"].as_array().into_iter().flatten() {
            let value = p["value"].as_str().unwrap();
            let (topic, field) = value.split_once('.').unwrap();
            assert!(names.contains(&topic), "{id}: {value}");
            let field = field.split(['[', '.']).next().unwrap();
            // the field is declared in the topic's schema (its descriptor holds the field names)
            assert_eq!(topic, "/control", "{id}: {value}");
            assert!(control.data.windows(field.len()).any(|w| w == field.as_bytes()), "{id}: {value}");
            seen += 1;
        }
        for topic in panel["topics"].as_object().into_iter().flat_map(|t| t.keys()) {
            assert!(names.contains(&topic.as_str()), "{id}: {topic}");
            seen += 1;
        }
        let image = &panel["imageMode"];
        for topic in image["imageTopic"]
            .as_str()
            .into_iter()
            .chain(image["annotations"].as_object().into_iter().flat_map(|a| a.keys().map(String::as_str)))
        {
            assert!(names.contains(&topic), "{id}: {topic}");
            seen += 1;
        }
    }
    assert!(seen > 10, "{seen} paths and topics checked");
}
