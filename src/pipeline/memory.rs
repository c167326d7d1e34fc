//! The pipeline for `plan serve`: [`compute`](super::compute)'s stages in memory, with the
//! C-space and the roadmap of a scene kept ([`Prepared`]) and reused while only its queries,
//! trajectory, control or plant change. The summary is the document `plan` writes as
//! `summary.json` (with `files` empty); a test checks it against `plan`'s own.
//!
//! ```
//! let scene = twolink::Scene::default_scene();
//! let prepared = twolink::Prepared::new(&scene)?;
//! let replanned = twolink::replan(&scene, &prepared, false)?;
//! assert!(replanned.summary.queries[0].found);
//! assert!(replanned.summary.files.is_empty());
//! # Ok::<(), twolink::Error>(())
//! ```

use std::time::Instant;

use twolink_cspace::CSpace;
use twolink_prm::Roadmap;

use super::{
    Followed, QueryOutcome, answer_query, build_cspace, build_roadmap, cspace_summary, ms, query_rng,
    query_summary, roadmap_stats, run_summary, simulate, time_path, uses_roadmap,
};
use crate::summary::{RoadmapSummary, Summary, Timing};
use crate::{Result, Scene};

/// Stages 1 and 2 of a scene, which depend on its arm, obstacles, `[cspace]` and `[roadmap]`
/// alone: the C-space and the freshly built roadmap, with their build times.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The C-space grid.
    pub cspace: CSpace,
    /// The roadmap as built (cloned for every run, so each answers as a fresh `plan`).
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
    /// As [`build_cspace`] and [`build_roadmap`].
    pub fn new(scene: &Scene) -> Result<Prepared> {
        let t = Instant::now();
        let cspace = build_cspace(scene)?;
        let cspace_ms = ms(t);
        let t = Instant::now();
        let roadmap = build_roadmap(scene, &cspace, None)?;
        Ok(Prepared { cspace, roadmap, cspace_ms, roadmap_ms: ms(t) })
    }
}

/// What [`replan`] returns.
#[derive(Debug)]
pub struct Replanned {
    /// The `summary.json` document, `files` empty.
    pub summary: Summary,
    /// Per query, in the scene's order.
    pub queries: Vec<QueryOutcome>,
}

/// Stages 3 to 6 of `scene` on `prepared` (which must come from the same scene's arm, obstacles,
/// `[cspace]` and `[roadmap]`): every query answered, found paths timed and, with `simulate`,
/// run on the scene's plant; nothing written.
///
/// # Errors
/// [`crate::Error::Trajectory`] or [`crate::Error::Sim`] when a stage fails. An unsolvable
/// query is not an error.
pub fn replan(scene: &Scene, prepared: &Prepared, simulate_runs: bool) -> Result<Replanned> {
    let t_total = Instant::now();
    let cspace = &prepared.cspace;
    // as `plan`: `method = "grid"` and `"direct"` answer without the (cached) roadmap
    let uses = uses_roadmap(&scene.search);
    let mut roadmap = uses.then(|| prepared.roadmap.clone());
    let roadmap_ms = if uses { prepared.roadmap_ms } else { 0.0 };
    let mut timing =
        Timing { scene: scene.load_ms, cspace: prepared.cspace_ms, roadmap: roadmap_ms, ..Timing::default() };
    let mut rng = query_rng(&scene.spec.roadmap);
    let mut answers = Vec::with_capacity(scene.queries.len());
    for (k, q) in scene.queries.iter().enumerate() {
        let t = Instant::now();
        let answer = answer_query(scene, cspace, roadmap.as_mut(), &mut rng, q);
        let plan_ms = ms(t) + if answer.used_cspace { prepared.cspace_ms } else { 0.0 };
        timing.queries += plan_ms;
        answers.push((query_summary(k, q, &answer, plan_ms), answer));
    }
    let checker = cspace.checker();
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
                    let run = simulate(scene, k, &timed.trajectory, None)?;
                    s.run = Some(run_summary(scene, checker, &run));
                    timing.simulation += ms(t);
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
    timing.total = scene.load_ms + prepared.cspace_ms + roadmap_ms + ms(t_total);
    let summary = Summary {
        version: env!("CARGO_PKG_VERSION").to_string(),
        scene_name: scene.spec.name.clone(),
        scene_path: scene.path.display().to_string(),
        cspace: cspace_summary(scene, cspace),
        roadmap: RoadmapSummary {
            stats: roadmap_stats(&scene.spec.roadmap, roadmap.as_ref()),
            loaded_from: None,
        },
        queries: summaries,
        timing_ms: timing,
        files: Vec::new(),
    };
    Ok(Replanned { summary, queries })
}
