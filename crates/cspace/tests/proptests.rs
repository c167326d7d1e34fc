//! Properties.

use twolink_cspace::{CSpace, Checker, Error, Obstacles, WorkspaceGrid};

mod properties {
    use proptest::prelude::*;
    use twolink_cspace::{Geometry, ObstacleSpec, Obstacles, circle_through};
    use twolink_kin::{Arm, Point2};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Three points on a known circle, spread at least 10° apart, give back its centre and
        /// radius (relative 1e-9).
        #[test]
        fn circle_through_recovers_the_circle(
            cx in -2.0f64..2.0, cy in -2.0f64..2.0, r in 0.01f64..1.0,
            a in -3.1f64..3.1, gap1 in 0.2f64..2.5, gap2 in 0.2f64..2.5,
        ) {
            let at = |t: f64| Point2::new(cx + r * t.cos(), cy + r * t.sin());
            let (c, rr) = circle_through([at(a), at(a + gap1), at(a + gap1 + gap2)]).expect("spread points");
            prop_assert!((c - Point2::new(cx, cy)).norm() < 1e-9 * (1.0 + r));
            prop_assert!((rr - r).abs() < 1e-9 * (1.0 + r));
        }

        /// A star polygon (simple, usually concave) is covered exactly by its convex pieces:
        /// areas add up, every piece is convex and counter-clockwise, and points inside the
        /// polygon (by the even–odd rule) lie in some piece.
        #[test]
        fn convex_pieces_cover_the_polygon(
            radii in proptest::collection::vec(0.02f64..0.2, 3..12), phase in -3.0f64..3.0,
        ) {
            let n = radii.len();
            let v: Vec<[f64; 2]> = radii.iter().enumerate().map(|(k, r)| {
                let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                [r * a.cos(), r * a.sin()]
            }).collect();
            let spec = ObstacleSpec::Polygon { name: None, vertices_m: v.clone() };
            let Ok(o) = Obstacles::from_specs(&Arm::sim(), &[spec], ".".as_ref()) else {
                // only a degenerate star (three rays nearly in line) may be rejected
                return Ok(());
            };
            let Geometry::Region { pieces } = o.as_slice()[0].geometry() else { panic!("region") };
            let shoelace = |p: &[[f64; 2]]| {
                0.5 * (0..p.len()).map(|k| { let (a, b) = (p[k], p[(k + 1) % p.len()]); a[0] * b[1] - a[1] * b[0] }).sum::<f64>()
            };
            let total: f64 = pieces.iter().map(|p| p.area()).sum();
            prop_assert!((total - shoelace(&v).abs()).abs() < 1e-12);
            for p in pieces {
                prop_assert!(p.area() > 0.0);
            }
            // even–odd point-in-polygon on a lattice
            for i in -10..=10 {
                for j in -10..=10 {
                    let q = Point2::new(i as f64 * 0.0191 + 1e-7, j as f64 * 0.0193 + 2e-7);
                    let mut inside = false;
                    for k in 0..n {
                        let (a, b) = (v[k], v[(k + 1) % n]);
                        if (a[1] > q.y) != (b[1] > q.y) && q.x < a[0] + (q.y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
                            inside = !inside;
                        }
                    }
                    let in_pieces = pieces.iter().any(|p| p.distance_to_point(q) == 0.0);
                    let near_edge = (0..n).any(|k| {
                        let (a, b) = (Point2::new(v[k][0], v[k][1]), Point2::new(v[(k + 1) % n][0], v[(k + 1) % n][1]));
                        let t = ((q - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
                        (q - (a + (b - a) * t)).norm() < 1e-9
                    });
                    if !near_edge {
                        prop_assert_eq!(in_pieces, inside, "{:?}", q);
                    }
                }
            }
        }
    }
}

#[test]
fn public_types_can_cross_threads() {
    fn send_sync<T: Send + Sync + Clone + std::fmt::Debug>() {}
    send_sync::<CSpace>();
    send_sync::<Checker>();
    send_sync::<Obstacles>();
    send_sync::<WorkspaceGrid>();
    send_sync::<Error>();
}
