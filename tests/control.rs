//! Issue 17's tracking goal, end to end through the root library: the default scene with
//! `timing = "smooth"` on the lab plant (friction, stiction, drive, encoders, noise) tracks within
//! 0.01 rad at worst with the plant-aware feed-forward (kin's rigid arm plus the plant's rotor
//! inertia and friction), and feedback alone does not reach it. And `plan identify` and
//! `plan tune` from the command line: the tables they write are ones a scene accepts, and what
//! they hold is checked against the lab plant's constants and against the scene run with them.

use twolink::{Options, Scene, compute};

use crate::common::plan_in;

/// The default scene with its `[plant]` or `[control]` table (the header and its one line,
/// `preset = "lab"`) replaced by `table`.
fn default_scene_with(header: &str, table: &str) -> Scene {
    let mut text = twolink::DEFAULT_SCENE_TOML.to_string();
    let start = text.find(&format!("\n{header}\n")).expect("the default scene has the table") + 1;
    let body = start + header.len() + 1;
    let end = body + text[body..].find('\n').unwrap() + 1;
    assert!(text[body..end].starts_with("preset = "), "{}", &text[body..end]);
    text.replace_range(start..end, "");
    text.push('\n');
    text.push_str(table);
    Scene::from_str(&text, "with.toml".as_ref(), ".".as_ref()).unwrap()
}

/// The worst tracking error of each joint on the default scene with smooth timing, with or
/// without the feed-forward.
fn worst_error_rad(feedforward: bool) -> [f64; 2] {
    let text = twolink::DEFAULT_SCENE_TOML
        .replace("timing = \"thesis\"", "timing = \"smooth\"")
        .replace("[control]\n", &format!("[control]\nfeedforward = {feedforward}\n"));
    let scene = Scene::from_str(&text, "smooth.toml".as_ref(), ".".as_ref()).unwrap();
    let options = Options { figures: false, svg: false, ..Options::default() };
    let planned = compute(&scene, &options, &mut ()).unwrap();
    let run = planned.summary.queries[0].run.as_ref().expect("the default query is found and run");
    assert!(!run.collided);
    run.max_abs_error_rad
}

#[test]
fn smooth_motion_with_the_plant_aware_feedforward_tracks_within_a_hundredth_of_a_radian() {
    let with = worst_error_rad(true);
    assert!(with.iter().all(|e| *e <= 0.01), "with the plant-aware feed-forward: {with:?} rad");
    let without = worst_error_rad(false);
    eprintln!(
        "smooth timing, lab plant, worst error: {with:?} rad with the plant-aware feed-forward, {without:?} rad without"
    );
    assert!(without.iter().any(|e| *e > 0.01), "feedback alone: {without:?} rad");
}

#[test]
fn plan_identify_prints_a_plant_table_that_recovers_the_lab_plant() {
    let dir = tempfile::tempdir().unwrap();
    let run = plan_in(dir.path()).args(["--out", "out", "--no-figures"]).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let out = plan_in(dir.path())
        .args(["identify", "out/trajectory_0.csv", "--out", "plant.toml"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8(out.stdout).unwrap();
    assert_eq!(std::fs::read_to_string(dir.path().join("plant.toml")).unwrap(), table);
    // the lab plant's constants (crates/sim/src/params.rs): within 10 %
    let parsed: toml::Table = toml::from_str(&table).unwrap();
    let plant = &parsed["plant"];
    for (section, key, truth) in [
        ("friction", "viscous_nm_s_rad", [0.37, 0.41]),
        ("friction", "coulomb_nm", [0.45, 0.052]),
        ("friction", "breakaway_nm", [0.61, 0.13]),
        ("drive", "torque_per_amp_nm", [0.628, 0.835]),
        ("drive", "rotor_inertia_kg_m2", [0.020, 0.010]),
    ] {
        let got = plant[section][key].as_array().unwrap();
        for j in 0..2 {
            let g = got[j].as_float().unwrap();
            assert!(
                (g - truth[j]).abs() <= 0.10 * truth[j],
                "{section}.{key}[{j}] = {g}, truth {}",
                truth[j]
            );
        }
    }
    // a scene takes the table as its [plant]
    let scene = default_scene_with("[plant]", &table);
    let f = scene.plant.friction.unwrap();
    let want = plant["friction"]["breakaway_nm"].as_array().unwrap();
    assert_eq!(f.breakaway_nm[1], want[1].as_float().unwrap());
    // a log that is not one: exit 2, the field named
    std::fs::write(dir.path().join("bad.csv"), "t_s,q1_meas_rad\n0,0\n").unwrap();
    let bad = plan_in(dir.path()).args(["identify", "bad.csv"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8(bad.stderr).unwrap();
    assert!(err.contains("bad.csv") && err.contains("q2_meas_rad"), "{err}");
}

#[test]
fn plan_tune_writes_gains_a_scene_accepts_and_that_meet_the_step_specs() {
    let dir = tempfile::tempdir().unwrap();
    let out = plan_in(dir.path()).args(["tune", "--out", "tuned", "--no-svg"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for name in ["control.toml", "tune.json", "step_1.png", "step_2.png"] {
        assert!(dir.path().join("tuned").join(name).is_file(), "{name}");
    }
    let table = std::fs::read_to_string(dir.path().join("tuned/control.toml")).unwrap();
    let scene = default_scene_with("[control]", &table);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tuned/tune.json")).unwrap()).unwrap();
    // rerun each joint's step with the scene's gains (the table read back), judged by ctrl's
    // step metrics: the specs of the issue (joint 1 π/4, joint 2 π/2; ≤ 5 %, 1.5 s and 1.0 s)
    for (j, (target, settle_max, duration)) in
        [(std::f64::consts::FRAC_PI_4, 1.5, 3.75), (std::f64::consts::FRAC_PI_2, 1.0, 2.5)]
            .into_iter()
            .enumerate()
    {
        let gains = scene.control;
        let run = twolink::sim::step_test(
            &scene.arm,
            &scene.plant,
            j,
            target,
            gains,
            twolink::sim::Other::Held,
            duration,
        )
        .unwrap();
        let m = run.step_metrics(j, 0.0, target).unwrap();
        assert!(m.overshoot_pct <= 5.0, "joint {}: overshoot {} %", j + 1, m.overshoot_pct);
        assert!(m.settling_time_2pct_s.is_some_and(|t| t <= settle_max), "joint {}: {m:?}", j + 1);
        let reported = &report["joints"][j]["tuned"];
        assert!((reported["overshoot_pct"].as_f64().unwrap() - m.overshoot_pct).abs() < 1e-9);
        assert_eq!(report["joints"][j]["meets_spec"], true);
    }
}
