//! Simple polygons: validation (finite, at least three distinct vertices, non-zero area, no
//! self-intersection), orientation, and the exact decomposition of a concave polygon into convex
//! pieces: ear-clipping triangulation, then Hertel–Mehlhorn merging of triangles across
//! diagonals while the union stays convex. The pieces cover exactly the polygon.

use twolink_kin::Point2;

use crate::error::{ObstacleRef, Result};
use crate::geom::{ConvexPolygon, cross, signed_area};

/// Relative tolerance for "these three points are collinear": `|cross| ≤ EPS·|a|·|b|`.
const COLLINEAR_EPS: f64 = 1e-12;

/// A validated simple polygon: its counter-clockwise outline and its convex pieces.
#[derive(Clone, Debug)]
pub(crate) struct SimplePolygon {
    pub outline: Vec<Point2>,
    pub pieces: Vec<ConvexPolygon>,
}

/// Validates `vertices` (field `vertices_m`) and decomposes the polygon into convex pieces.
pub(crate) fn simple_polygon(who: &ObstacleRef, vertices: &[[f64; 2]]) -> Result<SimplePolygon> {
    for (i, v) in vertices.iter().enumerate() {
        for (c, &x) in v.iter().enumerate() {
            who.finite(format!("vertices_m[{i}][{c}]"), x)?;
        }
    }
    let mut pts: Vec<Point2> = vertices.iter().map(|v| Point2::new(v[0], v[1])).collect();
    if pts.len() >= 2 && pts.first() == pts.last() {
        pts.pop(); // a closing vertex repeating the first is accepted
    }
    if pts.len() < 3 {
        return Err(who.bad_field("vertices_m", format!("needs at least 3 vertices, got {}", pts.len())));
    }
    for i in 0..pts.len() {
        let j = (i + 1) % pts.len();
        if pts[i] == pts[j] {
            return Err(who.bad_field(format!("vertices_m[{j}]"), format!("repeats vertices_m[{i}]")));
        }
    }
    // Simple: no two non-adjacent edges share a point (checked on the input edges, so the error
    // can name them).
    let n = pts.len();
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            if segments_touch(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]) {
                return Err(who.bad_field(
                    "vertices_m",
                    format!(
                        "is not a simple polygon: edge {i} (vertices_m[{i}]–vertices_m[{}]) meets edge {j} \
                         (vertices_m[{j}]–vertices_m[{}])",
                        (i + 1) % n,
                        (j + 1) % n
                    ),
                ));
            }
        }
    }
    // Drop vertices where the outline goes straight on; a vertex where it turns back is a spike.
    let mut kept: Vec<(usize, Point2)> = pts.iter().copied().enumerate().collect();
    loop {
        let n = kept.len();
        if n < 3 {
            break;
        }
        let mut removed = false;
        for k in 0..n {
            let (a, (i, b), c) = (kept[(k + n - 1) % n].1, kept[k], kept[(k + 1) % n].1);
            let (u, w) = (b - a, c - b);
            if cross(u, w).abs() <= COLLINEAR_EPS * u.norm() * w.norm() {
                if u.dot(&w) < 0.0 {
                    return Err(who.bad_field(
                        format!("vertices_m[{i}]"),
                        "makes a zero-width spike (the outline turns straight back): the polygon is degenerate",
                    ));
                }
                kept.remove(k);
                removed = true;
                break;
            }
        }
        if !removed {
            break;
        }
    }
    let mut outline: Vec<Point2> = kept.iter().map(|&(_, p)| p).collect();
    let area = if outline.len() >= 3 { signed_area(&outline) } else { 0.0 };
    let scale = outline.iter().map(|p| p.coords.norm()).fold(0.0, f64::max).max(1e-300);
    if outline.len() < 3 || area.abs() <= 1e-12 * scale * scale {
        return Err(who.bad_field("vertices_m", "is degenerate: the vertices are collinear (zero area)"));
    }
    if area < 0.0 {
        outline.reverse();
    }
    let pieces = convex_pieces(&outline);
    Ok(SimplePolygon { outline, pieces })
}

/// True when the closed segments `a`–`b` and `c`–`d` share a point.
fn segments_touch(a: Point2, b: Point2, c: Point2, d: Point2) -> bool {
    let orient = |p: Point2, q: Point2, r: Point2| {
        let v = cross(q - p, r - p);
        let tol = COLLINEAR_EPS * (q - p).norm() * (r - p).norm();
        if v > tol {
            1
        } else if v < -tol {
            -1
        } else {
            0
        }
    };
    let on = |p: Point2, q: Point2, r: Point2| {
        // r collinear with p–q: is it within the segment's box?
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    if o1 != o2 && o3 != o4 && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0 {
        return true;
    }
    (o1 == 0 && on(a, b, c))
        || (o2 == 0 && on(a, b, d))
        || (o3 == 0 && on(c, d, a))
        || (o4 == 0 && on(c, d, b))
}

/// Convex pieces of a simple counter-clockwise polygon without collinear vertices.
fn convex_pieces(outline: &[Point2]) -> Vec<ConvexPolygon> {
    if is_convex(outline, &(0..outline.len()).collect::<Vec<_>>()) {
        return vec![ConvexPolygon::new_unchecked(outline.to_vec())];
    }
    let mut pieces: Vec<Vec<usize>> = ear_clip(outline);
    // Hertel–Mehlhorn: merge two pieces across a shared diagonal while the union stays convex.
    'merge: loop {
        for a in 0..pieces.len() {
            for b in a + 1..pieces.len() {
                if let Some(m) = merge_across_diagonal(&pieces[a], &pieces[b])
                    && is_convex(outline, &m)
                {
                    pieces[a] = m;
                    pieces.swap_remove(b);
                    continue 'merge;
                }
            }
        }
        break;
    }
    pieces
        .into_iter()
        .map(|idx| ConvexPolygon::new_unchecked(idx.iter().map(|&i| outline[i]).collect()))
        .collect()
}

/// True when the cycle `idx` of `pts` turns left (strictly) at every vertex.
fn is_convex(pts: &[Point2], idx: &[usize]) -> bool {
    let n = idx.len();
    (0..n).all(|k| {
        let (a, b, c) = (pts[idx[(k + n - 1) % n]], pts[idx[k]], pts[idx[(k + 1) % n]]);
        let (u, w) = (b - a, c - b);
        cross(u, w) > COLLINEAR_EPS * u.norm() * w.norm()
    })
}

/// Triangulates a simple counter-clockwise polygon by ear clipping; triangles as index triples.
fn ear_clip(pts: &[Point2]) -> Vec<Vec<usize>> {
    let mut ring: Vec<usize> = (0..pts.len()).collect();
    let mut tris = Vec::with_capacity(pts.len().saturating_sub(2));
    while ring.len() > 3 {
        let n = ring.len();
        let ear = (0..n).find(|&k| {
            let (ia, ib, ic) = (ring[(k + n - 1) % n], ring[k], ring[(k + 1) % n]);
            let (a, b, c) = (pts[ia], pts[ib], pts[ic]);
            if cross(b - a, c - b) <= COLLINEAR_EPS * (b - a).norm() * (c - b).norm() {
                return false; // reflex or flat
            }
            // no other ring vertex inside or on the triangle
            ring.iter().all(|&j| {
                j == ia || j == ib || j == ic || {
                    let p = pts[j];
                    !(cross(b - a, p - a) >= 0.0 && cross(c - b, p - b) >= 0.0 && cross(a - c, p - c) >= 0.0)
                }
            })
        });
        // A simple polygon always has an ear (two-ears theorem); if rounding hides it, clip the
        // most convex vertex so the loop ends.
        let k = ear.unwrap_or_else(|| {
            (0..n)
                .max_by(|&x, &y| {
                    let turn = |k: usize| {
                        let (a, b, c) = (pts[ring[(k + n - 1) % n]], pts[ring[k]], pts[ring[(k + 1) % n]]);
                        cross(b - a, c - b)
                    };
                    turn(x).total_cmp(&turn(y))
                })
                .unwrap_or(0)
        });
        tris.push(vec![ring[(k + n - 1) % n], ring[k], ring[(k + 1) % n]]);
        ring.remove(k);
    }
    tris.push(ring);
    tris
}

/// If pieces `a` and `b` (counter-clockwise index cycles) share an edge, their union as one cycle.
fn merge_across_diagonal(a: &[usize], b: &[usize]) -> Option<Vec<usize>> {
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        let (u, v) = (a[i], a[(i + 1) % na]);
        // in b the shared edge runs the other way: v → u
        if let Some(j) = (0..nb).find(|&j| b[j] == v && b[(j + 1) % nb] == u) {
            let mut m = Vec::with_capacity(na + nb - 2);
            // a from v around to u, then b from u (exclusive) around to v (exclusive)
            for k in 0..na {
                m.push(a[(i + 1 + k) % na]);
            }
            for k in 1..nb - 1 {
                m.push(b[(j + 1 + k) % nb]);
            }
            return Some(m);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn who() -> ObstacleRef {
        ObstacleRef { index: 0, kind: "polygon", name: None }
    }

    fn area_of_pieces(p: &SimplePolygon) -> f64 {
        p.pieces.iter().map(|c| c.area()).sum()
    }

    #[test]
    fn concave_l_shape_is_covered_exactly_by_convex_pieces() {
        let l = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
        let p = simple_polygon(&who(), &l).unwrap();
        assert!((area_of_pieces(&p) - 3.0).abs() < 1e-12);
        assert_eq!(p.pieces.len(), 2, "an L needs exactly two convex pieces");
        for piece in &p.pieces {
            assert!(piece.area() > 0.0);
        }
        // the reflex corner's outside is not covered
        assert!(p.pieces.iter().all(|c| !c.contains(Point2::new(1.5, 1.5))));
        assert!(p.pieces.iter().any(|c| c.contains(Point2::new(0.5, 1.5))));
    }

    #[test]
    fn clockwise_input_is_reversed_and_closing_vertex_dropped() {
        let cw = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
        let p = simple_polygon(&who(), &cw).unwrap();
        assert_eq!(p.outline.len(), 4);
        assert!(signed_area(&p.outline) > 0.0);
        assert_eq!(p.pieces.len(), 1);
    }

    #[test]
    fn comb_has_area_preserved() {
        // a comb with 5 teeth
        let mut v = vec![[0.0, 0.0], [10.0, 0.0]];
        for t in (0..5).rev() {
            let x = 2.0 * t as f64;
            v.extend([[x + 2.0, 3.0], [x + 1.0, 3.0], [x + 1.0, 1.0], [x + 0.5, 1.0]]);
        }
        v.pop();
        let p = simple_polygon(&who(), &v).unwrap();
        assert!((area_of_pieces(&p) - signed_area(&p.outline)).abs() < 1e-9);
    }

    #[test]
    fn bad_polygons_are_named() {
        let err = |v: &[[f64; 2]]| simple_polygon(&who(), v).unwrap_err().to_string();
        assert!(err(&[[0.0, 0.0], [1.0, 0.0]]).contains("at least 3 vertices"));
        assert!(err(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).contains("degenerate"));
        assert!(err(&[[0.0, 0.0], [1.0, f64::NAN], [2.0, 0.0]]).contains("vertices_m[1][1] = NaN"));
        assert!(err(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]).contains("not a simple polygon"));
        assert!(
            err(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
                .contains("vertices_m[2] repeats vertices_m[1]")
        );
        let spike = err(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(spike.contains("not a simple polygon") || spike.contains("spike"), "{spike}");
    }
}
