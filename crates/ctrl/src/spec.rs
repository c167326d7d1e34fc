//! The scene-file tables this crate reads: `[trajectory]` ([`TrajectorySpec`], SCENE.md) and
//! `[control]` ([`ControlSpec`], ours). Unknown fields are rejected; validation errors name the
//! field with its table (`trajectory.duration_s = -1 is out of range: must be positive`).
//!
//! ```toml
//! [trajectory]
//! profile = "quintic"              # "linear" | "quintic"
//! timing = "thesis"                # "thesis" | "equal" | "distance" | "limits" | "smooth"
//! duration_s = 10.0                # total time (unused by "limits" and "smooth")
//! rate_hz = 1000                   # sample rate of the table / trajectory_<k>.csv
//! max_velocity_rad_s = [1.0, 1.5]  # per joint; "limits" needs this and/or the next
//! max_acceleration_rad_s2 = [2.0, 3.0]
//! max_jerk_rad_s3 = [20.0, 30.0]   # "smooth" needs all three (the scene fills them from its plant)
//!
//! [control]
//! preset = "sim"                   # gains of SPEC §6: "sim" | "lab"
//! sample_time_s = 0.001
//! integrator_method = "forward-euler"  # | "backward-euler" | "trapezoidal"
//! filter_method = "forward-euler"
//! anti_windup = "none"             # | "clamping" | "back-calculation"
//! back_calculation_gain = [1.0, 1.0]   # Kb per joint, 1/s
//! feedforward = false              # add τ = M(q_r)·q̈_r + C(q_r, q̇_r)·q̇_r
//! p = [20.0, 20.0]                 # per-joint overrides of the preset
//! i = [0.7, 3.0]
//! d = [25.0, 2.0]
//! n = [100.0, 100.0]
//! b = [1.0, 1.0]
//! c = [1.0, 1.0]
//! output_limits = [[-3.14, 3.14], [-3.14, 3.14]]   # [-inf, inf]: no saturation
//! initial_integrator = [0.0, 0.0]
//! initial_filter = [0.0, 0.0]
//! output_to_torque_nm = [1.0, 1.0] # N·m per unit of controller output
//! ```

use serde::{Deserialize, Serialize};
use twolink_kin::Arm;

use crate::error::{Error, Result};
use crate::{AntiWindup, Controller, Discretization, JointControl, MotionLimits, PidParams, Profile, Timing};
use twolink_kin::param::{ParamError, finite, positive};

/// The largest number of rows a sampled table may have (10⁷: 2.8 h at 1 kHz, ≈ 560 MB).
pub const MAX_SAMPLES: f64 = 1e7;

fn default_duration_s() -> f64 {
    10.0
}

fn default_rate_hz() -> f64 {
    1000.0
}

/// The `[trajectory]` table of a scene file (SCENE.md): how a path's waypoints become a timed
/// joint reference.
///
/// ```
/// use twolink_ctrl::{Profile, Timing, TrajectorySpec};
/// let spec: TrajectorySpec = toml::from_str("timing = \"equal\"").unwrap();
/// assert_eq!((spec.profile, spec.timing, spec.duration_s, spec.rate_hz), (Profile::Quintic, Timing::Equal, 10.0, 1000.0));
/// let bad: TrajectorySpec = toml::from_str("duration_s = -1.0").unwrap();
/// assert_eq!(bad.validate().unwrap_err().to_string(), "trajectory.duration_s = -1 is out of range: must be positive");
/// assert!(toml::from_str::<TrajectorySpec>("durations = 1.0").is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// The shape of each segment (default quintic).
    #[serde(default)]
    pub profile: Profile,
    /// How `duration_s` is shared among the segments (default thesis).
    #[serde(default)]
    pub timing: Timing,
    /// Total duration of the reference, seconds (default 10, the thesis' `sumTime`). Not used by
    /// `timing = "limits"`, whose duration is the sum of its segment times.
    #[serde(default = "default_duration_s")]
    pub duration_s: f64,
    /// Sample rate of the table, Hz (default 1000, the thesis' `dec`).
    #[serde(default = "default_rate_hz")]
    pub rate_hz: f64,
    /// Per-joint velocity limits, rad/s: used by `timing = "limits"` and by the sample check.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_velocity_rad_s: Option<[f64; 2]>,
    /// Per-joint acceleration limits, rad/s²: used by `timing = "limits"` and by the sample
    /// check.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_acceleration_rad_s2: Option<[f64; 2]>,
    /// Per-joint jerk limits, rad/s³: used by `timing = "smooth"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_jerk_rad_s3: Option<[f64; 2]>,
}

impl Default for TrajectorySpec {
    fn default() -> Self {
        Self {
            profile: Profile::Quintic,
            timing: Timing::Thesis,
            duration_s: default_duration_s(),
            rate_hz: default_rate_hz(),
            max_velocity_rad_s: None,
            max_acceleration_rad_s2: None,
            max_jerk_rad_s3: None,
        }
    }
}

impl TrajectorySpec {
    /// Checks every field on its own and the combinations: `duration_s` and `rate_hz` finite and
    /// positive, `duration_s·rate_hz ≤ 10⁷` (unless `limits`), limits finite and positive,
    /// `limits` given one of the two limit arrays and the quintic profile.
    ///
    /// # Errors
    /// [`Error::Param`] or [`ParamError::Invalid`] naming the field
    /// (`trajectory.rate_hz`, `trajectory.max_velocity_rad_s[1]`, …).
    pub fn validate(&self) -> Result<()> {
        positive("trajectory.duration_s", self.duration_s)?;
        positive("trajectory.rate_hz", self.rate_hz)?;
        if !matches!(self.timing, Timing::Limits | Timing::Smooth)
            && self.duration_s * self.rate_hz > MAX_SAMPLES
        {
            return Err(Error::from(ParamError::Invalid {
                field: "trajectory.rate_hz".into(),
                problem: format!(
                    "{} Hz over {} s is more than {MAX_SAMPLES:e} samples",
                    self.rate_hz, self.duration_s
                ),
            }));
        }
        for (name, limits) in [
            ("max_velocity_rad_s", self.max_velocity_rad_s),
            ("max_acceleration_rad_s2", self.max_acceleration_rad_s2),
            ("max_jerk_rad_s3", self.max_jerk_rad_s3),
        ] {
            for (j, v) in limits.iter().flatten().enumerate() {
                positive(format!("trajectory.{name}[{j}]"), *v)?;
            }
        }
        if self.timing == Timing::Limits {
            if self.max_velocity_rad_s.is_none() && self.max_acceleration_rad_s2.is_none() {
                return Err(Error::from(ParamError::Invalid {
                    field: "trajectory.max_velocity_rad_s".into(),
                    problem: "this or max_acceleration_rad_s2 is required when timing = \"limits\"".into(),
                }));
            }
            if self.profile == Profile::Linear {
                return Err(Error::from(ParamError::Invalid {
                    field: "trajectory.timing".into(),
                    problem:
                        "\"limits\" needs profile = \"quintic\": the linear profile's velocity jumps at \
                              every waypoint, so no acceleration limit can hold"
                            .into(),
                }));
            }
        }
        if self.timing == Timing::Smooth {
            for (name, given) in [
                ("max_velocity_rad_s", self.max_velocity_rad_s.is_some()),
                ("max_acceleration_rad_s2", self.max_acceleration_rad_s2.is_some()),
                ("max_jerk_rad_s3", self.max_jerk_rad_s3.is_some()),
            ] {
                if !given {
                    return Err(Error::from(ParamError::Invalid {
                        field: format!("trajectory.{name}"),
                        problem:
                            "is required when timing = \"smooth\" (a scene fills it from its plant's drive)"
                                .into(),
                    }));
                }
            }
            if self.profile == Profile::Linear {
                return Err(Error::from(ParamError::Invalid {
                    field: "trajectory.profile".into(),
                    problem:
                        "timing = \"smooth\" has its own jerk-limited shape: leave profile at \"quintic\""
                            .into(),
                }));
            }
        }
        Ok(())
    }

    /// The jerk limits given (absent ones are infinite), rad/s³.
    pub fn jerk_limits(&self) -> [f64; 2] {
        self.max_jerk_rad_s3.unwrap_or([f64::INFINITY; 2])
    }

    /// The velocity and acceleration limits given (absent ones are infinite).
    pub fn motion_limits(&self) -> MotionLimits {
        MotionLimits {
            max_velocity_rad_s: self.max_velocity_rad_s.unwrap_or([f64::INFINITY; 2]),
            max_acceleration_rad_s2: self.max_acceleration_rad_s2.unwrap_or([f64::INFINITY; 2]),
        }
    }
}

/// Which gains of SPEC §6 a [`ControlSpec`] starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GainPreset {
    /// The thesis' Simscape gains ([`PidParams::sim`]), output in N·m, no saturation.
    #[default]
    Sim,
    /// The thesis' lab gains ([`PidParams::lab`]), output saturated at ±3.14 drive units.
    #[serde(alias = "real")]
    Lab,
}

impl GainPreset {
    /// The two joints' parameters of this preset.
    pub fn params(self) -> [PidParams; 2] {
        match self {
            GainPreset::Sim => [PidParams::sim(0), PidParams::sim(1)],
            GainPreset::Lab => [PidParams::lab(0), PidParams::lab(1)],
        }
    }
}

fn default_sample_time_s() -> f64 {
    0.001
}

fn is_default_sample_time(v: &f64) -> bool {
    *v == default_sample_time_s()
}

fn is_false(v: &bool) -> bool {
    !*v
}

/// The `[control]` table of a scene file (ours; see the module doc): a gain preset, per-joint
/// overrides and the controller options. Arrays are `[joint 1, joint 2]`.
///
/// ```
/// use twolink_ctrl::{AntiWindup, ControlSpec, GainPreset};
/// let spec: ControlSpec = toml::from_str(r#"
///     preset = "lab"
///     anti_windup = "back-calculation"
///     i = [0.6, 1.8]
/// "#).unwrap();
/// let [j1, j2] = spec.params().unwrap();
/// assert_eq!((j1.p, j1.i, j1.output_max), (39.5, 0.6, twolink_ctrl::LAB_OUTPUT_LIMIT));
/// assert_eq!((j2.i, j2.anti_windup), (1.8, AntiWindup::BackCalculation));
/// let bad: ControlSpec = toml::from_str("n = [100.0, -5.0]").unwrap();
/// assert_eq!(bad.params().unwrap_err().to_string(), "control.n[1] = -5 is out of range: must be positive");
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// The gains the overrides apply to.
    #[serde(default)]
    pub preset: GainPreset,
    /// Controller sample time, seconds (default 0.001, the simulation step).
    #[serde(default = "default_sample_time_s", skip_serializing_if = "is_default_sample_time")]
    pub sample_time_s: f64,
    /// Discretisation of the integrators (default forward Euler, as Simulink's discrete PID).
    #[serde(default)]
    pub integrator_method: Discretization,
    /// Discretisation of the derivative filters (default forward Euler).
    #[serde(default)]
    pub filter_method: Discretization,
    /// Anti-windup (default none, as the thesis' blocks).
    #[serde(default)]
    pub anti_windup: AntiWindup,
    /// Back-calculation gains `Kb`, 1/s (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub back_calculation_gain: Option<[f64; 2]>,
    /// Add the computed-torque feed-forward `M(q_r)·q̈_r + C(q_r, q̇_r)·q̇_r` (default false).
    #[serde(default, skip_serializing_if = "is_false")]
    pub feedforward: bool,
    /// Proportional gains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p: Option<[f64; 2]>,
    /// Integral gains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub i: Option<[f64; 2]>,
    /// Derivative gains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<[f64; 2]>,
    /// Derivative filter coefficients, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n: Option<[f64; 2]>,
    /// Proportional setpoint weights.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<[f64; 2]>,
    /// Derivative setpoint weights.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c: Option<[f64; 2]>,
    /// `[[min, max], [min, max]]` output limits; `[-inf, inf]` disables saturation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_limits: Option<[[f64; 2]; 2]>,
    /// Initial integrator states.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_integrator: Option<[f64; 2]>,
    /// Initial derivative-filter states.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_filter: Option<[f64; 2]>,
    /// N·m of joint torque per unit of controller output (default 1: the `sim` gains output
    /// torque directly). The lab drive's factor (±3.14 → ±10 V → current → torque) is not in the
    /// thesis; a plant model sets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_to_torque_nm: Option<[f64; 2]>,
}

impl Default for ControlSpec {
    /// The `sim` gains at 1 ms, forward Euler, no anti-windup, no feed-forward, no overrides.
    fn default() -> Self {
        Self {
            preset: GainPreset::Sim,
            sample_time_s: default_sample_time_s(),
            integrator_method: Discretization::ForwardEuler,
            filter_method: Discretization::ForwardEuler,
            anti_windup: AntiWindup::None,
            back_calculation_gain: None,
            feedforward: false,
            p: None,
            i: None,
            d: None,
            n: None,
            b: None,
            c: None,
            output_limits: None,
            initial_integrator: None,
            initial_filter: None,
            output_to_torque_nm: None,
        }
    }
}

impl ControlSpec {
    /// The two joints' validated controller parameters: the preset with the overrides applied.
    ///
    /// # Errors
    /// As [`crate::Pid::new`], with fields named `control.<field>[joint]` (`control.p[0]`,
    /// `control.output_limits[1]`, `control.sample_time_s`).
    pub fn params(&self) -> Result<[PidParams; 2]> {
        let mut out = self.preset.params();
        for (j, k) in out.iter_mut().enumerate() {
            let pick = |o: Option<[f64; 2]>, v: f64| o.map_or(v, |a| a[j]);
            k.p = pick(self.p, k.p);
            k.i = pick(self.i, k.i);
            k.d = pick(self.d, k.d);
            k.n = pick(self.n, k.n);
            k.b = pick(self.b, k.b);
            k.c = pick(self.c, k.c);
            k.kb = pick(self.back_calculation_gain, k.kb);
            k.integrator_ic = pick(self.initial_integrator, k.integrator_ic);
            k.filter_ic = pick(self.initial_filter, k.filter_ic);
            if let Some(l) = self.output_limits {
                [k.output_min, k.output_max] = l[j];
            }
            k.anti_windup = self.anti_windup;
            k.integrator_method = self.integrator_method;
            k.filter_method = self.filter_method;
            let name = |f: &str| match f {
                "sample_time_s" => "control.sample_time_s".to_string(),
                "kb" => format!("control.back_calculation_gain[{j}]"),
                "integrator_ic" => format!("control.initial_integrator[{j}]"),
                "filter_ic" => format!("control.initial_filter[{j}]"),
                "output_min" | "output_max" => format!("control.output_limits[{j}]"),
                other => format!("control.{other}[{j}]"),
            };
            k.check(self.sample_time_s, &name)?;
        }
        Ok(out)
    }

    /// N·m per unit of controller output, per joint (validated finite).
    ///
    /// # Errors
    /// [`Error::Param`] naming `control.output_to_torque_nm[j]`.
    pub fn output_to_torque_nm(&self) -> Result<[f64; 2]> {
        let v = self.output_to_torque_nm.unwrap_or([1.0, 1.0]);
        for (j, x) in v.iter().enumerate() {
            finite(format!("control.output_to_torque_nm[{j}]"), *x)?;
        }
        Ok(v)
    }

    /// The two-joint controller this table describes for a plant commanded in N·m (the ideal
    /// plant: `output_to_torque_nm` is the command per unit of output, one unit of command is
    /// 1 N·m); `model` is the arm model the feed-forward uses (kept even when feed-forward is
    /// off). A plant with a drive builds its controller from its own conversion
    /// (`twolink-sim`'s `run`).
    ///
    /// # Errors
    /// As [`ControlSpec::params`] and [`ControlSpec::output_to_torque_nm`].
    pub fn build(&self, model: &Arm) -> Result<Controller> {
        let [p1, p2] = self.params()?;
        let scale = self.output_to_torque_nm()?;
        let joints = [JointControl::Pid(p1), JointControl::Pid(p2)];
        Ok(Controller::from_checked(joints, self.sample_time_s, scale, [1.0, 1.0], self.feedforward, *model))
    }
}
