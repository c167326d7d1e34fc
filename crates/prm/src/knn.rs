//! Nearest nodes in joint space: the only module that touches kiddo. Points are stored
//! [`JointMetric::scale`]d, so the k-d tree's Euclidean distance is the metric's.
//!
//! [`Nearest`] answers "the `k` nearest of the points added so far" while points are still being
//! added (the roadmap build connects each new node to its nearest *existing* nodes, as the
//! thesis' `Init` does), with kiddo's mutable tree. kiddo cannot split a full bucket whose points
//! all share the split coordinate (possible here: nodes sit on grid rows, and a C-space that is
//! free in one thin strip puts many on one row); then the index falls back to kiddo's immutable
//! tree, which has no such limit, with recent points in a short pending list searched by brute
//! force and folded into a rebuilt tree when it reaches a quarter of the tree's size. Answers are
//! sorted by (distance, index); the same points in the same order give the same answers.

use std::num::NonZeroUsize;

use kiddo::{ImmutableKdTree, MutableKdTree, SquaredEuclidean};
use twolink_kin::{JointMetric, JointPos};

/// Pending points are folded into the tree once there are this many, or a quarter of the tree.
const MIN_PENDING: usize = 32;

/// A growable nearest-neighbour index over points `0, 1, 2, ...` in insertion order.
pub(crate) struct Nearest {
    metric: JointMetric,
    /// Every point, scaled.
    points: Vec<[f64; 2]>,
    /// The growing tree over every point, until an insertion fails.
    growing: Option<MutableKdTree<f64, 2>>,
    /// The fallback: a tree over `points[..in_tree]`.
    tree: Option<ImmutableKdTree<f64, 2>>,
    in_tree: usize,
}

impl std::fmt::Debug for Nearest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Nearest").field("points", &self.points.len()).field("in_tree", &self.in_tree).finish()
    }
}

impl Clone for Nearest {
    fn clone(&self) -> Self {
        // the tree is rebuilt rather than cloned (kiddo's trees need not be Clone); a clone
        // answers queries like the original but grows through the fallback
        let mut n = Nearest::new(self.metric);
        n.growing = None;
        n.points.clone_from(&self.points);
        n.fold();
        n
    }
}

impl Nearest {
    pub fn new(metric: JointMetric) -> Nearest {
        Nearest {
            metric,
            points: Vec::new(),
            growing: Some(MutableKdTree::default()),
            tree: None,
            in_tree: 0,
        }
    }

    /// An index over `points` (queries only: the immutable tree).
    pub fn from_points(metric: JointMetric, points: &[JointPos]) -> Nearest {
        let mut n = Nearest::new(metric);
        n.growing = None;
        n.points = points.iter().map(|&q| metric.scale(q)).collect();
        n.fold();
        n
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Adds the next point (index `len()`).
    pub fn push(&mut self, q: JointPos) {
        let p = self.metric.scale(q);
        let index = self.points.len() as u32;
        self.points.push(p);
        if let Some(tree) = &mut self.growing {
            if tree.add(&p, index).is_ok() {
                return;
            }
            self.growing = None;
            self.fold();
        }
        if self.points.len() - self.in_tree >= MIN_PENDING.max(self.in_tree / 4) {
            self.fold();
        }
    }

    /// Rebuilds the tree over every point.
    fn fold(&mut self) {
        self.tree = if self.points.is_empty() {
            None
        } else {
            // the tree holds u32 items; MAX_NODES keeps the count far below u32::MAX, and a
            // construction failure falls back to brute force over every point
            ImmutableKdTree::new_from_slice(&self.points).ok()
        };
        self.in_tree = if self.tree.is_some() { self.points.len() } else { 0 };
    }

    /// The indices of the (at most) `k` nearest points to `q` and their distances, nearest
    /// first, ties by index: on a tie at the `k`-th place every point at that distance is
    /// considered, so the answer depends on the points alone, not on the tree's shape (a built
    /// and a loaded roadmap answer alike). `out` is cleared first.
    pub fn nearest(&self, q: JointPos, k: usize, out: &mut Vec<(f64, u32)>) {
        out.clear();
        if k == 0 || self.points.is_empty() {
            return;
        }
        let p = self.metric.scale(q);
        // one more than asked, to see a tie at the boundary
        self.collect(&p, Ask::Nearest(k + 1), out);
        sort(out);
        if out.len() > k && out[k - 1].0 == out[k].0 {
            let r = out[k - 1].0;
            out.clear();
            self.collect(&p, Ask::Within(r), out);
            out.retain(|x| x.0 <= r);
            sort(out);
        }
        out.truncate(k);
        for x in out.iter_mut() {
            x.0 = x.0.sqrt();
        }
    }

    /// Pushes (squared distance, index) of candidates: those the tree gives for `ask`, and
    /// every pending point.
    fn collect(&self, p: &[f64; 2], ask: Ask, out: &mut Vec<(f64, u32)>) {
        macro_rules! ask {
            ($tree:expr, $size:expr) => {
                match ask {
                    Ask::Nearest(n) => {
                        if let Some(n) = NonZeroUsize::new(n.min($size)) {
                            let hits = $tree.query(p).nearest_n::<SquaredEuclidean<f64>>(n).execute();
                            out.extend(hits.iter().map(|h| (h.distance, h.item)));
                        }
                    }
                    Ask::Within(r) => {
                        // kiddo's radius bound is inclusive: every tie at distance r is included
                        let hits = $tree.query(p).within::<SquaredEuclidean<f64>>(r).execute();
                        out.extend(hits.iter().map(|h| (h.distance, h.item)));
                    }
                }
            };
        }
        if let Some(tree) = &self.growing {
            ask!(tree, self.points.len());
            return;
        }
        if let Some(tree) = &self.tree {
            ask!(tree, self.in_tree);
        }
        for (i, s) in self.points.iter().enumerate().skip(self.in_tree) {
            let (d1, d2) = (s[0] - p[0], s[1] - p[1]);
            out.push((d1 * d1 + d2 * d2, i as u32));
        }
    }
}

/// What to ask a tree for.
#[derive(Clone, Copy)]
enum Ask {
    /// The `n` nearest.
    Nearest(usize),
    /// Every point within this squared distance.
    Within(f64),
}

fn sort(out: &mut [(f64, u32)]) {
    out.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force reference over the same points.
    fn brute(points: &[JointPos], m: JointMetric, q: JointPos, k: usize) -> Vec<u32> {
        let mut all: Vec<(f64, u32)> =
            points.iter().enumerate().map(|(i, &p)| (m.distance(p, q), i as u32)).collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        all.into_iter().take(k).map(|x| x.1).collect()
    }

    #[test]
    fn matches_brute_force_while_growing() {
        let m = JointMetric::new([1.0, 0.5]).unwrap();
        let mut s = 7u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 * 60.0).round() * 0.05 // grid points: many ties
        };
        let mut nn = Nearest::new(m);
        let mut pts = Vec::new();
        let mut out = Vec::new();
        for step in 0..600 {
            let q = JointPos::new(rnd(), rnd());
            if step % 3 == 0 {
                for k in [1, 5, 15] {
                    nn.nearest(q, k, &mut out);
                    let want = brute(&pts, m, q, k);
                    let got: Vec<u32> = out.iter().map(|x| x.1).collect();
                    // equal distances may swap members at the k-th place: compare distances
                    let dist =
                        |v: &[u32]| v.iter().map(|&i| m.distance(pts[i as usize], q)).collect::<Vec<_>>();
                    assert_eq!(dist(&got), dist(&want), "step {step} k {k}");
                }
            }
            pts.push(q);
            nn.push(q);
        }
        let c = nn.clone();
        assert_eq!(c.len(), 600);
    }

    /// Points all on one row: the mutable tree cannot split them, the fallback answers.
    #[test]
    fn one_row_of_points_falls_back() {
        let m = JointMetric::default();
        let mut nn = Nearest::new(m);
        let mut out = Vec::new();
        for i in 0..200 {
            let q = JointPos::new(0.5, i as f64 * 0.01);
            nn.nearest(q, 3, &mut out);
            let want: Vec<u32> = (0..i.min(3)).map(|d| (i - 1 - d) as u32).collect();
            assert_eq!(out.iter().map(|x| x.1).collect::<Vec<_>>(), want, "point {i}");
            nn.push(q);
        }
        assert!(nn.growing.is_none(), "the mutable tree took the row: the fallback is untested");
    }
}
