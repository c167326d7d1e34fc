//! The configuration space: [`CSpace::build`] turns an arm and its obstacles into the bit grid
//! the planner searches, with one of three builders, and answers the queries on it.
//!
//! - `full-link`: both link bodies (the bricks of `kin`, or optionally capsules: the segment
//!   from `−overhang` to `length` grown by half the width), exact. Link 1 depends on `q1` alone, so
//!   the rows it blocks come from one angular sweep about the base; for every other row the elbow
//!   is fixed, and the `q2` cells link 2 blocks come from an exact angular sweep about the elbow
//!   (`sweep.rs`) of the obstacles within its reach, filled as runs of bits.
//! - `tip`: the same sweep with the tip point as the only body.
//! - `tip-ik`: the thesis' transform: each obstacle cell of the workspace grid → IK (both
//!   branches, within the limits) → the nearest C-space cell.
//!
//! **Certified cells.** With `certified = true` a cell is free only if the arm is collision-free
//! (with the margin) at every configuration of the closed cell. Inside a cell each joint is within
//! `Δ/2` of the centre. A point of link 1 at distance `ρ ≤ r1` from the base moves at most
//! `ρ·|δ1| ≤ r1·Δ/2`; a point `v` of link 2 (link frame) sits at `elbow(q1) + R(q1 + q2)·v`, so it
//! moves at most `a1·|δ1| + |v|·|δ1 + δ2| ≤ a1·Δ/2 + r2·Δ`, where `r_k` is the body's reach
//! ([`twolink_kin::LinkBody::reach_m`]: the farthest body point from its joint axis, overhang and
//! width included; for a capsule `max(overhang, length) + width/2`). The tip moves at most `a1·Δ/2 + a2·Δ`. Testing the cell centre with the
//! margin grown by that bound (plus [`CERTIFIED_SLACK_M`]: the exact check's tolerance of 1 µm
//! and 1 nm for rounding) therefore certifies the whole cell, to the exact check's own standard
//! of free; with the closed supercover of [`CSpace::segment_free`], every point of a free
//! segment lies in a free closed cell, so a free segment is collision-free everywhere, not only
//! at samples.

use std::f64::consts::TAU;
use std::sync::OnceLock;

use twolink_kin::{Arm, JointLimits, JointPos, Point2};

use crate::band::{BandResolver, CellClasses};
use crate::collision::{Checker, Contact};
use crate::exact::{self, Bodies, EXACT_EPS_M, Stop};
use crate::fingerprint::Fnv64;
use crate::grid::Grid;
use crate::obstacle::{Geometry, Obstacles};
use crate::spec::{BodyShape, CSpaceParams, CollisionMode, MAX_CELLS};
use crate::sweep::{Arc, Body, Piece, Sweeper};
use crate::workspace::WorkspaceGrid;
use crate::{Error, Result};

/// Added to every certified growth bound, metres: the exact check's tolerance
/// [`EXACT_EPS_M`](crate::EXACT_EPS_M) = 1 µm, and 1 nm for floating-point rounding in the
/// sweep. Every configuration of a certified free cell then keeps more than `margin + ε` from
/// every obstacle: the exact check's own standard of free, so a segment whose closed supercover
/// is all free cells ([`CSpace::segment_free`]) is free by that standard too, and the planner's
/// final check need not measure it again.
pub const CERTIFIED_SLACK_M: f64 = EXACT_EPS_M + 1e-9;

/// The distances by which a certified build grows the obstacles, metres (all 0 when not
/// certified): `link1 = r1·Δ/2`, `link2 = a1·Δ/2 + r2·Δ`, `tip = a1·Δ/2 + a2·Δ`, each plus
/// [`CERTIFIED_SLACK_M`] (1 µm + 1 nm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Growth {
    /// For link 1, metres.
    pub link1_m: f64,
    /// For link 2, metres.
    pub link2_m: f64,
    /// For the tip point (`tip` mode), metres.
    pub tip_m: f64,
}

impl Growth {
    /// The bounds for an arm at resolution `step_rad` (radians), with link bodies of `shape`
    /// (whose reach `r_k` enters the bound).
    ///
    /// ```
    /// use twolink_cspace::{BodyShape, Growth};
    /// let d = 1f64.to_radians();
    /// let g = Growth::certified(&twolink_kin::Arm::sim(), d, BodyShape::Brick);
    /// let s = twolink_cspace::CERTIFIED_SLACK_M;
    /// // sim arm: r1 = hypot(0.5, 0.05), r2 = hypot(0.4, 0.05)
    /// assert!((g.link1_m - s - 0.5f64.hypot(0.05) * d / 2.0).abs() < 1e-12);
    /// assert!((g.link2_m - s - (0.5 * d / 2.0 + 0.4f64.hypot(0.05) * d)).abs() < 1e-12);
    /// assert!((g.tip_m - s - (0.5 * d / 2.0 + 0.4 * d)).abs() < 1e-12);
    /// // a capsule reaches 5 cm beyond the axis: r1 = 0.55
    /// let c = Growth::certified(&twolink_kin::Arm::sim(), d, BodyShape::Capsule);
    /// assert!((c.link1_m - s - 0.55 * d / 2.0).abs() < 1e-12);
    /// ```
    pub fn certified(arm: &Arm, step_rad: f64, shape: BodyShape) -> Growth {
        let [l1, l2] = *arm.links();
        let (r1, r2) = (Body::link(l1.body(), shape).extent(), Body::link(l2.body(), shape).extent());
        let half = 0.5 * step_rad;
        Growth {
            link1_m: r1 * half + CERTIFIED_SLACK_M,
            link2_m: arm.a1() * half + r2 * step_rad + CERTIFIED_SLACK_M,
            tip_m: arm.a1() * half + arm.a2() * step_rad + CERTIFIED_SLACK_M,
        }
    }
}

/// Where an exact segment check stopped ([`CSpace::segment_contact_exact`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentContact {
    /// The segment parameter, `at = a + t·(b − a)`, `t ∈ [0, 1]`: the first configuration the
    /// check found within `margin + ε` of an obstacle (or in a joint box).
    pub t: f64,
    /// That configuration.
    pub at: JointPos,
    /// What is there: the contacts within the margin when the check finds a configuration that
    /// close within 64 steps of ε of travel past its stop (then `t`, `at` are that one), else
    /// those within `margin + ε`; empty when an end is beyond the limits or the evaluation
    /// budget ran out.
    pub contacts: Vec<Contact>,
    /// True when the check gave up after [`MAX_EVALS`](crate::MAX_EVALS) evaluations
    /// (the segment slides along an obstacle within a few ε): counted as not free.
    pub budget: bool,
}

/// The C-space grid of an arm among its obstacles, with the exact checker for explanations.
#[derive(Clone, Debug)]
pub struct CSpace {
    grid: Grid,
    params: CSpaceParams,
    growth: Growth,
    fingerprint: u64,
    checker: Checker,
    /// The free regions (see [`CSpace::region`]), labelled on first use.
    regions: OnceLock<Vec<u32>>,
    /// The regions with the band (see [`CSpace::band_region`]), labelled on first use.
    band_regions: OnceLock<Vec<u32>>,
    /// The cell-size answers of the band's squares ([`BandResolver::cell_excluded`]), kept
    /// as they are asked.
    cell_classes: CellClasses,
}

/// The clearance the band's cells and moves keep from the obstacles, beyond the margin, metres
/// ([`CSpace::band_region`]): 0.5 mm.
pub const BAND_CLEARANCE_M: f64 = 5e-4;

impl CSpace {
    /// Builds the grid over the arm's joint limits: `n_k = ⌈(hi_k − lo_k)/Δ⌉ + 1` cells per joint
    /// (351 × 351 for ±175° at 1°), cell `(i, j)` centred at `(lo1 + iΔ, lo2 + jΔ)`.
    ///
    /// # Errors
    /// [`Error::Param`] for bad parameters (see [`CSpaceParams::validate`]) or a grid of more than
    /// [`MAX_CELLS`] cells.
    ///
    /// # Examples
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::Circle { name: None, center_m: [0.6, 0.0], radius_m: 0.05 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// assert_eq!(cs.shape(), [351, 351]);
    /// assert!(!cs.is_free(JointPos::new(0.0, 0.0)));        // the arm lies across the disk
    /// assert!(cs.is_free(JointPos::new(1.5, 0.0)));         // pointing up, clear
    /// assert!(!cs.segment_free(JointPos::new(1.5, 0.0), JointPos::new(-1.5, 0.0)));
    /// assert!(cs.segment_free(JointPos::new(1.5, 0.0), JointPos::new(2.5, -1.0)));
    /// ```
    pub fn build(arm: &Arm, obstacles: &Obstacles, params: &CSpaceParams) -> Result<CSpace> {
        params.validate()?;
        let limits = *arm.limits();
        let step = params.resolution_rad;
        let n1 = Grid::cells_for(limits.hi.q1 - limits.lo.q1, step);
        let n2 = Grid::cells_for(limits.hi.q2 - limits.lo.q2, step);
        if n1 * n2 > MAX_CELLS as f64 {
            return Err(Error::Param {
                field: "resolution_deg",
                value: Some(step.to_degrees()),
                problem: format!("would need {n1} × {n2} cells, more than {MAX_CELLS}"),
            });
        }
        let mut grid = Grid::all_free(limits, step, [n1 as usize, n2 as usize]);
        let growth =
            if params.certified { Growth::certified(arm, step, params.link_body) } else { Growth::default() };
        block_joint_boxes(&mut grid, obstacles, params.certified);
        let m = params.margin_m;
        match params.collision {
            CollisionMode::FullLink => {
                let [l1, l2] = *arm.links();
                sweep_build(
                    &mut grid,
                    arm,
                    obstacles,
                    Some((&Body::link(l1.body(), params.link_body), m + growth.link1_m)),
                    &Body::link(l2.body(), params.link_body),
                    m + growth.link2_m,
                );
            }
            CollisionMode::Tip => {
                sweep_build(&mut grid, arm, obstacles, None, &Body::point(arm.a2()), m + growth.tip_m);
            }
            CollisionMode::TipIk => tip_ik_build(&mut grid, arm, obstacles, m, params.workspace_cell_m)?,
        }
        grid.finish();
        let fingerprint = fingerprint(arm, obstacles, params);
        let checker = Checker::with_link_body(arm, obstacles, params.link_body);
        Ok(CSpace {
            grid,
            params: *params,
            growth,
            fingerprint,
            checker,
            regions: OnceLock::new(),
            band_regions: OnceLock::new(),
            cell_classes: CellClasses::new(n1 as usize * n2 as usize),
        })
    }

    /// True when `q` is inside the joint limits and its cell is free. With a certified build this
    /// guarantees that `q` itself is collision-free.
    #[inline]
    pub fn is_free(&self, q: JointPos) -> bool {
        self.grid.cell_of(q).is_some_and(|[i, j]| self.grid.is_free_cell(i, j))
    }

    /// The free cells as bits, row by row: row `i` is `words[i·w .. (i + 1)·w]` with `w` the
    /// second value, cell `(i, j)` bit `j % 64` of its word `j / 64` (set when free; the bits past
    /// the last column are clear). For searches that scan runs of cells a word at a time.
    pub fn free_bits_by_row(&self) -> (&[u64], usize) {
        self.grid.row_words()
    }

    /// The same bits column by column: column `j` is `words[j·w .. (j + 1)·w]`, cell `(i, j)` bit
    /// `i % 64` of its word `i / 64`.
    pub fn free_bits_by_column(&self) -> (&[u64], usize) {
        self.grid.column_words()
    }

    /// True when cell `(i, j)` exists and is free.
    #[inline]
    pub fn is_free_cell(&self, i: usize, j: usize) -> bool {
        i < self.grid.shape[0] && j < self.grid.shape[1] && self.grid.is_free_cell(i, j)
    }

    /// True when both ends are inside the joint limits and every cell the straight segment
    /// `a`–`b` touches (closed supercover, corners included) is free.
    #[inline]
    pub fn segment_free(&self, a: JointPos, b: JointPos) -> bool {
        self.grid.segment_free(a, b)
    }

    /// The cells per joint whose centres lie inside the joint limits, `[m1, m2]`: the grid's last
    /// cell centre passes the upper limit when the resolution does not divide the span (e.g. 118
    /// cells at 3° over ±175°, the last centred at 176°). The other cells are used at their
    /// centres clamped to the limits ([`CSpace::point`]).
    pub fn usable_cells(&self) -> [usize; 2] {
        let [n1, n2] = self.grid.shape;
        let hi = self.grid.limits.hi;
        let count = |n: usize, at: &dyn Fn(usize) -> f64, hi: f64| {
            (0..n).rev().find(|&i| at(i) <= hi).map_or(0, |i| i + 1)
        };
        [count(n1, &|i| self.center(i, 0).q1, hi.q1), count(n2, &|j| self.center(0, j).q2, hi.q2)]
    }

    /// The centre of cell `(i, j)` clamped to the upper joint limits: the cell's point in the
    /// graph of [`CSpace::region`] and of the grid planner.
    #[inline]
    pub fn point(&self, i: usize, j: usize) -> JointPos {
        let (q, hi) = (self.center(i, j), self.grid.limits.hi);
        JointPos::new(q.q1.min(hi.q1), q.q2.min(hi.q2))
    }

    /// The free region of cell `(i, j)`: a label shared by exactly the free cells connected to it
    /// through 8-neighbour moves that [`CSpace::segment_free`] accepts between their points
    /// ([`CSpace::point`]); inside the usable cells that is an axis move between two free cells,
    /// or a diagonal whose two side cells are free too (the closed supercover through the shared
    /// corner). `None` for a blocked or missing cell. Labelled once per C-space, on first use
    /// (union–find over the runs of free cells of each row, then the few cells beyond the
    /// usable ones one by one); labels are dense from 1 in row-major order of
    /// first appearance.
    ///
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// // a joint-space wall across all of q2 splits the grid in two
    /// let specs = [ObstacleSpec::JointBox { name: None, min_rad: [-0.1, -3.2], max_rad: [0.1, 3.2] }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let cell = |q| { let [i, j] = cs.cell_of(q).unwrap(); cs.region(i, j) };
    /// let (a, b, c) = (JointPos::new(-1.0, 0.0), JointPos::new(1.0, 0.0), JointPos::new(2.0, 2.0));
    /// assert!(cell(a).is_some() && cell(a) != cell(b) && cell(b) == cell(c));
    /// assert_eq!(cell(JointPos::new(0.0, 0.0)), None);
    /// ```
    pub fn region(&self, i: usize, j: usize) -> Option<u32> {
        let [n1, n2] = self.grid.shape;
        if i >= n1 || j >= n2 {
            return None;
        }
        let labels = self.regions.get_or_init(|| self.label_regions());
        let l = labels[i * n2 + j];
        (l != 0).then_some(l)
    }

    /// True when cell `(i, j)` belongs to the band: blocked on the grid, but its point
    /// ([`CSpace::point`]) keeps [`BAND_CLEARANCE_M`] (plus the margin) from every obstacle by the
    /// exact geometry of the build's collision bodies, and lies in no joint box.
    pub fn is_band_cell(&self, i: usize, j: usize) -> bool {
        let [n1, n2] = self.grid.shape;
        i < n1 && j < n2 && !self.grid.is_free_cell(i, j) && {
            let p = self.point(i, j);
            self.segment_clear_exact(p, p, BAND_CLEARANCE_M)
        }
    }

    /// The free region of cell `(i, j)` with the band resolved: as [`CSpace::region`], over the
    /// free cells *and* the band cells ([`CSpace::is_band_cell`]), where a move between two free
    /// cells is the grid's ([`CSpace::segment_free`]) and any other move between two such cells
    /// joins them when the exact continuous check keeps it [`BAND_CLEARANCE_M`] clear
    /// ([`CSpace::segment_clear_exact`]). Two configurations in different band regions have no
    /// path through free and band cells at this resolution with that clearance. Labelled once
    /// per C-space on first use, from the free cells outwards (only the band around the free
    /// space is ever tested exactly); `None` for a cell that is neither free nor band.
    ///
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// // two joint boxes leave a gap of 1.2 cells across q1 = 0: closed on the certified grid,
    /// // open through the band
    /// let d = 2f64.to_radians();
    /// let specs = [
    ///     ObstacleSpec::JointBox { name: None, min_rad: [-0.1, -3.2], max_rad: [0.1, 0.0] },
    ///     ObstacleSpec::JointBox { name: None, min_rad: [-0.1, 1.2 * d], max_rad: [0.1, 3.2] },
    /// ];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let params = CSpaceParams { resolution_rad: d, ..Default::default() };
    /// let cs = CSpace::build(&arm, &obstacles, &params).unwrap();
    /// let at = |q| { let [i, j] = cs.cell_of(q).unwrap(); (cs.region(i, j), cs.band_region(i, j)) };
    /// let (a, b) = (at(JointPos::new(-1.0, 0.0)), at(JointPos::new(1.0, 0.0)));
    /// assert!(a.0 != b.0 && a.1.is_some() && a.1 == b.1);
    /// ```
    pub fn band_region(&self, i: usize, j: usize) -> Option<u32> {
        let [n1, n2] = self.grid.shape;
        if i >= n1 || j >= n2 {
            return None;
        }
        let labels = self.band_regions.get_or_init(|| self.label_band_regions());
        let l = labels[i * n2 + j];
        (l != 0).then_some(l)
    }

    /// The squares of the blocked cells, resolved on demand for one search (`band.rs`): each
    /// free everywhere, or keeping less than [`BAND_CLEARANCE_M`] clear everywhere. Its
    /// cell-size answers and resolved squares are kept in the C-space for the next search.
    pub fn band_resolver(&self) -> BandResolver<'_> {
        BandResolver::new(self)
    }

    pub(crate) fn cell_classes(&self) -> &CellClasses {
        &self.cell_classes
    }

    fn label_band_regions(&self) -> Vec<u32> {
        let [n1, n2] = self.grid.shape;
        let n = n1 * n2;
        let free = |c: usize| self.grid.is_free_cell(c / n2, c % n2);
        // 0 unknown, 1 free, 2 band, 3 neither
        let mut kind = vec![0u8; n];
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                parent[x as usize] = parent[parent[x as usize] as usize];
                x = parent[x as usize];
            }
            x
        }
        // the free cells are joined as in `region`
        for (c, k) in kind.iter_mut().enumerate() {
            if free(c) {
                *k = 1;
            }
        }
        let mut first_of = vec![u32::MAX; n + 1];
        for c in 0..n {
            if let Some(r) = (kind[c] == 1).then(|| self.region(c / n2, c % n2)).flatten() {
                let f = &mut first_of[r as usize];
                if *f == u32::MAX {
                    *f = c as u32;
                } else {
                    parent[c] = *f;
                }
            }
        }
        // breadth-first from every free cell into the band: each blocked neighbour is tested
        // once; a move touching a band cell is checked exactly
        let mut queue: std::collections::VecDeque<usize> = (0..n).filter(|&c| kind[c] == 1).collect();
        while let Some(c) = queue.pop_front() {
            let (i, j) = (c / n2, c % n2);
            for a in i.saturating_sub(1)..=(i + 1).min(n1 - 1) {
                for b in j.saturating_sub(1)..=(j + 1).min(n2 - 1) {
                    let d = a * n2 + b;
                    if d == c || (kind[c] == 1 && kind[d] == 1) {
                        continue; // free–free moves are the grid's, already joined
                    }
                    if kind[d] == 0 {
                        kind[d] = if self.is_band_cell(a, b) { 2 } else { 3 };
                        if kind[d] == 2 {
                            queue.push_back(d);
                        }
                    }
                    if kind[d] == 3 {
                        continue;
                    }
                    let (rc, rd) = (find(&mut parent, c as u32), find(&mut parent, d as u32));
                    if rc != rd
                        && self.segment_clear_exact(self.point(i, j), self.point(a, b), BAND_CLEARANCE_M)
                    {
                        let (lo, hi) = if rc < rd { (rc, rd) } else { (rd, rc) };
                        parent[hi as usize] = lo;
                    }
                }
            }
        }
        let mut labels = vec![0u32; n];
        let mut of_root = vec![0u32; n];
        let mut next = 0u32;
        for (c, label) in labels.iter_mut().enumerate() {
            if kind[c] == 1 || kind[c] == 2 {
                let r = find(&mut parent, c as u32) as usize;
                if of_root[r] == 0 {
                    next += 1;
                    of_root[r] = next;
                }
                *label = of_root[r];
            }
        }
        labels
    }

    /// The labels of [`CSpace::region`], from the runs of free cells of each row. Inside the
    /// usable cells a diagonal move joins two cells only when both side cells are free, and then
    /// the axis moves through a side cell join them already, so the regions there are the
    /// 4-connected components of the free cells: runs of free cells in a row, joined to the runs
    /// of the next row they overlap (a union–find over runs, a few thousand, not over cells).
    /// The few cells beyond the usable ones (centres past the upper limits) are joined cell by
    /// cell with the grid's segment check, as every move that touches one.
    fn label_regions(&self) -> Vec<u32> {
        let [n1, n2] = self.grid.shape;
        let [m1, m2] = self.usable_cells();
        let (words, w) = self.grid.row_words();
        let free = |i: usize, j: usize| self.grid.is_free_cell(i, j);
        // the free runs `[from, to)` of columns `< m2` of each row `< m1`, row-major
        let mut runs: Vec<(u32, u32)> = Vec::new();
        let mut row_start = vec![0usize; n1 + 1];
        for (i, start) in row_start.iter_mut().enumerate().take(n1) {
            *start = runs.len();
            if i >= m1 {
                continue;
            }
            let row = &words[i * w..(i + 1) * w];
            // the first column `>= j` (and `< m2`) whose bit is `want`, else `m2`
            let next = |mut j: usize, want: bool| {
                while j < m2 {
                    let word = if want { row[j / 64] } else { !row[j / 64] } >> (j % 64);
                    if word != 0 {
                        return (j + word.trailing_zeros() as usize).min(m2);
                    }
                    j = (j / 64 + 1) * 64;
                }
                m2
            };
            let mut j = next(0, true);
            while j < m2 {
                let e = next(j, false);
                runs.push((j as u32, e as u32));
                j = next(e, true);
            }
        }
        row_start[n1] = runs.len();
        // the cells beyond the usable ones, after the runs
        let special: Vec<usize> = (0..n1)
            .flat_map(|i| (if i >= m1 { 0 } else { m2 }..n2).map(move |j| (i, j)))
            .filter(|&(i, j)| free(i, j))
            .map(|(i, j)| i * n2 + j)
            .collect();
        let mut parent: Vec<u32> = (0..(runs.len() + special.len()) as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                parent[x as usize] = parent[parent[x as usize] as usize];
                x = parent[x as usize];
            }
            x
        }
        fn union(parent: &mut [u32], a: u32, b: u32) {
            let (ra, rb) = (find(parent, a), find(parent, b));
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        }
        // runs of rows i and i + 1 that overlap
        for i in 0..m1.saturating_sub(1).min(n1) {
            let (mut x, mut y) = (row_start[i], row_start[i + 1]);
            let (xe, ye) = (row_start[i + 1], row_start[i + 2]);
            while x < xe && y < ye {
                let (a, b) = (runs[x], runs[y]);
                if a.0 < b.1 && b.0 < a.1 {
                    union(&mut parent, x as u32, y as u32);
                }
                if a.1 <= b.1 {
                    x += 1;
                } else {
                    y += 1;
                }
            }
        }
        // the node of a free cell: its run, or its place among the special cells
        let node = |c: usize| -> u32 {
            let (i, j) = (c / n2, c % n2);
            if i < m1 && j < m2 {
                let rs = &runs[row_start[i]..row_start[i + 1]];
                let k = rs.partition_point(|r| r.1 as usize <= j);
                (row_start[i] + k) as u32
            } else {
                (runs.len() + special.binary_search(&c).expect("a special cell")) as u32
            }
        };
        for &c in &special {
            let (i, j) = (c / n2, c % n2);
            for a in i.saturating_sub(1)..=(i + 1).min(n1 - 1) {
                for b in j.saturating_sub(1)..=(j + 1).min(n2 - 1) {
                    let d = a * n2 + b;
                    if d == c || !free(a, b) {
                        continue;
                    }
                    // as the cell-by-cell labelling asks it: from the earlier cell
                    let (lo, hi) = (c.min(d), c.max(d));
                    if self.grid.segment_free(self.point(lo / n2, lo % n2), self.point(hi / n2, hi % n2)) {
                        union(&mut parent, node(c), node(d));
                    }
                }
            }
        }
        // dense labels from 1, in row-major order of first appearance
        let mut labels = vec![0u32; n1 * n2];
        let mut of_root = vec![0u32; parent.len()];
        let mut next_label = 0u32;
        let mut label_of = |x: u32, parent: &mut Vec<u32>| {
            let r = find(parent, x) as usize;
            if of_root[r] == 0 {
                next_label += 1;
                of_root[r] = next_label;
            }
            of_root[r]
        };
        let mut sp = 0;
        for i in 0..n1 {
            for (k, &(from, to)) in runs[row_start[i]..row_start[i + 1]].iter().enumerate() {
                let l = label_of((row_start[i] + k) as u32, &mut parent);
                labels[i * n2 + from as usize..i * n2 + to as usize].fill(l);
            }
            while sp < special.len() && special[sp] / n2 == i {
                labels[special[sp]] = label_of((runs.len() + sp) as u32, &mut parent);
                sp += 1;
            }
        }
        labels
    }

    /// The labels of [`CSpace::region`] cell by cell (union–find over every free cell and its
    /// forward neighbours): the reference of the run-based labelling.
    #[cfg(test)]
    fn label_regions_by_cells(&self) -> Vec<u32> {
        let [n1, n2] = self.grid.shape;
        let [m1, m2] = self.usable_cells();
        let free = |i: usize, j: usize| self.grid.is_free_cell(i, j);
        let mut parent: Vec<u32> = (0..(n1 * n2) as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                parent[x as usize] = parent[parent[x as usize] as usize];
                x = parent[x as usize];
            }
            x
        }
        let union = |parent: &mut Vec<u32>, a: usize, b: usize| {
            let (ra, rb) = (find(parent, a as u32), find(parent, b as u32));
            if ra != rb {
                let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
                parent[hi as usize] = lo;
            }
        };
        for i in 0..n1 {
            for j in 0..n2 {
                if !free(i, j) {
                    continue;
                }
                let c = i * n2 + j;
                // the forward neighbours: (i, j+1), (i+1, j-1), (i+1, j), (i+1, j+1)
                let try_join = |a: usize, b: usize, parent: &mut Vec<u32>| {
                    if a >= n1 || b >= n2 || !free(a, b) {
                        return;
                    }
                    let joined = if a.max(i) + 1 > m1 || b.max(j) + 1 > m2 {
                        self.grid.segment_free(self.point(i, j), self.point(a, b))
                    } else if a != i && b != j {
                        free(a, j) && free(i, b)
                    } else {
                        true
                    };
                    if joined {
                        union(parent, c, a * n2 + b);
                    }
                };
                try_join(i, j + 1, &mut parent);
                if j > 0 {
                    try_join(i + 1, j - 1, &mut parent);
                }
                try_join(i + 1, j, &mut parent);
                try_join(i + 1, j + 1, &mut parent);
            }
        }
        let mut labels = vec![0u32; n1 * n2];
        let mut next = 0u32;
        let mut of_root = vec![0u32; n1 * n2];
        for (c, label) in labels.iter_mut().enumerate() {
            if !free(c / n2, c % n2) {
                continue;
            }
            let r = find(&mut parent, c as u32) as usize;
            if of_root[r] == 0 {
                next += 1;
                of_root[r] = next;
            }
            *label = of_root[r];
        }
        labels
    }

    /// The cell containing `q` (nearest centre), or `None` beyond the joint limits or for NaN.
    pub fn cell_of(&self, q: JointPos) -> Option<[usize; 2]> {
        self.grid.cell_of(q)
    }

    /// The centre of cell `(i, j)`: `(lo1 + iΔ, lo2 + jΔ)`.
    pub fn center(&self, i: usize, j: usize) -> JointPos {
        self.grid.center(i, j)
    }

    /// `[n1, n2]`: rows ↔ q1, columns ↔ q2.
    pub fn shape(&self) -> [usize; 2] {
        self.grid.shape
    }

    /// The grid step Δ, radians.
    pub fn resolution_rad(&self) -> f64 {
        self.grid.step
    }

    /// The joint limits the grid spans.
    pub fn limits(&self) -> &JointLimits {
        &self.grid.limits
    }

    /// The parameters of the build.
    pub fn params(&self) -> &CSpaceParams {
        &self.params
    }

    /// The growth a certified build applied (zeros when not certified).
    pub fn growth(&self) -> Growth {
        self.growth
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.grid.free_count()
    }

    /// Free cells over all cells.
    pub fn free_fraction(&self) -> f64 {
        let [n1, n2] = self.grid.shape;
        self.grid.free_count() as f64 / (n1 * n2) as f64
    }

    /// The grid as row-major bytes, 1 free, 0 obstacle, `shape()[0]` rows (q1) of `shape()[1]`
    /// (q2): the content of `cspace.npy`.
    pub fn to_u8(&self) -> Vec<u8> {
        self.grid.to_u8()
    }

    /// A stable 64-bit fingerprint (FNV-1a) of what the grid depends on: the arm's collision
    /// geometry and joint limits, collision mode, link body shape, certified, resolution, margin, workspace cell
    /// size and every validated obstacle's inputs (names excluded; an image by its occupancy
    /// bits and placement, not its path). The same on every run and platform.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// The exact checker on the same arm and obstacles.
    pub fn checker(&self) -> &Checker {
        &self.checker
    }

    /// Which link hits which obstacle at `q`, with the build's margin (exact geometry, not the
    /// grid); empty when `q` is collision-free.
    pub fn explain(&self, q: JointPos) -> Vec<Contact> {
        self.checker.contacts(q, self.params.margin_m)
    }

    pub(crate) fn bodies(&self) -> Bodies {
        match self.params.collision {
            CollisionMode::FullLink => Bodies::Links,
            CollisionMode::Tip | CollisionMode::TipIk => Bodies::Tip,
        }
    }

    /// What collides at `q` by the exact geometry of the build's collision bodies (both links for
    /// `full-link`, the tip for `tip` and `tip-ik`), with the margin, and every joint box
    /// containing `q`; by obstacle, then part. Empty exactly when [`CSpace::is_free_exact`] holds
    /// for a `q` inside the limits.
    pub fn contacts_exact(&self, q: JointPos) -> Vec<Contact> {
        let m = self.params.margin_m;
        match self.bodies() {
            Bodies::Links => self.checker.contacts(q, m),
            Bodies::Tip => {
                let mut c = self.checker.tip_contacts(q, m);
                c.extend(self.checker.box_contacts(q));
                c.sort_by_key(|c| (c.obstacle, c.part));
                c
            }
        }
    }

    /// The exact point check: `q` is inside the joint limits, lies in no joint box, and the
    /// collision bodies of the build's mode (both links for `full-link`, the tip for `tip` and
    /// `tip-ik`) are farther than the margin from every workspace obstacle. Independent of the
    /// grid and of its cell: a configuration 0.5 mm from an obstacle in a blocked cell is free.
    ///
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// // link 1 pointing up (q1 = π/2) has its right edge at x = 0.05: a disk 1 mm to the right
    /// let specs = [ObstacleSpec::Circle { name: None, center_m: [0.081, 0.3], radius_m: 0.03 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let q = JointPos::new(std::f64::consts::FRAC_PI_2, 0.0);
    /// assert!(cs.is_free_exact(q) && !cs.is_free(q)); // free, but inside the grid's safety bound
    /// ```
    pub fn is_free_exact(&self, q: JointPos) -> bool {
        self.grid.limits.contains(q)
            && exact::point_free(&self.checker, self.bodies(), self.params.margin_m, q)
    }

    /// The exact continuous segment check (see `exact.rs`): true only if every configuration of
    /// the closed segment `a`–`b` is inside the limits and collision-free with the margin, by the
    /// exact geometry of the build's collision bodies, with the tolerance
    /// [`EXACT_EPS_M`](crate::EXACT_EPS_M) = 1 µm: *free* means every configuration keeps at
    /// least `margin + ε/2` from every obstacle and lies in no joint box; a configuration within
    /// `margin + ε` counts as a collision. It does not sample: conservative advancement with the
    /// exact distances and the per-radian motion bound of the certified growth. Independent of
    /// the grid (and of `certified`).
    ///
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::Circle { name: None, center_m: [0.6, 0.0], radius_m: 0.05 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// assert!(!cs.segment_free_exact(JointPos::new(1.5, 0.0), JointPos::new(-1.5, 0.0)));
    /// assert!(cs.segment_free_exact(JointPos::new(1.5, 0.0), JointPos::new(2.5, -1.0)));
    /// ```
    pub fn segment_free_exact(&self, a: JointPos, b: JointPos) -> bool {
        self.segment_clear_exact(a, b, 0.0)
    }

    /// True when the grid's own checks prove configurations and segments collision-free: a
    /// certified build of the `full-link` or `tip` mode (the `tip-ik` transform and
    /// centre-tested cells prove nothing between samples).
    pub fn grid_certifies(&self) -> bool {
        self.params.certified && self.params.collision != CollisionMode::TipIk
    }

    /// As [`CSpace::segment_free_exact`] with `clearance_m` (≥ 0) added to the margin: every
    /// configuration keeps at least `margin + clearance + ε/2` from every obstacle.
    pub fn segment_clear_exact(&self, a: JointPos, b: JointPos, clearance_m: f64) -> bool {
        let lim = &self.grid.limits;
        let need = self.params.margin_m + clearance_m;
        // breadth-first from the middle: a colliding segment is refused after a few evaluations
        lim.contains(a) && lim.contains(b) && exact::covered(&self.checker, self.bodies(), need, a, b)
    }

    /// Where the exact segment check of [`CSpace::segment_free_exact`] first stops along
    /// `a → b`, with what is there; `None` when the segment is free. A segment with an end beyond
    /// the joint limits stops at that end (`t = 0` or `1`) with no contacts.
    ///
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles, Part};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::Circle { name: None, center_m: [0.6, 0.0], radius_m: 0.05 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let c = cs.segment_contact_exact(JointPos::new(1.5, 0.0), JointPos::new(-1.5, 0.0)).unwrap();
    /// assert!(c.t > 0.0 && c.t < 0.5);           // on the way down, before q1 = 0
    /// assert_eq!(c.contacts[0].part, Part::Link2);
    /// ```
    pub fn segment_contact_exact(&self, a: JointPos, b: JointPos) -> Option<SegmentContact> {
        let lim = &self.grid.limits;
        for (t, q) in [(0.0, a), (1.0, b)] {
            if !lim.contains(q) {
                return Some(SegmentContact { t, at: q, contacts: Vec::new(), budget: false });
            }
        }
        let need = self.params.margin_m;
        let stop = exact::advance(&self.checker, self.bodies(), need, a, b).err()?;
        let budget = matches!(stop, Stop::Budget(_));
        // a stop within ε of the margin: the true contact (within the margin itself) usually
        // follows within a few ε of travel; report it when there is one
        let t =
            if budget { stop.t() } else { exact::refine(&self.checker, self.bodies(), need, a, b, stop.t()) };
        let at = twolink_kin::interpolate(a, b, t);
        let mut contacts = self.contacts_exact(at);
        if contacts.is_empty() && !budget {
            contacts = exact::contacts_at(&self.checker, self.bodies(), need, at);
        }
        // a box entered within rounding of where `at` is (or a face crossed within the box
        // tolerance) is named even when `at` itself tests outside it
        if let Stop::Box(_, i) = stop {
            let c = self.checker.box_contact(i);
            if !contacts.iter().any(|k| k.obstacle == c.obstacle) {
                contacts.push(c);
                contacts.sort_by_key(|c| (c.obstacle, c.part));
            }
        }
        Some(SegmentContact { t, at, contacts, budget })
    }
}

fn block_joint_boxes(grid: &mut Grid, obstacles: &Obstacles, certified: bool) {
    let (lo, step, [n1, n2]) = (grid.lo, grid.step, grid.shape);
    // certified: every cell whose closed square meets the box; otherwise cells whose centre is in it
    // and, in cell units, the exact segment check's box tolerance and a little for the division
    let widen = if certified { 0.5 } else { 0.0 } + exact::JOINT_BOX_EPS_RAD / step + 1e-9;
    let range = |min: f64, max: f64, lo: f64, n: usize| {
        let a = ((min - lo) / step - widen).ceil().max(0.0);
        let b = ((max - lo) / step + widen).floor().min(n as f64 - 1.0);
        (a <= b).then_some((a as usize, b as usize))
    };
    for o in obstacles.iter() {
        if let Geometry::JointBox { min, max } = o.geometry()
            && let (Some((i0, i1)), Some((j0, j1))) =
                (range(min.q1, max.q1, lo.q1, n1), range(min.q2, max.q2, lo.q2, n2))
        {
            for i in i0..=i1 {
                grid.block_run(i, j0, j1);
            }
        }
    }
}

/// The workspace pieces, grouped per obstacle with the obstacle's bounding circle.
fn pieces(obstacles: &Obstacles) -> Vec<((Point2, f64), Vec<Piece>)> {
    obstacles
        .iter()
        .filter_map(|o| {
            let bounds = o.bounding_circle()?;
            let pieces = match o.geometry() {
                Geometry::Circle { center, radius_m } => vec![Piece::Disk { c: *center, r: *radius_m }],
                Geometry::Region { pieces } => pieces.iter().map(Piece::convex).collect(),
                Geometry::JointBox { .. } => return None,
            };
            Some((bounds, pieces))
        })
        .collect()
}

/// Calls `f(j0, j1)` for each run of cell centres `lo + jΔ` (`j < n`) that lie in the arc of
/// angles `arc − offset` (taken modulo 2π).
fn for_each_run(arc: Arc, offset: f64, lo: f64, step: f64, n: usize, mut f: impl FnMut(usize, usize)) {
    let (s, e) = (arc.0 - offset, arc.1 - offset);
    let (c_min, c_max) = (lo, lo + (n - 1) as f64 * step);
    let (k0, k1) = (((c_min - e) / TAU).ceil() as i64, ((c_max - s) / TAU).floor() as i64);
    for k in k0..=k1 {
        let shift = k as f64 * TAU;
        let j0 = ((s + shift - lo) / step - 1e-9).ceil().max(0.0);
        let j1 = ((e + shift - lo) / step + 1e-9).floor().min(n as f64 - 1.0);
        if j0 <= j1 {
            f(j0 as usize, j1 as usize);
        }
    }
}

/// The sweep builders (`full-link` with `link1 = Some`, `tip` with `None`).
fn sweep_build(
    grid: &mut Grid,
    arm: &Arm,
    obstacles: &Obstacles,
    link1: Option<(&Body, f64)>,
    body2: &Body,
    m2: f64,
) {
    let groups = pieces(obstacles);
    let mut sweeper = Sweeper::default();
    let mut arcs: Vec<Arc> = Vec::new();
    let (lo, step, [n1, n2]) = (grid.lo, grid.step, grid.shape);
    let mut row_blocked = vec![false; n1];
    if let Some((body1, m1)) = link1 {
        for ((bc, br), pieces) in &groups {
            if bc.coords.norm() - br > body1.extent() + m1 {
                continue;
            }
            for p in pieces {
                sweeper.arcs(Point2::origin(), body1, p, m1, &mut arcs);
            }
        }
        for &a in &arcs {
            for_each_run(a, 0.0, lo.q1, step, n1, |i0, i1| row_blocked[i0..=i1].fill(true));
        }
    }
    for (i, &blocked) in row_blocked.iter().enumerate() {
        if blocked {
            grid.block_row(i);
            continue;
        }
        let q1 = lo.q1 + i as f64 * step;
        let elbow = arm.elbow(JointPos::new(q1, 0.0));
        arcs.clear();
        for ((bc, br), pieces) in &groups {
            if (bc - elbow).norm() - br > body2.extent() + m2 {
                continue;
            }
            for p in pieces {
                sweeper.arcs(elbow, body2, p, m2, &mut arcs);
            }
        }
        for &a in &arcs {
            for_each_run(a, q1, lo.q2, step, n2, |j0, j1| grid.block_run(i, j0, j1));
        }
    }
}

/// The thesis' transform: obstacle cells of the workspace grid → IK → C-space cells.
fn tip_ik_build(grid: &mut Grid, arm: &Arm, obstacles: &Obstacles, margin_m: f64, cell_m: f64) -> Result<()> {
    let ws = WorkspaceGrid::build(arm, obstacles, margin_m, cell_m)?;
    for (_, _, p) in ws.obstacle_cells() {
        let Ok(sols) = arm.ik(p) else { continue };
        for q in sols.to_vec() {
            if let Some([i, j]) = grid.cell_of(q) {
                grid.block_cell(i, j);
            }
        }
    }
    Ok(())
}

fn fingerprint(arm: &Arm, obstacles: &Obstacles, p: &CSpaceParams) -> u64 {
    let mut h = Fnv64::new();
    h.write_str("twolink-cspace/grid/1");
    for l in arm.links() {
        for v in [l.length_m, l.width_m, l.overhang_m] {
            h.write_f64(v);
        }
    }
    let lim = arm.limits();
    for v in [lim.lo.q1, lim.hi.q1, lim.lo.q2, lim.hi.q2] {
        h.write_f64(v);
    }
    h.write_str(p.collision.as_str());
    h.write_str(p.link_body.as_str());
    h.write_u64(u64::from(p.certified));
    for v in [p.resolution_rad, p.margin_m, p.workspace_cell_m] {
        h.write_f64(v);
    }
    h.write_u64(obstacles.len() as u64);
    for o in obstacles.iter() {
        h.write_u64(o.canon());
    }
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ObstacleSpec, Obstacles};
    use twolink_kin::Arm;

    /// The run-based labels equal the cell-by-cell union–find's, label for label, on random
    /// scenes at resolutions that leave cells beyond the usable ones (3°, 4°) and that do not
    /// (1°), with joint boxes that split the grid.
    #[test]
    fn run_labels_equal_the_cell_by_cell_labels() {
        let arm = Arm::sim();
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut unit = move || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut regions, mut clamped) = (0, 0);
        for scene in 0..12 {
            let mut specs = Vec::new();
            for _ in 0..(2 + scene % 5) {
                let (x, y) = (unit() * 1.6 - 0.8, unit() * 1.6 - 0.8);
                if unit() < 0.5 {
                    specs.push(ObstacleSpec::Circle {
                        name: None,
                        center_m: [x, y],
                        radius_m: 0.02 + 0.08 * unit(),
                    });
                } else {
                    let size = [0.05 + 0.2 * unit(), 0.05 + 0.2 * unit()];
                    specs.push(ObstacleSpec::Rect {
                        name: None,
                        center_m: [x, y],
                        size_m: size,
                        angle_deg: 90.0 * unit(),
                    });
                }
            }
            if scene % 3 == 0 {
                let q1 = unit() * 4.0 - 2.0;
                specs.push(ObstacleSpec::JointBox {
                    name: None,
                    min_rad: [q1, -3.2],
                    max_rad: [q1 + 0.1, 3.2],
                });
            }
            let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
            let deg = [1.0, 3.0, 4.0][scene % 3];
            let params = CSpaceParams { resolution_rad: f64::to_radians(deg), ..Default::default() };
            let cs = CSpace::build(&arm, &obstacles, &params).unwrap();
            clamped += usize::from(cs.usable_cells() != cs.shape());
            let (runs, cells) = (cs.label_regions(), cs.label_regions_by_cells());
            assert_eq!(runs, cells, "scene {scene} at {deg}°");
            regions += cells.iter().max().copied().unwrap_or(0);
        }
        assert!(regions > 24, "the scenes have several regions each: {regions}");
        assert_eq!(clamped, 8, "the 3° and 4° grids have cells beyond the usable ones");
    }
}
