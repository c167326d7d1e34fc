//! The imperfections, each against a closed form or a property.

use std::f64::consts::TAU;

use twolink_kin::{Arm, JointPos};
use twolink_sim::{Drive, Encoder, Friction, Noise, Plant, PlantParams};

/// Friction only, joint 1 held by a huge breakaway torque: joint 2 alone is `J q̈ = τ − τ_c − b q̇`.
fn friction_params(b: f64, c: f64, s: f64) -> PlantParams {
    PlantParams {
        friction: Some(Friction {
            viscous_nm_s_rad: [0.0, b],
            coulomb_nm: [1e4, c],
            breakaway_nm: [1e4, s],
            stick_velocity_rad_s: 1e-3,
        }),
        ..PlantParams::ideal()
    }
}

#[test]
fn stiction_holds_below_breakaway_and_releases_above() {
    let arm = Arm::lab();
    let p = friction_params(0.05, 0.2, 0.3);
    let mut plant = Plant::new(&arm, &p, JointPos::ZERO).unwrap();
    for _ in 0..1000 {
        plant.step([0.0, 0.29]).unwrap();
    }
    // the friction constraint is solved with a tiny compliance: it creeps by nanoradians
    assert!(plant.state().q.q2.abs() < 1e-7, "held: {}", plant.state().q.q2);
    for _ in 0..100 {
        plant.step([0.0, 0.31]).unwrap();
    }
    assert!(plant.state().q.q2 > 1e-4, "released: {}", plant.state().q.q2);
    let q1 = plant.state().q.q1;
    // one Gauss–Seidel pass per sub-step: against the coupling of the accelerating joint 2 the
    // held joint creeps (0.7 mrad here, 2.6 encoder counts; 4 passes would make it 0.1 mrad)
    assert!(q1.abs() < 1e-3, "joint 1 held by its breakaway torque while joint 2 swings: {q1}");
}

#[test]
fn coulomb_and_viscous_friction_match_the_closed_form() {
    let arm = Arm::lab();
    let (b, c, tau) = (0.05, 0.2, 0.5);
    let p = friction_params(b, c, c);
    let j2 = arm.mass_matrix(JointPos::ZERO)[(1, 1)];
    let mut plant = Plant::new(&arm, &p, JointPos::ZERO).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        plant.step([0.0, tau]).unwrap();
        let t = plant.state().t_s;
        // from rest: q̇(t) = (τ − τ_c)/b · (1 − e^(−b t / J))
        let expected = (tau - c) / b * (1.0 - (-b * t / j2).exp());
        worst = worst.max((plant.state().qd.y - expected).abs() / expected);
    }
    assert!(worst < 0.01, "relative velocity error {worst}");
}

#[test]
fn a_free_joint_conserves_angular_momentum() {
    // τ1 = 0 and q1 is cyclic: p1 = (M·q̇)₁ stays 0 while joint 2 is driven
    let arm = Arm::sim();
    let mut plant = Plant::new(&arm, &PlantParams::ideal(), JointPos::new(0.3, 0.4)).unwrap();
    let mut max_p1: f64 = 0.0;
    let mut max_qd1: f64 = 0.0;
    let mut max_coupling: f64 = 0.0;
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        plant.step([0.0, 2.0 * (4.0 * t).sin()]).unwrap();
        let s = plant.state();
        let p = arm.mass_matrix(s.q) * s.qd;
        max_p1 = max_p1.max(p.x.abs());
        max_qd1 = max_qd1.max(s.qd.x.abs());
        // the momentum joint 2's motion puts into p1, which joint 1's motion must cancel
        max_coupling = max_coupling.max((arm.mass_matrix(s.q)[(0, 1)] * s.qd.y).abs());
    }
    println!(
        "free joint: max |p1| = {max_p1:.2e}, max |M12·q̇2| = {max_coupling:.2e}, max |q̇1| = {max_qd1:.2}"
    );
    assert!(max_qd1 > 0.1, "joint 2's motion swings joint 1: {max_qd1}");
    assert!(max_p1 < 5e-3 * max_coupling, "p1 = {max_p1}, coupling {max_coupling}");
}

#[test]
fn encoder_reads_whole_counts_from_the_start_pose() {
    let arm = Arm::lab();
    let p = PlantParams { encoder: Some(Encoder::lab()), ..PlantParams::ideal() };
    let start = JointPos::new(0.123456, -0.5);
    let mut plant = Plant::new(&arm, &p, start).unwrap();
    assert_eq!(plant.measured(), start, "zeroed at the start pose");
    let res = TAU / 22_800.0;
    for _ in 0..300 {
        plant.step([0.3, -0.2]).unwrap();
        let (m, q) = (plant.measured(), plant.state().q);
        for j in 0..2 {
            let counts = (m[j] - start[j]) / res;
            assert!((counts - counts.round()).abs() < 1e-6, "whole counts: {counts}");
            assert!((m[j] - q[j]).abs() <= 0.5 * res + 1e-12, "within half a count");
        }
    }
}

#[test]
fn noise_is_seeded_and_has_the_asked_spread() {
    let arm = Arm::sim();
    let reading = |seed: u64| {
        let p = PlantParams { noise: Some(Noise { std_rad: [1e-3, 2e-3], seed }), ..PlantParams::ideal() };
        let mut plant = Plant::new(&arm, &p, JointPos::ZERO).unwrap();
        (0..4000)
            .map(|_| {
                plant.step([0.0, 0.0]).unwrap();
                plant.measured()
            })
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (reading(5), reading(5), reading(6));
    assert_eq!(a, b, "same seed, same noise");
    assert_ne!(a, c);
    for (j, std) in [(0, 1e-3), (1, 2e-3)] {
        let n = a.len() as f64;
        let mean = a.iter().map(|q| q[j]).sum::<f64>() / n;
        let var = a.iter().map(|q| (q[j] - mean).powi(2)).sum::<f64>() / n;
        // 4000 samples: the sample std is within ~3 % of the true one
        assert!((var.sqrt() / std - 1.0).abs() < 0.06, "joint {j}: std {}", var.sqrt());
        assert!(mean.abs() < 4.0 * std / n.sqrt(), "joint {j}: mean {mean}");
    }
}

#[test]
fn drive_scales_clamps_and_lags() {
    let arm = Arm::lab();
    let drive = Drive { current_time_constant_s: 0.0, rotor_inertia_kg_m2: [0.0; 2], ..Drive::lab() };
    let p = PlantParams { drive: Some(drive), ..PlantParams::ideal() };
    let mut plant = Plant::new(&arm, &p, JointPos::ZERO).unwrap();
    let per_unit = drive.torque_per_unit_nm();
    assert_eq!(plant.torque_per_unit_nm(), per_unit);
    let a = plant.step([1.0, -10.0]).unwrap();
    assert!((a.torque_nm.x - per_unit[0]).abs() < 1e-12);
    assert_eq!(a.command, [1.0, -twolink_ctrl::LAB_OUTPUT_LIMIT], "clamped at the ±10 V of the DAC");
    assert!((a.current_a[1] + 10.0 * drive.amps_per_volt[1]).abs() < 1e-12, "-3.14 → -10 V");

    // with the current loop: after one step of 1 ms the current is 1 − e^(−1 ms/τ) of its set-point
    let lagged = Drive { current_time_constant_s: 1e-3, ..drive };
    let p = PlantParams { drive: Some(lagged), ..PlantParams::ideal() };
    let mut plant = Plant::new(&arm, &p, JointPos::ZERO).unwrap();
    let a = plant.step([1.0, 0.0]).unwrap();
    assert!((a.torque_nm.x / per_unit[0] - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
}

#[test]
fn rotor_inertia_slows_the_joint() {
    let arm = Arm::lab();
    let accel = |rotor: f64| {
        let drive = Drive { rotor_inertia_kg_m2: [0.0, rotor], current_time_constant_s: 0.0, ..Drive::lab() };
        let friction = Friction {
            coulomb_nm: [1e4, 0.0],
            breakaway_nm: [1e4, 0.0],
            viscous_nm_s_rad: [0.0; 2],
            ..Friction::lab()
        };
        let p = PlantParams {
            drive: Some(drive),
            friction: Some(friction),
            step_s: 1e-4,
            ..PlantParams::ideal()
        };
        let mut plant = Plant::new(&arm, &p, JointPos::ZERO).unwrap();
        plant.step([0.0, 1.0]).unwrap();
        plant.state().qd.y / 1e-4
    };
    let j2 = arm.mass_matrix(JointPos::ZERO)[(1, 1)];
    let ratio = accel(0.01) / accel(0.0);
    assert!((ratio - j2 / (j2 + 0.01)).abs() < 1e-4, "{ratio}");
}

#[test]
fn bad_parameters_name_the_field() {
    let arm = Arm::sim();
    let mut p = PlantParams::lab();
    if let Some(f) = p.friction.as_mut() {
        f.breakaway_nm[1] = 0.01;
    }
    let e = Plant::new(&arm, &p, JointPos::ZERO).unwrap_err();
    assert!(e.to_string().starts_with("plant.friction.breakaway_nm[1]: the breakaway torque"), "{e}");
    let p = PlantParams { step_s: f64::NAN, ..PlantParams::ideal() };
    assert_eq!(
        Plant::new(&arm, &p, JointPos::ZERO).unwrap_err().to_string(),
        "plant.step_s must be a finite number, got NaN"
    );
    let e = Plant::new(&arm, &PlantParams::ideal(), JointPos::new(4.0, 0.0)).unwrap_err();
    assert!(e.to_string().starts_with("start pose: q1 = 4.000000 rad"), "{e}");
    let mut plant = Plant::new(&arm, &PlantParams::ideal(), JointPos::ZERO).unwrap();
    assert!(plant.step([f64::NAN, 0.0]).is_err());
}
