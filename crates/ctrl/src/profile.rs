//! Point-to-point joint profiles: how one joint moves from `q0` to `qf` within one segment.
//!
//! - [`Profile::Linear`]: `q = q0 + (qf − q0)·t/T` (thesis §3.3.2, first attempt). The velocity
//!   jumps from 0 to `Δ/T` at the start and back at the end; inside the segment `q̈ = 0`. Those
//!   jumps are the torque spikes of the thesis' fig. 3.5.
//! - [`Profile::Quintic`]: the rest-to-rest fifth-order polynomial ([`crate::quintic`]): zero
//!   velocity and acceleration at both ends, smooth torque (fig. 3.7).

use serde::{Deserialize, Serialize};

use crate::quintic::{self, JointState};

/// The shape of every segment of a trajectory (scene `[trajectory] profile`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// Constant velocity; the velocity steps at each waypoint.
    Linear,
    /// Rest-to-rest quintic polynomial (the thesis' choice).
    #[default]
    Quintic,
}

impl Profile {
    /// One joint of one segment at segment time `t_s ∈ [0, duration_s]` (clamped), moving from
    /// `q0` to `qf` over `duration_s > 0`.
    ///
    /// ```
    /// use twolink_ctrl::Profile;
    /// let lin = Profile::Linear.eval(0.0, 2.0, 4.0, 1.0);
    /// assert_eq!((lin.q, lin.qd, lin.qdd), (0.5, 0.5, 0.0));
    /// let quint = Profile::Quintic.eval(0.0, 2.0, 4.0, 0.0);
    /// assert_eq!((quint.q, quint.qd, quint.qdd), (0.0, 0.0, 0.0));
    /// ```
    #[inline]
    pub fn eval(self, q0: f64, qf: f64, duration_s: f64, t_s: f64) -> JointState {
        match self {
            Profile::Linear => {
                let s = (t_s / duration_s).clamp(0.0, 1.0);
                let q = if q0 == qf { q0 } else { (1.0 - s) * q0 + s * qf };
                JointState { q, qd: (qf - q0) / duration_s, qdd: 0.0 }
            }
            Profile::Quintic => quintic::rest_to_rest(q0, qf, duration_s, t_s),
        }
    }

    /// The largest `|q̇|` over a segment: `|Δq|/T` (linear) or `15|Δq|/(8T)` (quintic).
    pub fn peak_velocity(self, dq: f64, duration_s: f64) -> f64 {
        let v = dq.abs() / duration_s;
        match self {
            Profile::Linear => v,
            Profile::Quintic => quintic::PEAK_VELOCITY * v,
        }
    }

    /// The largest `|q̈|` over the inside of a segment: `(10/√3)|Δq|/T²` for the quintic; 0 for the
    /// linear profile, whose velocity steps at the ends are not counted here (see
    /// [`crate::Table`] for how a sampled table carries them).
    pub fn peak_acceleration(self, dq: f64, duration_s: f64) -> f64 {
        match self {
            Profile::Linear => 0.0,
            Profile::Quintic => quintic::PEAK_ACCELERATION * dq.abs() / (duration_s * duration_s),
        }
    }
}
