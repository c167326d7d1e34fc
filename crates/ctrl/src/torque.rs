//! Inverse dynamics along a reference: the computed-torque feed-forward of one sample and the
//! torque profile of a whole table (thesis figs. 3.5 and 3.7: the linear profile's spikes, the
//! quintic's smooth torque). Both call `twolink-kin`'s [`Arm::inverse_dynamics`]:
//! `τ = M(q)·q̈ + C(q, q̇)·q̇`, N·m.
//!
//! The plant-aware feed-forward ([`DriveTerms`], [`drive_feedforward`]) adds what the joint drives
//! cost beyond the rigid arm, per joint `j`:
//! `τⱼ += J_rotor,ⱼ·q̈ⱼ + bⱼ·q̇ⱼ + τ_c,ⱼ·tanh(q̇ⱼ/ε)` (reflected rotor inertia, viscous and
//! Coulomb friction; the sign is smoothed over ε = [`COULOMB_SMOOTHING_RAD_S`] so that the torque
//! stays continuous through a velocity reversal). This is the one home of that formula:
//! `twolink-sim`'s plant model and the controller both call it.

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

/// Width of the smoothed sign of the Coulomb feed-forward, rad/s.
pub const COULOMB_SMOOTHING_RAD_S: f64 = 0.01;

/// What a feed-forward knows of each joint's drive beyond the rigid arm (`[joint 1, joint 2]`).
/// All zero ([`DriveTerms::default`]) is the rigid model, the thesis' computed torque.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveTerms {
    /// Reflected rotor inertia, kg·m².
    pub rotor_inertia_kg_m2: [f64; 2],
    /// Viscous friction, N·m·s/rad.
    pub viscous_nm_s_rad: [f64; 2],
    /// Coulomb friction, N·m.
    pub coulomb_nm: [f64; 2],
}

impl DriveTerms {
    /// Checks that every term is finite and not negative (fields `rotor_inertia_kg_m2[j]`, …).
    ///
    /// # Errors
    /// [`crate::Error::Param`] naming the field.
    pub fn check(&self) -> crate::Result<()> {
        for j in 0..2 {
            twolink_kin::param::non_negative(
                format!("rotor_inertia_kg_m2[{j}]"),
                self.rotor_inertia_kg_m2[j],
            )?;
            twolink_kin::param::non_negative(format!("viscous_nm_s_rad[{j}]"), self.viscous_nm_s_rad[j])?;
            twolink_kin::param::non_negative(format!("coulomb_nm[{j}]"), self.coulomb_nm[j])?;
        }
        Ok(())
    }
}

/// The torque a reference sample needs of a plant with these drives, N·m: [`feedforward`] plus the
/// terms of the module doc.
///
/// ```
/// use twolink_ctrl::{DriveTerms, Sample, drive_feedforward, feedforward};
/// use twolink_kin::{Arm, JointPos, Vector2};
/// let arm = Arm::lab();
/// let s = Sample { t_s: 0.0, q: JointPos::new(0.2, 0.4), qd: Vector2::new(1.0, -1.0), qdd: Vector2::new(2.0, 0.5) };
/// assert_eq!(drive_feedforward(&arm, &DriveTerms::default(), &s), feedforward(&arm, &s));
/// let d = DriveTerms { rotor_inertia_kg_m2: [0.02, 0.0], viscous_nm_s_rad: [0.37, 0.0], coulomb_nm: [0.45, 0.0] };
/// let tau = drive_feedforward(&arm, &d, &s);
/// // joint 1: + 0.02·2 (rotor) + 0.37·1 (viscous) + 0.45·tanh(100) (Coulomb)
/// assert!((tau.x - feedforward(&arm, &s).x - (0.04 + 0.37 + 0.45)).abs() < 1e-9);
/// ```
#[inline]
pub fn drive_feedforward(arm: &Arm, drive: &DriveTerms, reference: &Sample) -> Vector2 {
    let rigid = feedforward(arm, reference);
    Vector2::from_fn(|j, _| {
        let v = reference.qd[j];
        rigid[j]
            + drive.rotor_inertia_kg_m2[j] * reference.qdd[j]
            + drive.viscous_nm_s_rad[j] * v
            + drive.coulomb_nm[j] * (v / COULOMB_SMOOTHING_RAD_S).tanh()
    })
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
