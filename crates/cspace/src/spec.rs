//! The scene-file forms (SCENE.md): `[[obstacles]]` entries ([`ObstacleSpec`], internally tagged by
//! `kind`) and the `[cspace]` table ([`CSpaceSpec`]). Plain data, not yet validated; unknown
//! fields are rejected. Validation happens in [`crate::Obstacles::from_specs`] and
//! [`CSpaceSpec::params`].
//!
//! ```
//! use twolink_cspace::{CSpaceSpec, CollisionMode, ObstacleSpec};
//!
//! let obstacles: Vec<ObstacleSpec> = toml::from_str::<toml::Table>(r#"
//!     [[obstacles]]
//!     kind = "circle"
//!     name = "bottle"
//!     center_m = [0.45, 0.10]
//!     radius_m = 0.04
//! "#).unwrap()["obstacles"].clone().try_into().unwrap();
//! assert!(matches!(&obstacles[0], ObstacleSpec::Circle { radius_m, .. } if *radius_m == 0.04));
//!
//! let spec: CSpaceSpec = toml::from_str("collision = \"tip\"").unwrap();
//! assert_eq!(spec.collision, CollisionMode::Tip);
//! assert_eq!(spec.resolution_deg, 1.0);
//! assert!(spec.certified);
//! ```

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// One `[[obstacles]]` entry of a scene file. Every kind takes an optional `name`, used in errors
/// and in collision explanations. Lengths in metres; the workspace frame is the arm's base frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A disk.
    Circle {
        /// Optional name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Centre `[x, y]`, metres.
        center_m: [f64; 2],
        /// Radius, metres (> 0).
        radius_m: f64,
    },
    /// A rectangle, rotated by `angle_deg` (counter-clockwise) about its centre.
    Rect {
        /// Optional name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Centre `[x, y]`, metres.
        center_m: [f64; 2],
        /// Full size `[along the rotated x axis, along the rotated y axis]`, metres (> 0).
        size_m: [f64; 2],
        /// Rotation about the centre, degrees (default 0).
        #[serde(default)]
        angle_deg: f64,
    },
    /// A simple polygon (convex or not, no self-intersections), counter-clockwise by convention;
    /// clockwise input is accepted and reversed.
    Polygon {
        /// Optional name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// The vertices `[x, y]`, metres, at least three, the first not repeated at the end.
        vertices_m: Vec<[f64; 2]>,
    },
    /// A cylinder taught by touching it with the tip at three points: three joint readings
    /// `[q1, q2]` in radians → FK → the circle through the three tip points (SPEC §4).
    TaughtCircle {
        /// Optional name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Exactly three joint readings, radians.
        joints_rad: Vec<[f64; 2]>,
    },
    /// An obstacle given directly in joint space: the box `min_rad ≤ q ≤ max_rad`.
    JointBox {
        /// Optional name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// `[q1, q2]` lower corner, radians.
        min_rad: [f64; 2],
        /// `[q1, q2]` upper corner, radians.
        max_rad: [f64; 2],
    },
    /// A workspace occupancy image as ROS `map_server` reads it: either `yaml` naming a map YAML
    /// file (`image`, `resolution`, `origin: [x, y, yaw]`, `negate`, `occupied_thresh`,
    /// `free_thresh`, `mode`), or the same given inline (`image`, `resolution_m`, `origin_m`,
    /// `yaw_rad`, ...). Relative paths are resolved against the scene's directory (and the
    /// image of a YAML file against the YAML file's directory, as map_server does).
    Image(ImageSpec),
}

/// The fields of an `kind = "image"` obstacle. See [`ObstacleSpec::Image`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSpec {
    /// Optional name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A ROS map_server YAML file; when given, the fields below except `unknown` must be absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaml: Option<PathBuf>,
    /// The image file: PGM (P2 or P5) or PNG (grey, grey+alpha, RGB, RGBA; 8 or 16 bit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<PathBuf>,
    /// Size of one pixel, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_m: Option<f64>,
    /// The world position of the lower-left corner of the lower-left pixel, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin_m: Option<[f64; 2]>,
    /// Counter-clockwise rotation of the image about `origin_m`, radians (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_rad: Option<f64>,
    /// Reverse the black = occupied convention (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub negate: Option<bool>,
    /// Occupancy above this is an obstacle (default 0.65).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupied_thresh: Option<f64>,
    /// Occupancy below this is free (default 0.196).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_thresh: Option<f64>,
    /// How pixel values are read (default trinary).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<MapMode>,
    /// What an unknown pixel (between the thresholds, or transparent) is: obstacle (default) or
    /// free.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unknown: Option<Unknown>,
}

/// How the pixel values of an occupancy image are read (map_server's `mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapMode {
    /// `p = (255 − x)/255` (or `x/255` negated); `p > occupied_thresh` occupied,
    /// `p < free_thresh` free, otherwise unknown.
    #[default]
    Trinary,
    /// As trinary, and any pixel with alpha < 255 is unknown.
    Scale,
    /// The pixel value is the occupancy in percent (0–100; anything above 100, e.g. 255, is
    /// unknown); compared with the thresholds as `x/100`.
    Raw,
}

/// What an unknown pixel of an occupancy image counts as.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Unknown {
    /// An obstacle: safe for planning.
    #[default]
    Obstacle,
    /// Free space.
    Free,
}

impl ObstacleSpec {
    /// The scene-file `kind`.
    pub fn kind(&self) -> &'static str {
        match self {
            ObstacleSpec::Circle { .. } => "circle",
            ObstacleSpec::Rect { .. } => "rect",
            ObstacleSpec::Polygon { .. } => "polygon",
            ObstacleSpec::TaughtCircle { .. } => "taught-circle",
            ObstacleSpec::JointBox { .. } => "joint-box",
            ObstacleSpec::Image(_) => "image",
        }
    }

    /// The optional name.
    pub fn name(&self) -> Option<&str> {
        match self {
            ObstacleSpec::Circle { name, .. }
            | ObstacleSpec::Rect { name, .. }
            | ObstacleSpec::Polygon { name, .. }
            | ObstacleSpec::TaughtCircle { name, .. }
            | ObstacleSpec::JointBox { name, .. }
            | ObstacleSpec::Image(ImageSpec { name, .. }) => name.as_deref(),
        }
    }
}

/// Which collision body the C-space builder tests (scene `[cspace] collision`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CollisionMode {
    /// Both link bodies (the bricks of the Simscape model), exactly.
    #[default]
    FullLink,
    /// Only the tip point, exactly at each cell.
    Tip,
    /// The thesis' transform: every obstacle cell of the 0.5 cm workspace grid mapped into
    /// C-space by IK (both branches). Leaves holes; for comparison only.
    TipIk,
}

impl CollisionMode {
    /// The scene-file spelling (its serde name, [`twolink_kin::name::serde_name`]).
    pub fn as_str(self) -> &'static str {
        twolink_kin::name::serde_name(&self)
    }
}

/// The shape that stands for each link body in `full-link` collision (scene `[cspace] link_body`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyShape {
    /// The brick of the Simscape model: `x ∈ [−overhang, length]`, `|y| ≤ width/2` in the link
    /// frame.
    #[default]
    Brick,
    /// The segment from `−overhang` to `length` along the link, grown by `width/2`: the brick
    /// with rounded caps (it contains the brick, so it is the more cautious of the two).
    Capsule,
}

impl BodyShape {
    /// The scene-file spelling (its serde name, [`twolink_kin::name::serde_name`]).
    pub fn as_str(self) -> &'static str {
        twolink_kin::name::serde_name(&self)
    }
}

/// The `[cspace]` table of a scene file. Unknown fields are rejected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CSpaceSpec {
    /// Grid step of both joints, degrees (default 1).
    #[serde(default = "default_resolution_deg")]
    pub resolution_deg: f64,
    /// The collision body (default full-link).
    #[serde(default)]
    pub collision: CollisionMode,
    /// Safety margin that grows every workspace obstacle, metres (default 0).
    #[serde(default)]
    pub margin_m: f64,
    /// Certified cells: free only if free everywhere inside the cell (default true).
    #[serde(default = "default_certified")]
    pub certified: bool,
    /// The link body of `full-link` collision: `"brick"` (default) or `"capsule"`.
    #[serde(default)]
    pub link_body: BodyShape,
}

fn default_resolution_deg() -> f64 {
    1.0
}

fn default_certified() -> bool {
    true
}

impl Default for CSpaceSpec {
    fn default() -> Self {
        Self {
            resolution_deg: default_resolution_deg(),
            collision: CollisionMode::default(),
            margin_m: 0.0,
            certified: default_certified(),
            link_body: BodyShape::default(),
        }
    }
}

/// Parameters of [`crate::CSpace::build`], radians and metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CSpaceParams {
    /// Grid step of both joints, radians (default 1° = 0.01745 rad).
    pub resolution_rad: f64,
    /// The collision body (default full-link).
    pub collision: CollisionMode,
    /// Safety margin that grows every workspace obstacle, metres (default 0).
    pub margin_m: f64,
    /// Certified cells (default true): a cell is free only if the arm is collision-free (with the
    /// margin) for every configuration of the closed cell. `false`: tested at the centre only.
    pub certified: bool,
    /// Cell size of the workspace grid the `tip-ik` transform starts from, metres (default
    /// 0.005, the thesis' 0.5 cm).
    pub workspace_cell_m: f64,
    /// The link body of `full-link` collision (default brick).
    pub link_body: BodyShape,
}

impl Default for CSpaceParams {
    /// [`CSpaceSpec::default`]'s values (the one home of the `[cspace]` defaults), and the
    /// thesis' 0.5 cm workspace cell.
    fn default() -> Self {
        let s = CSpaceSpec::default();
        Self {
            resolution_rad: s.resolution_deg.to_radians(),
            collision: s.collision,
            margin_m: s.margin_m,
            certified: s.certified,
            workspace_cell_m: crate::workspace::THESIS_CELL_M,
            link_body: s.link_body,
        }
    }
}

impl CSpaceSpec {
    /// The build parameters (degrees → radians). Checked fully by [`crate::CSpace::build`].
    ///
    /// # Errors
    /// [`Error::Param`] for a non-finite or non-positive resolution or a non-finite or negative
    /// margin.
    pub fn params(&self) -> Result<CSpaceParams> {
        let p = CSpaceParams {
            resolution_rad: self.resolution_deg.to_radians(),
            collision: self.collision,
            margin_m: self.margin_m,
            certified: self.certified,
            link_body: self.link_body,
            ..CSpaceParams::default()
        };
        if !self.resolution_deg.is_finite() || self.resolution_deg <= 0.0 {
            return Err(Error::Param {
                field: "resolution_deg",
                value: Some(self.resolution_deg),
                problem: "must be a positive finite number".into(),
            });
        }
        p.validate()?;
        Ok(p)
    }
}

/// The largest number of C-space cells [`crate::CSpace::build`] accepts (10⁸, 12.5 MB of bits).
pub const MAX_CELLS: usize = 100_000_000;

impl CSpaceParams {
    /// Checks the numbers: resolution positive and finite, margin zero or positive and finite,
    /// workspace cell positive and finite.
    ///
    /// # Errors
    /// [`Error::Param`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value, problem: &str| {
            Err(Error::Param { field, value: Some(value), problem: problem.into() })
        };
        if !self.resolution_rad.is_finite() || self.resolution_rad <= 0.0 {
            return bad(
                "resolution_deg",
                self.resolution_rad.to_degrees(),
                "must be a positive finite number",
            );
        }
        if !self.margin_m.is_finite() || self.margin_m < 0.0 {
            return bad("margin_m", self.margin_m, "must be a finite number, zero or positive");
        }
        if !self.workspace_cell_m.is_finite() || self.workspace_cell_m <= 0.0 {
            return bad("workspace_cell_m", self.workspace_cell_m, "must be a positive finite number");
        }
        if self.certified && self.collision == CollisionMode::TipIk {
            return Err(Error::Param {
                field: "certified",
                value: None,
                problem: "= true cannot be used with collision = \"tip-ik\": the thesis' IK transform maps \
                          sample points and leaves holes, so its cells cannot be certified; set \
                          certified = false"
                    .into(),
            });
        }
        Ok(())
    }
}
