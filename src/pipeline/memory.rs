//! The pipeline in memory, for `plan serve`: the same stages and the same [`Summary`] as
//! [`plan`](super::plan), but nothing is written (no staging folder, no CSV, no MCAP log, no
//! figures), and the C-space and roadmap of a scene can be kept ([`Prepared`]) and reused while
//! only the queries change. `summary.files` is empty. A test checks that the summary equals
//! `summary.json` of `plan` on the same scene, timings and files aside.
//!
//! ```
//! let scene = twolink::Scene::default_scene();
//! let prepared = twolink::Prepared::new(&scene)?;
//! let planned = twolink::plan_in_memory(&scene, &prepared, false)?;
//! assert!(planned.summary.queries[0].found);
//! assert!(planned.summary.files.is_empty());
//! # Ok::<(), twolink::Error>(())
//! ```

use std::time::Instant;

use twolink_cspace::CSpace;
use twolink_ctrl::{Table, TorqueProfile, Trajectory};
use twolink_kin::JointPos;
use twolink_sim::{JointControl, Reference, Run, RunOptions};

use super::{answer_query, min_clearance, ms, plant_name};
use crate::planner::{self, Roadmap};
use crate::query::Goal;
use crate::scene::cspace_error_for;
use crate::summary::{
    CSpaceSummary, QuerySummary, RoadmapSummary, RunSummary, Summary, Timing, TrajectorySummary,
};
use crate::{Error, Result, Scene};

/// The stages that depend on the scene's arm, obstacles, `[cspace]` and `[roadmap]` alone: the
/// C-space and the freshly built roadmap (its query generator unused), with their build times.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The C-space grid.
    pub cspace: CSpace,
    /// The roadmap, as built (cloned for every run, so each run answers as a fresh `plan`).
    pub roadmap: Roadmap,
    /// Wall time of the C-space build, milliseconds.
    pub cspace_ms: f64,
    /// Wall time of the roadmap build, milliseconds.
    pub roadmap_ms: f64,
}

impl Prepared {
    /// Builds the C-space and the roadmap of `scene`.
    ///
    /// # Errors
    /// [`Error::Scene`] for a C-space grid too large for the resolution, [`Error::Planner`] if
    /// prm rejects the roadmap.
    pub fn new(scene: &Scene) -> Result<Prepared> {
        let t = Instant::now();
        let cspace = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace)
            .map_err(|e| cspace_error_for(scene, &e))?;
        let cspace_ms = ms(t);
        let t = Instant::now();
        let roadmap = planner::build(&cspace, &scene.spec.roadmap)
            .map_err(|e| Error::Planner { problem: e.to_string() })?;
        Ok(Prepared { cspace, roadmap, cspace_ms, roadmap_ms: ms(t) })
    }
}

/// One found query's motion: the sampled reference and, when simulated, the closed-loop run.
#[derive(Debug, Clone)]
pub struct Motion {
    /// The reference at the scene's `rate_hz`.
    pub table: Table,
    /// The run on the scene's plant, if simulated.
    pub run: Option<Run>,
}

/// What [`plan_in_memory`] returns.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The document `plan` writes as `summary.json` (with `files` empty).
    pub summary: Summary,
    /// Per query, its motion when found.
    pub motions: Vec<Option<Motion>>,
}

/// Answers every query of `scene` on `prepared` (which must come from the same scene's arm,
/// obstacles, `[cspace]` and `[roadmap]`), times the found paths and, with `simulate`, runs them
/// on the scene's plant, all in memory.
///
/// # Errors
/// [`Error::Sim`] or [`Error::Trajectory`] when a stage fails. An unsolvable query is not an
/// error: its summary entry says `found: false` and why.
pub fn plan_in_memory(scene: &Scene, prepared: &Prepared, simulate: bool) -> Result<Planned> {
    let t_total = Instant::now();
    let cspace = &prepared.cspace;
    let mut roadmap = prepared.roadmap.clone();
    let mut timing = Timing {
        scene: scene.load_ms,
        cspace: prepared.cspace_ms,
        roadmap: prepared.roadmap_ms,
        ..Timing::default()
    };
    let mut answers = Vec::with_capacity(scene.queries.len());
    for q in &scene.queries {
        let t = Instant::now();
        let answer = answer_query(scene, cspace, &mut roadmap, q);
        let plan_ms = ms(t);
        timing.queries += plan_ms;
        answers.push((answer, plan_ms));
    }
    let checker = cspace.checker();
    let mut queries = Vec::with_capacity(answers.len());
    let mut motions = Vec::with_capacity(answers.len());
    for (k, ((answer, plan_ms), q)) in answers.into_iter().zip(&scene.queries).enumerate() {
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
        let path = match answer.path {
            Err(reason) => {
                s.reason = Some(reason);
                queries.push(s);
                motions.push(None);
                continue;
            }
            Ok(path) => path,
        };
        s.found = true;
        s.source = serde_json::to_value(path.source).ok().and_then(|v| v.as_str().map(str::to_owned));
        s.waypoints_rad = path.waypoints.iter().map(|w| w.to_array()).collect();
        s.joint_length_rad = path.joint_length_rad;
        s.tip_length_m = path.tip_length_m;

        let t = Instant::now();
        let timed = match path.waypoints[..] {
            [q] => vec![q, q],
            _ => path.waypoints.clone(),
        };
        let traj = Trajectory::new(&timed, &scene.spec.trajectory)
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
        });
        timing.trajectory += ms(t);

        let run = if simulate {
            let t = Instant::now();
            let run = simulate_unlogged(scene, k, &traj)?;
            let (clear, _) = min_clearance(checker, &run.measured_path(), scene.plant.step_s);
            let errors = run.tracking_errors(&scene.arm);
            let last = run.samples.last();
            let n = run.samples.len().max(1) as f64;
            let sat = |j: usize| run.samples.iter().filter(|x| x.feedback[j].saturated).count() as f64 / n;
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
            Some(run)
        } else {
            None
        };
        queries.push(s);
        motions.push(Some(Motion { table, run }));
    }
    timing.total = scene.load_ms + prepared.cspace_ms + prepared.roadmap_ms + ms(t_total);
    let summary = Summary {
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
        roadmap: RoadmapSummary { stats: roadmap.stats.clone(), loaded_from: None },
        queries,
        timing_ms: timing,
        files: Vec::new(),
    };
    Ok(Planned { summary, motions })
}

/// The closed-loop run of `plan`'s `simulate`, without the MCAP log.
fn simulate_unlogged(scene: &Scene, k: usize, traj: &Trajectory) -> Result<Run> {
    let opts = RunOptions {
        duration_s: traj.duration_s().max(scene.plant.step_s),
        feedforward: scene.spec.control.feedforward,
        output_gain: scene.output_gain,
        start: None,
    };
    let joints = [JointControl::Pid(scene.control[0]), JointControl::Pid(scene.control[1])];
    twolink_sim::run(&scene.arm, &scene.plant, &Reference::Trajectory(traj.clone()), joints, &opts, None)
        .map_err(|error| Error::Sim { query: k, error })
}
