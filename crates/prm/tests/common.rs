//! Helpers shared by the test modules.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
use twolink_kin::{Arm, JointPos, interpolate};
use twolink_prm::{Fallback, Method, PathPlan, Roadmap, RoadmapParams, SearchParams};

pub(crate) fn cspace(arm: &Arm, specs: &[ObstacleSpec], resolution_deg: f64) -> CSpace {
    let obstacles = Obstacles::from_specs(arm, specs, ".".as_ref()).unwrap();
    let params = CSpaceParams { resolution_rad: resolution_deg.to_radians(), ..Default::default() };
    CSpace::build(arm, &obstacles, &params).unwrap()
}

pub(crate) fn circle(name: &str, x: f64, y: f64, r: f64) -> ObstacleSpec {
    ObstacleSpec::Circle { name: Some(name.into()), center_m: [x, y], radius_m: r }
}

pub(crate) fn jbox(min: [f64; 2], max: [f64; 2]) -> ObstacleSpec {
    ObstacleSpec::JointBox { name: None, min_rad: min, max_rad: max }
}

pub(crate) fn roadmap(cs: &CSpace, nodes: usize, seed: u64) -> Roadmap {
    let p = RoadmapParams { nodes, ..Default::default() };
    Roadmap::build(cs, &p, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap()
}

/// A search in the thesis' "say why" mode (`fallback = "none"`, no longer the default).
pub(crate) fn search(method: Method, shortcut: bool) -> SearchParams {
    SearchParams { method, shortcut, fallback: Fallback::None, ..Default::default() }
}

/// Every segment accepted by the exact continuous check, and every 0.1° along it collision-free
/// by the exact point check.
pub(crate) fn assert_collision_free(cs: &CSpace, path: &[JointPos]) {
    let step = 0.1f64.to_radians();
    let margin = cs.params().margin_m;
    for w in path.windows(2) {
        assert!(cs.segment_free_exact(w[0], w[1]), "segment {} → {} rejected", w[0], w[1]);
        let d = w[1] - w[0];
        let n = ((d.q1.abs().max(d.q2.abs())) / step).ceil().max(1.0) as usize;
        for k in 0..=n {
            let q = interpolate(w[0], w[1], k as f64 / n as f64);
            assert!(cs.checker().is_free_exact(q, margin), "{q} collides on {} → {}", w[0], w[1]);
        }
    }
}

pub(crate) fn ends(p: &PathPlan) -> (JointPos, JointPos) {
    (p.waypoints[0], *p.waypoints.last().unwrap())
}
