//! The arm model and its math: the one place FK, IK, the Jacobian, the dynamics and joint-space
//! distances are computed for every other twolink crate.
//!
//! Conventions (SPEC §1–§2):
//! - The arm moves in the XY plane of the base frame; the base joint axis is the origin.
//! - `q1` is the angle of link 1 from the base X axis, `q2` the angle of link 2 relative to link 1;
//!   both in radians, counter-clockwise positive. Nothing wraps: joint limits are an interval.
//! - Lengths in metres, masses in kilograms, torques in newton metres.
//!
//! ```
//! use twolink_kin::{Arm, JointPos, Point2};
//!
//! let arm = Arm::sim();
//! let q = JointPos::new(std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_6);
//! let tip = arm.tip(q);
//! // link 1 straight up (0, 0.5), link 2 at 60° from X: + 0.4·(cos 60°, sin 60°)
//! assert!((tip - Point2::new(0.2, 0.5 + 0.4 * 3f64.sqrt() / 2.0)).norm() < 1e-12);
//!
//! let q_back = arm.ik_closest(tip, q).unwrap();
//! assert!((q_back.q1 - q.q1).abs() < 1e-9 && (q_back.q2 - q.q2).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

mod arm;
mod dynamics;
mod error;
mod fk;
mod ik;
mod joint;
mod metric;
pub mod name;
pub mod param;

pub use arm::{Arm, ArmParams, ArmSpec, JointLimits, Link, LinkBody, LinkMass, Preset};
pub use error::{Error, Result};
pub use fk::LinkPoses;
pub use ik::{Elbow, IkSolutions};
pub use joint::JointPos;
pub use metric::{JointMetric, interpolate};

/// A point of the workspace plane, metres, in the base frame.
pub type Point2 = nalgebra::Point2<f64>;
/// A vector of the workspace plane, metres (or metres per second), in the base frame.
pub type Vector2 = nalgebra::Vector2<f64>;
/// A rigid transform of the plane (rotation then translation), e.g. `world_from_link1`.
pub type Isometry2 = nalgebra::Isometry2<f64>;
/// A 2×2 matrix: Jacobian, mass matrix, Coriolis matrix.
pub type Matrix2 = nalgebra::Matrix2<f64>;

/// Wraps an angle into (-π, π].
///
/// ```
/// use std::f64::consts::PI;
/// assert!((twolink_kin::wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
/// assert_eq!(twolink_kin::wrap_angle(PI), PI);
/// assert_eq!(twolink_kin::wrap_angle(-PI), PI);
/// ```
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut w = a.rem_euclid(TAU); // [0, 2π)
    if w > PI {
        w -= TAU;
    }
    if w <= -PI { w + TAU } else { w }
}

/// An angle in radians as messages and titles print it: degrees rounded to 10⁻⁶, in the shortest
/// form (`1`, `0.5`, `0.333333`), so that a resolution of 1° does not read `0.9999999999999999`.
///
/// ```
/// assert_eq!(twolink_kin::fmt_deg(1f64.to_radians()), "1");
/// assert_eq!(twolink_kin::fmt_deg(std::f64::consts::PI / 540.0), "0.333333");
/// ```
pub fn fmt_deg(rad: f64) -> String {
    let d = rad.to_degrees();
    format!("{}", (d * 1e6).round() / 1e6)
}
