//! What a controller may know of the plant: the rigid arm plus, per joint, the drive's torque per
//! unit of command, the reflected rotor inertia, viscous and Coulomb friction ([`PlantModel`]).
//!
//! - [`PlantModel::torque_nm`]: the joint torque a motion needs,
//!   `τ = (M(q) + diag(J_rotor))·q̈ + C(q, q̇)·q̇ + b·q̇ + τ_c·sgn(q̇)`; divided by the drive gain it
//!   is the plant-aware feed-forward command ([`PlantModel::command`]).
//! - [`PlantModel::deliverable_limits`]: per-joint velocity, acceleration and jerk limits the drive
//!   can follow with room left for feedback: the defaults of `[trajectory] timing = "smooth"`.
//!
//! The formula is `twolink-ctrl`'s [`drive_feedforward`] (the controller's feed-forward calls the
//! same one with [`PlantModel::drive_terms`]); its Coulomb term uses a smoothed sign.

pub use twolink_ctrl::COULOMB_SMOOTHING_RAD_S;
use twolink_ctrl::{DriveTerms, Sample, drive_feedforward};
use twolink_kin::{Arm, JointPos, Vector2};

use crate::{Drive, PlantParams};

/// A model of the plant for feed-forward, identification and tuning (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantModel {
    /// The rigid arm (kin's mass model).
    pub arm: Arm,
    /// Joint torque per unit of command, N·m (1 without a drive: the command is the torque).
    pub torque_per_unit_nm: [f64; 2],
    /// The command clamp (infinite without a drive).
    pub command_limit: f64,
    /// Reflected rotor inertia, kg·m².
    pub rotor_inertia_kg_m2: [f64; 2],
    /// Viscous friction, N·m·s/rad.
    pub viscous_nm_s_rad: [f64; 2],
    /// Coulomb friction, N·m.
    pub coulomb_nm: [f64; 2],
}

/// Per-joint motion limits (rad/s, rad/s², rad/s³).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeliverableLimits {
    /// Velocity limits, rad/s.
    pub max_velocity_rad_s: [f64; 2],
    /// Acceleration limits, rad/s².
    pub max_acceleration_rad_s2: [f64; 2],
    /// Jerk limits, rad/s³.
    pub max_jerk_rad_s3: [f64; 2],
}

/// Share of the drive's peak torque the viscous friction may take at the velocity limit.
const VISCOUS_SHARE: f64 = 0.2;
/// Share of the drive's peak torque the motion (inertia and friction) may take at the limits; the
/// rest is left to the feedback.
const MOTION_SHARE: f64 = 0.6;
/// The acceleration limit is reached in this time at the jerk limit, seconds.
const JERK_RAMP_S: f64 = 0.15;
/// The velocity limit never exceeds this, rad/s.
const MAX_VELOCITY_RAD_S: f64 = std::f64::consts::FRAC_PI_2;

impl PlantModel {
    /// The model of `plant` (its drive, rotor inertia and friction as configured; the rigid arm
    /// alone for the ideal plant).
    ///
    /// ```
    /// use twolink_kin::Arm;
    /// use twolink_sim::{PlantModel, PlantParams};
    /// let m = PlantModel::of(&Arm::lab(), &PlantParams::lab());
    /// assert!((m.torque_per_unit_nm[0] - 1.0).abs() < 0.01);
    /// assert_eq!(PlantModel::of(&Arm::sim(), &PlantParams::ideal()).coulomb_nm, [0.0, 0.0]);
    /// ```
    pub fn of(arm: &Arm, plant: &PlantParams) -> Self {
        let d = plant.drive;
        let f = plant.friction;
        Self {
            arm: *arm,
            torque_per_unit_nm: d.map_or([1.0; 2], |d| d.torque_per_unit_nm()),
            command_limit: d.map_or(f64::INFINITY, |d| d.command_limit),
            rotor_inertia_kg_m2: d.map_or([0.0; 2], |d| d.rotor_inertia_kg_m2),
            viscous_nm_s_rad: f.map_or([0.0; 2], |f| f.viscous_nm_s_rad),
            coulomb_nm: f.map_or([0.0; 2], |f| f.coulomb_nm),
        }
    }

    /// The joint torque the reference sample needs (N·m): kin's inverse dynamics plus the rotor
    /// inertia and the friction.
    ///
    /// ```
    /// use twolink_ctrl::Sample;
    /// use twolink_kin::{Arm, JointPos, Vector2};
    /// use twolink_sim::{PlantModel, PlantParams};
    /// let arm = Arm::lab();
    /// let m = PlantModel::of(&arm, &PlantParams::lab());
    /// let s = Sample { t_s: 0.0, q: JointPos::new(0.2, 0.4), qd: Vector2::new(1.0, -1.0), qdd: Vector2::new(2.0, 0.5) };
    /// let rigid = arm.inverse_dynamics(s.q, s.qd, s.qdd);
    /// let tau = m.torque_nm(&s);
    /// // joint 1: + 0.02·2 (rotor) + 0.37·1 (viscous) + 0.45·tanh(100) (Coulomb)
    /// assert!((tau.x - rigid.x - (0.04 + 0.37 + 0.45)).abs() < 1e-9);
    /// ```
    #[inline]
    pub fn torque_nm(&self, reference: &Sample) -> Vector2 {
        drive_feedforward(&self.arm, &self.drive_terms(), reference)
    }

    /// The rotor inertia and friction, as the controller's feed-forward takes them.
    pub fn drive_terms(&self) -> DriveTerms {
        DriveTerms {
            rotor_inertia_kg_m2: self.rotor_inertia_kg_m2,
            viscous_nm_s_rad: self.viscous_nm_s_rad,
            coulomb_nm: self.coulomb_nm,
        }
    }

    /// [`PlantModel::torque_nm`] in command units (divided by the drive gain).
    #[inline]
    pub fn command(&self, reference: &Sample) -> [f64; 2] {
        let tau = self.torque_nm(reference);
        [tau.x / self.torque_per_unit_nm[0], tau.y / self.torque_per_unit_nm[1]]
    }

    /// The largest joint inertia each joint sees (over every elbow angle), rotor included,
    /// kg·m², and the largest coupling `|M12|`.
    fn inertia_bounds(&self) -> ([f64; 2], f64) {
        let mut m = [0.0f64; 2];
        let mut c = 0.0f64;
        for k in 0..=64 {
            let q2 = -std::f64::consts::PI + std::f64::consts::TAU * f64::from(k) / 64.0;
            let mm = self.arm.mass_matrix(JointPos::new(0.0, q2));
            m[0] = m[0].max(mm[(0, 0)]);
            m[1] = m[1].max(mm[(1, 1)]);
            c = c.max(mm[(0, 1)].abs());
        }
        ([m[0] + self.rotor_inertia_kg_m2[0], m[1] + self.rotor_inertia_kg_m2[1]], c)
    }

    /// Motion limits the drive can follow (the defaults of `timing = "smooth"`): per joint, the
    /// velocity at which viscous friction takes 20 % of the peak torque (at most π/2 rad/s), the
    /// acceleration that 60 % of the peak torque gives after friction at that velocity, against
    /// the largest inertia plus the largest coupling `|M12|`, and the jerk
    /// that reaches it in 0.15 s. Without a drive (the ideal plant) the peak torque is the lab
    /// drive's.
    ///
    /// ```
    /// use twolink_kin::Arm;
    /// use twolink_sim::{PlantModel, PlantParams};
    /// let l = PlantModel::of(&Arm::lab(), &PlantParams::lab()).deliverable_limits();
    /// assert!(l.max_velocity_rad_s[0] > 0.5 && l.max_velocity_rad_s[0] <= std::f64::consts::FRAC_PI_2);
    /// assert!((l.max_jerk_rad_s3[1] * 0.15 - l.max_acceleration_rad_s2[1]).abs() < 1e-9);
    /// ```
    pub fn deliverable_limits(&self) -> DeliverableLimits {
        let peak: [f64; 2] = if self.command_limit.is_finite() {
            std::array::from_fn(|j| self.command_limit * self.torque_per_unit_nm[j])
        } else {
            let d = Drive::lab();
            std::array::from_fn(|j| d.command_limit * d.torque_per_unit_nm()[j])
        };
        let v: [f64; 2] = std::array::from_fn(|j| {
            let b = self.viscous_nm_s_rad[j];
            if b > 0.0 { (VISCOUS_SHARE * peak[j] / b).min(MAX_VELOCITY_RAD_S) } else { MAX_VELOCITY_RAD_S }
        });
        let (m, c) = self.inertia_bounds();
        // room for acceleration after friction at full speed
        let room: [f64; 2] = std::array::from_fn(|j| {
            (MOTION_SHARE * peak[j] - self.coulomb_nm[j] - self.viscous_nm_s_rad[j] * v[j])
                .max(0.05 * peak[j])
        });
        // the joint's own inertia plus the coupling to the other joint accelerating alike
        let a: [f64; 2] = std::array::from_fn(|j| room[j] / (m[j] + c));
        DeliverableLimits {
            max_velocity_rad_s: v,
            max_acceleration_rad_s2: a,
            max_jerk_rad_s3: a.map(|x| x / JERK_RAMP_S),
        }
    }
}
