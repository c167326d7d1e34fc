//! The cold single query on `scenes/peers` (issue 18): for every query with a joint goal, scene →
//! verified, shortcut path with `method = "direct"` (the exact checker built from the scene, no
//! roadmap, no grid; RRT-Connect, exact shortcutting, the grid planner only when the draws run
//! out), as `cold/direct/<scene>/<k>`; and the many-query answer per scene, C-space + roadmap
//! (1000 nodes, K = 15) + every query (A*, grid fallback, shortcut), as `cold/multi/<scene>`;
//! and the grid planner's search on its own (`plan_grid` without shortcutting: the jump-point
//! search, the merged runs and the exact check of the result) on a C-space built before the
//! timing, as `grid/<scene>/<k>` for every query it solves.
//! Scenes are parsed outside the timing. Single-threaded, fixed seeds.
//! `cargo bench --bench cold -- --quick`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use twolink::cspace::{CSpace, ExactSpace};
use twolink::kin::JointPos;
use twolink::prm::{DirectParams, Fallback, Roadmap, RoadmapSpec, SearchParams, plan_direct, plan_grid};
use twolink::{Goal, Scene};

/// A peers scene: its file stem, the scene, its joint-goal queries.
type Peer = (String, Scene, Vec<(JointPos, JointPos)>);

fn scenes() -> Vec<Peer> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/peers");
    let mut files: Vec<_> =
        std::fs::read_dir(&dir).expect("scenes/peers").map(|e| e.expect("entry").path()).collect();
    files.sort();
    files
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let scene = Scene::from_toml(&p).expect("a valid peers scene");
            let queries = scene
                .queries
                .iter()
                .filter_map(|q| match q.goal {
                    Goal::Joint(g) => Some((q.start, g)),
                    _ => None,
                })
                .collect();
            let name = p.file_stem().expect("stem").to_string_lossy().into_owned();
            (name, scene, queries)
        })
        .collect()
}

/// The cold query as `plan` answers it with `method = "direct"` (`planner::plan_cold`).
fn cold(scene: &Scene, start: JointPos, goal: JointPos) -> bool {
    let metric = scene.spec.roadmap.params().map(|p| p.metric).unwrap_or_default();
    let dp = DirectParams { seed: scene.spec.roadmap.seed, metric, ..DirectParams::default() };
    let space = ExactSpace::new(&scene.arm, &scene.obstacles, &scene.cspace).expect("exact space");
    match plan_direct(&space, start, goal, &dp) {
        Err(_) => false,
        Ok(d) if d.path.is_some() => true,
        Ok(_) => {
            let cs = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).expect("C-space");
            plan_grid(&cs, &metric, start, goal, &SearchParams::default()).is_ok()
        }
    }
}

fn multi(scene: &Scene, queries: &[(JointPos, JointPos)]) -> usize {
    let cs = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).expect("C-space");
    let spec = RoadmapSpec::default();
    let rm = Roadmap::build(&cs, &spec.params().expect("params"), &mut spec.rng()).expect("roadmap");
    let search = SearchParams { fallback: Fallback::Grid, ..SearchParams::default() };
    let mut rng = spec.rng();
    queries.iter().filter(|(s, g)| rm.query(&cs, *s, *g, &search, &mut rng).is_ok()).count()
}

fn bench(c: &mut Criterion) {
    for (name, scene, queries) in scenes() {
        for (k, &(s, g)) in queries.iter().enumerate() {
            c.bench_function(&format!("cold/direct/{name}/{k}"), |b| {
                b.iter(|| cold(black_box(&scene), black_box(s), black_box(g)))
            });
        }
        c.bench_function(&format!("cold/multi/{name}"), |b| b.iter(|| multi(black_box(&scene), &queries)));
        let cs = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).expect("C-space");
        let metric = scene.spec.roadmap.params().map(|p| p.metric).unwrap_or_default();
        let grid = SearchParams { shortcut: false, ..SearchParams::default() };
        for (k, &(s, g)) in queries.iter().enumerate() {
            if plan_grid(&cs, &metric, s, g, &grid).is_ok() {
                c.bench_function(&format!("grid/{name}/{k}"), |b| {
                    b.iter(|| plan_grid(black_box(&cs), &metric, s, g, &grid).is_ok())
                });
            }
        }
    }
}

criterion_group! {
    name = benches;
    // criterion's plots are drawn by plotters with the workspace's embedded font
    config = { twolink::register_fonts(); Criterion::default() };
    targets = bench
}
criterion_main!(benches);
