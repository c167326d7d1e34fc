//! `twolink.simulate`: `twolink-sim`'s closed loop (the rapier2d plant, a PID per joint,
//! optional feed-forward) following a trajectory, as the `plan` pipeline runs it, returning the
//! time series; optionally logged to an MCAP file Foxglove replays.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use twolink_ctrl::GainPreset;
use twolink_kin::Arm as KinArm;
use twolink_sim::{
    COLUMNS, JointControl, LogOptions, McapLog, PlantParams, PlantPreset, Reference, RunOptions, run,
};

use crate::arm::Arm;
use crate::convert::{self, count};
use crate::entry::enter;
use crate::trajectory::{COLUMNS as REFERENCE, Trajectory, columns_dict, reference_row};

/// Runs the closed loop along `traj` for its whole duration and returns a dict of float arrays,
/// one row per control step (1 kHz): the reference columns of `trajectory_<k>.csv` (`t_s`,
/// `q1_rad`, ...) followed by the run's (`q1_meas_rad`, `q1_true_rad`, `e1_rad`, `u1`,
/// `tau1_nm`, `tip_x_m`, ...). `plant` is `"lab"` (friction, drive, encoders, noise seeded by
/// `seed`) or `"ideal"`; `gains` the thesis' `"lab"` or `"sim"` PID gains; `arm` defaults to the
/// lab arm on the lab plant and the sim arm on the ideal one. With `mcap_path` the run is also
/// written there as an MCAP log. The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (traj, *, arm = None, plant = "lab", gains = "lab", feedforward = false, seed = None,
                    mcap_path = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    traj: PyRef<'_, Trajectory>,
    arm: Option<PyRef<'_, Arm>>,
    plant: &str,
    gains: &str,
    feedforward: bool,
    seed: Option<&Bound<'_, PyAny>>,
    mcap_path: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let preset: PlantPreset = convert::choice(plant, "plant")?;
    let gains: GainPreset = convert::choice(gains, "gains")?;
    let mut params = match preset {
        PlantPreset::Ideal => PlantParams::ideal(),
        PlantPreset::Lab => PlantParams::lab(),
    };
    if let (Some(noise), Some(s)) = (params.noise.as_mut(), seed) {
        noise.seed = count(s, "seed")?;
    }
    let arm = arm
        .map_or_else(|| if preset == PlantPreset::Lab { KinArm::lab() } else { KinArm::sim() }, |a| a.inner);
    let log_path = mcap_path.filter(|p| !p.is_none()).map(|p| convert::path(p, "mcap_path")).transpose()?;
    let reference = Reference::Trajectory(traj.inner.clone());
    let opts = RunOptions { duration_s: traj.inner.duration_s(), feedforward, ..RunOptions::default() };
    let [g1, g2] = gains.params();
    let rows = enter(py, move || {
        let joints = [JointControl::Pid(g1), JointControl::Pid(g2)];
        let out = match &log_path {
            Some(path) => {
                let mut log = McapLog::create(path, &arm, &LogOptions::default())?;
                let out = run(&arm, &params, &reference, joints, &opts, Some(&mut log))?;
                log.finish()?;
                out
            }
            None => run(&arm, &params, &reference, joints, &opts, None)?,
        };
        Ok((0..out.samples.len())
            .map(|k| {
                let mut row = [0.0; 33];
                row[..7].copy_from_slice(&reference_row(&out.samples[k].reference));
                row[7..].copy_from_slice(&out.row(k));
                row
            })
            .collect::<Vec<_>>())
    })?;
    columns_dict(py, REFERENCE.into_iter().chain(COLUMNS), &rows)
}
