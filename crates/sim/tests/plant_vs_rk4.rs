//! The rapier plant against an independent RK4 integration of `M q̈ + C q̇ = τ` (kin's forward
//! dynamics) for a 2 s open-loop torque profile.

use twolink_kin::{Arm, JointPos, Vector2};
use twolink_sim::{Plant, PlantParams, integrate_rk4};

/// A smooth torque profile that swings both joints of the `sim` arm through about a radian in
/// 2 s, scaled by `scale` (the arm's inertia relative to the `sim` arm's, so that every arm moves
/// about as far).
fn profile(t: f64, scale: f64) -> Vector2 {
    Vector2::new(2.0 * (3.0 * t).sin() + 0.5, -(5.0 * t).cos() + 0.3 * t) * scale
}

/// Max |q_plant − q_rk4| and |q̇_plant − q̇_rk4| over the 2 s, with `substeps` solver sub-steps.
fn max_errors(arm: &Arm, substeps: usize) -> (f64, f64) {
    let params = PlantParams { substeps, ..PlantParams::ideal() };
    let start = JointPos::new(0.2, -0.4);
    let scale = arm.mass_matrix(start)[(0, 0)] / Arm::sim().mass_matrix(start)[(0, 0)];
    let mut plant = Plant::new(arm, &params, start).unwrap();
    let dt = params.step_s;
    let n = 2000;
    // the reference holds the torque over each 1 ms step, as the plant does, and takes 10 RK4
    // steps per step (its own error is ~1e-12 rad)
    let reference = integrate_rk4(arm, start, Vector2::zeros(), dt, n, 10, |k| profile(k as f64 * dt, scale));
    let (mut eq, mut ev) = (0.0f64, 0.0f64);
    for (k, (q, qd)) in reference.iter().enumerate() {
        let tau = profile(k as f64 * dt, scale);
        plant.step([tau.x, tau.y]).unwrap();
        let s = plant.state();
        eq = eq.max((s.q - *q).to_vector().abs().max());
        ev = ev.max((s.qd - qd).abs().max());
    }
    (eq, ev)
}

#[test]
fn rapier_matches_rk4_within_a_milliradian_and_converges_first_order() {
    for arm in [Arm::sim(), Arm::lab()] {
        let (e4, v4) = max_errors(&arm, 4);
        let (e8, _) = max_errors(&arm, 8);
        println!(
            "plant vs RK4, 2 s, 1 kHz: 4 substeps max |Δq| = {e4:.2e} rad, max |Δq̇| = {v4:.2e} rad/s; 8 substeps {e8:.2e} rad"
        );
        assert!(e4 < 1e-3, "4 substeps: {e4}");
        assert!(v4 < 5e-3, "4 substeps: {v4}");
        // rapier's sub-steps integrate semi-implicitly (first order): halving h halves the error,
        // so the plant converges to the RK4 solution, it does not just sit near it
        let ratio = e8 / e4;
        assert!((0.4..0.6).contains(&ratio), "error ratio 8 vs 4 substeps: {ratio}");
    }
}

#[test]
fn initial_acceleration_is_the_forward_dynamics() {
    let arm = Arm::sim();
    let q0 = JointPos::new(0.7, 1.9);
    let tau = Vector2::new(1.5, -0.8);
    let params = PlantParams { step_s: 1e-4, ..PlantParams::ideal() };
    let mut plant = Plant::new(&arm, &params, q0).unwrap();
    plant.step([tau.x, tau.y]).unwrap();
    let qdd = arm.forward_dynamics(q0, Vector2::zeros(), tau);
    let measured = plant.state().qd / params.step_s;
    assert!((measured - qdd).norm() < 1e-5 * qdd.norm(), "{measured} vs {qdd}");
}
