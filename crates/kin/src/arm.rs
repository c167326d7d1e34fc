//! The arm model: link geometry, mass properties derived from solid bricks, joint limits, the
//! `sim` and `lab` presets, and the scene-file form [`ArmSpec`].
//!
//! Each link is a solid brick in its own frame: the frame's origin is the link's joint axis, its X
//! axis points along the link to the next axis (or the tip). The brick spans
//! `x ∈ [-overhang_m, length_m]`, `y ∈ [-width_m/2, width_m/2]` and is `height_m` tall (along Z,
//! which only matters for the mass).

use serde::{Deserialize, Serialize};

use crate::param::{ParamError, finite, non_negative, positive};
use crate::{Error, JointPos, Result};

/// One link as built: geometry and material. Lengths in metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Link {
    /// Joint axis to the next joint axis (link 1) or to the tip point (link 2), metres.
    pub length_m: f64,
    /// Width of the link body across the link, metres (full-link collision body).
    pub width_m: f64,
    /// How far the body extends behind its joint axis, metres (0 for the `sim` arm).
    pub overhang_m: f64,
    /// Height of the brick along Z, metres (mass only).
    pub height_m: f64,
    /// Density of the brick, kg/m³ (Simscape's default is 1000).
    pub density_kg_m3: f64,
}

/// The rectangle a link occupies in its own frame (origin at its joint axis, X along the link).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkBody {
    /// Rear end of the body along X (= −overhang), metres.
    pub x_min_m: f64,
    /// Front end of the body along X (= length), metres.
    pub x_max_m: f64,
    /// Half the width, metres.
    pub half_width_m: f64,
}

impl LinkBody {
    /// Centre of the rectangle along the link's X axis, metres.
    pub fn center_x_m(&self) -> f64 {
        0.5 * (self.x_min_m + self.x_max_m)
    }

    /// Half the extent along the link, metres.
    pub fn half_length_m(&self) -> f64 {
        0.5 * (self.x_max_m - self.x_min_m)
    }

    /// The largest distance of any point of the body from the joint axis, metres. A rotation of
    /// the link by `dq` moves no body point further than `reach_m() · |dq|`.
    pub fn reach_m(&self) -> f64 {
        self.x_min_m.abs().max(self.x_max_m.abs()).hypot(self.half_width_m)
    }

    /// The four corners in the link frame, counter-clockwise from the rear right corner.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let (x0, x1, h) = (self.x_min_m, self.x_max_m, self.half_width_m);
        [[x0, -h], [x1, -h], [x1, h], [x0, h]]
    }
}

/// Mass properties of a link, derived from its brick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkMass {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of mass along the link's X axis, measured from its joint axis, metres.
    pub com_m: f64,
    /// Moment of inertia about the Z axis through the centre of mass, kg·m².
    pub inertia_kg_m2: f64,
}

impl Link {
    /// The body rectangle in the link frame.
    pub fn body(&self) -> LinkBody {
        LinkBody { x_min_m: -self.overhang_m, x_max_m: self.length_m, half_width_m: 0.5 * self.width_m }
    }

    /// Mass, centre of mass and inertia of the solid brick: `m = ρ·w·(l + o)·h`,
    /// `I = m·((l + o)² + w²)/12` about the centre of mass, which sits at `(l − o)/2`.
    ///
    /// ```
    /// // the `sim` link 1: 10 × 50 × 10 cm at 1000 kg/m³ is 5 kg
    /// let m = twolink_kin::Arm::sim().links()[0].mass();
    /// assert!((m.mass_kg - 5.0).abs() < 1e-12);
    /// assert!((m.com_m - 0.25).abs() < 1e-12);
    /// assert!((m.inertia_kg_m2 - 5.0 * (0.25 + 0.01) / 12.0).abs() < 1e-12);
    /// ```
    pub fn mass(&self) -> LinkMass {
        let long = self.length_m + self.overhang_m;
        let mass_kg = self.density_kg_m3 * self.width_m * long * self.height_m;
        LinkMass {
            mass_kg,
            com_m: 0.5 * (self.length_m - self.overhang_m),
            inertia_kg_m2: mass_kg * (long * long + self.width_m * self.width_m) / 12.0,
        }
    }
}

/// Joint limits in radians: `lo.q1 ≤ q1 ≤ hi.q1`, `lo.q2 ≤ q2 ≤ hi.q2`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower limits, radians.
    pub lo: JointPos,
    /// Upper limits, radians.
    pub hi: JointPos,
}

impl JointLimits {
    /// ±175° on both joints, the lab arm's software limits.
    pub fn thesis() -> Self {
        let l = 175f64.to_radians();
        Self { lo: JointPos::new(-l, -l), hi: JointPos::new(l, l) }
    }

    /// True when `q` is inside the limits (inclusive).
    pub fn contains(&self, q: JointPos) -> bool {
        (self.lo.q1..=self.hi.q1).contains(&q.q1) && (self.lo.q2..=self.hi.q2).contains(&q.q2)
    }

    /// `[lo, hi]` of one joint (0 or 1), radians.
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn joint(&self, joint: usize) -> [f64; 2] {
        [self.lo[joint], self.hi[joint]]
    }
}

/// Everything that defines an arm, unvalidated. Turn it into an [`Arm`] with [`Arm::new`]
/// (which runs [`ArmParams::validate`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArmParams {
    /// Link 1 and link 2.
    pub links: [Link; 2],
    /// Joint limits, radians.
    pub limits: JointLimits,
}

impl ArmParams {
    /// Checks the numbers as [`Arm::new`] does (it calls this): every number finite; lengths,
    /// widths, heights and densities positive; overhangs zero or positive; for each joint
    /// `-π < lo < hi ≤ π`.
    ///
    /// # Errors
    /// As [`Arm::new`].
    pub fn validate(&self) -> Result<()> {
        for (i, l) in self.links.iter().enumerate() {
            positive(format!("link_lengths_m[{i}]"), l.length_m)?;
            positive(format!("link_widths_m[{i}]"), l.width_m)?;
            non_negative(format!("link_overhangs_m[{i}]"), l.overhang_m)?;
            positive(format!("link_heights_m[{i}]"), l.height_m)?;
            positive(format!("link_densities_kg_m3[{i}]"), l.density_kg_m3)?;
        }
        for joint in 0..2 {
            let [lo, hi] = self.limits.joint(joint);
            let field = |side| format!("joint_limits_deg[{joint}][{side}]");
            finite(field(0), lo)?;
            finite(field(1), hi)?;
            // Checked in degrees, with a hair of slack, so that 180° survives the conversion.
            let in_range = |v: f64| v.to_degrees() > -180.0 + 1e-9 && v.to_degrees() <= 180.0 + 1e-9;
            for (side, v) in [(0, lo), (1, hi)] {
                if !in_range(v) {
                    return Err(ParamError::OutOfRange {
                        field: field(side),
                        value: v.to_degrees(),
                        expected: "must lie in (-180°, 180°]",
                    }
                    .into());
                }
            }
            if lo >= hi {
                return Err(Error::LimitsNotOrdered {
                    joint,
                    lo_deg: lo.to_degrees(),
                    hi_deg: hi.to_degrees(),
                });
            }
        }
        Ok(())
    }
}

/// The two parameter sets of SPEC §1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The Simscape model: a1 = 0.50 m, a2 = 0.40 m, 10 × 10 cm bricks at 1000 kg/m³, axes at the
    /// link ends (no overhang).
    #[default]
    Sim,
    /// The lab arm: a1 = 0.45 m, a2 = 0.30 m; both links overhang their axes. The thesis gives no
    /// cross-section or mass; we model 40-series aluminium profiles with their fittings as
    /// 5 × 5 cm bricks of effective density 1500 kg/m³, overhanging 6 cm (link 1) and 5 cm (link 2).
    #[serde(alias = "real")]
    Lab,
}

impl Preset {
    /// The parameters of this preset.
    pub fn params(self) -> ArmParams {
        let brick = |length_m, width_m, overhang_m, height_m, density_kg_m3| Link {
            length_m,
            width_m,
            overhang_m,
            height_m,
            density_kg_m3,
        };
        let links = match self {
            Preset::Sim => [brick(0.50, 0.10, 0.0, 0.10, 1000.0), brick(0.40, 0.10, 0.0, 0.10, 1000.0)],
            Preset::Lab => [brick(0.45, 0.05, 0.06, 0.05, 1500.0), brick(0.30, 0.05, 0.05, 0.05, 1500.0)],
        };
        ArmParams { links, limits: JointLimits::thesis() }
    }
}

/// Constants of the equations of motion, precomputed once per arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DynConsts {
    /// I1 + m1·lc1² + I2 + m2·(a1² + lc2²)
    pub p1: f64,
    /// m2·a1·lc2
    pub p2: f64,
    /// I2 + m2·lc2²
    pub p3: f64,
}

/// A validated arm. Construct with [`Arm::new`] or a preset; every method is then infallible for
/// finite inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    params: ArmParams,
    mass: [LinkMass; 2],
    pub(crate) dyn_consts: DynConsts,
}

impl Arm {
    /// Validates the parameters: every number finite; lengths, widths, heights and densities
    /// positive; overhangs zero or positive; for each joint `-π < lo < hi ≤ π`.
    ///
    /// Fields in errors carry their scene-file names (`link_lengths_m[0]`, `joint_limits_deg[1]`).
    ///
    /// # Errors
    /// [`Error::Param`] or [`Error::LimitsNotOrdered`] naming the field.
    ///
    /// # Examples
    /// ```
    /// use twolink_kin::{Arm, Preset};
    /// let mut p = Preset::Sim.params();
    /// p.links[1].length_m = -0.4;
    /// let err = Arm::new(p).unwrap_err();
    /// assert_eq!(err.to_string(), "link_lengths_m[1] = -0.4 is out of range: must be positive");
    /// ```
    pub fn new(params: ArmParams) -> Result<Arm> {
        params.validate()?;
        let mass = [params.links[0].mass(), params.links[1].mass()];
        let a1 = params.links[0].length_m;
        let [m1, m2] = [mass[0].mass_kg, mass[1].mass_kg];
        let [lc1, lc2] = [mass[0].com_m, mass[1].com_m];
        let [i1, i2] = [mass[0].inertia_kg_m2, mass[1].inertia_kg_m2];
        let dyn_consts = DynConsts {
            p1: i1 + m1 * lc1 * lc1 + i2 + m2 * (a1 * a1 + lc2 * lc2),
            p2: m2 * a1 * lc2,
            p3: i2 + m2 * lc2 * lc2,
        };
        Ok(Arm { params, mass, dyn_consts })
    }

    /// The arm of a preset.
    pub fn preset(preset: Preset) -> Arm {
        match Arm::new(preset.params()) {
            Ok(arm) => arm,
            Err(e) => unreachable!("preset {preset:?} is invalid: {e}"),
        }
    }

    /// The Simscape model of the thesis (SPEC §1 `sim`).
    pub fn sim() -> Arm {
        Arm::preset(Preset::Sim)
    }

    /// The lab arm (SPEC §1 `real`).
    pub fn lab() -> Arm {
        Arm::preset(Preset::Lab)
    }

    /// The parameters this arm was built from.
    pub fn params(&self) -> &ArmParams {
        &self.params
    }

    /// Link 1 and link 2.
    pub fn links(&self) -> &[Link; 2] {
        &self.params.links
    }

    /// Mass properties of link 1 and link 2.
    pub fn masses(&self) -> &[LinkMass; 2] {
        &self.mass
    }

    /// The joint limits, radians.
    pub fn limits(&self) -> &JointLimits {
        &self.params.limits
    }

    /// Length of link 1 (axis to axis), metres.
    pub fn a1(&self) -> f64 {
        self.params.links[0].length_m
    }

    /// Length of link 2 (axis to tip), metres.
    pub fn a2(&self) -> f64 {
        self.params.links[1].length_m
    }

    /// Inner radius of the reachable annulus, `|a1 − a2|`, metres.
    pub fn reach_min_m(&self) -> f64 {
        (self.a1() - self.a2()).abs()
    }

    /// Outer radius of the reachable annulus, `a1 + a2`, metres.
    pub fn reach_max_m(&self) -> f64 {
        self.a1() + self.a2()
    }

    /// True when `q` is inside the joint limits (inclusive).
    pub fn within_limits(&self, q: JointPos) -> bool {
        self.params.limits.contains(q)
    }

    /// Checks that `q` is finite and inside the joint limits.
    ///
    /// # Errors
    /// [`Error::Param`] (field `q1`/`q2`) or [`Error::BeyondJointLimits`] for the first joint
    /// that fails.
    pub fn check_limits(&self, q: JointPos) -> Result<()> {
        for joint in 0..2 {
            let v = q[joint];
            finite(format!("q{}", joint + 1), v)?;
            let [lo, hi] = self.params.limits.joint(joint);
            if !(lo..=hi).contains(&v) {
                return Err(Error::BeyondJointLimits { joint, value: v, lo, hi });
            }
        }
        Ok(())
    }
}

/// The `[arm]` table of a scene file: a preset and optional overrides (SCENE.md). Unknown fields
/// are rejected.
///
/// ```
/// use twolink_kin::{ArmSpec, Preset};
/// let spec: ArmSpec = toml::from_str(r#"
///     preset = "lab"
///     link_widths_m = [0.10, 0.10]
/// "#).unwrap();
/// let arm = spec.build().unwrap();
/// assert_eq!(arm.a1(), 0.45);
/// assert_eq!(arm.links()[1].width_m, 0.10);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// The preset the overrides apply to.
    #[serde(default)]
    pub preset: Preset,
    /// Link lengths, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_lengths_m: Option<[f64; 2]>,
    /// Link body widths, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_widths_m: Option<[f64; 2]>,
    /// How far each link body extends behind its joint axis, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_overhangs_m: Option<[f64; 2]>,
    /// Brick heights along Z, metres (mass only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_heights_m: Option<[f64; 2]>,
    /// Brick densities, kg/m³.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_densities_kg_m3: Option<[f64; 2]>,
    /// `[[lo1, hi1], [lo2, hi2]]`, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_limits_deg: Option<[[f64; 2]; 2]>,
}

impl ArmSpec {
    /// The validated parameters: the preset's with the overrides applied, checked as
    /// [`Arm::new`] checks them (the verb every scene table turns into its parameters with).
    ///
    /// # Errors
    /// As [`Arm::new`].
    pub fn params(&self) -> Result<ArmParams> {
        let p = self.overridden();
        p.validate()?;
        Ok(p)
    }

    /// The preset's parameters with the overrides applied, not yet validated.
    fn overridden(&self) -> ArmParams {
        let mut p = self.preset.params();
        for i in 0..2 {
            let l = &mut p.links[i];
            if let Some(v) = self.link_lengths_m {
                l.length_m = v[i];
            }
            if let Some(v) = self.link_widths_m {
                l.width_m = v[i];
            }
            if let Some(v) = self.link_overhangs_m {
                l.overhang_m = v[i];
            }
            if let Some(v) = self.link_heights_m {
                l.height_m = v[i];
            }
            if let Some(v) = self.link_densities_kg_m3 {
                l.density_kg_m3 = v[i];
            }
        }
        if let Some([[lo1, hi1], [lo2, hi2]]) = self.joint_limits_deg {
            p.limits =
                JointLimits { lo: JointPos::from_degrees(lo1, lo2), hi: JointPos::from_degrees(hi1, hi2) };
        }
        p
    }

    /// Builds and validates the arm.
    ///
    /// # Errors
    /// As [`Arm::new`].
    pub fn build(&self) -> Result<Arm> {
        Arm::new(self.overridden())
    }

    /// The spec that writes out every field of `arm` explicitly (for `plan --example`).
    pub fn explicit(preset: Preset, arm: &Arm) -> ArmSpec {
        let [l1, l2] = *arm.links();
        let lim = arm.limits();
        ArmSpec {
            preset,
            link_lengths_m: Some([l1.length_m, l2.length_m]),
            link_widths_m: Some([l1.width_m, l2.width_m]),
            link_overhangs_m: Some([l1.overhang_m, l2.overhang_m]),
            link_heights_m: Some([l1.height_m, l2.height_m]),
            link_densities_kg_m3: Some([l1.density_kg_m3, l2.density_kg_m3]),
            joint_limits_deg: Some([
                [lim.lo.q1.to_degrees(), lim.hi.q1.to_degrees()],
                [lim.lo.q2.to_degrees(), lim.hi.q2.to_degrees()],
            ]),
        }
    }
}
