//! Both joints' controllers together: one [`Pid`] per controlled joint (a joint may be left
//! free) plus the optional computed-torque feed-forward, stepped once per sample time. This is
//! the control law of every closed loop: `twolink-sim`'s `run` steps it, nothing re-implements it.
//!
//! The output is the plant's **command**, in the plant's units:
//! `cmdⱼ = output_gainⱼ · uⱼ + τ_ff,ⱼ / torque_per_commandⱼ` (0 for a free joint), with `uⱼ` joint
//! j's (saturated) PID output and `τ_ff = M(q_r)·q̈_r + C(q_r, q̇_r)·q̇_r` from the reference sample
//! (0 when feed-forward is off), plus the drives' rotor inertia and friction when the controller
//! knows them ([`Controller::with_drive_terms`], [`crate::drive_feedforward`]). `output_gain` is the command per unit of PID output and
//! `torque_per_command_nm` the torque one unit of command stands for: both are the plant's to say
//! (`twolink-sim`'s `PlantParams::command_per_output` and `torque_per_command_nm`). A plant
//! commanded in N·m has `torque_per_command_nm = 1`, so `cmd = τ = k·u + τ_ff`. The saturation
//! applies to the PID output only, as in the thesis' blocks.

use twolink_kin::{Arm, JointPos, Vector2};

use crate::error::Result;
use crate::{DriveTerms, Pid, PidOutput, PidParams, Sample, drive_feedforward};
use twolink_kin::param::finite;

/// How one joint is driven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointControl {
    /// Closed loop with these PID parameters.
    Pid(PidParams),
    /// No controller: zero command (the joint moves only as the other one swings it).
    Free,
}

/// What one controller step produced for both joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    /// The command to send to the plant, in its units (N·m for a plant commanded in torque).
    pub command: [f64; 2],
    /// The joint torques the command stands for (`torque_per_command_nm · command`), N·m.
    pub torque_nm: Vector2,
    /// Each joint's PID output and terms.
    pub feedback: [PidOutput; 2],
    /// The feed-forward torques (zero when off), N·m; a free joint does not apply its own.
    pub feedforward_nm: Vector2,
}

/// Two joint controllers and the optional feed-forward. Build from a scene with
/// [`crate::ControlSpec::build`] or directly with [`Controller::new`].
///
/// ```
/// use twolink_ctrl::{Controller, JointControl, PidParams, Sample};
/// use twolink_kin::{Arm, JointPos, Vector2};
/// let joints = [JointControl::Pid(PidParams::sim(0)), JointControl::Pid(PidParams::sim(1))];
/// // a plant commanded in N·m: one unit of command is 1 N·m
/// let mut c = Controller::new(joints, 0.001, [1.0, 1.0], [1.0, 1.0], true, Arm::sim()).unwrap();
/// let reference = Sample { t_s: 0.0, q: JointPos::new(0.1, 0.0), qd: Vector2::zeros(), qdd: Vector2::new(1.0, 0.0) };
/// let out = c.step(&reference, JointPos::new(0.1, 0.0));
/// // measured on the reference: no feedback, the torque is the feed-forward
/// assert_eq!(out.feedback[0].u, 0.0);
/// assert_eq!(out.torque_nm, Arm::sim().inverse_dynamics(reference.q, reference.qd, reference.qdd));
/// assert_eq!(out.command, [out.torque_nm.x, out.torque_nm.y]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    pids: [Option<Pid>; 2],
    output_gain: [f64; 2],
    torque_per_command_nm: [f64; 2],
    feedforward: bool,
    model: Arm,
    drive: DriveTerms,
}

impl Controller {
    /// Two joints stepping every `sample_time_s`; `output_gain` is the plant command per unit
    /// of PID output, `torque_per_command_nm` the torque one unit of command stands for (it
    /// converts the feed-forward into command units); with `feedforward` the computed torque of
    /// `model` is added.
    ///
    /// # Errors
    /// As [`Pid::new`] (fields named `joint<j>.<field>`), or [`crate::Error::Param`]
    /// for a non-finite gain or a torque per command that is not
    /// finite and positive.
    pub fn new(
        joints: [JointControl; 2],
        sample_time_s: f64,
        output_gain: [f64; 2],
        torque_per_command_nm: [f64; 2],
        feedforward: bool,
        model: Arm,
    ) -> Result<Self> {
        for j in 0..2 {
            if let JointControl::Pid(p) = &joints[j] {
                p.check(sample_time_s, &|f| format!("joint{}.{f}", j + 1))?;
            }
            finite(format!("output_gain[{j}]"), output_gain[j])?;
            twolink_kin::param::positive(format!("torque_per_command_nm[{j}]"), torque_per_command_nm[j])?;
        }
        Ok(Self::from_checked(joints, sample_time_s, output_gain, torque_per_command_nm, feedforward, model))
    }

    pub(crate) fn from_checked(
        joints: [JointControl; 2],
        sample_time_s: f64,
        output_gain: [f64; 2],
        torque_per_command_nm: [f64; 2],
        feedforward: bool,
        model: Arm,
    ) -> Self {
        let pids = joints.map(|c| match c {
            JointControl::Pid(p) => Some(Pid::new_unchecked(p, sample_time_s)),
            JointControl::Free => None,
        });
        Self { pids, output_gain, torque_per_command_nm, feedforward, model, drive: DriveTerms::default() }
    }

    /// The same controller whose feed-forward also pays for the drives' rotor inertia and
    /// friction (`twolink-sim`'s `PlantModel::drive_terms` says what a plant has).
    ///
    /// ```
    /// use twolink_ctrl::{Controller, DriveTerms, JointControl, PidParams, Sample};
    /// use twolink_kin::{Arm, JointPos, Vector2};
    /// let joints = [JointControl::Pid(PidParams::sim(0)), JointControl::Pid(PidParams::sim(1))];
    /// let c = Controller::new(joints, 0.001, [1.0, 1.0], [1.0, 1.0], true, Arm::sim()).unwrap();
    /// let drag = DriveTerms { viscous_nm_s_rad: [0.5, 0.0], ..DriveTerms::default() };
    /// let mut c = c.with_drive_terms(drag).unwrap();
    /// let r = Sample { t_s: 0.0, q: JointPos::ZERO, qd: Vector2::new(2.0, 0.0), qdd: Vector2::zeros() };
    /// let rigid = Arm::sim().inverse_dynamics(r.q, r.qd, r.qdd);
    /// assert!((c.step(&r, JointPos::ZERO).feedforward_nm.x - rigid.x - 1.0).abs() < 1e-12);
    /// ```
    ///
    /// # Errors
    /// [`DriveTerms::check`]'s.
    pub fn with_drive_terms(mut self, drive: DriveTerms) -> Result<Self> {
        drive.check()?;
        self.drive = drive;
        Ok(self)
    }

    /// The drive terms of the feed-forward (zero: the rigid arm alone).
    pub fn drive_terms(&self) -> &DriveTerms {
        &self.drive
    }

    /// One sample: the reference (from [`crate::Trajectory::sample`]) and the measured joint
    /// angles in, the plant command out.
    #[inline]
    pub fn step(&mut self, reference: &Sample, measured: JointPos) -> ControlOutput {
        let mut feedback = [PidOutput::default(); 2];
        for (j, pid) in self.pids.iter_mut().enumerate() {
            if let Some(pid) = pid {
                feedback[j] = pid.step(reference.q[j], measured[j]);
            }
        }
        let feedforward_nm = if self.feedforward {
            drive_feedforward(&self.model, &self.drive, reference)
        } else {
            Vector2::zeros()
        };
        let command: [f64; 2] = std::array::from_fn(|j| {
            if self.pids[j].is_some() {
                self.output_gain[j] * feedback[j].u + feedforward_nm[j] / self.torque_per_command_nm[j]
            } else {
                0.0
            }
        });
        let torque_nm = Vector2::new(
            self.torque_per_command_nm[0] * command[0],
            self.torque_per_command_nm[1] * command[1],
        );
        ControlOutput { command, torque_nm, feedback, feedforward_nm }
    }

    /// Resets both PIDs to their initial conditions.
    pub fn reset(&mut self) {
        self.pids.iter_mut().flatten().for_each(Pid::reset);
    }

    /// Joint `j`'s controller (0 or 1); `None` for a free joint.
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn pid(&self, joint: usize) -> Option<&Pid> {
        self.pids[joint].as_ref()
    }

    /// Joint `j`'s controller, mutable (e.g. to [`Pid::set_state`]); `None` for a free joint.
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn pid_mut(&mut self, joint: usize) -> Option<&mut Pid> {
        self.pids[joint].as_mut()
    }

    /// Which joints have a controller.
    pub fn controlled(&self) -> [bool; 2] {
        [self.pids[0].is_some(), self.pids[1].is_some()]
    }

    /// Whether the feed-forward is on.
    pub fn has_feedforward(&self) -> bool {
        self.feedforward
    }

    /// The arm model of the feed-forward.
    pub fn model(&self) -> &Arm {
        &self.model
    }

    /// Plant command per unit of PID output, per joint.
    pub fn output_gain(&self) -> [f64; 2] {
        self.output_gain
    }

    /// The torque one unit of command stands for, per joint, N·m.
    pub fn torque_per_command_nm(&self) -> [f64; 2] {
        self.torque_per_command_nm
    }
}
