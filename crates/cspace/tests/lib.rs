//! Integration tests of `twolink-cspace`: the builders against an independent brute-force
//! reference written here (polygon clipping and point–rectangle distances on `kin`'s link
//! corners), against parry (the crate's exact checker), certified soundness by dense sampling,
//! tip vs the thesis' IK transform, scene-file parsing, images, and bad input.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{
    BodyShape, CSpace, CSpaceParams, CSpaceSpec, CellState, Checker, CollisionMode, Error, Geometry,
    ObstacleSpec, Obstacles, Part, WorkspaceGrid,
};
use twolink_kin::{Arm, JointPos, Point2, Preset, interpolate};

fn here() -> &'static Path {
    Path::new(".")
}

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn params(collision: CollisionMode, certified: bool, resolution_deg: f64, margin_m: f64) -> CSpaceParams {
    CSpaceParams {
        resolution_rad: resolution_deg.to_radians(),
        collision,
        certified,
        margin_m,
        ..Default::default()
    }
}

// ---------------------------------------------------------------------------------------------
// The brute-force reference: independent of the crate's sweep, SAT and triangulation.

/// A plain point: the reference avoids nalgebra so that it stays fast in debug builds.
#[derive(Clone, Copy, Debug, PartialEq)]
struct V(f64, f64);

impl std::ops::Add for V {
    type Output = V;
    fn add(self, o: V) -> V {
        V(self.0 + o.0, self.1 + o.1)
    }
}
impl std::ops::Sub for V {
    type Output = V;
    fn sub(self, o: V) -> V {
        V(self.0 - o.0, self.1 - o.1)
    }
}
impl std::ops::Mul<f64> for V {
    type Output = V;
    fn mul(self, k: f64) -> V {
        V(self.0 * k, self.1 * k)
    }
}
impl V {
    fn of(p: Point2) -> V {
        V(p.x, p.y)
    }
    fn dot(self, o: V) -> f64 {
        self.0 * o.0 + self.1 * o.1
    }
    fn cross(self, o: V) -> f64 {
        self.0 * o.1 - self.1 * o.0
    }
    fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }
}

fn seg_dist(p: V, a: V, b: V) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.dot(ab)).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

/// Signed distance from `p` to a convex counter-clockwise polygon: negative inside.
fn signed_dist_convex(p: V, poly: &[V]) -> f64 {
    let n = poly.len();
    let d = (0..n).map(|k| seg_dist(p, poly[k], poly[(k + 1) % n])).fold(f64::INFINITY, f64::min);
    let inside = (0..n).all(|k| (poly[(k + 1) % n] - poly[k]).cross(p - poly[k]) >= 0.0);
    if inside { -d } else { d }
}

/// Sutherland–Hodgman: `subject` (any simple polygon) clipped by the convex counter-clockwise
/// `window`; the area of the result is the area of the intersection.
fn clip_area(subject: &[V], window: &[V]) -> f64 {
    let mut out: Vec<V> = subject.to_vec();
    let n = window.len();
    for k in 0..n {
        let (a, b) = (window[k], window[(k + 1) % n]);
        let side = |p: V| (b - a).cross(p - a);
        let input = std::mem::take(&mut out);
        if input.is_empty() {
            break;
        }
        for i in 0..input.len() {
            let (p, q) = (input[i], input[(i + 1) % input.len()]);
            let (dp, dq) = (side(p), side(q));
            let hit = || p + (q - p) * (dp / (dp - dq));
            match (dp >= 0.0, dq >= 0.0) {
                (true, true) => out.push(q),
                (true, false) => out.push(hit()),
                (false, true) => {
                    out.push(hit());
                    out.push(q);
                }
                (false, false) => {}
            }
        }
    }
    let m = out.len();
    (0..m).map(|k| out[k].cross(out[(k + 1) % m])).sum::<f64>().abs() * 0.5
}

/// A workspace obstacle of a random scene, as the reference sees it.
#[derive(Clone, Debug)]
enum RefShape {
    Disk(V, f64),
    /// A simple polygon, counter-clockwise (rectangles and concave stars).
    Poly(Vec<V>),
}

/// The brute-force verdict for one link body (corners from `kin`) against one shape with margin
/// `m`: `Some(collides)`, or `None` when the body is within 1e-6 m of contact (excluded).
fn reference(body: &[Point2; 4], shape: &RefShape, m: f64) -> Option<bool> {
    const NEAR: f64 = 1e-6;
    let body = body.map(V::of);
    // far apart (bounding circles more than m + 1 mm apart): no need to clip
    let centre = (body[0] + body[2]) * 0.5;
    let body_r = (body[0] - centre).norm();
    let (c, r) = match shape {
        RefShape::Disk(c, r) => (*c, *r),
        RefShape::Poly(p) => (p[0], p.iter().map(|&v| (v - p[0]).norm()).fold(0.0, f64::max)),
    };
    if (c - centre).norm() > body_r + r + m + 1e-3 {
        return Some(false);
    }
    match shape {
        RefShape::Disk(c, r) => {
            let sd = signed_dist_convex(*c, &body) - r - m;
            (sd.abs() >= NEAR).then_some(sd < 0.0)
        }
        RefShape::Poly(poly) => {
            if m == 0.0 {
                // grow and shrink the body rectangle: if the verdicts differ, it is near contact
                let u = (body[1] - body[0]) * (1.0 / (body[1] - body[0]).norm());
                let v = (body[3] - body[0]) * (1.0 / (body[3] - body[0]).norm());
                let scaled = |delta: f64| {
                    body.map(|p| {
                        let d = p - centre;
                        p + u * (delta * d.dot(u).signum()) + v * (delta * d.dot(v).signum())
                    })
                };
                let grown = clip_area(poly, &scaled(NEAR / 2f64.sqrt())) > 0.0;
                let shrunk = clip_area(poly, &scaled(-NEAR)) > 0.0;
                (grown == shrunk).then_some(grown)
            } else {
                let d = if clip_area(poly, &body) > 0.0 {
                    0.0
                } else {
                    let mut d = f64::INFINITY;
                    for (ps, qs) in [(&poly[..], &body[..]), (&body[..], &poly[..])] {
                        for &p in ps {
                            for k in 0..qs.len() {
                                d = d.min(seg_dist(p, qs[k], qs[(k + 1) % qs.len()]));
                            }
                        }
                    }
                    d
                };
                ((d - m).abs() >= NEAR).then_some(d <= m)
            }
        }
    }
}

/// A random scene: disks, rotated rectangles and concave star polygons around the arm.
fn random_scene(rng: &mut ChaCha8Rng, arm: &Arm) -> (Vec<ObstacleSpec>, Vec<RefShape>) {
    let reach = arm.reach_max_m();
    let mut specs = Vec::new();
    let mut shapes = Vec::new();
    let centre = |rng: &mut ChaCha8Rng| {
        let r = rng.random_range(0.3..1.1) * reach;
        let a = rng.random_range(-PI..PI);
        [r * a.cos(), r * a.sin()]
    };
    for _ in 0..3 {
        let c = centre(rng);
        let r = rng.random_range(0.02..0.15);
        specs.push(ObstacleSpec::Circle { name: None, center_m: c, radius_m: r });
        shapes.push(RefShape::Disk(V(c[0], c[1]), r));
    }
    for _ in 0..2 {
        let c = centre(rng);
        let size = [rng.random_range(0.02..0.3), rng.random_range(0.01..0.1)];
        let angle_deg: f64 = rng.random_range(-180.0..180.0);
        specs.push(ObstacleSpec::Rect { name: None, center_m: c, size_m: size, angle_deg });
        let (s, co) = angle_deg.to_radians().sin_cos();
        let corner = |x: f64, y: f64| V(c[0] + co * x - s * y, c[1] + s * x + co * y);
        let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
        shapes.push(RefShape::Poly(vec![corner(-hx, -hy), corner(hx, -hy), corner(hx, hy), corner(-hx, hy)]));
    }
    for _ in 0..2 {
        let c = centre(rng);
        let n = rng.random_range(5..9usize);
        // a star around c: evenly spread directions, jittered, alternating long and short rays
        let phase = rng.random_range(-PI..PI);
        let angles: Vec<f64> =
            (0..n).map(|k| phase + (k as f64 + rng.random_range(-0.3..0.3)) * 2.0 * PI / n as f64).collect();
        let v: Vec<[f64; 2]> = angles
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let r = if k % 2 == 0 { rng.random_range(0.08..0.2) } else { rng.random_range(0.02..0.06) };
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            })
            .collect();
        shapes.push(RefShape::Poly(v.iter().map(|p| V(p[0], p[1])).collect()));
        specs.push(ObstacleSpec::Polygon { name: None, vertices_m: v });
    }
    (specs, shapes)
}

fn random_arm(rng: &mut ChaCha8Rng) -> Arm {
    let mut p = Preset::Sim.params();
    p.links[0].length_m = rng.random_range(0.3..0.6);
    p.links[1].length_m = rng.random_range(0.2..0.5);
    p.links[0].width_m = rng.random_range(0.03..0.12);
    p.links[1].width_m = rng.random_range(0.03..0.12);
    p.links[0].overhang_m = rng.random_range(0.0..0.1);
    p.links[1].overhang_m = rng.random_range(0.0..0.1);
    Arm::new(p).expect("valid random arm")
}

#[test]
fn full_link_agrees_with_the_brute_force_reference_on_every_cell() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut arms = vec![Arm::sim(), Arm::lab()];
    arms.push(random_arm(&mut rng));
    arms.push(random_arm(&mut rng));
    let mut checked = 0usize;
    let mut excluded = 0usize;
    for (k, arm) in arms.iter().enumerate() {
        let (specs, shapes) = random_scene(&mut rng, arm);
        let margin = if k == 3 { 0.02 } else { 0.0 };
        let obstacles = Obstacles::from_specs(arm, &specs, here()).unwrap();
        let cs =
            CSpace::build(arm, &obstacles, &params(CollisionMode::FullLink, false, 2.0, margin)).unwrap();
        let [n1, n2] = cs.shape();
        for i in 0..n1 {
            for j in 0..n2 {
                let bodies = arm.link_corners(cs.center(i, j));
                let verdicts: Vec<Option<bool>> =
                    bodies.iter().flat_map(|b| shapes.iter().map(move |s| reference(b, s, margin))).collect();
                let any_hit = verdicts.contains(&Some(true));
                if !any_hit && verdicts.contains(&None) {
                    excluded += 1;
                    continue;
                }
                checked += 1;
                assert_eq!(
                    cs.is_free_cell(i, j),
                    !any_hit,
                    "scene {k}, cell ({i}, {j}) at {}",
                    cs.center(i, j)
                );
            }
        }
    }
    assert!(checked > 120_000, "checked {checked}");
    assert!(excluded < checked / 1000, "excluded {excluded} of {checked}");
}

/// Distance from the segment `a`–`b` to a shape (0 when they meet), brute force.
fn segment_shape_distance(a: V, b: V, shape: &RefShape) -> f64 {
    match shape {
        RefShape::Disk(c, r) => (seg_dist(*c, a, b) - r).max(0.0),
        RefShape::Poly(poly) => {
            let n = poly.len();
            let crosses = |p: V, q: V| {
                let (d1, d2) = ((b - a).cross(p - a), (b - a).cross(q - a));
                let (d3, d4) = ((q - p).cross(a - p), (q - p).cross(b - p));
                d1 * d2 <= 0.0 && d3 * d4 <= 0.0
            };
            let inside = |x: V| {
                let mut inside = false;
                for k in 0..n {
                    let (p, q) = (poly[k], poly[(k + 1) % n]);
                    if (p.1 > x.1) != (q.1 > x.1) && x.0 < p.0 + (x.1 - p.1) * (q.0 - p.0) / (q.1 - p.1) {
                        inside = !inside;
                    }
                }
                inside
            };
            if inside(a) || (0..n).any(|k| crosses(poly[k], poly[(k + 1) % n])) {
                return 0.0;
            }
            let mut d = f64::INFINITY;
            for k in 0..n {
                d = d.min(seg_dist(poly[k], a, b));
                d = d.min(seg_dist(a, poly[k], poly[(k + 1) % n])).min(seg_dist(
                    b,
                    poly[k],
                    poly[(k + 1) % n],
                ));
            }
            d
        }
    }
}

#[test]
fn capsule_bodies_agree_with_segment_distances() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut checked = 0usize;
    for k in 0..3 {
        let arm = if k == 0 { Arm::lab() } else { random_arm(&mut rng) };
        let (specs, shapes) = random_scene(&mut rng, &arm);
        let margin = 0.01 * k as f64;
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let p = CSpaceParams {
            link_body: BodyShape::Capsule,
            ..params(CollisionMode::FullLink, false, 3.0, margin)
        };
        let cs = CSpace::build(&arm, &obstacles, &p).unwrap();
        let brick =
            CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, false, 3.0, margin)).unwrap();
        let [n1, n2] = cs.shape();
        for i in 0..n1 {
            for j in 0..n2 {
                let q = cs.center(i, j);
                let poses = arm.link_poses(q);
                let mut hit = false;
                let mut near = false;
                for (link, l) in arm.links().iter().enumerate() {
                    let b = l.body();
                    let pose = poses.get(link);
                    let (a, e) = (
                        V::of(pose * Point2::new(b.x_min_m, 0.0)),
                        V::of(pose * Point2::new(b.x_max_m, 0.0)),
                    );
                    for sh in &shapes {
                        let d = segment_shape_distance(a, e, sh) - b.half_width_m - margin;
                        hit |= d < 0.0;
                        near |= d.abs() < 1e-6;
                    }
                }
                if near && !hit {
                    continue;
                }
                checked += 1;
                assert_eq!(cs.is_free_cell(i, j), !hit, "scene {k}, cell ({i}, {j}) at {q}");
                // the capsule contains the brick
                assert!(!cs.is_free_cell(i, j) || brick.is_free_cell(i, j));
            }
        }
        assert!(cs.explain(cs.center(0, 0)).iter().all(|c| c.distance_m <= margin));
    }
    assert!(checked > 35_000, "{checked}");
}

#[test]
fn tip_agrees_with_point_distances_and_full_link_with_parry() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for scene in 0..3 {
        let arm = if scene == 0 { Arm::sim() } else { random_arm(&mut rng) };
        let (specs, _) = random_scene(&mut rng, &arm);
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let margin = 0.01 * scene as f64;
        let tip = CSpace::build(&arm, &obstacles, &params(CollisionMode::Tip, false, 2.0, margin)).unwrap();
        let full =
            CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, false, 2.0, margin)).unwrap();
        let checker = Checker::new(&arm, &obstacles);
        let [n1, n2] = tip.shape();
        for i in 0..n1 {
            for j in 0..n2 {
                let q = tip.center(i, j);
                let d = obstacles.distance_to_point(arm.tip(q));
                if (d - margin).abs() > 1e-6 {
                    assert_eq!(tip.is_free_cell(i, j), d > margin, "tip, cell ({i}, {j})");
                }
                if (i * 7 + j * 3) % 11 == 0 {
                    // the exact reference: parry distances of the link cuboids
                    let near = checker.nearest(q).map(|c| c.distance_m).unwrap_or(f64::INFINITY);
                    let clear = checker.is_free_exact(q, margin);
                    if (near - margin).abs() > 1e-6 && near > 1e-6 {
                        assert_eq!(
                            full.is_free_cell(i, j),
                            clear,
                            "full-link vs parry, cell ({i}, {j}) at {q}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn certified_free_segments_are_collision_free_under_dense_sampling() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut segments = 0;
    let mut samples = 0usize;
    for scene in 0..4 {
        let arm = match scene {
            0 => Arm::sim(),
            1 => Arm::lab(),
            _ => random_arm(&mut rng),
        };
        let (specs, _) = random_scene(&mut rng, &arm);
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let margin = if scene == 3 { 0.015 } else { 0.0 };
        let mode = if scene == 2 { CollisionMode::Tip } else { CollisionMode::FullLink };
        let link_body = if scene == 1 { BodyShape::Capsule } else { BodyShape::Brick };
        let cs =
            CSpace::build(&arm, &obstacles, &CSpaceParams { link_body, ..params(mode, true, 2.0, margin) })
                .unwrap();
        let checker = cs.checker();
        let lim = *arm.limits();
        let mut found = 0;
        let mut tries = 0;
        while found < 12 && tries < 5000 {
            tries += 1;
            let a =
                JointPos::new(rng.random_range(lim.lo.q1..lim.hi.q1), rng.random_range(lim.lo.q2..lim.hi.q2));
            let span = 20.0 * cs.resolution_rad();
            let b = a + JointPos::new(rng.random_range(-span..span), rng.random_range(-span..span));
            if !cs.segment_free(a, b) {
                continue;
            }
            found += 1;
            let step = 0.01f64.to_radians();
            let n = ((b.q1 - a.q1).abs().max((b.q2 - a.q2).abs()) / step).ceil().max(1.0) as usize;
            for k in 0..=n {
                let q = interpolate(a, b, k as f64 / n as f64);
                let free = match mode {
                    CollisionMode::Tip => checker.tip_clearance(q) > margin,
                    _ => checker.is_free_exact(q, margin),
                };
                assert!(
                    free,
                    "scene {scene}: {q} on the free segment {a} → {b} collides: {:?}",
                    checker.explain(q, margin)
                );
            }
            samples += n + 1;
        }
        assert!(
            found >= 12,
            "scene {scene}: only {found} free segments in {tries} tries, free {}",
            cs.free_fraction()
        );
        segments += found;
    }
    assert!(segments >= 48 && samples > 20_000, "{segments} segments, {samples} samples");
}

#[test]
fn certified_is_a_subset_of_centre_tested_and_grows_with_the_bound() {
    let arm = Arm::sim();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (specs, _) = random_scene(&mut rng, &arm);
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let plain = CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, false, 1.0, 0.0)).unwrap();
    let cert = CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, true, 1.0, 0.0)).unwrap();
    let [n1, n2] = plain.shape();
    for i in 0..n1 {
        for j in 0..n2 {
            assert!(!cert.is_free_cell(i, j) || plain.is_free_cell(i, j));
        }
    }
    assert!(cert.free_count() < plain.free_count());
    // a certified build equals a centre-tested one with the margin grown by the bound
    let g = cert.growth();
    assert!(g.link1_m > 0.0 && g.link2_m > g.link1_m);
}

// ---------------------------------------------------------------------------------------------
// tip vs the thesis' IK transform

/// The SCENE.md example's workspace obstacles (circle, rectangle, triangle, taught bottle).
fn thesis_style_specs() -> Vec<ObstacleSpec> {
    let text = r#"
        [[obstacles]]
        kind = "circle"
        center_m = [0.45, 0.10]
        radius_m = 0.04

        [[obstacles]]
        kind = "rect"
        center_m = [0.0, 0.55]
        size_m = [0.30, 0.05]
        angle_deg = 0.0

        [[obstacles]]
        kind = "polygon"
        vertices_m = [[0.3, -0.4], [0.5, -0.4], [0.4, -0.25]]

        [[obstacles]]
        kind = "taught-circle"
        joints_rad = [[0.10, 1.20], [0.25, 1.00], [0.18, 0.80]]
    "#;
    let t: toml::Table = toml::from_str(text).expect("valid TOML");
    t["obstacles"].clone().try_into().expect("valid obstacles")
}

/// Counts of the comparison: `(differing, holes, extras, cells)`; holes are cells `tip` blocks
/// and `tip-ik` leaves free, extras the other way round.
fn tip_vs_tip_ik(arm: &Arm, obstacles: &Obstacles) -> (usize, usize, usize, usize, CSpace, CSpace) {
    let tip = CSpace::build(arm, obstacles, &params(CollisionMode::Tip, false, 1.0, 0.0)).expect("tip build");
    let ik =
        CSpace::build(arm, obstacles, &params(CollisionMode::TipIk, false, 1.0, 0.0)).expect("tip-ik build");
    let [n1, n2] = tip.shape();
    let (mut holes, mut extras) = (0, 0);
    for i in 0..n1 {
        for j in 0..n2 {
            match (tip.is_free_cell(i, j), ik.is_free_cell(i, j)) {
                (false, true) => holes += 1,
                (true, false) => extras += 1,
                _ => {}
            }
        }
    }
    (holes + extras, holes, extras, n1 * n2, tip, ik)
}

#[test]
fn tip_and_tip_ik_differ_only_along_borders_and_in_ik_holes() {
    let arm = Arm::sim();
    let obstacles = Obstacles::from_specs(&arm, &thesis_style_specs(), here()).unwrap();
    let (differ, holes, extras, cells, tip, ik) = tip_vs_tip_ik(&arm, &obstacles);
    let fraction = differ as f64 / cells as f64;
    eprintln!(
        "tip vs tip-ik (sim arm, SCENE.md obstacles, 1°): {differ} of {cells} cells differ ({:.3} %): \
         {holes} holes (tip blocks, tip-ik free), {extras} extras (tip-ik blocks, tip free); \
         tip blocks {}, tip-ik blocks {}",
        100.0 * fraction,
        cells - tip.free_count(),
        cells - ik.free_count()
    );
    // An extra comes from a workspace cell whose centre is in the obstacle but whose IK image
    // rounds to a C-space cell whose centre's tip is just outside: within the workspace cell's
    // half diagonal plus the tip's move within half a C-space cell.
    let d = 1f64.to_radians();
    let border = 0.005 / 2f64.sqrt() + (arm.a1() + arm.a2()) * d / 2.0 + arm.a2() * d / 2.0;
    let [n1, n2] = tip.shape();
    let mut interior_holes = 0;
    let mut hole_q2_deg = Vec::new();
    for i in 0..n1 {
        for j in 0..n2 {
            let dist = obstacles.distance_to_point(arm.tip(tip.center(i, j)));
            if tip.is_free_cell(i, j) && !ik.is_free_cell(i, j) {
                assert!(dist <= border, "extra cell ({i}, {j}) is {dist} m from any obstacle");
            }
            if !tip.is_free_cell(i, j)
                && ik.is_free_cell(i, j)
                && (1..n1 - 1).contains(&i)
                && (1..n2 - 1).contains(&j)
            {
                hole_q2_deg.push(tip.center(i, j).q2.to_degrees().round());
                let all_blocked = (i - 1..=i + 1).all(|a| (j - 1..=j + 1).all(|b| !tip.is_free_cell(a, b)));
                interior_holes += usize::from(all_blocked);
            }
        }
    }
    eprintln!(
        "of the holes, {interior_holes} lie inside the tip obstacle region (all 8 neighbours blocked); \
         their q2 in degrees: {hole_q2_deg:?}"
    );
    assert!(fraction < 0.02, "{fraction}");
    // C-space cells into which no 0.5 cm workspace sample maps: their workspace footprint (a
    // sheared parallelogram of area a1·a2·|sin q2|·Δ²) can fall between the lattice points
    assert!(holes > 0, "the IK transform of a 0.5 cm grid leaves holes");
}

// ---------------------------------------------------------------------------------------------
// explanations, joint boxes, workspace grid, images, fingerprints

#[test]
fn explain_names_the_link_and_the_obstacle() {
    let arm = Arm::sim();
    let specs = vec![
        ObstacleSpec::Circle { name: Some("far".into()), center_m: [-0.8, 0.0], radius_m: 0.05 },
        ObstacleSpec::Rect {
            name: Some("shelf".into()),
            center_m: [0.5, 0.3],
            size_m: [0.2, 0.05],
            angle_deg: 0.0,
        },
    ];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    // link 1 along +x (clear of the shelf at y 0.275..0.325), link 2 straight up from (0.5, 0)
    let q = JointPos::new(0.0, PI / 2.0);
    let c = cs.explain(q);
    assert_eq!(c.len(), 1);
    assert_eq!((c[0].part, c[0].obstacle, c[0].name.as_deref()), (Part::Link2, 1, Some("shelf")));
    assert!(!cs.is_free(q));
    // clearance: link 2 pointing along -y from the elbow at (0.5, 0) is 0.275 − 0.05 away
    let q = JointPos::new(0.0, -PI / 2.0);
    assert!(cs.checker().is_free_exact(q, 0.0));
    assert!((cs.checker().clearance(q) - (0.275 - 0.05)).abs() < 1e-9);
    assert!(cs.checker().contacts(q, 0.25).iter().any(|c| c.part == Part::Link1 && c.obstacle == 1));
}

#[test]
fn joint_boxes_block_centres_or_touched_cells() {
    let arm = Arm::sim();
    let specs = [ObstacleSpec::JointBox { name: None, min_rad: [0.5, -0.5], max_rad: [1.0, 0.5] }];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    for certified in [false, true] {
        let cs =
            CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, certified, 1.0, 0.0)).unwrap();
        let [n1, n2] = cs.shape();
        let half = cs.resolution_rad() / 2.0;
        for i in 0..n1 {
            for j in 0..n2 {
                let c = cs.center(i, j);
                let blocked = if certified {
                    c.q1 + half >= 0.5 && c.q1 - half <= 1.0 && c.q2 + half >= -0.5 && c.q2 - half <= 0.5
                } else {
                    (0.5..=1.0).contains(&c.q1) && (-0.5..=0.5).contains(&c.q2)
                };
                let near_edge = [c.q1 - 0.5, c.q1 - 1.0, c.q2 + 0.5, c.q2 - 0.5]
                    .iter()
                    .any(|x| (x.abs() - if certified { half } else { 0.0 }).abs() < 1e-9);
                if !near_edge {
                    assert_eq!(cs.is_free_cell(i, j), !blocked, "certified {certified}, ({i}, {j})");
                }
            }
        }
        assert_eq!(cs.explain(JointPos::new(0.7, 0.0))[0].part, Part::Joints);
    }
}

#[test]
fn workspace_grid_is_the_thesis_361_square() {
    let arm = Arm::sim();
    let obstacles = Obstacles::from_specs(&arm, &thesis_style_specs(), here()).unwrap();
    let g = WorkspaceGrid::build(&arm, &obstacles, 0.0, 0.005).unwrap();
    assert_eq!(g.shape(), [361, 361]);
    let reachable = g.count(CellState::Free) + g.count(CellState::Obstacle);
    // Gauss circle problem: lattice points in a radius-180 disk ≈ π·180², error ≪ perimeter
    let expected = PI * 180.0 * 180.0;
    assert!((reachable as f64 - expected).abs() < 2.0 * PI * 180.0, "{reachable}");
    // the 4 × 4 cm circle's cells: ≈ π·8² = 201 lattice points
    let circle_cells =
        g.obstacle_cells().filter(|(_, _, p)| (p - Point2::new(0.45, 0.10)).norm() <= 0.04 + 1e-12).count();
    assert!((circle_cells as f64 - PI * 64.0).abs() < 2.0 * PI * 8.0, "{circle_cells}");
    assert_eq!(g.thesis_values()[0], -99);
    assert_eq!(g.state_at(Point2::new(0.0, 0.55)), Some(CellState::Obstacle));
    // margin grows obstacles
    let grown = WorkspaceGrid::build(&arm, &obstacles, 0.02, 0.005).unwrap();
    assert!(grown.count(CellState::Obstacle) > g.count(CellState::Obstacle));
    assert_eq!(grown.state_at(Point2::new(0.45, 0.155)), Some(CellState::Obstacle));
}

fn image_spec(toml_text: &str) -> ObstacleSpec {
    let t: toml::Table = toml::from_str(toml_text).expect("valid TOML");
    let v: Vec<ObstacleSpec> = t["obstacles"].clone().try_into().expect("valid obstacles");
    v[0].clone()
}

#[test]
fn image_obstacle_matches_the_equivalent_rectangle_exactly() {
    let arm = Arm::sim();
    let from_yaml = image_spec(
        "[[obstacles]]\nkind = \"image\"\nname = \"map\"\nyaml = \"block.yaml\"\nunknown = \"free\"\n",
    );
    let inline = image_spec(
        "[[obstacles]]\nkind = \"image\"\nimage = \"block.pgm\"\nresolution_m = 0.0625\norigin_m = [0.25, -0.25]\nunknown = \"free\"\n",
    );
    let rect =
        ObstacleSpec::Rect { name: None, center_m: [0.5, 0.09375], size_m: [0.25, 0.1875], angle_deg: 0.0 };
    let build = |spec: &ObstacleSpec| {
        let o = Obstacles::from_specs(&arm, std::slice::from_ref(spec), &data_dir()).unwrap();
        CSpace::build(&arm, &o, &params(CollisionMode::FullLink, true, 2.0, 0.01)).unwrap()
    };
    let (a, b, c) = (build(&from_yaml), build(&inline), build(&rect));
    assert_eq!(a.to_u8(), c.to_u8());
    assert_eq!(b.to_u8(), c.to_u8());
    assert!(a.free_fraction() < 1.0);
    // unknown as obstacle (the default) adds the grey band at x 0.875..1.0 (beyond the tip's
    // reach of 0.9 only partly)
    let with_unknown = image_spec("[[obstacles]]\nkind = \"image\"\nyaml = \"block.yaml\"\n");
    let o = Obstacles::from_specs(&arm, &[with_unknown], &data_dir()).unwrap();
    match o.as_slice()[0].geometry() {
        Geometry::Region { pieces } => assert_eq!(pieces.len(), 2),
        g => panic!("{g:?}"),
    }
    assert_eq!(o.distance_to_point(Point2::new(0.9, 0.2)), 0.0);
    assert!(o.distance_to_point(Point2::new(0.8, 0.2)) > 0.07);
}

#[test]
fn png_images_read_like_pgm() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (16u32, 8u32);
    let pgm = std::fs::read_to_string(data_dir().join("block.pgm")).unwrap();
    let values: Vec<u8> =
        pgm.lines().skip(4).flat_map(|l| l.split_whitespace().map(|v| v.parse::<u8>().unwrap())).collect();
    // RGBA: the same grey in each channel, opaque
    let rgba: Vec<u8> = values.iter().flat_map(|&v| [v, v, v, 255]).collect();
    let path = dir.path().join("block.png");
    let file = std::fs::File::create(&path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(&rgba).unwrap();
    let arm = Arm::sim();
    let spec = |img: &str| {
        image_spec(&format!(
            "[[obstacles]]\nkind = \"image\"\nimage = \"{img}\"\nresolution_m = 0.0625\norigin_m = [0.25, -0.25]\n"
        ))
    };
    let a = Obstacles::from_specs(&arm, &[spec(path.to_str().unwrap())], here()).unwrap();
    let b = Obstacles::from_specs(&arm, &[spec("block.pgm")], &data_dir()).unwrap();
    assert_eq!(a.as_slice()[0].geometry(), b.as_slice()[0].geometry());
}

#[test]
fn fingerprint_is_stable_and_tracks_what_the_grid_depends_on() {
    let arm = Arm::sim();
    let specs = thesis_style_specs();
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let p = CSpaceParams { resolution_rad: 2f64.to_radians(), ..Default::default() };
    let fp = CSpace::build(&arm, &obstacles, &p).unwrap().fingerprint();
    // fixed by FNV-1a over the documented inputs: a change here invalidates saved roadmaps
    assert_eq!(fp, 0x68ac_00b4_a270_5d71_u64, "fingerprint changed: {fp:#018x}");
    // names do not matter
    let mut named = specs.clone();
    if let ObstacleSpec::Circle { name, .. } = &mut named[0] {
        *name = Some("renamed".into());
    }
    let o2 = Obstacles::from_specs(&arm, &named, here()).unwrap();
    assert_eq!(CSpace::build(&arm, &o2, &p).unwrap().fingerprint(), fp);
    // everything else does
    let variants = [
        CSpaceParams { margin_m: 0.01, ..p },
        CSpaceParams { certified: false, ..p },
        CSpaceParams { collision: CollisionMode::Tip, ..p },
        CSpaceParams { link_body: BodyShape::Capsule, ..p },
        CSpaceParams { resolution_rad: 3f64.to_radians(), ..p },
    ];
    for v in variants {
        assert_ne!(CSpace::build(&arm, &obstacles, &v).unwrap().fingerprint(), fp, "{v:?}");
    }
    assert_ne!(CSpace::build(&Arm::lab(), &obstacles, &p).unwrap().fingerprint(), fp);
    let mut moved = specs;
    if let ObstacleSpec::Circle { center_m, .. } = &mut moved[0] {
        center_m[0] += 1e-9;
    }
    let o3 = Obstacles::from_specs(&arm, &moved, here()).unwrap();
    assert_ne!(CSpace::build(&arm, &o3, &p).unwrap().fingerprint(), fp);
}

// ---------------------------------------------------------------------------------------------
// scene files and bad input

#[test]
fn scene_tables_parse_with_defaults_and_reject_unknown_fields() {
    let spec: CSpaceSpec = toml::from_str("").unwrap();
    assert_eq!(spec, CSpaceSpec::default());
    assert_eq!(
        (spec.resolution_deg, spec.collision, spec.margin_m, spec.certified),
        (1.0, CollisionMode::FullLink, 0.0, true)
    );
    let spec: CSpaceSpec =
        toml::from_str("resolution_deg = 0.5\ncollision = \"tip-ik\"\ncertified = false").unwrap();
    assert_eq!(spec.collision, CollisionMode::TipIk);
    let spec: CSpaceSpec = toml::from_str("link_body = \"capsule\"").unwrap();
    assert_eq!(spec.params().unwrap().link_body, BodyShape::Capsule);
    assert!(toml::from_str::<CSpaceSpec>("link_body = \"cylinder\"").is_err());
    assert!(
        toml::from_str::<CSpaceSpec>("resolution = 1.0").unwrap_err().to_string().contains("unknown field")
    );
    assert!(toml::from_str::<CSpaceSpec>("collision = \"links\"").is_err());
    let specs = thesis_style_specs();
    assert_eq!(specs.len(), 4);
    let kinds: Vec<&str> = specs.iter().map(|s| s.kind()).collect();
    assert_eq!(kinds, ["circle", "rect", "polygon", "taught-circle"]);
    for bad in [
        "[[obstacles]]\nkind = \"circle\"\ncenter_m = [0.0, 0.0]\nradius_m = 0.1\ncolour = \"red\"\n",
        "[[obstacles]]\nkind = \"image\"\nyaml = \"a.yaml\"\nres = 1\n",
        "[[obstacles]]\nkind = \"blob\"\n",
        "[[obstacles]]\nkind = \"circle\"\ncenter_m = [0.0, 0.0]\n",
    ] {
        let t: toml::Table = toml::from_str(bad).unwrap();
        assert!(t["obstacles"].clone().try_into::<Vec<ObstacleSpec>>().is_err(), "{bad}");
    }
    // round trip through TOML
    #[derive(serde::Serialize, serde::Deserialize)]
    struct Scene {
        obstacles: Vec<ObstacleSpec>,
    }
    let text = toml::to_string(&Scene { obstacles: specs.clone() }).unwrap();
    assert_eq!(toml::from_str::<Scene>(&text).unwrap().obstacles, specs);
}

fn err_of(specs: Vec<ObstacleSpec>) -> String {
    Obstacles::from_specs(&Arm::sim(), &specs, &data_dir()).expect_err("bad obstacle").to_string()
}

#[test]
fn bad_obstacles_are_reported_by_index_name_and_field() {
    let circle =
        |c: [f64; 2], r: f64| ObstacleSpec::Circle { name: Some("c".into()), center_m: c, radius_m: r };
    let ok = circle([0.0, 0.0], 0.1);
    assert_eq!(
        err_of(vec![ok.clone(), circle([f64::NAN, 0.0], 0.1)]),
        r#"obstacles[1] (circle "c"): center_m[0] = NaN must be a finite number"#
    );
    assert_eq!(
        err_of(vec![circle([0.0, 0.0], -0.1)]),
        r#"obstacles[0] (circle "c"): radius_m = -0.1 must be positive"#
    );
    assert_eq!(
        err_of(vec![circle([0.0, f64::INFINITY], 0.1)]),
        r#"obstacles[0] (circle "c"): center_m[1] = inf must be a finite number"#
    );
    let rect = ObstacleSpec::Rect {
        name: Some("shelf".into()),
        center_m: [0.0, 0.55],
        size_m: [0.3, 0.0],
        angle_deg: 0.0,
    };
    assert_eq!(
        err_of(vec![ok.clone(), ok.clone(), rect]),
        r#"obstacles[2] (rect "shelf"): size_m[1] = 0 must be positive"#
    );
    let rect =
        ObstacleSpec::Rect { name: None, center_m: [0.0, 0.55], size_m: [0.3, 0.1], angle_deg: f64::NAN };
    assert_eq!(err_of(vec![rect]), "obstacles[0] (rect): angle_deg = NaN must be a finite number");
    let poly = |v: Vec<[f64; 2]>| ObstacleSpec::Polygon { name: None, vertices_m: v };
    assert!(
        err_of(vec![poly(vec![[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]])])
            .starts_with("obstacles[0] (polygon): vertices_m")
    );
    assert!(
        err_of(vec![poly(vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])])
            .contains("not a simple polygon")
    );
    assert!(err_of(vec![poly(vec![[0.0, 0.0], [1.0, 0.0]])]).contains("at least 3 vertices"));
    let taught = ObstacleSpec::TaughtCircle {
        name: Some("bottle".into()),
        joints_rad: vec![[0.1, 0.5], [0.2, 0.5], [0.3, 0.5]],
    };
    // q2 fixed, q1 varying: the tip moves on a circle about the base, never collinear — but the
    // same reading three times is
    assert!(Obstacles::from_specs(&Arm::sim(), &[taught], here()).is_ok());
    let taught = ObstacleSpec::TaughtCircle { name: Some("bottle".into()), joints_rad: vec![[0.1, 0.5]; 3] };
    assert!(
        err_of(vec![taught])
            .starts_with(r#"obstacles[0] (taught-circle "bottle"): joints_rad the three tip points"#)
    );
    let taught =
        ObstacleSpec::TaughtCircle { name: None, joints_rad: vec![[0.1, 0.5], [0.2, f64::NAN], [0.3, 0.5]] };
    assert_eq!(
        err_of(vec![taught]),
        "obstacles[0] (taught-circle): joints_rad[1][1] = NaN must be a finite number"
    );
    let jb = ObstacleSpec::JointBox { name: None, min_rad: [0.5, 0.5], max_rad: [0.4, 1.0] };
    assert_eq!(err_of(vec![jb]), "obstacles[0] (joint-box): max_rad[0] = 0.4 must be above min_rad[0] = 0.5");
    // images
    let img = |t: &str| image_spec(&format!("[[obstacles]]\nkind = \"image\"\nname = \"map\"\n{t}"));
    let e = err_of(vec![img("yaml = \"missing.yaml\"\n")]);
    assert!(
        e.starts_with(r#"obstacles[0] (image "map"): cannot read "#) && e.contains("missing.yaml"),
        "{e}"
    );
    let e = err_of(vec![img("image = \"block.pgm\"\nresolution_m = -1.0\norigin_m = [0.0, 0.0]\n")]);
    assert_eq!(e, r#"obstacles[0] (image "map"): resolution_m = -1 must be positive"#);
    let e = err_of(vec![img("image = \"block.pgm\"\norigin_m = [0.0, 0.0]\n")]);
    assert!(e.contains("resolution_m is required"), "{e}");
    let e = err_of(vec![img("yaml = \"block.yaml\"\nresolution_m = 0.1\n")]);
    assert!(e.contains("resolution_m must not be given together with yaml"), "{e}");
    let e = err_of(vec![img("image = \"block.yaml\"\nresolution_m = 0.1\norigin_m = [0.0, 0.0]\n")]);
    assert!(e.contains("not a PGM (P2/P5) or PNG image"), "{e}");
    let e = err_of(vec![img(
        "image = \"block.pgm\"\nresolution_m = 0.1\norigin_m = [0.0, 0.0]\nfree_thresh = 0.9\n",
    )]);
    assert!(e.contains("free_thresh = 0.9 must not exceed occupied_thresh"), "{e}");
}

#[test]
fn bad_cspace_parameters_are_named() {
    let arm = Arm::sim();
    let none = Obstacles::default();
    let err = |p: CSpaceParams| CSpace::build(&arm, &none, &p).unwrap_err().to_string();
    assert!(
        err(CSpaceParams { resolution_rad: 0.01f64.to_radians(), ..Default::default() })
            .starts_with("cspace.resolution_deg = 0.01")
    );
    assert!(
        err(CSpaceParams { resolution_rad: 0.01f64.to_radians(), ..Default::default() })
            .contains("more than 100000000")
    );
    assert!(
        err(CSpaceParams { resolution_rad: f64::NAN, ..Default::default() })
            .starts_with("cspace.resolution_deg = NaN")
    );
    assert!(err(CSpaceParams { margin_m: -0.1, ..Default::default() }).starts_with("cspace.margin_m = -0.1"));
    assert!(
        err(CSpaceParams { margin_m: f64::INFINITY, ..Default::default() })
            .starts_with("cspace.margin_m = inf")
    );
    assert!(
        err(CSpaceParams { collision: CollisionMode::TipIk, ..Default::default() })
            .starts_with("cspace.certified = true cannot")
    );
    let spec = CSpaceSpec { resolution_deg: -1.0, ..Default::default() };
    assert_eq!(
        spec.params().unwrap_err().to_string(),
        "cspace.resolution_deg = -1 must be a positive finite number"
    );
    // 0.1° is fine: 3501² ≈ 1.2·10⁷ cells
    let cs = CSpace::build(
        &arm,
        &none,
        &CSpaceParams { resolution_rad: 0.1f64.to_radians(), ..Default::default() },
    )
    .unwrap();
    assert_eq!(cs.shape(), [3501, 3501]);
    assert_eq!(cs.free_fraction(), 1.0);
    assert!(matches!(
        CSpace::build(&arm, &none, &CSpaceParams { margin_m: -1.0, ..Default::default() }),
        Err(Error::Param { field: "margin_m", .. })
    ));
}

#[test]
fn queries_outside_the_limits_or_not_finite_are_not_free() {
    let arm = Arm::sim();
    let cs = CSpace::build(&arm, &Obstacles::default(), &CSpaceParams::default()).unwrap();
    assert!(cs.is_free(JointPos::new(0.0, 0.0)));
    assert!(!cs.is_free(JointPos::new(3.1, 0.0)));
    assert!(!cs.is_free(JointPos::new(f64::NAN, 0.0)));
    assert!(!cs.segment_free(JointPos::new(0.0, 0.0), JointPos::new(0.0, 3.1)));
    assert!(!cs.segment_free(JointPos::new(0.0, f64::NAN), JointPos::new(0.0, 0.0)));
    assert!(cs.segment_free(JointPos::new(-3.0, -3.0), JointPos::new(3.0, 3.0)));
    assert!(!cs.is_free_cell(351, 0));
    let u8s = cs.to_u8();
    assert_eq!(u8s.len(), 351 * 351);
    assert!(u8s.iter().all(|&b| b == 1));
}

// ---------------------------------------------------------------------------------------------
// properties

mod properties {
    use proptest::prelude::*;
    use twolink_cspace::{Geometry, ObstacleSpec, Obstacles, circle_through};
    use twolink_kin::{Arm, Point2};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Three points on a known circle, spread at least 10° apart, give back its centre and
        /// radius (relative 1e-9).
        #[test]
        fn circle_through_recovers_the_circle(
            cx in -2.0f64..2.0, cy in -2.0f64..2.0, r in 0.01f64..1.0,
            a in -3.1f64..3.1, gap1 in 0.2f64..2.5, gap2 in 0.2f64..2.5,
        ) {
            let at = |t: f64| Point2::new(cx + r * t.cos(), cy + r * t.sin());
            let (c, rr) = circle_through([at(a), at(a + gap1), at(a + gap1 + gap2)]).expect("spread points");
            prop_assert!((c - Point2::new(cx, cy)).norm() < 1e-9 * (1.0 + r));
            prop_assert!((rr - r).abs() < 1e-9 * (1.0 + r));
        }

        /// A star polygon (simple, usually concave) is covered exactly by its convex pieces:
        /// areas add up, every piece is convex and counter-clockwise, and points inside the
        /// polygon (by the even–odd rule) lie in some piece.
        #[test]
        fn convex_pieces_cover_the_polygon(
            radii in proptest::collection::vec(0.02f64..0.2, 3..12), phase in -3.0f64..3.0,
        ) {
            let n = radii.len();
            let v: Vec<[f64; 2]> = radii.iter().enumerate().map(|(k, r)| {
                let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                [r * a.cos(), r * a.sin()]
            }).collect();
            let spec = ObstacleSpec::Polygon { name: None, vertices_m: v.clone() };
            let Ok(o) = Obstacles::from_specs(&Arm::sim(), &[spec], ".".as_ref()) else {
                // only a degenerate star (three rays nearly in line) may be rejected
                return Ok(());
            };
            let Geometry::Region { pieces } = o.as_slice()[0].geometry() else { panic!("region") };
            let shoelace = |p: &[[f64; 2]]| {
                0.5 * (0..p.len()).map(|k| { let (a, b) = (p[k], p[(k + 1) % p.len()]); a[0] * b[1] - a[1] * b[0] }).sum::<f64>()
            };
            let total: f64 = pieces.iter().map(|p| p.area()).sum();
            prop_assert!((total - shoelace(&v).abs()).abs() < 1e-12);
            for p in pieces {
                prop_assert!(p.area() > 0.0);
            }
            // even–odd point-in-polygon on a lattice
            for i in -10..=10 {
                for j in -10..=10 {
                    let q = Point2::new(i as f64 * 0.0191 + 1e-7, j as f64 * 0.0193 + 2e-7);
                    let mut inside = false;
                    for k in 0..n {
                        let (a, b) = (v[k], v[(k + 1) % n]);
                        if (a[1] > q.y) != (b[1] > q.y) && q.x < a[0] + (q.y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
                            inside = !inside;
                        }
                    }
                    let in_pieces = pieces.iter().any(|p| p.distance_to_point(q) == 0.0);
                    let near_edge = (0..n).any(|k| {
                        let (a, b) = (Point2::new(v[k][0], v[k][1]), Point2::new(v[(k + 1) % n][0], v[(k + 1) % n][1]));
                        let t = ((q - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
                        (q - (a + (b - a) * t)).norm() < 1e-9
                    });
                    if !near_edge {
                        prop_assert_eq!(in_pieces, inside, "{:?}", q);
                    }
                }
            }
        }
    }
}

#[test]
fn public_types_can_cross_threads() {
    fn send_sync<T: Send + Sync + Clone + std::fmt::Debug>() {}
    send_sync::<CSpace>();
    send_sync::<Checker>();
    send_sync::<Obstacles>();
    send_sync::<WorkspaceGrid>();
    send_sync::<Error>();
}

// ---------------------------------------------------------------------------------------------
// The exact continuous segment check.

/// The exact distance of the collision bodies of `mode` at `q` (parry, the point checker).
fn body_distance(checker: &Checker, mode: CollisionMode, q: JointPos) -> f64 {
    match mode {
        CollisionMode::FullLink => checker.clearance(q),
        _ => checker.tip_clearance(q),
    }
}

/// Dense samples along `a → b`, spaced so that no body point moves more than `spacing_m` between
/// two samples (the motion bound of the links, computed here from the arm's reach).
fn dense(arm: &Arm, a: JointPos, b: JointPos, spacing_m: f64) -> impl Iterator<Item = JointPos> {
    let d = b - a;
    let reach = arm.reach_max_m() + 0.2;
    let travel = reach * (d.q1.abs() + (d.q1 + d.q2).abs());
    let n = ((travel / spacing_m).ceil() as usize).max(1);
    (0..=n).map(move |k| interpolate(a, b, k as f64 / n as f64))
}

#[test]
fn exact_segments_are_never_free_where_dense_sampling_finds_contact() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (mut free, mut blocked, mut near) = (0usize, 0usize, 0usize);
    for scene in 0..6 {
        let arm = match scene {
            0 => Arm::sim(),
            1 => Arm::lab(),
            _ => random_arm(&mut rng),
        };
        let (specs, _) = random_scene(&mut rng, &arm);
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let margin = if scene == 3 { 0.01 } else { 0.0 };
        let mode = if scene == 2 { CollisionMode::Tip } else { CollisionMode::FullLink };
        let link_body = if scene == 1 { BodyShape::Capsule } else { BodyShape::Brick };
        let cs = CSpace::build(
            &arm,
            &obstacles,
            &CSpaceParams { link_body, ..params(mode, scene != 4, 2.0, margin) },
        )
        .unwrap();
        let checker = cs.checker();
        let lim = *arm.limits();
        for _ in 0..40 {
            let a =
                JointPos::new(rng.random_range(lim.lo.q1..lim.hi.q1), rng.random_range(lim.lo.q2..lim.hi.q2));
            let span = rng.random_range(0.05..0.3);
            let b = a + JointPos::new(rng.random_range(-span..span), rng.random_range(-span..span));
            if !lim.contains(b) {
                continue;
            }
            let min = dense(&arm, a, b, 2e-4)
                .map(|q| body_distance(checker, mode, q))
                .fold(f64::INFINITY, f64::min);
            let exact = cs.segment_free_exact(a, b);
            if exact {
                // free: every dense sample clear of the margin
                assert!(min > margin, "scene {scene}: {a} → {b} exactly free, but a sample is {min} m away");
                free += 1;
            } else {
                // not free: where it stopped is within margin + ε, and the dense walk (samples 0.2 mm
                // of travel apart) gets within 0.1 mm of that
                let c = cs.segment_contact_exact(a, b).expect("a stop");
                let at = body_distance(checker, mode, c.at);
                assert!(at <= margin + twolink_cspace::EXACT_EPS_M + 1e-12, "scene {scene}: stop at {at} m");
                assert!(!c.contacts.is_empty() && !c.budget, "scene {scene}: {c:?}");
                assert!(min <= margin + 1e-4, "scene {scene}: not free but the dense minimum is {min}");
                blocked += 1;
            }
            if (min - margin).abs() < 0.01 {
                near += 1;
            }
        }
    }
    assert!(free > 40 && blocked > 40 && near > 10, "{free} free, {blocked} blocked, {near} near");
}

#[test]
fn exact_agrees_with_the_certified_grid_far_from_obstacles() {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let mut agreed = [0usize; 2];
    for scene in 0..3 {
        let arm = if scene == 0 { Arm::sim() } else { random_arm(&mut rng) };
        let (specs, _) = random_scene(&mut rng, &arm);
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let cs = CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, true, 1.0, 0.0)).unwrap();
        let lim = *arm.limits();
        for _ in 0..200 {
            let a =
                JointPos::new(rng.random_range(lim.lo.q1..lim.hi.q1), rng.random_range(lim.lo.q2..lim.hi.q2));
            let span = 30.0 * cs.resolution_rad();
            let b = a + JointPos::new(rng.random_range(-span..span), rng.random_range(-span..span));
            if !lim.contains(b) {
                continue;
            }
            let grid = cs.segment_free(a, b);
            let min =
                dense(&arm, a, b, 2e-3).map(|q| cs.checker().clearance(q)).fold(f64::INFINITY, f64::min);
            // the certified grid is sound: whatever it accepts is exactly free
            if grid {
                assert!(cs.segment_free_exact(a, b), "scene {scene}: grid-free {a} → {b} not exactly free");
                agreed[1] += 1;
            }
            // far from obstacles (every sample 3 cm clear: more than the growth plus a cell's travel)
            // both accept; through an obstacle both refuse
            if min > 0.03 {
                assert!(grid && cs.segment_free_exact(a, b), "scene {scene}: {a} → {b} {min} m clear");
            }
            if min == 0.0 {
                assert!(!grid && !cs.segment_free_exact(a, b));
                agreed[0] += 1;
            }
        }
    }
    assert!(agreed[0] > 25 && agreed[1] > 100, "{agreed:?}");
}

#[test]
fn exact_segment_decides_a_graze_at_the_tolerance() {
    // q2 = 0: the arm is straight and its farthest point, link 2's outer corner, circles the base
    // at R; a disk on the x axis at R + r + δ is missed by exactly δ as q1 sweeps through 0
    let arm = Arm::sim();
    let b2 = arm.links()[1].body();
    let r_far = (arm.a1() + b2.x_max_m).hypot(b2.half_width_m);
    let eps = twolink_cspace::EXACT_EPS_M;
    for (delta, margin, free) in [
        (1e-3, 0.0, true),
        (2.0 * eps, 0.0, true),
        (0.5 * eps, 0.0, false),
        (-1e-6, 0.0, false),
        (0.004 + 2.0 * eps, 0.004, true),
        (0.004 + 0.5 * eps, 0.004, false),
    ] {
        let r = 0.05;
        let specs = [ObstacleSpec::Circle {
            name: Some("post".into()),
            center_m: [r_far + r + delta, 0.0],
            radius_m: r,
        }];
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let cs =
            CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, true, 1.0, margin)).unwrap();
        let (a, b) = (JointPos::new(-0.4, 0.0), JointPos::new(0.4, 0.0));
        assert_eq!(cs.segment_free_exact(a, b), free, "δ = {delta}, margin {margin}");
        assert_eq!(cs.segment_free_exact(b, a), free, "reversed, δ = {delta}");
        // the certified grid refuses all of them: the corner passes within its growth bound
        assert!(!cs.segment_free(a, b));
        if !free {
            let c = cs.segment_contact_exact(a, b).unwrap();
            // the corner at angle −atan(hw / (a1 + x_max)) reaches the axis at q1 = atan(...)
            let t_touch = 0.5 - (b2.half_width_m / (arm.a1() + b2.x_max_m)).atan() / 0.8;
            assert!((c.t - t_touch).abs() < 0.01, "t {} vs {t_touch}", c.t);
            assert_eq!((c.contacts[0].part, c.contacts[0].name.as_deref()), (Part::Link2, Some("post")));
        }
        // a wider clearance asked: refused when δ is below it
        assert_eq!(cs.segment_clear_exact(a, b, 5e-4), delta - margin > 5e-4 + eps);
    }
}

#[test]
fn exact_segment_against_joint_boxes_limits_and_nan() {
    let arm = Arm::sim();
    let specs = [ObstacleSpec::JointBox {
        name: Some("keep-out".into()),
        min_rad: [-0.25, -0.25],
        max_rad: [0.25, 0.25],
    }];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    // past the corner (0.25, 0.25) along the anti-diagonal: touching the closed box counts
    let through_corner = (JointPos::new(0.0, 0.5), JointPos::new(0.5, 0.0));
    assert!(!cs.segment_free_exact(through_corner.0, through_corner.1));
    let c = cs.segment_contact_exact(through_corner.0, through_corner.1).unwrap();
    // (the crossing is found within JOINT_BOX_EPS_RAD of the faces: 2e-12 of t at 0.5 rad per unit)
    assert!((c.t - 0.5).abs() < 1e-11 && c.contacts[0].part == Part::Joints, "{c:?}");
    let beside = (JointPos::new(0.0, 0.51), JointPos::new(0.51, 0.0));
    assert!(
        cs.segment_free_exact(beside.0, beside.1) && cs.segment_contact_exact(beside.0, beside.1).is_none()
    );
    // a segment along an axis through the box, and one inside it
    assert!(!cs.segment_free_exact(JointPos::new(-1.0, 0.0), JointPos::new(1.0, 0.0)));
    assert!(!cs.segment_free_exact(JointPos::new(0.1, 0.1), JointPos::new(0.1, 0.1)));
    // beyond the limits or NaN: never free
    let out = JointPos::new(3.2, 0.0);
    assert!(!cs.segment_free_exact(JointPos::new(2.0, 1.0), out) && !cs.is_free_exact(out));
    let c = cs.segment_contact_exact(JointPos::new(2.0, 1.0), out).unwrap();
    assert_eq!((c.t, c.contacts.len()), (1.0, 0));
    let nan = JointPos::new(f64::NAN, 0.0);
    assert!(!cs.segment_free_exact(nan, JointPos::new(1.0, 1.0)) && !cs.is_free_exact(nan));
    // a point segment is its point
    let q = JointPos::new(1.0, 1.0);
    assert!(cs.segment_free_exact(q, q) && cs.is_free_exact(q));
}

/// Segments that run along a joint box's face, or end next to it, one or a few ulps outside: the
/// soak found a straight segment at `q2 = max + 1 ulp` that the exact check called free while
/// `interpolate` put one of its points on the face, inside the closed box, and a segment ending
/// one ulp below a face that it called blocked. The exact check must agree with every
/// interpolated point, and a segment that only crosses a face within rounding of a corner is
/// refused rather than called free.
#[test]
fn exact_segment_next_to_joint_box_faces_agrees_with_its_points() {
    let arm = Arm::sim();
    let (min, max) = ([0.5074951929447276, -0.5271362899215669], [1.572081867115735, -0.07380680521300881]);
    let specs = [ObstacleSpec::JointBox { name: None, min_rad: min, max_rad: max }];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    let up = |x: f64, n: i32| (0..n).fold(x, |x, _| x.next_up());
    let down = |x: f64, n: i32| (0..n).fold(x, |x, _| x.next_down());
    // along the upper q2 face, 1–3 ulps above it, q1 across the box (the soak's case)
    for n in 1..=3 {
        let (a, b) = (JointPos::new(0.748009, up(max[1], n)), JointPos::new(0.807348, up(max[1], n)));
        assert!(cs.segment_free_exact(a, b), "{n} ulps above the face");
        assert!((0..=1000).all(|k| cs.is_free_exact(interpolate(a, b, k as f64 / 1000.0))));
        // and on the face itself: in the closed box
        let on = JointPos::new(a.q1, max[1]);
        assert!(!cs.segment_free_exact(on, JointPos::new(b.q1, max[1])) && !cs.is_free_exact(on));
    }
    // from far below, ending 1 ulp below the lower q2 face (the soak's other case), and ending on it
    let from = JointPos::new(0.67475631028424, -1.2);
    for (end, free) in [(down(min[1], 1), true), (min[1], false)] {
        let goal = JointPos::new(0.9, end);
        assert_eq!(cs.segment_free_exact(from, goal), free, "end {end}");
        assert_eq!(cs.segment_contact_exact(from, goal).is_none(), free);
    }
    // random segments through a ±4 ulp neighbourhood of the box's corners, either joint moving
    // or not: free only when every interpolated point is, and a refusal names the box
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut free, mut refused) = (0, 0);
    for _ in 0..20_000 {
        let corner = [[min[0], max[0]][rng.random_range(0..2)], [min[1], max[1]][rng.random_range(0..2)]];
        let jitter = |x: f64, rng: &mut ChaCha8Rng| {
            let n = rng.random_range(-4..=4);
            if n >= 0 { up(x, n) } else { down(x, -n) }
        };
        let through = JointPos::new(jitter(corner[0], &mut rng), jitter(corner[1], &mut rng));
        let dir = JointPos::new(
            [0.0, rng.random_range(-0.3..0.3)][rng.random_range(0..2)],
            rng.random_range(-0.3..0.3),
        );
        let s = rng.random_range(0.0..1.0);
        let (a, b) = (through - dir * s, through + dir * (1.0 - s));
        if cs.segment_free_exact(a, b) {
            free += 1;
            let ts = (0..=64).map(|k| k as f64 / 64.0).chain([s]);
            assert!(ts.map(|t| interpolate(a, b, t)).all(|q| cs.is_free_exact(q)), "{a} → {b}");
        } else {
            refused += 1;
            let c = cs.segment_contact_exact(a, b).unwrap();
            assert_eq!(c.contacts.iter().map(|c| c.part).collect::<Vec<_>>(), [Part::Joints], "{c:?}");
        }
    }
    assert!(free > 1000 && refused > 1000, "{free} free, {refused} refused");
}
