//! The MCAP log, read back with the `mcap` crate's reader.

use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI};

use twolink_ctrl::{PidParams, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos};
use twolink_sim::{JointControl, LogOptions, McapLog, PlantParams, Reference, RunOptions, TOPICS, run};

fn reference() -> Reference {
    let goal = JointPos::new(2.0 * PI / 3.0, -FRAC_PI_2);
    Reference::Trajectory(Trajectory::new(&[JointPos::ZERO, goal], &TrajectorySpec::default()).unwrap())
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
    assert_eq!(summary.messages, [rows, rows, rows, rows, rows, 101, 11 + 1]);

    let bytes = std::fs::read(&path).unwrap();
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut last_time: BTreeMap<String, u64> = BTreeMap::new();
    let mut first_joint_state = None;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        let topic = m.channel.topic.clone();
        assert_eq!(m.channel.message_encoding, "json");
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let expected_schema = match topic.as_str() {
            "/joint_states" | "/joint_states/measured" => "twolink.JointState",
            "/reference" => "twolink.JointReference",
            "/pid" => "twolink.PidState",
            "/tip" => "twolink.TipPosition",
            "/tf" => "foxglove.FrameTransforms",
            "/arm" => "foxglove.SceneUpdate",
            other => panic!("unexpected topic {other}"),
        };
        assert_eq!(schema.name, expected_schema);
        let schema_json: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        assert_eq!(schema_json["title"], expected_schema);
        let value: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if topic == "/joint_states" && first_joint_state.is_none() {
            first_joint_state = Some(value.clone());
        }
        if let Some(prev) = last_time.get(&topic) {
            // strictly increasing per topic, except /arm, whose reference path and first arm
            // scene are both at t = 0
            if topic == "/arm" {
                assert!(m.log_time >= *prev, "{topic}: log times never decrease");
            } else {
                assert!(m.log_time > *prev, "{topic}: log times increase");
            }
        }
        assert_eq!(m.log_time, m.publish_time);
        last_time.insert(topic.clone(), m.log_time);
        *counts.entry(topic).or_default() += 1;
    }
    let by_topic: Vec<u64> = TOPICS.iter().map(|t| counts[*t]).collect();
    assert_eq!(by_topic, summary.messages.to_vec());
    // log times are simulated nanoseconds: the last row is t = 1 s
    assert_eq!(last_time["/joint_states"], 1_000_000_000);
    let js = first_joint_state.unwrap();
    assert_eq!(js["name"], serde_json::json!(["joint1", "joint2"]));
    assert_eq!(js["timestamp"], serde_json::json!({"sec": 0, "nsec": 0}));
    assert_eq!(js["position"].as_array().unwrap().len(), 2);

    let index = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = index.stats.unwrap();
    assert_eq!(stats.message_count, summary.messages.iter().sum::<u64>());
    assert_eq!((stats.message_start_time, stats.message_end_time), summary.time_range_ns.unwrap());
    assert!(!index.chunk_indexes.is_empty());
    assert!(index.chunk_indexes.iter().all(|c| c.compression == "zstd"));
    assert_eq!(index.metadata_indexes.len(), 1);
}

#[test]
fn frames_and_scene_follow_the_arm() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.mcap");
    let arm = Arm::sim();
    let mut log =
        McapLog::create(&path, &arm, &LogOptions { frames_every: 1, ..LogOptions::default() }).unwrap();
    let joints = [JointControl::Pid(PidParams::sim(0)), JointControl::Pid(PidParams::sim(1))];
    let opts = RunOptions { duration_s: 0.5, ..RunOptions::default() };
    let out = run(&arm, &PlantParams::ideal(), &reference(), joints, &opts, Some(&mut log)).unwrap();
    log.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let mut k = 0;
    let mut saw_link_boxes = false;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        match m.channel.topic.as_str() {
            "/tf" => {
                // composing world→link1→link2→tip gives kin's FK of the logged true angles
                let q = out.samples[k].q;
                let t = &v["transforms"];
                let angle = |i: usize| {
                    2.0 * t[i]["rotation"]["z"]
                        .as_f64()
                        .unwrap()
                        .atan2(t[i]["rotation"]["w"].as_f64().unwrap())
                };
                let (q1, q2) = (angle(0), angle(1));
                let a1 = t[1]["translation"]["x"].as_f64().unwrap();
                let a2 = t[2]["translation"]["x"].as_f64().unwrap();
                let tip = [a1 * q1.cos() + a2 * (q1 + q2).cos(), a1 * q1.sin() + a2 * (q1 + q2).sin()];
                let fk = arm.tip(q);
                assert!((tip[0] - fk.x).abs() < 1e-12 && (tip[1] - fk.y).abs() < 1e-12);
                k += 1;
            }
            "/arm" => {
                for e in v["entities"].as_array().unwrap() {
                    if e["id"] == "link1" {
                        assert_eq!(e["frame_locked"], true);
                        let size_x = e["cubes"][0]["size"]["x"].as_f64().unwrap();
                        assert!((size_x - arm.links()[0].length_m).abs() < 1e-12);
                        saw_link_boxes = true;
                    }
                }
            }
            _ => {}
        }
    }
    assert_eq!(k, out.samples.len());
    assert!(saw_link_boxes);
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
}
