//! The thesis' step test (SPEC §6): one joint steps from 0 to a target at `t = 0` from rest at the
//! zero pose, the other joint either held at 0 by its controller or left free (zero command), on
//! the physics plant; its metrics are read off the measured (encoder) angle, as the thesis did.

use twolink_ctrl::{PidParams, StepMetrics};
use twolink_kin::{Arm, JointPos};

use crate::run::run_while;
use crate::{Error, JointControl, PlantParams, Reference, Result, Run, RunOptions, RunSample};
use twolink_kin::param::ParamError;

/// What the other joint does during a step test.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Other {
    /// Held at 0 by its controller.
    #[default]
    Held,
    /// No controller: zero command.
    Free,
}

/// Runs joint `joint` (0 or 1) from 0 to `target_rad` at `t = 0` for `duration_s` on `plant`
/// with `gains`.
///
/// ```
/// use twolink_ctrl::PidParams;
/// use twolink_kin::Arm;
/// use twolink_sim::{Other, PlantParams, step_test};
/// let gains = [PidParams::lab(0), PidParams::lab(1)];
/// let run = step_test(&Arm::lab(), &PlantParams::lab(), 1, std::f64::consts::FRAC_PI_2, gains, Other::Held, 3.0).unwrap();
/// assert_eq!(run.samples.len(), 3001);
/// let m = run.step_metrics(1, 0.0, std::f64::consts::FRAC_PI_2).unwrap();
/// assert!(m.overshoot_pct > 5.0 && m.overshoot_pct < 15.0); // the thesis measured 9.5 %
/// ```
///
/// # Errors
/// [`ParamError::Invalid`] for a joint other than 0 or 1 or a non-finite target, and [`run`](crate::run)'s errors.
pub fn step_test(
    arm: &Arm,
    plant: &PlantParams,
    joint: usize,
    target_rad: f64,
    gains: [PidParams; 2],
    other: Other,
    duration_s: f64,
) -> Result<Run> {
    step_test_while(arm, plant, joint, target_rad, gains, other, duration_s, |_| true)
}

/// [`step_test`], stopped early when `go_on` returns `false` ([`crate::run::run_while`]).
///
/// # Errors
/// As [`step_test`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_test_while(
    arm: &Arm,
    plant: &PlantParams,
    joint: usize,
    target_rad: f64,
    gains: [PidParams; 2],
    other: Other,
    duration_s: f64,
    go_on: impl FnMut(&RunSample) -> bool,
) -> Result<Run> {
    if joint > 1 {
        return Err(Error::from(ParamError::Invalid {
            field: "joint".into(),
            problem: format!("{} is not a joint (1 or 2)", joint + 1),
        }));
    }
    twolink_kin::param::finite("target_rad", target_rad)?;
    let mut to = JointPos::ZERO;
    if joint == 0 {
        to.q1 = target_rad;
    } else {
        to.q2 = target_rad;
    }
    let mut joints = [JointControl::Pid(gains[0]), JointControl::Pid(gains[1])];
    if other == Other::Free {
        joints[1 - joint] = JointControl::Free;
    }
    let reference = Reference::Step { from: JointPos::ZERO, to, at_s: 0.0 };
    let opts = RunOptions { duration_s, ..RunOptions::default() };
    run_while(arm, plant, &reference, joints, &opts, None, go_on)
}

/// [`step_test`]'s metrics of the stepping joint (measured angle).
///
/// # Errors
/// As [`step_test`] and [`Run::step_metrics`].
pub fn step_metrics(
    arm: &Arm,
    plant: &PlantParams,
    joint: usize,
    target_rad: f64,
    gains: [PidParams; 2],
    other: Other,
    duration_s: f64,
) -> Result<StepMetrics> {
    step_test(arm, plant, joint, target_rad, gains, other, duration_s)?.step_metrics(joint, 0.0, target_rad)
}
