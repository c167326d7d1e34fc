//! `twolink.identify`, `twolink.tune` and `twolink.step_test`: the root crate's `control` module
//! and `twolink-sim`'s identification, tuning and step test.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use twolink::control;
use twolink_ctrl::{ControlSpec, PidParams};
use twolink_kin::Arm as KinArm;
use twolink_sim::{IdentLog, Other, PlantParams, PlantSpec};

use crate::arm::Arm;
use crate::convert::{self, py_dict, real, to_py, vector};
use crate::entry::enter;
use crate::errors::Error;

/// A Python dict as JSON text (through the `json` module), for a serde table.
fn dict_json(ob: &Bound<'_, PyAny>) -> PyResult<String> {
    let json = ob.py().import("json")?;
    json.call_method1("dumps", (ob,))?.extract()
}

/// `"ideal"`, `"lab"` or a `[plant]` dict → plant parameters and whether it is the lab preset.
fn plant_arg(ob: &Bound<'_, PyAny>) -> PyResult<PlantParams> {
    let spec: PlantSpec = if let Ok(name) = ob.extract::<String>() {
        let preset: twolink_sim::PlantPreset = convert::choice(&name, "plant")?;
        PlantSpec { preset, ..PlantSpec::default() }
    } else if ob.cast::<PyDict>().is_ok() {
        serde_json::from_str(&dict_json(ob)?)
            .map_err(|e| convert::value_error("plant", "a [plant] table", e))?
    } else {
        return Err(convert::type_error("plant", "\"ideal\", \"lab\" or a [plant] dict", ob));
    };
    spec.params().map_err(|e| Error::Sim(e).into())
}

/// A preset name, a `[control]` dict or the path of a `control.toml` → both joints' parameters.
fn gains_arg(ob: &Bound<'_, PyAny>) -> PyResult<[PidParams; 2]> {
    if let Ok(s) = ob.extract::<String>()
        && matches!(s.as_str(), "lab" | "real" | "sim")
    {
        return control::gains_from_name_or_file(&s).map_err(|e| Error::Plan(e).into());
    }
    if ob.cast::<PyDict>().is_ok() {
        let spec: ControlSpec = serde_json::from_str(&dict_json(ob)?)
            .map_err(|e| convert::value_error("gains", "a [control] table", e))?;
        return spec.params().map_err(|e| Error::Ctrl(e).into());
    }
    let path = convert::path(ob, "gains")?;
    control::read_control_toml(&path).map_err(|e| Error::Plan(e).into())
}

fn default_arm(plant: &PlantParams, arm: Option<PyRef<'_, Arm>>) -> KinArm {
    arm.map_or_else(
        || if plant.drive.is_some() || plant.friction.is_some() { KinArm::lab() } else { KinArm::sim() },
        |a| a.inner,
    )
}

/// The thesis' step test: joint `joint` (1 or 2) steps from 0 to `target_rad` at `t = 0` from
/// rest at the zero pose, the other joint `"held"` at 0 by its controller or `"free"`, on
/// `plant` (`"ideal"`, `"lab"` or a `[plant]` dict) with `gains` (`"lab"`, `"sim"`, a
/// `[control]` dict, or the path of a `control.toml` that `plan tune` wrote). Returns a dict of
/// float arrays, one row per 1 ms step: `t_s`, `measured_rad` (the encoder angle of the stepping
/// joint), `true_rad`, `command`, and `other_true_rad` (the other joint's angle). The GIL is
/// released meanwhile.
#[pyfunction]
#[pyo3(signature = (joint, target_rad, *, plant = None, gains = None, other = "held", duration_s = None,
                    arm = None))]
#[allow(clippy::too_many_arguments)]
pub fn step_test<'py>(
    py: Python<'py>,
    joint: &Bound<'py, PyAny>,
    target_rad: &Bound<'py, PyAny>,
    plant: Option<&Bound<'py, PyAny>>,
    gains: Option<&Bound<'py, PyAny>>,
    other: &str,
    duration_s: Option<&Bound<'py, PyAny>>,
    arm: Option<PyRef<'py, Arm>>,
) -> PyResult<Bound<'py, PyDict>> {
    let j = convert::count(joint, "joint")?;
    if !(1..=2).contains(&j) {
        return Err(convert::value_error("joint", "1 or 2", j));
    }
    let j = (j - 1) as usize;
    let target = real(target_rad, "target_rad")?;
    let plant = match plant.filter(|p| !p.is_none()) {
        Some(p) => plant_arg(p)?,
        None => PlantParams::lab(),
    };
    let gains = match gains.filter(|g| !g.is_none()) {
        Some(g) => gains_arg(g)?,
        None => [PidParams::lab(0), PidParams::lab(1)],
    };
    let other = match other {
        "held" => Other::Held,
        "free" => Other::Free,
        o => return Err(convert::value_error("other", "\"held\" or \"free\"", format!("{o:?}"))),
    };
    let duration = duration_s.map(|d| real(d, "duration_s")).transpose()?.unwrap_or(3.0);
    let arm = default_arm(&plant, arm);
    let run =
        enter(py, move || Ok(twolink_sim::step_test(&arm, &plant, j, target, gains, other, duration)?))?;
    let col = |f: &dyn Fn(&twolink_sim::RunSample) -> f64| {
        PyArray1::from_vec(py, run.samples.iter().map(f).collect())
    };
    Ok(py_dict!(py,
        "t_s" => col(&|s| s.t_s),
        "measured_rad" => col(&|s| s.measured[j]),
        "true_rad" => col(&|s| s.q[j]),
        "command" => col(&|s| s.command[j]),
        "other_true_rad" => col(&|s| s.q[1 - j]),
    ))
}

/// Identifies the drive gain, rotor inertia, viscous and Coulomb friction and breakaway torque
/// of each joint from a logged run: `log` is the path of a `trajectory_<k>.csv` written by
/// `plan` (or any CSV with the columns `t_s`, `q1_meas_rad`, `q2_meas_rad`, `cmd1`, `cmd2`), or
/// a dict of arrays with those keys (what `simulate` returns). `arm` is the arm whose rigid
/// model is known (default the lab arm). Returns a dict: `joints` (per joint
/// `torque_per_unit_nm`, `rotor_inertia_kg_m2`, `viscous_nm_s_rad`, `coulomb_nm`,
/// `breakaway_nm` (None when the log has no slip), `samples`, `slips`, `rms_residual_nm`),
/// `plant_toml` (a `[plant]` table `plan` accepts) and `plant` (the same as a dict, usable as
/// `step_test(plant=...)`).
#[pyfunction]
#[pyo3(signature = (log, *, arm = None))]
pub fn identify<'py>(
    py: Python<'py>,
    log: &Bound<'py, PyAny>,
    arm: Option<PyRef<'py, Arm>>,
) -> PyResult<Bound<'py, PyDict>> {
    let arm = arm.map_or_else(KinArm::lab, |a| a.inner);
    enum Source {
        File(PathBuf),
        Columns(IdentLog),
    }
    let source = if let Ok(d) = log.cast::<PyDict>() {
        let col = |name: &str| -> PyResult<Vec<f64>> {
            let v = d
                .get_item(name)?
                .ok_or_else(|| convert::value_error("log", &format!("a column {name:?}"), "none"))?;
            vector(&v, name)
        };
        Source::Columns(IdentLog {
            t_s: col("t_s")?,
            q_meas_rad: [col("q1_meas_rad")?, col("q2_meas_rad")?],
            command: [col("cmd1")?, col("cmd2")?],
        })
    } else {
        Source::File(convert::path(log, "log")?)
    };
    let id = enter(py, move || {
        Ok(match &source {
            Source::File(p) => control::identify_file(p, &arm)?,
            Source::Columns(l) => twolink_sim::identify(&arm, l)?,
        })
    })?;
    let table = control::plant_toml(&id);
    let parsed: toml::Table =
        toml::from_str(&table).map_err(|e| Error::Parameter(format!("plant table: {e}")))?;
    let plant = parsed.get("plant").map(|p| serde_json::to_value(p).unwrap_or_default()).unwrap_or_default();
    Ok(py_dict!(py,
        "joints" => to_py(py, &id.joints)?,
        "plant_toml" => table,
        "plant" => convert::json_to_py(py, &plant)?,
    ))
}

/// Tunes each joint's 2-DOF PID (P, I, D, N, b, c; output saturated at the drive's limit,
/// clamping anti-windup) on a plant against the step specs: overshoot at most `overshoot_pct`,
/// 2 % settling within `settling_s` (default 1.5 s for joint 1, 1.0 s for joint 2), checked for
/// robustness with every plant parameter ±30 %. `scene_or_plant` is a scene file path, a
/// `Scene`, `"lab"`, `"ideal"` or a `[plant]` dict (then the built-in default scene's path is
/// the path of the tracking stage and check). With `out_dir`, also writes `control.toml`, `tune.json` and the
/// step-response figures there, as `plan tune`. Returns `tune.json` as a dict plus
/// `control_toml` (the `[control]` table). The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (scene_or_plant = None, *, out_dir = None, overshoot_pct = None, settling_s = None))]
pub fn tune<'py>(
    py: Python<'py>,
    scene_or_plant: Option<&Bound<'py, PyAny>>,
    out_dir: Option<&Bound<'py, PyAny>>,
    overshoot_pct: Option<&Bound<'py, PyAny>>,
    settling_s: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene = match scene_or_plant.filter(|s| !s.is_none()) {
        None => twolink::Scene::default_scene(),
        Some(ob) => {
            if let Ok(s) = ob.cast::<crate::scene::Scene>() {
                (*s.get().inner).clone()
            } else if ob.cast::<PyDict>().is_ok()
                || ob.extract::<String>().is_ok_and(|s| matches!(s.as_str(), "lab" | "real" | "ideal"))
            {
                let plant = plant_arg(ob)?;
                let mut scene = twolink::Scene::default_scene();
                scene.plant = plant;
                scene.output_gain = if plant.drive.is_some() { [1.0, 1.0] } else { scene.output_gain };
                scene
            } else {
                let p = convert::path(ob, "scene_or_plant")?;
                enter(py, move || Ok(twolink::Scene::from_toml(&p)?))?
            }
        }
    };
    let os = overshoot_pct.map(|o| real(o, "overshoot_pct")).transpose()?.unwrap_or(5.0);
    let settle = settling_s.filter(|s| !s.is_none()).map(|s| real(s, "settling_s")).transpose()?;
    let spec = control::tune_spec(os, settle).map_err(Error::Parameter)?;
    let out = out_dir.filter(|o| !o.is_none()).map(|o| convert::path(o, "out_dir")).transpose()?;
    let (report, params) = enter(py, move || {
        Ok(match &out {
            Some(dir) => {
                let r = control::tune_to_dir(&scene, &spec, dir, true)?;
                let p = control::read_control_toml(&dir.join("control.toml"))?;
                (r, p)
            }
            None => control::tune_scene(&scene, &spec)?,
        })
    })?;
    let d = to_py(py, &report)?.cast_into::<PyDict>()?;
    d.set_item("control_toml", control::control_toml(params, &report.scene))?;
    Ok(d)
}
