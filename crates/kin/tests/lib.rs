//! Integration tests of `twolink-kin`: properties (proptest), known answers from the thesis, and
//! independent references (circle intersection for IK, point-mass kinetic energy for M(q)).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI};

use proptest::prelude::*;
use twolink_kin::param::ParamError;
use twolink_kin::{
    Arm, ArmSpec, Elbow, Error, IkSolutions, JointLimits, JointMetric, JointPos, Point2, Preset, Vector2,
    interpolate,
};

fn arms() -> impl Strategy<Value = Arm> {
    prop_oneof![
        Just(Arm::sim()),
        Just(Arm::lab()),
        // random geometry, including a1 < a2 and overhangs
        (0.1f64..1.0, 0.1f64..1.0, 0.01f64..0.2, 0.0f64..0.2, 0.0f64..0.2, 100.0f64..3000.0).prop_map(
            |(a1, a2, w, o1, o2, rho)| {
                let mut p = Preset::Sim.params();
                p.links[0].length_m = a1;
                p.links[1].length_m = a2;
                p.links[0].width_m = w;
                p.links[1].width_m = w * 0.8;
                p.links[0].overhang_m = o1;
                p.links[1].overhang_m = o2;
                p.links[0].density_kg_m3 = rho;
                Arm::new(p).expect("valid random arm")
            }
        ),
    ]
}

/// A point strictly inside the annulus, by radius fraction and angle.
fn inside_point(arm: &Arm, frac: f64, angle: f64) -> Point2 {
    let (lo, hi) = (arm.reach_min_m(), arm.reach_max_m());
    let r = lo + (hi - lo) * frac;
    Point2::new(r * angle.cos(), r * angle.sin())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn fk_of_ik_is_identity_on_both_branches(arm in arms(), frac in 0.001f64..0.999, angle in -PI..PI) {
        let p = inside_point(&arm, frac, angle);
        let sols = arm.ik(p).unwrap();
        let IkSolutions::Two { down, up } = sols else {
            return Err(TestCaseError::fail("expected two solutions strictly inside the annulus"));
        };
        prop_assert!(down.q2 > 0.0 && up.q2 < 0.0);
        for q in [down, up] {
            prop_assert!((arm.tip(q) - p).norm() < 1e-9, "FK(IK(p)) = {:?} != {:?}", arm.tip(q), p);
            prop_assert!(q.q1 > -PI && q.q1 <= PI);
        }
    }

    #[test]
    fn ik_matches_circle_intersection(arm in arms(), frac in 0.01f64..0.99, angle in -PI..PI) {
        // Independent reference: the elbow is where the circle of radius a1 about the base meets
        // the circle of radius a2 about the point.
        let p = inside_point(&arm, frac, angle);
        let (a1, a2) = (arm.a1(), arm.a2());
        let d = p.coords.norm();
        let along = (d * d + a1 * a1 - a2 * a2) / (2.0 * d);
        let across = (a1 * a1 - along * along).max(0.0).sqrt();
        let u = p.coords / d;
        let n = Vector2::new(-u.y, u.x);
        let mut elbows = [u * along + n * across, u * along - n * across];
        let IkSolutions::Two { down, up } = arm.ik(p).unwrap() else { unreachable!() };
        let mut got = [arm.elbow(down).coords, arm.elbow(up).coords];
        let key = |v: &Vector2| (v.x * 1e6).round() as i64;
        elbows.sort_by_key(key);
        got.sort_by_key(key);
        for (e, g) in elbows.iter().zip(&got) {
            prop_assert!((e - g).norm() < 1e-9);
        }
    }

    #[test]
    fn outside_the_annulus_is_an_error(arm in arms(), beyond in 1e-6f64..1.0, inner in 0.0f64..0.999, angle in -PI..PI) {
        let u = Vector2::new(angle.cos(), angle.sin());
        let outer = Point2::from(u * (arm.reach_max_m() + beyond));
        prop_assert!(
            matches!(arm.ik(outer), Err(Error::OutsideWorkspace { .. })),
            "point {:?} outside, got {:?}", outer, arm.ik(outer),
        );
        prop_assert!(!arm.is_reachable(outer));
        let hole = arm.reach_min_m() * inner;
        if arm.reach_min_m() - hole > 1e-9 {
            let p = Point2::from(u * hole);
            let inside_hole = matches!(arm.ik(p), Err(Error::OutsideWorkspace { .. }));
            prop_assert!(inside_hole);
        }
    }

    #[test]
    fn jacobian_matches_central_differences(arm in arms(), q1 in -PI..PI, q2 in -PI..PI) {
        let q = JointPos::new(q1, q2);
        let j = arm.jacobian(q);
        let h = 1e-6;
        for k in 0..2 {
            let dq = if k == 0 { JointPos::new(h, 0.0) } else { JointPos::new(0.0, h) };
            let fd = (arm.tip(q + dq) - arm.tip(q - dq)) / (2.0 * h);
            prop_assert!((fd - j.column(k)).norm() < 1e-8, "column {}: fd {:?} vs {:?}", k, fd, j.column(k));
        }
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(arm in arms(), q2 in -PI..PI) {
        let m = arm.mass_matrix(JointPos::new(0.0, q2));
        prop_assert_eq!(m[(0, 1)], m[(1, 0)]);
        let eig = m.symmetric_eigenvalues();
        prop_assert!(eig.iter().all(|&e| e > 0.0), "eigenvalues {:?}", eig);
    }

    #[test]
    fn mdot_minus_2c_is_skew(arm in arms(), q1 in -PI..PI, q2 in -PI..PI, v1 in -5.0f64..5.0, v2 in -5.0f64..5.0) {
        let (q, qd) = (JointPos::new(q1, q2), Vector2::new(v1, v2));
        let n = arm.mass_matrix_dot(q, qd) - 2.0 * arm.coriolis_matrix(q, qd);
        prop_assert!((n + n.transpose()).norm() < 1e-12 * (1.0 + n.norm()));
        // Ṁ itself against a central difference of M along q̇
        let h = 1e-6;
        let step = JointPos::new(v1 * h, v2 * h);
        let fd = (arm.mass_matrix(q + step) - arm.mass_matrix(q - step)) / (2.0 * h);
        prop_assert!((fd - arm.mass_matrix_dot(q, qd)).norm() < 1e-6 * (1.0 + fd.norm()));
        // C·q̇ as a matrix product equals the vector form
        prop_assert!((arm.coriolis_matrix(q, qd) * qd - arm.coriolis(q, qd)).norm() < 1e-12 * (1.0 + qd.norm_squared()));
    }

    #[test]
    fn kinetic_energy_matches_point_masses(arm in arms(), q1 in -PI..PI, q2 in -PI..PI, v1 in -3.0f64..3.0, v2 in -3.0f64..3.0) {
        // Independent reference: integrate ½ρ|v|² over both bricks with 2×2 Gauss points, exact
        // for the quadratic integrand.
        let (q, qd) = (JointPos::new(q1, q2), Vector2::new(v1, v2));
        let poses = arm.link_poses(q);
        let omega = [v1, v1 + v2];
        let elbow_vel = Vector2::new(-arm.a1() * q1.sin(), arm.a1() * q1.cos()) * v1;
        let g = 1.0 / 3f64.sqrt();
        let mut energy = 0.0;
        for (i, (link, w)) in arm.links().iter().zip(omega).enumerate() {
            let body = link.body();
            let area = (body.x_max_m - body.x_min_m) * 2.0 * body.half_width_m;
            let mass = link.density_kg_m3 * area * link.height_m;
            let origin_vel = if i == 0 { Vector2::zeros() } else { elbow_vel };
            let origin = poses.get(i).translation.vector;
            for gx in [-g, g] {
                for gy in [-g, g] {
                    let local = Point2::new(body.center_x_m() + gx * body.half_length_m(), gy * body.half_width_m);
                    let r = (poses.get(i) * local).coords - origin;
                    let v = origin_vel + Vector2::new(-r.y, r.x) * w;
                    energy += 0.5 * (mass / 4.0) * v.norm_squared();
                }
            }
        }
        let ke = arm.kinetic_energy(q, qd);
        prop_assert!((ke - energy).abs() < 1e-10 * (1.0 + energy), "{} vs {}", ke, energy);
    }

    // the cheap bounds shortcutting uses hold the quadrature between them, and the quadrature
    // the independent dense chord sum (20 000 chords) to 1e-4 relative (the speed has a kink
    // where the tip passes the base, and there the 3-point rule is good to ~1e-5)
    #[test]
    fn tip_length_bounds_hold(arm in arms(), a in prop::array::uniform2(-PI..PI), b in prop::array::uniform2(-PI..PI)) {
        let (a, b) = (JointPos::new(a[0], a[1]), JointPos::new(b[0], b[1]));
        let len = arm.tip_segment_length(a, b);
        let (lo, hi) = arm.tip_segment_length_bounds(a, b);
        prop_assert!(lo <= len * (1.0 + 1e-12) + 1e-15 && len <= hi * (1.0 + 1e-12) + 1e-15, "{lo} {len} {hi}");
        let n = 20_000;
        let dense: f64 = (0..n).map(|k| (arm.tip(interpolate(a, b, (k + 1) as f64 / n as f64)) - arm.tip(interpolate(a, b, k as f64 / n as f64))).norm()).sum();
        prop_assert!((dense - len).abs() <= 1e-4 * len.max(1e-9), "{dense} {len}");
    }

    #[test]
    fn inverse_then_forward_dynamics_round_trips(arm in arms(), q2 in -PI..PI, v in prop::array::uniform2(-5.0f64..5.0), a in prop::array::uniform2(-20.0f64..20.0)) {
        let q = JointPos::new(0.3, q2);
        let (qd, qdd) = (Vector2::from(v), Vector2::from(a));
        let tau = arm.inverse_dynamics(q, qd, qdd);
        prop_assert!((arm.forward_dynamics(q, qd, tau) - qdd).norm() < 1e-9 * (1.0 + qdd.norm()));
    }

    #[test]
    fn closest_ik_is_valid_and_closest(frac in 0.01f64..0.99, angle in -PI..PI, c1 in -3.0f64..3.0, c2 in -3.0f64..3.0) {
        let arm = Arm::sim();
        let p = inside_point(&arm, frac, angle);
        let current = JointPos::new(c1, c2);
        let m = JointMetric::default();
        match arm.ik_closest(p, current) {
            Ok(q) => {
                prop_assert!(arm.within_limits(q));
                for other in arm.ik_valid(p).unwrap() {
                    prop_assert!(m.distance(current, q) <= m.distance(current, other));
                }
            }
            Err(Error::BeyondLimits { solutions, .. }) => {
                prop_assert!(solutions.iter().all(|&q| !arm.within_limits(q)));
            }
            Err(e) => return Err(TestCaseError::fail(format!("unexpected {e}"))),
        }
    }
}

#[test]
fn fk_known_answer_sim_arm() {
    let arm = Arm::sim();
    let q = JointPos::new(FRAC_PI_2, -FRAC_PI_6);
    // elbow straight up at 0.5 m; link 2 points at 60° from X
    let tip = arm.tip(q);
    assert!((tip.x - 0.2).abs() < 1e-12);
    assert!((tip.y - (0.5 + 0.2 * 3f64.sqrt())).abs() < 1e-12);
    let elbow = arm.elbow(q);
    assert!(elbow.x.abs() < 1e-12 && (elbow.y - 0.5).abs() < 1e-12);
    // SPEC §5: the thesis test ends at (-π/2, -π/2) with the tip at (-0.4, -0.5)
    let end = arm.tip(JointPos::new(-FRAC_PI_2, -FRAC_PI_2));
    assert!((end - Point2::new(-0.4, -0.5)).norm() < 1e-12);
}

#[test]
fn ik_of_the_thesis_goal_and_the_closest_branch() {
    let arm = Arm::sim();
    let goal = Point2::new(0.2, -0.5);
    let IkSolutions::Two { down, up } = arm.ik(goal).unwrap() else { panic!("two solutions expected") };
    // hand computation: cos q2 = (0.29 - 0.25 - 0.16) / 0.4 = -0.3
    let q2 = (-0.3f64).acos();
    assert!((down.q2 - q2).abs() < 1e-12 && (up.q2 + q2).abs() < 1e-12);
    for q in [down, up] {
        assert!((arm.tip(q) - goal).norm() < 1e-12);
    }
    // From the start (π/2, -π/6) the elbow-up solution (q2 < 0) is the shorter joint motion:
    // q1 = atan2(-0.5, 0.2) + atan2(0.4·√0.91, 0.5 - 0.12) = -1.190290 + 0.787468 = -0.402822,
    // |(-0.4028 - 1.5708, -1.8755 + 0.5236)| = 2.39 against 4.28 for the other branch.
    let start = JointPos::new(FRAC_PI_2, -FRAC_PI_6);
    let best = arm.ik_closest(goal, start).unwrap();
    assert_eq!(best, up);
    assert!((best.q1 - (-0.402822)).abs() < 1e-6 && (best.q2 - (-1.875489)).abs() < 1e-6);
    assert_eq!(arm.ik_elbow(goal, Elbow::Up).unwrap(), up);
    assert_eq!(arm.ik_elbow(goal, Elbow::Down).unwrap(), down);
}

#[test]
fn boundary_circles_have_one_solution() {
    let arm = Arm::sim();
    let IkSolutions::One(q) = arm.ik(Point2::new(0.0, 0.9)).unwrap() else {
        panic!("one solution on the outer circle")
    };
    assert!((q.q1 - FRAC_PI_2).abs() < 1e-12 && q.q2 == 0.0);
    // the inner circle needs q2 = π, beyond the ±175° limits
    let inner = Point2::new(0.1, 0.0);
    let IkSolutions::One(q) = arm.ik(inner).unwrap() else { panic!("one solution on the inner circle") };
    assert!((q.q2 - PI).abs() < 1e-12 && (arm.tip(q) - inner).norm() < 1e-12);
    match arm.ik_valid(inner) {
        Err(e @ Error::BeyondLimits { .. }) => {
            assert!(e.to_string().contains("only beyond the joint limits"), "{e}");
        }
        other => panic!("expected BeyondLimits, got {other:?}"),
    }
    assert!(!arm.is_reachable(inner));
}

#[test]
fn unreachable_messages_say_why() {
    let arm = Arm::sim();
    let e = arm.ik(Point2::new(1.2, 0.0)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "point (1.2000, 0.0000) m is outside the reachable annulus: its distance from the base is 1.2000 m, \
         the tip reaches 0.1000..0.9000 m"
    );
    assert!(matches!(arm.ik(Point2::new(f64::NAN, 0.0)), Err(Error::Param(ParamError::NonFinite { .. }))));
}

#[test]
fn limits_restrict_the_valid_solutions() {
    let mut p = Preset::Sim.params();
    p.limits = JointLimits { lo: JointPos::new(-PI + 0.1, 0.0), hi: JointPos::new(PI, PI - 0.1) };
    let arm = Arm::new(p).unwrap();
    let goal = Point2::new(0.2, -0.5);
    let valid = arm.ik_valid(goal).unwrap();
    assert_eq!(valid.len(), 1);
    assert!(valid[0].q2 > 0.0);
    assert!(arm.ik_elbow(goal, Elbow::Up).is_err());
    assert!(arm.check_limits(JointPos::new(0.0, -0.1)).is_err());
}

#[test]
fn sim_mass_matrix_known_answer() {
    // Straight arm: M11 is the inertia of both bricks about the base axis,
    // link 1: m L²/3 + m w²/12 = 5/12 + 5·0.01/12, link 2: 4·(0.16 + 0.01)/12 + 4·0.7².
    let m = Arm::sim().mass_matrix(JointPos::ZERO);
    let link1 = 5.0 * 0.25 / 3.0 + 5.0 * 0.01 / 12.0;
    let link2 = 4.0 * 0.17 / 12.0 + 4.0 * 0.49;
    assert!((m[(0, 0)] - (link1 + link2)).abs() < 1e-12);
    // M22: link 2 about the elbow
    assert!((m[(1, 1)] - (4.0 * 0.16 / 3.0 + 4.0 * 0.01 / 12.0)).abs() < 1e-12);
    let masses = Arm::sim().masses().map(|m| m.mass_kg);
    assert!((masses[0] - 5.0).abs() < 1e-12 && (masses[1] - 4.0).abs() < 1e-12);
}

fn rk4_step(arm: &Arm, q: JointPos, qd: Vector2, dt: f64) -> (JointPos, Vector2) {
    let f = |q: JointPos, qd: Vector2| (qd, arm.forward_dynamics(q, qd, Vector2::zeros()));
    let add = |q: JointPos, v: Vector2, s: f64| JointPos::new(q.q1 + v.x * s, q.q2 + v.y * s);
    let (k1q, k1v) = f(q, qd);
    let (k2q, k2v) = f(add(q, k1q, dt / 2.0), qd + k1v * dt / 2.0);
    let (k3q, k3v) = f(add(q, k2q, dt / 2.0), qd + k2v * dt / 2.0);
    let (k4q, k4v) = f(add(q, k3q, dt), qd + k3v * dt);
    let dq = (k1q + 2.0 * k2q + 2.0 * k3q + k4q) / 6.0;
    let dv = (k1v + 2.0 * k2v + 2.0 * k3v + k4v) / 6.0;
    (add(q, dq, dt), qd + dv * dt)
}

#[test]
fn torque_free_motion_conserves_energy() {
    for arm in [Arm::sim(), Arm::lab()] {
        for (q0, v0) in [
            (JointPos::new(0.0, 0.5), Vector2::new(1.0, -2.0)),
            (JointPos::new(1.0, -2.0), Vector2::new(-0.5, 3.0)),
            (JointPos::new(-2.0, 0.1), Vector2::new(2.0, 0.0)),
        ] {
            let e0 = arm.kinetic_energy(q0, v0);
            let (mut q, mut qd) = (q0, v0);
            let mut worst = 0.0f64;
            for _ in 0..5000 {
                (q, qd) = rk4_step(&arm, q, qd, 1e-3);
                worst = worst.max((arm.kinetic_energy(q, qd) - e0).abs() / e0);
            }
            assert!(worst < 1e-6, "relative energy drift {worst:e} for {q0:?}, {v0:?}");
            // and the motion is not trivial: the joints exchanged momentum
            assert!((qd - v0).norm() > 0.1, "{qd:?} vs {v0:?}");
        }
    }
}

#[test]
fn invalid_parameters_name_the_field() {
    let mut p = Preset::Lab.params();
    p.links[0].width_m = f64::NAN;
    assert_eq!(Arm::new(p).unwrap_err().to_string(), "link_widths_m[0] must be a finite number, got NaN");

    let mut p = Preset::Sim.params();
    p.links[1].overhang_m = -0.01;
    assert!(
        matches!(Arm::new(p), Err(ref e @ Error::Param(ParamError::OutOfRange { .. })) if e.field().as_deref() == Some("link_overhangs_m[1]"))
    );

    let spec: ArmSpec = toml::from_str("joint_limits_deg = [[-180.0, 175.0], [-175.0, 175.0]]").unwrap();
    let e = spec.build().unwrap_err();
    assert!(e.to_string().starts_with("joint_limits_deg[0][0] = -180 is out of range"), "{e}");

    let spec: ArmSpec = toml::from_str("joint_limits_deg = [[-170.0, 175.0], [10.0, -10.0]]").unwrap();
    assert!(matches!(spec.build(), Err(Error::LimitsNotOrdered { joint: 1, .. })));

    // +180° is allowed, (-180°, 180°]
    let spec: ArmSpec = toml::from_str("joint_limits_deg = [[-179.0, 180.0], [-175.0, 175.0]]").unwrap();
    assert!(spec.build().is_ok());

    let unknown = toml::from_str::<ArmSpec>("preset = \"sim\"\nlink_length_m = [0.5, 0.4]");
    assert!(unknown.unwrap_err().to_string().contains("unknown field `link_length_m`"));
}

#[test]
fn spec_round_trips_and_presets_differ() {
    let lab = Arm::lab();
    let spec = ArmSpec::explicit(Preset::Lab, &lab);
    let text = toml::to_string(&spec).unwrap();
    let back: ArmSpec = toml::from_str(&text).unwrap();
    let rebuilt = back.build().unwrap();
    assert_eq!(rebuilt.params().links, lab.params().links);
    assert!((rebuilt.limits().hi.q1 - lab.limits().hi.q1).abs() < 1e-15);
    assert_eq!(toml::from_str::<ArmSpec>("preset = \"real\"").unwrap().preset, Preset::Lab);
    assert_ne!(Arm::sim().a1(), lab.a1());
    assert!(lab.links().iter().all(|l| l.overhang_m > 0.0));
}

#[test]
fn joint_pos_serialises_as_an_array() {
    #[derive(serde::Deserialize)]
    struct T {
        q: JointPos,
    }
    let t: T = toml::from_str("q = [0.5, -1.0]").unwrap();
    assert_eq!(t.q, JointPos::new(0.5, -1.0));
}

#[test]
fn interpolation_and_tip_length() {
    let (a, b) = (JointPos::new(-1.0, 0.5), JointPos::new(2.0, -1.5));
    let mid = interpolate(a, b, 0.5);
    assert_eq!(mid, JointPos::new(0.5, -0.5));
    // Tip length by a dense polyline (a second method) agrees with the quadrature.
    let arm = Arm::sim();
    let n = 200_000;
    let dense: f64 = (0..n)
        .map(|k| {
            let (s0, s1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
            (arm.tip(interpolate(a, b, s1)) - arm.tip(interpolate(a, b, s0))).norm()
        })
        .sum();
    let quad = arm.tip_segment_length(a, b);
    assert!((dense - quad).abs() < 1e-8 * quad, "{dense} vs {quad}");
    assert_eq!(arm.tip_path_length(&[a]), 0.0);
    assert!((arm.tip_path_length(&[a, mid, b]) - quad).abs() < 1e-9);
}
