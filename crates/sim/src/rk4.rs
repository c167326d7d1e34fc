//! A second, independent integrator of the arm's equations of motion: classical fourth-order
//! Runge–Kutta on `M(q)·q̈ + C(q, q̇)·q̇ = τ` with `twolink-kin`'s forward dynamics. It is the
//! reference the rapier plant is checked against (the plant never uses it).

use twolink_kin::{Arm, JointPos, Vector2};

/// One RK4 step of length `h_s` with the torque `tau_nm` held constant, from `(q, qd)`.
///
/// ```
/// use twolink_kin::{Arm, JointPos, Vector2};
/// // no torque, no velocity: nothing moves
/// let (q, qd) = twolink_sim::rk4_step(&Arm::sim(), JointPos::new(0.3, 0.2), Vector2::zeros(), Vector2::zeros(), 0.01);
/// assert_eq!((q, qd), (JointPos::new(0.3, 0.2), Vector2::zeros()));
/// ```
pub fn rk4_step(arm: &Arm, q: JointPos, qd: Vector2, tau_nm: Vector2, h_s: f64) -> (JointPos, Vector2) {
    let f = |q: Vector2, qd: Vector2| (qd, arm.forward_dynamics(JointPos::from_vector(q), qd, tau_nm));
    let q0 = q.to_vector();
    let (k1q, k1v) = f(q0, qd);
    let (k2q, k2v) = f(q0 + k1q * (0.5 * h_s), qd + k1v * (0.5 * h_s));
    let (k3q, k3v) = f(q0 + k2q * (0.5 * h_s), qd + k2v * (0.5 * h_s));
    let (k4q, k4v) = f(q0 + k3q * h_s, qd + k3v * h_s);
    let q1 = q0 + (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h_s / 6.0);
    let qd1 = qd + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h_s / 6.0);
    (JointPos::from_vector(q1), qd1)
}

/// Integrates from `(q0, qd0)` for `steps` steps of `step_s`, the torque `torque_nm(k)` held over
/// step `k` (as the plant holds its command), each step split into `substeps` RK4 steps. Returns
/// the state after each step (`steps` entries).
///
/// # Panics
/// If `substeps` is 0.
pub fn integrate_rk4(
    arm: &Arm,
    q0: JointPos,
    qd0: Vector2,
    step_s: f64,
    steps: usize,
    substeps: usize,
    mut torque_nm: impl FnMut(usize) -> Vector2,
) -> Vec<(JointPos, Vector2)> {
    assert!(substeps > 0, "substeps must be positive");
    let h = step_s / substeps as f64;
    let (mut q, mut qd) = (q0, qd0);
    (0..steps)
        .map(|k| {
            let tau = torque_nm(k);
            for _ in 0..substeps {
                (q, qd) = rk4_step(arm, q, qd, tau, h);
            }
            (q, qd)
        })
        .collect()
}
