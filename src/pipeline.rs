//! The pipeline: scene → C-space → roadmap → each query (XY goals through IK, hand-given paths
//! checked) → trajectory → closed-loop run on the scene's plant → outputs in a staged folder.
//! [`plan`] is the one entry point (the `plan` binary and the Python binding call it); it
//! returns the [`Summary`] it also writes as `summary.json`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use twolink_cspace::{CSpace, Checker};
use twolink_ctrl::{TorqueProfile, Trajectory};
use twolink_kin::{JointPos, Point2};
use twolink_sim::{JointControl, LogOptions, McapLog, Reference, Run, RunOptions};

use crate::figures::{self, CSpaceFigure, Line, Panel, Panels, QueryMarks, WorkspaceFigure, WsQuery, thin};
use crate::output::{Staging, write_npy_u8, write_trajectory_csv};
use crate::planner::{self, Path as PlannedPath, Roadmap};
use crate::query::{Goal, Query, describe_config};
use crate::scene::cspace_error_for;
use crate::summary::{
    CSpaceSummary, QuerySummary, RoadmapSummary, RunSummary, Summary, Timing, TrajectorySummary,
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

/// Runs `scene` and writes its outputs into `out_dir` (created if needed). Files are staged in a
/// temporary folder inside `out_dir` and moved to their final names only at the end: on error
/// nothing is left under a final name.
///
/// # Errors
/// [`Error::OutputDir`] if `out_dir` is unusable, [`Error::Scene`] for a C-space grid too large
/// for the resolution, [`Error::Write`], [`Error::Figure`], [`Error::Sim`] or
/// [`Error::Trajectory`] when a stage fails. An unsolvable query is not an error: its summary
/// entry says `found: false` and why.
pub fn plan(
    scene: &Scene,
    out_dir: &Path,
    options: &Options,
    progress: &mut dyn Progress,
) -> Result<Summary> {
    let t_total = Instant::now();
    let mut staging = Staging::new(out_dir)?;
    let mut timing = Timing { scene: scene.load_ms, ..Timing::default() };

    progress.start("cspace", None);
    let t = Instant::now();
    let cspace = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace)
        .map_err(|e| cspace_error_for(scene, &e))?;
    timing.cspace = ms(t);
    progress.finish("cspace");

    let t = Instant::now();
    let [n1, n2] = cspace.shape();
    {
        let w = staging.create("cspace.npy")?;
        let path = staging.path("cspace.npy");
        write_npy_u8(w, n1, n2, &cspace.to_u8()).map_err(|error| Error::Write { path, error })?;
    }
    timing.write += ms(t);

    progress.start("roadmap", None);
    let t = Instant::now();
    let mut roadmap = match &options.roadmap {
        Some(file) => planner::load(file, &cspace, &scene.spec.roadmap)
            .map_err(|e| Error::Roadmap { path: file.clone(), problem: e.to_string() })?,
        None => planner::build(&cspace, &scene.spec.roadmap)
            .map_err(|e| Error::Planner { problem: e.to_string() })?,
    };
    timing.roadmap = ms(t);
    progress.finish("roadmap");
    let t = Instant::now();
    let roadmap_file = staging.path("roadmap.json");
    planner::save(&roadmap, &roadmap_file).map_err(|e| Error::Write {
        path: out_dir.join("roadmap.json"),
        error: std::io::Error::other(e.to_string()),
    })?;
    timing.write += ms(t);

    progress.start("queries", Some(scene.queries.len() as u64));
    let mut results = Vec::with_capacity(scene.queries.len());
    for (k, q) in scene.queries.iter().enumerate() {
        let t = Instant::now();
        let answer = answer_query(scene, &cspace, &mut roadmap, q);
        let plan_ms = ms(t);
        timing.queries += plan_ms;
        results.push((answer, plan_ms));
        progress.step(&q.label(k));
    }
    progress.finish("queries");

    let checker = cspace.checker();
    let mut summaries = Vec::with_capacity(results.len());
    let mut ws_queries = Vec::new();
    let mut marks = Vec::new();
    let sims = results.iter().filter(|(a, _)| a.path.is_ok()).count();
    progress.start("simulation", options.simulate.then_some(sims as u64));
    let mut per_query_figs = Vec::new();
    for (k, ((answer, plan_ms), q)) in results.into_iter().zip(&scene.queries).enumerate() {
        let mut s = QuerySummary {
            index: k,
            name: q.name.clone(),
            kind: q.kind().to_string(),
            start_rad: q.start.to_array(),
            goal_rad: answer.goal.map(JointPos::to_array),
            goal_xy_m: match q.goal {
                Goal::Xy { point, .. } => Some([point.x, point.y]),
                _ => None,
            },
            found: false,
            source: None,
            waypoints_rad: Vec::new(),
            joint_length_rad: 0.0,
            tip_length_m: 0.0,
            reason: None,
            plan_ms,
            trajectory: None,
            run: None,
        };
        let mut mark = QueryMarks { index: k, start: q.start, goal: answer.goal, path: None };
        match answer.path {
            Err(reason) => s.reason = Some(reason),
            Ok(path) => {
                s.found = true;
                s.source = serde_json::to_value(path.source).ok().and_then(|v| v.as_str().map(str::to_owned));
                s.waypoints_rad = path.waypoints.iter().map(|w| w.to_array()).collect();
                s.joint_length_rad = path.joint_length_rad;
                s.tip_length_m = path.tip_length_m;
                mark.path = Some(path.waypoints.clone());

                let t = Instant::now();
                // a query whose start and goal coincide is answered by one waypoint; ctrl times
                // paths of two or more, so the reference holds that pose
                let timed = match path.waypoints[..] {
                    [q] => vec![q, q],
                    _ => path.waypoints.clone(),
                };
                // smooth timing: every blend certified free, corners tightened where needed
                let (traj, sweep) = crate::sweep_check::certified_trajectory(
                    &timed,
                    &scene.spec.trajectory,
                    &scene.arm,
                    &cspace,
                    &scene.obstacles,
                )
                .map_err(|error| Error::Trajectory { query: k, error })?;
                let table = traj.table();
                let torque = TorqueProfile::from_table(&scene.arm, &table);
                let limit_violation =
                    table.check(scene.arm.limits(), traj.motion_limits()).err().map(|e| e.to_string());
                let peaks = table.peaks();
                let reference_path: Vec<JointPos> = table.rows().iter().map(|r| r.q).collect();
                let (ref_clear, _) = min_clearance(checker, &reference_path, 1.0 / table.rate_hz());
                s.trajectory = Some(TrajectorySummary {
                    duration_s: traj.duration_s(),
                    motion_end_s: traj.motion_end_s(),
                    segment_durations_s: traj.segment_durations_s(),
                    samples: table.len(),
                    peak_velocity_rad_s: peaks.velocity_rad_s,
                    peak_acceleration_rad_s2: peaks.acceleration_rad_s2,
                    peak_torque_nm: torque.peak_nm,
                    min_clearance_m: ref_clear.map(|c| c.0),
                    limit_violation,
                    corner_scale: (scene.spec.trajectory.timing == twolink_ctrl::Timing::Smooth)
                        .then_some(sweep.corner_scale),
                });
                timing.trajectory += ms(t);

                let run = if options.simulate {
                    let t = Instant::now();
                    let run = simulate(scene, &mut staging, k, &traj)?;
                    let (clear, _) = min_clearance(checker, &run.measured_path(), scene.plant.step_s);
                    let errors = run.tracking_errors(&scene.arm);
                    let last = run.samples.last();
                    let n = run.samples.len().max(1) as f64;
                    let sat =
                        |j: usize| run.samples.iter().filter(|x| x.feedback[j].saturated).count() as f64 / n;
                    s.run = Some(RunSummary {
                        plant: plant_name(scene).to_string(),
                        duration_s: last.map_or(0.0, |x| x.t_s),
                        max_abs_error_rad: errors.max_abs_rad,
                        rms_error_rad: errors.rms_rad,
                        max_tip_error_m: errors.max_tip_m,
                        final_error_rad: last.map_or([0.0; 2], |x| (x.reference.q - x.q).to_array()),
                        min_clearance_m: clear.map(|c| c.0),
                        min_clearance_t_s: clear.map(|c| c.1),
                        collided: clear.is_some_and(|c| c.0 <= 0.0),
                        saturated_fraction: [sat(0), sat(1)],
                    });
                    timing.simulation += ms(t);
                    progress.step(&q.label(k));
                    Some(run)
                } else {
                    None
                };

                let t = Instant::now();
                let name = format!("trajectory_{k}.csv");
                let w = staging.create(&name)?;
                let path_csv = staging.path(&name);
                let written = match &run {
                    Some(r) => write_trajectory_csv(w, &table, Some(r), scene.plant.step_s),
                    None => table.write_csv(w),
                };
                written.map_err(|error| Error::Write { path: path_csv, error })?;
                timing.write += ms(t);

                ws_queries.push(WsQuery {
                    index: k,
                    waypoints: path.waypoints.clone(),
                    reference_tip: thin(&reference_path, 2000).iter().map(|q| scene.arm.tip(*q)).collect(),
                    measured_tip: run
                        .as_ref()
                        .map(|r| thin(&r.samples, 2000).iter().map(|x| x.tip_m).collect()),
                    goal_xy: s.goal_xy_m.map(|[x, y]| Point2::new(x, y)),
                });
                per_query_figs.push((k, torque, run));
            }
        }
        marks.push(mark);
        summaries.push(s);
    }
    progress.finish("simulation");

    if options.figures {
        progress.start("figures", Some(2 + 2 * per_query_figs.len() as u64));
        let t = Instant::now();
        let title = scene.spec.name.clone().unwrap_or_else(|| scene.path.display().to_string());
        figures::render(
            &mut staging,
            "cspace",
            &CSpaceFigure {
                cspace: &cspace,
                nodes: roadmap.prm().nodes(),
                edges: roadmap.prm().edges(),
                queries: marks,
                title: format!(
                    "C-space ({}, {}°): {title}",
                    scene.cspace.collision.as_str(),
                    cs_res_deg(&cspace)
                ),
            },
            options.svg,
        )?;
        progress.step("cspace.png");
        figures::render(
            &mut staging,
            "workspace",
            &WorkspaceFigure {
                arm: &scene.arm,
                obstacles: &scene.obstacles,
                queries: ws_queries,
                title: format!("Workspace: {title}"),
            },
            options.svg,
        )?;
        progress.step("workspace.png");
        for (k, torque, run) in &per_query_figs {
            if let Some(run) = run {
                figures::render(
                    &mut staging,
                    &format!("tracking_{k}"),
                    &tracking_figure(*k, plant_name(scene), run),
                    options.svg,
                )?;
            }
            progress.step(&format!("tracking_{k}.png"));
            figures::render(
                &mut staging,
                &format!("torque_{k}"),
                &torque_figure(*k, torque, run.as_ref()),
                options.svg,
            )?;
            progress.step(&format!("torque_{k}.png"));
        }
        timing.figures = ms(t);
        progress.finish("figures");
    }

    progress.start("write", None);
    let t = Instant::now();
    let mut files = staging.names();
    files.push("summary.json".into());
    files.sort();
    let mut summary = Summary {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene_name: scene.spec.name.clone(),
        scene_path: scene.path.display().to_string(),
        cspace: CSpaceSummary {
            resolution_deg: scene.spec.cspace.resolution_deg,
            shape: cspace.shape(),
            free_fraction: cspace.free_fraction(),
            collision: scene.cspace.collision.as_str().to_string(),
            certified: scene.cspace.certified,
            margin_m: scene.cspace.margin_m,
            obstacles: scene.obstacles.len(),
            fingerprint: format!("{:016x}", cspace.fingerprint()),
        },
        roadmap: RoadmapSummary {
            stats: roadmap.stats.clone(),
            loaded_from: options.roadmap.as_ref().map(|p| p.display().to_string()),
        },
        queries: summaries,
        timing_ms: timing,
        files,
    };
    summary.timing_ms.write += ms(t);
    summary.timing_ms.total = scene.load_ms + ms(t_total);
    let path = staging.path("summary.json");
    let w = staging.create("summary.json")?;
    serde_json::to_writer_pretty(w, &summary)
        .map_err(|e| Error::Write { path: path.clone(), error: std::io::Error::other(e) })?;
    staging.commit()?;
    progress.finish("write");
    Ok(summary)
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
    let cspace = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).ok()?;
    let mut roadmap = planner::build(&cspace, &scene.spec.roadmap).ok()?;
    let path = answer_query(scene, &cspace, &mut roadmap, q).path.ok()?;
    let timed = match path.waypoints[..] {
        [q] => vec![q, q],
        _ => path.waypoints.clone(),
    };
    crate::sweep_check::certified_trajectory(
        &timed,
        &scene.spec.trajectory,
        &scene.arm,
        &cspace,
        &scene.obstacles,
    )
    .ok()
    .map(|(t, _)| t)
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn cs_res_deg(cs: &CSpace) -> String {
    let d = cs.resolution_rad().to_degrees();
    format!("{}", (d * 1e6).round() / 1e6)
}

fn plant_name(scene: &Scene) -> &'static str {
    match scene.spec.plant.preset {
        twolink_sim::PlantPreset::Ideal => "ideal",
        twolink_sim::PlantPreset::Lab => "lab",
    }
}

/// What one query came to: the goal configuration it resolved to (if any) and the path or why
/// there is none.
struct Answer {
    goal: Option<JointPos>,
    path: std::result::Result<PlannedPath, String>,
}

fn answer_query(scene: &Scene, cspace: &CSpace, roadmap: &mut Roadmap, q: &Query) -> Answer {
    let search = &scene.search;
    match &q.goal {
        Goal::Joint(g) => {
            Answer { goal: Some(*g), path: planner::plan(roadmap, cspace, q.start, *g, search) }
        }
        Goal::Waypoints(w) => {
            let mut all = Vec::with_capacity(w.len() + 1);
            all.push(q.start);
            all.extend_from_slice(w);
            Answer { goal: w.last().copied(), path: planner::check(cspace, &all) }
        }
        Goal::Xy { point, elbow } => match resolve_xy(scene, cspace, q.start, *point, *elbow) {
            Ok(g) => Answer { goal: Some(g), path: planner::plan(roadmap, cspace, q.start, g, search) },
            Err(reason) => Answer { goal: None, path: Err(reason) },
        },
    }
}

/// The goal configuration of an XY goal: the asked elbow branch, or else the valid,
/// collision-free IK solution closest to the start (joint-space distance with the roadmap's
/// joint weights).
fn resolve_xy(
    scene: &Scene,
    cspace: &CSpace,
    start: JointPos,
    p: Point2,
    elbow: Option<twolink_kin::Elbow>,
) -> std::result::Result<JointPos, String> {
    let arm = &scene.arm;
    let unreachable = |e: twolink_kin::Error| format!("the goal is unreachable: {e}");
    if let Some(e) = elbow {
        return arm.ik_elbow(p, e).map_err(unreachable);
    }
    let valid = arm.ik_valid(p).map_err(unreachable)?;
    // the roadmap's joint weights (validated with the scene), as the planner measures distance
    let metric = scene.spec.roadmap.params().map(|p| p.metric).unwrap_or_default();
    let best = valid
        .iter()
        .copied()
        .filter(|g| cspace.is_free(*g))
        .min_by(|a, b| metric.distance(start, *a).total_cmp(&metric.distance(start, *b)));
    best.ok_or_else(|| {
        let why: Vec<String> = valid
            .iter()
            .map(|g| {
                let contacts = cspace.explain(*g);
                match contacts.first() {
                    Some(c) => format!("at {} {c}", describe_config(*g)),
                    None => {
                        format!("{} is too close to an obstacle for a certified cell", describe_config(*g))
                    }
                }
            })
            .collect();
        format!(
            "the goal ({:.4}, {:.4}) m is in collision for every valid IK solution: {}",
            p.x,
            p.y,
            why.join("; ")
        )
    })
}

/// The smallest clearance along a sampled motion and when it happened (`None` without workspace
/// obstacles or samples).
fn min_clearance(checker: &Checker, path: &[JointPos], dt_s: f64) -> (Option<(f64, f64)>, usize) {
    let mut best: Option<(f64, f64)> = None;
    for (k, q) in path.iter().enumerate() {
        let c = checker.clearance(*q);
        if c.is_finite() && best.is_none_or(|b| c < b.0) {
            best = Some((c, k as f64 * dt_s));
        }
    }
    (best, path.len())
}

fn simulate(scene: &Scene, staging: &mut Staging, k: usize, traj: &Trajectory) -> Result<Run> {
    let sim_err = |error| Error::Sim { query: k, error };
    let path: PathBuf = staging.path(&format!("run_{k}.mcap"));
    let mut log = McapLog::create(&path, &scene.arm, &LogOptions::default()).map_err(sim_err)?;
    let opts = RunOptions {
        // a `limits` reference that does not move lasts 0 s: run it for one step
        duration_s: traj.duration_s().max(scene.plant.step_s),
        feedforward: scene.spec.control.feedforward,
        output_gain: scene.output_gain,
        start: None,
    };
    let joints = [JointControl::Pid(scene.control[0]), JointControl::Pid(scene.control[1])];
    let run = twolink_sim::run(
        &scene.arm,
        &scene.plant,
        &Reference::Trajectory(traj.clone()),
        joints,
        &opts,
        Some(&mut log),
    )
    .map_err(sim_err)?;
    log.finish().map_err(sim_err)?;
    Ok(run)
}

fn tracking_figure(k: usize, plant: &str, run: &Run) -> Panels {
    let s = thin(&run.samples, 2500);
    let c_ref = RGBColor(31, 119, 180);
    let c_meas = RGBColor(214, 39, 40);
    let joint = |j: usize| Panel {
        title: format!("joint {}: reference and measured angle", j + 1),
        y_desc: format!("q{} (rad)", j + 1),
        lines: vec![
            Line {
                label: "reference".into(),
                color: c_ref,
                points: s.iter().map(|x| (x.t_s, x.reference.q[j])).collect(),
                dashed: false,
            },
            Line {
                label: "measured".into(),
                color: c_meas,
                points: s.iter().map(|x| (x.t_s, x.measured[j])).collect(),
                dashed: true,
            },
        ],
    };
    let pair = |title: &str, y: &str, f: &dyn Fn(&twolink_sim::RunSample, usize) -> f64| Panel {
        title: title.into(),
        y_desc: y.into(),
        lines: (0..2)
            .map(|j| Line {
                label: format!("joint {}", j + 1),
                color: [c_ref, RGBColor(44, 160, 44)][j],
                points: s.iter().map(|x| (x.t_s, f(x, j))).collect(),
                dashed: false,
            })
            .collect(),
    };
    Panels {
        title: format!("Query {k}: tracking on the {plant} plant"),
        panels: vec![
            joint(0),
            joint(1),
            pair("tracking error (reference − true angle)", "error (rad)", &|x, j| {
                x.reference.q[j] - x.q[j]
            }),
            pair("controller output u", "u", &|x, j| x.feedback[j].u),
        ],
        width: 1000,
        panel_height: 250,
    }
}

fn torque_figure(k: usize, torque: &TorqueProfile, run: Option<&Run>) -> Panels {
    let idx: Vec<usize> = thin(&(0..torque.t_s.len()).collect::<Vec<_>>(), 2500);
    let panels = (0..2)
        .map(|j| {
            let mut lines = vec![Line {
                label: "inverse dynamics along the reference".into(),
                color: RGBColor(31, 119, 180),
                points: idx.iter().map(|&i| (torque.t_s[i], torque.torque_nm[i][j])).collect(),
                dashed: false,
            }];
            if let Some(run) = run {
                lines.push(Line {
                    label: "motor torque of the run".into(),
                    color: RGBColor(214, 39, 40),
                    points: thin(&run.samples, 2500).iter().map(|x| (x.t_s, x.torque_nm[j])).collect(),
                    dashed: true,
                });
            }
            Panel { title: format!("joint {} torque", j + 1), y_desc: format!("τ{} (N·m)", j + 1), lines }
        })
        .collect();
    Panels { title: format!("Query {k}: joint torques"), panels, width: 1000, panel_height: 280 }
}

use plotters::style::RGBColor;
