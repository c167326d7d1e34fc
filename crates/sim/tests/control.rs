//! Identification, the plant model and tuning against independent references: plants of known
//! parameters (the truth the fit must recover), the inverse dynamics of kin, the step test's
//! metrics.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use twolink_ctrl::{PidParams, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos};
use twolink_sim::{
    Drive, Friction, IdentLog, JointControl, Other, PlantModel, PlantParams, Reference, RunOptions, identify,
    run, step_test,
};

/// The thesis' test path (SPEC §5), timed as the thesis did: three segments, each ending at rest
/// (so every waypoint has a stuck phase and a slip).
fn excitation() -> Trajectory {
    let path = [
        JointPos::from_degrees(0.0, 0.0),
        JointPos::from_degrees(60.0, -70.0),
        JointPos::from_degrees(-20.0, 50.0),
        JointPos::from_degrees(30.0, -20.0),
    ];
    Trajectory::new(&path, &TrajectorySpec::default()).unwrap()
}

fn log_of(plant: &PlantParams) -> IdentLog {
    let arm = Arm::lab();
    let joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Pid(PidParams::lab(1))];
    let out =
        run(&arm, plant, &Reference::Trajectory(excitation()), joints, &RunOptions::default(), None).unwrap();
    let mut log = IdentLog::default();
    for s in &out.samples {
        log.t_s.push(s.t_s);
        for j in 0..2 {
            log.q_meas_rad[j].push(s.measured[j]);
            log.command[j].push(s.command[j]);
        }
    }
    log
}

/// `(name, plant)`: the lab plant with one parameter (both joints) scaled.
fn scaled(name: &str, k: f64, seed: u64) -> PlantParams {
    let mut p = PlantParams::lab();
    let mut d = Drive::lab();
    let mut f = Friction::lab();
    match name {
        "drive gain" => d.torque_per_amp_nm = d.torque_per_amp_nm.map(|x| x * k),
        "rotor inertia" => d.rotor_inertia_kg_m2 = d.rotor_inertia_kg_m2.map(|x| x * k),
        "viscous" => f.viscous_nm_s_rad = f.viscous_nm_s_rad.map(|x| x * k),
        "coulomb" => {
            f.coulomb_nm = f.coulomb_nm.map(|x| x * k);
            for j in 0..2 {
                f.breakaway_nm[j] = f.breakaway_nm[j].max(f.coulomb_nm[j]);
            }
        }
        "breakaway" => {
            for j in 0..2 {
                f.breakaway_nm[j] = (f.breakaway_nm[j] * k).max(f.coulomb_nm[j]);
            }
        }
        _ => {}
    }
    p.drive = Some(d);
    p.friction = Some(f);
    if let Some(n) = p.noise.as_mut() {
        n.seed = seed;
    }
    p
}

#[test]
fn identification_recovers_known_plants_within_ten_percent() {
    let arm = Arm::lab();
    let mut cases = vec![("nominal", 1.0)];
    for name in ["drive gain", "rotor inertia", "viscous", "coulomb", "breakaway"] {
        cases.push((name, 0.7));
        cases.push((name, 1.3));
    }
    let mut worst = (0.0f64, String::new());
    for (i, (name, k)) in cases.iter().enumerate() {
        let plant = scaled(name, *k, 11 + i as u64);
        let id = identify(&arm, &log_of(&plant)).unwrap();
        let truth = PlantModel::of(&arm, &plant);
        let f = plant.friction.unwrap();
        for j in 0..2 {
            let got = id.joints[j];
            let Some(breakaway) = got.breakaway_nm else {
                panic!("{name} ×{k}, joint {}: the breakaway was not identified", j + 1)
            };
            let pairs = [
                ("drive gain", got.torque_per_unit_nm, truth.torque_per_unit_nm[j]),
                ("rotor inertia", got.rotor_inertia_kg_m2, truth.rotor_inertia_kg_m2[j]),
                ("viscous", got.viscous_nm_s_rad, truth.viscous_nm_s_rad[j]),
                ("coulomb", got.coulomb_nm, truth.coulomb_nm[j]),
                ("breakaway", breakaway, f.breakaway_nm[j]),
            ];
            for (what, g, t) in pairs {
                let rel = (g - t).abs() / t;
                eprintln!(
                    "{name} ×{k}, joint {}: {what} {g:.5} vs {t:.5} ({:+.1} %)",
                    j + 1,
                    100.0 * (g - t) / t
                );
                if rel.is_nan() || rel > worst.0 {
                    worst = (rel, format!("{name} ×{k}, joint {}: {what} {g} vs {t}", j + 1));
                }
            }
        }
    }
    assert!(worst.0 <= 0.10, "worst relative error {:.3}: {}", worst.0, worst.1);
}

#[test]
fn plant_model_torque_is_kin_plus_the_drive_terms() {
    let arm = Arm::lab();
    let m = PlantModel::of(&arm, &PlantParams::lab());
    let s = twolink_ctrl::Sample {
        t_s: 0.0,
        q: JointPos::new(0.3, -1.1),
        qd: twolink_kin::Vector2::new(-0.4, 0.9),
        qdd: twolink_kin::Vector2::new(1.5, -2.0),
    };
    let rigid = arm.inverse_dynamics(s.q, s.qd, s.qdd);
    let tau = m.torque_nm(&s);
    let d = Drive::lab();
    let f = Friction::lab();
    for j in 0..2 {
        let extra = d.rotor_inertia_kg_m2[j] * s.qdd[j]
            + f.viscous_nm_s_rad[j] * s.qd[j]
            + f.coulomb_nm[j] * (s.qd[j] / twolink_sim::COULOMB_SMOOTHING_RAD_S).tanh();
        assert!((tau[j] - rigid[j] - extra).abs() < 1e-12);
        assert!((m.command(&s)[j] * d.torque_per_unit_nm()[j] - tau[j]).abs() < 1e-12);
    }
    // the ideal plant's model is kin's rigid arm
    let ideal = PlantModel::of(&arm, &PlantParams::ideal());
    assert_eq!(ideal.torque_nm(&s), rigid);
}

#[test]
fn step_test_matches_a_hand_built_step_run() {
    let arm = Arm::lab();
    let gains = [PidParams::lab(0), PidParams::lab(1)];
    let a = step_test(&arm, &PlantParams::lab(), 0, FRAC_PI_4, gains, Other::Free, 2.0).unwrap();
    let reference = Reference::Step { from: JointPos::ZERO, to: JointPos::new(FRAC_PI_4, 0.0), at_s: 0.0 };
    let joints = [JointControl::Pid(gains[0]), JointControl::Free];
    let opts = RunOptions { duration_s: 2.0, ..RunOptions::default() };
    let b = run(&arm, &PlantParams::lab(), &reference, joints, &opts, None).unwrap();
    assert_eq!(a, b);
    assert!(step_test(&arm, &PlantParams::lab(), 2, 1.0, gains, Other::Held, 1.0).is_err());
    // the free joint 2 gets no command
    assert!(a.samples.iter().all(|s| s.command[1] == 0.0));
    let _ = FRAC_PI_2;
}

/// The tuner on the lab plant (one solver sub-step, to keep the test short) with the thesis'
/// test path: what it reports is what an independent step test measures, the reported specs and
/// the noise bound hold, and the tracking stage follows the path at least as well as the step
/// optimum it started from.
#[test]
fn tuned_gains_keep_their_specs_and_follow_the_path_at_least_as_well() {
    use twolink_sim::{TuneSpec, tracking, tune};
    let arm = Arm::lab();
    let plant = PlantParams { substeps: 1, ..PlantParams::lab() };
    let spec = TuneSpec::default();
    let baseline = [PidParams::lab(0), PidParams::lab(1)];
    let path = excitation();
    let tuned = tune(&arm, &plant, &spec, baseline, Some(&path)).unwrap();
    let gains = tuned.params();
    let count_rad = std::f64::consts::TAU / 22_800.0;
    for j in 0..2 {
        let t = &tuned.joints[j];
        let run = step_test(
            &arm,
            &plant,
            j,
            spec.step_rad[j],
            gains,
            Other::Held,
            (2.5 * spec.settling_s[j]).max(2.0),
        )
        .unwrap();
        let m = run.step_metrics(j, 0.0, spec.step_rad[j]).unwrap();
        assert_eq!(m.overshoot_pct, t.metrics.overshoot_pct, "joint {}", j + 1);
        assert_eq!(m.settling_time_2pct_s, t.metrics.settling_time_2pct_s, "joint {}", j + 1);
        assert!(m.overshoot_pct <= spec.overshoot_pct, "joint {}: {m:?}", j + 1);
        assert!(m.settling_time_2pct_s.is_some_and(|s| s <= spec.settling_s[j]), "joint {}: {m:?}", j + 1);
        assert!(t.worst.metrics.overshoot_pct <= spec.robust_overshoot_pct, "joint {}: {:?}", j + 1, t.worst);
        let k = t.params;
        let swing = (k.p + k.d * k.n) * count_rad;
        assert!(
            swing <= spec.noise_command_fraction * k.output_max * (1.0 + 1e-12),
            "joint {}: {swing}",
            j + 1
        );
    }
    let step = [tuned.joints[0].step_params, tuned.joints[1].step_params];
    let after = tracking(&arm, &plant, &path, gains, false).unwrap().max_abs_rad;
    let before = tracking(&arm, &plant, &path, step, false).unwrap().max_abs_rad;
    assert!(
        after[0] / before[0] + after[1] / before[1] <= 2.0 + 1e-9,
        "tracking stage: {after:?} rad against the step optimum's {before:?}"
    );
}
