//! Joint-space configurations (`JointPos`): radians by type.

use std::ops::{Add, Index, Mul, Neg, Sub};

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// A configuration of the arm: joint angles in radians. Serialised as `[q1, q2]`.
///
/// ```
/// use twolink_kin::JointPos;
/// let q = JointPos::from_degrees(90.0, -30.0);
/// assert!((q.q1 - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// assert_eq!(q[1], q.q2);
/// assert_eq!((q - q).to_array(), [0.0, 0.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "[f64; 2]", into = "[f64; 2]")]
pub struct JointPos {
    /// Angle of link 1 from the base X axis, radians.
    pub q1: f64,
    /// Angle of link 2 relative to link 1, radians.
    pub q2: f64,
}

impl JointPos {
    /// The zero configuration: both links along the base X axis.
    pub const ZERO: Self = Self { q1: 0.0, q2: 0.0 };

    /// A configuration from two angles in radians.
    pub const fn new(q1: f64, q2: f64) -> Self {
        Self { q1, q2 }
    }

    /// A configuration from two angles in degrees.
    pub fn from_degrees(q1_deg: f64, q2_deg: f64) -> Self {
        Self::new(q1_deg.to_radians(), q2_deg.to_radians())
    }

    /// The angles in degrees, `[q1_deg, q2_deg]`.
    pub fn to_degrees(self) -> [f64; 2] {
        [self.q1.to_degrees(), self.q2.to_degrees()]
    }

    /// The configuration as messages print it: `(12.34°, -5.00°)`, degrees to two decimals.
    ///
    /// ```
    /// assert_eq!(twolink_kin::JointPos::from_degrees(90.0, -5.0).fmt_deg(), "(90.00°, -5.00°)");
    /// ```
    pub fn fmt_deg(self) -> String {
        let [q1, q2] = self.to_degrees();
        format!("({q1:.2}°, {q2:.2}°)")
    }

    /// `[q1, q2]` in radians.
    pub const fn to_array(self) -> [f64; 2] {
        [self.q1, self.q2]
    }

    /// As a nalgebra column vector.
    pub fn to_vector(self) -> Vector2<f64> {
        Vector2::new(self.q1, self.q2)
    }

    /// From a nalgebra column vector.
    pub fn from_vector(v: Vector2<f64>) -> Self {
        Self::new(v.x, v.y)
    }

    /// True when both angles are finite.
    pub fn is_finite(self) -> bool {
        self.q1.is_finite() && self.q2.is_finite()
    }
}

impl From<[f64; 2]> for JointPos {
    fn from(a: [f64; 2]) -> Self {
        Self::new(a[0], a[1])
    }
}

impl From<JointPos> for [f64; 2] {
    fn from(q: JointPos) -> Self {
        q.to_array()
    }
}

impl Index<usize> for JointPos {
    type Output = f64;

    /// # Panics
    /// If `joint` is not 0 or 1.
    fn index(&self, joint: usize) -> &f64 {
        match joint {
            0 => &self.q1,
            1 => &self.q2,
            _ => panic!("joint index {joint} out of range (0 or 1)"),
        }
    }
}

impl Add for JointPos {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.q1 + o.q1, self.q2 + o.q2)
    }
}

impl Sub for JointPos {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.q1 - o.q1, self.q2 - o.q2)
    }
}

impl Mul<f64> for JointPos {
    type Output = Self;
    fn mul(self, s: f64) -> Self {
        Self::new(self.q1 * s, self.q2 * s)
    }
}

impl Neg for JointPos {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.q1, -self.q2)
    }
}

impl std::fmt::Display for JointPos {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({:.6}, {:.6}) rad", self.q1, self.q2)
    }
}
