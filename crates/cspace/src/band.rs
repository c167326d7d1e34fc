//! The band resolved: the cells the certified grid blocks, split into squares that are each
//! free everywhere or keep less than a stated clearance everywhere, so that a passage narrower
//! than a cell is found, and a "no path" can say that no path keeps that clearance.
//!
//! **Squares.** Each joint of a configuration in the closed square of half-size `r` about `q`
//! is within `r` of `q`'s, so (the bound of the certified growth and of the exact segment check)
//! a point of link 1 moves at most `L1·r` with `L1 = r1`, a point of link 2 at most `L2·r` with
//! `L2 = a1 + 2·r2`, and the tip at most `(a1 + 2·a2)·r`. With `d_k` the signed distance of body
//! `k` at `q` (negative inside an obstacle: minus the penetration depth, or more; it changes no
//! faster than the bodies move) and `m` the margin, the square is
//! - *free* when every body keeps `d_k − m > L_k·r + ε` (ε = [`EXACT_EPS_M`](crate::EXACT_EPS_M))
//!   and the square meets no joint box (grown by [`JOINT_BOX_EPS_RAD`](crate::JOINT_BOX_EPS_RAD)):
//!   every configuration of it is collision-free;
//! - *excluded* when `min_k (d_k + L_k·r) − m < c` for the clearance `c`, or it lies inside a
//!   joint box: no configuration of it keeps `c` clear of the obstacles;
//! - else it is split in four.
//!
//! **Subdivision.** A blocked cell is resolved (on demand, [`BandResolver::square_free`]) down to
//! `k × k` squares of half-size `r = Δ/(2k)` at most, `k` the least power of two with
//! `L·Δ/k ≤ c − 2ε` (`L` the largest `L_k`; at most [`MAX_SUBDIVISION`]; 32 for the `sim` arm at
//! 1°). At that size a square that is not free is excluded (some body has `d_k − m ≤ L_k·r + ε`,
//! so every point has clearance at most `2·L·r + ε < c`): every square is decided. When `k` would
//! exceed the cap, `c` grows to `L·Δ/k + 2ε` and [`BandResolver::clearance_m`] says so. A square
//! that meets a joint box at the finest size is not free: joint boxes are resolved to `Δ/k`.
//!
//! **Cells.** The same test at the cell's own size ([`BandResolver::cell_excluded`]) says which
//! blocked cells keep less than `c` everywhere; a path that keeps `c` clear crosses only cells
//! that are free or not excluded, from face to face. Those answers are kept in the C-space, and so are the face-connected
//! components of the kept cells ([`BandResolver::kept_component`]), each labelled by one flood
//! when a query first reaches it. A resolved cell's free squares are kept in the C-space too
//! (about `k²/8` bytes each), so the next search through the same band resolves only new cells.
//!
//! **Moves.** Two free squares that share a face are joined by the segment between their centres
//! (it lies in the two); a free square and a free cell across a face through the foot of the
//! square's centre on that face (each part lies in one free closed square or cell). Every such
//! move is collision-free everywhere; `twolink-prm` searches them.

use std::collections::{HashMap, VecDeque};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU8, Ordering};

use twolink_kin::JointPos;

use crate::cspace::{BAND_CLEARANCE_M, CSpace};
use crate::exact::{self, Bodies, EXACT_EPS_M, JOINT_BOX_EPS_RAD};

/// The most squares per joint a blocked cell is resolved into ([`BandResolver`]).
pub const MAX_SUBDIVISION: usize = 128;

/// Per-cell answers of the cell-size test, kept per C-space: 0 not yet asked, 1 kept (some
/// configuration of the cell may keep the clearance), 2 excluded; the components of the kept
/// cells ([`BandResolver::kept_component`]), labelled a component at a time as they are asked;
/// and the free squares of each blocked cell resolved so far (`None`: none free), by cell.
#[derive(Debug, Default)]
pub(crate) struct CellClasses {
    classes: Box<[AtomicU8]>,
    components: Mutex<Components>,
    squares: Mutex<HashMap<u32, Option<Box<[u128]>>>>,
}

/// Per cell: 0 not yet labelled, else the label of its kept component; and the last label given.
#[derive(Clone, Debug, Default)]
struct Components {
    labels: Vec<u32>,
    last: u32,
}

impl CellClasses {
    pub(crate) fn new(n: usize) -> CellClasses {
        CellClasses {
            classes: (0..n).map(|_| AtomicU8::new(0)).collect(),
            components: Mutex::new(Components::default()),
            squares: Mutex::new(HashMap::new()),
        }
    }

    /// The resolved squares, also after a panic elsewhere left the lock poisoned (an entry is
    /// written whole, and the same for every search).
    fn squares(&self) -> std::sync::MutexGuard<'_, HashMap<u32, Option<Box<[u128]>>>> {
        self.squares.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The labels, also after a panic elsewhere left the lock poisoned (a flood writes whole
    /// components or nothing a reader relies on: a cell's label is set once, to its component).
    fn components(&self) -> std::sync::MutexGuard<'_, Components> {
        self.components.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Clone for CellClasses {
    fn clone(&self) -> CellClasses {
        CellClasses {
            classes: self.classes.iter().map(|a| AtomicU8::new(a.load(Ordering::Relaxed))).collect(),
            components: Mutex::new(self.components().clone()),
            squares: Mutex::new(self.squares().clone()),
        }
    }
}

const UNRESOLVED: u32 = u32::MAX;
const EMPTY: u32 = u32::MAX - 1;

/// How a square is decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Square {
    Free,
    Excluded,
    Split,
}

/// The squares of a C-space's blocked cells, resolved on demand (see the module doc): made by
/// [`CSpace::band_resolver`] for one search; the cell-size answers and the resolved squares are
/// kept in the C-space.
#[derive(Debug)]
pub struct BandResolver<'a> {
    cs: &'a CSpace,
    k: usize,
    clearance_m: f64,
    half: f64,
    origin: JointPos,
    per_r: [f64; 2],
    boxes: Vec<(JointPos, JointPos)>,
    /// Per grid cell: `UNRESOLVED`, `EMPTY` (resolved, no free square), or where its `k` rows of
    /// free squares (bit `b` of row `a`) start in `rows`.
    index: Vec<u32>,
    rows: Vec<u128>,
    resolved: usize,
    evaluations: usize,
}

impl<'a> BandResolver<'a> {
    pub(crate) fn new(cs: &'a CSpace) -> BandResolver<'a> {
        // the motion bound of the exact check along a unit move of both joints: a square of
        // half-size r moves each body at most `per_r·r` from its centre
        let checker = cs.checker();
        let per_r = exact::motion(
            checker.arm(),
            checker.reach(),
            cs.bodies(),
            JointPos::ZERO,
            JointPos::new(1.0, 1.0),
        );
        let lmax = per_r[0].max(per_r[1]);
        let step = cs.resolution_rad();
        let want = BAND_CLEARANCE_M - 2.0 * EXACT_EPS_M;
        let mut k = 1usize;
        while lmax * step / k as f64 > want && k < MAX_SUBDIVISION {
            k *= 2;
        }
        let clearance_m = BAND_CLEARANCE_M.max(lmax * step / k as f64 + 2.0 * EXACT_EPS_M);
        BandResolver {
            cs,
            k,
            clearance_m,
            half: 0.5 * step / k as f64,
            origin: cs.center(0, 0) - JointPos::new(0.5 * step, 0.5 * step),
            per_r,
            boxes: cs.checker().joint_boxes().collect(),
            index: vec![UNRESOLVED; cs.shape()[0] * cs.shape()[1]],
            rows: Vec::new(),
            resolved: 0,
            evaluations: 0,
        }
    }

    /// The square of half-size `r` about `q`: free, excluded, or to be split.
    fn classify(&mut self, q: JointPos, r: f64) -> Square {
        let mut touches = false;
        let e = JOINT_BOX_EPS_RAD;
        for (mn, mx) in &self.boxes {
            if q.q1 - r >= mn.q1 && q.q1 + r <= mx.q1 && q.q2 - r >= mn.q2 && q.q2 + r <= mx.q2 {
                return Square::Excluded;
            }
            touches |= q.q1 - r <= mx.q1 + e
                && q.q1 + r >= mn.q1 - e
                && q.q2 - r <= mx.q2 + e
                && q.q2 + r >= mn.q2 - e;
        }
        self.evaluations += 1;
        let margin = self.cs.params().margin_m;
        let move_m = [self.per_r[0] * r, self.per_r[1] * r];
        let extra = self.clearance_m + 2.0 * EXACT_EPS_M;
        let cap = [margin + move_m[0] + extra, margin + move_m[1] + extra];
        let checker = self.cs.checker();
        // signed: a square deep inside an obstacle is excluded at once
        let d = match self.cs.bodies() {
            Bodies::Links => checker.link_distances_of(q, cap, true),
            Bodies::Tip => [f64::INFINITY, checker.tip_signed_distance(q, cap[1])],
        };
        let mut free = !touches;
        let mut best = f64::INFINITY;
        for b in 0..2 {
            free &= d[b] - margin > move_m[b] + EXACT_EPS_M;
            best = best.min(d[b] + move_m[b]);
        }
        if best - margin < self.clearance_m {
            Square::Excluded
        } else if free {
            Square::Free
        } else {
            Square::Split
        }
    }

    /// True when blocked cell `(i, j)` is excluded at its own size: no configuration of it keeps
    /// the band's clearance. Free cells are never excluded. Kept per C-space.
    pub fn cell_excluded(&mut self, i: usize, j: usize) -> bool {
        let cs = self.cs;
        if cs.is_free_cell(i, j) {
            return false;
        }
        let c = i * cs.shape()[1] + j;
        let slot = &cs.cell_classes().classes[c];
        match slot.load(Ordering::Relaxed) {
            1 => false,
            2 => true,
            _ => {
                let excluded = self.classify(cs.center(i, j), 0.5 * cs.resolution_rad()) == Square::Excluded;
                slot.store(if excluded { 2 } else { 1 }, Ordering::Relaxed);
                excluded
            }
        }
    }

    /// The component of cell `(i, j)` among the cells that are free or not excluded
    /// ([`BandResolver::cell_excluded`]), joined by faces; `None` for an excluded cell. A path
    /// that keeps the band's clearance crosses cells of one component only, from face to face.
    /// Each component is labelled by one flood the first time one of its cells is asked, and kept
    /// in the C-space, so the next query on it answers from the labels. Labels are only compared
    /// for equality: their values depend on the order of the questions, the answers do not.
    pub fn kept_component(&mut self, i: usize, j: usize) -> Option<u32> {
        let cs = self.cs;
        let [n1, n2] = cs.shape();
        if i >= n1 || j >= n2 || self.cell_excluded(i, j) {
            return None;
        }
        let mut comp = cs.cell_classes().components();
        if comp.labels.is_empty() {
            comp.labels = vec![0; n1 * n2];
        }
        let c = i * n2 + j;
        if comp.labels[c] != 0 {
            return Some(comp.labels[c]);
        }
        comp.last += 1;
        let label = comp.last;
        comp.labels[c] = label;
        let mut queue = VecDeque::from([c]);
        while let Some(c) = queue.pop_front() {
            let (i, j) = (c / n2, c % n2);
            let next = [
                (i > 0).then(|| (i - 1, j)),
                (i + 1 < n1).then(|| (i + 1, j)),
                (j > 0).then(|| (i, j - 1)),
                (j + 1 < n2).then(|| (i, j + 1)),
            ];
            for (a, b) in next.into_iter().flatten() {
                let d = a * n2 + b;
                if comp.labels[d] == 0 && !self.cell_excluded(a, b) {
                    comp.labels[d] = label;
                    queue.push_back(d);
                }
            }
        }
        Some(label)
    }

    /// The free squares of blocked cell `(i, j)` by rows, resolved on first use (in this
    /// C-space: an earlier search's are kept); `None` when it has none.
    fn mask(&mut self, i: usize, j: usize) -> Option<&[u128]> {
        let c = i * self.cs.shape()[1] + j;
        if self.index[c] == UNRESOLVED {
            self.resolved += 1;
            let cs = self.cs;
            let at = self.rows.len() as u32;
            // kept by an earlier search: copied from the C-space's entry
            let kept = cs.cell_classes().squares().get(&(c as u32)).map(|rows| match rows {
                Some(rows) => {
                    self.rows.extend_from_slice(rows);
                    at
                }
                None => EMPTY,
            });
            self.index[c] = match kept {
                Some(index) => index,
                None => {
                    // not locked while resolving: two searches may resolve a cell at once, to the
                    // same rows
                    let rows = self.resolve(i, j);
                    let index = match &rows {
                        Some(rows) => {
                            self.rows.extend_from_slice(rows);
                            at
                        }
                        None => EMPTY,
                    };
                    cs.cell_classes().squares().insert(c as u32, rows);
                    index
                }
            };
        }
        let at = self.index[c];
        (at != EMPTY).then(|| &self.rows[at as usize..at as usize + self.k])
    }

    fn resolve(&mut self, i: usize, j: usize) -> Option<Box<[u128]>> {
        if self.cell_excluded(i, j) {
            return None;
        }
        let k = self.k;
        let lim = *self.cs.limits();
        let mut rows = vec![0u128; k];
        let mut stack = vec![(self.cs.center(i, j), 0.5 * self.cs.resolution_rad(), 0usize, 0usize, k)];
        while let Some((q, r, a0, b0, s)) = stack.pop() {
            match self.classify(q, r) {
                Square::Free => {
                    for (a, row) in rows.iter_mut().enumerate().skip(a0).take(s) {
                        for b in b0..b0 + s {
                            if lim.contains(self.square_center(i * k + a, j * k + b)) {
                                *row |= 1 << b;
                            }
                        }
                    }
                }
                Square::Split if s > 1 => {
                    let (h, rr) = (s / 2, 0.5 * r);
                    for (da, db) in [(0usize, 0usize), (0, 1), (1, 0), (1, 1)] {
                        let c = JointPos::new(
                            q.q1 + (2.0 * da as f64 - 1.0) * rr,
                            q.q2 + (2.0 * db as f64 - 1.0) * rr,
                        );
                        stack.push((c, rr, a0 + da * h, b0 + db * h, h));
                    }
                }
                Square::Excluded | Square::Split => {}
            }
        }
        rows.iter().any(|&w| w != 0).then(|| rows.into_boxed_slice())
    }

    /// The free squares of blocked cell `(i, j)` by rows (bit `b` of row `a` is the square at
    /// fine coordinates `(i·k + a, j·k + b)`, as [`BandResolver::square_free`] answers),
    /// resolving the cell on first use; `None` for a free cell, a cell beyond the grid, or a
    /// blocked cell with no free square.
    pub fn free_rows(&mut self, i: usize, j: usize) -> Option<&[u128]> {
        let [n1, n2] = self.cs.shape();
        if i >= n1 || j >= n2 || self.cs.is_free_cell(i, j) {
            return None;
        }
        self.mask(i, j)
    }

    /// True when every finest square is free or excluded: the scene has no joint box (a square
    /// that meets one at the finest size is neither, see the module doc).
    pub fn decides_every_square(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Squares per joint of a resolved cell, `k`.
    pub fn subdivision(&self) -> usize {
        self.k
    }

    /// The clearance `c` the band decides, metres: [`BAND_CLEARANCE_M`], or more when the
    /// resolution needs more than [`MAX_SUBDIVISION`] squares per joint (see the module doc).
    pub fn clearance_m(&self) -> f64 {
        self.clearance_m
    }

    /// The half-size of a finest square, radians: `Δ/(2k)`.
    pub fn square_half_rad(&self) -> f64 {
        self.half
    }

    /// Distance evaluations made so far (by this resolver).
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Blocked cells whose squares this resolver used so far (resolved now, or kept in the
    /// C-space from an earlier search: the count does not depend on what was asked before).
    pub fn resolved_cells(&self) -> usize {
        self.resolved
    }

    /// The fine coordinates per joint, `[n1·k, n2·k]`.
    pub fn fine_shape(&self) -> [usize; 2] {
        let [n1, n2] = self.cs.shape();
        [n1 * self.k, n2 * self.k]
    }

    /// True when the square at fine coordinates `(fi, fj)` lies in a blocked cell and is free
    /// everywhere (its centre inside the joint limits); resolves its cell on first use.
    pub fn square_free(&mut self, fi: usize, fj: usize) -> bool {
        let k = self.k;
        let [n1, n2] = self.cs.shape();
        let (i, j) = (fi / k, fj / k);
        if i >= n1 || j >= n2 || self.cs.is_free_cell(i, j) {
            return false;
        }
        self.mask(i, j).is_some_and(|rows| rows[fi % k] >> (fj % k) & 1 == 1)
    }

    /// The centre of the square at fine coordinates `(fi, fj)`.
    pub fn square_center(&self, fi: usize, fj: usize) -> JointPos {
        JointPos::new(
            self.origin.q1 + (2 * fi + 1) as f64 * self.half,
            self.origin.q2 + (2 * fj + 1) as f64 * self.half,
        )
    }

    /// The fine coordinates of the square containing `q`, or `None` outside the grid.
    pub fn square_of(&self, q: JointPos) -> Option<[usize; 2]> {
        let [f1, f2] = self.fine_shape();
        let side = 2.0 * self.half;
        let at = |x: f64, o: f64, n: usize| {
            let v = ((x - o) / side).floor();
            (v >= 0.0 && v < n as f64).then_some(v as usize)
        };
        Some([at(q.q1, self.origin.q1, f1)?, at(q.q2, self.origin.q2, f2)?])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CSpaceParams, ObstacleSpec, Obstacles};
    use twolink_kin::Arm;

    #[test]
    fn squares_and_cells_are_decided_soundly() {
        let arm = Arm::sim();
        let specs = [
            ObstacleSpec::Circle { name: None, center_m: [0.6, 0.0], radius_m: 0.05 },
            ObstacleSpec::Rect { name: None, center_m: [0.0, 0.55], size_m: [0.2, 0.1], angle_deg: 17.0 },
        ];
        let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
        let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
        let mut band = cs.band_resolver();
        // L = a1 + 2·r2 = 0.5 + 2·hypot(0.4, 0.05) for the sim arm's link 2: the least power of
        // two with L·Δ/k ≤ c − 2ε
        let l = 0.5 + 2.0 * 0.4f64.hypot(0.05);
        let k = band.subdivision();
        let d = 1f64.to_radians();
        assert!(k.is_power_of_two());
        assert!(l * d / k as f64 <= BAND_CLEARANCE_M - 2.0 * EXACT_EPS_M);
        assert!(l * d / (k / 2) as f64 > BAND_CLEARANCE_M - 2.0 * EXACT_EPS_M);
        assert_eq!(band.clearance_m(), BAND_CLEARANCE_M);
        let [n1, n2] = cs.shape();
        let margin = cs.params().margin_m;
        let h = band.square_half_rad();
        let (mut free_squares, mut excluded_cells, mut kept_cells) = (0, 0, 0);
        for i in (0..n1).step_by(3) {
            for j in (0..n2).step_by(3) {
                if cs.is_free_cell(i, j) {
                    assert!(!band.cell_excluded(i, j));
                    continue;
                }
                // an excluded cell keeps less than the clearance at every sample
                let c = cs.center(i, j);
                if band.cell_excluded(i, j) {
                    excluded_cells += 1;
                    for (x, y) in
                        [(0.0, 0.0), (-0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (0.5, -0.5), (0.2, -0.3)]
                    {
                        let q = JointPos::new(c.q1 + x * d, c.q2 + y * d);
                        assert!(
                            !cs.checker().is_free_exact(q, margin + BAND_CLEARANCE_M),
                            "cell ({i}, {j}) is excluded but {q} keeps the clearance"
                        );
                    }
                    continue;
                }
                kept_cells += 1;
                // a free square is collision-free at its corners and centre
                for a in (0..k).step_by(5) {
                    for b in (0..k).step_by(3) {
                        let (fi, fj) = (i * k + a, j * k + b);
                        if !band.square_free(fi, fj) {
                            continue;
                        }
                        free_squares += 1;
                        let s = band.square_center(fi, fj);
                        assert_eq!(band.square_of(s), Some([fi, fj]));
                        for (x, y) in [(0.0, 0.0), (-h, -h), (h, h), (-h, h), (h, -h)] {
                            let q = JointPos::new(s.q1 + x, s.q2 + y);
                            assert!(cs.checker().is_free_exact(q, margin), "square ({fi}, {fj}) at {q}");
                        }
                    }
                }
            }
        }
        assert!(
            free_squares > 100 && excluded_cells > 100 && kept_cells > 10,
            "{free_squares} {excluded_cells} {kept_cells}"
        );
        // the answers are kept in the C-space: a second resolver asks nothing again, and gives
        // the same squares
        let mut again = cs.band_resolver();
        for (i, j) in [(174, 174), (0, 0), (60, 120)] {
            assert_eq!(again.cell_excluded(i, j), band.cell_excluded(i, j));
        }
        for i in (0..n1).step_by(3) {
            for j in (0..n2).step_by(3) {
                assert_eq!(again.free_rows(i, j), band.free_rows(i, j), "cell ({i}, {j})");
            }
        }
        assert_eq!(again.evaluations(), 0);
        assert!(again.resolved_cells() > 0 && again.resolved_cells() == band.resolved_cells());
    }

    /// The kept components against a union–find over every cell (faces joining two cells that
    /// are not excluded), asked in two orders on two C-spaces of the same scene: the same cells
    /// share a label in all three.
    #[test]
    fn kept_components_match_a_union_find_of_the_kept_cells() {
        let arm = Arm::sim();
        // a closed joint-space wall across q1 = 0, and workspace obstacles on both sides
        let specs = [
            ObstacleSpec::JointBox { name: None, min_rad: [-0.05, -3.2], max_rad: [0.05, 3.2] },
            ObstacleSpec::Circle { name: None, center_m: [0.6, 0.0], radius_m: 0.05 },
            ObstacleSpec::Rect { name: None, center_m: [0.0, 0.55], size_m: [0.2, 0.1], angle_deg: 17.0 },
        ];
        let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
        let params = CSpaceParams { resolution_rad: 3f64.to_radians(), ..Default::default() };
        let (cs, other) = (
            CSpace::build(&arm, &obstacles, &params).unwrap(),
            CSpace::build(&arm, &obstacles, &params).unwrap(),
        );
        let [n1, n2] = cs.shape();
        let n = n1 * n2;
        let mut band = cs.band_resolver();
        let kept: Vec<bool> = (0..n).map(|c| !band.cell_excluded(c / n2, c % n2)).collect();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], mut x: usize) -> usize {
            while p[x] != x {
                x = p[x];
            }
            x
        }
        for c in 0..n {
            let (i, j) = (c / n2, c % n2);
            for d in [(i + 1 < n1).then(|| c + n2), (j + 1 < n2).then(|| c + 1)].into_iter().flatten() {
                if kept[c] && kept[d] {
                    let (a, b) = (find(&mut parent, c), find(&mut parent, d));
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
        let roots: Vec<Option<usize>> = (0..n).map(|c| kept[c].then(|| find(&mut parent, c))).collect();
        let forward: Vec<Option<u32>> = (0..n).map(|c| band.kept_component(c / n2, c % n2)).collect();
        let mut other_band = other.band_resolver();
        let mut backward: Vec<Option<u32>> =
            (0..n).rev().map(|c| other_band.kept_component(c / n2, c % n2)).collect();
        backward.reverse();
        let mut distinct: Vec<usize> = roots.iter().flatten().copied().collect();
        distinct.sort_unstable();
        distinct.dedup();
        assert!(distinct.len() >= 2, "the wall leaves at least two components");
        // the same partition: each label maps to one root and back
        let mut pairs = std::collections::BTreeSet::new();
        for c in 0..n {
            assert_eq!(forward[c].is_some(), kept[c], "cell {c}");
            assert_eq!(backward[c].is_some(), kept[c], "cell {c}");
            if let (Some(r), Some(f), Some(b)) = (roots[c], forward[c], backward[c]) {
                pairs.insert((r, f, b));
            }
        }
        assert_eq!(pairs.len(), distinct.len());
        let unique = |key: fn(&(usize, u32, u32)) -> u64| {
            let mut k: Vec<u64> = pairs.iter().map(key).collect();
            k.sort_unstable();
            k.dedup();
            k.len()
        };
        assert_eq!(unique(|p| p.1 as u64), distinct.len());
        assert_eq!(unique(|p| p.2 as u64), distinct.len());
        // asked again: from the labels, no new flood
        assert_eq!(band.kept_component(0, 0), forward[0]);
    }
}
