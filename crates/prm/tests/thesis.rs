//! The thesis test (SPEC §5, thesis fig. 4.5–4.7).

use crate::common::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles, Part};
use twolink_kin::{Arm, JointPos, interpolate};
use twolink_prm::{Cost, End, Error, Method, NoPath, PathPlan, Roadmap, SearchParams};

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
