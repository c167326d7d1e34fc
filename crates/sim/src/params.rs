//! The plant's parameters: the fixed step, and the lab arm's imperfections, each optional
//! (`None` = off). [`PlantParams::ideal`] has none of them; [`PlantParams::lab`] has all of them
//! with the values chosen in `docs/control.md` ("The lab plant").
//!
//! Every imperfection acts per joint and is given at the joint (after the gearbox):
//! - [`Friction`]: viscous `b·q̇`, Coulomb `τ_c·sign(q̇)` while moving, and stiction: at rest a
//!   joint holds until the net torque on it exceeds the breakaway torque `τ_s ≥ τ_c`.
//! - [`Drive`]: the command chain of the lab: the controller output `u` is clamped to
//!   `±command_limit` (3.14), scaled to volts (`±10 V`), turned into a current set-point by the
//!   current-controlled amplifier (`amps_per_volt`), followed by the current loop (a first-order
//!   lag), and into joint torque by the motor and gearbox (`torque_per_amp_nm`). The motor's rotor
//!   inertia, reflected through the gearbox, adds to the joint's inertia.
//! - [`Encoder`]: incremental encoders, `counts_per_rev` counts per joint revolution, zeroed at
//!   the start pose: the reading is `start + counts·2π/counts_per_rev`.
//! - [`Noise`]: seeded Gaussian jitter on the angle seen by the encoder (before quantisation, so
//!   a joint resting near a count edge flickers by one count, as a real encoder on a vibrating
//!   arm does); with the encoder off it is added to the true angle.
//!
//! Without a drive the command is the joint torque in N·m (the Simscape model's input).

use twolink_ctrl::LAB_OUTPUT_LIMIT;

use crate::Error;
use crate::error::Result;
use twolink_kin::param::{ParamError, finite, non_negative, positive};

/// Viscous and Coulomb friction with stiction, per joint `[joint 1, joint 2]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// Viscous coefficient `b`, N·m·s/rad (friction torque `−b·q̇`).
    pub viscous_nm_s_rad: [f64; 2],
    /// Coulomb (kinetic) friction torque while the joint moves, N·m.
    pub coulomb_nm: [f64; 2],
    /// Breakaway (static) torque: a joint at rest stays at rest while the torque needed to hold it
    /// is below this, N·m. At least `coulomb_nm`.
    pub breakaway_nm: [f64; 2],
    /// A joint slower than this counts as at rest (stiction applies), rad/s.
    pub stick_velocity_rad_s: f64,
}

/// The drive command chain and motor of each joint (`[joint 1, joint 2]` where per joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// The command is clamped to `±command_limit` (the thesis' PID saturation, 3.14).
    pub command_limit: f64,
    /// Volts per unit of command: `10 V / 3.14` in the lab.
    pub volts_per_unit: f64,
    /// Current set-point of the current-controlled amplifier per volt of command, A/V.
    pub amps_per_volt: [f64; 2],
    /// Joint torque per ampere of motor current (torque constant × gear ratio × efficiency), N·m/A.
    pub torque_per_amp_nm: [f64; 2],
    /// Time constant of the amplifier's current loop, seconds (0: the current follows the set-point
    /// at once).
    pub current_time_constant_s: f64,
    /// Rotor inertia of the motor reflected through the gearbox (`J_rotor·ratio²`), kg·m².
    pub rotor_inertia_kg_m2: [f64; 2],
}

impl Drive {
    /// Steady-state joint torque per unit of command below the limit, N·m.
    pub fn torque_per_unit_nm(&self) -> [f64; 2] {
        std::array::from_fn(|j| self.volts_per_unit * self.amps_per_volt[j] * self.torque_per_amp_nm[j])
    }
}

/// Incremental encoders, `[joint 1, joint 2]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Encoder {
    /// Counts per joint revolution (22 800 in the lab: 400 counts per motor turn × a 57:1 gear).
    pub counts_per_rev: [u32; 2],
}

impl Encoder {
    /// One count, radians.
    pub fn resolution_rad(&self) -> [f64; 2] {
        self.counts_per_rev.map(|c| std::f64::consts::TAU / f64::from(c))
    }
}

/// Seeded Gaussian measurement noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Standard deviation of the angle jitter, radians, per joint.
    pub std_rad: [f64; 2],
    /// Seed of the noise generator (`ChaCha8Rng::seed_from_u64`).
    pub seed: u64,
}

/// Everything the plant needs besides the arm. Build with `..PlantParams::ideal()` or
/// `..PlantParams::lab()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    /// The fixed step of the plant and of the controller, seconds (default 0.001: 1 kHz).
    pub step_s: f64,
    /// Solver sub-steps per step (rapier's solver iterations; default 4).
    pub substeps: usize,
    /// Joint friction; `None`: frictionless.
    pub friction: Option<Friction>,
    /// The drive chain; `None`: the command is the joint torque in N·m.
    pub drive: Option<Drive>,
    /// Encoders; `None`: the measurement is the true angle (plus noise, if on).
    pub encoder: Option<Encoder>,
    /// Measurement noise; `None`: none.
    pub noise: Option<Noise>,
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::ideal()
    }
}

/// The lab values; see `docs/control.md` for where each comes from.
pub(crate) mod lab {
    /// Viscous friction at the joint, N·m·s/rad.
    pub const VISCOUS_NM_S_RAD: [f64; 2] = [0.37, 0.41];
    /// Coulomb friction at the joint, N·m.
    pub const COULOMB_NM: [f64; 2] = [0.45, 0.052];
    /// Breakaway torque at the joint, N·m.
    pub const BREAKAWAY_NM: [f64; 2] = [0.61, 0.13];
    /// Below this a joint counts as at rest, rad/s.
    pub const STICK_VELOCITY_RAD_S: f64 = 1e-3;
    /// Amplifier gain, A/V.
    pub const AMPS_PER_VOLT: [f64; 2] = [0.5, 0.5];
    /// Joint torque per motor ampere, N·m/A.
    pub const TORQUE_PER_AMP_NM: [f64; 2] = [0.628, 0.835];
    /// Current-loop time constant, s.
    pub const CURRENT_TIME_CONSTANT_S: f64 = 3e-4;
    /// Reflected rotor inertia, kg·m².
    pub const ROTOR_INERTIA_KG_M2: [f64; 2] = [0.02, 0.01];
    /// Encoder counts per joint revolution (thesis §6.1).
    pub const COUNTS_PER_REV: u32 = 22_800;
    /// Angle jitter seen by the encoder, radians (0.3 count).
    pub const NOISE_STD_RAD: f64 = 0.3 * std::f64::consts::TAU / 22_800.0;
    /// Default noise seed.
    pub const SEED: u64 = 1;
}

impl PlantParams {
    /// The rigid arm alone at 1 kHz with 4 sub-steps: no friction, the command is the joint
    /// torque, exact measurements.
    pub fn ideal() -> Self {
        Self { step_s: 1e-3, substeps: 4, friction: None, drive: None, encoder: None, noise: None }
    }

    /// The lab arm's imperfections, all on (values in `docs/control.md`).
    pub fn lab() -> Self {
        Self {
            friction: Some(Friction::lab()),
            drive: Some(Drive::lab()),
            encoder: Some(Encoder::lab()),
            noise: Some(Noise::lab()),
            ..Self::ideal()
        }
    }

    /// The joint torque one unit of command stands for, N·m (at steady state below the drive's
    /// limit; 1 without a drive, where the command is the torque). The controller converts its
    /// feed-forward into command units with it.
    pub fn torque_per_command_nm(&self) -> [f64; 2] {
        self.drive.map_or([1.0; 2], |d| d.torque_per_unit_nm())
    }

    /// The command per unit of controller output, given the scene's
    /// `control.output_to_torque_nm`: without a drive the command is a torque and that field
    /// converts (default 1 N·m per unit); with a drive the controller's output is the drive
    /// command itself (1), and the field cannot apply.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] naming `control.output_to_torque_nm` when it is given for a plant with
    /// a drive.
    pub fn command_per_output(&self, output_to_torque_nm: Option<[f64; 2]>) -> Result<[f64; 2]> {
        match (self.drive.is_some(), output_to_torque_nm) {
            (false, k) => Ok(k.unwrap_or([1.0; 2])),
            (true, None) => Ok([1.0; 2]),
            (true, Some(_)) => Err(Error::from(ParamError::Invalid {
                field: "control.output_to_torque_nm".into(),
                problem: "cannot apply: the plant's drive converts the controller output (drive \
                          units) into torque; remove it, or use a plant without [plant.drive]"
                    .into(),
            })),
        }
    }

    /// Checks every field; errors name the field as in the `[plant]` scene table
    /// (`plant.friction.coulomb_nm[1]`).
    ///
    /// # Errors
    /// [`Error::Param`] or [`ParamError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<()> {
        positive("plant.step_s", self.step_s)?;
        if self.step_s > 0.1 {
            return Err(ParamError::OutOfRange {
                field: "plant.step_s".into(),
                value: self.step_s,
                expected: "must be at most 0.1 s",
            }
            .into());
        }
        if !(1..=64).contains(&self.substeps) {
            return Err(ParamError::OutOfRange {
                field: "plant.substeps".into(),
                value: self.substeps as f64,
                expected: "must be 1 to 64",
            }
            .into());
        }
        if let Some(f) = &self.friction {
            for j in 0..2 {
                non_negative(format!("plant.friction.viscous_nm_s_rad[{j}]"), f.viscous_nm_s_rad[j])?;
                non_negative(format!("plant.friction.coulomb_nm[{j}]"), f.coulomb_nm[j])?;
                non_negative(format!("plant.friction.breakaway_nm[{j}]"), f.breakaway_nm[j])?;
                if f.breakaway_nm[j] < f.coulomb_nm[j] {
                    return Err(Error::from(ParamError::Invalid {
                        field: format!("plant.friction.breakaway_nm[{j}]"),
                        problem: format!(
                            "the breakaway torque {} N·m must be at least the Coulomb torque {} N·m",
                            f.breakaway_nm[j], f.coulomb_nm[j]
                        ),
                    }));
                }
            }
            non_negative("plant.friction.stick_velocity_rad_s", f.stick_velocity_rad_s)?;
        }
        if let Some(d) = &self.drive {
            positive("plant.drive.command_limit", d.command_limit)?;
            positive("plant.drive.volts_per_unit", d.volts_per_unit)?;
            for j in 0..2 {
                finite(format!("plant.drive.amps_per_volt[{j}]"), d.amps_per_volt[j])?;
                finite(format!("plant.drive.torque_per_amp_nm[{j}]"), d.torque_per_amp_nm[j])?;
                non_negative(format!("plant.drive.rotor_inertia_kg_m2[{j}]"), d.rotor_inertia_kg_m2[j])?;
            }
            non_negative("plant.drive.current_time_constant_s", d.current_time_constant_s)?;
        }
        if let Some(e) = &self.encoder {
            for j in 0..2 {
                if e.counts_per_rev[j] < 4 {
                    return Err(ParamError::OutOfRange {
                        field: format!("plant.encoder.counts_per_rev[{j}]"),
                        value: f64::from(e.counts_per_rev[j]),
                        expected: "must be at least 4",
                    }
                    .into());
                }
            }
        }
        if let Some(n) = &self.noise {
            for j in 0..2 {
                non_negative(format!("plant.noise.std_rad[{j}]"), n.std_rad[j])?;
            }
        }
        Ok(())
    }
}

impl Friction {
    /// The lab values (see `docs/control.md`).
    pub fn lab() -> Self {
        Self {
            viscous_nm_s_rad: lab::VISCOUS_NM_S_RAD,
            coulomb_nm: lab::COULOMB_NM,
            breakaway_nm: lab::BREAKAWAY_NM,
            stick_velocity_rad_s: lab::STICK_VELOCITY_RAD_S,
        }
    }
}

impl Drive {
    /// The lab values: ±3.14 → ±10 V, a current-controlled amplifier and a geared motor per joint
    /// (see `docs/control.md`).
    pub fn lab() -> Self {
        Self {
            command_limit: LAB_OUTPUT_LIMIT,
            volts_per_unit: 10.0 / LAB_OUTPUT_LIMIT,
            amps_per_volt: lab::AMPS_PER_VOLT,
            torque_per_amp_nm: lab::TORQUE_PER_AMP_NM,
            current_time_constant_s: lab::CURRENT_TIME_CONSTANT_S,
            rotor_inertia_kg_m2: lab::ROTOR_INERTIA_KG_M2,
        }
    }
}

impl Encoder {
    /// 22 800 counts per revolution on both joints (thesis §6.1).
    pub fn lab() -> Self {
        Self { counts_per_rev: [lab::COUNTS_PER_REV; 2] }
    }
}

impl Noise {
    /// 0.3 count of jitter on both joints, seed 1.
    pub fn lab() -> Self {
        Self { std_rad: [lab::NOISE_STD_RAD; 2], seed: lab::SEED }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lab_chain_maps_full_command_to_ten_volts() {
        let d = Drive::lab();
        assert!((d.command_limit * d.volts_per_unit - 10.0).abs() < 1e-12);
        let k = d.torque_per_unit_nm();
        assert!((k[0] - 10.0 / LAB_OUTPUT_LIMIT * d.amps_per_volt[0] * d.torque_per_amp_nm[0]).abs() < 1e-12);
        assert!((Encoder::lab().resolution_rad()[1] * 22_800.0 - std::f64::consts::TAU).abs() < 1e-12);
    }

    #[test]
    fn presets_validate() {
        PlantParams::ideal().validate().unwrap();
        PlantParams::lab().validate().unwrap();
        assert_eq!(PlantParams::default(), PlantParams::ideal());
    }
}
