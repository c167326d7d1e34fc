//! Queries and reasons.

use crate::common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{CSpace, ObstacleSpec, Part};
use twolink_kin::{Arm, JointMetric, JointPos};
use twolink_prm::{
    Cost, End, Fallback, Method, NoPath, Roadmap, RoadmapParams, SearchParams, Source, Sparse, plan_grid,
};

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
