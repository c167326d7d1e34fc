//! The pipeline: scene → C-space → roadmap → each query (XY goals through IK, hand-given paths
//! checked) → its [`QuerySummary`] → trajectory → closed-loop run on the scene's plant →
//! outputs in a staged folder. One function per stage, in that order:
//!
//! | stage | function | produces |
//! |---|---|---|
//! | C-space | [`build_cspace`] | the grid (`cspace.npy`) |
//! | roadmap | [`build_roadmap`] | prm's roadmap, built or loaded (`roadmap.json`) |
//! | each query | [`answer_query`] | the goal configuration and the path, or why there is none |
//! | its summary | [`query_summary`] | the query's entry of `summary.json` (without trajectory and run) |
//! | trajectory | [`time_path`] | the timed reference, its table and torque profile (`trajectory_<k>.csv`) |
//! | run | [`simulate`] | the closed-loop time series (`run_<k>.mcap`) and its [`RunSummary`] |
//! | outputs | [`write_outputs`] | every file, staged and committed at once |
//!
//! [`compute`] runs every stage but the last in memory and writes no file: its [`Planned`]
//! holds the whole `summary.json` document (what a server answers). [`plan`] is
//! [`compute`] with the MCAP logs of the runs, followed by [`write_outputs`]; the `plan` binary
//! and the Python binding call it. Errors stay typed (prm's, ctrl's, sim's, the unsolved
//! query's [`Unsolved`]) until they are written: the summary's `reason` is the only string.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rand_chacha::ChaCha8Rng;
use twolink_cspace::{CSpace, Checker, Contact, ExactSpace};
use twolink_ctrl::{Table, TorqueProfile, Trajectory};
use twolink_kin::{Elbow, JointPos, Point2};
use twolink_prm::{
    Direct, DirectParams, Method, NoPath, PathPlan, Roadmap, RoadmapSpec, SearchParams, plan_direct,
    plan_grid,
};
use twolink_sim::{JointControl, LogOptions, McapLog, Reference, Run, RunOptions};

use crate::figures::{self, CSpaceFigure, QueryMarks, WorkspaceFigure, WsQuery, thin};
use crate::log_scene::LogSceneParts;
use crate::output::{Staging, write_npy_u8, write_trajectory_csv};
use crate::query::{Goal, Query, describe_config};
use crate::scene::cspace_error_for;
use crate::summary::{
    CSpaceSummary, QuerySummary, RoadmapStats, RoadmapSummary, RunSummary, Summary, Timing, TrajectorySummary,
};
use crate::{Error, Result, Scene};

/// What to produce. Build with `..Options::default()`.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Run each found path on the plant and write `run_<k>.mcap` (default true).
    pub simulate: bool,
    /// Draw the figures (default true).
    pub figures: bool,
    /// Also write each figure as SVG (default true).
    pub svg: bool,
    /// Use this saved roadmap (a `roadmap.json` of an earlier run of the same scene) instead of
    /// building one (default none).
    pub roadmap: Option<PathBuf>,
}

impl Default for Options {
    fn default() -> Self {
        Self { simulate: true, figures: true, svg: true, roadmap: None }
    }
}

/// The stages, in order, as [`Progress`] names them.
pub const STAGES: [&str; 6] = ["cspace", "roadmap", "queries", "simulation", "figures", "write"];

/// Hears about the pipeline's progress (the binary shows it with indicatif). Every method has an
/// empty default; `()` ignores everything.
pub trait Progress {
    /// A stage starts; `total` is its number of steps, if known.
    fn start(&mut self, _stage: &str, _total: Option<u64>) {}
    /// One step of the current stage is done; `what` says which.
    fn step(&mut self, _what: &str) {}
    /// The current stage is done.
    fn finish(&mut self, _stage: &str) {}
}

impl Progress for () {}

/// Everything a run computed, in memory: the `summary.json` document (its `files` empty until
/// [`write_outputs`]) and what the files are written from.
#[derive(Debug)]
pub struct Planned {
    /// The document, complete but for `files` and the `write` and `figures` times.
    pub summary: Summary,
    /// The C-space grid.
    pub cspace: CSpace,
    /// The roadmap the queries were answered on (`None` for `method = "grid"` and `"direct"`
    /// without a `--roadmap` file: those build none).
    pub roadmap: Option<Roadmap>,
    /// Per query, in the scene's order (as `summary.queries`).
    pub queries: Vec<QueryOutcome>,
}

/// What one query came to, beyond its summary entry.
#[derive(Debug)]
pub struct QueryOutcome {
    /// The goal and the path, or why there is none.
    pub answer: Answer,
    /// The timed reference and its run, when a path was found.
    pub followed: Option<Followed>,
}

/// A found path, timed and (with [`Options::simulate`]) run.
#[derive(Debug)]
pub struct Followed {
    /// The timed reference.
    pub trajectory: Trajectory,
    /// Its samples (the rows of `trajectory_<k>.csv`).
    pub table: Table,
    /// The inverse-dynamics torque along the table.
    pub torque: TorqueProfile,
    /// The closed-loop run, if simulated.
    pub run: Option<Run>,
}

/// One query's answer: the goal configuration it resolved to (if any) and the path or why there
/// is none.
#[derive(Debug)]
pub struct Answer {
    /// The goal configuration (for an XY goal: the IK solution used).
    pub goal: Option<JointPos>,
    /// The collision-free path, or why there is none.
    pub path: std::result::Result<PathPlan, Unsolved>,
    /// The answer needed the C-space grid although the query has no roadmap (the grid planner,
    /// or the cold planner's fallback to it): its `plan_ms` counts the C-space build.
    pub used_cspace: bool,
}

/// Why a query has no path. Displays as the summary's `reason`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Unsolved {
    /// The XY goal is outside the workspace (or the asked elbow branch cannot reach it).
    #[error("the goal is unreachable: {0}")]
    Unreachable(twolink_kin::Error),
    /// Every valid IK solution of the XY goal is in collision.
    #[error("{}", goal_in_collision(*point, solutions))]
    GoalInCollision {
        /// The tip goal, metres.
        point: Point2,
        /// Each valid IK solution and its first contact (`None`: free, but too close to an
        /// obstacle for a certified cell).
        solutions: Vec<(JointPos, Option<Contact>)>,
    },
    /// prm found no path (or the given path is not free).
    #[error(transparent)]
    NoPath(NoPath),
}

fn goal_in_collision(p: Point2, solutions: &[(JointPos, Option<Contact>)]) -> String {
    let why: Vec<String> = solutions
        .iter()
        .map(|(g, contact)| match contact {
            Some(c) => format!("at {} {c}", describe_config(*g)),
            None => format!("{} is beyond the joint limits", describe_config(*g)),
        })
        .collect();
    format!(
        "the goal ({:.4}, {:.4}) m is in collision for every valid IK solution: {}",
        p.x,
        p.y,
        why.join("; ")
    )
}

/// Runs `scene` and writes its outputs into `out_dir` (created if needed). Files are staged in a
/// temporary folder inside `out_dir` and moved to their final names only at the end: on error
/// nothing is left under a final name.
///
/// # Errors
/// [`Error::OutputDir`] if `out_dir` is unusable, [`Error::Scene`] for a C-space grid too large
/// for the resolution, [`Error::Roadmap`] for an unusable `--roadmap` file, [`Error::Write`],
/// [`Error::SaveRoadmap`], [`Error::Figure`], [`Error::Sim`] or [`Error::Trajectory`] when a
/// stage fails. An unsolvable query is not an error: its summary entry says `found: false` and
/// why.
pub fn plan(
    scene: &Scene,
    out_dir: &Path,
    options: &Options,
    progress: &mut dyn Progress,
) -> Result<Summary> {
    let t_total = Instant::now();
    let mut staging = Staging::new(out_dir)?;
    // the scene as the run logs draw it (obstacles, C-space image, scene file), made once
    let mut log_scene: Option<LogSceneParts> = None;
    let planned = compute_with(scene, options, progress, &mut |k, cspace, planned_path| {
        let parts = log_scene.get_or_insert_with(|| LogSceneParts::new(scene, cspace));
        let file = staging.path(&format!("run_{k}.mcap"));
        McapLog::create_with_scene(
            &file,
            &scene.arm,
            &parts.with_path(&planned_path.waypoints),
            &LogOptions::default(),
        )
        .map(Some)
        .map_err(|error| Error::Sim { query: k, error })
    })?;
    let mut planned = planned;
    // the output folder's creation counts too
    planned.summary.timing_ms.total = scene.load_ms + ms(t_total);
    write_outputs(scene, &planned, options, staging, progress)
}

/// Runs every stage of `scene` but the outputs, in memory: no file is written, no run is
/// logged. The returned [`Planned::summary`] is the `summary.json` document [`plan`] would
/// write, with `files` empty.
///
/// # Errors
/// As [`plan`], but for the output folder and the files.
pub fn compute(scene: &Scene, options: &Options, progress: &mut dyn Progress) -> Result<Planned> {
    compute_with(scene, options, progress, &mut |_, _, _| Ok(None))
}

/// Opens the MCAP log of query `k`'s run along its planned path, or says none.
type LogFor<'a> = dyn FnMut(usize, &CSpace, &PathPlan) -> Result<Option<McapLog>> + 'a;

/// The stages up to the runs; `log_for(k, cspace, path)` opens the MCAP log of query `k`'s run
/// along its planned `path` (or says none).
fn compute_with(
    scene: &Scene,
    options: &Options,
    progress: &mut dyn Progress,
    log_for: &mut LogFor<'_>,
) -> Result<Planned> {
    let t_total = Instant::now();
    let mut timing = Timing { scene: scene.load_ms, ..Timing::default() };

    progress.start("cspace", None);
    let t = Instant::now();
    let cspace = build_cspace(scene)?;
    timing.cspace = ms(t);
    progress.finish("cspace");

    progress.start("roadmap", None);
    let t = Instant::now();
    // `method = "grid"` and `"direct"` use no roadmap: none is built (nor written), unless one
    // is given with --roadmap
    let mut roadmap = match options.roadmap.as_deref() {
        None if !uses_roadmap(&scene.search) => None,
        file => Some(build_roadmap(scene, &cspace, file)?),
    };
    timing.roadmap = ms(t);
    progress.finish("roadmap");

    let answers = answer_all(scene, &cspace, roadmap.as_mut(), timing.cspace, &mut timing, progress);
    let (summaries, queries) =
        follow_all(scene, &cspace, answers, options.simulate, &mut timing, progress, log_for)?;
    timing.total = scene.load_ms + ms(t_total);
    let loaded_from = options.roadmap.as_ref().map(|p| p.display().to_string());
    let summary = summary_of(scene, &cspace, roadmap.as_ref(), loaded_from, summaries, timing);
    Ok(Planned { summary, cspace, roadmap, queries })
}

/// Stage 3: every query of `scene` answered in order (on `roadmap` when the method uses one), with
/// its summary entry; a query that needed the C-space is charged `cspace_ms` for it.
pub(crate) fn answer_all(
    scene: &Scene,
    cspace: &CSpace,
    mut roadmap: Option<&mut Roadmap>,
    cspace_ms: f64,
    timing: &mut Timing,
    progress: &mut dyn Progress,
) -> Vec<(QuerySummary, Answer)> {
    progress.start("queries", Some(scene.queries.len() as u64));
    let mut rng = scene.spec.roadmap.query_rng();
    let mut answers = Vec::with_capacity(scene.queries.len());
    for (k, q) in scene.queries.iter().enumerate() {
        let t = Instant::now();
        let answer = answer_query(scene, cspace, roadmap.as_deref_mut(), &mut rng, q);
        // a query without a roadmap counts what it needed from the scene on: the grid planner
        // (and the cold planner's fallback) the C-space build
        let plan_ms = ms(t) + if answer.used_cspace { cspace_ms } else { 0.0 };
        timing.queries += plan_ms;
        answers.push((query_summary(k, q, &answer, plan_ms), answer));
        progress.step(&q.label(k));
    }
    progress.finish("queries");
    answers
}

/// Stages 4 and 5: every found path timed and, with `simulate_runs`, run on the scene's plant
/// (`log_for` opens each run's log, or says none).
///
/// # Errors
/// [`Error::Trajectory`] or [`Error::Sim`] when a stage fails.
pub(crate) fn follow_all(
    scene: &Scene,
    cspace: &CSpace,
    answers: Vec<(QuerySummary, Answer)>,
    simulate_runs: bool,
    timing: &mut Timing,
    progress: &mut dyn Progress,
    log_for: &mut LogFor<'_>,
) -> Result<(Vec<QuerySummary>, Vec<QueryOutcome>)> {
    let checker = cspace.checker();
    let found = answers.iter().filter(|(_, a)| a.path.is_ok()).count();
    progress.start("simulation", simulate_runs.then_some(found as u64));
    let mut summaries = Vec::with_capacity(answers.len());
    let mut queries = Vec::with_capacity(answers.len());
    for (k, (mut s, answer)) in answers.into_iter().enumerate() {
        let followed = match &answer.path {
            Err(_) => None,
            Ok(path) => {
                let t = Instant::now();
                let (timed, traj_summary) = time_path(scene, cspace, k, path)?;
                s.trajectory = Some(traj_summary);
                timing.trajectory += ms(t);
                let run = if simulate_runs {
                    let t = Instant::now();
                    let run = simulate(scene, k, &timed.trajectory, log_for(k, cspace, path)?)?;
                    s.run = Some(run_summary(scene, checker, &run));
                    timing.simulation += ms(t);
                    progress.step(&scene.queries[k].label(k));
                    Some(run)
                } else {
                    None
                };
                Some(Followed { run, ..timed })
            }
        };
        summaries.push(s);
        queries.push(QueryOutcome { answer, followed });
    }
    progress.finish("simulation");
    Ok((summaries, queries))
}

/// The `summary.json` document of a computed scene (`files` empty).
pub(crate) fn summary_of(
    scene: &Scene,
    cspace: &CSpace,
    roadmap: Option<&Roadmap>,
    loaded_from: Option<String>,
    queries: Vec<QuerySummary>,
    timing: Timing,
) -> Summary {
    Summary {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene_name: scene.spec.name.clone(),
        scene_path: scene.path.display().to_string(),
        cspace: cspace_summary(scene, cspace),
        roadmap: RoadmapSummary { stats: roadmap_stats(&scene.spec.roadmap, roadmap), loaded_from },
        queries,
        timing_ms: timing,
        files: Vec::new(),
    }
}

/// Stage 1: the C-space grid of the scene's arm and obstacles.
///
/// # Errors
/// [`Error::Scene`] (located at `[cspace]`) for a grid too large for the resolution.
pub fn build_cspace(scene: &Scene) -> Result<CSpace> {
    CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).map_err(|e| cspace_error_for(scene, &e))
}

/// Stage 2: the roadmap, built with the scene's `[roadmap]` table or loaded from `file` (a
/// `roadmap.json` of an earlier run of the same scene).
///
/// # Errors
/// [`Error::Roadmap`] for an unusable file, [`Error::Planner`] if prm rejects the parameters.
pub fn build_roadmap(scene: &Scene, cspace: &CSpace, file: Option<&Path>) -> Result<Roadmap> {
    let spec = &scene.spec.roadmap;
    match file {
        Some(file) => {
            Roadmap::load(file, cspace).map_err(|error| Error::Roadmap { path: file.to_path_buf(), error })
        }
        None => spec
            .params()
            .and_then(|params| Roadmap::build(cspace, &params, &mut spec.rng()))
            .map_err(|error| Error::Planner { error }),
    }
}

/// The summary's roadmap statistics: prm's counts and the scene's parameters.
fn roadmap_stats(spec: &RoadmapSpec, roadmap: Option<&Roadmap>) -> RoadmapStats {
    RoadmapStats {
        counts: roadmap.map(|r| *r.stats()).unwrap_or_default(),
        seed: spec.seed,
        neighbors: spec.neighbors,
        connection: spec.connection,
    }
}

fn cspace_summary(scene: &Scene, cspace: &CSpace) -> CSpaceSummary {
    CSpaceSummary {
        resolution_deg: scene.spec.cspace.resolution_deg,
        shape: cspace.shape(),
        free_fraction: cspace.free_fraction(),
        collision: scene.cspace.collision,
        certified: scene.cspace.certified,
        margin_m: scene.cspace.margin_m,
        obstacles: scene.obstacles.len(),
        fingerprint: format!("{:016x}", cspace.fingerprint()),
    }
}

/// True when the scene's search uses a roadmap: `method = "astar"` or `"random-walk"`, not
/// `"grid"` or `"direct"`.
pub fn uses_roadmap(search: &SearchParams) -> bool {
    !matches!(search.method, Method::Grid | Method::Direct)
}

/// Stage 3, per query: resolves the goal (IK for an XY goal) and plans to it on the roadmap, or
/// without one for `method = "grid"` and `"direct"` (`plan_cold`), or checks a hand-given path.
pub fn answer_query(
    scene: &Scene,
    cspace: &CSpace,
    roadmap: Option<&mut Roadmap>,
    rng: &mut ChaCha8Rng,
    q: &Query,
) -> Answer {
    let search = &scene.search;
    let mut used_cspace = false;
    let mut roadmap = roadmap;
    let mut plan_to = |goal: JointPos| -> std::result::Result<PathPlan, Unsolved> {
        match roadmap.as_deref_mut() {
            Some(rm) if uses_roadmap(search) => {
                rm.query(cspace, q.start, goal, search, rng).map_err(Unsolved::NoPath)
            }
            _ => {
                let (path, grid) = plan_cold(scene, cspace, q.start, goal);
                used_cspace = grid;
                path.map_err(Unsolved::NoPath)
            }
        }
    };
    let (goal, path) = match &q.goal {
        Goal::Joint(g) => (Some(*g), plan_to(*g)),
        Goal::Waypoints(w) => {
            let mut all = Vec::with_capacity(w.len() + 1);
            all.push(q.start);
            all.extend_from_slice(w);
            (w.last().copied(), PathPlan::check(cspace, all).map_err(Unsolved::NoPath))
        }
        Goal::Xy { point, elbow } => match resolve_xy(scene, cspace, q.start, *point, *elbow) {
            Ok(g) => (Some(g), plan_to(g)),
            Err(reason) => (None, Err(reason)),
        },
    };
    Answer { goal, path, used_cspace }
}

/// Plans one query without a roadmap (`method = "grid"` or `"direct"`); the flag says whether
/// the answer needed the C-space grid (the grid planner, or the cold planner's fallback to it).
pub fn plan_cold(
    scene: &Scene,
    cspace: &CSpace,
    start: JointPos,
    goal: JointPos,
) -> (std::result::Result<PathPlan, NoPath>, bool) {
    let search = &scene.search;
    let metric = scene.spec.roadmap.params().map(|p| p.metric).unwrap_or_default();
    if search.method == Method::Direct {
        let dp = DirectParams {
            seed: scene.spec.roadmap.seed,
            cost: search.cost,
            shortcut: search.shortcut,
            metric,
            ..DirectParams::default()
        };
        // the exact checks from the scene alone (no grid); built per query, counted in its time
        // (the scene's [cspace] table was validated with the scene, so this cannot fail here;
        // should it, the grid planner answers)
        if let Ok(space) = ExactSpace::new(&scene.arm, &scene.obstacles, &scene.cspace) {
            match plan_direct(&space, start, goal, &dp) {
                Err(e) => return (Err(e), false),
                Ok(Direct { path: Some(p), .. }) => return (Ok(p), false),
                Ok(Direct { path: None, .. }) => {}
            }
        }
    }
    (plan_grid(cspace, &metric, start, goal, search), true)
}

/// The goal configuration of an XY goal: the asked elbow branch, or else the valid,
/// collision-free IK solution closest to the start (joint-space distance with the roadmap's
/// joint weights).
fn resolve_xy(
    scene: &Scene,
    cspace: &CSpace,
    start: JointPos,
    point: Point2,
    elbow: Option<Elbow>,
) -> std::result::Result<JointPos, Unsolved> {
    let arm = &scene.arm;
    if let Some(e) = elbow {
        return arm.ik_elbow(point, e).map_err(Unsolved::Unreachable);
    }
    let valid = arm.ik_valid(point).map_err(Unsolved::Unreachable)?;
    // the roadmap's joint weights (validated with the scene), as the planner measures distance
    let metric = scene.spec.roadmap.params().map(|p| p.metric).unwrap_or_default();
    let best = valid
        .iter()
        .copied()
        // judged exactly, as the planner judges a goal (its grid cell does not matter)
        .filter(|g| cspace.is_free_exact(*g))
        .min_by(|a, b| metric.distance(start, *a).total_cmp(&metric.distance(start, *b)));
    best.ok_or_else(|| Unsolved::GoalInCollision {
        point,
        solutions: valid.iter().map(|g| (*g, cspace.contacts_exact(*g).into_iter().next())).collect(),
    })
}

/// Stage 4, per query: its `summary.json` entry from the answer (trajectory and run are added by
/// the later stages).
pub fn query_summary(k: usize, q: &Query, answer: &Answer, plan_ms: f64) -> QuerySummary {
    let path = answer.path.as_ref().ok();
    QuerySummary {
        index: k,
        name: q.name.clone(),
        kind: q.kind(),
        start_rad: q.start.to_array(),
        goal_rad: answer.goal.map(JointPos::to_array),
        goal_xy_m: match q.goal {
            Goal::Xy { point, .. } => Some([point.x, point.y]),
            _ => None,
        },
        found: path.is_some(),
        source: path.map(|p| p.source),
        waypoints_rad: path.map(|p| p.waypoints.iter().map(|w| w.to_array()).collect()).unwrap_or_default(),
        joint_length_rad: path.map_or(0.0, |p| p.joint_length_rad),
        tip_length_m: path.map_or(0.0, |p| p.tip_length_m),
        reason: answer.path.as_ref().err().map(ToString::to_string),
        plan_ms,
        trajectory: None,
        run: None,
    }
}

/// Stage 5, per found path: the timed reference (ctrl's `[trajectory]`), its table and
/// inverse-dynamics torque, and their summary (limits, peaks, clearance along the samples).
///
/// # Errors
/// [`Error::Trajectory`] if ctrl cannot time the path.
pub fn time_path(
    scene: &Scene,
    cspace: &CSpace,
    k: usize,
    path: &PathPlan,
) -> Result<(Followed, TrajectorySummary)> {
    let checker = cspace.checker();
    // a query whose start and goal coincide is answered by one waypoint; ctrl times paths of two
    // or more, so the reference holds that pose
    let timed = match path.waypoints[..] {
        [q] => vec![q, q],
        _ => path.waypoints.clone(),
    };
    // smooth timing: every blend certified free, corners tightened where needed
    let (trajectory, sweep) = crate::sweep_check::certified_trajectory(
        &timed,
        &scene.spec.trajectory,
        &scene.arm,
        cspace,
        &scene.obstacles,
    )
    .map_err(|error| Error::Trajectory { query: k, error })?;
    let table = trajectory.table();
    let torque = TorqueProfile::from_table(&scene.arm, &table);
    let limit_violation =
        table.check(scene.arm.limits(), trajectory.motion_limits()).err().map(|e| e.to_string());
    let peaks = table.peaks();
    let reference_path: Vec<JointPos> = table.rows().iter().map(|r| r.q).collect();
    let clearance = min_clearance(checker, &reference_path, 1.0 / table.rate_hz());
    let summary = TrajectorySummary {
        duration_s: trajectory.duration_s(),
        motion_end_s: trajectory.motion_end_s(),
        segment_durations_s: trajectory.segment_durations_s(),
        samples: table.len(),
        peak_velocity_rad_s: peaks.velocity_rad_s,
        peak_acceleration_rad_s2: peaks.acceleration_rad_s2,
        peak_torque_nm: torque.peak_nm,
        min_clearance_m: clearance.map(|c| c.0),
        limit_violation,
        corner_scale: (scene.spec.trajectory.timing == twolink_ctrl::Timing::Smooth)
            .then_some(sweep.corner_scale),
    };
    Ok((Followed { trajectory, table, torque, run: None }, summary))
}

/// Stage 6, per timed path: the closed-loop run on the scene's plant with the scene's
/// controller; with `log`, every step is written to it and the log is finished.
///
/// # Errors
/// [`Error::Sim`] if the run or its log fails.
pub fn simulate(scene: &Scene, k: usize, traj: &Trajectory, log: Option<McapLog>) -> Result<Run> {
    let sim_err = |error| Error::Sim { query: k, error };
    let opts = RunOptions {
        // a `limits` reference that does not move lasts 0 s: run it for one step
        duration_s: traj.duration_s().max(scene.plant.step_s),
        feedforward: scene.spec.control.feedforward,
        output_gain: scene.output_gain,
        start: None,
    };
    let joints = [JointControl::Pid(scene.control[0]), JointControl::Pid(scene.control[1])];
    let reference = Reference::Trajectory(traj.clone());
    let mut log = log;
    let run = twolink_sim::run(&scene.arm, &scene.plant, &reference, joints, &opts, log.as_mut())
        .map_err(sim_err)?;
    if let Some(log) = log {
        log.finish().map_err(sim_err)?;
    }
    Ok(run)
}

/// The summary of a run: tracking errors, clearance of the measured motion (cspace's exact
/// checker on the encoder readings), saturation.
pub fn run_summary(scene: &Scene, checker: &Checker, run: &Run) -> RunSummary {
    let clearance = min_clearance(checker, &run.measured_path(), scene.plant.step_s);
    let errors = run.tracking_errors(&scene.arm);
    let last = run.samples.last();
    let n = run.samples.len().max(1) as f64;
    let sat = |j: usize| run.samples.iter().filter(|x| x.feedback[j].saturated).count() as f64 / n;
    RunSummary {
        plant: scene.spec.plant.preset,
        duration_s: last.map_or(0.0, |x| x.t_s),
        max_abs_error_rad: errors.max_abs_rad,
        rms_error_rad: errors.rms_rad,
        max_tip_error_m: errors.max_tip_m,
        final_error_rad: last.map_or([0.0; 2], |x| (x.reference.q - x.q).to_array()),
        min_clearance_m: clearance.map(|c| c.0),
        min_clearance_t_s: clearance.map(|c| c.1),
        collided: clearance.is_some_and(|c| c.0 <= 0.0),
        saturated_fraction: [sat(0), sat(1)],
    }
}

/// Stage 7: writes `cspace.npy`, `roadmap.json`, the CSVs, the figures (with
/// [`Options::figures`]) and `summary.json` into `staging` (beside the MCAP logs the runs wrote
/// there) and commits them; returns the summary with `files` and the times filled in.
///
/// # Errors
/// [`Error::Write`], [`Error::SaveRoadmap`] or [`Error::Figure`].
pub fn write_outputs(
    scene: &Scene,
    planned: &Planned,
    options: &Options,
    mut staging: Staging,
    progress: &mut dyn Progress,
) -> Result<Summary> {
    let t_outputs = Instant::now();
    let mut summary = planned.summary.clone();
    if options.figures {
        let t = Instant::now();
        draw_figures(scene, planned, options.svg, &mut staging, progress)?;
        summary.timing_ms.figures = ms(t);
    }

    progress.start("write", None);
    let t = Instant::now();
    let [n1, n2] = planned.cspace.shape();
    write_file(&mut staging, "cspace.npy", |w| write_npy_u8(w, n1, n2, &planned.cspace.to_u8()))?;
    if let Some(roadmap) = &planned.roadmap {
        let roadmap_file = staging.path("roadmap.json");
        roadmap
            .save(&roadmap_file)
            .map_err(|error| Error::SaveRoadmap { path: staging.final_path("roadmap.json"), error })?;
    }
    for (k, q) in planned.queries.iter().enumerate() {
        if let Some(f) = &q.followed {
            write_file(&mut staging, &format!("trajectory_{k}.csv"), |w| match &f.run {
                Some(run) => write_trajectory_csv(w, &f.table, Some(run), scene.plant.step_s),
                None => f.table.write_csv(w),
            })?;
        }
    }
    let mut files = staging.names();
    files.push("summary.json".into());
    files.sort();
    summary.files = files;
    summary.timing_ms.write = ms(t);
    summary.timing_ms.total += ms(t_outputs);
    write_file(&mut staging, "summary.json", |mut w| {
        serde_json::to_writer_pretty(&mut w, &summary)?;
        w.flush()
    })?;
    staging.commit()?;
    progress.finish("write");
    Ok(summary)
}

/// Writes one staged file with `write`.
fn write_file<F>(staging: &mut Staging, name: &str, write: F) -> Result<()>
where
    F: FnOnce(std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
{
    let w = staging.create(name)?;
    let path = staging.path(name);
    write(w).map_err(|error| Error::Write { path, error })
}

/// The figures: `cspace`, `workspace`, and per found query `tracking_<k>` (when run) and
/// `torque_<k>`.
fn draw_figures(
    scene: &Scene,
    planned: &Planned,
    svg: bool,
    staging: &mut Staging,
    progress: &mut dyn Progress,
) -> Result<()> {
    let followed: Vec<(usize, &Followed)> =
        planned.queries.iter().enumerate().filter_map(|(k, q)| q.followed.as_ref().map(|f| (k, f))).collect();
    progress.start("figures", Some(2 + 2 * followed.len() as u64));
    let title = scene.spec.name.clone().unwrap_or_else(|| scene.path.display().to_string());
    let marks = planned
        .queries
        .iter()
        .zip(&scene.queries)
        .enumerate()
        .map(|(k, (o, q))| QueryMarks {
            index: k,
            start: q.start,
            goal: o.answer.goal,
            path: o.answer.path.as_ref().ok().map(|p| p.waypoints.clone()),
        })
        .collect();
    let cspace_figure = CSpaceFigure {
        cspace: &planned.cspace,
        nodes: planned.roadmap.as_ref().map_or(&[], |r| r.nodes()),
        edges: planned.roadmap.as_ref().map_or(&[], |r| r.edges()),
        queries: marks,
        title: format!(
            "C-space ({}, {}°): {title}",
            scene.cspace.collision.as_str(),
            twolink_kin::fmt_deg(planned.cspace.resolution_rad())
        ),
    };
    figures::render(staging, "cspace", &cspace_figure, svg)?;
    progress.step("cspace.png");
    let ws_queries = followed
        .iter()
        .map(|&(k, f)| {
            let reference: Vec<JointPos> = f.table.rows().iter().map(|r| r.q).collect();
            WsQuery {
                index: k,
                waypoints: planned.queries[k]
                    .answer
                    .path
                    .as_ref()
                    .map(|p| p.waypoints.clone())
                    .unwrap_or_default(),
                reference_tip: thin(&reference, 2000).iter().map(|q| scene.arm.tip(*q)).collect(),
                measured_tip: f
                    .run
                    .as_ref()
                    .map(|r| thin(&r.samples, 2000).iter().map(|x| x.tip_m).collect()),
                goal_xy: planned.summary.queries[k].goal_xy_m.map(|[x, y]| Point2::new(x, y)),
            }
        })
        .collect();
    let workspace_figure = WorkspaceFigure {
        arm: &scene.arm,
        obstacles: &scene.obstacles,
        queries: ws_queries,
        title: format!("Workspace: {title}"),
    };
    figures::render(staging, "workspace", &workspace_figure, svg)?;
    progress.step("workspace.png");
    let plant = twolink_kin::name::serde_name(&scene.spec.plant.preset);
    for (k, f) in followed {
        if let Some(run) = &f.run {
            figures::render(staging, &format!("tracking_{k}"), &figures::tracking(k, plant, run), svg)?;
        }
        progress.step(&format!("tracking_{k}.png"));
        figures::render(
            staging,
            &format!("torque_{k}"),
            &figures::torque(k, &f.torque, f.run.as_ref()),
            svg,
        )?;
        progress.step(&format!("torque_{k}.png"));
    }
    progress.finish("figures");
    Ok(())
}

/// Loads the scene file and runs it with the default [`Options`], without progress: what the
/// Python binding's `plan(scene_path, out_dir)` does.
///
/// # Errors
/// As [`Scene::from_toml`] and [`plan`].
pub fn plan_file(scene_path: impl AsRef<Path>, out_dir: impl AsRef<Path>) -> Result<Summary> {
    let scene = Scene::from_toml(scene_path)?;
    plan(&scene, out_dir.as_ref(), &Options::default(), &mut ())
}

/// The first query's path of `scene` timed as [`plan`] times it (smooth blends certified), if it
/// has one; for `plan tune`'s tracking check.
pub(crate) fn first_path_trajectory(scene: &Scene) -> Option<Trajectory> {
    let q = scene.queries.first()?;
    let cspace = build_cspace(scene).ok()?;
    let mut roadmap =
        if uses_roadmap(&scene.search) { Some(build_roadmap(scene, &cspace, None).ok()?) } else { None };
    let mut rng = scene.spec.roadmap.query_rng();
    let path = answer_query(scene, &cspace, roadmap.as_mut(), &mut rng, q).path.ok()?;
    time_path(scene, &cspace, 0, &path).ok().map(|(f, _)| f.trajectory)
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// The smallest clearance along a sampled motion and when it happened (`None` without workspace
/// obstacles or samples).
fn min_clearance(checker: &Checker, path: &[JointPos], dt_s: f64) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for (k, q) in path.iter().enumerate() {
        let c = checker.clearance(*q);
        if c.is_finite() && best.is_none_or(|b| c < b.0) {
            best = Some((c, k as f64 * dt_s));
        }
    }
    best
}

mod memory;
pub use memory::{Prepared, Replanned, replan};
