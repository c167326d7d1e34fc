//! Trajectories and control: sampling the thesis' 10 s, 3-segment quintic trajectory at 1 kHz
//! (10 001 rows), one `sample` call, building the smooth (jerk-limited, no stops) motion through
//! 10 waypoints, one PID step, one two-joint controller step with feed-forward, and the step
//! metrics of a 10 s response. `cargo bench --bench ctrl`.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use twolink::ctrl::{
    ControlSpec, Pid, PidParams, StepMetrics, Timing, TorqueProfile, Trajectory, TrajectorySpec,
};
use twolink::kin::{Arm, JointPos};

fn thesis_path() -> [JointPos; 4] {
    [
        JointPos::new(3.0 * FRAC_PI_4, FRAC_PI_2),
        JointPos::from_degrees(85.0, -135.0),
        JointPos::from_degrees(-137.0, 146.0),
        JointPos::new(-FRAC_PI_2, -FRAC_PI_2),
    ]
}

fn ctrl(c: &mut Criterion) {
    let path = thesis_path();
    let spec = TrajectorySpec::default();
    let traj = Trajectory::new(&path, &spec).expect("the thesis path");
    assert_eq!(traj.table().len(), 10_001);

    c.bench_function("trajectory_new_3_segments", |b| {
        b.iter(|| Trajectory::new(black_box(&path), black_box(&spec)))
    });
    c.bench_function("trajectory_table_10s_1khz_3_segments", |b| b.iter(|| black_box(&traj).table()));
    c.bench_function("trajectory_sample", |b| b.iter(|| traj.sample(black_box(3.7))));

    // 10 waypoints on a wide zig-zag, the lab drive's deliverable limits (docs/control.md)
    let zigzag: Vec<JointPos> =
        (0..10).map(|k| JointPos::new(-2.0 + 0.45 * k as f64, if k % 2 == 0 { -0.8 } else { 0.9 })).collect();
    let smooth = TrajectorySpec {
        timing: Timing::Smooth,
        max_velocity_rad_s: Some([1.571, 1.571]),
        max_acceleration_rad_s2: Some([1.236, 11.89]),
        max_jerk_rad_s3: Some([8.24, 79.2]),
        ..TrajectorySpec::default()
    };
    Trajectory::new(&zigzag, &smooth).expect("a smooth motion");
    c.bench_function("trajectory_smooth_10_waypoints", |b| {
        b.iter(|| Trajectory::new(black_box(&zigzag), black_box(&smooth)))
    });

    let arm = Arm::sim();
    let table = traj.table();
    c.bench_function("torque_profile_10001_rows", |b| {
        b.iter(|| TorqueProfile::from_table(black_box(&arm), black_box(&table)))
    });

    let mut pid = Pid::new(PidParams::lab(0), 0.001).expect("lab gains");
    let mut y = 0.0;
    c.bench_function("pid_step", |b| {
        b.iter(|| {
            y = 0.999 * y + 0.001;
            pid.step(black_box(1.0), black_box(y))
        })
    });

    let mut controller =
        ControlSpec { feedforward: true, ..ControlSpec::default() }.build(&arm).expect("default gains");
    let r = traj.sample(3.7);
    let q = JointPos::new(r.q.q1 + 0.01, r.q.q2 - 0.01);
    c.bench_function("controller_step_2_joints_feedforward", |b| {
        b.iter(|| controller.step(black_box(&r), black_box(q)))
    });

    let times: Vec<f64> = (0..=10_000).map(|k| k as f64 * 1e-3).collect();
    let values: Vec<f64> = times.iter().map(|t| 1.0 - (-3.0 * t).exp() * (10.0 * t).cos()).collect();
    c.bench_function("step_metrics_10001_samples", |b| {
        b.iter(|| StepMetrics::from_response(black_box(&times), black_box(&values), 0.0, 1.0))
    });
}

criterion_group! {
    name = benches;
    // criterion's plots are drawn by plotters with the workspace's embedded font
    config = { twolink::register_fonts(); Criterion::default() };
    targets = ctrl
}
criterion_main!(benches);
