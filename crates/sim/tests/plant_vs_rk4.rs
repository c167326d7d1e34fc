use twolink_kin::{Arm, JointPos, Vector2};
use twolink_sim::{Plant, PlantParams, integrate_rk4};

fn profile(t: f64) -> Vector2 {
    Vector2::new(2.0 * (3.0 * t).sin() + 0.5, -1.0 * (5.0 * t).cos() + 0.3 * t)
}

#[test]
fn experiment() {
    for sub in [1, 2, 4, 8] {
        let arm = Arm::sim();
        let params = PlantParams { substeps: sub, ..PlantParams::ideal() };
        let start = JointPos::new(0.2, -0.4);
        let mut plant = Plant::new(&arm, &params, start).unwrap();
        let n = 2000;
        let dt = params.step_s;
        let reference = integrate_rk4(&arm, start, Vector2::zeros(), dt, n, 10, |k| profile(k as f64 * dt));
        let mut max_err: f64 = 0.0;
        let mut max_verr: f64 = 0.0;
        for k in 0..n {
            let tau = profile(k as f64 * dt);
            plant.step([tau.x, tau.y]).unwrap();
            let s = plant.state();
            let (q, qd) = reference[k];
            max_err = max_err.max((s.q - q).to_vector().abs().max());
            max_verr = max_verr.max((s.qd - qd).abs().max());
        }
        let (q, _) = reference[n - 1];
        println!("sub {sub}: max |dq| {max_err:.3e} rad, max |dqd| {max_verr:.3e}, final q {q}, plant {}", plant.state().q);
    }
}
