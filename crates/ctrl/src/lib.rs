//! From a planned joint path to joint references, and the controllers that follow them
//! (SPEC §3, §6).
//!
//! - **Profiles** ([`Profile`], [`quintic`]): linear or rest-to-rest quintic motion of each joint
//!   within a segment; the thesis' 6×6 system `M·A = Q` and its closed form.
//! - **Trajectories** ([`Trajectory`], [`Timing`]): one profile per segment of a path, timed by
//!   the `thesis`, `equal`, `distance` or `limits` policy, or as one jerk-limited motion through
//!   all waypoints (`smooth`, [`SmoothShape`]); [`Trajectory::sample`] at any time and
//!   [`Trajectory::table`] at the scene's rate (the thesis' `finalQ` tables, `trajectory_<k>.csv`),
//!   checked against joint, velocity and acceleration limits ([`Table::check`]).
//! - **Torques** ([`feedforward`], [`TorqueProfile`]): `twolink-kin`'s inverse dynamics along the
//!   reference.
//! - **Control** ([`Pid`], [`Controller`]): Simulink's "PID Controller (2DOF)" per joint in
//!   discrete time with saturation and anti-windup, the `sim`/`lab` gains, optional computed-torque
//!   feed-forward.
//! - **Metrics** ([`StepMetrics`]): overshoot, rise and settling times, steady-state error, IAE.
//! - **Scene tables** ([`TrajectorySpec`], [`ControlSpec`]).
//!
//! Units: radians, seconds, N·m; joint 1 is index 0. Nothing here knows obstacles or the plant.
//!
//! ```
//! use twolink_ctrl::{Pid, PidParams, Trajectory, TrajectorySpec};
//! use twolink_kin::JointPos;
//!
//! // the thesis' test path (SPEC §5; its waypoints are 1° grid cells), timed as the thesis did:
//! // 3 segments of 10 s / 4
//! let path = [
//!     JointPos::from_degrees(135.0, 90.0),
//!     JointPos::from_degrees(85.0, -135.0),
//!     JointPos::from_degrees(-137.0, 146.0),
//!     JointPos::from_degrees(-90.0, -90.0),
//! ];
//! let traj = Trajectory::new(&path, &TrajectorySpec::default()).unwrap();
//! assert_eq!(traj.segment_durations_s(), [2.5, 2.5, 2.5]);
//! let row = traj.sample(0.001);
//! assert_eq!(format!("{:.4e}", row.qd.x), "-1.6742e-6");
//!
//! // follow joint 1 with the simulation gains, one 1 ms step
//! let mut pid = Pid::new(PidParams::sim(0), 0.001).unwrap();
//! let out = pid.step(row.q.q1, path[0].q1);
//! assert!(out.u.abs() < 1e-3);
//! ```
#![warn(missing_docs)]

mod controller;
mod error;
mod metrics;
mod pid;
mod profile;
pub mod quintic;
mod smooth;
mod spec;
mod table;
mod timing;
mod torque;
mod trajectory;

pub use controller::{ControlOutput, Controller, JointControl};
pub use error::{Error, Quantity, Result};
pub use metrics::StepMetrics;
pub use pid::{AntiWindup, Discretization, LAB_OUTPUT_LIMIT, Pid, PidOutput, PidParams, PidState};
pub use profile::Profile;
pub use smooth::SmoothShape;
pub use spec::{ControlSpec, GainPreset, MAX_SAMPLES, TrajectorySpec};
pub use table::{LIMIT_SLACK, Peaks, Table};
pub use timing::{MotionLimits, Timing};
pub use torque::{COULOMB_SMOOTHING_RAD_S, DriveTerms, TorqueProfile, drive_feedforward, feedforward};
pub use trajectory::{Sample, Segment, Trajectory};
