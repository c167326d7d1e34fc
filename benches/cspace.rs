//! C-space builds at 1° (351 × 351) for a fixed scene of 10 circles + 5 rotated rectangles around
//! the `sim` arm: full-link (certified, the planning default, and centre-tested), tip, and the
//! thesis' tip-ik transform; the supercover segment check on typical roadmap edges (15–30
//! cells long); and the exact continuous segment check (`segment_free_exact`) on the same edges
//! (free, clear of the obstacles by the certified bound) and on edges of the same length whose
//! start lies 0.5–6 mm from an obstacle (near contact, free or not). Single-threaded.
//! `cargo bench --bench cspace`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use twolink::cspace::{CSpace, CSpaceParams, CollisionMode, ObstacleSpec, Obstacles};
use twolink::kin::{Arm, JointPos};

/// 10 circles and 5 rectangles spread over the reachable annulus (fixed numbers, no RNG).
fn scene() -> Vec<ObstacleSpec> {
    let mut specs = Vec::new();
    for k in 0..10 {
        let a = k as f64 * 0.628 + 0.3;
        let r = 0.5 + 0.07 * (k % 5) as f64;
        specs.push(ObstacleSpec::Circle {
            name: Some(format!("c{k}")),
            center_m: [r * a.cos(), r * a.sin()],
            radius_m: 0.03 + 0.005 * (k % 4) as f64,
        });
    }
    for k in 0..5 {
        let a = k as f64 * 1.256 + 0.9;
        let r = 0.6 + 0.08 * (k % 3) as f64;
        specs.push(ObstacleSpec::Rect {
            name: Some(format!("r{k}")),
            center_m: [r * a.cos(), r * a.sin()],
            size_m: [0.12 + 0.02 * k as f64, 0.04],
            angle_deg: 25.0 * k as f64,
        });
    }
    specs
}

fn params(collision: CollisionMode, certified: bool) -> CSpaceParams {
    CSpaceParams { collision, certified, ..CSpaceParams::default() }
}

/// Free edges of 15–30 cells between pseudo-random free cells (a fixed LCG, no RNG crate).
fn roadmap_edges(cs: &CSpace, want: usize) -> Vec<(JointPos, JointPos)> {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let [n1, n2] = cs.shape();
    let d = cs.resolution_rad();
    let mut edges = Vec::new();
    while edges.len() < want {
        let (i, j) = ((next() * n1 as f64) as usize, (next() * n2 as f64) as usize);
        let a = cs.center(i, j);
        let len = (15.0 + 15.0 * next()) * d;
        let dir = next() * std::f64::consts::TAU;
        let b = a + JointPos::new(len * dir.cos(), len * dir.sin());
        if cs.is_free(a) && cs.segment_free(a, b) {
            edges.push((a, b));
        }
    }
    edges
}

fn cspace(c: &mut Criterion) {
    let arm = Arm::sim();
    let obstacles = Obstacles::from_specs(&arm, &scene(), ".".as_ref()).expect("valid bench scene");
    let mut g = c.benchmark_group("cspace_build_1deg_10c5r");
    for (name, p) in [
        ("full_link_certified", params(CollisionMode::FullLink, true)),
        ("full_link_centre", params(CollisionMode::FullLink, false)),
        ("tip_certified", params(CollisionMode::Tip, true)),
        ("tip_ik", params(CollisionMode::TipIk, false)),
    ] {
        let cs = CSpace::build(&arm, &obstacles, &p).expect("build");
        eprintln!("{name}: shape {:?}, free fraction {:.4}", cs.shape(), cs.free_fraction());
        g.bench_function(name, |b| b.iter(|| CSpace::build(&arm, black_box(&obstacles), black_box(&p))));
    }
    g.finish();

    let cs = CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, true)).expect("build");
    let edges = roadmap_edges(&cs, 256);
    let mut g = c.benchmark_group("segment_free");
    g.throughput(Throughput::Elements(edges.len() as u64));
    g.bench_function("free_edges_15_30_cells", |b| {
        b.iter(|| edges.iter().filter(|(a, e)| cs.segment_free(black_box(*a), black_box(*e))).count())
    });
    g.finish();

    let near = near_contact_edges(&cs, 256);
    let free_near = near.iter().filter(|(a, b)| cs.segment_free_exact(*a, *b)).count();
    eprintln!("near-contact edges: {} of {} exactly free", free_near, near.len());
    let mut g = c.benchmark_group("segment_free_exact");
    g.throughput(Throughput::Elements(edges.len() as u64));
    g.bench_function("free_edges_15_30_cells", |b| {
        b.iter(|| edges.iter().filter(|(a, e)| cs.segment_free_exact(black_box(*a), black_box(*e))).count())
    });
    g.bench_function("near_contact_edges_15_30_cells", |b| {
        b.iter(|| near.iter().filter(|(a, e)| cs.segment_free_exact(black_box(*a), black_box(*e))).count())
    });
    g.finish();
}

/// Edges of 15–30 cells from exactly free configurations 0.5–6 mm from an obstacle (found by
/// bisection between a free cell centre and a colliding one), in fixed pseudo-random directions.
fn near_contact_edges(cs: &CSpace, want: usize) -> Vec<(JointPos, JointPos)> {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let [n1, n2] = cs.shape();
    let d = cs.resolution_rad();
    let checker = cs.checker();
    let mut edges = Vec::new();
    while edges.len() < want {
        let (i, j) = ((next() * n1 as f64) as usize, (next() * n2 as f64) as usize);
        let free = cs.center(i, j);
        let hit = free + JointPos::new((next() - 0.5) * 10.0 * d, (next() - 0.5) * 10.0 * d);
        if !cs.is_free_exact(free) || cs.is_free_exact(hit) || cs.cell_of(hit).is_none() {
            continue;
        }
        let (mut lo, mut hi) = (free, hit);
        let target = 0.0005 + 0.0055 * next();
        for _ in 0..60 {
            let mid = twolink::kin::interpolate(lo, hi, 0.5);
            if checker.clearance(mid) > target { lo = mid } else { hi = mid }
        }
        let len = (15.0 + 15.0 * next()) * d;
        let dir = next() * std::f64::consts::TAU;
        let b = lo + JointPos::new(len * dir.cos(), len * dir.sin());
        if cs.cell_of(b).is_some() && cs.is_free_exact(b) {
            edges.push((lo, b));
        }
    }
    edges
}

criterion_group! {
    name = benches;
    // criterion's plots are drawn by plotters with the workspace's embedded font
    config = { twolink::register_fonts(); Criterion::default() };
    targets = cspace
}
criterion_main!(benches);
