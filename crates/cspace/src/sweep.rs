//! The exact angular sweep behind the fast builders: for a link body rotating about a fixed pivot
//! (the base for link 1, the elbow for link 2), the closed set of link angles θ at which the
//! body comes within a margin `m` of an obstacle, as arcs of the circle of directions.
//!
//! Everything reduces to one primitive, [`orbit_arcs`]: a point orbiting the origin at radius `d`
//! against a convex polygon grown by `ρ` (`P ⊕ disk(ρ)`, boundary = offset edges + vertex arcs).
//! Its crossings with that boundary are solved in closed form (a quadratic per edge, a
//! circle–circle intersection per vertex arc), and the pieces between crossings are classified
//! by one exact point test each.
//!
//! - Disk obstacle (centre `c`, radius `r`): the body meets the grown disk iff `c`, seen in the
//!   link frame, is within `r + m` of the body rectangle. `c` orbits the pivot, so this is one
//!   `orbit_arcs` call against the body grown by `r + m`.
//! - Convex polygon `P`: `dist(B(θ), P) ≤ m`. For disjoint convex polygons the distance is
//!   attained at a vertex of one of them, so the set is the union `U` of "vertex `p` of `P` within
//!   `m` of `B`" (one orbit per vertex of `P` against `B ⊕ m`) and "vertex `v` of `B` within `m` of
//!   `P`" (one orbit per vertex of `B` against `P ⊕ m`), plus the θ where the polygons overlap
//!   with no vertex near the other (a link crossing a thin wall). The boundary of the set lies
//!   among the ends of `U`'s arcs, so each gap of `U` is either wholly in or wholly out: one
//!   separating-axis test at its middle decides.

use std::f64::consts::{PI, TAU};

use twolink_kin::{LinkBody, Point2, Vector2};

use crate::geom::{ConvexPolygon, convex_intersect, point_convex_distance};
use crate::spec::BodyShape;

/// A closed arc of directions `[start, end]`, radians, `end − start ∈ [0, 2π]`.
pub(crate) type Arc = (f64, f64);

/// A collision body in its link frame (origin at the joint axis, X along the link): a convex
/// core (polygon, segment or point) grown by `radius`.
#[derive(Clone, Debug)]
pub(crate) struct Body {
    /// Counter-clockwise vertices of the core: 4 for a link brick, 2 for a capsule's segment, 1
    /// for the tip point.
    pub verts: Vec<Vector2>,
    /// Outward edge normals of the core (both sides for a segment, none for a point).
    pub normals: Vec<Vector2>,
    /// Largest distance of a core point from the joint axis.
    pub reach: f64,
    /// How much the core is grown (a capsule's half width; 0 otherwise).
    pub radius: f64,
}

impl Body {
    /// The body of a link in the given shape.
    pub fn link(b: LinkBody, shape: BodyShape) -> Body {
        match shape {
            BodyShape::Brick => {
                let verts: Vec<Vector2> = b.corners().iter().map(|&[x, y]| Vector2::new(x, y)).collect();
                let normals = vec![
                    Vector2::new(0.0, -1.0),
                    Vector2::new(1.0, 0.0),
                    Vector2::new(0.0, 1.0),
                    Vector2::new(-1.0, 0.0),
                ];
                Body { verts, normals, reach: b.reach_m(), radius: 0.0 }
            }
            BodyShape::Capsule => Body {
                verts: vec![Vector2::new(b.x_min_m, 0.0), Vector2::new(b.x_max_m, 0.0)],
                normals: vec![Vector2::new(0.0, -1.0), Vector2::new(0.0, 1.0)],
                reach: b.x_min_m.abs().max(b.x_max_m.abs()),
                radius: b.half_width_m,
            },
        }
    }

    /// A single point on the link's X axis (the tip).
    pub fn point(x: f64) -> Body {
        Body { verts: vec![Vector2::new(x, 0.0)], normals: Vec::new(), reach: x.abs(), radius: 0.0 }
    }

    /// The farthest any body point gets from the joint axis.
    pub fn extent(&self) -> f64 {
        self.reach + self.radius
    }
}

/// A workspace obstacle piece with what the sweep needs precomputed.
#[derive(Clone, Debug)]
pub(crate) enum Piece {
    /// A disk.
    Disk { c: Point2, r: f64 },
    /// A convex polygon and its bounding circle.
    Convex { verts: Vec<Point2>, normals: Vec<Vector2>, bc: Point2, br: f64 },
}

impl Piece {
    pub fn convex(p: &ConvexPolygon) -> Piece {
        let (bc, br) = p.bounding_circle();
        Piece::Convex { verts: p.vertices().to_vec(), normals: p.normals().to_vec(), bc, br }
    }

    /// A circle containing the piece.
    pub fn bounds(&self) -> (Point2, f64) {
        match self {
            Piece::Disk { c, r } => (*c, *r),
            Piece::Convex { bc, br, .. } => (*bc, *br),
        }
    }
}

/// Scratch buffers, reused across calls so the hot loop does not allocate.
#[derive(Debug, Default)]
pub(crate) struct Sweeper {
    crossings: Vec<f64>,
    rel: Vec<Vector2>,
    union: Vec<Arc>,
    world: Vec<Point2>,
    world_normals: Vec<Vector2>,
}

impl Sweeper {
    /// Appends to `out` closed arcs of θ covering exactly the angles at which `body`, rotated by
    /// θ about `pivot`, is within `m` of `piece` (touching included).
    pub fn arcs(&mut self, pivot: Point2, body: &Body, piece: &Piece, m: f64, out: &mut Vec<Arc>) {
        // the body's growth is margin for its core
        let m = m + body.radius;
        let (bc, br) = piece.bounds();
        if (bc - pivot).norm() - br > body.reach + m {
            return;
        }
        match piece {
            Piece::Disk { c, r } => {
                let rel = c - pivot;
                let start = out.len();
                orbit_arcs(rel.norm(), &body.verts, &body.normals, r + m, &mut self.crossings, out);
                flip_from(out, start, rel.y.atan2(rel.x));
            }
            Piece::Convex { verts, normals, .. } => self.convex_arcs(pivot, body, verts, normals, m, out),
        }
    }

    fn convex_arcs(
        &mut self,
        pivot: Point2,
        body: &Body,
        verts: &[Point2],
        normals: &[Vector2],
        m: f64,
        out: &mut Vec<Arc>,
    ) {
        let mut union = std::mem::take(&mut self.union);
        union.clear();
        self.rel.clear();
        self.rel.extend(verts.iter().map(|p| p - pivot));
        // (a) vertices of P against the body grown by m (in the link frame P's vertices orbit)
        let mut d_max: f64 = 0.0;
        for k in 0..self.rel.len() {
            let rel = self.rel[k];
            let d = rel.norm();
            d_max = d_max.max(d);
            if d > body.reach + m {
                continue;
            }
            let start = union.len();
            orbit_arcs(d, &body.verts, &body.normals, m, &mut self.crossings, &mut union);
            flip_from(&mut union, start, rel.y.atan2(rel.x));
        }
        // (b) vertices of the body against P grown by m (in the world the body's vertices orbit)
        let d_min = point_convex_distance(Point2::origin(), &self.rel, normals);
        for v in &body.verts {
            let dv = v.norm();
            if dv + m < d_min || dv > d_max + m {
                continue;
            }
            let start = union.len();
            orbit_arcs(dv, &self.rel, normals, m, &mut self.crossings, &mut union);
            let beta = v.y.atan2(v.x);
            for a in &mut union[start..] {
                *a = (a.0 - beta, a.1 - beta);
            }
        }
        merge_arcs(&mut union);
        out.extend_from_slice(&union);
        // (c) gaps of U: overlapping with no vertex near the other shape (a point cannot)
        if body.verts.len() >= 2 {
            let n = union.len();
            let gaps: Vec<Arc> = if n == 0 {
                vec![(-PI, PI)]
            } else if union[n - 1].1 - union[0].0 >= TAU {
                Vec::new()
            } else {
                (0..n)
                    .map(|k| {
                        if k + 1 < n { (union[k].1, union[k + 1].0) } else { (union[k].1, union[0].0 + TAU) }
                    })
                    .collect()
            };
            for (s, e) in gaps {
                if e <= s {
                    continue;
                }
                let mid = 0.5 * (s + e);
                if self.body_meets(pivot, body, mid, verts, normals) {
                    out.push((s, e));
                }
            }
        }
        self.union = union;
    }

    /// Separating-axis test of the body at angle θ against a convex polygon.
    fn body_meets(
        &mut self,
        pivot: Point2,
        body: &Body,
        theta: f64,
        verts: &[Point2],
        normals: &[Vector2],
    ) -> bool {
        let (s, c) = theta.sin_cos();
        let rot = |v: &Vector2| Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y);
        self.world.clear();
        self.world.extend(body.verts.iter().map(|v| pivot + rot(v)));
        self.world_normals.clear();
        self.world_normals.extend(body.normals.iter().map(rot));
        convex_intersect(&self.world, &self.world_normals, verts, normals)
    }
}

/// Replaces arcs `out[start..]` of φ by arcs of θ = α − φ.
fn flip_from(out: &mut [Arc], start: usize, alpha: f64) {
    for a in &mut out[start..] {
        *a = (alpha - a.1, alpha - a.0);
    }
}

/// Appends the closed arcs of φ at which the point `d·(cos φ, sin φ)` lies within `rho` of the
/// convex shape `verts` (counter-clockwise; 1 vertex = a point, 2 = a segment, ≥ 3 = a polygon
/// with outward normals `normals`). Arcs start in [−π, π).
pub(crate) fn orbit_arcs(
    d: f64,
    verts: &[Vector2],
    normals: &[Vector2],
    rho: f64,
    xs: &mut Vec<f64>,
    out: &mut Vec<Arc>,
) {
    let n = verts.len();
    if n < 3 && rho <= 0.0 {
        return; // a point or a segment without thickness meets an orbit in measure zero
    }
    xs.clear();
    let d2 = d * d;
    let push_point = |p: Vector2, xs: &mut Vec<f64>| xs.push(p.y.atan2(p.x));
    // offset edges
    if n >= 2 {
        for k in 0..n {
            let nk = if n >= 3 { normals[k] } else { edge_normal(verts[k], verts[(k + 1) % n]) };
            let a = verts[k] + nk * rho;
            let b = verts[(k + 1) % n] + nk * rho;
            let e = b - a;
            let qa = e.dot(&e);
            if qa == 0.0 {
                continue;
            }
            let qb = 2.0 * a.dot(&e);
            let qc = a.dot(&a) - d2;
            let disc = qb * qb - 4.0 * qa * qc;
            if disc < 0.0 {
                continue;
            }
            let sq = disc.sqrt();
            for t in [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)] {
                if (0.0..=1.0).contains(&t) {
                    push_point(a + e * t, xs);
                }
            }
        }
    }
    // vertex arcs
    if rho > 0.0 {
        for k in 0..n {
            let v = verts[k];
            let dv = v.norm();
            if dv == 0.0 || dv > d + rho || dv < (d - rho).abs() {
                continue;
            }
            let along = (d2 - rho * rho + dv * dv) / (2.0 * dv);
            let h = (d2 - along * along).max(0.0).sqrt();
            let u = v / dv;
            let perp = Vector2::new(-u.y, u.x);
            for p in [u * along + perp * h, u * along - perp * h] {
                let w = p - v;
                // the arc at vertex k: the points whose nearest feature is the vertex, i.e. in
                // front of neither adjacent edge (`w·(v − prev) ≥ 0` and `w·(v − next) ≥ 0`);
                // a loose tolerance only adds harmless extra crossings
                let tol = -1e-9 * rho * dv.max(1.0);
                let in_cone = n == 1
                    || (w.dot(&(v - verts[(k + n - 1) % n])) >= tol
                        && w.dot(&(v - verts[(k + 1) % n])) >= tol);
                if in_cone {
                    push_point(p, xs);
                }
            }
        }
    }
    let inside = |phi: f64| {
        let (s, c) = phi.sin_cos();
        point_convex_distance(Point2::new(d * c, d * s), verts, normals) <= rho
    };
    if xs.is_empty() {
        if inside(0.0) {
            out.push((-PI, PI));
        }
        return;
    }
    xs.sort_unstable_by(f64::total_cmp);
    let m = xs.len();
    for k in 0..m {
        let s = xs[k];
        let e = if k + 1 < m { xs[k + 1] } else { xs[0] + TAU };
        if inside(0.5 * (s + e)) {
            out.push((s, e));
        }
    }
}

fn edge_normal(a: Vector2, b: Vector2) -> Vector2 {
    let e = b - a;
    Vector2::new(e.y, -e.x) / e.norm()
}

/// Normalises arcs to start in [−π, π), sorts and merges them (touching arcs merge), so that the
/// result is disjoint and increasing; the last may end beyond π, and a full circle is one arc
/// of length ≥ 2π.
pub(crate) fn merge_arcs(arcs: &mut Vec<Arc>) {
    if arcs.is_empty() {
        return;
    }
    for a in arcs.iter_mut() {
        let len = a.1 - a.0;
        let s = a.0 - TAU * ((a.0 + PI) / TAU).floor();
        *a = (s, s + len);
    }
    arcs.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut w = 0;
    for k in 1..arcs.len() {
        if arcs[k].0 <= arcs[w].1 {
            arcs[w].1 = arcs[w].1.max(arcs[k].1);
        } else {
            w += 1;
            arcs[w] = arcs[k];
        }
    }
    arcs.truncate(w + 1);
    // wrap-around: the last arc may run past the start of the first ones
    while arcs.len() > 1 {
        let last = arcs.len() - 1;
        if arcs[last].1 >= arcs[0].0 + TAU {
            let first = arcs.remove(0);
            let last = arcs.len() - 1;
            arcs[last].1 = arcs[last].1.max(first.1 + TAU);
        } else {
            break;
        }
    }
    if let Some(a) = arcs.last_mut()
        && a.1 - a.0 >= TAU
    {
        *a = (-PI, PI);
        let full = *a;
        arcs.clear();
        arcs.push(full);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::cross;

    fn left(a: Vector2, b: Vector2, c: Vector2) -> bool {
        cross(b - a, c - b) > 0.0
    }

    fn in_arcs(arcs: &[Arc], phi: f64) -> bool {
        arcs.iter().any(|&(s, e)| {
            let k = ((phi - s) / TAU).floor();
            let p = phi - k * TAU; // p in [s, s + 2π)
            p <= e + 1e-12
        })
    }

    fn square() -> (Vec<Vector2>, Vec<Vector2>) {
        let v = vec![
            Vector2::new(0.2, -0.1),
            Vector2::new(0.6, -0.1),
            Vector2::new(0.6, 0.1),
            Vector2::new(0.2, 0.1),
        ];
        assert!(left(v[0], v[1], v[2]));
        let n = vec![
            Vector2::new(0.0, -1.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(0.0, 1.0),
            Vector2::new(-1.0, 0.0),
        ];
        (v, n)
    }

    fn sharp_triangle() -> (Vec<Vector2>, Vec<Vector2>) {
        let v = vec![Vector2::new(-0.3, 0.2), Vector2::new(0.4, 0.25), Vector2::new(-0.25, 0.3)];
        assert!(left(v[0], v[1], v[2]));
        let n = (0..3).map(|k| edge_normal(v[k], v[(k + 1) % 3])).collect();
        (v, n)
    }

    #[test]
    fn orbit_arcs_match_dense_point_tests() {
        for (v, n) in [square(), sharp_triangle()] {
            check_orbits(&v, &n);
        }
    }

    fn check_orbits(v: &[Vector2], n: &[Vector2]) {
        let mut xs = Vec::new();
        for &d in &[0.05, 0.2, 0.25, 0.45, 0.6, 0.62, 0.65, 0.7] {
            for &rho in &[0.0, 0.03, 0.1] {
                let mut arcs = Vec::new();
                orbit_arcs(d, v, n, rho, &mut xs, &mut arcs);
                for k in 0..3600 {
                    let phi = -PI + (k as f64 + 0.37) * TAU / 3600.0;
                    let p = Vector2::new(d * phi.cos(), d * phi.sin());
                    let truth = point_convex_distance(Point2::from(p), v, n) <= rho;
                    assert_eq!(in_arcs(&arcs, phi), truth, "d {d} rho {rho} phi {phi}");
                }
            }
        }
    }

    #[test]
    fn merge_handles_wrap_and_full_circle() {
        let mut a = vec![(3.0, 3.5), (-3.0, -2.0), (1.0, 1.5), (1.4, 2.0)];
        merge_arcs(&mut a);
        // 3.0..3.5 ends past π (3.5 − 2π = −2.78), so it swallows −3.0..−2.0
        assert_eq!(a.len(), 2);
        assert_eq!(a[0], (1.0, 2.0));
        assert!((a[1].0 - 3.0).abs() < 1e-15 && (a[1].1 - (-2.0 + TAU)).abs() < 1e-12);
        let mut f = vec![(0.0, 4.0), (3.9, 6.5)];
        merge_arcs(&mut f);
        assert_eq!(f, vec![(-PI, PI)]);
    }
}
