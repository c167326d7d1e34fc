//! Scene tables and the two-joint controller.

use crate::common::*;
use twolink_ctrl::{
    AntiWindup, ControlSpec, Controller, Discretization, GainPreset, JointControl, Pid, PidParams, Profile,
    Timing, Trajectory, TrajectorySpec,
};
use twolink_kin::{Arm, JointPos, Vector2};

#[test]
fn trajectory_spec_parses_and_rejects_unknown_fields() {
    let s: TrajectorySpec = toml::from_str(
        r#"
        profile = "linear"
        timing = "distance"
        duration_s = 4.5
        rate_hz = 500
        "#,
    )
    .unwrap();
    assert_eq!(
        (s.profile, s.timing, s.duration_s, s.rate_hz),
        (Profile::Linear, Timing::Distance, 4.5, 500.0)
    );
    assert_eq!(toml::from_str::<TrajectorySpec>("").unwrap(), TrajectorySpec::default());
    assert!(toml::from_str::<TrajectorySpec>("profile = \"cubic\"").is_err());
    assert!(toml::from_str::<TrajectorySpec>("max_speed = [1.0, 1.0]").is_err());
    let lim: TrajectorySpec = toml::from_str(
        "timing = \"limits\"\nmax_velocity_rad_s = [1.0, 2.0]\nmax_acceleration_rad_s2 = [3.0, 4.0]",
    )
    .unwrap();
    lim.validate().unwrap();
    assert_eq!(lim.motion_limits().max_acceleration_rad_s2, [3.0, 4.0]);
    // round trip
    let back: TrajectorySpec = toml::from_str(&toml::to_string(&lim).unwrap()).unwrap();
    assert_eq!(back, lim);
}

#[test]
fn control_spec_overrides_and_errors() {
    let s: ControlSpec = toml::from_str(
        r#"
        preset = "sim"
        sample_time_s = 0.002
        integrator_method = "trapezoidal"
        filter_method = "backward-euler"
        anti_windup = "clamping"
        feedforward = true
        d = [20.0, 1.5]
        output_limits = [[-inf, inf], [-5.0, 5.0]]
        initial_integrator = [0.1, -0.1]
        "#,
    )
    .unwrap();
    let [j1, j2] = s.params().unwrap();
    assert_eq!((j1.p, j1.i, j1.d, j1.output_max), (20.0, 0.7, 20.0, f64::INFINITY));
    assert_eq!((j2.d, j2.output_min, j2.integrator_ic), (1.5, -5.0, -0.1));
    assert_eq!(
        (j1.integrator_method, j1.filter_method),
        (Discretization::Trapezoidal, Discretization::BackwardEuler)
    );
    assert_eq!(j2.anti_windup, AntiWindup::Clamping);
    let c = s.build(&Arm::sim()).unwrap();
    assert!(c.has_feedforward());
    assert_eq!(c.pid(0).map(Pid::sample_time_s), Some(0.002));

    let lab: ControlSpec = toml::from_str("preset = \"lab\"").unwrap();
    assert_eq!(lab.params().unwrap(), GainPreset::Lab.params());
    assert!(toml::from_str::<ControlSpec>("gain = 1.0").is_err());
    assert!(toml::from_str::<ControlSpec>("anti_windup = \"clamp\"").is_err());

    let err = |text: &str| toml::from_str::<ControlSpec>(text).unwrap().params().unwrap_err().to_string();
    assert_eq!(err("p = [-1.0, 2.0]"), "control.p[0] = -1 is out of range: must be zero or positive");
    assert_eq!(err("sample_time_s = 0.0"), "control.sample_time_s = 0 is out of range: must be positive");
    assert_eq!(
        err("back_calculation_gain = [1.0, -2.0]"),
        "control.back_calculation_gain[1] = -2 is out of range: must be zero or positive"
    );
    assert!(err("output_limits = [[1.0, -1.0], [-1.0, 1.0]]").starts_with("control.output_limits[0]: "));
    assert!(err("sample_time_s = 0.05").starts_with("control.n[0]: n = 100 with sample_time_s = 0.05"));
    let scale: ControlSpec = toml::from_str("output_to_torque_nm = [1.0, nan]").unwrap();
    assert_eq!(
        scale.build(&Arm::sim()).unwrap_err().to_string(),
        "control.output_to_torque_nm[1] must be a finite number, got NaN"
    );
}

#[test]
fn controller_adds_feedforward_to_the_two_pids() {
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap();
    let params = [PidParams::sim(0), PidParams::sim(1)];
    let joints = params.map(JointControl::Pid);
    let mut ctrl = Controller::new(joints, 0.001, [2.0, 0.5], [1.0, 1.0], true, arm).unwrap();
    let mut pids = [Pid::new(params[0], 0.001).unwrap(), Pid::new(params[1], 0.001).unwrap()];
    for k in 0..100 {
        let r = traj.sample(1.0 + k as f64 * 1e-3);
        let y = JointPos::new(r.q.q1 + 0.01, r.q.q2 - 0.02);
        let out = ctrl.step(&r, y);
        let u = [pids[0].step(r.q.q1, y.q1).u, pids[1].step(r.q.q2, y.q2).u];
        let ff = arm.inverse_dynamics(r.q, r.qd, r.qdd);
        assert_eq!(out.feedforward_nm, ff);
        assert_eq!(out.torque_nm, Vector2::new(2.0 * u[0], 0.5 * u[1]) + ff);
        assert_eq!(out.command, [out.torque_nm.x, out.torque_nm.y]);
    }
    ctrl.reset();
    assert_eq!(ctrl.pid(0).map(|p| p.state().integrator), Some(0.0));
    assert!(
        Controller::new(joints, 0.0, [1.0, 1.0], [1.0, 1.0], false, arm)
            .unwrap_err()
            .to_string()
            .starts_with("joint1.sample_time_s")
    );
}

#[test]
fn a_drive_plant_gets_commands_and_a_free_joint_none() {
    // a plant whose command is a drive unit worth 0.25 N·m on joint 1: the feed-forward torque is
    // converted into commands, the PID output is the command itself; joint 2 is free
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap();
    let joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Free];
    let mut ctrl = Controller::new(joints, 0.001, [1.0, 1.0], [0.25, 4.0], true, arm).unwrap();
    let mut pid = Pid::new(PidParams::lab(0), 0.001).unwrap();
    assert_eq!(ctrl.controlled(), [true, false]);
    assert!(ctrl.pid(1).is_none());
    for k in 0..50 {
        let r = traj.sample(1.0 + k as f64 * 1e-3);
        let y = JointPos::new(r.q.q1 - 0.003, r.q.q2 + 0.5);
        let out = ctrl.step(&r, y);
        let ff = arm.inverse_dynamics(r.q, r.qd, r.qdd);
        assert_eq!(out.command[0], pid.step(r.q.q1, y.q1).u + ff.x / 0.25);
        assert_eq!(out.command[1], 0.0, "a free joint is not commanded");
        assert_eq!(out.feedback[1], twolink_ctrl::PidOutput::default());
        assert_eq!(out.torque_nm, Vector2::new(0.25 * out.command[0], 0.0));
    }
    let e = Controller::new(joints, 0.001, [1.0, 1.0], [0.0, 1.0], false, arm).unwrap_err();
    assert_eq!(e.to_string(), "torque_per_command_nm[0] = 0 is out of range: must be positive");
}

/// Closed loop on `twolink-kin`'s forward dynamics (the sim arm, 1 ms semi-implicit Euler) along
/// the thesis path with the thesis' simulation gains: SPEC §6 says joint 1 lagged less than
/// 0.1 rad; with the computed-torque feed-forward the lag should shrink.
fn tracking_error(feedforward: bool) -> [f64; 2] {
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).expect("the thesis path");
    let spec = ControlSpec { feedforward, ..ControlSpec::default() };
    let mut ctrl = spec.build(&arm).expect("the default controller");
    let ts = 0.001;
    let mut q = traj.start();
    let mut qd = Vector2::zeros();
    let mut worst = [0.0f64; 2];
    for k in 0..10_000 {
        let r = traj.sample(k as f64 * ts);
        for j in 0..2 {
            worst[j] = worst[j].max((r.q[j] - q[j]).abs());
        }
        let tau = ctrl.step(&r, q).torque_nm;
        qd += ts * arm.forward_dynamics(q, qd, tau);
        q = q + JointPos::from_vector(ts * qd);
    }
    worst
}

#[test]
fn thesis_gains_track_the_thesis_path() {
    // On this rigid model the feedback alone lags ≈ 0.12 rad (joint 1) and ≈ 0.16 rad (joint 2,
    // pushed by joint 1's centrifugal torque) during the 3.9 rad second segment; the thesis
    // reports < 0.1 rad for joint 1 on its Simscape model. The feed-forward removes nearly all of it.
    let fb = tracking_error(false);
    let ff = tracking_error(true);
    eprintln!("max tracking error, rad: feedback only {fb:?}, with feed-forward {ff:?}");
    for j in 0..2 {
        assert!(fb[j] < 0.2, "joint {} lags {} rad", j + 1, fb[j]);
        assert!(ff[j] < 0.01 * fb[j], "joint {}: {} vs {}", j + 1, ff[j], fb[j]);
    }
}
