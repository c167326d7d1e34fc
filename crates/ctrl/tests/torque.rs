//! Torque profiles and feed-forward.

use crate::common::*;
use twolink_ctrl::{Profile, Sample, Timing, TorqueProfile, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, Vector2};

#[test]
fn linear_spikes_quintic_is_smooth() {
    let arm = Arm::sim();
    let path = thesis_path();
    let lin = Trajectory::new(&path, &spec(Profile::Linear, Timing::Thesis)).unwrap();
    let quin = Trajectory::new(&path, &spec(Profile::Quintic, Timing::Thesis)).unwrap();
    let (tl, tq) =
        (TorqueProfile::from_table(&arm, &lin.table()), TorqueProfile::from_table(&arm, &quin.table()));
    // the linear start: τ = M(q0)·(Δq/T)·rate + C(q0, Δq/T)·Δq/T
    let v0 = (path[1] - path[0]).to_vector() / 2.5;
    let tau0 = arm.mass_matrix(path[0]) * v0 * 1000.0 + arm.coriolis(path[0], v0);
    assert!((tl.torque_nm[0] - tau0).norm() < 1e-9 * tau0.norm());
    eprintln!(
        "peak torque on the thesis path (sim arm), N·m: linear {:?} at t = {:?} s, quintic {:?} at t = {:?} s",
        tl.peak_nm, tl.peak_t_s, tq.peak_nm, tq.peak_t_s
    );
    for j in 0..2 {
        assert!(tl.peak_nm[j] > 50.0 * tq.peak_nm[j], "joint {j}: {} vs {}", tl.peak_nm[j], tq.peak_nm[j]);
    }
    // the quintic's torque starts at 0 and changes by < 1 % of its peak per sample
    assert_eq!(tq.torque_nm[0], Vector2::zeros());
    for j in 0..2 {
        let jump = tq.torque_nm.windows(2).map(|w| (w[1][j] - w[0][j]).abs()).fold(0.0, f64::max);
        assert!(jump < 0.01 * tq.peak_nm[j], "joint {j}: jump {jump} vs peak {}", tq.peak_nm[j]);
    }
}

#[test]
fn torque_profile_balances_kinetic_energy() {
    // With no gravity in the plane, d/dt ½q̇ᵀMq̇ = τ·q̇: an independent check of the inverse
    // dynamics along the reference.
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap();
    let table = traj.table();
    let tp = TorqueProfile::from_table(&arm, &table);
    let rows = table.rows();
    let dt = 1.0 / table.rate_hz();
    let ke = |s: &Sample| arm.kinetic_energy(s.q, s.qd);
    let mut worst = 0.0f64;
    let peak_power = (1..rows.len()).map(|k| tp.torque_nm[k].dot(&rows[k].qd).abs()).fold(0.0, f64::max);
    for k in 1..rows.len() - 1 {
        let dke = (ke(&rows[k + 1]) - ke(&rows[k - 1])) / (2.0 * dt);
        worst = worst.max((dke - tp.torque_nm[k].dot(&rows[k].qd)).abs());
    }
    // away from the (rest) waypoints the difference is the O(dt²) error of the central difference
    assert!(worst < 1e-3 * peak_power, "worst {worst} vs peak power {peak_power}");
}
