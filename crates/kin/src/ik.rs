//! Inverse kinematics (SPEC §2): both branches, the boundary circles, reachability with the joint
//! limits, and the choice of the valid solution closest to the current configuration.
//!
//! `q2 = ±acos((x² + y² − a1² − a2²)/(2·a1·a2))`, `q1 = atan2(y, x) − atan2(a2·sin q2, a1 + a2·cos q2)`.
//! `q1` is returned in (−π, π], `q2` in [−π, π].

use serde::{Deserialize, Serialize};

use crate::{Arm, Error, JointMetric, JointPos, Point2, Result, wrap_angle};

/// Which IK branch. With the base at the origin and the tip to the right, "elbow up" puts the
/// elbow above the base–tip line: that is the solution with `q2 ≤ 0`; "elbow down" has `q2 ≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Elbow {
    /// `q2 ≤ 0`.
    Up,
    /// `q2 ≥ 0`.
    Down,
}

/// The IK solutions of a point of the annulus, joint limits not yet applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IkSolutions {
    /// On a boundary circle (`q2 = 0` outside, `q2 = π` inside): one configuration.
    One(JointPos),
    /// Strictly inside the annulus.
    Two {
        /// The `q2 > 0` solution.
        down: JointPos,
        /// The `q2 < 0` solution.
        up: JointPos,
    },
}

impl IkSolutions {
    /// The solutions as a list (one or two), `q2 ≥ 0` first.
    pub fn to_vec(self) -> Vec<JointPos> {
        match self {
            IkSolutions::One(q) => vec![q],
            IkSolutions::Two { down, up } => vec![down, up],
        }
    }

    /// The solution of one branch (the single one on a boundary circle).
    pub fn branch(self, elbow: Elbow) -> JointPos {
        match (self, elbow) {
            (IkSolutions::One(q), _) => q,
            (IkSolutions::Two { down, .. }, Elbow::Down) => down,
            (IkSolutions::Two { up, .. }, Elbow::Up) => up,
        }
    }
}

impl Arm {
    /// Both IK solutions of `p`, ignoring the joint limits.
    ///
    /// Points within a relative 1e-12 of a boundary circle are treated as on it (one solution).
    ///
    /// # Errors
    /// [`Error::Param`] for a NaN/infinite coordinate, [`Error::OutsideWorkspace`] outside the
    /// annulus.
    ///
    /// # Examples
    /// ```
    /// use twolink_kin::{Arm, IkSolutions, Point2};
    /// let arm = Arm::sim();
    /// let sols = arm.ik(Point2::new(0.2, -0.5)).unwrap();
    /// for q in sols.to_vec() {
    ///     assert!((arm.tip(q) - Point2::new(0.2, -0.5)).norm() < 1e-12);
    /// }
    /// assert!(matches!(arm.ik(Point2::new(0.9, 0.0)).unwrap(), IkSolutions::One(_)));
    /// assert!(arm.ik(Point2::new(1.0, 0.0)).is_err());
    /// ```
    pub fn ik(&self, p: Point2) -> Result<IkSolutions> {
        for (field, v) in [("x_m", p.x), ("y_m", p.y)] {
            crate::param::finite(field, v)?;
        }
        let (a1, a2) = (self.a1(), self.a2());
        let r2 = p.x * p.x + p.y * p.y;
        let c = (r2 - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
        const EPS: f64 = 1e-12;
        if !(-1.0 - EPS..=1.0 + EPS).contains(&c) {
            return Err(Error::OutsideWorkspace {
                x_m: p.x,
                y_m: p.y,
                radius_m: r2.sqrt(),
                min_m: self.reach_min_m(),
                max_m: self.reach_max_m(),
            });
        }
        let gamma = p.y.atan2(p.x);
        let solve = |q2: f64| {
            let beta = (a2 * q2.sin()).atan2(a1 + a2 * q2.cos());
            JointPos::new(wrap_angle(gamma - beta), q2)
        };
        if c >= 1.0 - EPS {
            Ok(IkSolutions::One(solve(0.0)))
        } else if c <= -1.0 + EPS {
            Ok(IkSolutions::One(solve(std::f64::consts::PI)))
        } else {
            let q2 = c.acos();
            Ok(IkSolutions::Two { down: solve(q2), up: solve(-q2) })
        }
    }

    /// The IK solutions of `p` inside the joint limits (one or two; `q2 ≥ 0` first).
    ///
    /// # Errors
    /// As [`Arm::ik`], and [`Error::BeyondLimits`] when every solution violates the limits.
    pub fn ik_valid(&self, p: Point2) -> Result<Vec<JointPos>> {
        let all = self.ik(p)?.to_vec();
        let valid: Vec<JointPos> = all.iter().copied().filter(|&q| self.within_limits(q)).collect();
        if valid.is_empty() {
            Err(Error::BeyondLimits { x_m: p.x, y_m: p.y, solutions: all })
        } else {
            Ok(valid)
        }
    }

    /// The solution of one branch, if it is inside the limits.
    ///
    /// # Errors
    /// As [`Arm::ik`], and [`Error::BeyondLimits`] when that branch's solution violates the limits.
    pub fn ik_elbow(&self, p: Point2, elbow: Elbow) -> Result<JointPos> {
        let q = self.ik(p)?.branch(elbow);
        if self.within_limits(q) {
            Ok(q)
        } else {
            Err(Error::BeyondLimits { x_m: p.x, y_m: p.y, solutions: vec![q] })
        }
    }

    /// Of the valid solutions, the one closest to `current` (joint-space distance with unit
    /// weights; ties go to `q2 ≥ 0`).
    ///
    /// # Errors
    /// As [`Arm::ik_valid`].
    pub fn ik_closest(&self, p: Point2, current: JointPos) -> Result<JointPos> {
        self.ik_closest_by(p, current, &JointMetric::default())
    }

    /// As [`Arm::ik_closest`] with a given joint-space metric.
    ///
    /// # Errors
    /// As [`Arm::ik_valid`].
    pub fn ik_closest_by(&self, p: Point2, current: JointPos, metric: &JointMetric) -> Result<JointPos> {
        let valid = self.ik_valid(p)?;
        let mut best = valid[0];
        for &q in &valid[1..] {
            if metric.distance(current, q) < metric.distance(current, best) {
                best = q;
            }
        }
        Ok(best)
    }

    /// True when `p` is in the annulus and has at least one solution inside the joint limits.
    pub fn is_reachable(&self, p: Point2) -> bool {
        self.ik_valid(p).is_ok()
    }
}
