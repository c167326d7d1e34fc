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
//! **Then the pockets.** When the kept cells do join, a closed pocket around one end may still
//! be proven by its squares: [`pocket_closed`] floods from the 5 × 5 cells around the goal (then
//! the start) over the free cells and the free squares of the blocked cells, joined by faces, a
//! row of squares at a time. A flood that ends before it reaches the other end's 5 × 5 cells
//! proves that no path keeps the clearance beyond the 3 × 3 cells around its ends: at the finest
//! size a square that is not free keeps less than the clearance everywhere. It gives up after
//! [`POCKET_BLOCKED_CELLS`] blocked cells or [`POCKET_FREE_CELLS`] free ones, at the cells
//! centred beyond the upper limits, and in a scene with joint boxes (a finest square that meets
//! one is neither free nor excluded). On `scenes/peers/lab-gap.toml`, link 2 upright in the 8 cm
//! gap: the search gave up after 10 000 squares ("a narrower passage is not ruled out"); the
//! flood proves the pocket closed through 275 resolved cells.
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

use crate::End;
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

/// The most blocked cells [`pocket_closed`] floods into (each resolved into squares) before it
/// gives up.
pub(crate) const POCKET_BLOCKED_CELLS: usize = 512;

/// The most free cells [`pocket_closed`] floods into before it gives up (a flood that reaches
/// the big free regions is no pocket).
pub(crate) const POCKET_FREE_CELLS: usize = 256;

/// The 5 × 5 block of cells around `q`'s, `[i0, i1, j0, j1]` (inclusive, clamped to the grid).
fn block(cspace: &CSpace, q: JointPos) -> Option<[usize; 4]> {
    let [n1, n2] = cspace.shape();
    let [i, j] = cspace.cell_of(q)?;
    Some([i.saturating_sub(2), (i + 2).min(n1 - 1), j.saturating_sub(2), (j + 2).min(n2 - 1)])
}

/// A flood from the 5 × 5 cells around `from` over what a path keeping the band's clearance
/// can pass: free cells, and the free squares of blocked cells ([`BandResolver::free_rows`]),
/// joined by faces. `Some(true)` when it ends without reaching the 5 × 5 cells around `to`:
/// no path keeps the clearance outside the 3 × 3 cells around its ends. `Some(false)` when it
/// reaches them, `None` when it gives up ([`POCKET_BLOCKED_CELLS`], [`POCKET_FREE_CELLS`]),
/// reaches a cell of the last row or column (centred beyond the upper limit, whose squares
/// beyond it are never free though a path may pass their part inside it), or when the scene has
/// joint boxes (a finest square that meets one is neither free nor excluded).
///
/// Why it proves: such a path's points outside the 3 × 3 cells around its ends keep the
/// clearance; the first of them lies in a cell of `from`'s 5 × 5 block, the last in `to`'s. Each
/// free cell or finest square it passes keeps the clearance somewhere, so is not excluded, and at
/// the finest size a square that is not excluded is free (`band.rs`). Two it passes in turn share
/// a face, or a corner; at a corner every cell or square meeting there holds the path's point,
/// so is free too, and a way round the corner by faces exists. Within a blocked cell the flood
/// grows a row of squares at a time (bit operations on the rows), so a pocket of thousands of
/// squares costs the resolution of its cells, not an A* over its squares.
pub(crate) fn pocket_closed(
    cspace: &CSpace,
    band: &mut BandResolver,
    from: JointPos,
    to: JointPos,
) -> Option<bool> {
    if !band.decides_every_square() {
        return None;
    }
    let [n1, n2] = cspace.shape();
    let [m1, m2] = usable_cells(cspace);
    let k = band.subdivision();
    let (fb, tb) = (block(cspace, from)?, block(cspace, to)?);
    let edge = |c: usize| c / n2 + 1 >= m1 || c % n2 + 1 >= m2;
    let in_to = |c: usize| {
        let (i, j) = (c / n2, c % n2);
        (tb[0]..=tb[1]).contains(&i) && (tb[2]..=tb[3]).contains(&j)
    };
    let mut free_seen: FxHashSet<usize> = FxHashSet::default();
    let mut free_stack: Vec<usize> = Vec::new();
    // per blocked cell, the squares flooded so far (rows, as `free_rows`)
    let mut squares_seen: FxHashMap<usize, Vec<u128>> = FxHashMap::default();
    let mut blocked: Vec<(usize, Vec<u128>)> = Vec::new();
    for i in fb[0]..=fb[1] {
        for j in fb[2]..=fb[3] {
            let c = i * n2 + j;
            if cspace.is_free_cell(i, j) {
                if free_seen.insert(c) {
                    free_stack.push(c);
                }
            } else {
                blocked.push((c, vec![u128::MAX; k]));
            }
        }
    }
    // the squares of blocked cell `d` along its face with cell `(i, j)`, from the rows `f` of
    // `(i, j)`'s flooded squares (`None`: `(i, j)` is a free cell, its whole face)
    let across = |i: usize, j: usize, d: usize, f: Option<&[u128]>| -> Vec<u128> {
        let (a, b) = (d / n2, d % n2);
        let mut seeds = vec![0u128; k];
        let bit = |row: usize, col: usize| f.is_none_or(|f| f[row] >> col & 1 == 1);
        if a > i {
            seeds[0] = f.map_or(u128::MAX, |f| f[k - 1]);
        } else if a < i {
            seeds[k - 1] = f.map_or(u128::MAX, |f| f[0]);
        } else if b > j {
            for (r, s) in seeds.iter_mut().enumerate() {
                *s = u128::from(bit(r, k - 1));
            }
        } else {
            for (r, s) in seeds.iter_mut().enumerate() {
                *s = u128::from(bit(r, 0)) << (k - 1);
            }
        }
        seeds
    };
    let faces = |i: usize, j: usize| {
        [
            (i > 0).then(|| (i - 1) * n2 + j),
            (i + 1 < n1).then(|| (i + 1) * n2 + j),
            (j > 0).then(|| i * n2 + j - 1),
            (j + 1 < n2).then(|| i * n2 + j + 1),
        ]
        .into_iter()
        .flatten()
    };
    loop {
        if let Some(c) = free_stack.pop() {
            if in_to(c) {
                return Some(false);
            }
            if edge(c) {
                return None;
            }
            if free_seen.len() > POCKET_FREE_CELLS {
                return None;
            }
            let (i, j) = (c / n2, c % n2);
            for d in faces(i, j) {
                if cspace.is_free_cell(d / n2, d % n2) {
                    if free_seen.insert(d) {
                        free_stack.push(d);
                    }
                } else {
                    blocked.push((d, across(i, j, d, None)));
                }
            }
            continue;
        }
        let Some((c, seeds)) = blocked.pop() else { return Some(true) };
        if !squares_seen.contains_key(&c) && squares_seen.len() >= POCKET_BLOCKED_CELLS {
            return None;
        }
        let (i, j) = (c / n2, c % n2);
        let Some(mask) = band.free_rows(i, j) else { continue };
        let seen = squares_seen.entry(c).or_insert_with(|| vec![0; k]);
        let room: Vec<u128> = mask.iter().zip(seen.iter()).map(|(m, s)| m & !s).collect();
        let mut f: Vec<u128> = seeds.iter().zip(&room).map(|(s, r)| s & r).collect();
        if f.iter().all(|&w| w == 0) {
            continue;
        }
        if in_to(c) {
            return Some(false);
        }
        if edge(c) {
            return None;
        }
        grow(&mut f, &room);
        for (s, w) in seen.iter_mut().zip(&f) {
            *s |= w;
        }
        for d in faces(i, j) {
            if cspace.is_free_cell(d / n2, d % n2) {
                let (a, b) = (d / n2, d % n2);
                let touches = if a > i {
                    f[k - 1] != 0
                } else if a < i {
                    f[0] != 0
                } else if b > j {
                    f.iter().any(|w| w >> (k - 1) & 1 == 1)
                } else {
                    f.iter().any(|w| w & 1 == 1)
                };
                if touches && free_seen.insert(d) {
                    free_stack.push(d);
                }
            } else {
                let s = across(i, j, d, Some(&f));
                if s.iter().any(|&w| w != 0) {
                    blocked.push((d, s));
                }
            }
        }
    }
}

/// Grows the squares `f` (rows of bits, within `room`) by faces through `room` until nothing
/// is added: every square of `room` joined to one of `f` by a chain of face neighbours in
/// `room`.
fn grow(f: &mut [u128], room: &[u128]) {
    let k = f.len();
    loop {
        let mut changed = false;
        for r in 0..k {
            let mut w = f[r] | f[r] << 1 | f[r] >> 1;
            if r > 0 {
                w |= f[r - 1];
            }
            if r + 1 < k {
                w |= f[r + 1];
            }
            w &= room[r];
            if w != f[r] {
                f[r] = w;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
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
    let proof = |band: &BandResolver, proven: bool, pocket: Option<End>| BandAnswer {
        clearance_m: band.clearance_m(),
        proven,
        subdivision: band.subdivision(),
        resolved_cells: band.resolved_cells(),
        pocket,
    };
    if !cells_join(cspace, &mut band, start, goal) {
        return Err(proof(&band, true, None));
    }
    // the goal's side first (a goal tucked against an obstacle is the usual pocket); a flood
    // that reaches the other end's cells says the other would too
    for (end, from, to) in [(End::Goal, goal, start), (End::Start, start, goal)] {
        match pocket_closed(cspace, &mut band, from, to) {
            Some(true) => return Err(proof(&band, true, Some(end))),
            Some(false) => break,
            None => {}
        }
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
    Err(proof(band, false, None))
}

#[cfg(test)]
mod tests {
    use std::collections::VecDeque;

    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use twolink_cspace::{CSpaceParams, ObstacleSpec, Obstacles};
    use twolink_kin::Arm;

    use super::*;

    /// Configurations joined to `from` by a lattice path (steps of `h` along a joint) that keeps
    /// `c + L·h/2` clear at every lattice point, so `c` all along it (`L` bounds how far a body
    /// point moves per radian of either joint): true when one lies in a free cell of `to`'s
    /// region, false when the flood ends first. An independent reference for a closed pocket.
    fn lattice_escapes(cs: &CSpace, from: JointPos, to: JointPos, c: f64, h: f64) -> bool {
        let arm = cs.checker().arm();
        let [r1, r2] = arm.links().map(|link| link.body().reach_m());
        let l = r1.max(arm.a1() + 2.0 * r2);
        let need = cs.params().margin_m + c + l * h / 2.0;
        let region = |q: JointPos| cs.cell_of(q).and_then(|[i, j]| cs.region(i, j));
        let target = region(to).expect("to lies in a free cell");
        let lim = *cs.limits();
        let mut seen: FxHashSet<(i64, i64)> = FxHashSet::default();
        let mut queue = VecDeque::from([(0i64, 0i64)]);
        seen.insert((0, 0));
        while let Some((a, b)) = queue.pop_front() {
            assert!(seen.len() < 2_000_000, "the reference flood did not end");
            for (da, db) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (x, y) = (a + da, b + db);
                let q = JointPos::new(from.q1 + x as f64 * h, from.q2 + y as f64 * h);
                if !lim.contains(q) || seen.contains(&(x, y)) || !cs.checker().is_free_exact(q, need) {
                    continue;
                }
                if region(q) == Some(target) {
                    return true;
                }
                seen.insert((x, y));
                queue.push_back((x, y));
            }
        }
        false
    }

    #[test]
    fn growing_by_rows_of_bits_reaches_what_a_breadth_first_search_reaches() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for k in [1usize, 2, 7, 32, 64, 128] {
            for _ in 0..20 {
                let density = rng.random_range(0.3..0.9);
                let room: Vec<u128> = (0..k)
                    .map(|_| (0..k).filter(|_| rng.random_bool(density)).fold(0u128, |w, b| w | 1 << b))
                    .collect();
                let seed = (rng.random_range(0..k), rng.random_range(0..k));
                let mut f = vec![0u128; k];
                if room[seed.0] >> seed.1 & 1 == 1 {
                    f[seed.0] |= 1 << seed.1;
                }
                let mut want = f.clone();
                let mut queue: VecDeque<(usize, usize)> =
                    (want[seed.0] >> seed.1 & 1 == 1).then_some(seed).into_iter().collect();
                while let Some((r, b)) = queue.pop_front() {
                    let next = [
                        (r > 0).then(|| (r - 1, b)),
                        (r + 1 < k).then_some((r + 1, b)),
                        (b > 0).then(|| (r, b - 1)),
                        (b + 1 < k).then_some((r, b + 1)),
                    ];
                    for (x, y) in next.into_iter().flatten() {
                        if room[x] >> y & 1 == 1 && want[x] >> y & 1 == 0 {
                            want[x] |= 1 << y;
                            queue.push_back((x, y));
                        }
                    }
                }
                grow(&mut f, &room);
                assert_eq!(f, want, "k = {k}");
            }
        }
    }

    /// The lab arm between the bottles of `scenes/peers/lab-gap.toml`.
    fn bottles() -> CSpace {
        let arm = Arm::lab();
        let circle =
            |x: f64, y: f64, r: f64| ObstacleSpec::Circle { name: None, center_m: [x, y], radius_m: r };
        let specs = [
            circle(-0.22, 0.57, 0.04),
            circle(0.0, 0.57, 0.04),
            circle(0.16, 0.57, 0.04),
            circle(-0.45, 0.3, 0.05),
        ];
        let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
        CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap()
    }

    #[test]
    fn a_closed_pocket_is_proven_by_its_squares_and_no_claim_is_refuted() {
        let cs = bottles();
        let start = JointPos::new(0.0, 0.0);
        let h = 0.1f64.to_radians();
        // link 2 upright in the 8 cm gap: the kept cells join it to the start, its squares do not
        let pocket = JointPos::new(1.3921, 0.1787);
        let mut band = cs.band_resolver();
        let c = band.clearance_m();
        assert!(cells_join(&cs, &mut band, pocket, start));
        assert_eq!(pocket_closed(&cs, &mut band, pocket, start), Some(true));
        assert!(!lattice_escapes(&cs, pocket, start, c, h));
        // link 2 in the 14 cm gap: open, never claimed closed
        let open = JointPos::new(1.8178, -0.2470);
        assert_ne!(pocket_closed(&cs, &mut band, open, start), Some(true));
        assert!(lattice_escapes(&cs, open, start, c, h));
        // configurations in blocked cells: every pocket claimed closed is closed for the
        // reference too
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut tried, mut claims) = (0, 0);
        while tried < 300 {
            let q = JointPos::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let Some([i, j]) = cs.cell_of(q) else { continue };
            if cs.is_free_cell(i, j) || !cs.checker().is_free_exact(q, c) {
                continue;
            }
            tried += 1;
            let mut band = cs.band_resolver();
            if pocket_closed(&cs, &mut band, q, start) == Some(true) {
                claims += 1;
                assert!(!lattice_escapes(&cs, q, start, c, h), "{q} claimed closed");
            }
        }
        eprintln!("{claims} of {tried} claimed closed");
    }
}
