//! The planning stage, behind three calls into `twolink-prm`: build (or load) the roadmap, plan a
//! query on it, and check a hand-given path. Nothing here plans or checks collisions itself; it
//! turns prm's answers into what the pipeline and `summary.json` need (prm's `NoPath` reasons
//! become the summary's `reason` sentence as they display).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use twolink_cspace::{CSpace, ExactSpace};
use twolink_kin::JointPos;
pub use twolink_prm::{Connection, Cost, Method, RoadmapSpec, SearchSpec};
use twolink_prm::{
    Direct, DirectParams, NoPath, PathPlan, Roadmap as PrmRoadmap, SearchParams, plan_direct, plan_grid,
};

/// A collision-free path (checked by prm), start first, goal last, with its lengths.
pub type Path = PathPlan;

/// The roadmap of a run, and the generator its queries draw from.
#[derive(Debug)]
pub struct Roadmap {
    roadmap: PrmRoadmap,
    rng: ChaCha8Rng,
    /// Statistics for the summary.
    pub stats: RoadmapStats,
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

impl Roadmap {
    /// The planner's roadmap (nodes and edges for the C-space figure).
    pub fn prm(&self) -> &PrmRoadmap {
        &self.roadmap
    }
}

/// The generator the queries draw from: the roadmap's seed on stream 1 (the build uses stream
/// 0), so that a loaded roadmap answers exactly as the one built in the same run.
fn query_rng(spec: &RoadmapSpec) -> ChaCha8Rng {
    let mut rng = spec.rng();
    rng.set_stream(1);
    rng
}

fn wrap(roadmap: PrmRoadmap, spec: &RoadmapSpec) -> Roadmap {
    let stats = RoadmapStats {
        counts: *roadmap.stats(),
        seed: spec.seed,
        neighbors: spec.neighbors,
        connection: spec.connection,
    };
    Roadmap { roadmap, rng: query_rng(spec), stats }
}

/// Builds the roadmap on the C-space with the scene's `[roadmap]` table (validated at load).
///
/// # Errors
/// prm's, for parameters it rejects.
pub(crate) fn build(cspace: &CSpace, spec: &RoadmapSpec) -> Result<Roadmap, twolink_prm::Error> {
    let params = spec.params()?;
    let roadmap = PrmRoadmap::build(cspace, &params, &mut spec.rng())?;
    Ok(wrap(roadmap, spec))
}

/// Loads a roadmap saved by an earlier run of the same scene.
///
/// # Errors
/// prm's: unreadable or corrupt file, another format version, another scene.
pub(crate) fn load(
    file: &std::path::Path,
    cspace: &CSpace,
    spec: &RoadmapSpec,
) -> Result<Roadmap, twolink_prm::Error> {
    Ok(wrap(PrmRoadmap::load(file, cspace)?, spec))
}

/// Saves the roadmap for `--roadmap`.
///
/// # Errors
/// prm's, when the file cannot be written.
pub(crate) fn save(roadmap: &Roadmap, file: &std::path::Path) -> Result<(), twolink_prm::Error> {
    roadmap.roadmap.save(file)
}

/// Plans from `start` to `goal` on the roadmap (or the grid, with `method = "grid"`).
pub(crate) fn plan(
    roadmap: &mut Roadmap,
    cspace: &CSpace,
    start: JointPos,
    goal: JointPos,
    search: &SearchParams,
) -> Result<Path, String> {
    roadmap.roadmap.query(cspace, start, goal, search, &mut roadmap.rng).map_err(|e: NoPath| e.to_string())
}

/// Checks a hand-given path (start first): every waypoint and segment free.
pub(crate) fn check(cspace: &CSpace, waypoints: &[JointPos]) -> Result<Path, String> {
    PathPlan::check(cspace, waypoints.to_vec()).map_err(|e| e.to_string())
}

/// True when the scene's search uses a roadmap: `method = "astar"` or `"random-walk"`, not
/// `"grid"` or `"direct"`.
pub(crate) fn uses_roadmap(search: &SearchParams) -> bool {
    !matches!(search.method, Method::Grid | Method::Direct)
}

/// Plans one query without a roadmap (`method = "grid"` or `"direct"`); the flag says whether
/// the answer needed the C-space grid (the grid planner, or the cold planner's fallback to it).
pub(crate) fn plan_cold(
    scene: &crate::Scene,
    cspace: &CSpace,
    start: JointPos,
    goal: JointPos,
) -> (Result<Path, String>, bool) {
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
        let space = match ExactSpace::new(&scene.arm, &scene.obstacles, &scene.cspace) {
            Ok(s) => s,
            Err(e) => return (Err(e.to_string()), false),
        };
        match plan_direct(&space, start, goal, &dp) {
            Err(e) => return (Err(e.to_string()), false),
            Ok(Direct { path: Some(p), .. }) => return (Ok(p), false),
            Ok(Direct { path: None, .. }) => {}
        }
    }
    (plan_grid(cspace, &metric, start, goal, search).map_err(|e| e.to_string()), true)
}
