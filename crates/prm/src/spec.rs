//! The scene-file tables `[roadmap]` ([`RoadmapSpec`]) and `[search]` ([`SearchSpec`]), and the
//! validated parameters they turn into with `params()` ([`RoadmapParams`]; the `[search]` table
//! maps 1:1, so [`SearchSpec`] is [`SearchParams`] itself). Each default is written once: in
//! [`RoadmapSpec::default`] and [`SearchParams::default`]. Unknown fields are rejected;
//! validation errors name the field (`roadmap.neighbors = 0 must be at least 1`). The generators
//! of a build and of its queries are [`RoadmapSpec::rng`] and [`query_rng`].
//!
//! ```
//! use twolink_prm::{Connection, Cost, Method, RoadmapSpec, SearchSpec};
//!
//! let r: RoadmapSpec = toml::from_str("nodes = 500\nconnection = \"prm-star\"").unwrap();
//! assert_eq!((r.nodes, r.neighbors, r.seed), (500, 15, 1));
//! assert_eq!(r.connection, Connection::PrmStar);
//! let s: SearchSpec = toml::from_str("method = \"random-walk\"\ncost = \"tip\"").unwrap();
//! assert_eq!((s.method, s.cost, s.shortcut), (Method::RandomWalk, Cost::Tip, true));
//! assert!(toml::from_str::<SearchSpec>("metod = \"astar\"").is_err());
//! let bad = RoadmapSpec { neighbors: 0, ..RoadmapSpec::default() };
//! assert_eq!(bad.params().unwrap_err().to_string(), "roadmap.neighbors = 0 must be at least 1");
//! ```

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};
use twolink_kin::JointMetric;
use twolink_kin::name::serde_name;
use twolink_kin::param::ParamError;

use crate::{Error, Result};

/// The most nodes a roadmap may have (node indices are 32-bit).
pub const MAX_NODES: usize = 10_000_000;
/// The most neighbours a node may be connected to.
pub const MAX_NEIGHBORS: usize = 1_000;

/// How a new node is connected to the roadmap.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Connection {
    /// The thesis' rule: the `neighbors` nearest nodes already in the roadmap.
    #[default]
    Knn,
    /// PRM* (Karaman & Frazzoli 2011): the `k(n) = ⌈e·(1 + 1/d)·ln n⌉` nearest, `d = 2`, `n` the
    /// number of nodes at the time (29 at n = 1000); `neighbors` is not used.
    PrmStar,
}

impl Connection {
    /// The number of nearest nodes a node is connected to when the roadmap has `n` nodes
    /// (itself included), given `neighbors` for [`Connection::Knn`].
    ///
    /// ```
    /// use twolink_prm::Connection;
    /// assert_eq!(Connection::Knn.k(1000, 15), 15);
    /// // e·1.5·ln 1000 = 28.17
    /// assert_eq!(Connection::PrmStar.k(1000, 15), 29);
    /// assert_eq!(Connection::PrmStar.k(1, 15), 1);
    /// ```
    pub fn k(self, n: usize, neighbors: usize) -> usize {
        match self {
            Connection::Knn => neighbors,
            Connection::PrmStar => {
                let d = 2.0;
                let k = (std::f64::consts::E * (1.0 + 1.0 / d) * (n.max(1) as f64).ln()).ceil();
                (k as usize).max(1)
            }
        }
    }
}

/// The `[roadmap]` table of a scene file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoadmapSpec {
    /// Nodes to place (the thesis' `iterationNum`), default 1000.
    pub nodes: usize,
    /// Nearest nodes each new node is connected to (the thesis' K), default 15.
    pub neighbors: usize,
    /// Seed of the ChaCha8 random generator ([`RoadmapSpec::rng`]), default 1.
    pub seed: u64,
    /// `"knn"` (default) or `"prm-star"`.
    pub connection: Connection,
    /// Weights of the joint-space distance `sqrt((w1·Δq1)² + (w2·Δq2)²)`, default `[1, 1]`.
    pub joint_weights: [f64; 2],
    /// The most cells to draw before the build stops with fewer nodes than asked (a partial
    /// roadmap, never a hang). Default: automatic, `10·(cells/free cells)·nodes + 10 000`
    /// capped at 10⁸.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_draws: Option<u64>,
}

impl Default for RoadmapSpec {
    /// The thesis' values: the one home of the roadmap defaults ([`RoadmapParams::default`],
    /// the cold planner's seed and the Python binding read them from here).
    fn default() -> Self {
        RoadmapSpec {
            nodes: 1000,
            neighbors: 15,
            seed: 1,
            connection: Connection::Knn,
            joint_weights: JointMetric::default().weights(),
            max_draws: None,
        }
    }
}

impl RoadmapSpec {
    /// The validated build parameters (the seed stays here: the caller owns the generator).
    ///
    /// # Errors
    /// [`Error::Param`] naming the field: `nodes` or `neighbors` of 0 or above their maximum,
    /// a non-finite or non-positive joint weight, `max_draws = 0`.
    pub fn params(&self) -> Result<RoadmapParams> {
        let p = RoadmapParams {
            nodes: self.nodes,
            neighbors: self.neighbors,
            connection: self.connection,
            metric: metric(self.joint_weights)?,
            max_draws: self.max_draws,
        };
        p.validate()?;
        Ok(p)
    }

    /// The seeded generator the roadmap is built with: `ChaCha8Rng::seed_from_u64(seed)`
    /// (stream 0).
    pub fn rng(&self) -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(self.seed)
    }

    /// The generator the queries on this roadmap draw from: [`query_rng`] of the seed.
    pub fn query_rng(&self) -> ChaCha8Rng {
        query_rng(self.seed)
    }
}

/// The generator of the queries of a roadmap built from `seed`: `seed` on stream 1, so that the
/// queries never draw the numbers the build drew (stream 0, [`RoadmapSpec::rng`]). The `plan`
/// pipeline and the Python binding both draw their queries from it.
///
/// ```
/// use rand::RngExt;
/// let (mut a, mut b) = (twolink_prm::query_rng(7), twolink_prm::query_rng(7));
/// assert_eq!(a.random::<u64>(), b.random::<u64>());
/// assert_eq!(a.get_stream(), 1);
/// ```
pub fn query_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    rng
}

/// kin's [`JointMetric::new`] (the one check of joint weights), its error named as the
/// `[roadmap]` field: `roadmap.joint_weights[1] = -2 must be positive`.
fn metric(weights: [f64; 2]) -> Result<JointMetric> {
    JointMetric::new(weights).map_err(|e| match e {
        twolink_kin::Error::Param(ParamError::NonFinite { field, value }) => {
            Error::param(format!("roadmap.{field}"), value, "must be a finite number")
        }
        twolink_kin::Error::Param(ParamError::OutOfRange { field, value, expected }) => {
            Error::param(format!("roadmap.{field}"), value, expected)
        }
        other => Error::Kin(other),
    })
}

/// Validated roadmap build parameters. Build with `..Default::default()`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadmapParams {
    /// Nodes to place, 1..=[`MAX_NODES`] (default 1000).
    pub nodes: usize,
    /// Nearest nodes to connect a new node to, 1..=[`MAX_NEIGHBORS`] (default 15; unused by
    /// PRM*).
    pub neighbors: usize,
    /// The connection rule.
    pub connection: Connection,
    /// The joint-space distance (nearest neighbours, edge lengths, the `joint` cost).
    pub metric: JointMetric,
    /// The most cells drawn; `None` for the automatic bound (see [`RoadmapSpec::max_draws`]).
    pub max_draws: Option<u64>,
}

impl Default for RoadmapParams {
    /// [`RoadmapSpec::default`]'s values.
    fn default() -> Self {
        let s = RoadmapSpec::default();
        RoadmapParams {
            nodes: s.nodes,
            neighbors: s.neighbors,
            connection: s.connection,
            metric: JointMetric::default(),
            max_draws: s.max_draws,
        }
    }
}

impl RoadmapParams {
    /// Checks the ranges.
    ///
    /// # Errors
    /// As [`RoadmapSpec::params`].
    pub fn validate(&self) -> Result<()> {
        count("roadmap.nodes", self.nodes, MAX_NODES)?;
        count("roadmap.neighbors", self.neighbors, MAX_NEIGHBORS)?;
        if self.max_draws == Some(0) {
            return Err(Error::param("roadmap.max_draws", 0.0, "must be at least 1"));
        }
        Ok(())
    }

    /// The draw bound for a C-space of `cells` cells of which `free` are free.
    pub(crate) fn draw_bound(&self, cells: usize, free: usize) -> u64 {
        if let Some(m) = self.max_draws {
            return m;
        }
        if free == 0 {
            return 0;
        }
        let expected = cells as f64 / free as f64 * self.nodes as f64;
        (10.0 * expected + 10_000.0).min(1e8) as u64
    }
}

fn count(field: &str, v: usize, max: usize) -> Result<()> {
    if v == 0 {
        Err(Error::param(field, 0.0, "must be at least 1"))
    } else if v > max {
        Err(Error::param(field, v as f64, format!("must be at most {max}")))
    } else {
        Ok(())
    }
}

/// How a query searches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// A* on the roadmap: the optimal roadmap path for the cost.
    #[default]
    Astar,
    /// The thesis' goal-directed random walk on the roadmap (see `search.rs`).
    RandomWalk,
    /// A* on the C-space grid itself (8-connected): resolution-complete; the roadmap is not
    /// used.
    Grid,
    /// The cold single-query planner ([`crate::plan_direct`]): RRT-Connect and exact
    /// shortcutting in the exact free space, from the scene alone (no roadmap, no grid); the grid
    /// planner answers when its draws run out.
    Direct,
}

impl Method {
    /// The scene-file name (its serde spelling, [`serde_name`]).
    pub fn as_str(self) -> &'static str {
        serde_name(&self)
    }
}

/// What a search minimises.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cost {
    /// Joint-space length with the roadmap's joint weights, radians.
    #[default]
    Joint,
    /// Length of the tip's path in the workspace, metres (`Arm::tip_path_length`).
    Tip,
}

impl Cost {
    /// The scene-file name (its serde spelling, [`serde_name`]).
    pub fn as_str(self) -> &'static str {
        serde_name(&self)
    }
}

/// What a roadmap query does when its search finds nothing although start and goal are free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fallback {
    /// Say why ([`crate::NoPath::TooSparse`], [`crate::NoPath::WalkFailed`] or
    /// [`crate::NoPath::Separated`]): the thesis' behaviour.
    None,
    /// Answer with the grid planner ([`crate::plan_grid`], source `grid`) when the C-space grid
    /// has a path; a narrow passage the roadmap missed then costs one grid search instead of a
    /// failure. "No path exists" is still said when the grid has none. The default.
    #[default]
    Grid,
}

impl Fallback {
    /// The scene-file name (its serde spelling, [`serde_name`]).
    pub fn as_str(self) -> &'static str {
        serde_name(&self)
    }
}

/// The `[search]` table of a scene file, and the validated search parameters: one type, since
/// every field maps 1:1 ([`SearchSpec`] is its scene-file name). Build with
/// `..Default::default()`; [`SearchParams::params`] checks the ranges.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchParams {
    /// `"astar"` (default), `"random-walk"`, `"grid"` or `"direct"`.
    pub method: Method,
    /// `"joint"` (default) or `"tip"`: the cost the search minimises (and the random walk ranks
    /// its walks by).
    pub cost: Cost,
    /// Shorten the found path by checked straight segments (default true; deterministic, every
    /// new segment checked).
    pub shortcut: bool,
    /// Random walk: number of walks, the thesis' D (default 20).
    pub walks: usize,
    /// Random walk: the most steps of one walk, the thesis' W (default 1000; a back-up or redraw
    /// counts as a step).
    pub walk_steps: usize,
    /// Random walk: edges drawn at random at each step, the best of which is taken (default 3).
    pub walk_edges: usize,
    /// When the roadmap search finds nothing: `"grid"` (default, [`Fallback::Grid`]: answer
    /// with the grid planner when the grid has a path) or `"none"` (say why).
    pub fallback: Fallback,
}

/// The `[search]` table of a scene file: [`SearchParams`] under its scene-file name (the same
/// type; the table maps 1:1).
pub type SearchSpec = SearchParams;

impl Default for SearchParams {
    fn default() -> Self {
        SearchParams {
            method: Method::Astar,
            cost: Cost::Joint,
            shortcut: true,
            walks: 20,
            walk_steps: 1000,
            walk_edges: 3,
            fallback: Fallback::Grid,
        }
    }
}

impl SearchParams {
    /// The validated search parameters: the table itself once [`SearchParams::validate`]
    /// accepts it (the verb every scene table turns into its parameters with).
    ///
    /// # Errors
    /// [`Error::Param`] naming the field when `walks`, `walk_steps` or `walk_edges` is 0 or
    /// above 10⁷.
    pub fn params(&self) -> Result<SearchParams> {
        self.validate()?;
        Ok(*self)
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// As [`SearchParams::params`].
    pub fn validate(&self) -> Result<()> {
        const MAX: usize = 10_000_000;
        count("search.walks", self.walks, MAX)?;
        count("search.walk_steps", self.walk_steps, MAX)?;
        count("search.walk_edges", self.walk_edges, MAX)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_thesis_values() {
        let p = RoadmapSpec::default().params().unwrap();
        assert_eq!((p.nodes, p.neighbors, p.connection), (1000, 15, Connection::Knn));
        assert_eq!(SearchSpec::default().params().unwrap(), SearchParams::default());
        let r: RoadmapSpec = toml::from_str("").unwrap();
        assert_eq!(r, RoadmapSpec::default());
    }

    #[test]
    fn errors_name_the_field() {
        let e = |s: RoadmapSpec| s.params().unwrap_err().to_string();
        assert_eq!(e(RoadmapSpec { nodes: 0, ..Default::default() }), "roadmap.nodes = 0 must be at least 1");
        assert_eq!(
            e(RoadmapSpec { neighbors: 5000, ..Default::default() }),
            "roadmap.neighbors = 5000 must be at most 1000"
        );
        assert_eq!(
            e(RoadmapSpec { joint_weights: [1.0, -2.0], ..Default::default() }),
            "roadmap.joint_weights[1] = -2 must be positive"
        );
        assert_eq!(
            e(RoadmapSpec { joint_weights: [f64::NAN, 1.0], ..Default::default() }),
            "roadmap.joint_weights[0] = NaN must be a finite number"
        );
        assert_eq!(
            e(RoadmapSpec { max_draws: Some(0), ..Default::default() }),
            "roadmap.max_draws = 0 must be at least 1"
        );
        let s = SearchSpec { walk_edges: 0, ..Default::default() };
        assert_eq!(s.params().unwrap_err().to_string(), "search.walk_edges = 0 must be at least 1");
        assert!(toml::from_str::<RoadmapSpec>("nodes = -3").is_err());
        assert!(toml::from_str::<SearchSpec>("method = \"dijkstra\"").is_err());
    }

    #[test]
    fn draw_bound_scales_with_the_free_fraction() {
        let p = RoadmapParams::default();
        assert_eq!(p.draw_bound(100, 0), 0);
        assert_eq!(p.draw_bound(1000, 1000), 20_000);
        assert_eq!(p.draw_bound(1000, 10), 1_010_000);
        assert_eq!(RoadmapParams { max_draws: Some(7), ..p }.draw_bound(1, 1), 7);
    }
}
