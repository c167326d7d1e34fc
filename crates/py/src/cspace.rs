//! `twolink.CSpace`: the bit-packed C-space grid of `twolink-cspace` and its exact checker.
//! Row index `i` ↔ q1, column `j` ↔ q2, cell `(i, j)` centred at `(lo1 + iΔ, lo2 + jΔ)`.

use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use twolink_cspace::CSpace as CsCSpace;

use crate::arm::limits_array;
use crate::convert::{self, Pairs, array_pair, joint, pair, pairs};
use crate::entry::{enter, guard};

/// A C-space grid (built by `Scene.cspace()`). Immutable; shared with the roadmaps built on it.
#[pyclass(frozen, module = "twolink")]
#[derive(Clone, Debug)]
pub struct CSpace {
    pub(crate) inner: Arc<CsCSpace>,
}

/// Batches above this many configurations are checked without the GIL.
const DETACH_ABOVE: usize = 64;

impl CSpace {
    /// Answers `f` for each configuration of `q` ((2,) → bool, (n, 2) → bool array).
    fn map_segments<'py>(
        &self,
        py: Python<'py>,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
        f: fn(&CsCSpace, twolink_kin::JointPos, twolink_kin::JointPos) -> bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (qa, qb) = (pairs(a, "a")?, pairs(b, "b")?);
        let n = qa.as_slice().len();
        match (&qa, &qb) {
            (Pairs::One(_), Pairs::One(_)) => {}
            (Pairs::Many(_), Pairs::Many(v)) if v.len() == n => {}
            _ => {
                return Err(convert::value_error(
                    "b",
                    "the shape of a",
                    format!("{} pairs for {n}", qb.as_slice().len()),
                ));
            }
        }
        // the work owns its inputs (`enter` may abandon it on Ctrl-C) and hands them back
        let cs = Arc::clone(&self.inner);
        let run = move || {
            let out: Vec<bool> =
                qa.as_slice().iter().zip(qb.as_slice()).map(|(&x, &y)| f(&cs, joint(x), joint(y))).collect();
            Ok((qa, out))
        };
        let (qa, out) = if n > DETACH_ABOVE { enter(py, run)? } else { guard(run)? };
        convert::bools_out(py, &qa, out)
    }

    fn map_bools<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        name: &str,
        f: fn(&CsCSpace, [f64; 2]) -> bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let qs = pairs(q, name)?;
        let n = qs.as_slice().len();
        let cs = Arc::clone(&self.inner);
        let run = move || {
            let out: Vec<bool> = qs.as_slice().iter().map(|&p| f(&cs, p)).collect();
            Ok((qs, out))
        };
        let (qs, out) = if n > DETACH_ABOVE { enter(py, run)? } else { guard(run)? };
        convert::bools_out(py, &qs, out)
    }
}

#[pymethods]
impl CSpace {
    /// `(n1, n2)`: rows ↔ q1, columns ↔ q2.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        let [n1, n2] = self.inner.shape();
        (n1, n2)
    }

    /// The grid step Δ, radians.
    #[getter]
    fn resolution_rad(&self) -> f64 {
        self.inner.resolution_rad()
    }

    /// Free cells over all cells.
    #[getter]
    fn free_fraction(&self) -> f64 {
        self.inner.free_fraction()
    }

    /// The number of free cells.
    #[getter]
    fn free_count(&self) -> usize {
        self.inner.free_count()
    }

    /// `[[lo1, hi1], [lo2, hi2]]` the grid spans, radians.
    #[getter]
    fn limits_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        limits_array(py, self.inner.limits())
    }

    /// `"full-link"`, `"tip"` or `"tip-ik"`.
    #[getter]
    fn collision(&self) -> &'static str {
        self.inner.params().collision.as_str()
    }

    /// The obstacle margin, metres.
    #[getter]
    fn margin_m(&self) -> f64 {
        self.inner.params().margin_m
    }

    /// Whether a free cell is free everywhere inside it.
    #[getter]
    fn certified(&self) -> bool {
        self.inner.params().certified
    }

    /// The stable fingerprint of what the grid depends on, 16 hex digits (a roadmap is tied to
    /// it).
    #[getter]
    fn fingerprint(&self) -> String {
        format!("{:016x}", self.inner.fingerprint())
    }

    /// The grid as a numpy `bool` array of shape `(n1, n2)`, True = free, row ↔ q1.
    fn free_mask<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let cs = Arc::clone(&self.inner);
        let [n1, n2] = cs.shape();
        let bits = enter(py, move || Ok(cs.to_u8().into_iter().map(|b| b == 1).collect::<Vec<bool>>()))?;
        let a = Array2::from_shape_vec((n1, n2), bits)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    }

    /// Grid lookup: True when `q` is inside the limits and its cell is free. `q` (2,) → bool,
    /// (n, 2) → bool array (n,).
    fn is_free<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map_bools(py, q, "q", |cs, p| cs.is_free(joint(p)))
    }

    /// The exact checker, no grid: True when no link body is within the margin of a workspace
    /// obstacle (parry geometry) and `q` lies in no joint box. Shapes as `is_free`.
    fn is_free_exact<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map_bools(py, q, "q", |cs, p| cs.checker().is_free_exact(joint(p), cs.params().margin_m))
    }

    /// True when both ends are inside the limits and every grid cell the straight segment
    /// `a`–`b` touches (closed supercover) is free. `a`, `b` (2,) → bool; both (n, 2) → bool
    /// array (n,), one answer per row pair.
    fn segment_free<'py>(
        &self,
        py: Python<'py>,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_segments(py, a, b, |cs, x, y| cs.segment_free(x, y))
    }

    /// The exact continuous check, no grid: True only if every configuration of the segment is
    /// collision-free with the margin (tolerance 1 µm; `twolink_cspace::CSpace::segment_free_exact`).
    /// Shapes as `segment_free`.
    fn segment_free_exact<'py>(
        &self,
        py: Python<'py>,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_segments(py, a, b, |cs, x, y| cs.segment_free_exact(x, y))
    }

    /// Which link hits which obstacle at `q` (exact geometry, with the margin), one sentence
    /// each, sorted by obstacle; `[]` when `q` is free.
    fn explain(&self, q: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
        let q = joint(pair(q, "q")?);
        guard(|| Ok(self.inner.explain(q).iter().map(ToString::to_string).collect()))
    }

    /// The smallest distance between the link bodies and the workspace obstacles at `q`, metres
    /// (0 when touching, `inf` without workspace obstacles).
    fn clearance(&self, q: &Bound<'_, PyAny>) -> PyResult<f64> {
        let q = joint(pair(q, "q")?);
        guard(|| Ok(self.inner.checker().clearance(q)))
    }

    /// The cell `(i, j)` containing `q` (nearest centre), or None beyond the limits.
    fn cell_of(&self, q: &Bound<'_, PyAny>) -> PyResult<Option<(usize, usize)>> {
        let q = joint(pair(q, "q")?);
        Ok(self.inner.cell_of(q).map(|[i, j]| (i, j)))
    }

    /// The centre of cell `(i, j)`: `(lo1 + iΔ, lo2 + jΔ)`, radians.
    fn center<'py>(
        &self,
        py: Python<'py>,
        i: &Bound<'py, PyAny>,
        j: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let [n1, n2] = self.inner.shape();
        let (i, j) = (convert::count(i, "i")?, convert::count(j, "j")?);
        let (i, j) = (usize::try_from(i).unwrap_or(usize::MAX), usize::try_from(j).unwrap_or(usize::MAX));
        if i >= n1 || j >= n2 {
            return Err(convert::value_error(
                "(i, j)",
                &format!("a cell index below ({n1}, {n2})"),
                format!("({i}, {j})"),
            ));
        }
        Ok(array_pair(py, self.inner.center(i, j).to_array()))
    }

    fn __repr__(&self) -> String {
        let [n1, n2] = self.inner.shape();
        format!(
            "CSpace(shape=({n1}, {n2}), resolution_deg={}, collision={:?}, free_fraction={:.4})",
            (self.inner.resolution_rad().to_degrees() * 1e9).round() / 1e9,
            self.collision(),
            self.inner.free_fraction()
        )
    }
}
