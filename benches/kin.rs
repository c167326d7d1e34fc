//! Kinematics and dynamics per call: FK, IK (both branches), closest valid IK, Jacobian, mass
//! matrix, forward dynamics. `cargo bench --bench kin`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use twolink::kin::{Arm, JointPos, Point2, Vector2};

fn kin(c: &mut Criterion) {
    let arm = Arm::sim();
    let q = JointPos::new(1.1, -0.7);
    let p = Point2::new(0.2, -0.5);
    let qd = Vector2::new(0.3, -0.2);
    let tau = Vector2::new(1.0, 0.5);
    c.bench_function("fk_tip", |b| b.iter(|| arm.tip(black_box(q))));
    c.bench_function("fk_link_poses", |b| b.iter(|| arm.link_poses(black_box(q))));
    c.bench_function("jacobian", |b| b.iter(|| arm.jacobian(black_box(q))));
    c.bench_function("ik_both_branches", |b| b.iter(|| arm.ik(black_box(p))));
    c.bench_function("ik_closest", |b| b.iter(|| arm.ik_closest(black_box(p), black_box(q))));
    c.bench_function("mass_matrix", |b| b.iter(|| arm.mass_matrix(black_box(q))));
    c.bench_function("forward_dynamics", |b| {
        b.iter(|| arm.forward_dynamics(black_box(q), black_box(qd), black_box(tau)))
    });
}

criterion_group! {
    name = benches;
    // criterion's plots are drawn by plotters with the workspace's embedded font
    config = { twolink::register_fonts(); Criterion::default() };
    targets = kin
}
criterion_main!(benches);
