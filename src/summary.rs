//! `summary.json`: what a run found, in a fixed shape (SCENE.md's fields, plus ours). It
//! serialises and deserialises, so scripts, tests and the Python binding read it back typed.

use serde::{Deserialize, Serialize};
use twolink_cspace::CollisionMode;
use twolink_prm::{Connection, Source};
use twolink_sim::PlantPreset;

use crate::query::QueryKind;

/// The whole of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The twolink version that wrote it.
    pub version: String,
    /// The scene's `name`, if any.
    pub scene_name: Option<String>,
    /// The scene file (or `<built-in default scene>`).
    pub scene_path: String,
    /// The C-space grid.
    pub cspace: CSpaceSummary,
    /// The roadmap.
    pub roadmap: RoadmapSummary,
    /// One entry per query, in file order.
    pub queries: Vec<QuerySummary>,
    /// Wall time per stage, milliseconds.
    pub timing_ms: Timing,
    /// The files written into the output folder, sorted.
    pub files: Vec<String>,
}

/// `summary.json` `cspace`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CSpaceSummary {
    /// Grid step, degrees.
    pub resolution_deg: f64,
    /// `[n1, n2]`: rows ↔ q1, columns ↔ q2 (as `cspace.npy`).
    pub shape: [usize; 2],
    /// Free cells over all cells.
    pub free_fraction: f64,
    /// `"full-link"`, `"tip"` or `"tip-ik"`.
    pub collision: CollisionMode,
    /// Whether free cells are certified.
    pub certified: bool,
    /// The obstacle margin, metres.
    pub margin_m: f64,
    /// Number of obstacles.
    pub obstacles: usize,
    /// cspace's stable fingerprint of what the grid depends on, hex.
    pub fingerprint: String,
}

/// `summary.json` `roadmap`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoadmapSummary {
    /// The planner's statistics.
    #[serde(flatten)]
    pub stats: RoadmapStats,
    /// The file it was loaded from, if it was not built.
    pub loaded_from: Option<String>,
}

/// Roadmap statistics (`summary.json` `roadmap`): prm's counts and the parameters they came from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RoadmapStats {
    /// Nodes, edges, components, draws.
    #[serde(flatten)]
    pub counts: twolink_prm::RoadmapStats,
    /// The seed of the roadmap's generator (`roadmap.seed`).
    pub seed: u64,
    /// Neighbours per new node (`roadmap.neighbors`).
    pub neighbors: usize,
    /// How new nodes were connected.
    pub connection: Connection,
}

/// One query's answer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuerySummary {
    /// Position in the scene's list, from 0 (the `k` of `trajectory_<k>.csv`).
    pub index: usize,
    /// The query's name, if any.
    pub name: Option<String>,
    /// How it was given: `"goal_rad"`, `"goal_xy_m"` or `"waypoints_rad"` (checked, not planned).
    pub kind: QueryKind,
    /// The start, `[q1, q2]` radians.
    pub start_rad: [f64; 2],
    /// The goal configuration (for `goal_xy_m`: the IK solution used), if there is one.
    pub goal_rad: Option<[f64; 2]>,
    /// The tip goal, for `goal_xy_m` queries.
    pub goal_xy_m: Option<[f64; 2]>,
    /// Whether a collision-free path was found (or, for a given path, whether it is free).
    pub found: bool,
    /// What produced the path: `"astar"`, `"random-walk"`, `"grid"` or `"given"`; `null` if none.
    pub source: Option<Source>,
    /// The path, start first, goal last; empty if not found.
    pub waypoints_rad: Vec<[f64; 2]>,
    /// Joint-space length of the path, radians (0 if not found).
    pub joint_length_rad: f64,
    /// Length of the tip's path, metres (0 if not found).
    pub tip_length_m: f64,
    /// `null` when found, else a sentence saying why not.
    pub reason: Option<String>,
    /// Wall time of this query's search (or check) and shortcutting, milliseconds.
    pub plan_ms: f64,
    /// The timed reference, when found.
    pub trajectory: Option<TrajectorySummary>,
    /// The closed-loop run, when found and simulated.
    pub run: Option<RunSummary>,
}

/// The reference of one query.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySummary {
    /// Total duration, seconds.
    pub duration_s: f64,
    /// When the motion ends (the rest is padding), seconds.
    pub motion_end_s: f64,
    /// Duration of each segment, seconds.
    pub segment_durations_s: Vec<f64>,
    /// Rows of `trajectory_<k>.csv`.
    pub samples: usize,
    /// Largest |q̇| per joint, rad/s.
    pub peak_velocity_rad_s: [f64; 2],
    /// Largest |q̈| per joint, rad/s².
    pub peak_acceleration_rad_s2: [f64; 2],
    /// Largest |τ| of the inverse-dynamics torque along the reference per joint, N·m.
    pub peak_torque_nm: [f64; 2],
    /// Smallest clearance between the arm and the workspace obstacles along the reference
    /// samples, metres (`null` without workspace obstacles).
    pub min_clearance_m: Option<f64>,
    /// A broken velocity or acceleration limit of `[trajectory]`, if any.
    pub limit_violation: Option<String>,
    /// `timing = "smooth"`: per interior waypoint, the speed factor its blend needed to be
    /// certified collision-free (1 untouched, 0 the motion stops there); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_scale: Option<Vec<f64>>,
}

/// The closed-loop run of one query.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// The plant: `"ideal"` or `"lab"`.
    pub plant: PlantPreset,
    /// Simulated time, seconds.
    pub duration_s: f64,
    /// `max |reference − true angle|` per joint, radians.
    pub max_abs_error_rad: [f64; 2],
    /// RMS tracking error per joint, radians.
    pub rms_error_rad: [f64; 2],
    /// Largest distance between the tip and the reference tip, metres.
    pub max_tip_error_m: f64,
    /// `reference − true angle` at the end, per joint, radians.
    pub final_error_rad: [f64; 2],
    /// Smallest clearance between the arm and the workspace obstacles along the measured
    /// motion (cspace's exact checker on the encoder readings), metres; 0 means contact;
    /// `null` without workspace obstacles.
    pub min_clearance_m: Option<f64>,
    /// When that smallest clearance happened, seconds.
    pub min_clearance_t_s: Option<f64>,
    /// The measured motion entered a joint-space box or touched an obstacle.
    pub collided: bool,
    /// Fraction of steps in which a controller output saturated, per joint.
    pub saturated_fraction: [f64; 2],
}

/// `summary.json` `timing_ms`: wall time of each stage, milliseconds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Reading, parsing and validating the scene (before `plan` was called).
    pub scene: f64,
    /// The C-space build.
    pub cspace: f64,
    /// The roadmap build (or load).
    pub roadmap: f64,
    /// All queries: IK, search and shortcutting (or the check of a given path).
    pub queries: f64,
    /// Timing the paths into trajectories, with their torque profiles.
    pub trajectory: f64,
    /// The closed-loop runs, MCAP logs included.
    pub simulation: f64,
    /// Writing cspace.npy, the CSVs and the roadmap.
    pub write: f64,
    /// Drawing the figures.
    pub figures: f64,
    /// Everything, from the start of loading to the last file renamed into place.
    pub total: f64,
}
