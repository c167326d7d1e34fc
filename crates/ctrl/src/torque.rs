//! Inverse dynamics along a reference: the computed-torque feed-forward of one sample and the
//! torque profile of a whole table (thesis figs. 3.5 and 3.7: the linear profile's spikes, the
//! quintic's smooth torque). Both call `twolink-kin`'s [`Arm::inverse_dynamics`]:
//! `τ = M(q)·q̈ + C(q, q̇)·q̇`, N·m.

use twolink_kin::{Arm, Vector2};

use crate::{Sample, Table};

/// The computed torque of a reference sample, `M(q_r)·q̈_r + C(q_r, q̇_r)·q̇_r`, N·m.
///
/// ```
/// use twolink_ctrl::{feedforward, Sample};
/// use twolink_kin::{Arm, JointPos, Vector2};
/// let arm = Arm::sim();
/// let s = Sample { t_s: 0.0, q: JointPos::new(0.3, 1.2), qd: Vector2::new(0.5, -0.2), qdd: Vector2::new(1.0, 2.0) };
/// assert_eq!(feedforward(&arm, &s), arm.inverse_dynamics(s.q, s.qd, s.qdd));
/// ```
#[inline]
pub fn feedforward(arm: &Arm, reference: &Sample) -> Vector2 {
    arm.inverse_dynamics(reference.q, reference.qd, reference.qdd)
}

/// The joint torques along a sampled table, and their peaks.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueProfile {
    /// Sample times, seconds (the table's).
    pub t_s: Vec<f64>,
    /// `[τ1, τ2]` per row, N·m.
    pub torque_nm: Vec<Vector2>,
    /// `max |τⱼ|` over the rows, N·m.
    pub peak_nm: [f64; 2],
    /// When each peak occurs (first occurrence), seconds.
    pub peak_t_s: [f64; 2],
}

impl TorqueProfile {
    /// The inverse-dynamics torque of every row of `table` for `arm`.
    ///
    /// ```
    /// use twolink_ctrl::{Profile, TorqueProfile, Trajectory, TrajectorySpec};
    /// use twolink_kin::{Arm, JointPos};
    /// let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, -1.0)];
    /// let peak = |profile| {
    ///     let traj = Trajectory::new(&path, &TrajectorySpec { profile, ..TrajectorySpec::default() }).unwrap();
    ///     TorqueProfile::from_table(&Arm::sim(), &traj.table()).peak_nm[0]
    /// };
    /// // the linear profile's velocity step makes a spike hundreds of times the quintic's peak
    /// assert!(peak(Profile::Linear) > 100.0 * peak(Profile::Quintic));
    /// ```
    pub fn from_table(arm: &Arm, table: &Table) -> Self {
        let rows = table.rows();
        let mut out = Self {
            t_s: Vec::with_capacity(rows.len()),
            torque_nm: Vec::with_capacity(rows.len()),
            peak_nm: [0.0; 2],
            peak_t_s: [rows.first().map_or(0.0, |s| s.t_s); 2],
        };
        for s in rows {
            let tau = feedforward(arm, s);
            for j in 0..2 {
                if tau[j].abs() > out.peak_nm[j] {
                    out.peak_nm[j] = tau[j].abs();
                    out.peak_t_s[j] = s.t_s;
                }
            }
            out.t_s.push(s.t_s);
            out.torque_nm.push(tau);
        }
        out
    }
}
