//! The scene file (SCENE.md, `docs/scene.md`): the arm, the C-space settings, the obstacles, the
//! roadmap and search, the trajectory, the controller, the plant and the queries, composed from
//! the crates' own serde tables. [`SceneSpec`] is the file as written (unknown fields rejected);
//! [`Scene`] is the validated scene the pipeline runs, built by [`Scene::from_toml`] or
//! [`Scene::from_str`]. Every error names the file, the line and the field.
//!
//! ```
//! use twolink::Scene;
//! let scene = Scene::from_str("[arm]\npreset = \"sim\"\n[[queries]]\nstart_rad = [0.0, 0.0]\ngoal_rad = [1.0, 0.5]\n",
//!                             "inline.toml".as_ref(), ".".as_ref()).unwrap();
//! assert_eq!(scene.arm.a1(), 0.5);
//! assert_eq!(scene.queries.len(), 1);
//!
//! let err = Scene::from_str("[arm]\nlink_lengths_m = [0.5, -0.4]\n", "bad.toml".as_ref(), ".".as_ref()).unwrap_err();
//! assert_eq!(err.to_string(), "bad.toml:2:24: arm.link_lengths_m[1] = -0.4 is out of range: must be positive");
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use twolink_cspace::{CSpaceParams, CSpaceSpec, ObstacleSpec, Obstacles};
use twolink_ctrl::{ControlSpec, PidParams, TrajectorySpec};
use twolink_kin::param::FieldOf;
use twolink_kin::{Arm, ArmSpec};
use twolink_sim::{PlantParams, PlantPreset, PlantSpec};

use crate::query::{Query, QuerySpec};
use crate::source::SourceMap;
use crate::{Error, Result};
use twolink_prm::{Method, RoadmapSpec, SearchParams, SearchSpec};

/// The built-in default scene (`plan` with no scene file; `plan --example` prints it).
pub const DEFAULT_SCENE_TOML: &str = include_str!("../scenes/lab_bottle.toml");

/// The name errors in the built-in scene are reported under.
pub const DEFAULT_SCENE_NAME: &str = "<built-in default scene>";

/// The coarsest grid step accepted, degrees: coarser grids cannot represent a link's sweep.
pub const MAX_RESOLUTION_DEG: f64 = 10.0;

/// A scene file as written. Every table is optional; unknown fields are rejected.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// `[arm]`: kin's preset and overrides.
    #[serde(default)]
    pub arm: ArmSpec,
    /// `[cspace]`: grid step, collision body, margin, certified cells.
    #[serde(default)]
    pub cspace: CSpaceSpec,
    /// `[[obstacles]]`, in order (errors and contacts name them by index).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// `[roadmap]`.
    #[serde(default)]
    pub roadmap: RoadmapSpec,
    /// `[search]`.
    #[serde(default)]
    pub search: SearchSpec,
    /// `[trajectory]`: ctrl's profile, timing, duration and rate.
    #[serde(default)]
    pub trajectory: TrajectorySpec,
    /// `[control]`: ctrl's gains and controller options.
    #[serde(default)]
    pub control: ControlSpec,
    /// `[plant]`: sim's plant preset and imperfections.
    #[serde(default)]
    pub plant: PlantSpec,
    /// `[[queries]]`, in order.
    #[serde(default)]
    pub queries: Vec<QuerySpec>,
}

/// Changes to a scene from the command line (or the Python `plan`), applied before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `[roadmap] seed`.
    pub seed: Option<u64>,
    /// `[plant] preset`.
    pub plant: Option<PlantPreset>,
    /// `[search] method`.
    pub method: Option<Method>,
}

/// A validated scene: every value checked, ready to run.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file as written (with overrides applied).
    pub spec: SceneSpec,
    /// The file, or [`DEFAULT_SCENE_NAME`].
    pub path: PathBuf,
    /// Where relative paths in the scene (images) are resolved.
    pub base_dir: PathBuf,
    /// The arm.
    pub arm: Arm,
    /// The validated obstacles.
    pub obstacles: Obstacles,
    /// The C-space build parameters.
    pub cspace: CSpaceParams,
    /// The controller of each joint.
    pub control: [PidParams; 2],
    /// Plant command per unit of controller output (1 when the plant has a drive).
    pub output_gain: [f64; 2],
    /// The plant.
    pub plant: PlantParams,
    /// The search parameters of every query.
    pub search: SearchParams,
    /// The queries, in file order.
    pub queries: Vec<Query>,
    /// Wall time of reading, parsing and validating the scene, milliseconds.
    pub load_ms: f64,
    source: SourceMap,
}

impl Scene {
    /// Reads and validates a scene file; relative paths inside it are resolved against its
    /// folder.
    ///
    /// # Errors
    /// [`Error::Read`] if the file cannot be read, [`Error::Scene`] (file, line, field) for
    /// anything invalid in it.
    pub fn from_toml(path: impl AsRef<Path>) -> Result<Scene> {
        let path = path.as_ref();
        let t = std::time::Instant::now();
        let text =
            std::fs::read_to_string(path).map_err(|error| Error::Read { path: path.to_path_buf(), error })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut scene = Scene::from_str(&text, path, &base)?;
        scene.load_ms = t.elapsed().as_secs_f64() * 1e3;
        Ok(scene)
    }

    /// Parses and validates scene text; `path` names it in errors, `base_dir` resolves relative
    /// paths.
    ///
    /// # Errors
    /// [`Error::Scene`] for anything invalid.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str, path: &Path, base_dir: &Path) -> Result<Scene> {
        let t = std::time::Instant::now();
        let source = SourceMap::parse(path, text)?;
        let spec: SceneSpec = toml::from_str(text).map_err(|e| source.toml_error(&e))?;
        let mut scene = Scene::validate(spec, source, path, base_dir)?;
        scene.load_ms = t.elapsed().as_secs_f64() * 1e3;
        Ok(scene)
    }

    /// The built-in default scene: the thesis' lab scenario around a taught bottle.
    ///
    /// # Panics
    /// Never for the committed scene (a test checks it).
    pub fn default_scene() -> Scene {
        match Scene::from_str(DEFAULT_SCENE_TOML, DEFAULT_SCENE_NAME.as_ref(), ".".as_ref()) {
            Ok(s) => s,
            Err(e) => panic!("the built-in default scene is invalid: {e}"),
        }
    }

    /// The same scene with `overrides` applied, validated again.
    ///
    /// # Errors
    /// [`Error::Scene`] if the result is invalid (e.g. `[plant.drive]` overrides with
    /// `--plant ideal`).
    pub fn with_overrides(&self, overrides: &Overrides) -> Result<Scene> {
        let mut spec = self.spec.clone();
        if let Some(seed) = overrides.seed {
            spec.roadmap.seed = seed;
        }
        if let Some(p) = overrides.plant {
            spec.plant.preset = p;
        }
        if let Some(m) = overrides.method {
            spec.search.method = m;
        }
        let t = std::time::Instant::now();
        let mut scene = Scene::validate(spec, self.source.clone(), &self.path, &self.base_dir)?;
        scene.load_ms = self.load_ms + t.elapsed().as_secs_f64() * 1e3;
        Ok(scene)
    }

    fn validate(mut spec: SceneSpec, source: SourceMap, path: &Path, base_dir: &Path) -> Result<Scene> {
        let arm = spec.arm.build().map_err(|e| {
            let field = e.field().map_or_else(|| "arm".into(), |f| format!("arm.{f}"));
            source.error_at(&field, format!("arm.{e}"))
        })?;
        let cs = &spec.cspace;
        let cspace = cs.params().map_err(|e| cspace_error(&source, &e))?;
        if cs.resolution_deg > MAX_RESOLUTION_DEG {
            return Err(source.error_at(
                "cspace.resolution_deg",
                format!(
                    "cspace.resolution_deg = {} is too coarse: at most {MAX_RESOLUTION_DEG}° (1° is the thesis' grid)",
                    cs.resolution_deg
                ),
            ));
        }
        let obstacles =
            Obstacles::from_specs(&arm, &spec.obstacles, base_dir).map_err(|e| cspace_error(&source, &e))?;
        spec.roadmap.params().map_err(|e| prm_error(&source, &e))?;
        let search = spec.search.params().map_err(|e| prm_error(&source, &e))?;
        let control = spec.control.params().map_err(|e| ctrl_error(&source, &e))?;
        let torque_per_unit = spec.control.output_to_torque_nm().map_err(|e| ctrl_error(&source, &e))?;
        let plant = spec.plant.params().map_err(|e| sim_error(&source, &e))?;
        fill_smooth_limits(&mut spec.trajectory, &arm, &plant);
        spec.trajectory.validate().map_err(|e| ctrl_error(&source, &e))?;
        if spec.control.sample_time_s != plant.step_s {
            return Err(source.error_at(
                "control.sample_time_s",
                format!(
                    "control.sample_time_s = {} must equal the plant's step plant.step_s = {}: the \
                     controller runs once per plant step",
                    spec.control.sample_time_s, plant.step_s
                ),
            ));
        }
        // the plant says what a unit of controller output commands (an error if the field cannot apply)
        let output_gain = plant
            .command_per_output(spec.control.output_to_torque_nm.map(|_| torque_per_unit))
            .map_err(|e| sim_error(&source, &e))?;
        let mut queries = Vec::with_capacity(spec.queries.len());
        for (k, q) in spec.queries.iter().enumerate() {
            let query = q.validate(&arm).map_err(|(field, message)| {
                let message = if message.starts_with(&field) {
                    format!("queries[{k}].{message}")
                } else {
                    format!("queries[{k}]: {message}")
                };
                source.error_at(&format!("queries[{k}].{field}"), message)
            })?;
            queries.push(query);
        }
        Ok(Scene {
            spec,
            path: path.to_path_buf(),
            base_dir: base_dir.to_path_buf(),
            arm,
            obstacles,
            cspace,
            control,
            output_gain,
            plant,
            search,
            queries,
            load_ms: 0.0,
            source,
        })
    }

    /// The scene as TOML (every table written out, defaults included).
    ///
    /// # Panics
    /// Never: every table serialises.
    pub fn to_toml(&self) -> String {
        match toml::to_string_pretty(&self.spec) {
            Ok(s) => s,
            Err(e) => panic!("scene does not serialise: {e}"),
        }
    }
}

/// A crate's error located in the scene at the field it names (each crate's `Error::field`), or
/// at `table` when it names none.
fn located(source: &SourceMap, field: Option<&str>, table: &str, e: &dyn std::fmt::Display) -> Error {
    source.error_at(field.unwrap_or(table), e.to_string())
}

/// Locates a cspace error (obstacles, `[cspace]`).
pub(crate) fn cspace_error(source: &SourceMap, e: &twolink_cspace::Error) -> Error {
    located(source, e.field().as_deref(), "obstacles", e)
}

fn prm_error(source: &SourceMap, e: &twolink_prm::Error) -> Error {
    located(source, e.field().as_deref(), "roadmap", e)
}

fn ctrl_error(source: &SourceMap, e: &twolink_ctrl::Error) -> Error {
    located(source, e.field(), "trajectory", e)
}

fn sim_error(source: &SourceMap, e: &twolink_sim::Error) -> Error {
    located(source, e.field(), "plant", e)
}

/// Locates a cspace error of the pipeline (a grid too large for the resolution) in the scene.
pub(crate) fn cspace_error_for(scene: &Scene, e: &twolink_cspace::Error) -> Error {
    cspace_error(&scene.source, e)
}

/// `timing = "smooth"` without some of its limits gets them from what the plant's drive can
/// deliver ([`twolink_sim::PlantModel::deliverable_limits`]); limits given are kept.
fn fill_smooth_limits(t: &mut twolink_ctrl::TrajectorySpec, arm: &twolink_kin::Arm, plant: &PlantParams) {
    if t.timing != twolink_ctrl::Timing::Smooth {
        return;
    }
    let d = twolink_sim::PlantModel::of(arm, plant).deliverable_limits();
    t.max_velocity_rad_s.get_or_insert(d.max_velocity_rad_s);
    t.max_acceleration_rad_s2.get_or_insert(d.max_acceleration_rad_s2);
    t.max_jerk_rad_s3.get_or_insert(d.max_jerk_rad_s3);
}
