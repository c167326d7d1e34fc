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
    QueryOutcome, answer_all, build_cspace, build_roadmap, follow_all, ms, summary_of, uses_roadmap,
};
use crate::summary::{Summary, Timing};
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
    let answers = answer_all(scene, cspace, roadmap.as_mut(), prepared.cspace_ms, &mut timing, &mut ());
    let (summaries, queries) =
        follow_all(scene, cspace, answers, simulate_runs, &mut timing, &mut (), &mut |_, _, _| Ok(None))?;
    timing.total = scene.load_ms + prepared.cspace_ms + roadmap_ms + ms(t_total);
    let summary = summary_of(scene, cspace, roadmap.as_ref(), None, summaries, timing);
    Ok(Replanned { summary, queries })
}
