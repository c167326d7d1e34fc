//! Integration tests of `twolink-prm`: every returned path checked by the segment check and
//! densely by the exact geometry over random scenes; A* against the random walk and the grid
//! optimum; the build's semantics against brute-force nearest neighbours; the no-path reasons;
//! save/load and corrupt files; the thesis test of SPEC §5.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles, Part};
use twolink_kin::{Arm, JointMetric, JointPos, interpolate};
use twolink_prm::{
    Connection, Cost, End, Error, Fallback, Method, NoPath, PathPlan, Roadmap, RoadmapParams, RoadmapSpec,
    SearchParams, Source, Sparse, plan_grid,
};

fn cspace(arm: &Arm, specs: &[ObstacleSpec], resolution_deg: f64) -> CSpace {
    let obstacles = Obstacles::from_specs(arm, specs, ".".as_ref()).unwrap();
    let params = CSpaceParams { resolution_rad: resolution_deg.to_radians(), ..Default::default() };
    CSpace::build(arm, &obstacles, &params).unwrap()
}

fn circle(name: &str, x: f64, y: f64, r: f64) -> ObstacleSpec {
    ObstacleSpec::Circle { name: Some(name.into()), center_m: [x, y], radius_m: r }
}

fn jbox(min: [f64; 2], max: [f64; 2]) -> ObstacleSpec {
    ObstacleSpec::JointBox { name: None, min_rad: min, max_rad: max }
}

fn roadmap(cs: &CSpace, nodes: usize, seed: u64) -> Roadmap {
    let p = RoadmapParams { nodes, ..Default::default() };
    Roadmap::build(cs, &p, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap()
}

/// A search in the thesis' "say why" mode (`fallback = "none"`, no longer the default).
fn search(method: Method, shortcut: bool) -> SearchParams {
    SearchParams { method, shortcut, fallback: Fallback::None, ..Default::default() }
}

/// Every segment accepted by the exact continuous check, and every 0.1° along it collision-free
/// by the exact point check.
fn assert_collision_free(cs: &CSpace, path: &[JointPos]) {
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

fn ends(p: &PathPlan) -> (JointPos, JointPos) {
    (p.waypoints[0], *p.waypoints.last().unwrap())
}

// ---------------------------------------------------------------------------------------------
// Every path, every method, over random scenes.

/// A random scene: 1–5 workspace circles and rectangles around the sim arm, and maybe a joint box.
fn scene() -> impl Strategy<Value = Vec<ObstacleSpec>> {
    let circle = (0.2f64..0.85, -3.1f64..3.1, 0.02f64..0.08).prop_map(|(r, a, rad)| ObstacleSpec::Circle {
        name: None,
        center_m: [r * a.cos(), r * a.sin()],
        radius_m: rad,
    });
    let rect = (0.3f64..0.85, -3.1f64..3.1, 0.03f64..0.15, 0.02f64..0.06, 0.0f64..180.0).prop_map(
        |(r, a, w, h, ang)| ObstacleSpec::Rect {
            name: None,
            center_m: [r * a.cos(), r * a.sin()],
            size_m: [w, h],
            angle_deg: ang,
        },
    );
    let joint = (-2.5f64..2.5, -2.5f64..2.5, 0.1f64..0.8).prop_map(|(a, b, s)| ObstacleSpec::JointBox {
        name: None,
        min_rad: [a, b],
        max_rad: [a + s, b + s],
    });
    (prop::collection::vec(prop_oneof![circle, rect], 1..=5), prop::option::of(joint)).prop_map(
        |(mut v, j)| {
            v.extend(j);
            v
        },
    )
}

static CHECKED: AtomicUsize = AtomicUsize::new(0);
/// Separated, too sparse, walk failed.
static REASONS: [AtomicUsize; 3] = [AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0)];

proptest! {
    #![proptest_config(Config { cases: 24, rng_seed: RngSeed::Fixed(4), failure_persistence: None, ..Config::default() })]

    #[test]
    fn every_returned_path_is_collision_free(specs in scene(), seed in 0u64..1000) {
        let arm = Arm::sim();
        let cs = cspace(&arm, &specs, 2.0);
        let rm = roadmap(&cs, 250, seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let [n1, n2] = cs.shape();
        let mut queries = 0;
        for _ in 0..40 {
            if queries == 3 {
                break;
            }
            let a = cs.center(rng.random_range(0..n1 - 1), rng.random_range(0..n2 - 1));
            let b = cs.center(rng.random_range(0..n1 - 1), rng.random_range(0..n2 - 1));
            // off-centre starts and goals too
            let (a, b) = (a + JointPos::new(0.004, -0.003), b + JointPos::new(-0.002, 0.005));
            if !cs.is_free(a) || !cs.is_free(b) || cs.explain(a).len() + cs.explain(b).len() > 0 {
                continue;
            }
            queries += 1;
            let grid = plan_grid(&cs, rm.metric(), a, b, &search(Method::Grid, false));
            let mut astar_raw = None;
            for (method, shortcut) in [
                (Method::Astar, false), (Method::Astar, true), (Method::RandomWalk, false),
                (Method::RandomWalk, true), (Method::Grid, true),
            ] {
                match rm.query(&cs, a, b, &search(method, shortcut), &mut rng) {
                    Ok(p) => {
                        CHECKED.fetch_add(1, Ordering::Relaxed);
                        prop_assert_eq!(ends(&p), (a, b));
                        assert_collision_free(&cs, &p.waypoints);
                        assert_collision_free(&cs, &p.raw);
                        prop_assert!(grid.is_ok(), "a roadmap path where the grid has none");
                        prop_assert!(p.joint_length_rad <= JointMetric::default().path_length(&p.raw) + 1e-9);
                        match (method, shortcut) {
                            (Method::Astar, false) => astar_raw = Some(p.joint_length_rad),
                            (Method::RandomWalk, false) => {
                                // A* is optimal on the same roadmap
                                let best = astar_raw.expect("A* finds a path when the walk does");
                                prop_assert!(best <= p.joint_length_rad + 1e-9, "A* {best} > walk {}", p.joint_length_rad);
                            }
                            _ => {}
                        }
                    }
                    Err(NoPath::Separated { .. }) => {
                        REASONS[0].fetch_add(1, Ordering::Relaxed);
                        prop_assert!(grid.is_err())
                    }
                    Err(e @ (NoPath::TooSparse { .. } | NoPath::WalkFailed { .. })) => {
                        REASONS[usize::from(matches!(e, NoPath::WalkFailed { .. })) + 1].fetch_add(1, Ordering::Relaxed);
                        prop_assert!(grid.is_ok())
                    }
                    Err(e) => prop_assert!(false, "unexpected reason: {e}"),
                }
            }
            eprintln!(
                "random scenes so far: {} paths checked densely; no path: {} separated, {} too sparse, {} walk failed",
                CHECKED.load(Ordering::Relaxed),
                REASONS[0].load(Ordering::Relaxed),
                REASONS[1].load(Ordering::Relaxed),
                REASONS[2].load(Ordering::Relaxed)
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The build.

#[test]
fn same_seed_same_roadmap_bit_for_bit() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("c", 0.6, 0.1, 0.05), jbox([0.5, -0.5], [1.0, 0.5])], 2.0);
    let a = roadmap(&cs, 300, 11);
    let b = roadmap(&cs, 300, 11);
    let c = roadmap(&cs, 300, 12);
    let bits = |r: &Roadmap| r.nodes().iter().map(|q| [q.q1.to_bits(), q.q2.to_bits()]).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.edges(), b.edges());
    assert_eq!(a.stats(), b.stats());
    assert_ne!(bits(&a), bits(&c));
    // the random walk too, given the same generator state
    let (s, g) = (JointPos::new(-1.0, -1.0), JointPos::new(2.0, 1.5));
    let walk = search(Method::RandomWalk, true);
    let p1 = a.query(&cs, s, g, &walk, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
    let p2 = b.query(&cs, s, g, &walk, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
    assert_eq!(p1, p2);
}

#[test]
fn nodes_are_distinct_free_cells_and_edges_are_free() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("c", 0.6, 0.1, 0.05)], 2.0);
    let rm = roadmap(&cs, 400, 3);
    let mut cells: Vec<[u32; 2]> = rm.cells().to_vec();
    for (k, &[i, j]) in cells.iter().enumerate() {
        assert!(cs.is_free_cell(i as usize, j as usize));
        assert_eq!(rm.nodes()[k], cs.center(i as usize, j as usize));
    }
    cells.sort_unstable();
    cells.dedup();
    assert_eq!(cells.len(), 400);
    assert!(rm.edges().windows(2).all(|w| w[0] < w[1]));
    assert!(rm.edges().iter().all(|&[a, b]| a < b && cs.segment_free(rm.node(a), rm.node(b))));
    // neighbour lists agree with the edges
    let deg: usize = (0..400).map(|u| rm.neighbors(u).len()).sum();
    assert_eq!(deg, 2 * rm.edges().len());
}

/// Without obstacles every segment is free, so node `i` must be joined to exactly its
/// `min(i, k)` nearest earlier nodes: checked against a brute-force sort, for k-NN and PRM*.
#[test]
fn each_node_joins_its_nearest_earlier_nodes() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[], 2.0);
    for connection in [Connection::Knn, Connection::PrmStar] {
        let metric = JointMetric::new([1.0, 0.6]).unwrap();
        let p = RoadmapParams { nodes: 300, neighbors: 7, connection, metric, ..Default::default() };
        let rm = Roadmap::build(&cs, &p, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
        for i in 1..300u32 {
            let k = connection.k(i as usize + 1, 7).min(i as usize);
            let mut back: Vec<f64> = rm
                .neighbors(i)
                .iter()
                .filter(|x| x.0 < i)
                .map(|x| metric.distance(rm.node(i), rm.node(x.0)))
                .collect();
            back.sort_by(f64::total_cmp);
            let mut all: Vec<f64> = (0..i).map(|j| metric.distance(rm.node(i), rm.node(j))).collect();
            all.sort_by(f64::total_cmp);
            assert_eq!(back.len(), k, "{connection:?} node {i}");
            // equal distances may swap members at the k-th place: the distances must agree
            for (x, y) in back.iter().zip(&all[..k]) {
                assert!((x - y).abs() < 1e-12, "{connection:?} node {i}: {back:?} vs {:?}", &all[..k]);
            }
        }
        let s = rm.stats();
        assert_eq!((s.components, s.largest_component, s.isolated), (1, 300, 0));
    }
}

#[test]
fn components_match_a_breadth_first_search() {
    let arm = Arm::sim();
    // a wall with a gap: sparse roadmaps split into pieces
    let cs = cspace(&arm, &[jbox([-0.2, -3.1], [0.2, 1.0]), jbox([-0.2, 1.1], [0.2, 3.1])], 2.0);
    let rm = roadmap(&cs, 60, 1);
    let n = rm.nodes().len();
    let mut label = vec![usize::MAX; n];
    let mut comps = Vec::new();
    for s in 0..n {
        if label[s] != usize::MAX {
            continue;
        }
        let mut stack = vec![s];
        label[s] = comps.len();
        let mut size = 0;
        while let Some(u) = stack.pop() {
            size += 1;
            for &(v, _) in rm.neighbors(u as u32) {
                if label[v as usize] == usize::MAX {
                    label[v as usize] = comps.len();
                    stack.push(v as usize);
                }
            }
        }
        comps.push(size);
    }
    let s = rm.stats();
    assert_eq!(s.components, comps.len());
    assert_eq!(s.largest_component, *comps.iter().max().unwrap());
    assert_eq!(s.isolated, comps.iter().filter(|&&c| c == 1).count());
    assert!(s.components > 1);
}

#[test]
fn a_nearly_full_cspace_ends_with_a_partial_roadmap() {
    let arm = Arm::sim();
    // everything blocked but a 3 × 3-cell pocket around (2.0, 2.0)
    let lim = 3.06;
    let specs = [
        jbox([-lim, -lim], [lim, 1.93]),
        jbox([-lim, 2.07], [lim, lim]),
        jbox([-lim, 1.9], [1.93, 2.1]),
        jbox([2.07, 1.9], [lim, 2.1]),
    ];
    let cs = cspace(&arm, &specs, 2.0);
    let free = cs.free_count();
    assert!(free > 0 && free < 10, "{free}");
    let rm = roadmap(&cs, 1000, 1);
    let s = rm.stats();
    assert_eq!((s.nodes, s.requested), (free, 1000));
    // a draw bound stops it too
    let p = RoadmapParams { nodes: 1000, max_draws: Some(40), ..Default::default() };
    let cs2 = cspace(&arm, &[], 2.0);
    let rm = Roadmap::build(&cs2, &p, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert_eq!(rm.stats().draws, 40);
    assert!(rm.stats().nodes <= 40);
    // nothing free: an empty roadmap, and a query says why
    let full = cspace(&arm, &[jbox([-lim, -lim], [lim, lim])], 2.0);
    let rm = roadmap(&full, 100, 1);
    assert_eq!(rm.stats().nodes, 0);
    let e = rm.query(
        &full,
        JointPos::ZERO,
        JointPos::new(1.0, 1.0),
        &SearchParams::default(),
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    assert!(matches!(e, Err(NoPath::InCollision { end: End::Start, .. })));
}

#[test]
fn scene_tables_parse_and_validate() {
    let spec: RoadmapSpec = toml::from_str(
        "nodes = 200\nneighbors = 9\nseed = 4\nconnection = \"prm-star\"\njoint_weights = [1.0, 0.5]",
    )
    .unwrap();
    let p = spec.params().unwrap();
    assert_eq!((p.nodes, p.neighbors, p.connection), (200, 9, Connection::PrmStar));
    assert_eq!(p.metric.weights(), [1.0, 0.5]);
    assert!(toml::from_str::<RoadmapSpec>("nodes = 10\ncolour = 3").is_err());
    let e = RoadmapSpec { nodes: 0, ..Default::default() }.params().unwrap_err();
    assert!(matches!(&e, Error::Param { field, .. } if field == "roadmap.nodes"));
    // the committed bench scene parses with the cspace and prm types
    let text = std::fs::read_to_string(scenes().join("clutter.toml")).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let r: RoadmapSpec = table["roadmap"].clone().try_into().unwrap();
    assert_eq!(r, RoadmapSpec::default());
    let obstacles: Vec<ObstacleSpec> = table["obstacles"].clone().try_into().unwrap();
    assert_eq!(obstacles.len(), 15);
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

// ---------------------------------------------------------------------------------------------
// Queries and reasons.

#[test]
fn start_and_goal_checks_say_what_collides() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("bottle", 0.7, 0.0, 0.04)], 2.0);
    let rm = roadmap(&cs, 200, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let p = SearchParams::default();
    // link 2 straight across the bottle
    let e = rm.query(&cs, JointPos::ZERO, JointPos::new(2.0, 1.0), &p, &mut rng).unwrap_err();
    match &e {
        NoPath::InCollision { end: End::Start, contacts, .. } => {
            assert_eq!((contacts[0].part, contacts[0].obstacle), (Part::Link2, 0))
        }
        other => panic!("{other}"),
    }
    assert_eq!(
        e.to_string(),
        r#"start (0.000000, 0.000000) rad is in collision: link 2 hits obstacles[0] (circle "bottle")"#
    );
    let e = rm.query(&cs, JointPos::new(2.0, 1.0), JointPos::new(3.1, 0.0), &p, &mut rng).unwrap_err();
    assert!(matches!(e, NoPath::BeyondLimits { end: End::Goal, joint: 0, .. }), "{e}");
    let e = rm.query(&cs, JointPos::new(f64::NAN, 0.0), JointPos::new(1.0, 0.0), &p, &mut rng).unwrap_err();
    assert!(matches!(e, NoPath::BeyondLimits { end: End::Start, .. }), "{e}");
    // exactly free but within the certified bound (its cell is blocked): a valid start now,
    // joined to the roadmap along exactly free segments
    // (0.5–6 mm from the bottle)
    let near = (0..2000)
        .map(|k| JointPos::new(-0.3 + k as f64 * 3e-4, 0.0))
        .find(|&q| (0.0005..0.006).contains(&cs.checker().clearance(q)))
        .unwrap();
    assert!(!cs.is_free(near) && cs.explain(near).is_empty());
    for method in [Method::Astar, Method::RandomWalk, Method::Grid] {
        let path =
            rm.query(&cs, near, JointPos::new(2.0, 1.0), &SearchParams { method, ..p }, &mut rng).unwrap();
        assert_eq!(ends(&path), (near, JointPos::new(2.0, 1.0)));
        assert_collision_free(&cs, &path.waypoints);
    }
}

#[test]
fn separate_free_regions_mean_no_path_exists() {
    let arm = Arm::sim();
    // a post within link 1's reach blocks a whole band of q1: the C-space (no wrap-around) splits
    let cs = cspace(&arm, &[circle("post", 0.0, 0.3, 0.05)], 2.0);
    let (a, b) = (JointPos::new(0.0, 0.5), JointPos::new(2.6, 0.5));
    assert!(cs.is_free(a) && cs.is_free(b));
    let rm = roadmap(&cs, 400, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for method in [Method::Astar, Method::RandomWalk, Method::Grid] {
        let e = rm.query(&cs, a, b, &search(method, true), &mut rng).unwrap_err();
        assert!(matches!(e, NoPath::Separated { .. }), "{method:?}: {e}");
        assert!(e.to_string().starts_with("no path exists: start and goal lie in different free regions"));
    }
    // and on the same side there is a path
    let c = JointPos::new(-2.0, -1.0);
    assert!(rm.query(&cs, a, c, &SearchParams::default(), &mut rng).is_ok());
}

/// Found by fuzzing (`fuzz/fuzz_targets/pipeline.rs`): a free start on the edge of a blocked cell
/// (no straight segment can leave it, not even to itself) with the goal equal to it. The roadmap
/// answered with the one-waypoint path, the grid planner with "no path exists".
#[test]
fn start_equal_to_goal_on_the_edge_of_a_blocked_cell_is_its_own_path() {
    let arm = Arm::lab();
    let lo = -175f64.to_radians();
    // certified at 2°: the box blocks cells 0 and 1 in both joints; q2 = −172° is the edge
    // between blocked cell 1 and free cell 2
    let cs = cspace(&arm, &[jbox([lo, lo], [lo + 0.05, lo + 0.05])], 2.0);
    let half = cs.resolution_rad() / 2.0;
    let q = JointPos::new(lo, cs.center(0, 2).q2 - half); // −172°, rounded as the fuzzer had it
    assert!(cs.is_free(q) && cs.explain(q).is_empty() && !cs.segment_free(q, q));
    let rm = roadmap(&cs, 1, 0);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for method in [Method::Astar, Method::RandomWalk, Method::Grid] {
        let p = rm.query(&cs, q, q, &search(method, true), &mut rng).unwrap();
        assert_eq!(p.waypoints, [q], "{method:?}");
    }
    let p = plan_grid(&cs, rm.metric(), q, q, &search(Method::Grid, false)).unwrap();
    assert_eq!((p.waypoints, p.source), (vec![q], Source::Grid));
    // any other goal: the grid's supercover cannot leave it, but the exact check can (it lies
    // outside the box, on the edge of a blocked cell): every method finds a path
    let goal = JointPos::new(1.0, 1.0);
    let p = plan_grid(&cs, rm.metric(), q, goal, &SearchParams::default()).unwrap();
    assert_eq!(ends(&p), (q, goal));
    assert_collision_free(&cs, &p.waypoints);
    let p = rm.query(&cs, q, goal, &SearchParams::default(), &mut rng).unwrap();
    assert_eq!(ends(&p), (q, goal));
    assert_collision_free(&cs, &p.waypoints);
}

/// Found by fuzzing (`fuzz/fuzz_targets/pipeline.rs`): at 9.73° the last row and column of cells
/// are centred beyond +175°, and the grid planner left them out; a start on the upper limits whose
/// only way out runs through them got "no path exists" while the roadmap found a free path.
#[test]
fn the_grid_planner_reaches_the_cells_centred_beyond_the_limits() {
    let arm = Arm::lab();
    let specs = [circle("c", -0.24719609095957185, -0.18935801966433832, 0.06535439078355078)];
    let cs = cspace(&arm, &specs, 0.16982438454554424f64.to_degrees());
    let [n1, n2] = cs.shape();
    let hi = 175f64.to_radians();
    assert!(cs.center(n1 - 1, n2 - 1).q1 > hi && !cs.is_free_cell(n1 - 2, n2 - 2));
    let (a, b) = (JointPos::new(hi, hi), JointPos::new(hi, -hi));
    let params = RoadmapParams { nodes: 163, neighbors: 8, max_draws: Some(352), ..Default::default() };
    let mut rng = ChaCha8Rng::seed_from_u64(11682337433399066623);
    let rm = Roadmap::build(&cs, &params, &mut rng).unwrap();
    let tip = SearchParams { cost: Cost::Tip, shortcut: false, ..Default::default() };
    let p = rm.query(&cs, a, b, &tip, &mut rng).unwrap();
    assert_collision_free(&cs, &p.waypoints);
    for cost in [Cost::Tip, Cost::Joint] {
        let g = plan_grid(&cs, rm.metric(), a, b, &SearchParams { cost, ..tip }).unwrap();
        assert_eq!(ends(&g), (a, b));
        assert_collision_free(&cs, &g.waypoints);
        assert_collision_free(&cs, &g.raw);
    }
}

/// A wall in joint space across q1 = ±0.2 rad with a 0.1 rad gap at q2 = 1.0–1.1 rad (2° grid),
/// a query from one side to the other, and a 30-node roadmap that does not cross the gap.
fn wall_with_a_gap(arm: &Arm) -> (CSpace, JointPos, JointPos, Roadmap) {
    let cs = cspace(arm, &[jbox([-0.2, -3.1], [0.2, 1.0]), jbox([-0.2, 1.1], [0.2, 3.1])], 2.0);
    let sparse = roadmap(&cs, 30, 2);
    (cs, JointPos::new(-1.0, 0.0), JointPos::new(1.0, 0.0), sparse)
}

#[test]
fn a_too_sparse_roadmap_gets_its_own_reason() {
    let arm = Arm::sim();
    let (cs, a, b, sparse) = wall_with_a_gap(&arm);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for method in [Method::Astar, Method::RandomWalk] {
        let e = sparse.query(&cs, a, b, &search(method, true), &mut rng).unwrap_err();
        let NoPath::TooSparse { nodes, detail, grid } = &e else { panic!("{method:?}: {e}") };
        assert_eq!(*nodes, 30);
        assert_eq!(*detail, Sparse::Disconnected);
        // the grid's optimum goes through the gap: at least the way to (0, 1.05) and back
        let via = JointPos::new(0.0, 1.05);
        assert!(grid.value >= JointMetric::default().path_length(&[a, via, b]) - 0.1);
        assert!(e.to_string().contains("too sparse") && e.to_string().contains("more nodes (roadmap.nodes)"));
    }
    // the grid planner itself finds the way through the gap
    let g = plan_grid(&cs, &JointMetric::default(), a, b, &SearchParams::default()).unwrap();
    assert!(g.waypoints.iter().any(|q| q.q1.abs() < 0.25 && q.q2 > 1.0 && q.q2 < 1.1));
    assert_collision_free(&cs, &g.waypoints);
    // a start in a pocket that sees no node: not attached (checked independently: no node and
    // not the goal is visible from it, yet the grid has a way out of the pocket's mouth)
    let pocket = cspace(
        &arm,
        &[jbox([-0.6, -0.6], [0.6, -0.2]), jbox([-0.6, 0.2], [0.6, 0.6]), jbox([0.2, -0.2], [0.6, 0.2])],
        2.0,
    );
    let (s, g) = (JointPos::new(0.1, 0.0), JointPos::new(2.0, 2.0));
    let rm = (0..50)
        .map(|seed| roadmap(&pocket, 3, seed))
        .find(|rm| rm.nodes().iter().all(|&n| !pocket.segment_free(s, n)))
        .unwrap();
    assert!(!pocket.segment_free(s, g));
    let e = rm.query(&pocket, s, g, &search(Method::Astar, true), &mut rng).unwrap_err();
    assert!(matches!(e, NoPath::TooSparse { detail: Sparse::StartNotAttached { k: 3 }, .. }), "{e}");
    assert!(e.to_string().contains("the start sees none of its 3 nearest roadmap nodes"), "{e}");
}

#[test]
fn the_grid_fallback_answers_where_the_roadmap_is_too_sparse_and_only_there() {
    let arm = Arm::sim();
    let (cs, a, b, sparse) = wall_with_a_gap(&arm);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let grid = plan_grid(&cs, sparse.metric(), a, b, &SearchParams::default()).unwrap();
    for method in [Method::Astar, Method::RandomWalk] {
        let fallback = SearchParams { fallback: Fallback::Grid, ..search(method, true) };
        assert!(sparse.query(&cs, a, b, &search(method, true), &mut rng).is_err());
        let p = sparse.query(&cs, a, b, &fallback, &mut rng).unwrap();
        // the grid planner's own answer, through the gap
        assert_eq!(p.source, Source::Grid);
        assert_eq!(p.waypoints, grid.waypoints);
        assert_eq!(ends(&p), (a, b));
        assert_collision_free(&cs, &p.waypoints);
    }
    // where the roadmap finds a path, the fallback changes nothing
    let dense = roadmap(&cs, 800, 2);
    let (c, d) = (JointPos::new(-1.0, -1.0), JointPos::new(-2.0, 1.5));
    let plain = dense.query(&cs, c, d, &search(Method::Astar, true), &mut rng).unwrap();
    let with = dense.query(
        &cs,
        c,
        d,
        &SearchParams { fallback: Fallback::Grid, ..search(Method::Astar, true) },
        &mut rng,
    );
    assert_eq!(with.unwrap(), plain);
    assert_eq!(plain.source, Source::Astar);
    // and where no path exists, it still says so
    let closed = cspace(&arm, &[jbox([-0.2, -3.1], [0.2, 3.1])], 2.0);
    let rm = roadmap(&closed, 300, 2);
    let e =
        rm.query(&closed, a, b, &SearchParams { fallback: Fallback::Grid, ..Default::default() }, &mut rng);
    assert!(matches!(e, Err(NoPath::Separated { .. })), "{e:?}");
}

#[test]
fn a_failed_walk_says_astar_would_succeed() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[jbox([-0.5, -2.0], [0.5, 2.0])], 2.0);
    let rm = roadmap(&cs, 300, 1);
    let (a, b) = (JointPos::new(-1.5, 0.0), JointPos::new(1.5, 0.0));
    let p = SearchParams { walks: 1, walk_steps: 1, ..search(Method::RandomWalk, true) };
    let e = rm.query(&cs, a, b, &p, &mut ChaCha8Rng::seed_from_u64(1)).unwrap_err();
    let NoPath::WalkFailed { walks: 1, steps: 1, astar } = &e else { panic!("{e}") };
    let best = rm.query(&cs, a, b, &search(Method::Astar, false), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!((astar.value - best.joint_length_rad).abs() < 1e-9);
    assert!(e.to_string().contains("though A* on the same roadmap finds one"));
}

#[test]
fn coinciding_and_equal_ends() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[jbox([-0.5, -2.0], [0.5, 2.0])], 2.0);
    let rm = roadmap(&cs, 300, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // start and goal on roadmap nodes: the raw A* path is made of roadmap nodes only
    let (a, b) = (rm.nodes()[0], rm.nodes()[1]);
    let p = rm.query(&cs, a, b, &search(Method::Astar, false), &mut rng).unwrap();
    assert!(p.raw.iter().all(|q| rm.nodes().contains(q)));
    // start = goal: one waypoint
    let q = JointPos::new(-1.0, 0.3);
    let p = rm.query(&cs, q, q, &SearchParams::default(), &mut rng).unwrap();
    assert_eq!((p.waypoints.clone(), p.segments(), p.joint_length_rad), (vec![q], 0, 0.0));
    // a free straight segment: the direct path
    let (c, d) = (JointPos::new(-1.5, 0.0), JointPos::new(-1.0, 1.0));
    let p = rm.query(&cs, c, d, &SearchParams::default(), &mut rng).unwrap();
    assert_eq!(p.waypoints, vec![c, d]);
}

#[test]
fn tip_cost_minimises_the_tip_path() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("c", 0.6, 0.2, 0.05), circle("d", -0.3, 0.6, 0.05)], 2.0);
    let rm = roadmap(&cs, 400, 5);
    let (a, b) = (JointPos::new(-1.0, -1.0), JointPos::new(2.5, 0.5));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let q = |cost, method| {
        let p = SearchParams { cost, method, shortcut: false, ..Default::default() };
        rm.query(&cs, a, b, &p, &mut ChaCha8Rng::seed_from_u64(1)).unwrap()
    };
    let (tip, joint) = (q(Cost::Tip, Method::Astar), q(Cost::Joint, Method::Astar));
    assert!(tip.tip_length_m <= joint.tip_length_m + 1e-9);
    assert!(joint.joint_length_rad <= tip.joint_length_rad + 1e-9);
    assert!((tip.tip_length_m - arm.tip_path_length(&tip.waypoints)).abs() < 1e-12);
    let walk = q(Cost::Tip, Method::RandomWalk);
    assert!(tip.tip_length_m <= walk.tip_length_m + 1e-9);
    // the grid planner with the tip cost
    let g =
        plan_grid(&cs, rm.metric(), a, b, &SearchParams { cost: Cost::Tip, ..Default::default() }).unwrap();
    assert_collision_free(&cs, &g.waypoints);
    let _ = rm.query(&cs, a, b, &SearchParams { cost: Cost::Tip, ..Default::default() }, &mut rng).unwrap();
}

/// With shortcutting the A* path comes close to the grid optimum (reported in the closing note
/// at 1° by `examples/prm_report.rs`; checked here at 2°).
#[test]
fn shortcut_paths_are_close_to_the_grid_optimum() {
    let arm = Arm::sim();
    let scenes = [
        vec![circle("a", 0.6, 0.1, 0.05), circle("b", -0.2, 0.55, 0.04)],
        vec![jbox([-0.5, -2.0], [0.5, 2.0])],
        vec![
            circle("a", 0.45, -0.3, 0.06),
            ObstacleSpec::Rect { name: None, center_m: [0.0, 0.7], size_m: [0.3, 0.05], angle_deg: 10.0 },
        ],
    ];
    let mut ratios = Vec::new();
    for (k, specs) in scenes.iter().enumerate() {
        let cs = cspace(&arm, specs, 2.0);
        let rm = roadmap(&cs, 500, k as u64);
        let mut rng = ChaCha8Rng::seed_from_u64(k as u64);
        let [n1, n2] = cs.shape();
        let mut done = 0;
        while done < 6 {
            let a = cs.center(rng.random_range(0..n1 - 1), rng.random_range(0..n2 - 1));
            let b = cs.center(rng.random_range(0..n1 - 1), rng.random_range(0..n2 - 1));
            if !cs.is_free(a) || !cs.is_free(b) || cs.segment_free(a, b) {
                continue;
            }
            let Ok(grid) = plan_grid(&cs, rm.metric(), a, b, &search(Method::Grid, false)) else { continue };
            let Ok(p) = rm.query(&cs, a, b, &SearchParams::default(), &mut rng) else { continue };
            assert!(p.joint_length_rad >= rm.metric().distance(a, b) - 1e-12);
            assert_collision_free(&cs, &p.waypoints);
            ratios.push(p.joint_length_rad / grid.joint_length_rad);
            done += 1;
        }
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    eprintln!("shortcut A* / grid optimum at 2°: mean {mean:.4} over {} queries: {ratios:.3?}", ratios.len());
    // exact shortcutting may leave the certified grid's cells (into the band along the
    // obstacles), so a path can be much shorter than the grid optimum; never longer by more than
    // the roadmap's detours allow, and never shorter than the straight segment (checked in the
    // loop)
    assert!(ratios.iter().all(|&r| r > 0.5 && r <= 1.1), "{ratios:?}");
    assert!(mean < 1.0, "{mean}");
}

// ---------------------------------------------------------------------------------------------
// Given paths.

#[test]
fn a_given_path_is_checked_with_the_same_reasons() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("bottle", 0.7, 0.0, 0.04)], 2.0);
    let good = vec![
        JointPos::new(-1.0, 0.0),
        JointPos::new(-1.0, 2.0),
        JointPos::new(0.6, 2.0),
        JointPos::new(0.6, 0.0),
    ];
    let p = PathPlan::check(&cs, good.clone()).unwrap();
    assert_eq!((p.source, p.segments()), (Source::Given, 3));
    assert!((p.joint_length_rad - JointMetric::default().path_length(&good)).abs() < 1e-12);
    let bad = vec![JointPos::new(-1.0, 0.0), JointPos::new(0.6, 0.0)];
    let e = PathPlan::check(&cs, bad).unwrap_err();
    let NoPath::SegmentBlocked { index: 0, contacts, .. } = &e else { panic!("{e}") };
    assert_eq!(contacts[0].part, Part::Link2);
    assert!(e.to_string().contains(r#"link 2 hits obstacles[0] (circle "bottle")"#), "{e}");
    let e = PathPlan::check(&cs, vec![JointPos::new(-1.0, 0.0), JointPos::ZERO, JointPos::new(0.6, 2.0)])
        .unwrap_err();
    assert!(matches!(e, NoPath::InCollision { end: End::Waypoint(1), .. }), "{e}");
    assert_eq!(PathPlan::check(&cs, vec![]).unwrap_err(), NoPath::Empty);
}

// ---------------------------------------------------------------------------------------------
// Save and load.

#[test]
fn save_and_load_round_trip() {
    let arm = Arm::sim();
    let specs = [circle("c", 0.6, 0.1, 0.05)];
    let cs = cspace(&arm, &specs, 2.0);
    let p = RoadmapParams { nodes: 300, metric: JointMetric::new([1.0, 0.7]).unwrap(), ..Default::default() };
    let rm = Roadmap::build(&cs, &p, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("roadmap.json");
    rm.save(&path).unwrap();
    let back = Roadmap::load(&path, &cs).unwrap();
    assert_eq!(back.nodes(), rm.nodes());
    assert_eq!(back.edges(), rm.edges());
    assert_eq!(back.stats(), rm.stats());
    assert_eq!(back.params(), rm.params());
    let (a, b) = (JointPos::new(-1.0, -1.0), JointPos::new(2.0, 1.5));
    for method in [Method::Astar, Method::RandomWalk] {
        let q1 = rm.query(&cs, a, b, &search(method, true), &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
        let q2 = back.query(&cs, a, b, &search(method, true), &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
        assert_eq!(q1, q2);
    }
    // another scene: moved obstacle, other resolution
    let moved = cspace(&arm, &[circle("c", 0.6, 0.12, 0.05)], 2.0);
    let e = Roadmap::load(&path, &moved).unwrap_err();
    assert!(
        e.to_string()
            .contains("was built for a different scene: the arm, collision settings or obstacles differ"),
        "{e}"
    );
    let e = rm.query(&moved, a, b, &SearchParams::default(), &mut ChaCha8Rng::seed_from_u64(2)).unwrap_err();
    assert!(matches!(e, NoPath::WrongScene { .. }));
    assert!(rm.check_scene(&moved).is_err() && rm.check_scene(&cs).is_ok());
    let coarse = cspace(&arm, &specs, 5.0);
    let e = Roadmap::load(&path, &coarse).unwrap_err();
    assert!(e.to_string().ends_with("resolution 2° in the file, 5° here"), "{e}");
}

#[test]
fn corrupt_files_are_errors() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("c", 0.6, 0.1, 0.05)], 2.0);
    let rm = roadmap(&cs, 100, 1);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("roadmap.json");
    rm.save(&path).unwrap();
    let good = std::fs::read_to_string(&path).unwrap();
    let json: serde_json_value::Value = serde_json_value::from_str(&good);
    let write = |text: &str| {
        let p = dir.path().join("bad.json");
        std::fs::write(&p, text).unwrap();
        Roadmap::load(&p, &cs).unwrap_err().to_string()
    };
    assert!(write(&good[..good.len() / 2]).contains("not a roadmap file"));
    assert!(write("").contains("not a roadmap file"));
    assert!(write(&good.replace("twolink-roadmap", "other")).contains("format is \"other\""));
    assert!(
        write(&good.replace("\"version\":1", "\"version\":7")).contains("format version 7 is not supported")
    );
    assert!(write(&good.replacen("\"draws\"", "\"extra\":1,\"draws\"", 1)).contains("unknown field"));
    // a blocked cell as a node, an edge out of range, an edge through the obstacle
    let blocked = (0..cs.shape()[0])
        .flat_map(|i| (0..cs.shape()[1]).map(move |j| (i, j)))
        .find(|&(i, j)| !cs.is_free_cell(i, j))
        .unwrap();
    let mut j = json.clone();
    j.set_node(0, [blocked.0 as u32, blocked.1 as u32]);
    assert!(write(&j.text()).contains("nodes[0]"), "{}", write(&j.text()));
    let mut j = json.clone();
    j.push_edge([0, 100]);
    assert!(write(&j.text()).contains("must join two nodes below 100"));
    // a far edge: find two nodes whose segment is blocked
    let (a, b) = (0..100u32)
        .flat_map(|a| (a + 1..100).map(move |b| (a, b)))
        .find(|&(a, b)| !cs.segment_free(rm.node(a), rm.node(b)))
        .unwrap();
    let mut j = json.clone();
    j.set_edges(vec![[a, b]]);
    assert!(write(&j.text()).contains("is not collision-free in this C-space"));
    let mut j = json.clone();
    let e0 = rm.edges()[0];
    j.set_edges(vec![e0, e0]);
    assert!(write(&j.text()).contains("out of order or repeated"));
    assert!(
        write(&good.replace("\"joint_weights\":[1.0,1.0]", "\"joint_weights\":[1.0,-1.0]"))
            .contains("joint_weights")
    );
    // unreadable
    let e = Roadmap::load(&dir.path().join("missing.json"), &cs).unwrap_err();
    assert!(matches!(e, Error::File { .. }) && e.to_string().contains("cannot read"));
}

/// A minimal JSON editor for the corrupt-file test (the file has a fixed shape).
mod serde_json_value {
    #[derive(Clone)]
    pub struct Value {
        head: String,
        nodes: Vec<[u32; 2]>,
        edges: Vec<[u32; 2]>,
    }

    pub fn from_str(s: &str) -> Value {
        let n = s.find("\"nodes\":[").unwrap();
        let e = s.find(",\"edges\":[").unwrap();
        let parse = |t: &str| -> Vec<[u32; 2]> {
            t.trim_matches(|c| c == '[' || c == ']')
                .split("],[")
                .filter(|x| !x.is_empty())
                .map(|x| {
                    let v: Vec<u32> = x.split(',').map(|y| y.parse().unwrap()).collect();
                    [v[0], v[1]]
                })
                .collect()
        };
        Value {
            head: s[..n].to_string(),
            nodes: parse(&s[n + 8..e]),
            edges: parse(s[e + 9..].trim_end_matches('}')),
        }
    }

    impl Value {
        pub fn set_node(&mut self, k: usize, c: [u32; 2]) {
            self.nodes[k] = c;
        }
        pub fn push_edge(&mut self, e: [u32; 2]) {
            self.edges.push(e);
        }
        pub fn set_edges(&mut self, e: Vec<[u32; 2]>) {
            self.edges = e;
        }
        pub fn text(&self) -> String {
            let list = |v: &[[u32; 2]]| {
                v.iter().map(|x| format!("[{},{}]", x[0], x[1])).collect::<Vec<_>>().join(",")
            };
            format!("{}\"nodes\":[{}],\"edges\":[{}]}}", self.head, list(&self.nodes), list(&self.edges))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The thesis test (SPEC §5, thesis fig. 4.5–4.7).

/// The joint-space boxes of the thesis test, reconstructed (the thesis prints only the path and
/// says the boxes were placed so that only a multi-segment path exists and that a path of less
/// joint motion exists): both cut the straight line from A to D, neither touches the thesis'
/// own path A → B → C → D. Also in `scenes/thesis-boxes.toml`.
fn thesis_boxes() -> Vec<ObstacleSpec> {
    vec![
        ObstacleSpec::JointBox { name: Some("upper".into()), min_rad: [0.2, 0.0], max_rad: [1.3, 1.5] },
        ObstacleSpec::JointBox { name: Some("lower".into()), min_rad: [-1.5, -2.0], max_rad: [-0.3, -0.6] },
    ]
}

#[test]
fn thesis_test_finds_a_path_around_the_boxes() {
    use std::f64::consts::{FRAC_PI_2, PI};
    let arm = Arm::sim();
    let cs = cspace(&arm, &thesis_boxes(), 1.0);
    let (a, d) = (JointPos::new(3.0 * PI / 4.0, FRAC_PI_2), JointPos::new(-FRAC_PI_2, -FRAC_PI_2));
    let (b, c) = (JointPos::new(1.4835, -2.3562), JointPos::new(-2.3911, 2.5482));
    // the reconstruction is consistent with the thesis: no straight path, the thesis path is free
    assert!(!cs.segment_free(a, d));
    let thesis = PathPlan::check(&cs, vec![a, b, c, d]).unwrap();
    assert!((arm.tip(d) - twolink_kin::Point2::new(-0.4, -0.5)).norm() < 1e-12);
    let rm = roadmap(&cs, 1000, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for method in [Method::Astar, Method::RandomWalk] {
        for cost in [Cost::Joint, Cost::Tip] {
            let p =
                rm.query(&cs, a, d, &SearchParams { method, cost, ..Default::default() }, &mut rng).unwrap();
            assert_eq!(ends(&p), (a, d));
            assert!(p.segments() >= 2);
            assert_collision_free(&cs, &p.waypoints);
            // "a path of less joint motion exists" (thesis): ours is one
            assert!(p.joint_length_rad < thesis.joint_length_rad);
            eprintln!(
                "thesis test {method:?}/{cost:?}: {} segments (raw {}), joint {:.3} rad, tip {:.3} m; thesis path: 3 segments, joint {:.3} rad, tip {:.3} m; waypoints {:?}",
                p.segments(),
                p.raw.len() - 1,
                p.joint_length_rad,
                p.tip_length_m,
                thesis.joint_length_rad,
                thesis.tip_length_m,
                p.waypoints.iter().map(|q| [q.q1, q.q2]).collect::<Vec<_>>()
            );
        }
    }
}

/// In the `tip` mode only the tip is a collision body: a link across an obstacle is no reason,
/// and the paths keep the tip clear (checked densely with the exact tip clearance).
#[test]
fn tip_mode_checks_the_tip_only() {
    use twolink_cspace::CollisionMode;
    let arm = Arm::sim();
    let specs = [circle("bottle", 0.3, 0.0, 0.05)];
    let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    let params = CSpaceParams {
        resolution_rad: 2f64.to_radians(),
        collision: CollisionMode::Tip,
        ..Default::default()
    };
    let cs = CSpace::build(&arm, &obstacles, &params).unwrap();
    // link 1 lies across the bottle, the tip is 0.9 m out: free in this mode
    let (a, b) = (JointPos::ZERO, JointPos::new(0.0, 2.6));
    assert!(!cs.explain(a).is_empty() && cs.is_free(a));
    let rm = roadmap(&cs, 300, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for method in [Method::Astar, Method::RandomWalk, Method::Grid] {
        let p = rm.query(&cs, a, b, &search(method, true), &mut rng).unwrap();
        let step = 0.1f64.to_radians();
        for w in p.waypoints.windows(2) {
            assert!(cs.segment_free_exact(w[0], w[1]));
            let d = w[1] - w[0];
            let n = ((d.q1.abs().max(d.q2.abs())) / step).ceil().max(1.0) as usize;
            for k in 0..=n {
                assert!(cs.checker().tip_clearance(interpolate(w[0], w[1], k as f64 / n as f64)) > 0.0);
            }
        }
    }
    // the tip on the bottle: in collision, the tip (no link contacts claimed)
    let on = arm.ik_closest(twolink_kin::Point2::new(0.3, 0.0), JointPos::new(0.0, 2.0)).unwrap();
    let e = rm.query(&cs, on, b, &SearchParams::default(), &mut rng).unwrap_err();
    let NoPath::InCollision { end: End::Start, contacts, .. } = &e else { panic!("{e}") };
    assert_eq!((contacts.len(), contacts[0].part, contacts[0].obstacle), (1, Part::Tip, 0));
    assert!(e.to_string().ends_with(r#"the tip hits obstacles[0] (circle "bottle")"#), "{e}");
}

#[test]
fn the_public_types_cross_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Roadmap>();
    send_sync::<PathPlan>();
    send_sync::<NoPath>();
    send_sync::<Error>();
}
