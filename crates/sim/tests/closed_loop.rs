//! The closed loop: properties that hold whatever the tuning (steady state, feed-forward,
//! determinism, free joints), and the thesis' tests on the lab plant within bands around the
//! measured values.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use twolink_ctrl::{PidParams, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos};
use twolink_sim::{COLUMNS, JointControl, PlantParams, Reference, RunOptions, run};

fn sim_gains() -> [JointControl; 2] {
    [JointControl::Pid(PidParams::sim(0)), JointControl::Pid(PidParams::sim(1))]
}

fn lab_gains() -> [JointControl; 2] {
    [JointControl::Pid(PidParams::lab(0)), JointControl::Pid(PidParams::lab(1))]
}

fn step(joint: usize, target: f64) -> Reference {
    let mut to = JointPos::ZERO;
    if joint == 0 {
        to.q1 = target;
    } else {
        to.q2 = target;
    }
    Reference::Step { from: JointPos::ZERO, to, at_s: 0.0 }
}

fn lab_path() -> Reference {
    let goal = JointPos::new(2.0 * PI / 3.0, -FRAC_PI_2);
    Reference::Trajectory(Trajectory::new(&[JointPos::ZERO, goal], &TrajectorySpec::default()).unwrap())
}

#[test]
fn ideal_plant_with_sim_gains_settles_on_the_step() {
    let opts = RunOptions { duration_s: 8.0, ..RunOptions::default() };
    let out = run(&Arm::sim(), &PlantParams::ideal(), &step(1, FRAC_PI_2), sim_gains(), &opts, None).unwrap();
    let m = out.step_metrics(1, 0.0, FRAC_PI_2).unwrap();
    assert!(m.settling_time_1pct_s.is_some(), "{m:?}");
    assert!(m.steady_state_error.abs() < 2e-3, "{m:?}");
    let rows = out.samples.len();
    assert_eq!(rows, 8001);
    assert_eq!(out.row(rows - 1).len(), COLUMNS.len());
    assert_eq!(out.measured_path().len(), rows);
}

#[test]
fn feedforward_of_the_exact_model_removes_most_of_the_tracking_error() {
    let arm = Arm::sim();
    let errors = |feedforward: bool| {
        let opts = RunOptions { feedforward, ..RunOptions::default() };
        run(&arm, &PlantParams::ideal(), &lab_path(), sim_gains(), &opts, None).unwrap().tracking_errors(&arm)
    };
    let (without, with) = (errors(false), errors(true));
    println!("ideal plant, sim gains, quintic (0,0)→(2π/3,−π/2): without ff {without:?}, with ff {with:?}");
    for j in 0..2 {
        assert!(with.max_abs_rad[j] < 0.1 * without.max_abs_rad[j], "joint {j}: {with:?} vs {without:?}");
    }
}

#[test]
fn runs_are_deterministic_bit_for_bit() {
    let arm = Arm::lab();
    let opts = RunOptions { duration_s: 2.0, ..RunOptions::default() };
    let a = run(&arm, &PlantParams::lab(), &lab_path(), lab_gains(), &opts, None).unwrap();
    let b = run(&arm, &PlantParams::lab(), &lab_path(), lab_gains(), &opts, None).unwrap();
    assert_eq!(a, b);
}

#[test]
fn a_free_joint_gets_no_command_and_is_swung_by_the_other() {
    let arm = Arm::lab();
    let joints = [JointControl::Free, JointControl::Pid(PidParams::lab(1))];
    let opts = RunOptions { duration_s: 2.0, ..RunOptions::default() };
    let out = run(&arm, &PlantParams::lab(), &step(1, FRAC_PI_2), joints, &opts, None).unwrap();
    assert_eq!(out.controlled, [false, true]);
    assert!(out.samples.iter().all(|s| s.command[0] == 0.0 && s.feedback[0].u == 0.0));
    let swing = out.samples.iter().map(|s| s.q.q1.abs()).fold(0.0, f64::max);
    assert!(swing > 1e-3, "joint 2's step swings the free joint 1: {swing}");
}

/// The thesis' lab step tests (SPEC §6) on the lab plant with the lab gains: the tuned plant
/// lands near the measured values (the full table is in docs/control.md).
#[test]
fn lab_step_tests_are_near_the_thesis_measurements() {
    let arm = Arm::lab();
    let opts = RunOptions { duration_s: 10.0, ..RunOptions::default() };
    let j2 = run(&arm, &PlantParams::lab(), &step(1, FRAC_PI_2), lab_gains(), &opts, None).unwrap();
    let m2 = j2.step_metrics(1, 0.0, FRAC_PI_2).unwrap();
    let j1 = run(&arm, &PlantParams::lab(), &step(0, FRAC_PI_4), lab_gains(), &opts, None).unwrap();
    let m1 = j1.step_metrics(0, 0.0, FRAC_PI_4).unwrap();
    println!("lab joint 2 step: {m2:?}\nlab joint 1 step: {m1:?}");
    // measured: joint 2 9.5 %, 2.5 s, 7 s; joint 1 29 %, 3 s, 4 s
    assert!((4.0..20.0).contains(&m2.overshoot_pct), "{m2:?}");
    assert!((15.0..50.0).contains(&m1.overshoot_pct), "{m1:?}");
    for m in [m1, m2] {
        let t2 = m.settling_time_2pct_s.expect("settles within 2 %");
        let t1 = m.settling_time_1pct_s.expect("settles within 1 %");
        assert!((0.5..8.0).contains(&t2) && t1 >= t2, "{m:?}");
    }
    // the overshoot is a saturation effect: the controllers hit ±3.14
    assert!(j1.samples.iter().any(|s| s.feedback[0].saturated));
}

/// "Quintic paths are followed without overshoot" (SPEC §6, the lab arm), and "in simulation,
/// joint 1 lagged less than 0.1 rad" (the ideal plant with the sim gains).
#[test]
fn the_quintic_lab_path_is_followed_as_in_the_thesis() {
    let goal = JointPos::new(2.0 * PI / 3.0, -FRAC_PI_2);
    let lab = run(&Arm::lab(), &PlantParams::lab(), &lab_path(), lab_gains(), &RunOptions::default(), None)
        .unwrap();
    for j in 0..2 {
        let sign = goal[j].signum();
        let past = lab.samples.iter().map(|s| sign * (s.q[j] - goal[j])).fold(f64::NEG_INFINITY, f64::max);
        assert!(past < 0.005 * goal[j].abs(), "lab joint {j} passes its goal by {past} rad");
    }
    let ideal =
        run(&Arm::sim(), &PlantParams::ideal(), &lab_path(), sim_gains(), &RunOptions::default(), None)
            .unwrap();
    let e = ideal.tracking_errors(&Arm::sim());
    assert!(e.max_abs_rad[0] < 0.1 && e.max_abs_rad[1] < 0.1, "{e:?}");
}

#[test]
fn bad_run_options_name_the_field() {
    let opts = RunOptions { duration_s: -1.0, ..RunOptions::default() };
    let e = run(&Arm::sim(), &PlantParams::ideal(), &lab_path(), sim_gains(), &opts, None).unwrap_err();
    assert_eq!(e.to_string(), "run.duration_s = -1 is out of range: must be positive");
    let bad = [JointControl::Pid(PidParams { n: -1.0, ..PidParams::sim(0) }), JointControl::Free];
    let e =
        run(&Arm::sim(), &PlantParams::ideal(), &lab_path(), bad, &RunOptions::default(), None).unwrap_err();
    assert!(e.to_string().starts_with("joint1 controller: n = -1"), "{e}");
}

/// Found by fuzzing (`fuzz/fuzz_targets/control.rs`): a duration of 1e300 s overflowed the row
/// count (a panic in debug builds, an allocation of usize::MAX rows in release); a run of 10⁷
/// steps or more is now refused before the plant is stepped.
#[test]
fn a_run_beyond_ten_million_steps_is_refused() {
    let reference = step(1, FRAC_PI_2);
    for duration_s in [1e300, 1e4] {
        let opts = RunOptions { duration_s, ..RunOptions::default() };
        let e = run(&Arm::sim(), &PlantParams::ideal(), &reference, sim_gains(), &opts, None).unwrap_err();
        assert!(e.to_string().starts_with("run.duration_s: "), "{e}");
    }
}
