//! The grid planner's last stage on a certified grid, where neither the certified grid nor the
//! band of cell centres has a path: the blocked cells resolved into squares
//! ([`CSpace::band_resolver`], `cspace/src/band.rs`).
//!
//! **The proof first.** When the cells that are free or not excluded (some configuration may
//! keep the band's clearance) do not join the 5 × 5 cells around the start to those around the
//! goal by faces, no path keeps that clearance beyond the 3 × 3 cells around its ends: its first
//! cell beyond them lies in the start's block, and every cell it crosses until the goal's block
//! keeps the clearance somewhere, so is not excluded. That answer is proven. The components of
//! those cells are labelled once per C-space ([`BandResolver::kept_component`]), a component at
//! a time as queries reach it, so a later query answers from the labels.
//!
//! **Else a search.** A weighted A* over the free cells (moves between them as in `grid.rs`) and
//! the free squares of the blocked cells, resolved as the search reaches them, at most
//! [`MAX_RESOLVED_CELLS`] cells and [`MAX_EXPANSIONS`] nodes. Two squares that share a face are
//! joined by the segment between their centres, and by a diagonal when the two squares beside
//! it are free too; a square and a free cell across a face through the foot of the square's
//! centre on that face. Every such move lies in free closed squares or cells, so it is
//! collision-free everywhere (the path still passes the exact check on the way out). Start and
//! goal join the free cells around them as in `grid.rs`, and the free squares of the nearest ring
//! of squares (up to one cell wide) that has any they see along an exactly free segment. Costs
//! are the grid planner's (the metric or tip length); the heuristic is twice the straight
//! distance to the goal, so the search reaches a passage with fewer expansions, and the path is
//! not the optimum of this graph (shortcutting follows). When it finds none, a passage narrower
//! than a cell is not ruled out, and the answer says so.

use std::collections::BinaryHeap;

use rustc_hash::{FxHashMap, FxHashSet};

use twolink_cspace::{BandResolver, CSpace};
use twolink_kin::JointPos;

use crate::grid::{Open, attach, free_move};
use crate::nopath::BandAnswer;
use crate::path::segment_ok;
use crate::roadmap::usable_cells;

/// A node of the search: a free cell `(i, j)` at its point, or a free square at fine
/// coordinates `(I, J)` at its centre.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum FineNode {
    Cell(u32, u32),
    Square(u32, u32),
}

/// The search's maps are keyed by nodes (SipHash, the default, cost more than the rest of an
/// expansion); Fx is deterministic.
type NodeMap<V> = FxHashMap<FineNode, V>;

/// The goal's virtual node.
const GOAL: FineNode = FineNode::Cell(u32::MAX, u32::MAX);

/// The most blocked cells one search resolves into squares before it gives up.
pub(crate) const MAX_RESOLVED_CELLS: usize = 128;

/// The most nodes one search expands before it gives up.
pub(crate) const MAX_EXPANSIONS: usize = 10_000;

/// The weight of the heuristic: the search dives towards the goal (the path is shortcut after).
const HEURISTIC_WEIGHT: f64 = 2.0;

/// A node's configuration.
fn point(cspace: &CSpace, band: &BandResolver, n: FineNode) -> JointPos {
    match n {
        FineNode::Cell(i, j) => cspace.point(i as usize, j as usize),
        FineNode::Square(fi, fj) => band.square_center(fi as usize, fj as usize),
    }
}

/// The nodes `q` joins: the free cells of [`attach`], and the free squares of the nearest ring
/// (up to `k` squares out) with any it sees along a free segment; each with its point.
fn ends(cspace: &CSpace, band: &mut BandResolver, q: JointPos) -> Vec<FineNode> {
    let mut out: Vec<FineNode> = attach(cspace, q, &[], false, &|_, _| 0.0)
        .into_iter()
        .map(|(c, _)| {
            let n2 = cspace.shape()[1];
            FineNode::Cell((c / n2) as u32, (c % n2) as u32)
        })
        .collect();
    let Some([si, sj]) = band.square_of(q) else { return out };
    let [f1, f2] = band.fine_shape();
    let k = band.subdivision();
    for r in 0..=k {
        let mut any = false;
        let (a0, a1) = (si.saturating_sub(r), (si + r).min(f1 - 1));
        let (b0, b1) = (sj.saturating_sub(r), (sj + r).min(f2 - 1));
        for a in a0..=a1 {
            for b in b0..=b1 {
                if a.abs_diff(si).max(b.abs_diff(sj)) != r || !band.square_free(a, b) {
                    continue;
                }
                if segment_ok(cspace, q, band.square_center(a, b)) {
                    out.push(FineNode::Square(a as u32, b as u32));
                    any = true;
                }
            }
        }
        if any {
            break;
        }
    }
    out
}

/// The moves out of `n`: each neighbour with the foot it passes through (a move between a square
/// and a free cell), see the module doc.
fn moves(cspace: &CSpace, band: &mut BandResolver, n: FineNode, out: &mut Vec<(FineNode, Option<JointPos>)>) {
    out.clear();
    let [n1, n2] = cspace.shape();
    let k = band.subdivision();
    let h = band.square_half_rad();
    match n {
        FineNode::Cell(i, j) => {
            let (i, j) = (i as usize, j as usize);
            let m = usable_cells(cspace);
            for a in i.saturating_sub(1)..=(i + 1).min(n1 - 1) {
                for b in j.saturating_sub(1)..=(j + 1).min(n2 - 1) {
                    if (a, b) == (i, j) {
                        continue;
                    }
                    if cspace.is_free_cell(a, b) {
                        if free_move(cspace, m, i, j, a, b) {
                            out.push((FineNode::Cell(a as u32, b as u32), None));
                        }
                    } else if a == i || b == j {
                        // the squares of the blocked cell along the shared face
                        for t in 0..k {
                            let (fi, fj) = match (a.cmp(&i), b.cmp(&j)) {
                                (std::cmp::Ordering::Greater, _) => (a * k, b * k + t),
                                (std::cmp::Ordering::Less, _) => (a * k + k - 1, b * k + t),
                                (_, std::cmp::Ordering::Greater) => (a * k + t, b * k),
                                _ => (a * k + t, b * k + k - 1),
                            };
                            if band.square_free(fi, fj) {
                                let c = band.square_center(fi, fj);
                                let (d1, d2) = ((i as f64 - a as f64) * h, (j as f64 - b as f64) * h);
                                out.push((
                                    FineNode::Square(fi as u32, fj as u32),
                                    Some(c + JointPos::new(d1, d2)),
                                ));
                            }
                        }
                    }
                }
            }
        }
        FineNode::Square(fi, fj) => {
            let (fi, fj) = (fi as i64, fj as i64);
            let [f1, f2] = band.fine_shape();
            let inside = |x: i64, y: i64| x >= 0 && y >= 0 && x < f1 as i64 && y < f2 as i64;
            let c = band.square_center(fi as usize, fj as usize);
            let mut sq = |x: i64, y: i64| inside(x, y) && band.square_free(x as usize, y as usize);
            for (dx, dy) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
                let (x, y) = (fi + dx, fj + dy);
                if !inside(x, y) {
                    continue;
                }
                let (ci, cj) = (x as usize / k, y as usize / k);
                if cspace.is_free_cell(ci, cj) {
                    let foot = c + JointPos::new(dx as f64 * h, dy as f64 * h);
                    out.push((FineNode::Cell(ci as u32, cj as u32), Some(foot)));
                } else if sq(x, y) {
                    out.push((FineNode::Square(x as u32, y as u32), None));
                }
            }
            for (dx, dy) in [(1i64, 1i64), (1, -1), (-1, 1), (-1, -1)] {
                let (x, y) = (fi + dx, fj + dy);
                if sq(x, y) && sq(fi + dx, fj) && sq(fi, fj + dy) {
                    out.push((FineNode::Square(x as u32, y as u32), None));
                }
            }
        }
    }
}

/// The cells within two cells of `q`'s (a 5 × 5 block) that are free or not excluded.
fn near_cells(cspace: &CSpace, band: &mut BandResolver, q: JointPos) -> Vec<usize> {
    let [n1, n2] = cspace.shape();
    let Some([i, j]) = cspace.cell_of(q) else { return Vec::new() };
    let mut out = Vec::new();
    for a in i.saturating_sub(2)..=(i + 2).min(n1 - 1) {
        for b in j.saturating_sub(2)..=(j + 2).min(n2 - 1) {
            if !band.cell_excluded(a, b) {
                out.push(a * n2 + b);
            }
        }
    }
    out
}

/// True when the cells that are free or not excluded ([`BandResolver::cell_excluded`]) join the
/// 5 × 5 blocks of cells around `start` and `goal` by faces: when some cell of each block lies in
/// one component ([`BandResolver::kept_component`], labelled once per C-space). When they do
/// not, no path keeps the band's clearance outside the 3 × 3 cells around its ends: such a path's
/// first cell beyond them lies in the start's block and is not excluded, and so is every later
/// cell until the goal's block.
fn cells_join(cspace: &CSpace, band: &mut BandResolver, start: JointPos, goal: JointPos) -> bool {
    let [_, n2] = cspace.shape();
    let mut components = |q: JointPos| {
        let mut out: Vec<u32> = near_cells(cspace, band, q)
            .into_iter()
            .filter_map(|c| band.kept_component(c / n2, c % n2))
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    };
    let from = components(start);
    let to = components(goal);
    from.iter().any(|l| to.binary_search(l).is_ok())
}

/// The last stage's path from `start` to `goal` (both exactly free) and its cost, or why there
/// is none: proven when the cells around the ends do not join ([`cells_join`]), else after an
/// A* over the free cells and the squares of the blocked cells, resolved as it reaches them (at
/// most [`MAX_RESOLVED_CELLS`] cells and [`MAX_EXPANSIONS`] expanded nodes).
pub(crate) fn fine_route(
    cspace: &CSpace,
    seg: &impl Fn(JointPos, JointPos) -> f64,
    heuristic: &impl Fn(JointPos) -> f64,
    start: JointPos,
    goal: JointPos,
) -> Result<(Vec<JointPos>, f64), BandAnswer> {
    let mut band = cspace.band_resolver();
    let proof = |band: &BandResolver, proven: bool| BandAnswer {
        clearance_m: band.clearance_m(),
        proven,
        subdivision: band.subdivision(),
        resolved_cells: band.resolved_cells(),
    };
    if !cells_join(cspace, &mut band, start, goal) {
        return Err(proof(&band, true));
    }
    let band = &mut band;
    let sources = ends(cspace, band, start);
    let mut targets = ends(cspace, band, goal);
    targets.sort_unstable();
    // per node: g, parent, the foot the move from the parent passes through
    let mut best: NodeMap<(f64, Option<FineNode>, Option<JointPos>)> = NodeMap::default();
    let mut closed: FxHashSet<FineNode> = FxHashSet::default();
    let mut heap = BinaryHeap::new();
    for &s in &sources {
        let g = seg(start, point(cspace, band, s));
        if best.get(&s).is_none_or(|b| g < b.0) {
            best.insert(s, (g, None, None));
            heap.push(Open { f: g + HEURISTIC_WEIGHT * heuristic(point(cspace, band, s)), g, cell: s });
        }
    }
    let mut next = Vec::new();
    while let Some(Open { g, cell: node, .. }) = heap.pop() {
        if band.resolved_cells() > MAX_RESOLVED_CELLS || closed.len() >= MAX_EXPANSIONS {
            break;
        }
        if !closed.insert(node) || best.get(&node).is_some_and(|b| g > b.0) {
            continue;
        }
        if node == GOAL {
            let mut chain = Vec::new();
            let mut x = best[&GOAL].1;
            while let Some(n) = x {
                let (_, parent, via) = best[&n];
                chain.push((n, via));
                x = parent;
            }
            chain.reverse();
            let mut path = vec![start];
            for (n, via) in chain {
                path.extend(via);
                path.push(point(cspace, band, n));
            }
            path.push(goal);
            return Ok((path, g));
        }
        let p = point(cspace, band, node);
        if targets.binary_search(&node).is_ok() {
            let gv = g + seg(p, goal);
            if best.get(&GOAL).is_none_or(|b| gv < b.0) {
                best.insert(GOAL, (gv, Some(node), None));
                heap.push(Open { f: gv, g: gv, cell: GOAL });
            }
        }
        moves(cspace, band, node, &mut next);
        for &(m, via) in &next {
            let q = point(cspace, band, m);
            let gv = g + via.map_or_else(|| seg(p, q), |v| seg(p, v) + seg(v, q));
            if !closed.contains(&m) && best.get(&m).is_none_or(|b| gv < b.0) {
                best.insert(m, (gv, Some(node), via));
                heap.push(Open { f: gv + HEURISTIC_WEIGHT * heuristic(q), g: gv, cell: m });
            }
        }
    }
    Err(proof(band, false))
}
