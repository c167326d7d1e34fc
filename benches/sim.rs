//! The closed loop: 10 s at 1 kHz (10 000 steps) of the thesis' lab path, (0, 0) → (2π/3, −π/2)
//! on a quintic reference, with logging off and on; the log alone (the 10 001 samples of that run
//! written to a new MCAP file: divide by 10 001 for the cost of logging a step, create and finish
//! included), a log of one step (the fixed part), and one plant step. Targets: ≤ 50 ms for the
//! 10 s run without logging on one core; logging a step ≤ 1.5 µs, the run with the log ≤ 1.5× the
//! run without. `cargo bench --bench sim`.

use std::f64::consts::{FRAC_PI_2, PI};
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use twolink::ctrl::{PidParams, Trajectory, TrajectorySpec};
use twolink::kin::{Arm, JointPos};
use twolink::sim::{JointControl, LogOptions, McapLog, Plant, PlantParams, Reference, RunOptions, run};

fn sim(c: &mut Criterion) {
    let goal = JointPos::new(2.0 * PI / 3.0, -FRAC_PI_2);
    let reference = Reference::Trajectory(
        Trajectory::new(&[JointPos::ZERO, goal], &TrajectorySpec::default()).expect("valid"),
    );
    let opts = RunOptions { duration_s: 10.0, ..RunOptions::default() };
    let cases = [
        ("ideal", Arm::sim(), PlantParams::ideal(), [PidParams::sim(0), PidParams::sim(1)]),
        ("lab", Arm::lab(), PlantParams::lab(), [PidParams::lab(0), PidParams::lab(1)]),
    ];
    let mut group = c.benchmark_group("closed_loop_10s_1khz");
    group.sample_size(10);
    for (name, arm, plant, gains) in &cases {
        let joints = gains.map(JointControl::Pid);
        group.bench_function(format!("{name}_no_log"), |b| {
            b.iter(|| run(arm, plant, black_box(&reference), joints, &opts, None).expect("runs"))
        });
        let path = std::env::temp_dir().join(format!("twolink_bench_{name}_{}.mcap", std::process::id()));
        group.bench_function(format!("{name}_mcap_log"), |b| {
            b.iter(|| {
                let mut log = McapLog::create(&path, arm, &LogOptions::default()).expect("creates");
                run(arm, plant, black_box(&reference), joints, &opts, Some(&mut log)).expect("runs");
                log.finish().expect("finishes")
            })
        });
        let _ = std::fs::remove_file(&path);
    }
    group.finish();

    // the log alone: the lab run's samples into a new file, create to finish
    let (_, arm, plant, gains) = &cases[1];
    let samples =
        run(arm, plant, &reference, gains.map(JointControl::Pid), &opts, None).expect("runs").samples;
    let path = std::env::temp_dir().join(format!("twolink_bench_log_{}.mcap", std::process::id()));
    c.bench_function("mcap_log_10001_steps", |b| {
        b.iter(|| {
            let mut log = McapLog::create(&path, arm, &LogOptions::default()).expect("creates");
            for s in black_box(&samples) {
                log.write(s).expect("writes");
            }
            log.finish().expect("finishes")
        })
    });
    // the fixed part of a log (create, header, finish with its fsync): a log of the first step
    // alone; (the 10 001 steps − this) / 10 000 is what one more logged step costs
    c.bench_function("mcap_log_1_step", |b| {
        b.iter(|| {
            let mut log = McapLog::create(&path, arm, &LogOptions::default()).expect("creates");
            log.write(black_box(&samples[0])).expect("writes");
            log.finish().expect("finishes")
        })
    });
    let _ = std::fs::remove_file(&path);

    let arm = Arm::lab();
    let mut plant = Plant::new(&arm, &PlantParams::lab(), JointPos::ZERO).expect("valid");
    c.bench_function("plant_step_lab", |b| b.iter(|| plant.step(black_box([0.3, -0.2])).expect("steps")));
}

criterion_group! {
    name = benches;
    // criterion's plots are drawn by plotters with the workspace's embedded font
    config = { twolink::register_fonts(); Criterion::default() };
    targets = sim
}
criterion_main!(benches);
