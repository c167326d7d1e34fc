//! Writes the MCAP log of the thesis' lab path, (0, 0) → (2π/3, −π/2) on a quintic reference,
//! on the lab plant with the lab gains. The Python read-back test
//! (`tests/python/test_mcap_readback.py`) runs it:
//!
//! ```text
//! cargo run -p twolink-sim --example write_log -- OUT.mcap [DURATION_S]
//! ```
//!
//! Prints one JSON line: the path, the message count per topic, the first and last log time.

use std::f64::consts::{FRAC_PI_2, PI};
use std::process::ExitCode;

use twolink_ctrl::{PidParams, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos};
use twolink_sim::{JointControl, LogOptions, McapLog, PlantParams, Reference, RunOptions, Topic, run};

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: write_log OUT.mcap [DURATION_S]");
        return ExitCode::from(2);
    };
    let duration_s = match args.next().map(|d| d.parse::<f64>()) {
        None => 10.0,
        Some(Ok(d)) => d,
        Some(Err(e)) => {
            eprintln!("error: DURATION_S: {e}");
            return ExitCode::from(2);
        }
    };
    match write(&path, duration_s) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn write(path: &str, duration_s: f64) -> Result<String, Box<dyn std::error::Error>> {
    let arm = Arm::lab();
    let goal = JointPos::new(2.0 * PI / 3.0, -FRAC_PI_2);
    let reference =
        Reference::Trajectory(Trajectory::new(&[JointPos::ZERO, goal], &TrajectorySpec::default())?);
    let joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Pid(PidParams::lab(1))];
    let mut log = McapLog::create(path, &arm, &LogOptions::default())?;
    let opts = RunOptions { duration_s, ..RunOptions::default() };
    run(&arm, &PlantParams::lab(), &reference, joints, &opts, Some(&mut log))?;
    let summary = log.finish()?;
    let counts: serde_json::Map<String, serde_json::Value> =
        Topic::ALL.iter().map(|t| (t.name().to_string(), summary.count(*t).into())).collect();
    let (t0, t1) = summary.time_range_ns.unwrap_or((0, 0));
    Ok(serde_json::json!({"path": summary.path, "messages": counts, "log_time_ns": [t0, t1]}).to_string())
}
