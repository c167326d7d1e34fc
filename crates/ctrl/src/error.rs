//! The errors of `twolink-ctrl`: invalid scene-file values, unusable waypoints or responses, and
//! samples that break a limit.

use twolink_kin::param::{FieldOf, ParamError};

/// The quantity a limit applies to, in [`Error::SampleBeyondLimits`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Joint angle, radians.
    Position,
    /// Joint velocity, rad/s.
    Velocity,
    /// Joint acceleration, rad/s².
    Acceleration,
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
        })
    }
}

/// Everything that can go wrong in `twolink-ctrl`.
///
/// `field` names use the scene-file spelling with their table, e.g. `trajectory.duration_s` or
/// `control.p[1]`, so a message can be shown to the user as it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is NaN, infinite or out of range, a field that the chosen options need is
    /// absent, or two options do not go together ([`ParamError::Invalid`]): kin's
    /// [`ParamError`], the one vocabulary of bad parameters.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A trajectory needs a start and a goal.
    #[error("a trajectory needs at least 2 waypoints (start and goal), got {count}")]
    TooFewWaypoints {
        /// How many were given.
        count: usize,
    },
    /// A waypoint has a NaN or infinite angle.
    #[error("waypoint {index} = ({q1}, {q2}) rad is not finite")]
    NonFiniteWaypoint {
        /// Its index in the list (0 = start).
        index: usize,
        /// Its q1, radians.
        q1: f64,
        /// Its q2, radians.
        q2: f64,
    },
    /// A sample of a trajectory breaks a joint, velocity or acceleration limit.
    #[error(
        "sample at t = {t_s} s: joint {} {quantity} {value} is beyond its limit {limit}",
        joint + 1
    )]
    SampleBeyondLimits {
        /// Time of the sample, seconds.
        t_s: f64,
        /// 0 for joint 1, 1 for joint 2.
        joint: usize,
        /// Which limit.
        quantity: Quantity,
        /// The sampled value (rad, rad/s or rad/s²).
        value: f64,
        /// The limit it breaks: the bound it passes for a position, the magnitude otherwise.
        limit: f64,
    },
    /// A sampled response cannot be measured (lengths differ, too short, time not increasing, a
    /// non-finite value, or a zero step).
    #[error("step response: {problem}")]
    BadResponse {
        /// What is wrong.
        problem: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The field of an [`Error::Param`] (`e.field()`: `control.p[1]`).
impl FieldOf for Error {
    fn param_error(&self) -> Option<&ParamError> {
        if let Error::Param(p) = self { Some(p) } else { None }
    }
}
