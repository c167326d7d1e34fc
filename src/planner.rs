//! The planning stage, behind three calls: build (or load) the roadmap, plan a query on it, and
//! check a hand-given path. The planner itself is `crates/prm`; until it is merged this module
//! holds stand-ins for its scene tables and answers every planning query with a no-path reason
//! that says so. Hand-given paths are checked segment by segment on the C-space grid.

use serde::{Deserialize, Serialize};
use twolink_cspace::CSpace;
use twolink_kin::{Arm, JointMetric, JointPos};

/// The `[roadmap]` table (stand-in for prm's until it is merged).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadmapSpec {
    /// Number of roadmap nodes (default 1000).
    #[serde(default = "default_nodes")]
    pub nodes: usize,
    /// Neighbours each new node is connected to (default 15).
    #[serde(default = "default_neighbors")]
    pub neighbors: usize,
    /// Seed of the roadmap's RNG (default 1).
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_nodes() -> usize {
    1000
}
fn default_neighbors() -> usize {
    15
}
fn default_seed() -> u64 {
    1
}

impl Default for RoadmapSpec {
    fn default() -> Self {
        Self { nodes: default_nodes(), neighbors: default_neighbors(), seed: default_seed() }
    }
}

/// The search method (stand-in for prm's).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// A* on the roadmap.
    #[default]
    Astar,
    /// The thesis' goal-directed random walk.
    RandomWalk,
}

/// The edge cost (stand-in for prm's).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cost {
    /// Joint-space length.
    #[default]
    Joint,
    /// Tip path length.
    Tip,
}

/// The `[search]` table (stand-in for prm's until it is merged).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSpec {
    /// The search (default astar).
    #[serde(default)]
    pub method: Method,
    /// The path cost (default joint).
    #[serde(default)]
    pub cost: Cost,
    /// Shorten the found path (default true).
    #[serde(default = "default_true")]
    pub shortcut: bool,
}

fn default_true() -> bool {
    true
}

impl Default for SearchSpec {
    fn default() -> Self {
        Self { method: Method::Astar, cost: Cost::Joint, shortcut: true }
    }
}

/// A collision-free path, start first, goal last, with its lengths.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// The waypoints, start first.
    pub waypoints: Vec<JointPos>,
    /// Joint-space length, radians.
    pub joint_length_rad: f64,
    /// Length of the tip's path, metres.
    pub tip_length_m: f64,
}

impl Path {
    fn new(arm: &Arm, waypoints: Vec<JointPos>) -> Path {
        Path {
            joint_length_rad: JointMetric::default().path_length(&waypoints),
            tip_length_m: arm.tip_path_length(&waypoints),
            waypoints,
        }
    }
}

/// The roadmap and what it says about itself.
#[derive(Clone, Debug)]
pub struct Roadmap {
    /// Statistics for the summary.
    pub stats: RoadmapStats,
}

/// Roadmap statistics (summary.json `roadmap`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RoadmapStats {
    /// Nodes in the roadmap.
    pub nodes: usize,
    /// Edges in the roadmap.
    pub edges: usize,
    /// The RNG seed it was built with.
    pub seed: u64,
    /// Neighbours per node.
    pub neighbors: usize,
    /// Node positions `[q1, q2]`, radians (for the C-space figure; not written to summary.json).
    #[serde(skip)]
    pub node_list: Vec<JointPos>,
    /// Edges as node index pairs (for the figure).
    #[serde(skip)]
    pub edge_list: Vec<[usize; 2]>,
}

/// Builds the roadmap on the C-space.
pub(crate) fn build(_cspace: &CSpace, spec: &RoadmapSpec) -> Roadmap {
    Roadmap { stats: RoadmapStats { seed: spec.seed, neighbors: spec.neighbors, ..RoadmapStats::default() } }
}

/// Plans from `start` to `goal` on the roadmap.
pub(crate) fn plan(
    _roadmap: &Roadmap,
    cspace: &CSpace,
    _arm: &Arm,
    start: JointPos,
    goal: JointPos,
    _search: &SearchSpec,
) -> Result<Path, String> {
    for (what, q) in [("start", start), ("goal", goal)] {
        if !cspace.is_free(q) {
            return Err(in_collision(cspace, what, q));
        }
    }
    Err("no planner in this build: crates/prm is not merged yet".into())
}

/// "the start (..) is in collision: link 1 hits obstacles[0] (circle \"post\")".
fn in_collision(cspace: &CSpace, what: &str, q: JointPos) -> String {
    let contacts = cspace.explain(q);
    let why = if contacts.is_empty() {
        "it is within the certified growth of an obstacle".to_string()
    } else {
        contacts.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
    };
    format!("the {what} {} is in collision: {why}", crate::query::describe_config(q))
}

/// Checks a hand-given path: every straight segment free on the grid.
pub(crate) fn check(cspace: &CSpace, arm: &Arm, waypoints: &[JointPos]) -> Result<Path, String> {
    for (k, q) in waypoints.iter().enumerate() {
        if !cspace.is_free(*q) {
            let what = if k == 0 { "start".to_string() } else { format!("waypoint {k}") };
            return Err(in_collision(cspace, &what, *q));
        }
    }
    for (k, w) in waypoints.windows(2).enumerate() {
        if !cspace.segment_free(w[0], w[1]) {
            return Err(format!(
                "segment {k} of the given path, from {} to {}, is not collision-free",
                w[0], w[1]
            ));
        }
    }
    Ok(Path::new(arm, waypoints.to_vec()))
}
