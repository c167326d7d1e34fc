//! The fifth-order joint polynomial of the thesis (§3.3.2, SPEC §3).
//!
//! The thesis writes one joint's motion over a segment of duration `T` as
//! `q(t) = a0·t⁵ + a1·t⁴ + a2·t³ + a3·t² + a4·t + a5` and finds the coefficients from the boundary
//! conditions by solving the 6×6 system `M·A = Q`:
//!
//! ```text
//! ⎡ 0      0      0     0    0  1 ⎤ ⎡a0⎤   ⎡q(0)⎤
//! ⎢ 0      0      0     0    1  0 ⎥ ⎢a1⎥   ⎢q̇(0)⎥
//! ⎢ 0      0      0     2    0  0 ⎥ ⎢a2⎥ = ⎢q̈(0)⎥
//! ⎢ T⁵     T⁴     T³    T²   T  1 ⎥ ⎢a3⎥   ⎢q(T)⎥
//! ⎢ 5T⁴    4T³    3T²   2T   1  0 ⎥ ⎢a4⎥   ⎢q̇(T)⎥
//! ⎣ 20T³   12T²   6T    2    0  0 ⎦ ⎣a5⎦   ⎣q̈(T)⎦
//! ```
//!
//! [`Coefficients::solve`] does exactly that (nalgebra LU). For the rest-to-rest case the thesis
//! uses (zero velocity and acceleration at both ends) the solution has the closed form
//! `q = q0 + Δ·(10s³ − 15s⁴ + 6s⁵)` with `s = t/T`, `Δ = qf − q0`, which [`rest_to_rest`]
//! evaluates in a factored form that is exact at both ends:
//!
//! ```text
//! q  = (1 − p)·q0 + p·qf,   p = s³·(10 − 15s + 6s²)
//! q̇  = 30·Δ/T  · s²·(1 − s)²
//! q̈  = 60·Δ/T² · s·(1 − s)·(1 − 2s)
//! ```
//!
//! Its peaks: `|q̇| ≤ 15·|Δ|/(8T)` (at `s = 1/2`) and `|q̈| ≤ (10/√3)·|Δ|/T²` (at
//! `s = 1/2 ∓ √3/6`).

use nalgebra::{Matrix6, Vector6};

use crate::error::{Error, Result};
use twolink_kin::param::{ParamError, finite, positive};

/// Peak velocity of a rest-to-rest quintic is `PEAK_VELOCITY · |Δq| / T`.
pub const PEAK_VELOCITY: f64 = 15.0 / 8.0;
/// Peak acceleration of a rest-to-rest quintic is `PEAK_ACCELERATION · |Δq| / T²` (= 10/√3).
pub const PEAK_ACCELERATION: f64 = 5.773_502_691_896_258;

/// Position, velocity and acceleration of one joint at one instant (rad, rad/s, rad/s²).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointState {
    /// Angle, radians.
    pub q: f64,
    /// Velocity, rad/s.
    pub qd: f64,
    /// Acceleration, rad/s².
    pub qdd: f64,
}

/// The thesis' polynomial coefficients `[a0, …, a5]` of `q(t) = a0·t⁵ + … + a4·t + a5`, with `t` in
/// seconds from the start of the segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients(pub [f64; 6]);

impl Coefficients {
    /// Solves the thesis' system `M·A = Q` for the quintic that meets `start` at `t = 0` and `end`
    /// at `t = duration_s`.
    ///
    /// # Errors
    /// [`Error::Param`] (field `duration_s`) unless the duration is finite and positive, or
    /// for a non-finite boundary value.
    ///
    /// # Examples
    /// ```
    /// use twolink_ctrl::quintic::{Coefficients, JointState};
    /// let rest = |q| JointState { q, qd: 0.0, qdd: 0.0 };
    /// let a = Coefficients::solve(2.0, rest(1.0), rest(3.0)).unwrap();
    /// let closed = Coefficients::rest_to_rest(1.0, 3.0, 2.0);
    /// for (x, y) in a.0.iter().zip(closed.0) {
    ///     assert!((x - y).abs() < 1e-12);
    /// }
    /// assert!((a.eval(2.0).q - 3.0).abs() < 1e-12);
    /// ```
    pub fn solve(duration_s: f64, start: JointState, end: JointState) -> Result<Self> {
        let t = positive("duration_s", duration_s)?;
        for (name, v) in [
            ("start.q", start.q),
            ("start.qd", start.qd),
            ("start.qdd", start.qdd),
            ("end.q", end.q),
            ("end.qd", end.qd),
            ("end.qdd", end.qdd),
        ] {
            finite(name, v)?;
        }
        let (t2, t3) = (t * t, t * t * t);
        let (t4, t5) = (t3 * t, t3 * t2);
        #[rustfmt::skip]
        let m = Matrix6::from_row_slice(&[
            0.0,        0.0,        0.0,      0.0,      0.0, 1.0,
            0.0,        0.0,        0.0,      0.0,      1.0, 0.0,
            0.0,        0.0,        0.0,      2.0,      0.0, 0.0,
            t5,         t4,         t3,       t2,       t,   1.0,
            5.0 * t4,   4.0 * t3,   3.0 * t2, 2.0 * t,  1.0, 0.0,
            20.0 * t3,  12.0 * t2,  6.0 * t,  2.0,      0.0, 0.0,
        ]);
        let q = Vector6::new(start.q, start.qd, start.qdd, end.q, end.qd, end.qdd);
        let a = m.lu().solve(&q).ok_or_else(|| {
            Error::from(ParamError::Invalid {
                field: "duration_s".into(),
                problem: format!("the quintic system is singular for T = {t} s"),
            })
        })?;
        Ok(Self([a[0], a[1], a[2], a[3], a[4], a[5]]))
    }

    /// The closed-form coefficients of the rest-to-rest quintic from `q0` to `qf` in `duration_s`:
    /// `a0 = 6Δ/T⁵`, `a1 = −15Δ/T⁴`, `a2 = 10Δ/T³`, `a3 = a4 = 0`, `a5 = q0`.
    pub fn rest_to_rest(q0: f64, qf: f64, duration_s: f64) -> Self {
        let d = qf - q0;
        let t3 = duration_s.powi(3);
        Self([
            6.0 * d / (t3 * duration_s * duration_s),
            -15.0 * d / (t3 * duration_s),
            10.0 * d / t3,
            0.0,
            0.0,
            q0,
        ])
    }

    /// The polynomial and its first two derivatives at `t_s` seconds (Horner's scheme).
    pub fn eval(&self, t_s: f64) -> JointState {
        let [a0, a1, a2, a3, a4, a5] = self.0;
        let t = t_s;
        JointState {
            q: ((((a0 * t + a1) * t + a2) * t + a3) * t + a4) * t + a5,
            qd: (((5.0 * a0 * t + 4.0 * a1) * t + 3.0 * a2) * t + 2.0 * a3) * t + a4,
            qdd: ((20.0 * a0 * t + 12.0 * a1) * t + 6.0 * a2) * t + 2.0 * a3,
        }
    }
}

/// The rest-to-rest quintic from `q0` to `qf` over `duration_s` at segment time `t_s`, in the
/// factored closed form of the module doc. `t_s` is clamped to `[0, duration_s]`, so the ends are
/// exact: `q0`/`qf` with zero velocity and acceleration.
///
/// `duration_s` must be positive (a zero-length segment is never evaluated by [`crate::Trajectory`]).
/// The ends and a joint that does not move are exact for every positive duration, however short
/// (even when `Δ/T` or `1/T²` is beyond `f64`, where the interior is not finite).
///
/// ```
/// use twolink_ctrl::quintic::rest_to_rest;
/// let end = rest_to_rest(0.1, 0.3, 2.0, 2.0);
/// assert_eq!((end.q, end.qd, end.qdd), (0.3, 0.0, 0.0));
/// let mid = rest_to_rest(0.0, 1.0, 2.0, 1.0);
/// assert_eq!(mid.q, 0.5);
/// assert_eq!(mid.qd, 15.0 / 8.0 / 2.0); // the peak velocity 15Δ/(8T)
/// // T² underflows to 0: still at rest at the start, and constant when not moving
/// let start = rest_to_rest(0.0, 1.0, 1e-200, 0.0);
/// assert_eq!((start.q, start.qd, start.qdd), (0.0, 0.0, 0.0));
/// let still = rest_to_rest(2.0, 2.0, 1e-200, 0.5e-200);
/// assert_eq!((still.q, still.qd, still.qdd), (2.0, 0.0, 0.0));
/// ```
#[inline]
pub fn rest_to_rest(q0: f64, qf: f64, duration_s: f64, t_s: f64) -> JointState {
    let s = (t_s / duration_s).clamp(0.0, 1.0);
    let d = qf - q0;
    // exact at both ends, and constant when the joint does not move (the products below would be
    // ∞·0 when 1/T² overflows)
    if d == 0.0 || s == 0.0 {
        return JointState { q: q0, qd: 0.0, qdd: 0.0 };
    }
    if s == 1.0 {
        return JointState { q: qf, qd: 0.0, qdd: 0.0 };
    }
    let u = 1.0 - s;
    let p = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
    JointState {
        q: (1.0 - p) * q0 + p * qf,
        qd: 30.0 * d / duration_s * (s * s * u * u),
        qdd: 60.0 * d / (duration_s * duration_s) * (s * u * (1.0 - 2.0 * s)),
    }
}

/// The shortest duration of a rest-to-rest quintic over `|dq|` that keeps `|q̇| ≤ max_velocity`
/// and `|q̈| ≤ max_acceleration`: `max(15|Δq|/(8·v), sqrt((10/√3)|Δq|/a))`. An infinite limit does
/// not constrain; `dq = 0` gives 0.
///
/// ```
/// use twolink_ctrl::quintic::{min_duration_s, PEAK_VELOCITY};
/// // velocity-bound: T = 15·1/(8·1)
/// assert_eq!(min_duration_s(1.0, 1.0, f64::INFINITY), PEAK_VELOCITY);
/// ```
pub fn min_duration_s(dq: f64, max_velocity: f64, max_acceleration: f64) -> f64 {
    let d = dq.abs();
    let t_v = PEAK_VELOCITY * d / max_velocity;
    let t_a = (PEAK_ACCELERATION * d / max_acceleration).sqrt();
    t_v.max(t_a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_acceleration_constant_is_ten_over_root_three() {
        assert!((PEAK_ACCELERATION - 10.0 / 3f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn solve_rejects_bad_duration() {
        let z = JointState::default();
        use twolink_kin::param::ParamError as P;
        assert!(matches!(Coefficients::solve(0.0, z, z), Err(Error::Param(P::OutOfRange { .. }))));
        assert!(matches!(Coefficients::solve(f64::NAN, z, z), Err(Error::Param(P::NonFinite { .. }))));
    }

    #[test]
    fn general_boundaries_are_met() {
        let start = JointState { q: 0.3, qd: -0.5, qdd: 2.0 };
        let end = JointState { q: -1.0, qd: 0.25, qdd: -1.0 };
        let a = Coefficients::solve(1.7, start, end).unwrap();
        let (s, e) = (a.eval(0.0), a.eval(1.7));
        for (x, y) in [
            (s.q, start.q),
            (s.qd, start.qd),
            (s.qdd, start.qdd),
            (e.q, end.q),
            (e.qd, end.qd),
            (e.qdd, end.qdd),
        ] {
            assert!((x - y).abs() < 1e-12, "{x} != {y}");
        }
    }
}
