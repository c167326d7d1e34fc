//! `twolink.Roadmap`, `twolink.Path`, `plan_grid`, `plan_query` and `check_path`: `twolink-prm`'s seeded
//! roadmap, its queries (A* or the thesis' random walk, shortcutting), the 8-connected grid
//! planner and the check of a hand-given path. Every returned path has passed prm's checks:
//! each waypoint free, each segment accepted by the C-space's supercover check.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use twolink_cspace::{CSpace as CsCSpace, ExactSpace};
use twolink_kin::{JointMetric, JointPos};
use twolink_prm::{
    DirectParams, Method, PathPlan, Roadmap as PrmRoadmap, RoadmapParams, RoadmapSpec, SearchParams,
    plan_direct, plan_grid as prm_plan_grid,
};

use crate::convert::{self, array_joints, joint, pair, pair_list, positive_count};
use crate::cspace::CSpace;
use crate::entry::{enter, guard};
use crate::errors::Error;
use crate::scene::Scene;
use twolink_kin::name::serde_name;

/// A probabilistic roadmap on a C-space (built once, queried many times). It keeps the C-space
/// it was built on (or loaded for), and every query runs on that one.
#[pyclass(frozen, module = "twolink")]
#[derive(Debug)]
pub struct Roadmap {
    inner: Arc<PrmRoadmap>,
    cspace: Py<CSpace>,
    seed: u64,
}

/// A collision-free path: waypoints joined by straight joint-space segments, start first, goal
/// last.
#[pyclass(frozen, module = "twolink")]
#[derive(Clone, Debug)]
pub struct Path {
    inner: PathPlan,
}

/// The seed when none is given: a scene's `[roadmap] seed` default (prm's `RoadmapSpec`), for a
/// build, the queries of a loaded roadmap and `plan_query`.
fn default_seed() -> u64 {
    RoadmapSpec::default().seed
}

/// The joint metric of `joint_weights`: kin's check (`JointMetric::new`), its error raised as a
/// `ParameterError` naming `joint_weights[i]`.
fn metric(weights: Option<&Bound<'_, PyAny>>) -> PyResult<JointMetric> {
    match weights.filter(|w| !w.is_none()) {
        None => Ok(JointMetric::default()),
        Some(w) => {
            let w = pair(w, "joint_weights")?;
            guard(|| Ok(JointMetric::new(w)?))
        }
    }
}

/// Search parameters from the keyword arguments of `query` (the `[search]` table's fields; one
/// not given takes `SearchParams::default`'s value).
#[allow(clippy::too_many_arguments)]
fn search_params(
    method: Option<&str>,
    cost: Option<&str>,
    shortcut: Option<bool>,
    fallback: Option<&str>,
    walks: Option<&Bound<'_, PyAny>>,
    walk_steps: Option<&Bound<'_, PyAny>>,
    walk_edges: Option<&Bound<'_, PyAny>>,
) -> PyResult<SearchParams> {
    let d = SearchParams::default();
    let n = |o: Option<&Bound<'_, PyAny>>, name: &str, default: usize| {
        o.map(|o| positive_count(o, name)).transpose().map(|v| v.unwrap_or(default))
    };
    let p = SearchParams {
        method: convert::choice_or(method, "method", d.method)?,
        cost: convert::choice_or(cost, "cost", d.cost)?,
        shortcut: shortcut.unwrap_or(d.shortcut),
        fallback: convert::choice_or(fallback, "fallback", d.fallback)?,
        walks: n(walks, "walks", d.walks)?,
        walk_steps: n(walk_steps, "walk_steps", d.walk_steps)?,
        walk_edges: n(walk_edges, "walk_edges", d.walk_edges)?,
    };
    guard(|| Ok(p.validate()?))?;
    Ok(p)
}

#[pymethods]
impl Roadmap {
    /// Builds a roadmap on `cs` (the thesis' `Init`, seeded: the same seed gives the same
    /// roadmap). The GIL is released meanwhile.
    #[staticmethod]
    #[pyo3(signature = (cs, *, nodes = None, neighbors = None, seed = None, connection = None,
                        joint_weights = None, max_draws = None))]
    #[allow(clippy::too_many_arguments)]
    fn build(
        py: Python<'_>,
        cs: PyRef<'_, CSpace>,
        nodes: Option<&Bound<'_, PyAny>>,
        neighbors: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        connection: Option<&str>,
        joint_weights: Option<&Bound<'_, PyAny>>,
        max_draws: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Roadmap> {
        let d = RoadmapParams::default();
        let params = RoadmapParams {
            nodes: nodes.map(|o| positive_count(o, "nodes")).transpose()?.unwrap_or(d.nodes),
            neighbors: neighbors.map(|o| positive_count(o, "neighbors")).transpose()?.unwrap_or(d.neighbors),
            connection: convert::choice_or(connection, "connection", d.connection)?,
            metric: metric(joint_weights)?,
            max_draws: max_draws
                .filter(|o| !o.is_none())
                .map(|o| convert::count(o, "max_draws"))
                .transpose()?,
        };
        let seed = seed.map(|o| convert::count(o, "seed")).transpose()?.unwrap_or_else(default_seed);
        let cspace: Py<CSpace> = cs.into();
        let cs = Arc::clone(&cspace.get().inner);
        let rm =
            enter(py, move || Ok(PrmRoadmap::build(&cs, &params, &mut ChaCha8Rng::seed_from_u64(seed))?))?;
        Ok(Roadmap { inner: Arc::new(rm), cspace, seed })
    }

    /// Reads a roadmap saved by `save` for use on `cs` (refused when it was built on another
    /// scene). A missing file raises `FileNotFoundError`. The file does not record the seed the
    /// roadmap was built from: its queries draw from the default seed (a scene's
    /// `[roadmap] seed` default, 1; `stats["seed"]` says it) unless `query(seed=...)` is given,
    /// as `plan --roadmap` draws a loaded roadmap's queries from the scene's seed.
    #[staticmethod]
    fn load(py: Python<'_>, path: &Bound<'_, PyAny>, cs: PyRef<'_, CSpace>) -> PyResult<Roadmap> {
        let path = convert::path(path, "path")?;
        let cspace: Py<CSpace> = cs.into();
        let cs = Arc::clone(&cspace.get().inner);
        let rm = enter(py, move || {
            if let Err(error) = std::fs::metadata(&path) {
                return Err(Error::Io { path, error });
            }
            Ok(PrmRoadmap::load(&path, &cs)?)
        })?;
        Ok(Roadmap { inner: Arc::new(rm), cspace, seed: default_seed() })
    }

    /// The C-space the roadmap was built on (or loaded for): the one its queries run on.
    #[getter]
    fn cspace(&self, py: Python<'_>) -> Py<CSpace> {
        self.cspace.clone_ref(py)
    }

    /// Writes the roadmap to `path` (JSON, tied to the C-space's fingerprint).
    fn save(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let path = convert::path(path, "path")?;
        let rm = Arc::clone(&self.inner);
        enter(py, move || Ok(rm.save(&path)?))
    }

    /// Counts: `nodes`, `requested`, `edges`, `components`, `largest_component`, `isolated`,
    /// `draws`, and the parameters `neighbors`, `connection`, `seed`.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = convert::to_py(py, self.inner.stats())?;
        let dict = d.cast::<PyDict>()?;
        let p = self.inner.params();
        dict.set_item("neighbors", p.neighbors)?;
        dict.set_item("connection", serde_name(&p.connection))?;
        dict.set_item("seed", self.seed)?;
        Ok(d)
    }

    /// Node positions (free cell centres) in the order they were placed, `(n, 2)` radians.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_joints(py, self.inner.nodes())
    }

    /// Edges as node index pairs `(e, 2)`, `a < b`, sorted (int64).
    #[getter]
    fn edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let e = self.inner.edges();
        let flat: Vec<i64> = e.iter().flat_map(|&[a, b]| [i64::from(a), i64::from(b)]).collect();
        let a = numpy::ndarray::Array2::from_shape_vec((e.len(), 2), flat)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        Ok(numpy::IntoPyArray::into_pyarray(a, py))
    }

    /// Plans a path from `start` to `goal` on the roadmap's C-space: `method` `"astar"` (optimal on the roadmap for the
    /// cost), `"random-walk"` (the thesis' search, drawing from `seed`) or `"grid"` (the grid
    /// planner); `cost` `"joint"` or `"tip"`; shortcut the result; `fallback="grid"` (the default,
    /// as in a scene's `[search]`) answers with the grid planner when the roadmap search finds
    /// nothing but the grid has a path, and for an A* query with an end in a blocked cell keeps
    /// the cold planner's path when shorter (`source` `"direct"`); `"none"` says why. Raises `NoPathError` (or
    /// `CollisionError` when start or goal collides) saying why when there is no path. The GIL
    /// is released meanwhile.
    #[pyo3(signature = (start, goal, *, method = None, cost = None, shortcut = None, fallback = None,
                        seed = None, walks = None, walk_steps = None, walk_edges = None))]
    #[allow(clippy::too_many_arguments)]
    fn query(
        &self,
        py: Python<'_>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        method: Option<&str>,
        cost: Option<&str>,
        shortcut: Option<bool>,
        fallback: Option<&str>,
        seed: Option<&Bound<'_, PyAny>>,
        walks: Option<&Bound<'_, PyAny>>,
        walk_steps: Option<&Bound<'_, PyAny>>,
        walk_edges: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Path> {
        let (start, goal) = (joint(pair(start, "start")?), joint(pair(goal, "goal")?));
        let params = search_params(method, cost, shortcut, fallback, walks, walk_steps, walk_edges)?;
        let seed = seed.map(|o| convert::count(o, "seed")).transpose()?.unwrap_or(self.seed);
        let (rm, cs) = (Arc::clone(&self.inner), Arc::clone(&self.cspace.get().inner));
        enter(py, move || {
            let p = rm.query(&cs, start, goal, &params, &mut twolink_prm::query_rng(seed))?;
            Ok(Path { inner: p })
        })
    }

    fn __repr__(&self) -> String {
        let s = self.inner.stats();
        format!("Roadmap(nodes={}, edges={}, components={})", s.nodes, s.edges, s.components)
    }
}

#[pymethods]
impl Path {
    /// The waypoints `(m, 2)`, radians: start first, goal last.
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_joints(py, &self.inner.waypoints)
    }

    /// The path before shortcutting `(k, 2)` (for a grid path: cell by cell, straight runs
    /// merged).
    #[getter]
    fn raw<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_joints(py, &self.inner.raw)
    }

    /// Joint-space length of the waypoints (unit weights), radians.
    #[getter]
    fn joint_length_rad(&self) -> f64 {
        self.inner.joint_length_rad
    }

    /// Length of the tip's path along the waypoints, metres.
    #[getter]
    fn tip_length_m(&self) -> f64 {
        self.inner.tip_length_m
    }

    /// Number of straight segments (waypoints − 1).
    #[getter]
    fn segments(&self) -> usize {
        self.inner.segments()
    }

    /// What produced it: `"astar"`, `"random-walk"`, `"grid"` or `"given"`.
    #[getter]
    fn source(&self) -> &'static str {
        serde_name(&self.inner.source)
    }

    /// The start, `(2,)` radians.
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array_pair(py, self.inner.waypoints.first().copied().unwrap_or_default().to_array())
    }

    /// The goal, `(2,)` radians.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::array_pair(py, self.inner.waypoints.last().copied().unwrap_or_default().to_array())
    }

    fn __len__(&self) -> usize {
        self.inner.waypoints.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Path(source={:?}, segments={}, joint_length_rad={:.4}, tip_length_m={:.4})",
            self.source(),
            self.inner.segments(),
            self.inner.joint_length_rad,
            self.inner.tip_length_m
        )
    }
}

impl Path {
    /// The waypoints.
    pub(crate) fn waypoints_vec(&self) -> &[JointPos] {
        &self.inner.waypoints
    }
}

/// A* on the C-space grid itself, 8-connected (the resolution-complete planner: it finds a path
/// whenever the grid has one), then shortcut. Raises `NoPathError`/`CollisionError` saying why.
#[pyfunction]
#[pyo3(signature = (cs, start, goal, *, cost = None, shortcut = None, joint_weights = None))]
pub fn plan_grid(
    py: Python<'_>,
    cs: PyRef<'_, CSpace>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    cost: Option<&str>,
    shortcut: Option<bool>,
    joint_weights: Option<&Bound<'_, PyAny>>,
) -> PyResult<Path> {
    let (start, goal) = (joint(pair(start, "start")?), joint(pair(goal, "goal")?));
    let d = SearchParams::default();
    let params = SearchParams {
        cost: convert::choice_or(cost, "cost", d.cost)?,
        shortcut: shortcut.unwrap_or(d.shortcut),
        ..d
    };
    let metric = metric(joint_weights)?;
    let cs = Arc::clone(&cs.inner);
    enter(py, move || Ok(Path { inner: prm_plan_grid(&cs, &metric, start, goal, &params)? }))
}

/// Checks a path given by hand (`(m, 2)` radians, start first, goal last) as a planned one is
/// checked; returns it measured, or raises `CollisionError` naming the waypoint or segment and
/// what it hits.
#[pyfunction]
pub fn check_path(py: Python<'_>, cs: PyRef<'_, CSpace>, waypoints: &Bound<'_, PyAny>) -> PyResult<Path> {
    let w: Vec<JointPos> = pair_list(waypoints, "waypoints")?.into_iter().map(joint).collect();
    let cs = Arc::clone(&cs.inner);
    enter(py, move || Ok(Path { inner: PathPlan::check(&cs, w)? }))
}

/// One query without a roadmap. `method="direct"` (default): the cold single-query planner,
/// RRT-Connect and exact shortcutting in the exact free space, seeded by `seed`; from a `Scene`
/// it builds no C-space grid unless it runs out of draws (`seed` default 1, as a scene's
/// `roadmap.seed`), when the grid planner answers (its
/// path, or the proof that there is none at the grid's resolution). `method="grid"`: the grid
/// planner on the scene's (or the given) C-space. Every path is collision-free at every
/// configuration (the exact continuous segment check). Raises `NoPathError`/`CollisionError`
/// saying why. The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (scene_or_cspace, start, goal, *, method = "direct", cost = None, shortcut = None, seed = None,
                    joint_weights = None))]
#[allow(clippy::too_many_arguments)]
pub fn plan_query(
    py: Python<'_>,
    scene_or_cspace: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    method: &str,
    cost: Option<&str>,
    shortcut: Option<bool>,
    seed: Option<&Bound<'_, PyAny>>,
    joint_weights: Option<&Bound<'_, PyAny>>,
) -> PyResult<Path> {
    let (start, goal) = (joint(pair(start, "start")?), joint(pair(goal, "goal")?));
    let method: Method = convert::choice(method, "method")?;
    if !matches!(method, Method::Direct | Method::Grid) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "method: {:?} needs a roadmap (Roadmap.query); plan_query takes \"direct\" or \"grid\"",
            method.as_str()
        )));
    }
    let d = SearchParams::default();
    let params = SearchParams {
        method,
        cost: convert::choice_or(cost, "cost", d.cost)?,
        shortcut: shortcut.unwrap_or(d.shortcut),
        ..d
    };
    let metric = metric(joint_weights)?;
    let seed = seed
        .filter(|s| !s.is_none())
        .map(|s| convert::count(s, "seed"))
        .transpose()?
        .unwrap_or_else(default_seed);
    let dp = DirectParams {
        seed,
        cost: params.cost,
        shortcut: params.shortcut,
        metric,
        ..DirectParams::default()
    };
    if let Ok(cs) = scene_or_cspace.cast::<CSpace>() {
        let cs = Arc::clone(&cs.get().inner);
        return enter(py, move || {
            if method == Method::Direct
                && let Some(p) = plan_direct(&*cs, start, goal, &dp)?.path
            {
                return Ok(Path { inner: p });
            }
            Ok(Path { inner: prm_plan_grid(&cs, &metric, start, goal, &params)? })
        });
    }
    let scene = scene_or_cspace.cast::<Scene>().map_err(|_| {
        convert::type_error("scene_or_cspace", "a twolink.Scene or twolink.CSpace", scene_or_cspace)
    })?;
    let scene = Arc::clone(&scene.get().inner);
    enter(py, move || {
        if method == Method::Direct {
            let space = ExactSpace::new(&scene.arm, &scene.obstacles, &scene.cspace)?;
            if let Some(p) = plan_direct(&space, start, goal, &dp)?.path {
                return Ok(Path { inner: p });
            }
        }
        let cs = CsCSpace::build(&scene.arm, &scene.obstacles, &scene.cspace)?;
        Ok(Path { inner: prm_plan_grid(&cs, &metric, start, goal, &params)? })
    })
}
