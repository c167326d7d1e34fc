//! `twolink.Scene`: a validated scene (the root crate's `Scene`): read from a TOML file or text,
//! the built-in default, or built in code from an arm, obstacles and the `[cspace]` settings.
//! `scene.cspace()` builds its C-space.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use twolink::{Goal, Scene as RootScene, SceneSpec};
use twolink_cspace::{CSpace as CsCSpace, CSpaceSpec, Geometry};
use twolink_kin::{Arm as KinArm, ArmSpec, Preset};

use crate::arm::Arm;
use crate::convert::{self, array_joints, array_pair, real, to_py};
use crate::cspace::CSpace;
use crate::entry::{enter, guard};
use crate::errors::Error;
use crate::obstacle::Obstacle;
use twolink_kin::name::serde_name;

/// The name a scene built in code goes by.
const IN_CODE: &str = "<Scene built in code>";

/// A validated scene.
#[pyclass(frozen, module = "twolink")]
#[derive(Clone, Debug)]
pub struct Scene {
    pub(crate) inner: Arc<RootScene>,
}

impl Scene {
    fn wrap(s: RootScene) -> Scene {
        Scene { inner: Arc::new(s) }
    }
}

/// The `[arm]` table that gives exactly this arm: its preset when it is one, else every field.
fn arm_spec(arm: &KinArm) -> ArmSpec {
    match [Preset::Sim, Preset::Lab].into_iter().find(|p| KinArm::preset(*p) == *arm) {
        Some(preset) => ArmSpec { preset, ..ArmSpec::default() },
        None => ArmSpec::explicit(Preset::Sim, arm),
    }
}

#[pymethods]
impl Scene {
    /// A scene built in code: the arm (default the `sim` preset), obstacles, and the `[cspace]`
    /// settings; every other table at its default. Invalid values raise `SceneError` naming the
    /// field (`obstacles[1].radius_m`).
    #[new]
    #[pyo3(signature = (*, arm = None, obstacles = None, resolution_deg = None, collision = None,
                        margin_m = None, certified = None, link_body = None, name = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm: Option<PyRef<'_, Arm>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        resolution_deg: Option<&Bound<'_, PyAny>>,
        collision: Option<&str>,
        margin_m: Option<&Bound<'_, PyAny>>,
        certified: Option<bool>,
        link_body: Option<&str>,
        name: Option<String>,
    ) -> PyResult<Scene> {
        let mut specs = Vec::new();
        if let Some(obs) = obstacles.filter(|o| !o.is_none()) {
            let what = "a sequence of twolink.Obstacle";
            let iter = obs.try_iter().map_err(|_| convert::type_error("obstacles", what, obs))?;
            for item in iter {
                let item = item?;
                let o = item
                    .cast::<Obstacle>()
                    .map_err(|_| convert::type_error("obstacles[i]", "a twolink.Obstacle", &item))?;
                specs.push(o.get().spec.clone());
            }
        }
        // what is not given takes the `[cspace]` table's default
        let d = CSpaceSpec::default();
        let cspace = CSpaceSpec {
            resolution_deg: resolution_deg
                .map(|r| real(r, "resolution_deg"))
                .transpose()?
                .unwrap_or(d.resolution_deg),
            collision: convert::choice_or(collision, "collision", d.collision)?,
            margin_m: margin_m.map(|m| real(m, "margin_m")).transpose()?.unwrap_or(d.margin_m),
            certified: certified.unwrap_or(d.certified),
            link_body: convert::choice_or(link_body, "link_body", d.link_body)?,
        };
        let arm = arm.map_or_else(KinArm::sim, |a| a.inner);
        let spec = SceneSpec { name, arm: arm_spec(&arm), cspace, obstacles: specs, ..SceneSpec::default() };
        guard(|| {
            // the root crate validates a scene as text (so every error can point into it): write
            // the tables out and read them back
            let text = toml::to_string(&spec).map_err(|e| Error::Parameter(format!("scene: {e}")))?;
            RootScene::from_str(&text, Path::new(IN_CODE), Path::new(".")).map(Scene::wrap).map_err(|e| {
                match e {
                    twolink::Error::Scene { field, message, .. } => Error::SceneInCode { field, message },
                    e => e.into(),
                }
            })
        })
    }

    /// Reads and validates a scene file. A missing file raises `FileNotFoundError`; an invalid
    /// scene `SceneError` naming the file, line and field.
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Scene> {
        let p = convert::path(path, "path")?;
        enter(py, move || Ok(Scene::wrap(RootScene::from_toml(&p)?)))
    }

    /// Parses and validates scene text; `path` names it in errors, `base_dir` resolves relative
    /// paths inside it (images).
    #[staticmethod]
    #[pyo3(signature = (text, *, path = None, base_dir = None))]
    fn from_str(
        py: Python<'_>,
        text: String,
        path: Option<&Bound<'_, PyAny>>,
        base_dir: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Scene> {
        let name =
            path.map(|p| convert::path(p, "path")).transpose()?.unwrap_or_else(|| PathBuf::from("<string>"));
        let base =
            base_dir.map(|p| convert::path(p, "base_dir")).transpose()?.unwrap_or_else(|| PathBuf::from("."));
        enter(py, move || Ok(Scene::wrap(RootScene::from_str(&text, &name, &base)?)))
    }

    /// The built-in default scene (the thesis' lab scenario around a taught bottle).
    #[staticmethod]
    fn default() -> PyResult<Scene> {
        guard(|| Ok(Scene::wrap(RootScene::default_scene())))
    }

    /// The arm.
    #[getter]
    fn arm(&self) -> Arm {
        Arm { inner: self.inner.arm }
    }

    /// The obstacles, in scene order.
    #[getter]
    fn obstacles(&self) -> Vec<Obstacle> {
        self.inner.spec.obstacles.iter().map(|s| Obstacle { spec: s.clone() }).collect()
    }

    /// The scene's `name`, if any.
    #[getter]
    fn name(&self) -> Option<&str> {
        self.inner.spec.name.as_deref()
    }

    /// The file it was read from (or `"<built-in default scene>"`, `"<string>"`, ...).
    #[getter]
    fn path(&self) -> String {
        self.inner.path.display().to_string()
    }

    /// The C-space grid step, degrees.
    #[getter]
    fn resolution_deg(&self) -> f64 {
        self.inner.spec.cspace.resolution_deg
    }

    /// `"full-link"`, `"tip"` or `"tip-ik"`.
    #[getter]
    fn collision(&self) -> &'static str {
        self.inner.cspace.collision.as_str()
    }

    /// The obstacle margin, metres.
    #[getter]
    fn margin_m(&self) -> f64 {
        self.inner.cspace.margin_m
    }

    /// Whether free cells are certified.
    #[getter]
    fn certified(&self) -> bool {
        self.inner.cspace.certified
    }

    /// The queries, in file order: dicts with `name`, `start_rad` and one of `goal_rad`,
    /// `goal_xy_m` (with `elbow`) or `waypoints_rad` (the others `None`).
    #[getter]
    fn queries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for q in &self.inner.queries {
            let d = PyDict::new(py);
            d.set_item("name", q.name.as_deref())?;
            d.set_item("start_rad", array_pair(py, q.start.to_array()))?;
            let none = || py.None();
            let (goal, xy, elbow, waypoints) = match &q.goal {
                Goal::Joint(g) => (array_pair(py, g.to_array()).into_any(), none(), None, none()),
                Goal::Xy { point, elbow } => (
                    none().into_bound(py),
                    array_pair(py, [point.x, point.y]).into_any().unbind(),
                    *elbow,
                    none(),
                ),
                Goal::Waypoints(w) => {
                    (none().into_bound(py), none(), None, array_joints(py, w).into_any().unbind())
                }
            };
            d.set_item("goal_rad", goal)?;
            d.set_item("goal_xy_m", xy)?;
            d.set_item("elbow", elbow.map(|e| serde_name(&e)))?;
            d.set_item("waypoints_rad", waypoints)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The scene as TOML, every table written out.
    fn to_toml(&self) -> PyResult<String> {
        guard(|| Ok(self.inner.to_toml()))
    }

    /// The scene's tables as a dict (`arm`, `cspace`, `obstacles`, `roadmap`, `search`,
    /// `trajectory`, `control`, `plant`, `queries`), as the file would say them.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.spec)
    }

    /// The validated collision geometry, for an external checker (benches/peers' native OMPL
    /// harness): `margin_m`, `collision`, `link_body`, `limits_rad` (`[[lo1, hi1], [lo2, hi2]]`),
    /// `a1_m`, `links` (per link `x_min_m`, `x_max_m`, `half_width_m`: the body in its own
    /// frame) and `obstacles` in scene order, each with `kind`, `name` and one of `circle`
    /// (`center_m`, `radius_m`), `pieces` (convex polygons, counter-clockwise `[[x, y], ...]`:
    /// a rectangle, the convex pieces of a polygon, an image's rectangles) or `joint_box`
    /// (`min_rad`, `max_rad`, closed). Taught circles come as the circle they define.
    fn collision_geometry<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &*self.inner;
        let d = PyDict::new(py);
        d.set_item("margin_m", s.cspace.margin_m)?;
        d.set_item("collision", s.cspace.collision.as_str())?;
        d.set_item("link_body", s.cspace.link_body.as_str())?;
        let lim = s.arm.limits();
        d.set_item("limits_rad", [[lim.lo.q1, lim.hi.q1], [lim.lo.q2, lim.hi.q2]])?;
        d.set_item("a1_m", s.arm.a1())?;
        let links = PyList::empty(py);
        for l in s.arm.links() {
            let b = l.body();
            let ld = PyDict::new(py);
            ld.set_item("x_min_m", b.x_min_m)?;
            ld.set_item("x_max_m", b.x_max_m)?;
            ld.set_item("half_width_m", b.half_width_m)?;
            links.append(ld)?;
        }
        d.set_item("links", links)?;
        let obs = PyList::empty(py);
        for o in s.obstacles.iter() {
            let od = PyDict::new(py);
            od.set_item("kind", o.kind())?;
            od.set_item("name", o.name())?;
            match o.geometry() {
                Geometry::Circle { center, radius_m } => {
                    let c = PyDict::new(py);
                    c.set_item("center_m", [center.x, center.y])?;
                    c.set_item("radius_m", *radius_m)?;
                    od.set_item("circle", c)?;
                }
                Geometry::Region { pieces } => {
                    let ps: Vec<Vec<[f64; 2]>> =
                        pieces.iter().map(|p| p.vertices().iter().map(|v| [v.x, v.y]).collect()).collect();
                    od.set_item("pieces", ps)?;
                }
                Geometry::JointBox { min, max } => {
                    let b = PyDict::new(py);
                    b.set_item("min_rad", [min.q1, min.q2])?;
                    b.set_item("max_rad", [max.q1, max.q2])?;
                    od.set_item("joint_box", b)?;
                }
            }
            obs.append(od)?;
        }
        d.set_item("obstacles", obs)?;
        Ok(d)
    }

    /// Builds the C-space with the scene's `[cspace]` settings (the GIL is released meanwhile).
    fn cspace(&self, py: Python<'_>) -> PyResult<CSpace> {
        let scene = Arc::clone(&self.inner);
        enter(py, move || {
            let cs = CsCSpace::build(&scene.arm, &scene.obstacles, &scene.cspace)?;
            Ok(CSpace { inner: Arc::new(cs) })
        })
    }

    fn __repr__(&self) -> String {
        let name = self.inner.spec.name.as_ref().map_or_else(|| "None".to_string(), |n| format!("{n:?}"));
        format!(
            "Scene(path={:?}, name={name}, obstacles={}, queries={})",
            self.path(),
            self.inner.obstacles.len(),
            self.inner.queries.len()
        )
    }
}
