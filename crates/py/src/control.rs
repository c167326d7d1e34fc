//! `twolink.Pid` and `twolink.step_metrics`: `twolink-ctrl`'s discrete 2-DOF PID of one joint
//! (Simulink's "PID Controller (2DOF)", parallel form, with saturation and anti-windup) and the
//! step-response metrics the thesis compares with its lab measurements.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use twolink_ctrl::{GainPreset, Pid as CtrlPid, PidOutput, PidParams, PidState, StepMetrics};

use crate::convert::{self, count, py_dict, real, real_or_inf, vector};
use crate::entry::guard;
use crate::errors::Error;
use twolink_kin::name::serde_name;

/// One joint's discrete 2-DOF PID controller at a fixed sample time. It has state (integrator,
/// derivative filter): `step` advances it.
#[pyclass(module = "twolink")]
#[derive(Clone, Debug)]
pub struct Pid {
    inner: CtrlPid,
}

fn output_dict<'py>(py: Python<'py>, o: &PidOutput) -> PyResult<Bound<'py, PyDict>> {
    Ok(py_dict!(py, "u" => o.u, "p" => o.p, "i" => o.i, "d" => o.d, "saturated" => o.saturated))
}

fn opt_real(ob: Option<&Bound<'_, PyAny>>, name: &str, default: f64) -> PyResult<f64> {
    ob.map(|o| real(o, name)).transpose().map(|v| v.unwrap_or(default))
}

#[pymethods]
impl Pid {
    /// A controller `u = sat(P·(b·r − y) + I·∫(r − y) + D·N/(1 + N/s)·(c·r − y))` with Simulink's
    /// block defaults for anything not given. `output_limits` is `(min, max)` (±inf: none).
    #[new]
    #[pyo3(signature = (p = None, i = None, d = None, *, n = None, b = None, c = None, output_limits = None,
                        anti_windup = "none", kb = None, integrator_method = "forward-euler",
                        filter_method = "forward-euler", integrator_ic = None, filter_ic = None,
                        sample_time_s = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        p: Option<&Bound<'_, PyAny>>,
        i: Option<&Bound<'_, PyAny>>,
        d: Option<&Bound<'_, PyAny>>,
        n: Option<&Bound<'_, PyAny>>,
        b: Option<&Bound<'_, PyAny>>,
        c: Option<&Bound<'_, PyAny>>,
        output_limits: Option<&Bound<'_, PyAny>>,
        anti_windup: &str,
        kb: Option<&Bound<'_, PyAny>>,
        integrator_method: &str,
        filter_method: &str,
        integrator_ic: Option<&Bound<'_, PyAny>>,
        filter_ic: Option<&Bound<'_, PyAny>>,
        sample_time_s: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Pid> {
        let k = PidParams::default();
        let (output_min, output_max) = match output_limits.filter(|o| !o.is_none()) {
            None => (k.output_min, k.output_max),
            Some(o) => {
                let (lo, hi): (Bound<'_, PyAny>, Bound<'_, PyAny>) =
                    o.extract().map_err(|_| convert::type_error("output_limits", "a pair (min, max)", o))?;
                (real_or_inf(&lo, "output_limits[0]")?, real_or_inf(&hi, "output_limits[1]")?)
            }
        };
        let params = PidParams {
            p: opt_real(p, "p", k.p)?,
            i: opt_real(i, "i", k.i)?,
            d: opt_real(d, "d", k.d)?,
            n: opt_real(n, "n", k.n)?,
            b: opt_real(b, "b", k.b)?,
            c: opt_real(c, "c", k.c)?,
            output_min,
            output_max,
            anti_windup: convert::choice(anti_windup, "anti_windup")?,
            kb: opt_real(kb, "kb", k.kb)?,
            integrator_method: convert::choice(integrator_method, "integrator_method")?,
            filter_method: convert::choice(filter_method, "filter_method")?,
            integrator_ic: opt_real(integrator_ic, "integrator_ic", k.integrator_ic)?,
            filter_ic: opt_real(filter_ic, "filter_ic", k.filter_ic)?,
        };
        let ts = opt_real(sample_time_s, "sample_time_s", 0.001)?;
        guard(|| Ok(Pid { inner: CtrlPid::new(params, ts)? }))
    }

    /// The thesis' gains of `joint` (0 for joint 1, 1 for joint 2): `"sim"` (joint 1 P 20, I 0.7,
    /// D 25; joint 2 P 20, I 3, D 2) or `"lab"` (joint 1 P 39.5, I 0.5, D 1.2; joint 2 P 9.5,
    /// I 1.8, D 0.2; output saturated at ±3.14).
    #[staticmethod]
    #[pyo3(signature = (name, joint, *, sample_time_s = None))]
    fn preset(
        name: &str,
        joint: &Bound<'_, PyAny>,
        sample_time_s: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Pid> {
        let g: GainPreset = convert::choice(name, "name")?;
        let j = count(joint, "joint")?;
        if j > 1 {
            return Err(convert::value_error("joint", "0 (joint 1) or 1 (joint 2)", j));
        }
        let ts = opt_real(sample_time_s, "sample_time_s", 0.001)?;
        let params = g.params()[j as usize];
        guard(|| Ok(Pid { inner: CtrlPid::new(params, ts)? }))
    }

    /// One sample: reference `r` and measurement `y` (radians) in; returns `u` (saturated) and
    /// the terms `p`, `i`, `d`, and `saturated`. Advances the state by one sample time.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        r: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (r, y) = (real(r, "r")?, real(y, "y")?);
        let out = guard(|| Ok(self.inner.step(r, y)))?;
        output_dict(py, &out)
    }

    /// `step` over arrays of references and measurements (n,), in order: a dict of arrays
    /// `u`, `p`, `i`, `d`, `saturated`.
    fn steps<'py>(
        &mut self,
        py: Python<'py>,
        r: &Bound<'py, PyAny>,
        y: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (r, y) = (vector(r, "r")?, vector(y, "y")?);
        if r.len() != y.len() {
            return Err(convert::value_error("y", &format!("{} values (as r)", r.len()), y.len()));
        }
        let outs = guard(|| Ok(r.iter().zip(&y).map(|(&r, &y)| self.inner.step(r, y)).collect::<Vec<_>>()))?;
        let col = |f: fn(&PidOutput) -> f64| numpy::PyArray1::from_vec(py, outs.iter().map(f).collect());
        Ok(py_dict!(py,
            "u" => col(|o| o.u),
            "p" => col(|o| o.p),
            "i" => col(|o| o.i),
            "d" => col(|o| o.d),
            "saturated" => numpy::PyArray1::from_vec(py, outs.iter().map(|o| o.saturated).collect()),
        ))
    }

    /// Resets the states to their initial conditions.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The states: a dict `integrator`, `filter`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.state();
        Ok(py_dict!(py, "integrator" => s.integrator, "filter" => s.filter))
    }

    /// Overwrites the states.
    fn set_state(&mut self, integrator: &Bound<'_, PyAny>, filter: &Bound<'_, PyAny>) -> PyResult<()> {
        let s = PidState { integrator: real(integrator, "integrator")?, filter: real(filter, "filter")? };
        self.inner.set_state(s);
        Ok(())
    }

    /// The sample time, seconds.
    #[getter]
    fn sample_time_s(&self) -> f64 {
        self.inner.sample_time_s()
    }

    /// The parameters as a dict (the constructor's keywords; `output_min`/`output_max` may be
    /// ±inf).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let k = self.inner.params();
        let d = PyDict::new(py);
        for (name, v) in [
            ("p", k.p),
            ("i", k.i),
            ("d", k.d),
            ("n", k.n),
            ("b", k.b),
            ("c", k.c),
            ("output_min", k.output_min),
            ("output_max", k.output_max),
            ("kb", k.kb),
            ("integrator_ic", k.integrator_ic),
            ("filter_ic", k.filter_ic),
        ] {
            d.set_item(name, v)?;
        }
        d.set_item("anti_windup", serde_name(&k.anti_windup))?;
        d.set_item("integrator_method", serde_name(&k.integrator_method))?;
        d.set_item("filter_method", serde_name(&k.filter_method))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let k = self.inner.params();
        format!(
            "Pid(p={}, i={}, d={}, n={}, sample_time_s={})",
            k.p,
            k.i,
            k.d,
            k.n,
            self.inner.sample_time_s()
        )
    }
}

/// Step-response metrics of `y` sampled at `t_s` (seconds, increasing; the step is at
/// `t_s[0]`) stepping from `initial` to `target`: a dict `initial`, `target`, `final_value`,
/// `overshoot_pct`, `peak_time_s`, `rise_time_s`, `settling_time_2pct_s`,
/// `settling_time_1pct_s` (None when not reached), `steady_state_error`, `iae`.
#[pyfunction]
#[pyo3(signature = (t_s, y, *, target, initial = None))]
pub fn step_metrics<'py>(
    py: Python<'py>,
    t_s: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    initial: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, v) = (vector(t_s, "t_s")?, vector(y, "y")?);
    let target = real(target, "target")?;
    let initial = opt_real(initial, "initial", 0.0)?;
    let m = guard(|| StepMetrics::from_response(&t, &v, initial, target).map_err(Error::from))?;
    Ok(py_dict!(py,
        "initial" => m.initial,
        "target" => m.target,
        "final_value" => m.final_value,
        "overshoot_pct" => m.overshoot_pct,
        "peak_time_s" => m.peak_time_s,
        "rise_time_s" => m.rise_time_s,
        "settling_time_2pct_s" => m.settling_time_2pct_s,
        "settling_time_1pct_s" => m.settling_time_1pct_s,
        "steady_state_error" => m.steady_state_error,
        "iae" => m.iae,
    ))
}
