//! Roadmap build and queries on the committed bench scene `scenes/clutter.toml` (the `sim` arm,
//! 10 circles + 5 rotated rectangles, C-space at 1°, 351 × 351): the roadmap build (1000 nodes,
//! K = 15, thesis semantics), an A* + shortcut query, a random-walk query (+ shortcut) and the
//! grid planner, on the scene's first query; and a query between two free regions of the grid
//! (no path: answered from the region labels of the grid and of its band, labelled once per
//! C-space before the timing); and the grid planner's last stage on a joint-space wall: a gap
//! narrower than a cell, and the wall closed; and on a pocket of the band closed by its squares
//! (see `band`). Single-threaded, fixed seeds.
//! `cargo bench --bench prm`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use twolink::cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
use twolink::kin::{Arm, JointPos};
use twolink::prm::{Method, Roadmap, RoadmapParams, RoadmapSpec, SearchParams, plan_grid};

fn scene() -> (CSpace, JointPos, JointPos) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/clutter.toml");
    let text = std::fs::read_to_string(&path).expect("scenes/clutter.toml");
    let table: toml::Table = toml::from_str(&text).expect("scene TOML");
    let specs: Vec<ObstacleSpec> = table["obstacles"].clone().try_into().expect("obstacles");
    let query = &table["queries"].as_array().expect("queries")[0];
    let q = |key: &str| {
        let v: [f64; 2] = query[key].clone().try_into().expect("[q1, q2]");
        JointPos::from(v)
    };
    let arm = Arm::sim();
    let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).expect("valid obstacles");
    let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).expect("C-space");
    (cs, q("start_rad"), q("goal_rad"))
}

fn bench(c: &mut Criterion) {
    let (cs, start, goal) = scene();
    // the seeded ChaCha8 generator, as a scene's `[roadmap] seed` gives it
    let seeded = |seed| RoadmapSpec { seed, ..RoadmapSpec::default() }.rng();
    let params = RoadmapParams::default(); // 1000 nodes, K = 15
    c.bench_function("prm/build_1000_k15", |b| {
        b.iter(|| Roadmap::build(black_box(&cs), &params, &mut seeded(1)).expect("roadmap"))
    });
    let rm = Roadmap::build(&cs, &params, &mut seeded(1)).expect("roadmap");
    let astar = SearchParams::default(); // A*, joint cost, shortcut
    let walk = SearchParams { method: Method::RandomWalk, ..Default::default() };
    let mut rng = seeded(1);
    let p = rm.query(&cs, start, goal, &astar, &mut rng).expect("A* path");
    let w = rm.query(&cs, start, goal, &walk, &mut rng).expect("walk path");
    let g = plan_grid(&cs, rm.metric(), start, goal, &SearchParams { shortcut: false, ..Default::default() })
        .expect("grid path");
    eprintln!(
        "query {start} → {goal}: A*+shortcut {} segments {:.3} rad; walk+shortcut {} segments {:.3} rad; grid optimum {:.3} rad",
        p.segments(),
        p.joint_length_rad,
        w.segments(),
        w.joint_length_rad,
        g.joint_length_rad
    );
    c.bench_function("prm/query_astar_shortcut", |b| {
        b.iter(|| rm.query(black_box(&cs), start, goal, &astar, &mut rng).expect("path"))
    });
    c.bench_function("prm/query_astar_no_shortcut", |b| {
        let raw = SearchParams { shortcut: false, ..astar };
        b.iter(|| rm.query(black_box(&cs), start, goal, &raw, &mut rng).expect("path"))
    });
    c.bench_function("prm/query_astar_tip_shortcut", |b| {
        let tip = SearchParams { cost: twolink::prm::Cost::Tip, ..astar };
        b.iter(|| rm.query(black_box(&cs), start, goal, &tip, &mut rng).expect("path"))
    });
    c.bench_function("prm/query_random_walk_shortcut", |b| {
        b.iter(|| rm.query(black_box(&cs), start, goal, &walk, &mut seeded(1)).expect("path"))
    });
    let grid = SearchParams { method: Method::Grid, shortcut: false, ..Default::default() };
    c.bench_function("prm/grid_planner", |b| {
        b.iter(|| plan_grid(black_box(&cs), rm.metric(), start, goal, &grid).expect("path"))
    });
    // the tip path length as the cost: no jump points, every move's cost a tip length
    let tip = SearchParams { cost: twolink::prm::Cost::Tip, ..grid };
    c.bench_function("prm/grid_planner_tip", |b| {
        b.iter(|| plan_grid(black_box(&cs), rm.metric(), start, goal, &tip).expect("path"))
    });
    // the first two free cells (row-major) whose grid-with-band regions differ
    let [n1, n2] = cs.shape();
    let cells: Vec<[usize; 2]> =
        (0..n1 * n2).map(|c| [c / n2, c % n2]).filter(|&[i, j]| cs.is_free_cell(i, j)).collect();
    let first = cells[0];
    let other = cells.iter().find(|&&[i, j]| cs.band_region(i, j) != cs.band_region(first[0], first[1]));
    let ends = other.map(|&[i, j]| (cs.center(first[0], first[1]), cs.center(i, j)));
    match ends.map(|(a, z)| (a, z, rm.query(&cs, a, z, &astar, &mut rng))) {
        Some((a, z, Err(e))) => {
            eprintln!("no-path query {a} → {z}: {e}");
            c.bench_function("prm/query_no_path", |b| {
                b.iter(|| rm.query(black_box(&cs), a, z, &astar, &mut rng).is_err())
            });
        }
        _ => eprintln!("no query between two free regions of the bench scene's grid and band"),
    }
    band(c);
}

/// The grid planner's last stage (`crates/prm/src/fine.rs`) on a joint-space wall across
/// q1 ∈ [−0.1, 0.1] (the `sim` arm, 1°): through a 0.3° gap between two cell centres (found through
/// resolved squares), and across the closed wall (proven from the excluded cells); and a pocket
/// of the band around a goal (the lab arm between bottles: proven closed by its squares). The
/// C-space keeps its cell-size answers and resolved squares, so after the first iteration this is
/// the warm query.
fn band(c: &mut Criterion) {
    let arm = Arm::sim();
    let wall = |gap: Option<(f64, f64)>| {
        let jbox =
            |lo: f64, hi: f64| ObstacleSpec::JointBox { name: None, min_rad: [-0.1, lo], max_rad: [0.1, hi] };
        let specs = match gap {
            Some((lo, hi)) => vec![jbox(-3.2, lo.to_radians()), jbox(hi.to_radians(), 3.2)],
            None => vec![jbox(-3.2, 3.2)],
        };
        let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).expect("valid obstacles");
        CSpace::build(&arm, &obstacles, &CSpaceParams::default()).expect("C-space")
    };
    let (a, b) = (JointPos::new(-1.0, 0.5), JointPos::new(1.0, 0.5));
    let metric = twolink::kin::JointMetric::default();
    let params = SearchParams::default();
    let open = wall(Some((30.2, 30.5)));
    let p = plan_grid(&open, &metric, a, b, &params).expect("a path through the gap");
    eprintln!("through the 0.3° gap: {} waypoints, {:.3} rad", p.waypoints.len(), p.joint_length_rad);
    c.bench_function("prm/band_narrow_gap", |bench| {
        bench.iter(|| plan_grid(black_box(&open), &metric, a, b, &params).expect("path"))
    });
    let closed = wall(None);
    let e = plan_grid(&closed, &metric, a, b, &params).expect_err("no path");
    eprintln!("across the closed wall: {e}");
    c.bench_function("prm/band_proven_no_path", |bench| {
        bench.iter(|| plan_grid(black_box(&closed), &metric, a, b, &params).is_err())
    });
    // the lab arm's link 2 upright in the 8 cm gap between two bottles (`scenes/peers/lab-gap.toml`,
    // query 1): a pocket of the band the kept cells join to the start, closed by its squares
    let lab = Arm::lab();
    let bottle = |x: f64, r: f64, y: f64| ObstacleSpec::Circle { name: None, center_m: [x, y], radius_m: r };
    let specs = [
        bottle(-0.22, 0.04, 0.57),
        bottle(0.0, 0.04, 0.57),
        bottle(0.16, 0.04, 0.57),
        bottle(-0.45, 0.05, 0.3),
    ];
    let obstacles = Obstacles::from_specs(&lab, &specs, ".".as_ref()).expect("valid obstacles");
    let bottles = CSpace::build(&lab, &obstacles, &CSpaceParams::default()).expect("C-space");
    let (home, pocket) = (JointPos::new(0.0, 0.0), JointPos::new(1.3921, 0.1787));
    let e = plan_grid(&bottles, &metric, home, pocket, &params).expect_err("no path");
    eprintln!("into the 8 cm gap: {e}");
    c.bench_function("prm/band_pocket_no_path", |bench| {
        bench.iter(|| plan_grid(black_box(&bottles), &metric, home, pocket, &params).is_err())
    });
}

criterion_group! {
    name = benches;
    // criterion's plots are drawn by plotters with the workspace's embedded font
    config = { twolink::register_fonts(); Criterion::default() };
    targets = bench
}
criterion_main!(benches);
