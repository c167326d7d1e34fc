//! Every path, every method, over random scenes.

use crate::common::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::{AtomicUsize, Ordering};
use twolink_cspace::ObstacleSpec;
use twolink_kin::{Arm, JointMetric, JointPos};
use twolink_prm::{Method, NoPath, plan_grid};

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
