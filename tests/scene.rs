//! The built-in default scene: valid, and the bottle where the thesis had it.

use twolink::Scene;
use twolink::cspace::CSpace;
use twolink::kin::JointPos;

#[test]
fn the_bottle_blocks_the_open_arm_from_about_5_to_30_degrees() {
    let scene = Scene::default_scene();
    assert_eq!(scene.arm.a1(), 0.45);
    assert_eq!(scene.obstacles.get(0).unwrap().kind(), "taught-circle");
    let cs = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).unwrap();
    // q1 (whole degrees) at which the arm with joint 2 fully open (q2 = 0) is blocked
    let blocked: Vec<i32> =
        (-175..=175).filter(|d| !cs.is_free(JointPos::from_degrees(*d as f64, 0.0))).collect();
    let (lo, hi) = (*blocked.first().unwrap(), *blocked.last().unwrap());
    assert_eq!(blocked.len() as i32, hi - lo + 1, "one blocked interval: {blocked:?}");
    assert!((5..=10).contains(&lo) && (25..=30).contains(&hi), "blocked from {lo}° to {hi}°");
    // the exact checker agrees: the middle of the interval collides, its ends ± 3° do not
    let c = cs.checker();
    assert!(!c.is_free_exact(JointPos::from_degrees(17.5, 0.0), 0.0));
    assert!(c.is_free_exact(JointPos::from_degrees((lo - 3) as f64, 0.0), scene.cspace.margin_m));
    assert!(c.is_free_exact(JointPos::from_degrees((hi + 3) as f64, 0.0), scene.cspace.margin_m));
    // with joint 2 folded the arm passes: at every blocked q1 some q2 is free
    for d in lo..=hi {
        assert!((-175..=175).any(|q2| cs.is_free(JointPos::from_degrees(d as f64, q2 as f64))), "q1 = {d}°");
    }
    // start and goal are free, the straight segment between them is not
    let q = &scene.queries[0];
    let twolink::Goal::Joint(goal) = q.goal else { panic!("a joint goal") };
    assert!(cs.is_free(q.start) && cs.is_free(goal));
    assert!(!cs.segment_free(q.start, goal));
    assert!((goal.q1 - 2.0 * std::f64::consts::FRAC_PI_3).abs() < 1e-15);
    assert!((goal.q2 + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    // the taught circle: a 10 cm bottle 0.56 m out at 17.5°
    let twolink::cspace::Geometry::Circle { center, radius_m } = scene.obstacles.get(0).unwrap().geometry()
    else {
        panic!("a circle")
    };
    assert!((radius_m - 0.05).abs() < 1e-4, "{radius_m}");
    assert!((center.coords.norm() - 0.56).abs() < 1e-4);
    assert!((center.y.atan2(center.x).to_degrees() - 17.5).abs() < 0.01);
    eprintln!(
        "bottle: centre ({:.4}, {:.4}) m, radius {:.4} m; q2 = 0 blocked for q1 in [{lo}°, {hi}°]",
        center.x, center.y, radius_m
    );
}

#[test]
fn overrides_are_applied_and_validated() {
    let scene = Scene::default_scene();
    let o = twolink::Overrides { seed: Some(9), plant: Some(twolink::sim::PlantPreset::Ideal), method: None };
    let s = scene.with_overrides(&o).unwrap();
    assert_eq!(s.spec.roadmap.seed, 9);
    assert!(s.plant.drive.is_none() && s.plant.friction.is_none());
    // without a drive the controller's output is torque: the gain is output_to_torque_nm (1)
    assert_eq!(s.output_gain, [1.0, 1.0]);
}
