//! `plan identify` and `plan tune`, and what the Python binding's `identify`, `tune` and
//! `step_test` call: reading a logged run, writing the identified `[plant]` table, tuning the
//! scene's controllers into `control.toml`, `tune.json` and step-response figures.

use std::path::{Path, PathBuf};

use serde::Serialize;
use twolink_ctrl::{AntiWindup, ControlSpec, GainPreset, PidParams};
use twolink_kin::Arm;
use twolink_sim::{Drive, IdentLog, Identified, Other, TuneSpec, Tuned};

use crate::figures::{self, Line, Panel, Panels, thin};
use crate::output::Staging;
use crate::{Error, Result, Scene};

/// The columns `identify` needs from a `trajectory_<k>.csv` (SCENE.md).
pub const IDENT_COLUMNS: [&str; 5] = ["t_s", "q1_meas_rad", "q2_meas_rad", "cmd1", "cmd2"];

/// Reads the time, measured angles and commands of a logged run from a `trajectory_<k>.csv`
/// written by `plan` (or any CSV with the columns [`IDENT_COLUMNS`], e.g. recorded on a real
/// arm).
///
/// # Errors
/// [`Error::Log`] for an unreadable file, a missing column or a value that is not a number
/// (naming the line and column).
pub fn read_ident_log(path: &Path) -> Result<IdentLog> {
    let fail = |problem: String| Error::Log { path: path.to_path_buf(), problem };
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let mut lines = text.lines();
    let header: Vec<&str> =
        lines.next().ok_or_else(|| fail("the file is empty".into()))?.split(',').collect();
    let idx: Vec<usize> = IDENT_COLUMNS
        .iter()
        .map(|c| {
            header.iter().position(|h| h.trim() == *c).ok_or_else(|| {
                fail(format!(
                    "no column {c:?} (identify needs {}; `plan` writes them when it simulates)",
                    IDENT_COLUMNS.join(", ")
                ))
            })
        })
        .collect::<Result<_>>()?;
    let mut log = IdentLog::default();
    for (i, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let get = |c: usize| -> Result<f64> {
            let cell = cells.get(idx[c]).ok_or_else(|| fail(format!("line {}: too few columns", i + 2)))?;
            cell.trim().parse::<f64>().map_err(|_| {
                fail(format!("line {}, column {}: {cell:?} is not a number", i + 2, IDENT_COLUMNS[c]))
            })
        };
        log.t_s.push(get(0)?);
        log.q_meas_rad[0].push(get(1)?);
        log.q_meas_rad[1].push(get(2)?);
        log.command[0].push(get(3)?);
        log.command[1].push(get(4)?);
    }
    Ok(log)
}

/// Identifies the plant of `arm` from the log at `path` (see [`twolink_sim::identify`]).
///
/// # Errors
/// As [`read_ident_log`], and [`Error::Log`] when the fit is impossible.
pub fn identify_file(path: &Path, arm: &Arm) -> Result<Identified> {
    let log = read_ident_log(path)?;
    twolink_sim::identify(arm, &log)
        .map_err(|e| Error::Log { path: path.to_path_buf(), problem: e.to_string() })
}

/// The identified parameters as a `[plant]` table `plan` accepts: the lab preset with the drive's
/// torque per ampere (for the lab chain's volts per unit and amperes per volt), the rotor
/// inertia and the friction replaced; a breakaway that was not identified keeps the preset's
/// (raised to the Coulomb torque if below it).
pub fn plant_toml(id: &Identified) -> String {
    let d = Drive::lab();
    let lab = twolink_sim::Friction::lab();
    let j = &id.joints;
    let per_amp: [f64; 2] =
        std::array::from_fn(|k| j[k].torque_per_unit_nm / (d.volts_per_unit * d.amps_per_volt[k]));
    let coulomb: [f64; 2] = std::array::from_fn(|k| j[k].coulomb_nm.max(0.0));
    let breakaway: [f64; 2] =
        std::array::from_fn(|k| j[k].breakaway_nm.unwrap_or(lab.breakaway_nm[k]).max(coulomb[k]));
    let f = |v: [f64; 2]| format!("[{:.6}, {:.6}]", v[0], v[1]);
    // say which breakaway is the preset's rather than identified
    let unidentified: String = (0..2)
        .filter(|&k| j[k].breakaway_nm.is_none())
        .map(|k| {
            format!(
                "# breakaway_nm[{k}]: not identified (no clean slip out of a stuck phase in the log); the lab preset's, at least the Coulomb torque\n"
            )
        })
        .collect();
    format!(
        "# identified by `plan identify` (torque per unit of command: {:.4} / {:.4} N·m)\n{unidentified}\
         [plant]\npreset = \"lab\"\n\n[plant.friction]\nviscous_nm_s_rad = {}\ncoulomb_nm = {}\nbreakaway_nm = {}\n\n\
         [plant.drive]\ntorque_per_amp_nm = {}\nrotor_inertia_kg_m2 = {}\n",
        j[0].torque_per_unit_nm,
        j[1].torque_per_unit_nm,
        f(std::array::from_fn(|k| j[k].viscous_nm_s_rad.max(0.0))),
        f(coulomb),
        f(breakaway),
        f(per_amp),
        f(std::array::from_fn(|k| j[k].rotor_inertia_kg_m2.max(0.0))),
    )
}

/// The `[control]` table of tuned gains: the lab preset's structure with every gain, the output
/// limits and clamping anti-windup written out.
pub fn control_spec(params: [PidParams; 2]) -> ControlSpec {
    let pair = |f: fn(&PidParams) -> f64| Some([f(&params[0]), f(&params[1])]);
    ControlSpec {
        preset: GainPreset::Lab,
        anti_windup: AntiWindup::Clamping,
        p: pair(|k| k.p),
        i: pair(|k| k.i),
        d: pair(|k| k.d),
        n: pair(|k| k.n),
        b: pair(|k| k.b),
        c: pair(|k| k.c),
        output_limits: Some([
            [params[0].output_min, params[0].output_max],
            [params[1].output_min, params[1].output_max],
        ]),
        ..ControlSpec::default()
    }
}

/// Reads the `[control]` table of a `control.toml` (as `plan tune` writes it; a whole scene file
/// works too, its other tables ignored) and returns the two joints' parameters.
///
/// # Errors
/// [`Error::Log`] for an unreadable file, bad TOML, no `[control]` table or invalid gains.
pub fn read_control_toml(path: &Path) -> Result<[PidParams; 2]> {
    let fail = |problem: String| Error::Log { path: path.to_path_buf(), problem };
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let value: toml::Table = toml::from_str(&text).map_err(|e| fail(e.to_string()))?;
    let table = value.get("control").ok_or_else(|| fail("no [control] table".into()))?;
    let spec: ControlSpec = table.clone().try_into().map_err(|e: toml::de::Error| fail(e.to_string()))?;
    spec.params().map_err(|e| fail(e.to_string()))
}

/// What `tune.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct TuneReport {
    /// The scene tuned for.
    pub scene: String,
    /// The specs.
    pub spec: twolink_sim::TuneSpec,
    /// Per joint: gains, step metrics against the baseline's, worst case of the robustness
    /// check.
    pub joints: Vec<JointReport>,
    /// The tracking check on the scene's first found path (max abs error per joint, rad), tuned
    /// and baseline gains, when the scene has a path.
    pub tracking: Option<TrackingReport>,
    /// Step runs made.
    pub evaluations: usize,
    /// Wall time, seconds.
    pub elapsed_s: f64,
}

/// One joint in `tune.json`.
#[derive(Clone, Debug, Serialize)]
pub struct JointReport {
    /// 1 or 2.
    pub joint: usize,
    /// The tuned gains (ctrl's own serde form, output limits `null` for ±inf).
    pub gains: PidParams,
    /// The step search's optimum, before the tracking stage on the scene's path.
    pub step_gains: PidParams,
    /// Their step metrics.
    pub tuned: twolink_sim::StepSummary,
    /// The baseline (thesis lab) gains' metrics on the same plant, the baseline on both joints.
    pub thesis: twolink_sim::StepSummary,
    /// The worst plant variant.
    pub worst_case: twolink_sim::WorstCase,
    /// Whether the nominal specs are met.
    pub meets_spec: bool,
    /// Whether the worst case meets the robust overshoot bound.
    pub robust: bool,
}

/// Tracking on the scene's path.
#[derive(Clone, Debug, Serialize)]
pub struct TrackingReport {
    /// Max abs error per joint with the tuned gains, rad.
    pub tuned_max_abs_error_rad: [f64; 2],
    /// The same with the step search's optimum (before the tracking stage).
    pub step_optimum_max_abs_error_rad: [f64; 2],
    /// The same with the baseline gains.
    pub thesis_max_abs_error_rad: [f64; 2],
}

/// Tunes the controllers of `scene`'s plant (see [`twolink_sim::tune`]; the baseline is the
/// thesis' lab gains) and writes `control.toml`, `tune.json` and `step_1.png`, `step_2.png` (and
/// SVG copies with `svg`) into `out_dir`, atomically. The tracking check runs the tuned and the
/// baseline gains along the scene's first query's path (planned as `plan` plans it) when it has
/// one.
///
/// # Errors
/// [`Error::OutputDir`]/[`Error::Write`]/[`Error::Figure`] for the outputs, [`Error::Control`]
/// for a failed run.
pub fn tune_to_dir(scene: &Scene, spec: &TuneSpec, out_dir: &Path, svg: bool) -> Result<TuneReport> {
    let mut staging = Staging::new(out_dir)?;
    let (report, params) = tune_scene(scene, spec)?;
    let baseline = [PidParams::lab(0), PidParams::lab(1)];
    write_text(&mut staging, "control.toml", &control_toml(params, &report.scene))?;
    let json = serde_json::to_string_pretty(&report)
        .map_err(|e| Error::Write { path: out_dir.join("tune.json"), error: std::io::Error::other(e) })?;
    write_text(&mut staging, "tune.json", &json)?;
    for j in 0..2 {
        let fig = step_figure(scene, spec, j, params, baseline).map_err(|error| Error::Control { error })?;
        figures::render(&mut staging, &format!("step_{}", j + 1), &fig, svg)?;
    }
    staging.commit()?;
    Ok(report)
}

/// Tunes `scene`'s plant (see [`tune_to_dir`]) without writing anything: the report and the
/// tuned parameters.
///
/// # Errors
/// [`Error::Control`] for a failed run.
pub fn tune_scene(scene: &Scene, spec: &TuneSpec) -> Result<(TuneReport, [PidParams; 2])> {
    let t0 = std::time::Instant::now();
    let baseline = [PidParams::lab(0), PidParams::lab(1)];
    let ctl = |error| Error::Control { error };
    let path = first_path_trajectory(scene);
    let tuned = twolink_sim::tune(&scene.arm, &scene.plant, spec, baseline, path.as_ref()).map_err(ctl)?;
    let params = tuned.params();
    let tracking = match path {
        Some(traj) => {
            let track =
                |gains| twolink_sim::tracking(&scene.arm, &scene.plant, &traj, gains, false).map_err(ctl);
            let (t, b) = (track(params)?, track(baseline)?);
            let s = track([tuned.joints[0].step_params, tuned.joints[1].step_params])?;
            Some(TrackingReport {
                tuned_max_abs_error_rad: t.max_abs_rad,
                step_optimum_max_abs_error_rad: s.max_abs_rad,
                thesis_max_abs_error_rad: b.max_abs_rad,
            })
        }
        None => None,
    };
    Ok((report_of(scene, &tuned, tracking, t0.elapsed().as_secs_f64()), params))
}

/// The `control.toml` of tuned parameters: a `[control]` table `plan` accepts.
pub fn control_toml(params: [PidParams; 2], scene: &str) -> String {
    let table = toml::to_string(&ControlFile { control: control_spec(params) })
        .unwrap_or_else(|e| format!("# cannot write the table: {e}\n"));
    format!("# tuned by `plan tune` for {scene}\n{table}")
}

#[derive(Serialize)]
struct ControlFile {
    control: ControlSpec,
}

fn write_text(staging: &mut Staging, name: &str, text: &str) -> Result<()> {
    use std::io::Write;
    let path = staging.path(name);
    let mut w = staging.create(name)?;
    w.write_all(text.as_bytes()).and_then(|()| w.flush()).map_err(|error| Error::Write { path, error })
}

fn report_of(scene: &Scene, tuned: &Tuned, tracking: Option<TrackingReport>, elapsed_s: f64) -> TuneReport {
    let s = tuned.spec;
    let joints = (0..2)
        .map(|j| {
            let t = &tuned.joints[j];
            let k = t.params;
            JointReport {
                joint: j + 1,
                gains: k,
                step_gains: t.step_params,
                tuned: t.metrics,
                thesis: t.baseline,
                worst_case: t.worst.clone(),
                meets_spec: t.metrics.overshoot_pct <= s.overshoot_pct
                    && t.metrics.settling_time_2pct_s.is_some_and(|x| x <= s.settling_s[j]),
                robust: t.worst.metrics.overshoot_pct <= s.robust_overshoot_pct,
            }
        })
        .collect();
    TuneReport {
        scene: scene.spec.name.clone().unwrap_or_else(|| scene.path.display().to_string()),
        spec: s,
        joints,
        tracking,
        evaluations: tuned.joints.iter().map(|j| j.evaluations).sum(),
        elapsed_s,
    }
}

/// The first query's path timed by the scene (planned as `plan` does), if it has one.
fn first_path_trajectory(scene: &Scene) -> Option<twolink_ctrl::Trajectory> {
    crate::pipeline::first_path_trajectory(scene)
}

fn step_figure(
    scene: &Scene,
    spec: &TuneSpec,
    j: usize,
    tuned: [PidParams; 2],
    baseline: [PidParams; 2],
) -> twolink_sim::Result<Panels> {
    let target = spec.step_rad[j];
    let dur = (3.0 * spec.settling_s[j]).max(3.0);
    let run = |g| twolink_sim::step_test(&scene.arm, &scene.plant, j, target, g, Other::Held, dur);
    let (a, b) = (run(tuned)?, run(baseline)?);
    let line = |label: &str, color, r: &twolink_sim::Run, dashed| Line {
        label: label.into(),
        color,
        points: thin(&r.samples, 2500).iter().map(|x| (x.t_s, x.measured[j])).collect(),
        dashed,
    };
    let band = |label: &str, v: f64| Line {
        label: label.into(),
        color: plotters::style::RGBColor(150, 150, 150),
        points: vec![(0.0, v), (dur, v)],
        dashed: true,
    };
    let cmd = |label: &str, color, r: &twolink_sim::Run, dashed| Line {
        label: label.into(),
        color,
        points: thin(&r.samples, 2500).iter().map(|x| (x.t_s, x.command[j])).collect(),
        dashed,
    };
    let (c_t, c_b) = (plotters::style::RGBColor(31, 119, 180), plotters::style::RGBColor(214, 39, 40));
    Ok(Panels {
        title: format!(
            "Joint {}: step 0 → {target:.4} rad on the {} plant",
            j + 1,
            twolink_kin::name::serde_name(&scene.spec.plant.preset)
        ),
        panels: vec![
            Panel {
                title: "measured angle".into(),
                y_desc: format!("q{} (rad)", j + 1),
                lines: vec![
                    line("tuned", c_t, &a, false),
                    line("thesis lab gains", c_b, &b, true),
                    band("±2 % band", target * 1.02),
                    band("", target * 0.98),
                ],
            },
            Panel {
                title: "command".into(),
                y_desc: format!("u{}", j + 1),
                lines: vec![cmd("tuned", c_t, &a, false), cmd("thesis lab gains", c_b, &b, true)],
            },
        ],
        width: 1000,
        panel_height: 300,
    })
}

/// A gains argument of `step_test`: a preset name, or the path of a `control.toml`.
///
/// # Errors
/// As [`read_control_toml`].
pub fn gains_from_name_or_file(arg: &str) -> Result<[PidParams; 2]> {
    match arg {
        "lab" | "real" => Ok(GainPreset::Lab.params()),
        "sim" => Ok(GainPreset::Sim.params()),
        path => read_control_toml(&PathBuf::from(path)),
    }
}

/// The tuning specs of `plan tune`: `overshoot_pct` for both joints, `settling_s` for both
/// (default 1.5 s and 1.0 s).
///
/// # Errors
/// A message naming the option when a value is not finite and positive.
pub fn tune_spec(overshoot_pct: f64, settling_s: Option<f64>) -> std::result::Result<TuneSpec, String> {
    if !(overshoot_pct.is_finite() && overshoot_pct > 0.0) {
        return Err(format!("--overshoot {overshoot_pct} must be a positive percentage"));
    }
    if let Some(s) = settling_s
        && !(s.is_finite() && s > 0.0)
    {
        return Err(format!("--settling {s} must be a positive number of seconds"));
    }
    let d = TuneSpec::default();
    Ok(TuneSpec {
        overshoot_pct,
        settling_s: settling_s.map_or(d.settling_s, |s| [s, s]),
        robust_overshoot_pct: d.robust_overshoot_pct.max(overshoot_pct),
        ..d
    })
}

/// Writes `text` to `path` through a temporary file in the same folder, renamed at the end.
///
/// # Errors
/// [`Error::Write`].
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    use std::io::Write;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let fail = |error| Error::Write { path: path.to_path_buf(), error };
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(fail)?;
    tmp.write_all(text.as_bytes()).map_err(fail)?;
    tmp.persist(path).map_err(|e| fail(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use twolink_sim::{Friction, Identified, JointIdent};

    use super::plant_toml;

    #[test]
    fn plant_toml_says_which_breakaway_is_the_presets() {
        let joint = |breakaway_nm| JointIdent {
            torque_per_unit_nm: 2.0,
            rotor_inertia_kg_m2: 0.02,
            viscous_nm_s_rad: 0.37,
            coulomb_nm: 0.45,
            breakaway_nm,
            samples: 1000,
            slips: 3,
            rms_residual_nm: 0.01,
        };
        let text = plant_toml(&Identified { joints: [joint(Some(0.6)), joint(None)] });
        assert!(text.contains("# breakaway_nm[1]: not identified") && !text.contains("breakaway_nm[0]:"));
        let table: toml::Table = toml::from_str(&text).unwrap();
        let got = table["plant"]["friction"]["breakaway_nm"].as_array().unwrap();
        let got: Vec<f64> = got.iter().map(|v| v.as_float().unwrap()).collect();
        // joint 1 as identified; joint 2 the lab preset's, raised to the Coulomb torque
        let preset = Friction::lab().breakaway_nm[1].max(0.45);
        assert!((got[0] - 0.6).abs() < 1e-6 && (got[1] - preset).abs() < 1e-6, "{got:?}");
    }
}
