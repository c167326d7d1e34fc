//! Both joints' controllers together: one [`Pid`] per joint plus the optional computed-torque
//! feed-forward, stepped once per sample time by a plant simulation.
//!
//! `τⱼ = output_to_torque_nmⱼ · uⱼ + τ_ff,ⱼ`, with `uⱼ` joint j's (saturated) PID output and
//! `τ_ff = M(q_r)·q̈_r + C(q_r, q̇_r)·q̇_r` from the reference sample (0 when feed-forward is off).
//! The saturation applies to the PID output only, as in the thesis' blocks.

use twolink_kin::{Arm, JointPos, Vector2};

use crate::error::Result;
use crate::{Pid, PidOutput, PidParams, Sample, feedforward};
use twolink_kin::param::finite;

/// What one controller step produced for both joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    /// The joint torques to apply, N·m.
    pub torque_nm: Vector2,
    /// Each joint's PID output and terms.
    pub feedback: [PidOutput; 2],
    /// The feed-forward torques included in `torque_nm` (zero when off), N·m.
    pub feedforward_nm: Vector2,
}

/// Two joint controllers and the optional feed-forward. Build from a scene with
/// [`crate::ControlSpec::build`] or directly with [`Controller::new`].
///
/// ```
/// use twolink_ctrl::{Controller, PidParams, Sample};
/// use twolink_kin::{Arm, JointPos, Vector2};
/// let mut c = Controller::new([PidParams::sim(0), PidParams::sim(1)], 0.001, [1.0, 1.0], true, Arm::sim()).unwrap();
/// let reference = Sample { t_s: 0.0, q: JointPos::new(0.1, 0.0), qd: Vector2::zeros(), qdd: Vector2::new(1.0, 0.0) };
/// let out = c.step(&reference, JointPos::new(0.1, 0.0));
/// // measured on the reference: no feedback, the torque is the feed-forward
/// assert_eq!(out.feedback[0].u, 0.0);
/// assert_eq!(out.torque_nm, Arm::sim().inverse_dynamics(reference.q, reference.qd, reference.qdd));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    pids: [Pid; 2],
    output_to_torque_nm: [f64; 2],
    feedforward: bool,
    model: Arm,
}

impl Controller {
    /// Two controllers stepping every `sample_time_s`; `output_to_torque_nm` converts each PID
    /// output to N·m; with `feedforward` the computed torque of `model` is added.
    ///
    /// # Errors
    /// As [`Pid::new`] (fields named `joint<j>.<field>`), or [`crate::Error::NonFinite`] for a
    /// non-finite torque factor.
    pub fn new(
        params: [PidParams; 2],
        sample_time_s: f64,
        output_to_torque_nm: [f64; 2],
        feedforward: bool,
        model: Arm,
    ) -> Result<Self> {
        for (j, p) in params.iter().enumerate() {
            p.check(sample_time_s, &|f| format!("joint{}.{f}", j + 1))?;
            finite(format!("output_to_torque_nm[{j}]"), output_to_torque_nm[j])?;
        }
        Ok(Self::from_checked(params, sample_time_s, output_to_torque_nm, feedforward, model))
    }

    pub(crate) fn from_checked(
        params: [PidParams; 2],
        sample_time_s: f64,
        output_to_torque_nm: [f64; 2],
        feedforward: bool,
        model: Arm,
    ) -> Self {
        let pids =
            [Pid::new_unchecked(params[0], sample_time_s), Pid::new_unchecked(params[1], sample_time_s)];
        Self { pids, output_to_torque_nm, feedforward, model }
    }

    /// One sample: the reference (from [`crate::Trajectory::sample`]) and the measured joint
    /// angles in, the joint torques out.
    #[inline]
    pub fn step(&mut self, reference: &Sample, measured: JointPos) -> ControlOutput {
        let feedback =
            [self.pids[0].step(reference.q.q1, measured.q1), self.pids[1].step(reference.q.q2, measured.q2)];
        let feedforward_nm =
            if self.feedforward { feedforward(&self.model, reference) } else { Vector2::zeros() };
        let torque_nm = Vector2::new(
            self.output_to_torque_nm[0] * feedback[0].u,
            self.output_to_torque_nm[1] * feedback[1].u,
        ) + feedforward_nm;
        ControlOutput { torque_nm, feedback, feedforward_nm }
    }

    /// Resets both PIDs to their initial conditions.
    pub fn reset(&mut self) {
        self.pids.iter_mut().for_each(Pid::reset);
    }

    /// Joint `j`'s controller (0 or 1).
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn pid(&self, joint: usize) -> &Pid {
        &self.pids[joint]
    }

    /// Joint `j`'s controller, mutable (e.g. to [`Pid::set_state`]).
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn pid_mut(&mut self, joint: usize) -> &mut Pid {
        &mut self.pids[joint]
    }

    /// Whether the feed-forward is on.
    pub fn has_feedforward(&self) -> bool {
        self.feedforward
    }

    /// The arm model of the feed-forward.
    pub fn model(&self) -> &Arm {
        &self.model
    }

    /// N·m per unit of PID output, per joint.
    pub fn output_to_torque_nm(&self) -> [f64; 2] {
        self.output_to_torque_nm
    }
}
