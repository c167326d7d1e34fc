//! Run logs in MCAP, written with the Foxglove SDK (the `foxglove` crate): protobuf messages of
//! Foxglove's well-known schemas and one derived one, log and publish times in nanoseconds of
//! *simulated* time, chunked and zstd-compressed (level 1).
//!
//! The topics are the [`Topic`] enum; each row of the table below is one `topics!` line, which
//! names the topic, its channel and its message type (whose schema is generated beside the type:
//! by the SDK for `foxglove.*`, by `#[derive(Encode)]` in [`crate::foxglove`] for the derived
//! one).
//!
//! | topic | message | when |
//! |---|---|---|
//! | `/control` | `controlstate.ControlState` | one control step: true angle, velocity, motor torque, encoder reading, reference angle/velocity/acceleration, error, P/I/D terms, output, saturation, feed-forward, command, the true/measured/reference tip and the tip error; every `signals_every` steps |
//! | `/joint_states` | `foxglove.JointStates` | true angle, velocity, motor torque; every `frames_every` steps |
//! | `/tf` | `foxglove.FrameTransforms` | `world → link1 → link2 → tip`; every `frames_every` steps |
//! | `/arm` | `foxglove.SceneUpdate` | the base and the links, frame-locked to `/tf`; at t = 0 |
//! | `/scene` | `foxglove.SceneUpdate` | obstacles, margins, reach annulus, planned path, reference tip path; at t = 0 |
//! | `/tip_paths` | `foxglove.SceneUpdate` | the measured tip path so far; every `scene_every` steps |
//! | `/cspace` | `foxglove.RawImage` | the C-space grid (q1 right, q2 up); at t = 0 |
//! | `/cspace/marks` | `foxglove.ImageAnnotations` | the current and reference configuration, the planned path and the measured trail over the image; every `scene_every` steps |
//!
//! The log is for replay and plots: by default the signals are written at 250 Hz and the frames
//! at 100 Hz of a 1 kHz loop (`signals_every: 1` logs every step, at several times the cost;
//! docs/control.md, "Speed"); every step of a run is in its `trajectory_<k>.csv`, which is what
//! identification (`plan identify`, `twolink.identify`) reads.
//!
//! Metadata: `twolink` (the arm, the joints, the time base, the C-space axes) and, with a scene,
//! `scene` (its source, its obstacles, its TOML), which is also attached as `scene.toml`.
//!
//! The file is written under `<name>.partial` next to the final path and renamed to it by
//! [`McapLog::finish`], after the SDK's writer is closed without error and no write to the file
//! failed (the SDK logs without returning errors, so the file's writer remembers the first one);
//! a log dropped unfinished (an error, a panic) removes its partial file, and a crash leaves at
//! most the partial file: never a truncated log under the final name.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use foxglove::messages::{
    CircleAnnotation, Color, FrameTransform, FrameTransforms, ImageAnnotations, JointState, JointStates,
    Point2 as ImagePoint, PointsAnnotation, RawImage, SceneUpdate, Timestamp, Vector3, points_annotation,
};
use foxglove::{Channel, Context, McapAttachment, McapCompression, McapWriteOptions, McapWriterHandle};
use twolink_kin::{Arm, JointPos, Point2};

use crate::foxglove::{self as fx, ControlState, about_z, point, timestamp};
use crate::scene::{CSpaceImage, LogScene};
use crate::{Error, Result, RunSample};
use twolink_kin::param::ParamError;

/// The compression of the log's chunks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LogCompression {
    /// zstd (the default).
    #[default]
    Zstd,
    /// Uncompressed chunks.
    None,
}

/// What a log records and how often. Build with `..LogOptions::default()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOptions {
    /// Chunk compression.
    pub compression: LogCompression,
    /// Write `/control` every this many steps (default 4: 250 Hz at 1 kHz; 1 for every step).
    pub signals_every: u32,
    /// Write `/joint_states` and `/tf` and add a point to the tip and C-space trails every this
    /// many steps (default 10: 100 Hz at 1 kHz).
    pub frames_every: u32,
    /// Write `/tip_paths` and `/cspace/marks` every this many steps (default 100: 10 Hz at 1 kHz).
    pub scene_every: u32,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self { compression: LogCompression::Zstd, signals_every: 4, frames_every: 10, scene_every: 100 }
    }
}

/// One topic table: the [`Topic`] enum, its names, and the typed channels, from one line per
/// topic (`Variant => channel_field: MessageType = "/name"`), so a topic's name, channel and
/// schema cannot drift apart.
macro_rules! topics {
    ($( $(#[$doc:meta])* $variant:ident => $field:ident: $ty:ty = $name:literal, )*) => {
        /// The topics of a run log, in the order they are listed (see the module documentation).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Topic {
            $( $(#[$doc])* $variant, )*
        }

        impl Topic {
            /// Every topic, in order.
            pub const ALL: [Topic; [$(stringify!($variant)),*].len()] = [$(Topic::$variant),*];

            /// The topic's name, e.g. `/joint_states`.
            pub const fn name(self) -> &'static str {
                match self { $(Topic::$variant => $name,)* }
            }

            /// The name of the topic's schema, e.g. `foxglove.JointStates`.
            pub fn schema_name(self) -> String {
                match self {
                    $(Topic::$variant => <$ty as foxglove::Encode>::get_schema()
                        .map(|s| s.name)
                        .unwrap_or_default(),)*
                }
            }
        }

        struct Channels {
            $( $field: Channel<$ty>, )*
        }

        impl Channels {
            fn new(ctx: &Arc<Context>) -> Self {
                Self { $( $field: ctx.channel_builder($name).build::<$ty>(), )* }
            }
        }
    };
}

topics! {
    /// `/control` (`controlstate.ControlState`): one control step, everything the loop computed.
    Control => control: ControlState = "/control",
    /// `/joint_states` (`foxglove.JointStates`): the true angles, velocities and motor torques.
    JointStates => joint_states: JointStates = "/joint_states",
    /// `/tf` (`foxglove.FrameTransforms`): `world → link1 → link2 → tip`.
    Tf => tf: FrameTransforms = "/tf",
    /// `/arm` (`foxglove.SceneUpdate`): the base and the link bodies.
    Arm => arm: SceneUpdate = "/arm",
    /// `/scene` (`foxglove.SceneUpdate`): the obstacles, the reach annulus, the planned and the
    /// reference tip paths.
    Scene => scene: SceneUpdate = "/scene",
    /// `/tip_paths` (`foxglove.SceneUpdate`): the measured tip path so far.
    TipPaths => tip_paths: SceneUpdate = "/tip_paths",
    /// `/cspace` (`foxglove.RawImage`): the C-space grid.
    CSpace => cspace: RawImage = "/cspace",
    /// `/cspace/marks` (`foxglove.ImageAnnotations`): configurations over the C-space image.
    CSpaceMarks => cspace_marks: ImageAnnotations = "/cspace/marks",
}

/// The number of topics.
pub const TOPIC_COUNT: usize = Topic::ALL.len();

/// What a finished log holds.
#[derive(Clone, Debug, PartialEq)]
pub struct LogSummary {
    /// The final path.
    pub path: PathBuf,
    /// Messages per topic, in [`Topic::ALL`] order (index with `topic as usize`).
    pub messages: [u64; TOPIC_COUNT],
    /// First and last log time, nanoseconds.
    pub time_range_ns: Option<(u64, u64)>,
}

impl LogSummary {
    /// The messages written on `topic`.
    pub fn count(&self, topic: Topic) -> u64 {
        self.messages[topic as usize]
    }
}

/// The log file under the SDK's writer: a buffered file that remembers its first write error
/// (the SDK's channels log without returning one).
struct TrackedFile {
    file: BufWriter<File>,
    error: Arc<Mutex<Option<io::Error>>>,
}

impl TrackedFile {
    fn track<T>(&self, r: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &r
            && let Ok(mut slot) = self.error.lock()
            && slot.is_none()
        {
            *slot = Some(io::Error::new(e.kind(), e.to_string()));
        }
        r
    }
}

impl Write for TrackedFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.file.write(buf);
        self.track(r)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        let r = self.file.write_all(buf);
        self.track(r)
    }
    fn flush(&mut self) -> io::Result<()> {
        let r = self.file.flush();
        self.track(r)
    }
}

impl Seek for TrackedFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        let r = self.file.seek(pos);
        self.track(r)
    }
}

/// Where the C-space marks go: the image's geometry and the planned path in pixels.
#[derive(Clone, Debug)]
struct ImageFrame {
    shape: [usize; 2],
    q1_range_rad: [f64; 2],
    q2_range_rad: [f64; 2],
    planned: Vec<ImagePoint>,
}

impl ImageFrame {
    fn pixel(&self, q: JointPos) -> ImagePoint {
        let image = CSpaceImage {
            free: &[],
            shape: self.shape,
            q1_range_rad: self.q1_range_rad,
            q2_range_rad: self.q2_range_rad,
        };
        let [x, y] = image.pixel_of(q);
        ImagePoint { x, y }
    }
}

/// The zstd level of the chunks.
const ZSTD_LEVEL: u32 = 1;

/// The tip travel between two points of the measured tip trail, metres.
const TRAIL_STEP_M: f64 = 1e-3;
/// The travel between two points of the C-space trail, image pixels.
const TRAIL_STEP_PX: f64 = 0.5;

/// An MCAP log being written. Create with [`McapLog::create`] (the arm alone) or
/// [`McapLog::create_with_scene`], feed with [`McapLog::write`] (the runner does it when given
/// the log), close with [`McapLog::finish`].
pub struct McapLog {
    handle: Option<McapWriterHandle<TrackedFile>>,
    error: Arc<Mutex<Option<io::Error>>>,
    ch: Channels,
    // the channels' context: each log has its own, so logs written at once never mix
    _ctx: Arc<Context>,
    partial: PathBuf,
    path: PathBuf,
    arm: Arm,
    opts: LogOptions,
    pub(crate) controlled: [bool; 2],
    counts: [u64; TOPIC_COUNT],
    steps: u64,
    time_range_ns: Option<(u64, u64)>,
    // the per-step messages, kept to be refilled (no allocation per step)
    true_js: JointStates,
    tf: FrameTransforms,
    // the trails: the measured tip path (world) and configurations (image pixels)
    tip_trail: Vec<Point2>,
    image: Option<ImageFrame>,
    image_trail: Vec<ImagePoint>,
    last: Option<(u64, JointPos, JointPos)>,
    last_trails_step: Option<u64>,
}

impl std::fmt::Debug for McapLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLog")
            .field("path", &self.path)
            .field("steps", &self.steps)
            .field("messages", &self.counts)
            .finish_non_exhaustive()
    }
}

/// Nanoseconds of simulated time (rounded to the nearest nanosecond).
pub fn time_ns(t_s: f64) -> u64 {
    (t_s * 1e9).round().max(0.0) as u64
}

fn joints(names: [&str; 2]) -> JointStates {
    JointStates {
        timestamp: Some(Timestamp::default()),
        joints: names.map(|n| JointState { name: n.to_string(), ..JointState::default() }).to_vec(),
    }
}

const JOINT_NAMES: [&str; 2] = ["joint1", "joint2"];

impl McapLog {
    /// Starts a log of `arm` alone that will be `path` once finished: [`McapLog::create_with_scene`]
    /// with an empty scene.
    ///
    /// # Errors
    /// As [`McapLog::create_with_scene`].
    pub fn create(path: impl AsRef<Path>, arm: &Arm, opts: &LogOptions) -> Result<McapLog> {
        McapLog::create_with_scene(path, arm, &LogScene::default(), opts)
    }

    /// Starts a log that will be `path` once finished (written to `path` + `.partial` until then),
    /// with the metadata, the arm, and `scene` (its obstacles, reach annulus, planned path and
    /// C-space image) at t = 0.
    ///
    /// # Errors
    /// [`Error::Io`] if the partial file cannot be created or written, [`Error::Log`] if the
    /// SDK's writer fails, [`Error::Param`] for a zero rate in `opts`, [`ParamError::Invalid`] for
    /// a C-space image whose bytes do not match its shape.
    pub fn create_with_scene(
        path: impl AsRef<Path>,
        arm: &Arm,
        scene: &LogScene<'_>,
        opts: &LogOptions,
    ) -> Result<McapLog> {
        for (field, v) in [
            ("log.signals_every", opts.signals_every),
            ("log.frames_every", opts.frames_every),
            ("log.scene_every", opts.scene_every),
        ] {
            if v == 0 {
                return Err(twolink_kin::param::ParamError::OutOfRange {
                    field: field.into(),
                    value: 0.0,
                    expected: "must be at least 1",
                }
                .into());
            }
        }
        if let Some(c) = &scene.cspace
            && c.free.len() != c.shape[0] * c.shape[1]
        {
            return Err(Error::from(ParamError::Invalid {
                field: "scene.cspace.free".into(),
                problem: format!("{} bytes for a {} × {} grid", c.free.len(), c.shape[0], c.shape[1]),
            }));
        }
        let path = path.as_ref().to_path_buf();
        let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
        name.push(".partial");
        let partial = path.with_file_name(name);
        let file = File::create(&partial).map_err(|source| Error::Io { path: partial.clone(), source })?;
        let error = Arc::new(Mutex::new(None));
        let tracked = TrackedFile { file: BufWriter::with_capacity(1 << 16, file), error: error.clone() };
        let options = McapWriteOptions::new()
            .compression(match opts.compression {
                LogCompression::Zstd => Some(McapCompression::Zstd),
                LogCompression::None => None,
            })
            // compress on the simulating thread: the machine's other cores are not ours
            .compression_threads(0)
            // zstd level 1 rather than the default 3: about a third less compression time per
            // step for files about 5 % larger (docs/control.md, "Speed")
            .compression_level(ZSTD_LEVEL)
            .profile("");
        let ctx = Context::new();
        let handle = ctx.mcap_writer_with_options(options).create(tracked);
        let mut log = McapLog {
            handle: None,
            error,
            ch: Channels::new(&ctx),
            _ctx: ctx,
            partial,
            path,
            arm: *arm,
            opts: *opts,
            controlled: [true; 2],
            counts: [0; TOPIC_COUNT],
            steps: 0,
            time_range_ns: None,
            true_js: joints(JOINT_NAMES),
            tf: FrameTransforms {
                transforms: [("world", "link1"), ("link1", "link2"), ("link2", "tip")]
                    .map(|(parent, child)| FrameTransform {
                        parent_frame_id: parent.into(),
                        child_frame_id: child.into(),
                        ..FrameTransform::default()
                    })
                    .to_vec(),
            },
            tip_trail: Vec::new(),
            image: scene.cspace.as_ref().map(|c| {
                let mut f = ImageFrame {
                    shape: c.shape,
                    q1_range_rad: c.q1_range_rad,
                    q2_range_rad: c.q2_range_rad,
                    planned: Vec::new(),
                };
                f.planned = scene.planned_path.iter().map(|q| f.pixel(*q)).collect();
                f
            }),
            image_trail: Vec::new(),
            last: None,
            last_trails_step: None,
        };
        // the partial file is removed by Drop from here on
        log.handle = Some(handle.map_err(|e| log.sdk_error(e))?);
        log.write_header(scene)?;
        Ok(log)
    }

    fn sdk_error(&self, e: foxglove::FoxgloveError) -> Error {
        match self.take_io_error() {
            Some(source) => Error::Io { path: self.partial.clone(), source },
            None => Error::Log { path: self.partial.clone(), source: e },
        }
    }

    fn take_io_error(&self) -> Option<io::Error> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    fn check_io(&self) -> Result<()> {
        match self.take_io_error() {
            Some(source) => Err(Error::Io { path: self.partial.clone(), source }),
            None => Ok(()),
        }
    }

    fn write_header(&mut self, scene: &LogScene<'_>) -> Result<()> {
        let handle = self.handle.as_ref().expect("an unfinished log has its writer");
        let [l1, l2] = *self.arm.links();
        let mut twolink = BTreeMap::from([
            ("link_lengths_m".to_string(), format!("[{}, {}]", l1.length_m, l2.length_m)),
            ("link_widths_m".to_string(), format!("[{}, {}]", l1.width_m, l2.width_m)),
            ("link_overhangs_m".to_string(), format!("[{}, {}]", l1.overhang_m, l2.overhang_m)),
            ("link_heights_m".to_string(), format!("[{}, {}]", l1.height_m, l2.height_m)),
            ("reach_m".to_string(), format!("[{}, {}]", self.arm.reach_min_m(), self.arm.reach_max_m())),
            ("joints".to_string(), "[\"joint1\", \"joint2\"]".to_string()),
            ("time".to_string(), "simulated time, ns from the start of the run".to_string()),
            ("library".to_string(), concat!("twolink-sim ", env!("CARGO_PKG_VERSION")).to_string()),
        ]);
        if let Some(c) = &scene.cspace {
            twolink.insert("cspace_shape".into(), format!("[{}, {}]", c.shape[0], c.shape[1]));
            twolink.insert(
                "cspace_axes".into(),
                format!(
                    "x: q1 from {} to {} rad (left to right); y: q2 from {} to {} rad (bottom to top)",
                    c.q1_range_rad[0], c.q1_range_rad[1], c.q2_range_rad[0], c.q2_range_rad[1]
                ),
            );
        }
        handle.write_metadata("twolink", twolink).map_err(|e| self.sdk_error(e))?;
        if scene.scene_toml.is_some() || !scene.obstacles.is_empty() {
            let obstacles: Vec<serde_json::Value> = scene
                .obstacles
                .iter()
                .map(|o| serde_json::json!({"name": o.name, "kind": o.kind, "index": o.index}))
                .collect();
            let mut meta = BTreeMap::from([
                ("obstacles".to_string(), serde_json::Value::from(obstacles).to_string()),
                ("margin_m".to_string(), scene.margin_m.to_string()),
            ]);
            if let Some(src) = scene.scene_source {
                meta.insert("source".into(), src.to_string());
            }
            if let Some(toml) = scene.scene_toml {
                meta.insert("toml".into(), toml.to_string());
            }
            handle.write_metadata("scene", meta).map_err(|e| self.sdk_error(e))?;
            if let Some(toml) = scene.scene_toml {
                handle
                    .attach(&McapAttachment {
                        log_time: 0,
                        create_time: 0,
                        name: "scene.toml".into(),
                        media_type: "application/toml".into(),
                        data: Cow::Borrowed(toml.as_bytes()),
                    })
                    .map_err(|e| self.sdk_error(e))?;
            }
        }
        let t0 = Timestamp::default();
        let arm = SceneUpdate { deletions: Vec::new(), entities: fx::arm_entities(&self.arm, t0) };
        put(&mut self.counts, &mut self.time_range_ns, Topic::Arm, &self.ch.arm, &arm, 0);
        let entities = fx::scene_entities(&self.arm, scene, t0);
        let update = SceneUpdate { deletions: Vec::new(), entities };
        put(&mut self.counts, &mut self.time_range_ns, Topic::Scene, &self.ch.scene, &update, 0);
        if let Some(c) = &scene.cspace {
            let image = cspace_image(c, t0);
            put(&mut self.counts, &mut self.time_range_ns, Topic::CSpace, &self.ch.cspace, &image, 0);
        }
        self.check_io()
    }

    /// The final path of the log.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds the reference path of the tip to the `/scene` at `t_s` (the runner does it once, at
    /// the start of a run).
    ///
    /// # Errors
    /// [`Error::Io`] if writing has failed.
    pub fn write_reference_path(&mut self, t_s: f64, tip_path_m: &[Point2]) -> Result<()> {
        let t_ns = time_ns(t_s);
        let (_, z1) = fx::heights(&self.arm);
        let mut e = fx::entity(timestamp(t_ns), "world", "reference_tip_path");
        e.lines.push(fx::line(
            tip_path_m.iter().copied(),
            z1,
            0.003,
            Some(Color { r: 0.2, g: 0.6, b: 1.0, a: 0.9 }),
            false,
        ));
        let update = SceneUpdate { deletions: Vec::new(), entities: vec![e] };
        put(&mut self.counts, &mut self.time_range_ns, Topic::Scene, &self.ch.scene, &update, t_ns);
        self.check_io()
    }

    /// Writes one step of a run: `/control` every `signals_every` steps, `/joint_states` and `/tf`
    /// every `frames_every`, the trails every `scene_every` (all on the first step).
    ///
    /// # Errors
    /// [`Error::Io`] if a write to the file has failed (checked every `scene_every` steps).
    pub fn write(&mut self, s: &RunSample) -> Result<()> {
        let t_ns = time_ns(s.t_s);
        let ts = timestamp(t_ns);
        let k = self.steps;
        self.steps += 1;
        let (counts, range) = (&mut self.counts, &mut self.time_range_ns);
        let r = &s.reference;
        if k.is_multiple_of(u64::from(self.opts.signals_every)) {
            let f = &s.feedback;
            let reference_tip = self.arm.tip(r.q);
            let state = ControlState {
                timestamp: ts,
                q_rad: [s.q.q1, s.q.q2],
                qd_rad_s: [s.qd.x, s.qd.y],
                torque_nm: [s.torque_nm.x, s.torque_nm.y],
                measured_rad: [s.measured.q1, s.measured.q2],
                reference_rad: [r.q.q1, r.q.q2],
                reference_rad_s: [r.qd.x, r.qd.y],
                reference_rad_s2: [r.qdd.x, r.qdd.y],
                controlled: self.controlled,
                error_rad: [r.q.q1 - s.measured.q1, r.q.q2 - s.measured.q2],
                p: [f[0].p, f[1].p],
                i: [f[0].i, f[1].i],
                d: [f[0].d, f[1].d],
                output: [f[0].u, f[1].u],
                saturated: [f[0].saturated, f[1].saturated],
                feedforward_nm: [s.feedforward_nm.x, s.feedforward_nm.y],
                command: s.command,
                tip_m: point(s.tip_m, 0.0),
                tip_measured_m: point(self.arm.tip(s.measured), 0.0),
                tip_reference_m: point(reference_tip, 0.0),
                tip_error_m: (s.tip_m - reference_tip).norm(),
            };
            put(counts, range, Topic::Control, &self.ch.control, &state, t_ns);
        }
        self.last = Some((t_ns, s.measured, s.reference.q));
        if k.is_multiple_of(u64::from(self.opts.frames_every)) {
            set_joints(&mut self.true_js, ts, |j, js| {
                js.position = Some(s.q[j]);
                js.velocity = Some(s.qd[j]);
                js.effort = Some(s.torque_nm[j]);
            });
            put(counts, range, Topic::JointStates, &self.ch.joint_states, &self.true_js, t_ns);
            let (a1, a2) = (self.arm.a1(), self.arm.a2());
            for (tf, (x, theta)) in
                self.tf.transforms.iter_mut().zip([(0.0, s.q.q1), (a1, s.q.q2), (a2, 0.0)])
            {
                tf.timestamp = Some(ts);
                tf.translation = Some(Vector3 { x, y: 0.0, z: 0.0 });
                tf.rotation = Some(about_z(theta));
            }
            put(counts, range, Topic::Tf, &self.ch.tf, &self.tf, t_ns);
            // the trails keep a point only once it has moved on from the last one kept (1 mm of
            // tip travel, half a pixel of the C-space image): a resting arm adds nothing, and the
            // republished trails stay a few hundred points
            let tip = self.arm.tip(s.measured);
            if self.tip_trail.last().is_none_or(|p| (tip - p).norm() >= TRAIL_STEP_M) {
                self.tip_trail.push(tip);
            }
            if let Some(image) = &self.image {
                let px = image.pixel(s.measured);
                if self.image_trail.last().is_none_or(|p| (px.x - p.x).hypot(px.y - p.y) >= TRAIL_STEP_PX) {
                    self.image_trail.push(px);
                }
            }
        }
        if k.is_multiple_of(u64::from(self.opts.scene_every)) {
            self.write_trails(k)?;
        }
        Ok(())
    }

    /// `/tip_paths` and `/cspace/marks` at the last written step.
    fn write_trails(&mut self, step: u64) -> Result<()> {
        let Some((t_ns, measured, reference)) = self.last else { return Ok(()) };
        let ts = timestamp(t_ns);
        let (_, z1) = fx::heights(&self.arm);
        let mut e = fx::entity(ts, "world", "measured_tip_path");
        let red = Some(Color { r: 0.85, g: 0.15, b: 0.15, a: 0.95 });
        e.lines.push(fx::line(self.tip_trail.iter().copied(), z1, 0.003, red, false));
        let update = SceneUpdate { deletions: Vec::new(), entities: vec![e] };
        put(&mut self.counts, &mut self.time_range_ns, Topic::TipPaths, &self.ch.tip_paths, &update, t_ns);
        if let Some(image) = &self.image {
            let color = |r, g, b, a| Some(Color { r, g, b, a });
            let strip = |points: Vec<ImagePoint>, c: Option<Color>| PointsAnnotation {
                timestamp: Some(ts),
                r#type: points_annotation::Type::LineStrip as i32,
                points,
                outline_color: c,
                thickness: 1.5,
                ..PointsAnnotation::default()
            };
            let circle = |q: JointPos, d: f64, c: Option<Color>| CircleAnnotation {
                timestamp: Some(ts),
                position: Some(image.pixel(q)),
                diameter: d,
                thickness: 2.0,
                fill_color: c,
                outline_color: c,
                ..CircleAnnotation::default()
            };
            let marks = ImageAnnotations {
                timestamp: Some(ts),
                circles: vec![circle(reference, 6.0, color(0.2, 0.6, 1.0, 1.0)), circle(measured, 8.0, red)],
                points: vec![
                    strip(image.planned.clone(), color(0.1, 0.7, 0.2, 1.0)),
                    strip(self.image_trail.clone(), color(0.85, 0.15, 0.15, 0.8)),
                ],
                ..ImageAnnotations::default()
            };
            put(
                &mut self.counts,
                &mut self.time_range_ns,
                Topic::CSpaceMarks,
                &self.ch.cspace_marks,
                &marks,
                t_ns,
            );
        }
        self.last_trails_step = Some(step);
        self.check_io()
    }

    /// Writes the trails at the last step (if they are not there yet), finishes the file
    /// (summary, index, footer), flushes it and renames it to its final path.
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Log`]; the partial file is removed.
    pub fn finish(mut self) -> Result<LogSummary> {
        let result = (|| {
            if self.steps > 0 && self.last_trails_step != Some(self.steps - 1) {
                self.write_trails(self.steps - 1)?;
            }
            let handle = self.handle.take().expect("an unfinished log has its writer");
            let tracked = handle.close().map_err(|e| self.sdk_error(e))?;
            self.check_io()?;
            let partial = self.partial.clone();
            let file = tracked
                .file
                .into_inner()
                .map_err(|e| Error::Io { path: partial.clone(), source: e.into_error() })?;
            file.sync_all().map_err(|source| Error::Io { path: partial.clone(), source })?;
            drop(file);
            std::fs::rename(&partial, &self.path)
                .map_err(|source| Error::Io { path: self.path.clone(), source })
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.partial);
        }
        result?;
        Ok(LogSummary { path: self.path.clone(), messages: self.counts, time_range_ns: self.time_range_ns })
    }
}

impl Drop for McapLog {
    fn drop(&mut self) {
        if let Some(handle) = self.handle.take() {
            // not finished: the run failed; leave nothing behind
            drop(handle);
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

fn set_joints(js: &mut JointStates, ts: Timestamp, mut f: impl FnMut(usize, &mut JointState)) {
    js.timestamp = Some(ts);
    for (j, joint) in js.joints.iter_mut().enumerate() {
        f(j, joint);
    }
}

/// Logs `msg` on `channel` at `t_ns` and counts it.
fn put<T: foxglove::Encode>(
    counts: &mut [u64; TOPIC_COUNT],
    range: &mut Option<(u64, u64)>,
    topic: Topic,
    channel: &Channel<T>,
    msg: &T,
    t_ns: u64,
) {
    channel.log_with_time(msg, t_ns);
    counts[topic as usize] += 1;
    *range = Some(match *range {
        None => (t_ns, t_ns),
        Some((a, b)) => (a.min(t_ns), b.max(t_ns)),
    });
}

/// The C-space grid as an `rgb8` image: q1 to the right, q2 up, free cells light, obstacles dark.
fn cspace_image(c: &CSpaceImage<'_>, t: Timestamp) -> RawImage {
    let [n1, n2] = c.shape;
    let mut data = Vec::with_capacity(3 * n1 * n2);
    for row in 0..n2 {
        let j = n2 - 1 - row;
        for i in 0..n1 {
            let rgb: [u8; 3] = if c.free[i * n2 + j] != 0 { [245, 245, 240] } else { [70, 70, 80] };
            data.extend_from_slice(&rgb);
        }
    }
    RawImage {
        timestamp: Some(t),
        frame_id: "cspace".into(),
        width: n1 as u32,
        height: n2 as u32,
        encoding: "rgb8".into(),
        step: 3 * n1 as u32,
        data: data.into(),
    }
}
