//! The brute-force reference: independent of the crate's sweep, SAT and triangulation.

use crate::common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use twolink_cspace::{BodyShape, CSpace, CSpaceParams, Checker, CollisionMode, ObstacleSpec, Obstacles};
use twolink_kin::{Arm, JointPos, Point2, Preset, interpolate};

/// A plain point: the reference avoids nalgebra so that it stays fast in debug builds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct V(f64, f64);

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
pub(crate) enum RefShape {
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
pub(crate) fn random_scene(rng: &mut ChaCha8Rng, arm: &Arm) -> (Vec<ObstacleSpec>, Vec<RefShape>) {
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

/// Scene `scene` of the dense-sampling tests, on a 2° grid: the sim arm, the lab arm with capsule
/// links, then random arms, each in a random scene (arm drawn first); the tip mode on scene 2,
/// `margin_m` on scene 3 (0 elsewhere), certified cells except on scene 4.
pub(crate) fn varied_scene(
    scene: usize,
    rng: &mut ChaCha8Rng,
    margin_m: f64,
) -> (Arm, CSpace, CollisionMode) {
    let arm = match scene {
        0 => Arm::sim(),
        1 => Arm::lab(),
        _ => random_arm(rng),
    };
    let (specs, _) = random_scene(rng, &arm);
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).expect("a random scene validates");
    let margin = if scene == 3 { margin_m } else { 0.0 };
    let mode = if scene == 2 { CollisionMode::Tip } else { CollisionMode::FullLink };
    let link_body = if scene == 1 { BodyShape::Capsule } else { BodyShape::Brick };
    let certified = scene != 4;
    let cs =
        CSpace::build(&arm, &obstacles, &CSpaceParams { link_body, ..params(mode, certified, 2.0, margin) })
            .expect("the C-space builds");
    (arm, cs, mode)
}

pub(crate) fn random_arm(rng: &mut ChaCha8Rng) -> Arm {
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
        let (arm, cs, mode) = varied_scene(scene, &mut rng, 0.015);
        let margin = cs.params().margin_m;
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
