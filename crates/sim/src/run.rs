//! The closed loop: a reference (a timed trajectory or a step), `twolink-ctrl`'s
//! [`Controller`] (one 2-DOF PID per joint, or none: the joint is left free, as in the thesis'
//! tests with one joint uncontrolled, and the optional computed-torque feed-forward), and the
//! [`Plant`], stepped together at the plant's fixed step.
//!
//! Per step `k` (time `t_k`): sample the reference, read the measurement, step the controller on
//! `(r_k, y_k)` (its command is in the plant's units: the plant's torque per unit of command
//! converts the feed-forward, see [`crate::PlantParams::torque_per_command_nm`]), send the command
//! to the plant, step the plant to `t_k+1`, and record everything ([`RunSample`]); with a log,
//! write the step to it.

pub use twolink_ctrl::JointControl;
use twolink_ctrl::{Controller, MAX_SAMPLES, Sample, Trajectory};
use twolink_kin::{Arm, JointPos};

use crate::{Error, McapLog, Plant, PlantModel, PlantParams, Result, Run, RunSample};
use twolink_kin::param::{ParamError, finite, positive};

/// What the closed loop follows.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// A timed trajectory; before 0 its start, after its end its goal, at rest.
    Trajectory(Trajectory),
    /// A step: `from` before `at_s`, `to` from `at_s` on, at rest.
    Step {
        /// The reference before the step (also the start pose).
        from: JointPos,
        /// The reference from `at_s` on.
        to: JointPos,
        /// When the step happens, seconds.
        at_s: f64,
    },
}

impl Reference {
    /// The reference at `t_s`.
    pub fn sample(&self, t_s: f64) -> Sample {
        match self {
            Reference::Trajectory(tr) => tr.sample(t_s),
            Reference::Step { from, to, at_s } => {
                Sample::at_rest(t_s, if t_s >= *at_s { *to } else { *from })
            }
        }
    }

    /// Where the motion starts: the trajectory's start, or the step's `from`.
    pub fn start(&self) -> JointPos {
        match self {
            Reference::Trajectory(tr) => tr.start(),
            Reference::Step { from, .. } => *from,
        }
    }
}

/// Options of a run. Build with `..RunOptions::default()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// Simulated time to run, seconds (the run has `round(duration_s / step_s) + 1` rows,
    /// `t = 0 … duration_s`, like the reference table).
    pub duration_s: f64,
    /// Add the feed-forward (default off, as in the thesis): the computed torque of the arm model
    /// plus the plant's rotor inertia and friction ([`PlantModel::drive_terms`]).
    pub feedforward: bool,
    /// Plant command per unit of PID output, per joint (default 1: the `sim` gains output N·m to
    /// the ideal plant, the `lab` gains output drive units to the lab plant's drive; a scene's
    /// is [`crate::PlantParams::command_per_output`]).
    pub output_gain: [f64; 2],
    /// Where the arm starts; `None`: [`Reference::start`].
    pub start: Option<JointPos>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self { duration_s: 10.0, feedforward: false, output_gain: [1.0, 1.0], start: None }
    }
}

/// Runs the closed loop on a new plant of `arm` with `plant` parameters and returns the time
/// series; with `log`, every step is also written to it (the caller finishes the log).
///
/// ```
/// use twolink_ctrl::PidParams;
/// use twolink_kin::{Arm, JointPos};
/// use twolink_sim::{JointControl, PlantParams, Reference, RunOptions, run};
///
/// // joint 2 steps 0 → π/2 on the ideal plant with the sim gains, joint 1 held at 0
/// let reference = Reference::Step { from: JointPos::ZERO, to: JointPos::new(0.0, std::f64::consts::FRAC_PI_2), at_s: 0.0 };
/// let joints = [JointControl::Pid(PidParams::sim(0)), JointControl::Pid(PidParams::sim(1))];
/// let opts = RunOptions { duration_s: 3.0, ..RunOptions::default() };
/// let out = run(&Arm::sim(), &PlantParams::ideal(), &reference, joints, &opts, None).unwrap();
/// assert_eq!(out.samples.len(), 3001);
/// let last = out.samples.last().unwrap();
/// assert!((last.q.q2 - std::f64::consts::FRAC_PI_2).abs() < 0.02);
/// ```
///
/// # Errors
/// [`Error::Param`] for a bad duration or output gain,
/// [`ParamError::Invalid`] for a run of [`MAX_SAMPLES`] steps or more (10⁷: 2.8 h at 1 kHz), the plant's
/// errors ([`Plant::new`]), a controller's ([`Error::Control`] with the joint and the field),
/// [`Error::Diverged`], or the log's.
pub fn run(
    arm: &Arm,
    plant: &PlantParams,
    reference: &Reference,
    joints: [JointControl; 2],
    opts: &RunOptions,
    log: Option<&mut McapLog>,
) -> Result<Run> {
    run_while(arm, plant, reference, joints, opts, log, |_| true)
}

/// [`run`], stopped after the first sample for which `go_on` returns `false` (that sample is the
/// last of the returned run): the tuner's early exit once a candidate cannot win.
///
/// # Errors
/// As [`run`].
pub(crate) fn run_while(
    arm: &Arm,
    plant: &PlantParams,
    reference: &Reference,
    joints: [JointControl; 2],
    opts: &RunOptions,
    mut log: Option<&mut McapLog>,
    mut go_on: impl FnMut(&RunSample) -> bool,
) -> Result<Run> {
    positive("run.duration_s", opts.duration_s)?;
    for (j, g) in opts.output_gain.iter().enumerate() {
        finite(format!("run.output_gain[{j}]"), *g)?;
    }
    let start = opts.start.unwrap_or_else(|| reference.start());
    let mut plant = Plant::new(arm, plant, start)?;
    let dt = plant.params().step_s;
    let steps = (opts.duration_s / dt).round();
    if steps >= MAX_SAMPLES {
        return Err(Error::from(ParamError::Invalid {
            field: "run.duration_s".into(),
            problem: format!(
                "{} s at plant.step_s = {dt} s would take {steps:e} steps, more than {MAX_SAMPLES:e}",
                opts.duration_s
            ),
        }));
    }
    for (j, c) in joints.iter().enumerate() {
        if let JointControl::Pid(p) = c {
            p.validate(dt).map_err(|source| Error::Control { joint: j + 1, source })?;
        }
    }
    let torque_per_command = plant.params().torque_per_command_nm();
    // the feed-forward knows what the plant model has: its rotor inertia and friction
    let mut controller =
        Controller::new(joints, dt, opts.output_gain, torque_per_command, opts.feedforward, *arm)?
            .with_drive_terms(PlantModel::of(arm, plant.params()).drive_terms())?;
    let controlled = controller.controlled();
    let rows = rows_for(opts.duration_s, dt);
    if let Some(log) = log.as_deref_mut() {
        log.controlled = controlled;
        // the reference tip path at 100 Hz (or every step, if slower)
        let every = ((0.01 / dt).round() as usize).max(1);
        let path: Vec<_> =
            (0..rows).step_by(every).map(|k| arm.tip(reference.sample(k as f64 * dt).q)).collect();
        log.write_reference_path(0.0, &path)?;
    }
    let mut samples = Vec::with_capacity(rows);
    for k in 0..rows {
        let t_s = k as f64 * dt;
        let r = reference.sample(t_s);
        let y = plant.measured();
        let state = plant.state();
        let out = controller.step(&r, y);
        let act = plant.step(out.command)?;
        let sample = RunSample {
            t_s,
            reference: r,
            measured: y,
            q: state.q,
            qd: state.qd,
            feedback: out.feedback,
            feedforward_nm: out.feedforward_nm,
            command: act.command,
            torque_nm: act.torque_nm,
            tip_m: arm.tip(state.q),
        };
        if let Some(log) = log.as_deref_mut() {
            log.write(&sample)?;
        }
        samples.push(sample);
        if !go_on(&sample) {
            break;
        }
    }
    Ok(Run { controlled, samples })
}

/// `round(duration / step) + 1`, the rows of a run over `[0, duration]`.
fn rows_for(duration_s: f64, step_s: f64) -> usize {
    (duration_s / step_s).round() as usize + 1
}
