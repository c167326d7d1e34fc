//! `twolink.Arm`: the arm model of `twolink-kin` (presets, FK, IK with both branches, the
//! Jacobian and the dynamics), with numpy arrays in and out. Angles in radians, lengths in metres.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use twolink_kin::{Arm as KinArm, ArmSpec, JointLimits, JointPos, Preset, Vector2};

use crate::convert::{
    self, Pairs, array_matrix, array_pair, array_pairs, joint, pair, pairs, pairs_out, point,
};
use crate::entry::guard;
use twolink_kin::name::serde_name;

/// A validated two-link arm.
#[pyclass(frozen, module = "twolink", eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    pub(crate) inner: KinArm,
}

fn optional_pair(ob: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<[f64; 2]>> {
    ob.filter(|o| !o.is_none()).map(|o| pair(o, name)).transpose()
}

#[pymethods]
impl Arm {
    /// An arm from a preset and optional overrides (the scene file's `[arm]` table).
    #[new]
    #[pyo3(signature = (preset = "sim", *, link_lengths_m = None, link_widths_m = None, link_overhangs_m = None,
                        link_heights_m = None, link_densities_kg_m3 = None, joint_limits_deg = None))]
    fn new(
        preset: &str,
        link_lengths_m: Option<&Bound<'_, PyAny>>,
        link_widths_m: Option<&Bound<'_, PyAny>>,
        link_overhangs_m: Option<&Bound<'_, PyAny>>,
        link_heights_m: Option<&Bound<'_, PyAny>>,
        link_densities_kg_m3: Option<&Bound<'_, PyAny>>,
        joint_limits_deg: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Arm> {
        let limits = match joint_limits_deg.filter(|o| !o.is_none()) {
            None => None,
            Some(o) => {
                let rows = convert::pair_list(o, "joint_limits_deg")?;
                match rows.as_slice() {
                    [a, b] => Some([*a, *b]),
                    _ => {
                        return Err(convert::value_error(
                            "joint_limits_deg",
                            "[[lo1, hi1], [lo2, hi2]] (shape (2, 2))",
                            format!("{} rows", rows.len()),
                        ));
                    }
                }
            }
        };
        let spec = ArmSpec {
            preset: convert::choice(preset, "preset")?,
            link_lengths_m: optional_pair(link_lengths_m, "link_lengths_m")?,
            link_widths_m: optional_pair(link_widths_m, "link_widths_m")?,
            link_overhangs_m: optional_pair(link_overhangs_m, "link_overhangs_m")?,
            link_heights_m: optional_pair(link_heights_m, "link_heights_m")?,
            link_densities_kg_m3: optional_pair(link_densities_kg_m3, "link_densities_kg_m3")?,
            joint_limits_deg: limits,
        };
        guard(|| Ok(Arm { inner: spec.build()? }))
    }

    /// The arm of a preset: `"sim"` (the Simscape model) or `"lab"` (the lab arm).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Arm> {
        let p: Preset = convert::choice(name, "name")?;
        Ok(Arm { inner: KinArm::preset(p) })
    }

    /// The Simscape model of the thesis: a1 = 0.50 m, a2 = 0.40 m.
    #[staticmethod]
    fn sim() -> Arm {
        Arm { inner: KinArm::sim() }
    }

    /// The lab arm: a1 = 0.45 m, a2 = 0.30 m, links overhanging their axes.
    #[staticmethod]
    fn lab() -> Arm {
        Arm { inner: KinArm::lab() }
    }

    /// `[a1, a2]`, metres.
    #[getter]
    fn link_lengths_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let [l1, l2] = self.inner.links();
        array_pair(py, [l1.length_m, l2.length_m])
    }

    /// Widths of the link bodies, metres.
    #[getter]
    fn link_widths_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let [l1, l2] = self.inner.links();
        array_pair(py, [l1.width_m, l2.width_m])
    }

    /// How far each link body extends behind its joint axis, metres.
    #[getter]
    fn link_overhangs_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let [l1, l2] = self.inner.links();
        array_pair(py, [l1.overhang_m, l2.overhang_m])
    }

    /// Link masses, kg (solid bricks).
    #[getter]
    fn link_masses_kg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let [m1, m2] = self.inner.masses();
        array_pair(py, [m1.mass_kg, m2.mass_kg])
    }

    /// `[[lo1, hi1], [lo2, hi2]]`, radians.
    #[getter]
    fn joint_limits_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        limits_array(py, self.inner.limits())
    }

    /// `(inner, outer)` radius of the reachable annulus, metres.
    #[getter]
    fn reach_m(&self) -> (f64, f64) {
        (self.inner.reach_min_m(), self.inner.reach_max_m())
    }

    /// The tip: `q` of shape (2,) gives (2,), (n, 2) gives (n, 2), metres.
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map_configs(py, q, |arm, q| arm.tip(q).into())
    }

    /// The elbow (joint 2 axis), as `fk`.
    fn elbow<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.map_configs(py, q, |arm, q| arm.elbow(q).into())
    }

    /// The valid IK solutions of the tip point `xy`: shape (k, 2), k = 0, 1 or 2 (`q2 ≥ 0`
    /// first), only solutions inside the joint limits; empty outside the annulus.
    fn ik<'py>(&self, py: Python<'py>, xy: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = point(pair(xy, "xy")?);
        let sols = guard(|| Ok(self.inner.ik_valid(p).unwrap_or_default()))?;
        Ok(convert::array_joints(py, &sols))
    }

    /// The valid IK solution of `xy` closest to `current` (joint-space distance); raises
    /// `UnreachableError` saying why when there is none.
    fn ik_closest<'py>(
        &self,
        py: Python<'py>,
        xy: &Bound<'py, PyAny>,
        current: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = point(pair(xy, "xy")?);
        let c = joint(pair(current, "current")?);
        let q = guard(|| Ok(self.inner.ik_closest(p, c)?))?;
        Ok(array_pair(py, q.to_array()))
    }

    /// True when `q` is inside the joint limits: a bool for (2,), a bool array (n,) for (n, 2).
    fn within_limits<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let qs = pairs(q, "q")?;
        let out = qs.as_slice().iter().map(|&p| self.inner.within_limits(joint(p))).collect();
        convert::bools_out(py, &qs, out)
    }

    /// The tip Jacobian `J(q)` (2, 2): `d tip / d q`.
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joint(pair(q, "q")?);
        let j = guard(|| Ok(self.inner.jacobian(q)))?;
        Ok(array_matrix(py, &j))
    }

    /// The mass matrix `M(q)` (2, 2), kg·m².
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joint(pair(q, "q")?);
        let m = guard(|| Ok(self.inner.mass_matrix(q)))?;
        Ok(array_matrix(py, &m))
    }

    /// Joint torques `τ = M(q)·q̈ + C(q, q̇)·q̇`, N·m: three arrays of shape (2,) give (2,), three
    /// of shape (n, 2) give (n, 2).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_states(py, [(q, "q"), (qd, "qd"), (qdd, "qdd")], KinArm::inverse_dynamics)
    }

    /// Joint accelerations `q̈ = M(q)⁻¹·(τ − C(q, q̇)·q̇)`, rad/s², shaped as `inverse_dynamics`.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_states(py, [(q, "q"), (qd, "qd"), (tau, "tau")], KinArm::forward_dynamics)
    }

    fn __repr__(&self) -> String {
        let [l1, l2] = self.inner.links();
        let preset = [Preset::Sim, Preset::Lab]
            .into_iter()
            .find(|p| KinArm::preset(*p) == self.inner)
            .map(|p| format!("{}, ", serde_name(&p)))
            .unwrap_or_default();
        format!(
            "Arm({preset}link_lengths_m=[{}, {}], link_widths_m=[{}, {}], link_overhangs_m=[{}, {}])",
            l1.length_m, l2.length_m, l1.width_m, l2.width_m, l1.overhang_m, l2.overhang_m
        )
    }
}

impl Arm {
    /// `f(q, v, w)` row by row over three arrays of the same shape, (2,) or (n, 2).
    fn map_states<'py>(
        &self,
        py: Python<'py>,
        args: [(&Bound<'py, PyAny>, &str); 3],
        f: fn(&KinArm, JointPos, Vector2, Vector2) -> Vector2,
    ) -> PyResult<Bound<'py, PyAny>> {
        let [q, v, w] =
            [pairs(args[0].0, args[0].1)?, pairs(args[1].0, args[1].1)?, pairs(args[2].0, args[2].1)?];
        same_shape(&q, &[(args[1].1, &v), (args[2].1, &w)])?;
        let out = guard(|| {
            let rows = q.as_slice().iter().zip(v.as_slice()).zip(w.as_slice());
            Ok(rows
                .map(|((&q, &v), &w)| f(&self.inner, joint(q), Vector2::from(v), Vector2::from(w)).into())
                .collect::<Vec<[f64; 2]>>())
        })?;
        Ok(pairs_out(py, &q, &out))
    }

    fn map_configs<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        f: impl Fn(&KinArm, JointPos) -> [f64; 2],
    ) -> PyResult<Bound<'py, PyAny>> {
        let qs = pairs(q, "q")?;
        let out: Vec<[f64; 2]> =
            guard(|| Ok(qs.as_slice().iter().map(|&p| f(&self.inner, joint(p))).collect()))?;
        Ok(pairs_out(py, &qs, &out))
    }
}

/// Checks that every array has the shape of the first.
fn same_shape(first: &Pairs, others: &[(&str, &Pairs)]) -> PyResult<()> {
    for (name, o) in others {
        let ok = match (first, o) {
            (Pairs::One(_), Pairs::One(_)) => true,
            (Pairs::Many(a), Pairs::Many(b)) => a.len() == b.len(),
            _ => false,
        };
        if !ok {
            let shape = |p: &Pairs| match p {
                Pairs::One(_) => "(2,)".to_string(),
                Pairs::Many(v) => format!("({}, 2)", v.len()),
            };
            return Err(convert::value_error(name, &format!("the shape of q, {}", shape(first)), shape(o)));
        }
    }
    Ok(())
}

/// `[[lo1, hi1], [lo2, hi2]]` as a (2, 2) array.
pub fn limits_array<'py>(py: Python<'py>, lim: &JointLimits) -> Bound<'py, PyArray2<f64>> {
    array_pairs(py, &[lim.joint(0), lim.joint(1)])
}
