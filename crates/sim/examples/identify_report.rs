//! Identified against true plant parameters (docs/control.md, "Identification"): the lab plant
//! and the lab plant with each identified parameter ×0.7 and ×1.3, each run along the thesis'
//! test path with the lab gains (seeded noise), then identified from the commands and measured
//! angles alone.
//!
//! ```text
//! cargo run --release -p twolink-sim --example identify_report
//! ```

use twolink_ctrl::{PidParams, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos};
use twolink_sim::{
    Drive, Friction, IdentLog, JointControl, PlantModel, PlantParams, Reference, RunOptions, identify, run,
};

fn main() -> twolink_sim::Result<()> {
    let path = [
        JointPos::from_degrees(0.0, 0.0),
        JointPos::from_degrees(60.0, -70.0),
        JointPos::from_degrees(-20.0, 50.0),
        JointPos::from_degrees(30.0, -20.0),
    ];
    let traj = Trajectory::new(&path, &TrajectorySpec::default())
        .map_err(|source| twolink_sim::Error::Control { joint: 0, source })?;
    let arm = Arm::lab();
    let only = std::env::args().nth(1);
    println!(
        "| plant | joint | drive gain N·m/unit | rotor inertia kg·m² | viscous N·m·s/rad | Coulomb N·m | breakaway N·m | worst error |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, k) in [
        ("nominal", 1.0),
        ("drive gain", 0.7),
        ("drive gain", 1.3),
        ("rotor inertia", 0.7),
        ("rotor inertia", 1.3),
        ("viscous", 0.7),
        ("viscous", 1.3),
        ("coulomb", 0.7),
        ("coulomb", 1.3),
        ("breakaway", 0.7),
        ("breakaway", 1.3),
    ] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let mut p = PlantParams::lab();
        let mut d = Drive::lab();
        let mut f = Friction::lab();
        match name {
            "drive gain" => d.torque_per_amp_nm = d.torque_per_amp_nm.map(|x| x * k),
            "rotor inertia" => d.rotor_inertia_kg_m2 = d.rotor_inertia_kg_m2.map(|x| x * k),
            "viscous" => f.viscous_nm_s_rad = f.viscous_nm_s_rad.map(|x| x * k),
            "coulomb" => f.coulomb_nm = f.coulomb_nm.map(|x| x * k),
            "breakaway" => f.breakaway_nm = f.breakaway_nm.map(|x| x * k),
            _ => {}
        }
        for j in 0..2 {
            f.breakaway_nm[j] = f.breakaway_nm[j].max(f.coulomb_nm[j]);
        }
        p.drive = Some(d);
        p.friction = Some(f);
        let joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Pid(PidParams::lab(1))];
        let out = run(&arm, &p, &Reference::Trajectory(traj.clone()), joints, &RunOptions::default(), None)?;
        let mut log = IdentLog::default();
        for s in &out.samples {
            log.t_s.push(s.t_s);
            for j in 0..2 {
                log.q_meas_rad[j].push(if std::env::var_os("IDENT_TRUE").is_some() {
                    s.q[j]
                } else {
                    s.measured[j]
                });
                log.command[j].push(s.command[j]);
            }
        }
        let t0 = std::time::Instant::now();
        let id = identify(&arm, &log)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        let truth = PlantModel::of(&arm, &p);
        for j in 0..2 {
            let g = id.joints[j];
            let pairs = [
                (g.torque_per_unit_nm, truth.torque_per_unit_nm[j]),
                (g.rotor_inertia_kg_m2, truth.rotor_inertia_kg_m2[j]),
                (g.viscous_nm_s_rad, truth.viscous_nm_s_rad[j]),
                (g.coulomb_nm, truth.coulomb_nm[j]),
                (g.breakaway_nm.unwrap_or(f64::NAN), f.breakaway_nm[j]),
            ];
            let worst = pairs.iter().map(|(a, b)| (a - b).abs() / b).fold(0.0, f64::max);
            let cells: Vec<String> = pairs.iter().map(|(a, b)| format!("{a:.4} ({b:.4})")).collect();
            println!(
                "| {name} ×{k} | {} | {} | {:.1} % (n {}, slips {}, rms {:.4}, {ms:.0} ms) |",
                j + 1,
                cells.join(" | "),
                100.0 * worst,
                g.samples,
                g.slips,
                g.rms_residual_nm
            );
        }
    }
    Ok(())
}
