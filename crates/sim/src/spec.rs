//! The `[plant]` table of a scene file (ours; documented in `docs/control.md`): a preset and
//! overrides of the step, the sub-steps and each imperfection. Unknown fields are rejected;
//! validation errors name the field (`plant.friction.coulomb_nm[1] = -0.1 is out of range: …`).
//!
//! ```toml
//! [plant]
//! preset = "lab"                     # "ideal" (nothing below on) | "lab" (everything on)
//! step_s = 0.001                     # fixed step of plant and controller, s
//! substeps = 4                       # solver sub-steps per step
//!
//! [plant.friction]                   # each sub-table: `enabled` and overrides, all optional
//! enabled = true
//! viscous_nm_s_rad = [0.37, 0.41]
//! coulomb_nm = [0.45, 0.052]
//! breakaway_nm = [0.61, 0.13]
//! stick_velocity_rad_s = 0.001
//!
//! [plant.drive]
//! command_limit = 3.14
//! volts_per_unit = 3.1847                # 10 V / 3.14
//! amps_per_volt = [0.5, 0.5]
//! torque_per_amp_nm = [0.628, 0.835]
//! current_time_constant_s = 0.0003
//! rotor_inertia_kg_m2 = [0.02, 0.01]
//!
//! [plant.encoder]
//! counts_per_rev = [22800, 22800]
//!
//! [plant.noise]
//! std_rad = [0.0000827, 0.0000827]
//! seed = 1
//! ```
//!
//! An imperfection is on when its sub-table says `enabled = true`, or, without `enabled`, when the
//! preset has it. Overrides start from the preset's values, or from the `lab` values when the
//! preset does not have the imperfection (so `preset = "ideal"` with `[plant.encoder]
//! enabled = true` gives the ideal arm read through the lab encoders). Overrides of an
//! imperfection that ends up off are an error, not silently ignored.

use serde::{Deserialize, Serialize};

use crate::{Drive, Encoder, Error, Friction, Noise, PlantParams, Result};
use twolink_kin::param::ParamError;

/// The plant presets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantPreset {
    /// The rigid arm alone ([`PlantParams::ideal`]).
    #[default]
    Ideal,
    /// With all the lab imperfections ([`PlantParams::lab`]).
    #[serde(alias = "real")]
    Lab,
}

/// `[plant.friction]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// On or off (default: as the preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// Viscous coefficients, N·m·s/rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous_nm_s_rad: Option<[f64; 2]>,
    /// Coulomb torques, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_nm: Option<[f64; 2]>,
    /// Breakaway torques, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub breakaway_nm: Option<[f64; 2]>,
    /// At-rest velocity threshold, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stick_velocity_rad_s: Option<f64>,
}

/// `[plant.drive]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    /// On or off (default: as the preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// Command clamp, controller units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command_limit: Option<f64>,
    /// Volts per unit of command.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub volts_per_unit: Option<f64>,
    /// Amplifier gain, A/V.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amps_per_volt: Option<[f64; 2]>,
    /// Joint torque per motor ampere, N·m/A.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_per_amp_nm: Option<[f64; 2]>,
    /// Current-loop time constant, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_time_constant_s: Option<f64>,
    /// Reflected rotor inertia, kg·m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotor_inertia_kg_m2: Option<[f64; 2]>,
}

/// `[plant.encoder]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderSpec {
    /// On or off (default: as the preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// Counts per joint revolution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counts_per_rev: Option<[u32; 2]>,
}

/// `[plant.noise]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// On or off (default: as the preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// Standard deviation of the angle jitter, radians.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub std_rad: Option<[f64; 2]>,
    /// Seed of the noise generator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// The `[plant]` table.
///
/// ```
/// use twolink_sim::PlantSpec;
/// let spec: PlantSpec = toml::from_str(r#"
///     preset = "lab"
///     [noise]
///     seed = 7
///     [friction]
///     enabled = false
/// "#).unwrap();
/// let p = spec.params().unwrap();
/// assert!(p.friction.is_none() && p.drive.is_some());
/// assert_eq!(p.noise.unwrap().seed, 7);
///
/// let bad: PlantSpec = toml::from_str("[drive]\ncommand_limit = -1.0\nenabled = true").unwrap();
/// assert_eq!(bad.params().unwrap_err().to_string(), "plant.drive.command_limit = -1 is out of range: must be positive");
/// assert!(toml::from_str::<PlantSpec>("substep = 4").is_err());
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// The preset the overrides apply to (default `ideal`).
    #[serde(default)]
    pub preset: PlantPreset,
    /// Fixed step, seconds (default 0.001).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_s: Option<f64>,
    /// Solver sub-steps per step (default 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub substeps: Option<usize>,
    /// Friction overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSpec>,
    /// Drive overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drive: Option<DriveSpec>,
    /// Encoder overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder: Option<EncoderSpec>,
    /// Noise overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
}

/// Whether an imperfection is on and its base values: the preset's if it has it, else `lab`'s.
/// Errors if overrides were given for one that ends up off.
fn resolve<T: Copy>(
    table: &str,
    preset: Option<T>,
    lab: T,
    enabled: Option<bool>,
    has_overrides: bool,
) -> Result<Option<T>> {
    let on = enabled.unwrap_or(preset.is_some());
    if !on && has_overrides {
        return Err(Error::from(ParamError::Invalid {
            field: format!("plant.{table}"),
            problem: format!(
                "values are given but the {table} is off (add `enabled = true`, or remove them)"
            ),
        }));
    }
    Ok(on.then(|| preset.unwrap_or(lab)))
}

impl PlantSpec {
    /// The plant parameters: the preset with the overrides applied, validated.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for overrides of an imperfection that is off, and
    /// [`PlantParams::validate`]'s errors (fields named `plant.<table>.<field>[joint]`).
    pub fn params(&self) -> Result<PlantParams> {
        let mut p = match self.preset {
            PlantPreset::Ideal => PlantParams::ideal(),
            PlantPreset::Lab => PlantParams::lab(),
        };
        if let Some(v) = self.step_s {
            p.step_s = v;
        }
        if let Some(v) = self.substeps {
            p.substeps = v;
        }
        let f = self.friction.clone().unwrap_or_default();
        let overrides = f.viscous_nm_s_rad.is_some()
            || f.coulomb_nm.is_some()
            || f.breakaway_nm.is_some()
            || f.stick_velocity_rad_s.is_some();
        p.friction = resolve("friction", p.friction, Friction::lab(), f.enabled, overrides)?.map(|mut x| {
            set(&mut x.viscous_nm_s_rad, f.viscous_nm_s_rad);
            set(&mut x.coulomb_nm, f.coulomb_nm);
            set(&mut x.breakaway_nm, f.breakaway_nm);
            set(&mut x.stick_velocity_rad_s, f.stick_velocity_rad_s);
            x
        });
        let d = self.drive.clone().unwrap_or_default();
        let overrides = d.command_limit.is_some()
            || d.volts_per_unit.is_some()
            || d.amps_per_volt.is_some()
            || d.torque_per_amp_nm.is_some()
            || d.current_time_constant_s.is_some()
            || d.rotor_inertia_kg_m2.is_some();
        p.drive = resolve("drive", p.drive, Drive::lab(), d.enabled, overrides)?.map(|mut x| {
            set(&mut x.command_limit, d.command_limit);
            set(&mut x.volts_per_unit, d.volts_per_unit);
            set(&mut x.amps_per_volt, d.amps_per_volt);
            set(&mut x.torque_per_amp_nm, d.torque_per_amp_nm);
            set(&mut x.current_time_constant_s, d.current_time_constant_s);
            set(&mut x.rotor_inertia_kg_m2, d.rotor_inertia_kg_m2);
            x
        });
        let e = self.encoder.clone().unwrap_or_default();
        p.encoder = resolve("encoder", p.encoder, Encoder::lab(), e.enabled, e.counts_per_rev.is_some())?
            .map(|mut x| {
                set(&mut x.counts_per_rev, e.counts_per_rev);
                x
            });
        let n = self.noise.clone().unwrap_or_default();
        let overrides = n.std_rad.is_some() || n.seed.is_some();
        p.noise = resolve("noise", p.noise, Noise::lab(), n.enabled, overrides)?.map(|mut x| {
            set(&mut x.std_rad, n.std_rad);
            set(&mut x.seed, n.seed);
            x
        });
        p.validate()?;
        Ok(p)
    }
}

fn set<T>(slot: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *slot = v;
    }
}
