//! Nearest nodes in joint space: the only module that touches kiddo. Points are stored
//! [`JointMetric::scale`]d, so the k-d tree's Euclidean distance is the metric's.
//!
//! [`Nearest`] answers "the `k` nearest of the points added so far" while points are still being
//! added (the roadmap build connects each new node to its nearest *existing* nodes, as the
//! thesis' `Init` does). kiddo's immutable tree is the fastest to query but cannot grow, so
//! points go to a short pending list that is searched by brute force and folded into a rebuilt
//! tree whenever it reaches a quarter of the tree's size (amortised O(log n) per point). A
//! query merges both and sorts by (distance, index): the answer is the same whatever the tree's
//! shape, hence deterministic.

use std::num::NonZeroUsize;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use twolink_kin::{JointMetric, JointPos};

/// Pending points are folded into the tree once there are this many, or a quarter of the tree.
const MIN_PENDING: usize = 32;

/// A growable nearest-neighbour index over points `0, 1, 2, ...` in insertion order.
pub(crate) struct Nearest {
    metric: JointMetric,
    /// Every point, scaled.
    points: Vec<[f64; 2]>,
    /// The tree over `points[..in_tree]`.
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
        // the tree is rebuilt rather than cloned: cheap, and kiddo's tree need not be Clone
        let mut n = Nearest::new(self.metric);
        n.points.clone_from(&self.points);
        n.fold();
        n
    }
}

impl Nearest {
    pub fn new(metric: JointMetric) -> Nearest {
        Nearest { metric, points: Vec::new(), tree: None, in_tree: 0 }
    }

    /// An index over `points`, all in the tree.
    pub fn from_points(metric: JointMetric, points: &[JointPos]) -> Nearest {
        let mut n = Nearest::new(metric);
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
        self.points.push(self.metric.scale(q));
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
    /// first, ties by index. `out` is cleared first.
    pub fn nearest(&self, q: JointPos, k: usize, out: &mut Vec<(f64, u32)>) {
        out.clear();
        if k == 0 || self.points.is_empty() {
            return;
        }
        let p = self.metric.scale(q);
        if let (Some(tree), Some(kk)) = (&self.tree, NonZeroUsize::new(k.min(self.in_tree))) {
            let hits = tree.query(&p).nearest_n::<SquaredEuclidean<f64>>(kk).execute();
            out.extend(hits.iter().map(|h| (h.distance, h.item)));
        }
        for (i, s) in self.points.iter().enumerate().skip(self.in_tree) {
            let (d1, d2) = (s[0] - p[0], s[1] - p[1]);
            out.push((d1 * d1 + d2 * d2, i as u32));
        }
        out.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        out.truncate(k);
        for x in out.iter_mut() {
            x.0 = x.0.sqrt();
        }
    }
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
}
