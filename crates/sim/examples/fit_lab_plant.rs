//! How the lab plant's friction, drive gain and rotor inertia were chosen: a coordinate search
//! that matches the thesis' two measured step tests (SPEC §6) with the lab gains.
//!
//! ```text
//! cargo run --release -p twolink-sim --example fit_lab_plant [-- --with-free]
//! ```
//!
//! The parameters are, per joint, the drive's torque per unit of command `K`, viscous `b`,
//! Coulomb `τ_c`, breakaway ratio `τ_s/τ_c` and reflected rotor inertia. The cost is
//! `Σ w·ln(value/measured)²` over overshoot (w = 2), 2 % and 1 % settling (w = 1) of the step of
//! joint 2 (0 → π/2, joint 1 held at 0; measured 9.5 %, 2.5 s, 7 s) and of joint 1 (0 → π/4,
//! joint 2 held; 29 %, 3 s, 4 s), over 10 s; `--with-free` adds the same targets for the runs
//! with the other joint uncontrolled (the thesis saw "no big difference"). Stick-slip makes the
//! cost rugged: the search starts from the committed values, multiplies one parameter at a time
//! by `1 ± step`, keeps improvements and halves the step when none is left. It prints each
//! improvement and the result as a `[plant]` table (`docs/control.md`).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use twolink_ctrl::PidParams;
use twolink_kin::{Arm, JointPos};
use twolink_sim::{Drive, Friction, JointControl, PlantParams, Reference, Result, RunOptions, run};

const TARGETS: [(usize, f64, [f64; 3]); 2] =
    [(1, FRAC_PI_2, [9.5, 2.5, 7.0]), (0, FRAC_PI_4, [29.0, 3.0, 4.0])];
const DURATION_S: f64 = 10.0;

/// `[K1, K2, b1, b2, c1, c2, s1/c1, s2/c2, rotor1, rotor2]` → plant parameters.
fn plant(x: &[f64; 10]) -> PlantParams {
    let lab = PlantParams::lab();
    let drive = Drive::lab();
    let volts_amps = |j: usize| drive.volts_per_unit * drive.amps_per_volt[j];
    PlantParams {
        drive: Some(Drive {
            torque_per_amp_nm: [x[0] / volts_amps(0), x[1] / volts_amps(1)],
            rotor_inertia_kg_m2: [x[8], x[9]],
            ..drive
        }),
        friction: Some(Friction {
            viscous_nm_s_rad: [x[2], x[3]],
            coulomb_nm: [x[4], x[5]],
            breakaway_nm: [x[4] * x[6], x[5] * x[7]],
            ..Friction::lab()
        }),
        ..lab
    }
}

fn cost(x: &[f64; 10], with_free: bool) -> Result<f64> {
    let arm = Arm::lab();
    let p = plant(x);
    let mut c = 0.0;
    for (joint, target, [os, t2, t1]) in TARGETS {
        for free in [false, true] {
            if free && !with_free {
                continue;
            }
            let mut joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Pid(PidParams::lab(1))];
            if free {
                joints[1 - joint] = JointControl::Free;
            }
            let mut to = JointPos::ZERO;
            if joint == 0 {
                to.q1 = target;
            } else {
                to.q2 = target;
            }
            let reference = Reference::Step { from: JointPos::ZERO, to, at_s: 0.0 };
            let opts = RunOptions { duration_s: DURATION_S, ..RunOptions::default() };
            let m = run(&arm, &p, &reference, joints, &opts, None)?.step_metrics(joint, 0.0, target)?;
            let never = 2.0 * DURATION_S;
            let term = |v: f64, goal: f64| (v.max(0.01) / goal).ln().powi(2);
            c += 2.0 * term(m.overshoot_pct.max(0.5), os)
                + term(m.settling_time_2pct_s.unwrap_or(never), t2)
                + term(m.settling_time_1pct_s.unwrap_or(never), t1);
        }
    }
    Ok(c)
}

fn main() -> Result<()> {
    let with_free = std::env::args().any(|a| a == "--with-free");
    let (d, f) = (Drive::lab(), Friction::lab());
    let k = d.torque_per_unit_nm();
    let mut x = [
        k[0],
        k[1],
        f.viscous_nm_s_rad[0],
        f.viscous_nm_s_rad[1],
        f.coulomb_nm[0],
        f.coulomb_nm[1],
        f.breakaway_nm[0] / f.coulomb_nm[0],
        f.breakaway_nm[1] / f.coulomb_nm[1],
        d.rotor_inertia_kg_m2[0],
        d.rotor_inertia_kg_m2[1],
    ];
    let mut best = cost(&x, with_free)?;
    println!("start: cost {best:.4} at {x:.4?}");
    let mut step = 0.2;
    while step > 0.01 {
        let mut improved = false;
        for i in 0..x.len() {
            for factor in [1.0 + step, 1.0 / (1.0 + step)] {
                let mut y = x;
                y[i] *= factor;
                if (6..8).contains(&i) {
                    y[i] = y[i].max(1.0); // breakaway ≥ Coulomb
                }
                let c = cost(&y, with_free)?;
                if c < best {
                    (best, x, improved) = (c, y, true);
                    println!("cost {best:.4} at {x:.4?}");
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    let p = plant(&x);
    let (d, f) = (p.drive.unwrap_or_else(Drive::lab), p.friction.unwrap_or_else(Friction::lab));
    println!("\n[plant]\npreset = \"lab\"\n[plant.friction]");
    println!(
        "viscous_nm_s_rad = {:.4?}\ncoulomb_nm = {:.4?}\nbreakaway_nm = {:.4?}",
        f.viscous_nm_s_rad, f.coulomb_nm, f.breakaway_nm
    );
    println!(
        "[plant.drive]\ntorque_per_amp_nm = {:.4?}\nrotor_inertia_kg_m2 = {:.4?}",
        d.torque_per_amp_nm, d.rotor_inertia_kg_m2
    );
    Ok(())
}
