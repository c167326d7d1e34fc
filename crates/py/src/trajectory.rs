//! `twolink.Trajectory`: `twolink-ctrl`'s timed reference through a path's waypoints (one
//! linear or quintic profile per segment, timed by the `thesis`, `equal`, `distance` or
//! `limits` policy) and its sampled table, in the columns of `trajectory_<k>.csv`.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use twolink_ctrl::{Sample, Table, TorqueProfile, Trajectory as CtrlTrajectory, TrajectorySpec};
use twolink_kin::JointPos;

use crate::arm::Arm;
use crate::convert::{self, array_joints, array_pair, joint, pair, pair_list, py_dict, real};
use crate::entry::{enter, guard};
use crate::roadmap::Path;
use twolink_kin::name::serde_name;

/// A timed joint reference through waypoints.
#[pyclass(frozen, module = "twolink")]
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub(crate) inner: CtrlTrajectory,
}

/// The columns of `trajectory_<k>.csv`'s reference part, in order.
pub const COLUMNS: [&str; 7] =
    ["t_s", "q1_rad", "qd1_rad_s", "qdd1_rad_s2", "q2_rad", "qd2_rad_s", "qdd2_rad_s2"];

/// One row of the reference columns.
pub fn reference_row(s: &Sample) -> [f64; 7] {
    [s.t_s, s.q.q1, s.qd.x, s.qdd.x, s.q.q2, s.qd.y, s.qdd.y]
}

/// Columns of equal length as a dict of float arrays, named in order.
pub fn columns_dict<'py, const N: usize>(
    py: Python<'py>,
    names: impl IntoIterator<Item = &'static str>,
    rows: &[[f64; N]],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (c, name) in names.into_iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

fn table_rows(t: &Table) -> Vec<[f64; 7]> {
    t.rows().iter().map(reference_row).collect()
}

fn waypoints_arg(ob: &Bound<'_, PyAny>) -> PyResult<Vec<JointPos>> {
    if let Ok(p) = ob.cast::<Path>() {
        return Ok(p.get().waypoints_vec().to_vec());
    }
    Ok(pair_list(ob, "waypoints")?.into_iter().map(joint).collect())
}

#[pymethods]
impl Trajectory {
    /// Times `waypoints` (`(m, 2)` radians or a `Path`, start first, m ≥ 2) as the scene's
    /// `[trajectory]` table would: `duration_s` shared among the segments by `timing`, each
    /// segment a `profile`, sampled at `rate_hz`.
    #[new]
    #[pyo3(signature = (waypoints, *, duration_s = None, profile = "quintic", timing = "thesis", rate_hz = None,
                        max_velocity_rad_s = None, max_acceleration_rad_s2 = None, max_jerk_rad_s3 = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        waypoints: &Bound<'_, PyAny>,
        duration_s: Option<&Bound<'_, PyAny>>,
        profile: &str,
        timing: &str,
        rate_hz: Option<&Bound<'_, PyAny>>,
        max_velocity_rad_s: Option<&Bound<'_, PyAny>>,
        max_acceleration_rad_s2: Option<&Bound<'_, PyAny>>,
        max_jerk_rad_s3: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Trajectory> {
        let w = waypoints_arg(waypoints)?;
        let d = TrajectorySpec::default();
        let limits = |o: Option<&Bound<'_, PyAny>>, name| {
            o.filter(|o| !o.is_none()).map(|o| pair(o, name)).transpose()
        };
        let spec = TrajectorySpec {
            profile: convert::choice(profile, "profile")?,
            timing: convert::choice(timing, "timing")?,
            duration_s: duration_s.map(|o| real(o, "duration_s")).transpose()?.unwrap_or(d.duration_s),
            rate_hz: rate_hz.map(|o| real(o, "rate_hz")).transpose()?.unwrap_or(d.rate_hz),
            max_velocity_rad_s: limits(max_velocity_rad_s, "max_velocity_rad_s")?,
            max_acceleration_rad_s2: limits(max_acceleration_rad_s2, "max_acceleration_rad_s2")?,
            max_jerk_rad_s3: limits(max_jerk_rad_s3, "max_jerk_rad_s3")?,
        };
        guard(|| Ok(Trajectory { inner: CtrlTrajectory::new(&w, &spec)? }))
    }

    /// The sampled table at `rate_hz`, `t = 0, 1/rate_hz, …, duration_s`: a dict of float
    /// arrays named as the columns of `trajectory_<k>.csv` (`t_s`, `q1_rad`, `qd1_rad_s`,
    /// `qdd1_rad_s2`, `q2_rad`, `qd2_rad_s`, `qdd2_rad_s2`).
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let traj = self.inner.clone();
        let rows = enter(py, move || Ok(table_rows(&traj.table())))?;
        columns_dict(py, COLUMNS, &rows)
    }

    /// The reference at `t_s` (any time: the start before 0, the goal after the motion): a dict
    /// `t_s`, `q`, `qd`, `qdd`; a scalar time gives (2,) arrays, an array of n times (n, 2).
    fn sample<'py>(&self, py: Python<'py>, t_s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        // a sequence or an array of at least one dimension is many times, anything else one
        if t_s.len().is_err() || t_s.is_instance_of::<pyo3::types::PyString>() {
            let t = real(t_s, "t_s")?;
            let s = guard(|| Ok(self.inner.sample(t)))?;
            return Ok(py_dict!(py,
                "t_s" => s.t_s,
                "q" => array_pair(py, s.q.to_array()),
                "qd" => array_pair(py, [s.qd.x, s.qd.y]),
                "qdd" => array_pair(py, [s.qdd.x, s.qdd.y]),
            ));
        }
        let times = convert::vector(t_s, "t_s")?;
        let traj = self.inner.clone();
        let samples = enter(py, move || Ok(times.iter().map(|&t| traj.sample(t)).collect::<Vec<_>>()))?;
        let q: Vec<JointPos> = samples.iter().map(|s| s.q).collect();
        let pairs = |f: fn(&Sample) -> [f64; 2]| samples.iter().map(f).collect::<Vec<_>>();
        Ok(py_dict!(py,
            "t_s" => PyArray1::from_vec(py, samples.iter().map(|s| s.t_s).collect()),
            "q" => array_joints(py, &q),
            "qd" => convert::array_pairs(py, &pairs(|s| [s.qd.x, s.qd.y])),
            "qdd" => convert::array_pairs(py, &pairs(|s| [s.qdd.x, s.qdd.y])),
        ))
    }

    /// The inverse-dynamics torques of `arm` along the table: a dict `t_s`, `tau1_nm`, `tau2_nm`.
    fn torque<'py>(&self, py: Python<'py>, arm: PyRef<'_, Arm>) -> PyResult<Bound<'py, PyDict>> {
        let (traj, arm) = (self.inner.clone(), arm.inner);
        let rows = enter(py, move || {
            let t = TorqueProfile::from_table(&arm, &traj.table());
            Ok(t.t_s.iter().zip(&t.torque_nm).map(|(t, tau)| [*t, tau.x, tau.y]).collect::<Vec<_>>())
        })?;
        columns_dict(py, ["t_s", "tau1_nm", "tau2_nm"], &rows)
    }

    /// Total duration, seconds (the motion ends at `motion_end_s`, then the goal is held).
    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner.duration_s()
    }

    /// When the last segment ends, seconds.
    #[getter]
    fn motion_end_s(&self) -> f64 {
        self.inner.motion_end_s()
    }

    /// Duration of each segment, seconds.
    #[getter]
    fn segment_durations_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.segment_durations_s())
    }

    /// The waypoints, `(m, 2)` radians.
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_joints(py, self.inner.waypoints())
    }

    /// The sample rate of `table()`, Hz.
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.rate_hz()
    }

    /// Rows of `table()`.
    #[getter]
    fn sample_count(&self) -> usize {
        self.inner.sample_count()
    }

    /// `"linear"` or `"quintic"`.
    #[getter]
    fn profile(&self) -> &'static str {
        serde_name(&self.inner.profile())
    }

    /// `"thesis"`, `"equal"`, `"distance"` or `"limits"`.
    #[getter]
    fn timing(&self) -> &'static str {
        serde_name(&self.inner.timing())
    }

    fn __repr__(&self) -> String {
        format!(
            "Trajectory(segments={}, duration_s={}, profile={:?}, timing={:?}, rate_hz={})",
            self.inner.segments().len(),
            self.inner.duration_s(),
            self.profile(),
            self.timing(),
            self.inner.rate_hz()
        )
    }
}
