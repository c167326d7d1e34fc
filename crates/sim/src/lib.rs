//! The physics plant of the two-link arm, closed-loop runs and MCAP logs (SPEC §6, the thesis'
//! Simscape model and lab arm in one).
//!
//! - [`Plant`] (`plant.rs`): the arm as a rapier2d multibody with `twolink-kin`'s mass
//!   properties, joint torques in, joint angles and velocities out, fixed step (1 kHz, 4
//!   sub-steps by default); with [`PlantParams::lab`] also the lab arm's friction and stiction,
//!   drive chain, encoders and measurement noise, each switchable ([`PlantParams`], the `[plant]`
//!   scene table [`PlantSpec`]). Checked against [`integrate_rk4`] of kin's forward dynamics.
//! - [`run`] (`run.rs`): the closed loop around it: a [`Reference`] (a `twolink-ctrl`
//!   [`Trajectory`](twolink_ctrl::Trajectory) or a step), one ctrl [`Pid`](twolink_ctrl::Pid) per
//!   joint or none ([`JointControl::Free`]), optional feed-forward; returns the time series
//!   [`Run`] (reference, measured and true angles, velocities, P/I/D terms and saturation,
//!   torques, tip), whose [`Run::measured_path`] is the motion to check against obstacles.
//! - [`PlantModel`] (`model.rs`): what a controller may know of the plant (drive gain, rotor
//!   inertia, friction): the plant-aware feed-forward torque and the motion limits the drive can
//!   deliver (the defaults of `timing = "smooth"`).
//! - [`identify`] (`identify.rs`): the drive gain, rotor inertia, viscous and Coulomb friction and
//!   breakaway torque of each joint from a logged run's commands and measured angles.
//! - [`step_test`] (`step.rs`): the thesis' step test; [`tune`] (`tune.rs`): automatic tuning of
//!   each joint's 2-DOF PID on the plant against step specs, with a robustness check.
//! - [`McapLog`] (`log.rs`, `foxglove.rs`): the run as an MCAP file Foxglove replays, written with
//!   the Foxglove SDK (protobuf, the [`Topic`] enum), with the scene around the arm when the
//!   caller describes it ([`LogScene`], `scene.rs`: obstacles, margin, reach, planned path,
//!   C-space image, scene file).
//!
//! Units: radians, seconds, N·m; joint 1 is index 0. Time is simulated time from the start pose.
//!
//! ```
//! use std::f64::consts::PI;
//! use twolink_ctrl::{PidParams, Trajectory, TrajectorySpec};
//! use twolink_kin::{Arm, JointPos};
//! use twolink_sim::{JointControl, PlantParams, Reference, RunOptions, run};
//!
//! // the thesis' lab scenario on the lab plant with the lab gains
//! let arm = Arm::lab();
//! let goal = JointPos::new(2.0 * PI / 3.0, -PI / 2.0);
//! let reference = Reference::Trajectory(Trajectory::new(&[JointPos::ZERO, goal], &TrajectorySpec::default()).unwrap());
//! let joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Pid(PidParams::lab(1))];
//! let out = run(&arm, &PlantParams::lab(), &reference, joints, &RunOptions::default(), None).unwrap();
//! let e = out.tracking_errors(&arm);
//! assert!(e.max_abs_rad[0] < 0.05 && e.max_abs_rad[1] < 0.05);
//! assert_eq!(out.measured_path().len(), 10_001);
//! ```
#![warn(missing_docs)]

mod error;
pub mod foxglove;
mod identify;
mod log;
mod model;
mod params;
mod plant;
mod record;
mod rk4;
mod run;
mod scene;
mod spec;
mod step;
mod tune;

pub use error::{Error, Result};
pub use identify::{IdentLog, Identified, JointIdent, MOVING_RAD_S, SMOOTHING_S, identify};
pub use log::{LogCompression, LogOptions, LogSummary, McapLog, TOPIC_COUNT, Topic, time_ns};
pub use model::{COULOMB_SMOOTHING_RAD_S, DeliverableLimits, PlantModel};
pub use params::{Drive, Encoder, Friction, Noise, PlantParams};
pub use plant::{Actuation, Plant, PlantState};
pub use record::{COLUMNS, Run, RunSample, TrackingErrors};
pub use rk4::{integrate_rk4, rk4_step};
pub use run::{JointControl, Reference, RunOptions, run};
pub use scene::{CSpaceImage, LogScene, ObstacleShape, SceneObstacle};
pub use spec::{DriveSpec, EncoderSpec, FrictionSpec, NoiseSpec, PlantPreset, PlantSpec};
pub use step::{Other, step_metrics, step_test};
pub use tune::{JointTune, StepSummary, TuneSpec, Tuned, WorstCase, plant_variants, tracking, tune};
