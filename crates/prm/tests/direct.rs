//! The cold single-query planner (`direct.rs`): every path checked densely against the exact
//! geometry, independently of the planner's own checks; the same seed gives the same path; a
//! query with no path runs out of draws and the grid planner proves it; the ends are judged with
//! the same reasons as everywhere.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions

use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles, Part};
use twolink_kin::{Arm, JointMetric, JointPos, interpolate};
use twolink_prm::{DirectParams, End, NoPath, SearchParams, Source, plan_direct, plan_grid};

fn cspace(arm: &Arm, specs: &[ObstacleSpec], resolution_deg: f64) -> CSpace {
    let obstacles = Obstacles::from_specs(arm, specs, ".".as_ref()).unwrap();
    let params = CSpaceParams { resolution_rad: resolution_deg.to_radians(), ..Default::default() };
    CSpace::build(arm, &obstacles, &params).unwrap()
}

fn circle(x: f64, y: f64, r: f64) -> ObstacleSpec {
    ObstacleSpec::Circle { name: None, center_m: [x, y], radius_m: r }
}

fn jbox(min: [f64; 2], max: [f64; 2]) -> ObstacleSpec {
    ObstacleSpec::JointBox { name: None, min_rad: min, max_rad: max }
}

/// Every 0.05° along every segment collision-free by the exact geometry (with the margin) and
/// inside the limits.
fn assert_dense_free(cs: &CSpace, path: &[JointPos]) {
    let step = 0.05f64.to_radians();
    let margin = cs.params().margin_m;
    for w in path.windows(2) {
        let d = w[1] - w[0];
        let n = (d.q1.abs().max(d.q2.abs()) / step).ceil().max(1.0) as usize;
        for k in 0..=n {
            let q = interpolate(w[0], w[1], k as f64 / n as f64);
            assert!(cs.limits().contains(q), "{q} beyond the limits");
            assert!(cs.checker().is_free_exact(q, margin), "{q} collides on {} → {}", w[0], w[1]);
        }
    }
}

fn clutter(arm: &Arm) -> CSpace {
    let specs = [
        circle(0.55, 0.25, 0.06),
        circle(0.35, -0.45, 0.07),
        circle(-0.5, 0.4, 0.08),
        circle(0.1, 0.75, 0.05),
        circle(-0.3, -0.6, 0.06),
        circle(0.8, -0.1, 0.05),
    ];
    cspace(arm, &specs, 1.0)
}

#[test]
fn paths_are_collision_free_everywhere_and_end_where_asked() {
    let arm = Arm::sim();
    let cs = clutter(&arm);
    let metric = JointMetric::default();
    let lim = *cs.limits();
    // a fixed lattice of start/goal pairs over the free configurations
    let mut solved = 0;
    let mut tried = 0;
    for a in 0..6 {
        for b in 0..6 {
            let s = JointPos::new(lim.lo.q1 + (a as f64 + 0.3) * 0.95, lim.lo.q2 + (b as f64 + 0.6) * 0.9);
            let g = JointPos::new(lim.hi.q1 - (b as f64 + 0.4) * 0.9, lim.hi.q2 - (a as f64 + 0.2) * 0.95);
            if !cs.is_free(s) || !cs.is_free(g) {
                continue;
            }
            tried += 1;
            let d = plan_direct(&cs, s, g, &DirectParams::default()).unwrap();
            let Some(p) = d.path else {
                // out of draws: only when the grid planner finds no path either
                assert!(plan_grid(&cs, &metric, s, g, &SearchParams::default()).is_err());
                continue;
            };
            solved += 1;
            assert_eq!(p.source, Source::Direct);
            assert_eq!((p.waypoints[0], *p.waypoints.last().unwrap()), (s, g));
            assert_dense_free(&cs, &p.waypoints);
            assert_dense_free(&cs, &p.raw);
            // shortcutting never lengthens the path
            assert!(p.joint_length_rad <= metric.path_length(&p.raw) + 1e-9);
            assert!((p.joint_length_rad - metric.path_length(&p.waypoints)).abs() < 1e-12);
        }
    }
    assert!(tried >= 10 && solved >= tried / 2, "{solved} of {tried}");
}

#[test]
fn through_a_narrow_gap_and_close_to_the_grid_optimum() {
    let arm = Arm::sim();
    // a wall in joint space with a 0.3 rad gap at q2 in (1.0, 1.3)
    let cs = cspace(&arm, &[jbox([-0.2, -3.1], [0.2, 1.0]), jbox([-0.2, 1.3], [0.2, 3.1])], 1.0);
    let (s, g) = (JointPos::new(-1.0, 0.0), JointPos::new(1.0, 0.0));
    let p = plan_direct(&cs, s, g, &DirectParams::default()).unwrap().path.unwrap();
    assert_dense_free(&cs, &p.waypoints);
    // the shortest path bends at the lower corners of the gap, (±0.2, 1.0): 2·hypot(0.8, 1.0) + 0.4;
    // the 8-connected grid optimum is up to 8.2 % longer than the continuous one
    let grid = plan_grid(
        &cs,
        &JointMetric::default(),
        s,
        g,
        &SearchParams { shortcut: false, ..Default::default() },
    )
    .unwrap();
    assert!(
        p.joint_length_rad <= grid.joint_length_rad * 1.02,
        "{} vs {}",
        p.joint_length_rad,
        grid.joint_length_rad
    );
    assert!(p.joint_length_rad >= 2.0 * 0.8f64.hypot(1.0) + 0.4 - 1e-6);
}

#[test]
fn same_seed_same_path_bit_for_bit() {
    let arm = Arm::sim();
    let cs = clutter(&arm);
    let metric = JointMetric::default();
    // the first pair of a lattice that has a path but no straight one
    let pairs = (0..8).flat_map(|a| {
        (0..8).map(move |b| {
            (
                JointPos::new(-2.8 + 0.7 * a as f64, 2.5 - 0.6 * b as f64),
                JointPos::new(2.6 - 0.65 * b as f64, -2.4 + 0.7 * a as f64),
            )
        })
    });
    let (s, g) = pairs
        .filter(|(s, g)| cs.is_free(*s) && cs.is_free(*g) && !cs.segment_free_exact(*s, *g))
        .find(|(s, g)| plan_grid(&cs, &metric, *s, *g, &SearchParams::default()).is_ok())
        .unwrap();
    let run = |seed| plan_direct(&cs, s, g, &DirectParams { seed, ..Default::default() }).unwrap();
    let (a, b) = (run(7), run(7));
    assert_eq!(a, b);
    assert!(a.path.is_some(), "{s} → {g}: {:?}", a.stats);
    assert!(a.path.unwrap().raw.len() > 2);
}

#[test]
fn no_path_runs_out_of_draws_and_the_grid_proves_it() {
    let arm = Arm::sim();
    // a post within link 1's reach blocks a whole band of q1: the C-space (no wrap-around) splits
    let cs = cspace(&arm, &[circle(0.0, 0.3, 0.05)], 2.0);
    let (s, g) = (JointPos::new(0.0, 0.5), JointPos::new(2.6, 0.5));
    let d = plan_direct(&cs, s, g, &DirectParams { max_samples: 300, ..Default::default() }).unwrap();
    assert!(d.path.is_none());
    assert_eq!(d.stats.samples, 300);
    let e = plan_grid(&cs, &JointMetric::default(), s, g, &SearchParams::default()).unwrap_err();
    assert!(matches!(e, NoPath::Separated { .. }), "{e}");
}

#[test]
fn ends_in_collision_or_beyond_the_limits_say_why() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle(0.6, 0.0, 0.05)], 1.0);
    let free = JointPos::new(1.5, 0.0);
    let e = plan_direct(&cs, JointPos::new(0.0, 0.0), free, &DirectParams::default()).unwrap_err();
    let NoPath::InCollision { end, contacts, .. } = &e else { panic!("{e}") };
    assert_eq!(*end, End::Start);
    assert_eq!(contacts[0].part, Part::Link2);
    let e = plan_direct(&cs, free, JointPos::new(0.0, 4.0), &DirectParams::default()).unwrap_err();
    assert!(matches!(e, NoPath::BeyondLimits { end: End::Goal, joint: 1, .. }), "{e}");
    // start = goal: the one-waypoint path
    let p = plan_direct(&cs, free, free, &DirectParams::default()).unwrap().path.unwrap();
    assert_eq!(p.waypoints, vec![free]);
}

/// Around an off-centre joint box, one way is much shorter than the other. One RRT-Connect run
/// takes the long way for some seeds, and no shortcut brings it back; the cheapest of three
/// independent runs takes it for fewer. Every path is dense-checked.
#[test]
fn more_tries_take_the_short_way_round_more_often() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[jbox([-0.5, -0.3], [0.5, 1.5])], 1.0);
    let (s, g) = (JointPos::new(-1.5, 0.0), JointPos::new(1.5, 0.0));
    // below the box, round its lower corners
    let shortest = 2.0 * 1.0f64.hypot(0.3) + 1.0;
    let short_ways = |tries: usize| {
        (1..=24u64)
            .filter(|&seed| {
                let d = plan_direct(&cs, s, g, &DirectParams { seed, tries, ..Default::default() }).unwrap();
                let p = d.path.unwrap();
                assert_dense_free(&cs, &p.waypoints);
                assert!(p.joint_length_rad >= shortest - 1e-6);
                assert!(d.stats.solved_tries >= 1 && d.stats.solved_tries <= tries);
                p.joint_length_rad <= shortest * 1.05
            })
            .count()
    };
    let (one, three) = (short_ways(1), short_ways(3));
    eprintln!("short way: {one} of 24 seeds with one try, {three} with three");
    assert!(three > one && three >= 22, "{three} vs {one}");
}
