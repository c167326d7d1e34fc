//! twolink: collision-free motion planning and control for two-joint planar (SCARA-like) arms.
//!
//! The root package re-exports the library crates under one name — the arm model, kinematics
//! and dynamics in [`kin`], obstacles and the C-space in [`cspace`], trajectories and PID in
//! [`ctrl`], the physics plant and run logs in [`sim`] — and owns what ties them together: the
//! scene file ([`Scene`], `docs/scene.md`) and the pipeline the `plan` binary runs
//! ([`plan`]: C-space → roadmap → queries → trajectories → closed-loop runs → `summary.json`,
//! `cspace.npy`, CSVs, MCAP logs and figures; the output names are fixed in SCENE.md).
//!
//! ```no_run
//! let scene = twolink::Scene::from_toml("scenes/lab_bottle.toml")?;
//! let summary = twolink::plan(&scene, "out".as_ref(), &twolink::Options::default(), &mut ())?;
//! assert!(summary.queries[0].found);
//! # Ok::<(), twolink::Error>(())
//! ```
#![warn(missing_docs)]

pub use twolink_cspace as cspace;
pub use twolink_ctrl as ctrl;
pub use twolink_kin as kin;
pub use twolink_prm as prm;
pub use twolink_sim as sim;

pub mod control;
mod error;
mod figures;
mod log_scene;
pub mod output;
mod pipeline;
mod query;
mod scene;
pub mod serve;
mod source;
mod summary;
pub mod sweep_check;

pub use error::{Error, Result};
pub use figures::register_fonts;
pub use pipeline::{
    Answer, Followed, Options, Planned, Prepared, Progress, QueryOutcome, Replanned, STAGES, Unsolved,
    answer_query, build_cspace, build_roadmap, compute, plan, plan_file, query_summary, replan, run_summary,
    simulate, time_path, write_outputs,
};
pub use query::{Goal, Query, QueryKind, QuerySpec};
pub use scene::{DEFAULT_SCENE_NAME, DEFAULT_SCENE_TOML, MAX_RESOLUTION_DEG, Overrides, Scene, SceneSpec};
pub use summary::{
    CSpaceSummary, QuerySummary, RoadmapStats, RoadmapSummary, RunSummary, Summary, Timing, TrajectorySummary,
};
