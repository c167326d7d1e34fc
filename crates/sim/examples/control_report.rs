//! Prints the numbers of `docs/control.md` as Markdown: the plant against RK4, the thesis' step
//! tests on both plants, and the tracking of the lab path.
//!
//! ```text
//! cargo run --release -p twolink-sim --example control_report
//! ```

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use twolink_ctrl::{PidParams, StepMetrics, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos, Vector2};
use twolink_sim::{JointControl, Plant, PlantParams, Reference, Result, RunOptions, integrate_rk4, run};

fn rk4_agreement() -> Result<()> {
    println!("## Plant vs RK4 (2 s open-loop torque profile, 1 kHz)\n");
    println!("| arm | substeps | max abs(q - q_RK4), rad | max abs(qd - qd_RK4), rad/s |");
    println!("|---|---|---|---|");
    for (name, arm) in [("sim", Arm::sim()), ("lab", Arm::lab())] {
        let start = JointPos::new(0.2, -0.4);
        let scale = arm.mass_matrix(start)[(0, 0)] / Arm::sim().mass_matrix(start)[(0, 0)];
        let tau = |k: usize| {
            let t = k as f64 * 1e-3;
            Vector2::new(2.0 * (3.0 * t).sin() + 0.5, -(5.0 * t).cos() + 0.3 * t) * scale
        };
        let reference = integrate_rk4(&arm, start, Vector2::zeros(), 1e-3, 2000, 10, tau);
        for substeps in [1, 2, 4, 8] {
            let mut plant = Plant::new(&arm, &PlantParams { substeps, ..PlantParams::ideal() }, start)?;
            let (mut eq, mut ev) = (0.0f64, 0.0f64);
            for (k, (q, qd)) in reference.iter().enumerate() {
                let t = tau(k);
                plant.step([t.x, t.y])?;
                let s = plant.state();
                eq = eq.max((s.q - *q).to_vector().abs().max());
                ev = ev.max((s.qd - qd).abs().max());
            }
            println!("| {name} | {substeps} | {eq:.2e} | {ev:.2e} |");
        }
    }
    println!();
    Ok(())
}

/// Radians with 4 decimals, or in scientific notation below a tenth of a milliradian.
fn rad(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-4 { format!("{v:.1e}") } else { format!("{v:.4}") }
}

fn fmt_t(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| format!("{t:.2} s"))
}

fn step_tests() -> Result<()> {
    println!("## Step tests (SPEC §6), 12 s, measured (encoder) angle\n");
    println!(
        "| plant, gains | test | other joint | overshoot | 2 % settling | 1 % settling | final error | other joint's max swing |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let plants = [
        ("lab, lab gains", Arm::lab(), PlantParams::lab(), [PidParams::lab(0), PidParams::lab(1)]),
        ("ideal, sim gains", Arm::sim(), PlantParams::ideal(), [PidParams::sim(0), PidParams::sim(1)]),
    ];
    for (name, arm, plant, gains) in &plants {
        for (joint, target, label) in [(1, FRAC_PI_2, "joint 2: 0 → π/2"), (0, FRAC_PI_4, "joint 1: 0 → π/4")]
        {
            for held in [true, false] {
                let other = 1 - joint;
                let mut joints = gains.map(JointControl::Pid);
                if !held {
                    joints[other] = JointControl::Free;
                }
                let mut to = JointPos::ZERO;
                if joint == 0 {
                    to.q1 = target;
                } else {
                    to.q2 = target;
                }
                let reference = Reference::Step { from: JointPos::ZERO, to, at_s: 0.0 };
                let opts = RunOptions { duration_s: 12.0, ..RunOptions::default() };
                let out = run(arm, plant, &reference, joints, &opts, None)?;
                let m: StepMetrics = out.step_metrics(joint, 0.0, target)?;
                let swing = out.samples.iter().map(|s| s.q[other].abs()).fold(0.0, f64::max);
                println!(
                    "| {name} | {label} | {} | {:.1} % | {} | {} | {:.4} rad | {:.3} rad |",
                    if held { "held at 0" } else { "free" },
                    m.overshoot_pct,
                    fmt_t(m.settling_time_2pct_s),
                    fmt_t(m.settling_time_1pct_s),
                    m.steady_state_error,
                    swing
                );
            }
        }
    }
    println!();
    Ok(())
}

fn tracking() -> Result<()> {
    println!("## Path tracking: (0, 0) → (2π/3, −π/2), quintic, default [trajectory] (5 s motion in 10 s)\n");
    println!(
        "| plant, gains | feed-forward | max abs(e1) | RMS e1 | max abs(e2) | RMS e2 | max tip error | past the goal (j1, j2) | final error (j1, j2) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let goal = JointPos::new(2.0 * PI / 3.0, -FRAC_PI_2);
    let reference = Reference::Trajectory(
        Trajectory::new(&[JointPos::ZERO, goal], &TrajectorySpec::default())
            .map_err(twolink_sim::Error::Ctrl)?,
    );
    let plants = [
        ("lab, lab gains", Arm::lab(), PlantParams::lab(), [PidParams::lab(0), PidParams::lab(1)]),
        ("ideal, sim gains", Arm::sim(), PlantParams::ideal(), [PidParams::sim(0), PidParams::sim(1)]),
    ];
    for (name, arm, plant, gains) in &plants {
        for feedforward in [false, true] {
            let opts = RunOptions { feedforward, ..RunOptions::default() };
            let out = run(arm, plant, &reference, gains.map(JointControl::Pid), &opts, None)?;
            let e = out.tracking_errors(arm);
            let past: Vec<f64> = (0..2)
                .map(|j| {
                    let sign = goal[j].signum();
                    out.samples.iter().map(|s| sign * (s.q[j] - goal[j])).fold(0.0, f64::max)
                })
                .collect();
            let last = out.samples.last().map_or(JointPos::ZERO, |s| goal - s.measured);
            println!(
                "| {name} | {} | {} rad | {} rad | {} rad | {} rad | {:.2} mm | {}, {} rad | {}, {} rad |",
                if feedforward { "on" } else { "off" },
                rad(e.max_abs_rad[0]),
                rad(e.rms_rad[0]),
                rad(e.max_abs_rad[1]),
                rad(e.rms_rad[1]),
                1e3 * e.max_tip_m,
                rad(past[0]),
                rad(past[1]),
                rad(last.q1),
                rad(last.q2)
            );
        }
    }
    println!();
    Ok(())
}

fn main() -> Result<()> {
    rk4_agreement()?;
    step_tests()?;
    tracking()
}
