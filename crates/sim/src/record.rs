//! The result of a closed-loop run as time series: one [`RunSample`] per control step, and what
//! is computed from them (tracking errors, step metrics, the measured joint path, CSV columns).
//!
//! Row `k` is the instant `t_k = k·step_s`: the reference, the measurement and the true state at
//! `t_k`, the controller's terms and output computed from them, and the torque the plant applied
//! over `[t_k, t_k+1)`.

use twolink_ctrl::{PidOutput, Sample, StepMetrics};
use twolink_kin::{JointPos, Point2, Vector2};

use crate::Result;

/// One control step of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSample {
    /// Time, seconds.
    pub t_s: f64,
    /// The reference sample.
    pub reference: Sample,
    /// The joint angles the controller saw (encoder, noise), radians.
    pub measured: JointPos,
    /// The true joint angles, radians.
    pub q: JointPos,
    /// The true joint velocities, rad/s.
    pub qd: Vector2,
    /// Each joint's PID terms and output (all zero for an uncontrolled joint).
    pub feedback: [PidOutput; 2],
    /// Feed-forward torque, N·m (zero when off).
    pub feedforward_nm: Vector2,
    /// Command sent to the plant (after the drive's clamp, if any).
    pub command: [f64; 2],
    /// Motor torque applied over the step, N·m.
    pub torque_nm: Vector2,
    /// FK of the true joint angles, metres.
    pub tip_m: Point2,
}

/// Maximum and RMS of the tracking error `reference − true angle` per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingErrors {
    /// `max |e|` per joint, radians.
    pub max_abs_rad: [f64; 2],
    /// `sqrt(mean e²)` per joint, radians.
    pub rms_rad: [f64; 2],
    /// `max |tip − reference tip|`, metres.
    pub max_tip_m: f64,
}

/// A finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Which joints were controlled.
    pub controlled: [bool; 2],
    /// One row per control step.
    pub samples: Vec<RunSample>,
}

/// Names of the columns of [`Run::row`], in order, for `trajectory_<k>.csv` next to the reference
/// columns (`t_s, q1_rad, …`, which they do not repeat).
pub const COLUMNS: [&str; 26] = [
    "q1_meas_rad",
    "q2_meas_rad",
    "q1_true_rad",
    "q2_true_rad",
    "qd1_true_rad_s",
    "qd2_true_rad_s",
    "e1_rad",
    "e2_rad",
    "p1",
    "i1",
    "d1",
    "u1",
    "sat1",
    "p2",
    "i2",
    "d2",
    "u2",
    "sat2",
    "ff1_nm",
    "ff2_nm",
    "cmd1",
    "cmd2",
    "tau1_nm",
    "tau2_nm",
    "tip_x_m",
    "tip_y_m",
];

impl Run {
    /// Row `k` in the order of [`COLUMNS`]: `e = reference − true angle`, `sat` 0 or 1.
    ///
    /// # Panics
    /// If `k` is out of range.
    pub fn row(&self, k: usize) -> [f64; 26] {
        let s = &self.samples[k];
        let [f1, f2] = s.feedback;
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        [
            s.measured.q1,
            s.measured.q2,
            s.q.q1,
            s.q.q2,
            s.qd.x,
            s.qd.y,
            s.reference.q.q1 - s.q.q1,
            s.reference.q.q2 - s.q.q2,
            f1.p,
            f1.i,
            f1.d,
            f1.u,
            b(f1.saturated),
            f2.p,
            f2.i,
            f2.d,
            f2.u,
            b(f2.saturated),
            s.feedforward_nm.x,
            s.feedforward_nm.y,
            s.command[0],
            s.command[1],
            s.torque_nm.x,
            s.torque_nm.y,
            s.tip_m.x,
            s.tip_m.y,
        ]
    }

    /// The sample times, seconds.
    pub fn times_s(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.t_s).collect()
    }

    /// The measured joint path (what the encoders saw), one configuration per step: the motion to
    /// check against obstacles with the full-link geometry.
    pub fn measured_path(&self) -> Vec<JointPos> {
        self.samples.iter().map(|s| s.measured).collect()
    }

    /// The true joint path, one configuration per step.
    pub fn true_path(&self) -> Vec<JointPos> {
        self.samples.iter().map(|s| s.q).collect()
    }

    /// One joint's measured angle over time.
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn measured_joint(&self, joint: usize) -> Vec<f64> {
        self.samples.iter().map(|s| s.measured[joint]).collect()
    }

    /// The tracking errors of the true angles against the reference over the whole run.
    pub fn tracking_errors(&self, arm: &twolink_kin::Arm) -> TrackingErrors {
        let mut out = TrackingErrors { max_abs_rad: [0.0; 2], rms_rad: [0.0; 2], max_tip_m: 0.0 };
        for s in &self.samples {
            let e = s.reference.q - s.q;
            for j in 0..2 {
                out.max_abs_rad[j] = out.max_abs_rad[j].max(e[j].abs());
                out.rms_rad[j] += e[j] * e[j];
            }
            out.max_tip_m = out.max_tip_m.max((arm.tip(s.reference.q) - s.tip_m).norm());
        }
        let n = self.samples.len().max(1) as f64;
        out.rms_rad = out.rms_rad.map(|v| (v / n).sqrt());
        out
    }

    /// Step-response metrics of one joint's measured angle from `initial` to `target` (the
    /// thesis read its step tests off the encoder).
    ///
    /// # Errors
    /// As [`StepMetrics::from_response`] (no step, fewer than two samples).
    pub fn step_metrics(&self, joint: usize, initial: f64, target: f64) -> Result<StepMetrics> {
        Ok(StepMetrics::from_response(&self.times_s(), &self.measured_joint(joint), initial, target)?)
    }
}
