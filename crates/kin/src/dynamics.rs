//! Equations of motion of the two-link planar arm with the links' real inertias (SPEC §2):
//! `M(q)·q̈ + C(q, q̇)·q̇ = τ`. Gravity acts along −Z and does no work in the plane.
//!
//! With `lc_i` the centre of mass of link i from its axis, `m_i` its mass and `I_i` its inertia
//! about the centre of mass:
//!
//! ```text
//! M11 = p1 + 2·p2·cos q2     p1 = I1 + m1·lc1² + I2 + m2·(a1² + lc2²)
//! M12 = p3 + p2·cos q2       p2 = m2·a1·lc2
//! M22 = p3                   p3 = I2 + m2·lc2²
//! C = [[h·q̇2, h·(q̇1 + q̇2)], [−h·q̇1, 0]],   h = −p2·sin q2
//! ```
//!
//! This `C` makes `Ṁ − 2C` skew-symmetric.

use nalgebra::{Matrix2, Vector2};

use crate::{Arm, JointPos};

impl Arm {
    /// The mass matrix `M(q)`, kg·m². Symmetric positive definite.
    ///
    /// ```
    /// use twolink_kin::{Arm, JointPos};
    /// let m = Arm::sim().mass_matrix(JointPos::new(0.0, 0.0));
    /// assert_eq!(m[(0, 1)], m[(1, 0)]);
    /// assert!(m.determinant() > 0.0);
    /// ```
    #[inline]
    pub fn mass_matrix(&self, q: JointPos) -> Matrix2<f64> {
        let k = self.dyn_consts;
        let c2 = q.q2.cos();
        let m12 = k.p3 + k.p2 * c2;
        Matrix2::new(k.p1 + 2.0 * k.p2 * c2, m12, m12, k.p3)
    }

    /// The time derivative `Ṁ(q, q̇)` of the mass matrix.
    pub fn mass_matrix_dot(&self, q: JointPos, qd: Vector2<f64>) -> Matrix2<f64> {
        let k = self.dyn_consts;
        let d = -k.p2 * q.q2.sin() * qd.y;
        Matrix2::new(2.0 * d, d, d, 0.0)
    }

    /// The Coriolis/centrifugal matrix `C(q, q̇)` (the Christoffel form).
    pub fn coriolis_matrix(&self, q: JointPos, qd: Vector2<f64>) -> Matrix2<f64> {
        let h = -self.dyn_consts.p2 * q.q2.sin();
        Matrix2::new(h * qd.y, h * (qd.x + qd.y), -h * qd.x, 0.0)
    }

    /// The Coriolis/centrifugal torques `C(q, q̇)·q̇`, N·m.
    #[inline]
    pub fn coriolis(&self, q: JointPos, qd: Vector2<f64>) -> Vector2<f64> {
        let h = -self.dyn_consts.p2 * q.q2.sin();
        Vector2::new(h * (2.0 * qd.x * qd.y + qd.y * qd.y), -h * qd.x * qd.x)
    }

    /// Inverse dynamics: the joint torques `τ = M(q)·q̈ + C(q, q̇)·q̇`, N·m.
    ///
    /// ```
    /// use twolink_kin::{Arm, JointPos, Vector2};
    /// let arm = Arm::sim();
    /// let (q, qd, qdd) = (JointPos::new(0.2, 0.9), Vector2::new(0.5, -1.0), Vector2::new(2.0, 1.0));
    /// let tau = arm.inverse_dynamics(q, qd, qdd);
    /// let back = arm.forward_dynamics(q, qd, tau);
    /// assert!((back - qdd).norm() < 1e-12);
    /// ```
    #[inline]
    pub fn inverse_dynamics(&self, q: JointPos, qd: Vector2<f64>, qdd: Vector2<f64>) -> Vector2<f64> {
        self.mass_matrix(q) * qdd + self.coriolis(q, qd)
    }

    /// Forward dynamics: the joint accelerations `q̈ = M(q)⁻¹·(τ − C(q, q̇)·q̇)`, rad/s².
    #[inline]
    pub fn forward_dynamics(&self, q: JointPos, qd: Vector2<f64>, tau: Vector2<f64>) -> Vector2<f64> {
        let m = self.mass_matrix(q);
        let rhs = tau - self.coriolis(q, qd);
        // Closed-form 2×2 solve; M is positive definite so det > 0.
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
        Vector2::new(m[(1, 1)] * rhs.x - m[(0, 1)] * rhs.y, m[(0, 0)] * rhs.y - m[(1, 0)] * rhs.x) / det
    }

    /// Kinetic energy `½·q̇ᵀ·M(q)·q̇`, joules.
    pub fn kinetic_energy(&self, q: JointPos, qd: Vector2<f64>) -> f64 {
        0.5 * qd.dot(&(self.mass_matrix(q) * qd))
    }
}
