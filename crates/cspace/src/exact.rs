//! The exact, continuous check of a straight joint-space segment: true only if the arm, with the
//! margin, is collision-free at *every* configuration of the segment, decided from the exact
//! geometry (the checker of `collision.rs`), not from the grid and not by sampling.
//!
//! **Conservative advancement.** Along `q(t) = a + t·(b − a)`, `t ∈ [0, 1]`, with `d = b − a`,
//! no point of a body moves farther than its path length, and (the bound the certified growth
//! of `cspace.rs` uses, per unit of `t`):
//! - a point of link 1 at most `v1 = r1·|d1|`,
//! - a point of link 2 at most `v2 = a1·|d1| + r2·|d1 + d2|`,
//! - the tip at most `a1·|d1| + a2·|d1 + d2|`,
//!
//! where `r_k` is the link body's reach (its farthest point from the joint axis). Once a segment
//! needs more than one sample, link 2's (and the tip's) bound is tightened by the direction of
//! the velocities ([`motion_along`]): `a1·|d1| + r2·|d1 + d2|` is reached only where the elbow's
//! velocity and a point's velocity about the elbow point the same way; the exact largest speed
//! of the body's corners over the segment's range of `q2` is lower wherever they do not (about a
//! fifth lower on the bench query's segments near obstacles). So if at `q(t)`
//! link `k` is at distance `c_k` from every obstacle, it stays farther than the margin `m` for
//! all of `[t, t + (c_k − m − ε/2)/v_k]`. The check starts at `t = 0`, measures both links'
//! distances exactly, jumps by the smaller of the two steps, and repeats until `t` passes 1; it
//! stops with a contact as soon as a measured distance is within `m + ε` of an obstacle.
//! Joint boxes are joint-space sets: the segment is tested against each closed box directly
//! (slab clipping). Each joint's ends decide exactly where they can (both beyond one face: no
//! point of the segment is in the box); where a joint crosses a face, the crossing's `t` is a
//! rounded division, and the box is grown by [`JOINT_BOX_EPS_RAD`] = 1e-12 rad for it.
//!
//! The yes/no checks (`CSpace::segment_free_exact`, `segment_clear_exact`, `ExactSpace`) apply
//! the same bound breadth-first ([`covered`]): the middle first, each sample covering both of its
//! sides, the middles of what is left next, so a colliding segment is refused after a few
//! evaluations wherever it collides. The checks that say *where* a segment first collides
//! (`segment_contact_exact`) advance from `t = 0` as above.
//!
//! **Tolerance** ε = [`EXACT_EPS_M`] = 1e-6 m (1 µm):
//! - *free* means every configuration of the closed segment keeps every link (or the tip) at
//!   least `m + ε/2` from every obstacle, and no configuration is in a joint box;
//! - *not free* means some configuration of the segment comes within `m + ε` of an obstacle or
//!   lies in a joint box: a contact closer than ε to the margin counts as a collision.
//!
//! Each step is at least `ε/(2·v)` of the segment, so the work is bounded; in practice an edge
//! well clear of the obstacles takes a handful of distance evaluations, a segment that grazes
//! an obstacle at distance `δ` about `v·π/√(δ·κ)` for the curvature `κ` of the distance along
//! it. More than [`MAX_EVALS`] evaluations (a segment sliding along an obstacle within a few ε)
//! count as *not free*: conservative, never a hang.
//!
//! The collision body follows the C-space's mode: both link bodies for `full-link`, the tip
//! point for `tip` and `tip-ik` (whose grid approximates exactly that).

use twolink_kin::{Arm, JointPos, interpolate};

use crate::collision::{Checker, Contact};

/// The exact check's tolerance, metres: a configuration within `margin + EXACT_EPS_M` of an
/// obstacle counts as a collision for the segment check (see the module doc).
pub const EXACT_EPS_M: f64 = 1e-6;

/// The exact check's tolerance against joint boxes, radians: a segment that comes within
/// `JOINT_BOX_EPS_RAD` of a box while crossing one of its faces counts as entering it (the
/// crossing's `t` rounds; see the module doc). A point check has no tolerance.
pub const JOINT_BOX_EPS_RAD: f64 = 1e-12;

/// The most distance evaluations one segment check makes before it answers *not free*.
pub const MAX_EVALS: usize = 1 << 20;

/// Which bodies collide.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Bodies {
    /// Both link bodies.
    Links,
    /// The tip point.
    Tip,
}

/// Where a segment check stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Stop {
    /// A configuration within `need + ε` of a workspace obstacle at this `t`.
    Near(f64),
    /// The segment enters a joint box at this `t`: the box's position among the checker's boxes.
    Box(f64, usize),
    /// The evaluation budget ran out at this `t`.
    Budget(f64),
}

impl Stop {
    pub fn t(self) -> f64 {
        match self {
            Stop::Near(t) | Stop::Box(t, _) | Stop::Budget(t) => t,
        }
    }
}

/// The first `t ∈ [0, 1]` at which `a + t·(b − a)` lies in (or within [`JOINT_BOX_EPS_RAD`] of) a
/// closed joint box, and that box's position among the checker's boxes; `None` when there is none.
///
/// Per joint, the ends decide exactly where they can: both beyond the same face of the box's
/// slab, no point of the segment is in it (and no interpolated point either: `interpolate` stays
/// between the ends); both within the slab, every point is. Only a joint whose ends lie on two
/// sides of a face needs the `t` at which it crosses; that division rounds, so the slab is grown
/// by the tolerance there, which keeps a segment passing a box corner within rounding of it from
/// being called free.
fn first_box_entry(checker: &Checker, a: JointPos, b: JointPos) -> Option<(f64, usize)> {
    let mut first: Option<(f64, usize)> = None;
    for (i, (min, max)) in checker.joint_boxes().enumerate() {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut hit = true;
        for k in 0..2 {
            let (p, e, mn, mx) = (a[k], b[k], min[k], max[k]);
            if (p < mn && e < mn) || (p > mx && e > mx) {
                hit = false;
                break;
            }
            if (mn..=mx).contains(&p) && (mn..=mx).contains(&e) {
                continue;
            }
            // the ends are on two sides of a face, so e ≠ p
            let dk = e - p;
            let (t0, t1) = ((mn - JOINT_BOX_EPS_RAD - p) / dk, (mx + JOINT_BOX_EPS_RAD - p) / dk);
            let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
            lo = lo.max(t0);
            hi = hi.min(t1);
            if lo > hi {
                hit = false;
                break;
            }
        }
        if hit && first.is_none_or(|(f, _)| lo < f) {
            first = Some((lo, i));
        }
    }
    first
}

/// Motion bounds per unit of `t` along `a → b`: `[link 1, link 2]` (or `[0, tip]` for the tip).
pub(crate) fn motion(arm: &Arm, reach: [f64; 2], bodies: Bodies, a: JointPos, b: JointPos) -> [f64; 2] {
    let d = b - a;
    let (d1, d12) = (d.q1.abs(), (d.q1 + d.q2).abs());
    match bodies {
        Bodies::Links => [reach[0] * d1, arm.a1() * d1 + reach[1] * d12],
        Bodies::Tip => [0.0, arm.a1() * d1 + arm.a2() * d12],
    }
}

/// Motion bounds per unit of `t` along `a → b`: as [`motion`], with link 2's
/// (or the tip's) bound from the direction of each body point's velocity, never above
/// [`motion`]'s.
///
/// Rotated into link 1's frame, a point `w` of link 2 (link frame) moves at
/// `|d1·a1·x̂ + d12·R(q2)·w|`, `d12 = d1 + d2`, whose square is
/// `(d1·a1)² + d12²·|w|² + 2·d1·a1·d12·ρ(q2)` with `ρ(q2) = w_x·cos q2 − w_y·sin q2 =
/// |w|·cos(q2 + φ_w)`. Along the segment, `q2` runs from `a2` to `b2`: the sign of
/// `d1·d12` says whether the largest or the smallest `ρ` gives the largest speed, and it lies at
/// an end of the interval unless the interval holds the angle where `cos(q2 + φ_w) = ±1`. The
/// speed is a convex function of `w`, so over the body it is largest at the points of
/// `SpeedPoints` (plus `|d12|·radius` for a capsule). [`motion`] is the same bound with `ρ`
/// replaced by `|w|`: `a1·|d1| + |w|·|d12|`, reached only when the elbow's and the point's
/// velocities about the elbow point the same way.
pub(crate) fn motion_along(checker: &Checker, bodies: Bodies, a: JointPos, b: JointPos) -> [f64; 2] {
    let arm = checker.arm();
    let loose = motion(arm, checker.reach(), bodies, a, b);
    let points = match bodies {
        Bodies::Links => checker.link2_points(),
        Bodies::Tip => checker.tip_points(),
    };
    let d = b - a;
    let (elbow, d12) = (arm.a1() * d.q1, d.q1 + d.q2);
    let cross = elbow * d12;
    let (q_a, q_b) = (a.q2, b.q2);
    let (q_lo, q_hi) = if q_a <= q_b { (q_a, q_b) } else { (q_b, q_a) };
    let ((s0, c0), (s1, c1)) = (q_lo.sin_cos(), q_hi.sin_cos());
    // the angle at which σ·ρ is largest, σ the sign of d1·d12: cos(q2 + φ) = σ
    let turn = if cross >= 0.0 { 0.0 } else { std::f64::consts::PI };
    let mut v2_sq = 0.0f64;
    for &(x, y, phi) in &points.points[..points.count] {
        let len_sq = x * x + y * y;
        let at = turn - phi;
        let k = ((q_lo - at) / std::f64::consts::TAU).ceil();
        let extreme = if at + k * std::f64::consts::TAU <= q_hi {
            len_sq.sqrt()
        } else {
            let (r0, r1) = (x * c0 - y * s0, x * c1 - y * s1);
            if cross >= 0.0 { r0.max(r1) } else { -(r0.min(r1)) }
        };
        v2_sq = v2_sq.max(elbow * elbow + d12 * d12 * len_sq + 2.0 * cross.abs() * extreme);
    }
    // a relative 1e-12 for the rounding of the terms
    let v2 = v2_sq.max(0.0).sqrt() * (1.0 + 1e-12) + d12.abs() * points.radius;
    [loose[0], v2.min(loose[1])]
}

/// The distances at `q` that decide the span it covers ([`span_of`]): each body's distance to
/// the nearest workspace obstacle, or a lower bound of it; `None` when a body is within
/// `need + ε` at `q`. Distances are measured only up to what covers `wanted` (the rest of the
/// segment or interval) for bodies moving at most `v` (per unit of `t`): beyond that, no need to
/// measure further. A body found within `need + ε` ends the measuring
/// ([`Checker::link_distances_within`]).
#[inline]
fn clear_distances(
    checker: &Checker,
    bodies: Bodies,
    need_m: f64,
    v: [f64; 2],
    q: JointPos,
    wanted: f64,
) -> Option<[f64; 2]> {
    let eps = EXACT_EPS_M;
    let cap = [need_m + eps + v[0] * wanted + eps, need_m + eps + v[1] * wanted + eps];
    let dist = match bodies {
        Bodies::Links => checker.link_distances_within(q, cap, false, need_m + eps),
        Bodies::Tip => [f64::INFINITY, checker.tip_distance(q, cap[1])],
    };
    (dist[0] - need_m > eps && dist[1] - need_m > eps).then_some(dist)
}

/// The span of `t` on either side of a configuration whose bodies are at least `dist` from
/// every obstacle (each more than `need + ε`) that keeps every body moving at most `v` (per unit
/// of `t`) farther than `need + ε/2`.
#[inline]
fn span_of(dist: [f64; 2], need_m: f64, v: [f64; 2]) -> f64 {
    let mut span = f64::INFINITY;
    for k in 0..2 {
        if v[k] > 0.0 {
            span = span.min((dist[k] - need_m - 0.5 * EXACT_EPS_M) / v[k]);
        }
    }
    span
}

/// Conservative advancement along `a → b` (both ends assumed inside the limits): `Ok(())` when
/// every configuration keeps each body farther than `need + ε/2` from every workspace obstacle
/// and outside every joint box, else where it stopped.
pub(crate) fn advance(
    checker: &Checker,
    bodies: Bodies,
    need_m: f64,
    a: JointPos,
    b: JointPos,
) -> Result<(), Stop> {
    let t_box = first_box_entry(checker, a, b);
    let t_end = t_box.map_or(1.0, |(t, _)| t);
    let v = motion_along(checker, bodies, a, b);
    let mut t = 0.0f64;
    for _ in 0..MAX_EVALS {
        let Some(dist) = clear_distances(checker, bodies, need_m, v, interpolate(a, b, t), 1.0 - t) else {
            return Err(Stop::Near(t));
        };
        let step = span_of(dist, need_m, v);
        if t + step >= t_end {
            return match t_box {
                Some((tb, i)) => Err(Stop::Box(tb, i)),
                None => Ok(()),
            };
        }
        t += step;
    }
    Err(Stop::Budget(t))
}

/// The yes/no form of [`advance`]: true when the segment is free. The same bound, applied
/// breadth-first: the middle of `[0, 1]` is measured, its clearance covers `[t − r, t + r]`
/// (`r` = the smaller of `(c_k − m − ε/2)/v_k`), and the middles of the uncovered parts are
/// measured next. A sample within `m + ε` answers *not free* at once, so a colliding segment
/// is usually refused after a few evaluations wherever it collides, and each sample of a free
/// segment covers both of its sides. At most [`MAX_EVALS`] evaluations, then *not free*.
pub(crate) fn covered(checker: &Checker, bodies: Bodies, need_m: f64, a: JointPos, b: JointPos) -> bool {
    if first_box_entry(checker, a, b).is_some() {
        return false;
    }
    // the bound of `motion` until a sample leaves something uncovered, then `motion_along`'s
    // (tighter, and worth computing only for a segment that needs more than one sample)
    let mut v = motion(checker.arm(), checker.reach(), bodies, a, b);
    let mut tight = false;
    let mut open = std::collections::VecDeque::with_capacity(16);
    open.push_back((0.0f64, 1.0f64));
    let mut evals = 0usize;
    while let Some((lo, hi)) = open.pop_front() {
        if evals >= MAX_EVALS {
            return false;
        }
        evals += 1;
        let (t, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let Some(dist) = clear_distances(checker, bodies, need_m, v, interpolate(a, b, t), half) else {
            return false;
        };
        let mut r = span_of(dist, need_m, v);
        if r < half && !tight {
            // distances measured against the looser bound's cap are still lower bounds
            tight = true;
            v = motion_along(checker, bodies, a, b);
            r = span_of(dist, need_m, v);
        }
        if r < half {
            open.push_back((lo, t - r));
            open.push_back((t + r, hi));
        }
    }
    true
}

/// The contacts at a stop: within `need + ε` of the obstacles (or the box) at `q`.
pub(crate) fn contacts_at(checker: &Checker, bodies: Bodies, need_m: f64, q: JointPos) -> Vec<Contact> {
    let mut out = match bodies {
        Bodies::Links => checker.contacts(q, need_m + EXACT_EPS_M),
        Bodies::Tip => {
            let mut c = checker.tip_contacts(q, need_m + EXACT_EPS_M);
            c.extend(checker.box_contacts(q));
            c
        }
    };
    out.sort_by_key(|c| (c.obstacle, c.part));
    out
}

/// True when `q` keeps each body farther than `need_m` from every workspace obstacle and lies in
/// no joint box (the exact point check; no ε).
pub(crate) fn point_free(checker: &Checker, bodies: Bodies, need_m: f64, q: JointPos) -> bool {
    match bodies {
        Bodies::Links => checker.is_free_exact(q, need_m),
        Bodies::Tip => checker.box_contacts(q).is_empty() && checker.tip_distance(q, need_m + 1.0) > need_m,
    }
}

/// From a stop at `t0` (a configuration within `need + ε`), the first of up to 64 configurations
/// `ε/v` of body travel apart, onwards to `t = 1`, that is within `need` itself (a contact, not
/// only within the tolerance); `t0` when there is none.
pub(crate) fn refine(
    checker: &Checker,
    bodies: Bodies,
    need_m: f64,
    a: JointPos,
    b: JointPos,
    t0: f64,
) -> f64 {
    let v = motion(checker.arm(), checker.reach(), bodies, a, b);
    let speed = v[0].max(v[1]);
    if speed <= 0.0 {
        return t0;
    }
    let dt = EXACT_EPS_M / speed;
    (0..=64)
        .map(|k| (t0 + k as f64 * dt).min(1.0))
        .find(|&t| !point_free(checker, bodies, need_m, interpolate(a, b, t)))
        .unwrap_or(t0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::Obstacles;
    use crate::spec::BodyShape;
    use twolink_kin::Point2;

    /// The world positions of link 2's body points (a dense set over the brick, or over the
    /// capsule's rim) and of the tip at `q`.
    fn body_points(arm: &Arm, shape: BodyShape, q: JointPos) -> (Vec<Point2>, Point2) {
        let b = arm.links()[1].body();
        let pose = arm.link_poses(q).get(1);
        let mut local = Vec::new();
        match shape {
            BodyShape::Brick => {
                for i in 0..=8 {
                    for j in 0..=2 {
                        let x = b.x_min_m + (b.x_max_m - b.x_min_m) * i as f64 / 8.0;
                        let y = b.half_width_m * (j as f64 - 1.0);
                        local.push(Point2::new(x, y));
                    }
                }
            }
            BodyShape::Capsule => {
                for x in [b.x_min_m, b.x_max_m] {
                    for k in 0..64 {
                        let (s, c) = (k as f64 * std::f64::consts::TAU / 64.0).sin_cos();
                        local.push(Point2::new(x + b.half_width_m * c, b.half_width_m * s));
                    }
                }
            }
        }
        (local.into_iter().map(|p| pose * p).collect(), arm.tip(q))
    }

    /// The speed bound of `motion_along` against the body points' speeds by central differences
    /// of the forward kinematics along random segments: never exceeded, reached to within the
    /// sampling (the bound is the exact maximum over the brick's corners or the capsule's rim),
    /// and never above `motion`'s.
    #[test]
    fn motion_along_bounds_and_nearly_reaches_the_body_speeds() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for arm in [Arm::sim(), Arm::lab()] {
            let none = Obstacles::from_specs(&arm, &[], ".".as_ref()).unwrap();
            for shape in [BodyShape::Brick, BodyShape::Capsule] {
                let checker = Checker::with_link_body(&arm, &none, shape);
                for case in 0..60 {
                    let a = JointPos::new(6.0 * rnd() - 3.0, 6.0 * rnd() - 3.0);
                    // long and short segments, and some with q1 or q1 + q2 fixed
                    let scale = if case % 3 == 0 { 0.2 } else { 4.0 };
                    let mut d = JointPos::new(scale * (rnd() - 0.5), scale * (rnd() - 0.5));
                    match case % 10 {
                        1 => d.q1 = 0.0,
                        2 => d.q2 = -d.q1,
                        _ => {}
                    }
                    let b = a + d;
                    let tight = motion_along(&checker, Bodies::Links, a, b);
                    let loose = motion(&arm, checker.reach(), Bodies::Links, a, b);
                    let tip = motion_along(&checker, Bodies::Tip, a, b)[1];
                    assert!(tight[1] <= loose[1] && tight[0] == loose[0]);
                    assert!(tip <= motion(&arm, checker.reach(), Bodies::Tip, a, b)[1]);
                    let (mut fastest, mut fastest_tip) = (0.0f64, 0.0f64);
                    let (n, h) = (400, 1e-6);
                    for i in 0..=n {
                        let t = i as f64 / n as f64;
                        let (p0, t0) = body_points(&arm, shape, interpolate(a, b, t - h));
                        let (p1, t1) = body_points(&arm, shape, interpolate(a, b, t + h));
                        for (x, y) in p0.iter().zip(&p1) {
                            fastest = fastest.max((y - x).norm() / (2.0 * h));
                        }
                        fastest_tip = fastest_tip.max((t1 - t0).norm() / (2.0 * h));
                    }
                    let tol = 1e-6 * loose[1].max(1e-9);
                    assert!(fastest <= tight[1] + tol, "{shape:?} {a} → {b}: {fastest} > {}", tight[1]);
                    assert!(fastest_tip <= tip + tol, "tip {a} → {b}: {fastest_tip} > {tip}");
                    // the maximum is reached (within the sampling of t and of the rim)
                    assert!(
                        fastest >= 0.995 * tight[1] - tol,
                        "{shape:?} {a} → {b}: {fastest} ≪ {}",
                        tight[1]
                    );
                    assert!(fastest_tip >= 0.995 * tip - tol, "tip {a} → {b}: {fastest_tip} ≪ {tip}");
                }
            }
        }
    }
}
