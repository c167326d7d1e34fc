//! Run logs in MCAP, the way Foxglove reads them: JSON messages with jsonschema schemas (see
//! [`crate::foxglove`]), log and publish times in nanoseconds of *simulated* time, chunked and
//! compressed (zstd by default).
//!
//! Topics (schema):
//! - `/joint_states` (`twolink.JointState`): true angles, velocities and motor torques.
//! - `/joint_states/measured` (`twolink.JointState`): what the encoders read (position only).
//! - `/reference` (`twolink.JointReference`): the reference sample.
//! - `/pid` (`twolink.PidState`): error, P/I/D terms, output, saturation, feed-forward, command.
//! - `/tip` (`twolink.TipPosition`): the true, measured and reference tip, world frame.
//! - `/tf` (`foxglove.FrameTransforms`): `world → link1 → link2 → tip` from the true angles.
//! - `/arm` (`foxglove.SceneUpdate`): the base, the link bodies (frame-locked to `link1`/`link2`,
//!   so they move with `/tf`) and the reference tip path.
//!
//! The file is written under `<name>.partial` next to the final path and renamed to it by
//! [`McapLog::finish`]; a log dropped unfinished (an error, a panic) removes its partial file,
//! and a crash leaves at most the partial file: never a truncated log under the final name.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use serde::Serialize;
use serde_json::json;
use twolink_kin::{Arm, Point2};

use crate::foxglove::{
    self, FrameTransform, FrameTransforms, JointReference, JointState, PidTerms, Quaternion, Time,
    TipPosition, Vector3,
};
use crate::{Error, Result, RunSample};

/// The compression of the log's chunks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LogCompression {
    /// zstd (the default; best ratio).
    #[default]
    Zstd,
    /// lz4 (faster, larger).
    Lz4,
    /// Uncompressed chunks.
    None,
}

/// What a log records and how often. Build with `..LogOptions::default()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOptions {
    /// Chunk compression.
    pub compression: LogCompression,
    /// Write the signal topics (`/joint_states`, `/reference`, `/pid`, `/tip`) every this many
    /// steps (default 1: every step).
    pub signals_every: u32,
    /// Write `/tf` every this many steps (default 10: 100 Hz at 1 kHz).
    pub frames_every: u32,
    /// Write the arm's `/arm` scene every this many steps (default 100: 10 Hz at 1 kHz).
    pub scene_every: u32,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self { compression: LogCompression::Zstd, signals_every: 1, frames_every: 10, scene_every: 100 }
    }
}

/// The topic names, in the order they are registered.
pub const TOPICS: [&str; 7] =
    ["/joint_states", "/joint_states/measured", "/reference", "/pid", "/tip", "/tf", "/arm"];

const JOINTS: [&str; 2] = ["joint1", "joint2"];

/// What a finished log holds.
#[derive(Clone, Debug, PartialEq)]
pub struct LogSummary {
    /// The final path.
    pub path: PathBuf,
    /// Messages per topic, in [`TOPICS`] order.
    pub messages: [u64; 7],
    /// First and last log time, nanoseconds.
    pub time_range_ns: Option<(u64, u64)>,
}

/// An MCAP log being written. Create with [`McapLog::create`], feed with [`McapLog::write`] (the
/// runner does it when given the log), close with [`McapLog::finish`].
pub struct McapLog {
    writer: Option<Writer<BufWriter<File>>>,
    partial: PathBuf,
    path: PathBuf,
    arm: Arm,
    opts: LogOptions,
    pub(crate) controlled: [bool; 2],
    channels: [u16; 7],
    sequence: [u32; 7],
    steps: u64,
    buf: Vec<u8>,
    time_range_ns: Option<(u64, u64)>,
}

impl std::fmt::Debug for McapLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLog")
            .field("path", &self.path)
            .field("steps", &self.steps)
            .field("messages", &self.sequence)
            .finish_non_exhaustive()
    }
}

/// Nanoseconds of simulated time (rounded to the nearest nanosecond).
pub fn time_ns(t_s: f64) -> u64 {
    (t_s * 1e9).round().max(0.0) as u64
}

impl McapLog {
    /// Starts a log that will be `path` once finished (written to `path` + `.partial` until then),
    /// with the schemas, channels and a `twolink` metadata record describing `arm`.
    ///
    /// # Errors
    /// [`Error::Io`] if the partial file cannot be created, [`Error::Mcap`] if the header cannot be
    /// written, [`Error::OutOfRange`] for a zero rate in `opts`.
    pub fn create(path: impl AsRef<Path>, arm: &Arm, opts: &LogOptions) -> Result<McapLog> {
        for (field, v) in [
            ("log.signals_every", opts.signals_every),
            ("log.frames_every", opts.frames_every),
            ("log.scene_every", opts.scene_every),
        ] {
            if v == 0 {
                return Err(Error::OutOfRange {
                    field: field.into(),
                    value: 0.0,
                    expected: "must be at least 1",
                });
            }
        }
        let path = path.as_ref().to_path_buf();
        let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
        name.push(".partial");
        let partial = path.with_file_name(name);
        let file = File::create(&partial).map_err(|source| Error::Io { path: partial.clone(), source })?;
        let compression = match opts.compression {
            LogCompression::Zstd => Some(Compression::Zstd),
            LogCompression::Lz4 => Some(Compression::Lz4),
            LogCompression::None => None,
        };
        let mcap_err = |source| Error::Mcap { path: partial.clone(), source };
        let mut writer = WriteOptions::new()
            .compression(compression)
            .profile("")
            .library(concat!("twolink-sim ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;

        let schemas = [
            foxglove::joint_state_schema(),
            foxglove::joint_reference_schema(),
            foxglove::pid_schema(),
            foxglove::tip_schema(),
            foxglove::frame_transforms_schema(),
            foxglove::scene_update_schema(),
        ];
        let mut schema_ids = Vec::with_capacity(schemas.len());
        for (name, schema) in &schemas {
            let bytes = serde_json::to_vec(schema).expect("a JSON value serialises");
            schema_ids.push(writer.add_schema(name, "jsonschema", &bytes).map_err(mcap_err)?);
        }
        let schema_of_topic = [0, 0, 1, 2, 3, 4, 5];
        let mut channels = [0u16; 7];
        for (i, topic) in TOPICS.iter().enumerate() {
            channels[i] = writer
                .add_channel(schema_ids[schema_of_topic[i]], topic, "json", &BTreeMap::new())
                .map_err(mcap_err)?;
        }
        let [l1, l2] = *arm.links();
        let metadata = BTreeMap::from([
            ("link_lengths_m".to_string(), format!("[{}, {}]", l1.length_m, l2.length_m)),
            ("link_widths_m".to_string(), format!("[{}, {}]", l1.width_m, l2.width_m)),
            ("link_overhangs_m".to_string(), format!("[{}, {}]", l1.overhang_m, l2.overhang_m)),
            ("joints".to_string(), "[\"joint1\", \"joint2\"]".to_string()),
            ("time".to_string(), "simulated time, ns from the start of the run".to_string()),
        ]);
        writer.write_metadata(&Metadata { name: "twolink".into(), metadata }).map_err(mcap_err)?;

        Ok(McapLog {
            writer: Some(writer),
            partial,
            path,
            arm: *arm,
            opts: *opts,
            controlled: [true; 2],
            channels,
            sequence: [0; 7],
            steps: 0,
            buf: Vec::with_capacity(1024),
            time_range_ns: None,
        })
    }

    /// The final path of the log.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn put<T: Serialize>(&mut self, topic: usize, t_ns: u64, msg: &T) -> Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg).expect("our messages serialise to JSON");
        let header = MessageHeader {
            channel_id: self.channels[topic],
            sequence: self.sequence[topic],
            log_time: t_ns,
            publish_time: t_ns,
        };
        let writer = self.writer.as_mut().expect("an unfinished log has its writer");
        writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|source| Error::Mcap { path: self.partial.clone(), source })?;
        self.sequence[topic] += 1;
        self.time_range_ns = Some(match self.time_range_ns {
            None => (t_ns, t_ns),
            Some((a, b)) => (a.min(t_ns), b.max(t_ns)),
        });
        Ok(())
    }

    /// Writes the reference path of the tip as a line in the `/arm` scene, at `t_s` (once, at
    /// the start of a run).
    ///
    /// # Errors
    /// [`Error::Mcap`] if writing fails.
    pub fn write_reference_path(&mut self, t_s: f64, tip_path_m: &[Point2]) -> Result<()> {
        let t_ns = time_ns(t_s);
        let points: Vec<Vector3> = tip_path_m.iter().map(|p| Vector3::planar(p.x, p.y)).collect();
        let msg = json!({
            "deletions": [],
            "entities": [entity(t_ns, "world", "reference_path", json!({
                "lines": [{
                    "type": 0,
                    "pose": identity_pose(0.0),
                    "thickness": 0.004,
                    "scale_invariant": false,
                    "points": points,
                    "color": color(0.2, 0.6, 1.0, 0.9),
                    "colors": [],
                    "indices": []
                }]
            }))]
        });
        self.put(6, t_ns, &msg)
    }

    /// Writes one step of a run: the signal topics every `signals_every` steps, `/tf` every
    /// `frames_every`, the arm's scene every `scene_every` (all on the first step).
    ///
    /// # Errors
    /// [`Error::Mcap`] if writing fails.
    pub fn write(&mut self, s: &RunSample) -> Result<()> {
        let t_ns = time_ns(s.t_s);
        let timestamp = Time::from_ns(t_ns);
        let k = self.steps;
        self.steps += 1;
        if k.is_multiple_of(u64::from(self.opts.signals_every)) {
            let effort = [s.torque_nm.x, s.torque_nm.y];
            let velocity = [s.qd.x, s.qd.y];
            self.put(
                0,
                t_ns,
                &JointState {
                    timestamp,
                    name: JOINTS,
                    position: s.q.to_array(),
                    velocity: &velocity,
                    effort: &effort,
                },
            )?;
            self.put(
                1,
                t_ns,
                &JointState {
                    timestamp,
                    name: JOINTS,
                    position: s.measured.to_array(),
                    velocity: &[],
                    effort: &[],
                },
            )?;
            let r = &s.reference;
            self.put(
                2,
                t_ns,
                &JointReference {
                    timestamp,
                    name: JOINTS,
                    position: r.q.to_array(),
                    velocity: [r.qd.x, r.qd.y],
                    acceleration: [r.qdd.x, r.qdd.y],
                },
            )?;
            let f = &s.feedback;
            self.put(
                3,
                t_ns,
                &PidTerms {
                    timestamp,
                    name: JOINTS,
                    controlled: self.controlled,
                    error: [r.q.q1 - s.measured.q1, r.q.q2 - s.measured.q2],
                    p: [f[0].p, f[1].p],
                    i: [f[0].i, f[1].i],
                    d: [f[0].d, f[1].d],
                    output: [f[0].u, f[1].u],
                    saturated: [f[0].saturated, f[1].saturated],
                    feedforward_nm: [s.feedforward_nm.x, s.feedforward_nm.y],
                    command: s.command,
                },
            )?;
            let reference_tip = self.arm.tip(r.q);
            let measured_tip = self.arm.tip(s.measured);
            self.put(
                4,
                t_ns,
                &TipPosition {
                    timestamp,
                    frame_id: "world",
                    position: Vector3::planar(s.tip_m.x, s.tip_m.y),
                    measured: Vector3::planar(measured_tip.x, measured_tip.y),
                    reference: Vector3::planar(reference_tip.x, reference_tip.y),
                    error_m: (s.tip_m - reference_tip).norm(),
                },
            )?;
        }
        if k.is_multiple_of(u64::from(self.opts.frames_every)) {
            let (a1, a2) = (self.arm.a1(), self.arm.a2());
            let tf = |parent, child, x: f64, theta: f64| FrameTransform {
                timestamp,
                parent_frame_id: parent,
                child_frame_id: child,
                translation: Vector3::planar(x, 0.0),
                rotation: Quaternion::about_z(theta),
            };
            let msg = FrameTransforms {
                transforms: vec![
                    tf("world", "link1", 0.0, s.q.q1),
                    tf("link1", "link2", a1, s.q.q2),
                    tf("link2", "tip", a2, 0.0),
                ],
            };
            self.put(5, t_ns, &msg)?;
        }
        if k.is_multiple_of(u64::from(self.opts.scene_every)) {
            let msg = self.arm_scene(t_ns);
            self.put(6, t_ns, &msg)?;
        }
        Ok(())
    }

    /// The base and the two link bodies, frame-locked to their frames.
    fn arm_scene(&self, t_ns: u64) -> serde_json::Value {
        let links = self.arm.links();
        let link_entity = |i: usize, frame: &str, z: f64, rgb: [f64; 3]| {
            let body = links[i].body();
            let h = links[i].height_m;
            entity(
                t_ns,
                frame,
                frame,
                json!({
                    "cubes": [{
                        "pose": {"position": Vector3 { x: body.center_x_m(), y: 0.0, z }, "orientation": Quaternion::about_z(0.0)},
                        "size": Vector3 { x: 2.0 * body.half_length_m(), y: 2.0 * body.half_width_m, z: h },
                        "color": color(rgb[0], rgb[1], rgb[2], 0.85)
                    }],
                    "cylinders": [{
                        "pose": identity_pose(z),
                        "size": Vector3 { x: 0.6 * links[i].width_m, y: 0.6 * links[i].width_m, z: 1.2 * h },
                        "bottom_scale": 1.0,
                        "top_scale": 1.0,
                        "color": color(0.2, 0.2, 0.2, 1.0)
                    }]
                }),
            )
        };
        let h1 = links[0].height_m;
        json!({
            "deletions": [],
            "entities": [
                entity(t_ns, "world", "base", json!({
                    "cubes": [{
                        "pose": identity_pose(-0.05 - 0.5 * h1),
                        "size": Vector3 { x: 0.2, y: 0.2, z: 0.1 },
                        "color": color(0.5, 0.5, 0.5, 1.0)
                    }]
                })),
                link_entity(0, "link1", 0.0, [0.9, 0.5, 0.1]),
                link_entity(1, "link2", h1, [0.1, 0.6, 0.3]),
            ]
        })
    }

    /// Finishes the file (summary, index, footer), flushes it and renames it to its final path.
    ///
    /// # Errors
    /// [`Error::Mcap`] or [`Error::Io`]; the partial file is removed.
    pub fn finish(mut self) -> Result<LogSummary> {
        let mut writer = self.writer.take().expect("an unfinished log has its writer");
        let partial = self.partial.clone();
        let result = (|| {
            writer.finish().map_err(|source| Error::Mcap { path: partial.clone(), source })?;
            let buffered = writer.into_inner();
            let file = buffered
                .into_inner()
                .map_err(|e| Error::Io { path: partial.clone(), source: e.into_error() })?;
            file.sync_all().map_err(|source| Error::Io { path: partial.clone(), source })?;
            drop(file);
            std::fs::rename(&partial, &self.path)
                .map_err(|source| Error::Io { path: self.path.clone(), source })
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&partial);
        }
        result?;
        Ok(LogSummary {
            path: self.path.clone(),
            messages: self.sequence.map(u64::from),
            time_range_ns: self.time_range_ns,
        })
    }
}

impl Drop for McapLog {
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            // not finished: the run failed; leave nothing behind
            drop(writer);
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

fn identity_pose(z: f64) -> serde_json::Value {
    json!({"position": Vector3 { x: 0.0, y: 0.0, z }, "orientation": Quaternion::about_z(0.0)})
}

fn color(r: f64, g: f64, b: f64, a: f64) -> serde_json::Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A scene entity with `primitives` (an object of primitive arrays) and the other arrays empty.
fn entity(t_ns: u64, frame_id: &str, id: &str, primitives: serde_json::Value) -> serde_json::Value {
    let mut e = json!({
        "timestamp": Time::from_ns(t_ns),
        "frame_id": frame_id,
        "id": id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": frame_id != "world",
        "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": [], "triangles": [], "texts": [], "models": []
    });
    if let (Some(e), Some(p)) = (e.as_object_mut(), primitives.as_object()) {
        for (k, v) in p {
            e.insert(k.clone(), v.clone());
        }
    }
    e
}
