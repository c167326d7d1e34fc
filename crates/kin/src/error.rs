//! The errors of the arm model: invalid parameters and unreachable points.

use crate::JointPos;
use crate::param::ParamError;

/// Everything that can go wrong in `twolink-kin`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is NaN, infinite or out of range (`field` uses the scene-file name, e.g.
    /// `link_lengths_m[0]`): the one vocabulary of bad numbers, [`ParamError`].
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A joint's lower limit is not below its upper limit.
    #[error("joint_limits_deg[{joint}]: lower limit {lo_deg}° must be below upper limit {hi_deg}°")]
    LimitsNotOrdered {
        /// 0 for joint 1, 1 for joint 2.
        joint: usize,
        /// Lower limit, degrees.
        lo_deg: f64,
        /// Upper limit, degrees.
        hi_deg: f64,
    },
    /// A configuration is outside the joint limits.
    #[error(
        "q{} = {value:.6} rad ({:.3}°) is beyond the joint limits [{lo:.6}, {hi:.6}] rad",
        joint + 1,
        value.to_degrees()
    )]
    BeyondJointLimits {
        /// 0 for joint 1, 1 for joint 2.
        joint: usize,
        /// The offending angle, radians.
        value: f64,
        /// Lower limit, radians.
        lo: f64,
        /// Upper limit, radians.
        hi: f64,
    },
    /// The point lies outside the annulus `|a1 - a2| ≤ r ≤ a1 + a2`: no configuration reaches it.
    #[error(
        "point ({x_m:.4}, {y_m:.4}) m is outside the reachable annulus: its distance from the base is {radius_m:.4} m, the tip reaches {min_m:.4}..{max_m:.4} m"
    )]
    OutsideWorkspace {
        /// x of the point, metres.
        x_m: f64,
        /// y of the point, metres.
        y_m: f64,
        /// Its distance from the base axis, metres.
        radius_m: f64,
        /// Inner radius of the annulus, metres.
        min_m: f64,
        /// Outer radius of the annulus, metres.
        max_m: f64,
    },
    /// The point is inside the annulus but every IK solution (of the asked branch) is beyond the
    /// joint limits.
    #[error(
        "point ({x_m:.4}, {y_m:.4}) m is reachable only beyond the joint limits: {}",
        fmt_solutions(solutions)
    )]
    BeyondLimits {
        /// x of the point, metres.
        x_m: f64,
        /// y of the point, metres.
        y_m: f64,
        /// The solutions that exist but violate the limits.
        solutions: Vec<JointPos>,
    },
}

fn fmt_solutions(solutions: &[JointPos]) -> String {
    solutions.iter().map(|q| q.fmt_deg()).collect::<Vec<_>>().join(" and ")
}

impl Error {
    /// The scene-file field the error is about, when it is about one (`link_lengths_m[1]`,
    /// `joint_limits_deg[0]`).
    pub fn field(&self) -> Option<String> {
        match self {
            Error::Param(p) => Some(p.field().to_string()),
            Error::LimitsNotOrdered { joint, .. } => Some(format!("joint_limits_deg[{joint}]")),
            _ => None,
        }
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
