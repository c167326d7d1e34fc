//! Small exact 2-D primitives in our own types: convex polygons (counter-clockwise, with outward
//! edge normals), point–segment and point–polygon distances, and the separating-axis test of two
//! convex polygons. Metres, workspace frame unless said otherwise.

use twolink_kin::{Point2, Vector2};

/// A convex polygon, vertices counter-clockwise, no three consecutive collinear.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Point2>,
    /// Outward unit normal of edge k (from vertex k to vertex k + 1).
    normals: Vec<Vector2>,
}

impl ConvexPolygon {
    /// From counter-clockwise vertices of a strictly convex polygon (checked by the callers).
    pub(crate) fn new_unchecked(vertices: Vec<Point2>) -> Self {
        let n = vertices.len();
        let normals = (0..n)
            .map(|k| {
                let e = vertices[(k + 1) % n] - vertices[k];
                Vector2::new(e.y, -e.x).normalize()
            })
            .collect();
        Self { vertices, normals }
    }

    /// The vertices, counter-clockwise, metres.
    pub fn vertices(&self) -> &[Point2] {
        &self.vertices
    }

    /// The outward unit normal of each edge (edge k runs from vertex k to vertex k + 1).
    pub fn normals(&self) -> &[Vector2] {
        &self.normals
    }

    /// True when `p` is inside or on the boundary.
    pub fn contains(&self, p: Point2) -> bool {
        self.vertices.iter().zip(&self.normals).all(|(v, n)| (p - v).dot(n) <= 0.0)
    }

    /// Distance from `p` to the polygon (0 inside), metres (`point_convex_distance`).
    pub fn distance_to_point(&self, p: Point2) -> f64 {
        point_convex_distance(p, &self.vertices, &self.normals)
    }

    /// Centre and radius of a circle containing the polygon (centroid of the vertices and the
    /// largest vertex distance).
    pub fn bounding_circle(&self) -> (Point2, f64) {
        let n = self.vertices.len() as f64;
        let c = Point2::from(self.vertices.iter().fold(Vector2::zeros(), |a, v| a + v.coords) / n);
        let r = self.vertices.iter().map(|v| (v - c).norm()).fold(0.0, f64::max);
        (c, r)
    }

    /// Signed area (positive: counter-clockwise), m².
    pub fn area(&self) -> f64 {
        signed_area(&self.vertices)
    }
}

/// The signed area of a closed polygon (shoelace), positive when counter-clockwise.
pub(crate) fn signed_area(v: &[Point2]) -> f64 {
    let n = v.len();
    0.5 * (0..n).map(|k| cross(v[k].coords, v[(k + 1) % n].coords)).sum::<f64>()
}

/// The z component of `a × b`.
#[inline]
pub(crate) fn cross(a: Vector2, b: Vector2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Squared distance from `p` to the segment `a`–`b`.
#[inline]
pub(crate) fn segment_distance_sq(p: Point2, a: Point2, b: Point2) -> f64 {
    Segment::new(a, b).distance_sq(p)
}

/// A segment `a`–`b` prepared for the squared distances of many points: [`segment_distance_sq`]
/// with the segment's own terms computed once (the same formula, the same bits).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Segment {
    a: Point2,
    ab: Vector2,
    len_sq: f64,
}

impl Segment {
    #[inline]
    pub(crate) fn new(a: Point2, b: Point2) -> Segment {
        let ab = b - a;
        Segment { a, ab, len_sq: ab.norm_squared() }
    }

    /// The middle point.
    #[inline]
    pub(crate) fn middle(&self) -> Point2 {
        self.a + 0.5 * self.ab
    }

    /// Squared distance from `p`.
    #[inline]
    pub(crate) fn distance_sq(&self, p: Point2) -> f64 {
        let ap = p - self.a;
        let t = if self.len_sq > 0.0 { (ap.dot(&self.ab) / self.len_sq).clamp(0.0, 1.0) } else { 0.0 };
        (ap - self.ab * t).norm_squared()
    }
}

/// Distance from `p` to a closed convex shape, metres: the one point-to-convex distance of the
/// crate. `verts` are counter-clockwise (points, or position vectors from the origin of `p`'s
/// frame), `normals` the outward normals of the edges from vertex k to k + 1. Three or more
/// vertices are a polygon (0 inside or on the boundary), two a segment, one a point; otherwise
/// the smallest distance to an edge.
pub(crate) fn point_convex_distance<V: Copy + Into<Point2>>(
    p: Point2,
    verts: &[V],
    normals: &[Vector2],
) -> f64 {
    let n = verts.len();
    let v = |k: usize| -> Point2 { verts[k].into() };
    if n >= 3 && (0..n).all(|k| (p - v(k)).dot(&normals[k]) <= 0.0) {
        return 0.0;
    }
    if n == 1 {
        return (p - v(0)).norm();
    }
    let edges = if n == 2 { 1 } else { n };
    (0..edges).map(|k| segment_distance_sq(p, v(k), v((k + 1) % n))).fold(f64::INFINITY, f64::min).sqrt()
}

/// True when the closed convex polygons `a` and `b` (counter-clockwise vertex lists) share a
/// point: no edge normal of either separates them.
pub(crate) fn convex_intersect(
    a: &[Point2],
    a_normals: &[Vector2],
    b: &[Point2],
    b_normals: &[Vector2],
) -> bool {
    fn separated(p: &[Point2], normals: &[Vector2], q: &[Point2]) -> bool {
        p.iter().zip(normals).any(|(v, n)| q.iter().all(|w| (w - v).dot(n) > 0.0))
    }
    !(separated(a, a_normals, b) || separated(b, b_normals, a))
}

/// Distance between two closed convex polygons (counter-clockwise vertex lists with their
/// outward edge normals), metres: 0 when they share a point ([`convex_intersect`]), else the
/// smallest distance from a vertex of either to an edge of the other that it sees (where the
/// distance of two disjoint convex polygons is attained).
pub(crate) fn convex_distance(
    a: &[Point2],
    a_normals: &[Vector2],
    b: &[Point2],
    b_normals: &[Vector2],
) -> f64 {
    if convex_intersect(a, a_normals, b, b_normals) {
        return 0.0;
    }
    // only the edges a vertex sees (on or outside the edge's line): the point of a convex
    // polygon nearest to an outside vertex lies on such an edge (were the vertex inside both
    // half-planes at its nearest point, it would be that point)
    fn vertex_edge_sq(p: &[Point2], q: &[Point2], q_normals: &[Vector2]) -> f64 {
        let n = q.len();
        let mut best = f64::INFINITY;
        for v in p {
            for k in 0..n {
                if (v - q[k]).dot(&q_normals[k]) >= 0.0 {
                    best = best.min(segment_distance_sq(*v, q[k], q[(k + 1) % n]));
                }
            }
        }
        best
    }
    vertex_edge_sq(a, b, b_normals).min(vertex_edge_sq(b, a, a_normals)).sqrt()
}

/// The signed distance of two closed convex polygons (as [`convex_distance`]), metres: their
/// distance when they are apart, and minus the penetration depth when they overlap: the least
/// overlap of their projections on the edge normals of either (the separating-axis theorem: the
/// shortest translation that separates two convex polygons is along one of those normals).
pub(crate) fn convex_signed_distance(
    a: &[Point2],
    a_normals: &[Vector2],
    b: &[Point2],
    b_normals: &[Vector2],
) -> f64 {
    if !convex_intersect(a, a_normals, b, b_normals) {
        return convex_distance(a, a_normals, b, b_normals);
    }
    fn least_overlap(p: &[Point2], normals: &[Vector2], q: &[Point2]) -> f64 {
        p.iter()
            .zip(normals)
            .map(|(v, n)| q.iter().map(|w| (v - w).dot(n)).fold(f64::NEG_INFINITY, f64::max))
            .fold(f64::INFINITY, f64::min)
    }
    -least_overlap(a, a_normals, b).min(least_overlap(b, b_normals, a))
}

/// Distance from the segment `p`–`q` (`p ≠ q`) to a closed convex polygon, metres: the segment
/// as a two-vertex polygon with normals `±n` in [`convex_distance`].
pub(crate) fn segment_convex_distance(p: Point2, q: Point2, b: &[Point2], b_normals: &[Vector2]) -> f64 {
    let d = q - p;
    let n = Vector2::new(d.y, -d.x) / d.norm();
    convex_distance(&[p, q], &[n, -n], b, b_normals)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_square() -> ConvexPolygon {
        ConvexPolygon::new_unchecked(vec![
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
        ])
    }

    #[test]
    fn square_distances_and_area() {
        let s = unit_square();
        assert_eq!(s.area(), 1.0);
        assert_eq!(s.distance_to_point(Point2::new(0.5, 0.5)), 0.0);
        assert!((s.distance_to_point(Point2::new(2.0, 0.5)) - 1.0).abs() < 1e-15);
        assert!((s.distance_to_point(Point2::new(4.0, 5.0)) - 5.0).abs() < 1e-15);
        assert_eq!(s.normals()[0], Vector2::new(0.0, -1.0));
    }

    #[test]
    fn sat_touching_counts_and_gap_does_not() {
        let s = unit_square();
        let shifted = |dx: f64| {
            ConvexPolygon::new_unchecked(s.vertices().iter().map(|v| v + Vector2::new(dx, 0.5)).collect())
        };
        for (dx, expect) in [(0.5, true), (1.0, true), (1.000001, false)] {
            let t = shifted(dx);
            assert_eq!(
                convex_intersect(s.vertices(), s.normals(), t.vertices(), t.normals()),
                expect,
                "dx {dx}"
            );
        }
    }
}
