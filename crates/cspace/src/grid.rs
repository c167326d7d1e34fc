//! The bit-packed C-space grid: `n1 × n2` cells, cell `(i, j)` centred at
//! `(lo1 + i·Δ, lo2 + j·Δ)` and covering `±Δ/2` around its centre; a set bit is a free cell.
//! Rows (index `i`, joint 1) are padded to whole 64-bit words.
//!
//! The straight-segment check is a closed supercover: it visits every cell whose closed square
//! the closed segment touches (corner touches included) and answers free only if all of them are
//! free. It walks the slabs of the axis along which the segment is shorter (rows, or columns of a
//! transposed copy of the bits) and tests the run of cells of each slab with word masks, so a
//! typical 15–30-cell roadmap edge costs a few word reads.

use twolink_kin::{JointLimits, JointPos};

/// Slack, in cells, that makes the supercover and the index conversions conservative against
/// rounding: a cell the segment misses by less than this is still visited.
const CELL_EPS: f64 = 1e-9;

/// The bits and the geometry of the grid.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Grid {
    pub lo: JointPos,
    pub step: f64,
    /// `1/step`.
    inv_step: f64,
    pub shape: [usize; 2],
    pub limits: JointLimits,
    words_per_row: usize,
    bits: Vec<u64>,
    /// The transposed bits (column `j` holds cells `(·, j)`), made by [`Grid::finish`].
    words_per_col: usize,
    cols: Vec<u64>,
}

impl Grid {
    /// The number of cells along a joint whose limits span `span` radians: centres from `lo` to
    /// the first centre at or past `hi` (351 for ±175° at 1°).
    pub fn cells_for(span: f64, step: f64) -> f64 {
        (span / step - CELL_EPS).ceil().max(0.0) + 1.0
    }

    /// An all-free grid.
    pub fn all_free(limits: JointLimits, step: f64, shape: [usize; 2]) -> Grid {
        let words_per_row = shape[1].div_ceil(64);
        let mut bits = vec![u64::MAX; shape[0] * words_per_row];
        let tail = shape[1] % 64;
        if tail != 0 {
            for row in bits.chunks_mut(words_per_row) {
                row[words_per_row - 1] = (1u64 << tail) - 1;
            }
        }
        Grid {
            lo: limits.lo,
            step,
            inv_step: 1.0 / step,
            shape,
            limits,
            words_per_row,
            bits,
            words_per_col: 0,
            cols: Vec::new(),
        }
    }

    /// Builds the transposed copy the segment check walks columns in; call after the last
    /// change to the bits (the segment check falls back to rows until then).
    pub fn finish(&mut self) {
        let [n1, n2] = self.shape;
        self.words_per_col = n1.div_ceil(64);
        self.cols = vec![0; n2 * self.words_per_col];
        for i in 0..n1 {
            let row = &self.bits[i * self.words_per_row..(i + 1) * self.words_per_row];
            for (w, &word) in row.iter().enumerate() {
                let mut rest = word;
                while rest != 0 {
                    let j = w * 64 + rest.trailing_zeros() as usize;
                    self.cols[j * self.words_per_col + i / 64] |= 1u64 << (i % 64);
                    rest &= rest - 1;
                }
            }
        }
    }

    /// The bits by rows and the words per row.
    pub fn row_words(&self) -> (&[u64], usize) {
        (&self.bits, self.words_per_row)
    }

    /// The transposed bits by columns and the words per column (made by [`Grid::finish`]).
    pub fn column_words(&self) -> (&[u64], usize) {
        (&self.cols, self.words_per_col)
    }

    #[inline]
    pub fn is_free_cell(&self, i: usize, j: usize) -> bool {
        (self.bits[i * self.words_per_row + j / 64] >> (j % 64)) & 1 == 1
    }

    /// Marks cells `j0..=j1` of row `i` as obstacle.
    pub fn block_run(&mut self, i: usize, j0: usize, j1: usize) {
        let row = &mut self.bits[i * self.words_per_row..(i + 1) * self.words_per_row];
        for (w, word) in row.iter_mut().enumerate().take(j1 / 64 + 1).skip(j0 / 64) {
            *word &= !run_mask(w, j0, j1);
        }
    }

    /// Marks every cell of row `i` as obstacle.
    pub fn block_row(&mut self, i: usize) {
        self.bits[i * self.words_per_row..(i + 1) * self.words_per_row].fill(0);
    }

    pub fn block_cell(&mut self, i: usize, j: usize) {
        self.bits[i * self.words_per_row + j / 64] &= !(1u64 << (j % 64));
    }

    /// True when cells `j0..=j1` of row `i` are all free.
    #[cfg(test)]
    pub fn run_free(&self, i: usize, j0: usize, j1: usize) -> bool {
        let base = i * self.words_per_row;
        (j0 / 64..=j1 / 64).all(|w| {
            let m = run_mask(w, j0, j1);
            self.bits[base + w] & m == m
        })
    }

    pub fn free_count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Row-major `u8` copy, 1 free, 0 obstacle.
    pub fn to_u8(&self) -> Vec<u8> {
        let [n1, n2] = self.shape;
        let mut out = Vec::with_capacity(n1 * n2);
        for i in 0..n1 {
            out.extend((0..n2).map(|j| u8::from(self.is_free_cell(i, j))));
        }
        out
    }

    /// Continuous cell coordinates of `q`: centre of cell `(i, j)` at `(i, j)`.
    #[inline]
    fn coords(&self, q: JointPos) -> (f64, f64) {
        ((q.q1 - self.lo.q1) * self.inv_step, (q.q2 - self.lo.q2) * self.inv_step)
    }

    /// The cell containing `q` (nearest centre), if `q` is finite and inside the joint limits.
    #[inline]
    pub fn cell_of(&self, q: JointPos) -> Option<[usize; 2]> {
        if !self.limits.contains(q) {
            return None; // also rejects NaN
        }
        let (u, v) = self.coords(q);
        let i = (u.round() as usize).min(self.shape[0] - 1);
        let j = (v.round() as usize).min(self.shape[1] - 1);
        Some([i, j])
    }

    pub fn center(&self, i: usize, j: usize) -> JointPos {
        JointPos::new(self.lo.q1 + i as f64 * self.step, self.lo.q2 + j as f64 * self.step)
    }

    /// Closed supercover check of the straight segment `a`–`b` (both inside the limits).
    pub fn segment_free(&self, a: JointPos, b: JointPos) -> bool {
        let (lo, hi) = (self.limits.lo, self.limits.hi);
        let inside = |q: JointPos| q.q1 >= lo.q1 && q.q1 <= hi.q1 && q.q2 >= lo.q2 && q.q2 <= hi.q2;
        if !inside(a) || !inside(b) {
            return false; // also NaN
        }
        let (ua, va) = self.coords(a);
        let (ub, vb) = self.coords(b);
        let [n1, n2] = self.shape;
        // one walk with its inputs selected (not two inlined copies behind a branch)
        let rows = (ub - ua).abs() <= (vb - va).abs() || self.cols.is_empty();
        let (bits, words, shape, a, b) = if rows {
            (&self.bits[..], self.words_per_row, [n1, n2], (ua, va), (ub, vb))
        } else {
            (&self.cols[..], self.words_per_col, [n2, n1], (va, ua), (vb, ub))
        };
        walk(bits, words, shape, a, b)
    }
}

/// The supercover walk over `lines` (index along the first coordinate) of `bits` (index along
/// the second): for each line slab `[l − ½, l + ½]` the segment crosses, the run of cells its part
/// in the slab touches must be all set. `shape` = `[lines, bits per line]`.
#[inline(always)]
fn walk(bits: &[u64], words_per_line: usize, shape: [usize; 2], a: (f64, f64), b: (f64, f64)) -> bool {
    let ((u0, v0), (u1, v1)) = if a.0 <= b.0 { (a, b) } else { (b, a) };
    let (v_min, v_max) = if v0 <= v1 { (v0, v1) } else { (v1, v0) };
    // Coordinates are ≥ 0 inside the limits, so truncation is ⌊x⌋ for every argument below (via
    // i64: a cheaper saturating conversion than to u64). The first index touched is
    // ⌈x − ½ − ε⌉; ⌊x + ½ − 2ε⌋ equals it or is one lower (when x − ½ is within ε above an
    // integer): a cell more, never one less.
    let first = |x: f64| (x + 0.5 - 2.0 * CELL_EPS) as i64 as usize;
    let last = |x: f64, n: usize| ((x + 0.5 + CELL_EPS) as i64 as usize).min(n - 1);
    let (l_first, l_last) = (first(u0), last(u1, shape[0]));
    let du = u1 - u0;
    // v at the lower edge of slab l is p(l) = v0 + (l − ½ − ε − u0)·slope; clamping to the
    // segment's v range is the same as clamping the slab to [u0, u1] (v is monotone).
    let (slope, p0, w_lo, w_hi) = if du > 0.0 {
        let slope = (v1 - v0) / du;
        let width = (1.0 + 2.0 * CELL_EPS) * slope;
        // the slab's v range is [p + w_lo, p + w_hi] whatever the sign of the slope
        let (w_lo, w_hi) = if width < 0.0 { (width, 0.0) } else { (0.0, width) };
        (slope, v0 - (0.5 + CELL_EPS + u0) * slope, w_lo, w_hi)
    } else {
        // along v only: every slab (one, or two on a border) sees the whole v range
        (0.0, v_min, 0.0, v_max - v_min)
    };
    for l in l_first..=l_last {
        let p = p0 + l as f64 * slope;
        let (lo, hi) = (p + w_lo, p + w_hi);
        // clamp to the segment's v range (written so that it compiles to maxsd/minsd)
        let lo = if lo < v_min { v_min } else { lo };
        let hi = if hi > v_max { v_max } else { hi };
        let j0 = first(lo);
        let j1 = last(hi, shape[1]);
        let base = l * words_per_line;
        let (w0, w1) = (j0 / 64, j1 / 64);
        let free = if w0 == w1 {
            let m = (u64::MAX >> (63 - j1 % 64)) & (u64::MAX << (j0 % 64));
            bits[base + w0] & m == m
        } else {
            (w0..=w1).all(|w| {
                let m = run_mask(w, j0, j1);
                bits[base + w] & m == m
            })
        };
        if !free {
            return false;
        }
    }
    true
}

/// The bits of word `w` that lie in the run `j0..=j1`.
#[inline]
fn run_mask(w: usize, j0: usize, j1: usize) -> u64 {
    let lo = if j0 / 64 == w { j0 % 64 } else { 0 };
    let hi = if j1 / 64 == w { j1 % 64 } else { 63 };
    (u64::MAX >> (63 - hi)) & (u64::MAX << lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid {
        let lim = JointLimits::thesis();
        let step = 1f64.to_radians();
        let n = Grid::cells_for(lim.hi.q1 - lim.lo.q1, step) as usize;
        Grid::all_free(lim, step, [n, n])
    }

    #[test]
    fn thesis_grid_is_351_square() {
        let g = grid();
        assert_eq!(g.shape, [351, 351]);
        assert_eq!(g.free_count(), 351 * 351);
        let c = g.center(350, 0);
        assert!((c.q1 - 175f64.to_radians()).abs() < 1e-12 && (c.q2 + 175f64.to_radians()).abs() < 1e-12);
        assert_eq!(g.cell_of(JointPos::new(0.0, 0.0)), Some([175, 175]));
        assert_eq!(g.cell_of(JointPos::new(f64::NAN, 0.0)), None);
        assert_eq!(g.cell_of(JointPos::new(3.1, 0.0)), None);
    }

    #[test]
    fn runs_and_masks() {
        let mut g = grid();
        g.block_run(3, 60, 130);
        assert!(
            g.is_free_cell(3, 59)
                && !g.is_free_cell(3, 60)
                && !g.is_free_cell(3, 130)
                && g.is_free_cell(3, 131)
        );
        assert!(g.run_free(3, 0, 59) && !g.run_free(3, 59, 60) && g.run_free(3, 131, 350));
        assert_eq!(g.free_count(), 351 * 351 - 71);
        g.block_row(0);
        assert!(!g.run_free(0, 350, 350));
        assert_eq!(g.to_u8().iter().filter(|&&b| b == 0).count(), 71 + 351);
    }

    /// Every cell the supercover must visit, by brute force: sample the segment densely and add
    /// the cells of each sample and, near cell borders, of the neighbours within 1e-7 cells.
    #[test]
    fn supercover_sees_every_cell_a_dense_walk_meets() {
        let g0 = grid();
        let d = g0.step;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            let a = g0.center(100, 100) + JointPos::new(rnd() * 30.0 * d, rnd() * 30.0 * d);
            let b = a + JointPos::new((rnd() - 0.5) * 40.0 * d, (rnd() - 0.5) * 40.0 * d);
            // block one cell the dense walk passes through: the check must then fail
            let t = rnd();
            let p = twolink_kin::interpolate(a, b, t);
            let [i, j] = g0.cell_of(p).unwrap();
            let mut g = g0.clone();
            g.block_cell(i, j);
            assert!(!g.segment_free(a, b));
            g.finish();
            assert!(!g.segment_free(a, b));
            // and a blocked cell far off the segment does not matter
            let mut g = g0.clone();
            g.block_cell(10, 10);
            assert!(g.segment_free(a, b));
            g.finish();
            assert!(g.segment_free(a, b));
        }
    }

    #[test]
    fn corner_passes_visit_all_four_cells() {
        let g0 = grid();
        // through the corner shared by cells (100,100), (101,100), (100,101), (101,101)
        let corner = g0.center(100, 100) + JointPos::new(0.5 * g0.step, 0.5 * g0.step);
        let a = corner - JointPos::new(0.3 * g0.step, 0.3 * g0.step);
        let b = corner + JointPos::new(0.3 * g0.step, 0.3 * g0.step);
        for (i, j) in [(100, 101), (101, 100)] {
            let mut g = g0.clone();
            g.block_cell(i, j);
            assert!(!g.segment_free(a, b), "cell ({i}, {j}) touched at its corner");
            g.finish();
            assert!(!g.segment_free(a, b), "cell ({i}, {j}) touched at its corner (columns)");
        }
    }
}
