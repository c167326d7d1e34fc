//! The committed scenes, run through the binary, and their outputs checked.

use std::collections::BTreeMap;
use std::path::Path;

use twolink::cspace::CSpace;
use twolink::kin::{JointPos, interpolate};
use twolink::prm::Source;
use twolink::{QueryKind, Scene, Summary};

use crate::common::{plan_in, png_size, read_npy_u8, repo, summary};

/// Runs `plan` on a committed scene (or the default with `None`) into a fresh folder.
fn run(scene: Option<&str>, extra: &[&str]) -> (tempfile::TempDir, Summary, serde_json::Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut cmd = plan_in(&repo());
    if let Some(s) = scene {
        cmd.arg(format!("scenes/{s}"));
    }
    let output = cmd.arg("--out").arg(&out).args(extra).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "plan {scene:?} failed: {stderr}");
    let (s, raw) = summary(&out);
    (dir, s, raw, stderr)
}

/// The fields SCENE.md fixes, read from the raw JSON.
fn check_fixed_fields(raw: &serde_json::Value) {
    let cs = &raw["cspace"];
    assert!(cs["resolution_deg"].is_f64() && cs["free_fraction"].is_f64());
    assert_eq!(cs["shape"].as_array().map(Vec::len), Some(2));
    for q in raw["queries"].as_array().expect("queries is a list") {
        assert!(q["found"].is_boolean());
        assert!(q["waypoints_rad"].is_array());
        assert!(q["joint_length_rad"].is_number() && q["tip_length_m"].is_number());
        assert_eq!(q["reason"].is_null(), q["found"].as_bool().unwrap(), "reason is null exactly when found");
    }
    for k in ["cspace", "roadmap", "queries"] {
        assert!(raw["timing_ms"][k].as_f64().is_some_and(|v| v >= 0.0), "timing_ms.{k}");
    }
}

/// Everything about a finished run that can be checked without the sim.
fn check_outputs(scene_file: &Path, out: &Path, s: &Summary, raw: &serde_json::Value) {
    check_fixed_fields(raw);
    let scene = Scene::from_toml(scene_file).unwrap();
    assert_eq!(s.queries.len(), scene.queries.len());
    // cspace.npy against a fresh build, cell by cell (row i ↔ q1, column j ↔ q2)
    let cs = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).unwrap();
    let (shape, data) = read_npy_u8(&out.join("cspace.npy"));
    assert_eq!(shape, cs.shape());
    assert_eq!(s.cspace.shape, cs.shape());
    for i in (0..shape[0]).step_by(7) {
        for j in 0..shape[1] {
            assert_eq!(data[i * shape[1] + j] == 1, cs.is_free_cell(i, j), "cell ({i}, {j})");
        }
    }
    let free = data.iter().filter(|&&v| v == 1).count() as f64 / data.len() as f64;
    assert!((free - s.cspace.free_fraction).abs() < 1e-12);
    for (k, q) in s.queries.iter().enumerate() {
        if !q.found {
            assert!(q.waypoints_rad.is_empty());
            continue;
        }
        // the path from summary.json, re-checked through cspace: the exact segment check and the
        // exact point checker
        let path: Vec<JointPos> = q.waypoints_rad.iter().map(|&w| JointPos::from(w)).collect();
        assert_eq!(path[0].to_array(), scene.queries[k].start.to_array(), "query {k} starts at its start");
        for w in path.windows(2) {
            assert!(cs.segment_free_exact(w[0], w[1]), "query {k}: segment {:?} is not free", w);
            let n = ((w[1] - w[0]).to_vector().amax() / 0.25f64.to_radians()).ceil().max(1.0) as usize;
            for i in 0..=n {
                let p = interpolate(w[0], w[1], i as f64 / n as f64);
                assert!(cs.checker().is_free_exact(p, scene.cspace.margin_m), "query {k}: {p} collides");
            }
        }
        let lengths = twolink::kin::JointMetric::default().path_length(&path);
        assert!((lengths - q.joint_length_rad).abs() < 1e-9);
        assert!((scene.arm.tip_path_length(&path) - q.tip_length_m).abs() < 1e-9);
        // the reference table: header and one row per sample
        let csv = std::fs::read_to_string(out.join(format!("trajectory_{k}.csv"))).unwrap();
        let mut lines = csv.lines();
        let header = lines.next().unwrap();
        assert!(
            header.starts_with("t_s,q1_rad,qd1_rad_s,qdd1_rad_s2,q2_rad,qd2_rad_s,qdd2_rad_s2"),
            "{header}"
        );
        let traj = q.trajectory.as_ref().unwrap();
        assert_eq!(lines.count(), traj.samples);
        let first: Vec<f64> = csv.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(first[0], 0.0);
        assert!((first[1] - path[0].q1).abs() < 1e-12 && (first[4] - path[0].q2).abs() < 1e-12);
        png_size(&out.join(format!("torque_{k}.png")));
    }
    for f in ["cspace.png", "workspace.png"] {
        let (w, h) = png_size(&out.join(f));
        assert!(w >= 600 && h >= 600, "{f} is {w}×{h}");
    }
    // every listed file exists, and nothing else but them (no staging left behind)
    let mut on_disk: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    assert_eq!(on_disk, s.files);
}

#[test]
fn every_committed_scene_runs_and_its_outputs_check_out() {
    let mut scenes: Vec<String> = std::fs::read_dir(repo().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 4, "{scenes:?}");
    for name in &scenes {
        let (dir, s, raw, stderr) = run(Some(name), &["--no-sim", "--no-svg"]);
        check_outputs(&repo().join("scenes").join(name), &dir.path().join("out"), &s, &raw);
        for q in s.queries.iter().filter(|q| !q.found) {
            assert!(
                stderr.contains(&format!("query {}", q.index)),
                "{name}: unsolved query {} not on stderr",
                q.index
            );
        }
    }
}

#[test]
fn the_default_scene_runs_with_the_plant_and_logs() {
    let (dir, s, raw, stderr) = run(None, &[]);
    // stderr is not a terminal here: no progress display, and nothing unsolved to report
    assert!(stderr.is_empty(), "{stderr}");
    let out = dir.path().join("out");
    check_outputs(&repo().join("scenes/lab_bottle.toml"), &out, &s, &raw);
    assert_eq!(s.scene_path, twolink::DEFAULT_SCENE_NAME);
    assert!(s.queries[0].found, "{:?}", s.queries[0].reason);
    assert_eq!(s.queries[0].source, Some(Source::Astar));
    // the enums of the summary are written as the scene file spells them
    assert_eq!(raw["queries"][0]["source"], "astar");
    assert_eq!(raw["queries"][0]["kind"], "goal_rad");
    assert_eq!(raw["queries"][0]["run"]["plant"], "lab");
    assert_eq!(raw["cspace"]["collision"], "full-link");
    assert!(s.queries[0].waypoints_rad.len() >= 3, "the path must bend around the bottle");
    assert!(s.roadmap.stats.counts.nodes == 1000 && s.roadmap.stats.counts.edges > 0);
    for q in s.queries.iter().filter(|q| q.found) {
        check_run(
            &out,
            q.index,
            s.queries[q.index].run.as_ref().unwrap(),
            q.trajectory.as_ref().unwrap().samples,
        );
    }
}

/// A closed-loop run's outputs: the CSV's sim columns, the MCAP log read back, the figure.
fn check_run(out: &Path, k: usize, run: &twolink::RunSummary, samples: usize) {
    let csv = std::fs::read_to_string(out.join(format!("trajectory_{k}.csv"))).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 7 + twolink::sim::COLUMNS.len());
    assert_eq!(&header[7..], &twolink::sim::COLUMNS[..]);
    // the tracking error column is the reference minus the true angle, row by row
    let (e1, q1t) = (
        header.iter().position(|h| *h == "e1_rad").unwrap(),
        header.iter().position(|h| *h == "q1_true_rad").unwrap(),
    );
    let mut max_e = [0.0f64; 2];
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!((v[1] - v[q1t] - v[e1]).abs() < 1e-12);
        max_e[0] = max_e[0].max(v[e1].abs());
        max_e[1] = max_e[1].max(v[e1 + 1].abs());
    }
    assert!((max_e[0] - run.max_abs_error_rad[0]).abs() < 1e-12, "{max_e:?} vs {:?}", run.max_abs_error_rad);
    assert!(!run.collided, "query {k}: the measured motion touched an obstacle");
    // the MCAP log, read back with the mcap crate
    let bytes = std::fs::read(out.join(format!("run_{k}.mcap"))).unwrap();
    let mut counts = BTreeMap::<String, usize>::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        *counts.entry(m.unwrap().channel.topic.clone()).or_default() += 1;
    }
    // a planned run logs every topic: the scene and the C-space image too
    for t in twolink::sim::Topic::ALL.map(|t| t.name()) {
        assert!(counts.get(t).is_some_and(|&n| n > 0), "topic {t} missing: {counts:?}");
    }
    // the default rates: /control every 4th step, /joint_states every 10th (t = 0 included)
    let o = twolink::sim::LogOptions::default();
    assert_eq!(counts["/control"], samples.div_ceil(o.signals_every as usize), "{counts:?}");
    assert_eq!(counts["/joint_states"], samples.div_ceil(o.frames_every as usize), "{counts:?}");
    png_size(&out.join(format!("tracking_{k}.png")));
}

#[test]
fn a_given_path_is_checked_timed_run_and_logged_like_a_planned_one() {
    let (dir, s, _, _) = run(Some("thesis-boxes.toml"), &["--no-svg"]);
    let out = dir.path().join("out");
    // the planned query: the thesis' random walk finds a way around the boxes
    assert!(s.queries[0].found, "{:?}", s.queries[0].reason);
    assert_eq!(s.queries[0].source, Some(Source::RandomWalk));
    let q = &s.queries[1];
    assert_eq!(q.kind, QueryKind::WaypointsRad);
    assert_eq!(q.source, Some(Source::Given));
    assert!(q.found, "{:?}", q.reason);
    assert_eq!(q.waypoints_rad.len(), 4);
    let traj = q.trajectory.as_ref().unwrap();
    // the thesis gave each of the 3 segments sumTime/4 (SPEC §3)
    assert_eq!(traj.segment_durations_s, [2.5, 2.5, 2.5]);
    assert_eq!(traj.samples, 10_001);
    // SPEC §3 check values (appendix 8.5), through the whole pipeline: row t = 0.001 s
    let csv = std::fs::read_to_string(out.join("trajectory_1.csv")).unwrap();
    let row: Vec<f64> = csv.lines().nth(2).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(row[0], 0.001);
    assert_eq!(format!("{:.4e}", row[2]), "-1.6742e-6");
    assert_eq!(format!("{:.4}", row[3]), "-0.0033");
    assert_eq!(format!("{:.4e}", row[5]), "-7.5338e-6");
    assert_eq!(format!("{:.4}", row[6]), "-0.0151");
    let r = q.run.as_ref().unwrap();
    // SPEC §6: in the thesis' simulation joint 1 lagged less than 0.1 rad; our ideal plant with
    // the sim gains lags 0.12 rad on this fast path (3.9 rad of joint 1 in 2.5 s): same order
    assert!(r.max_abs_error_rad[0] < 0.2 && r.max_abs_error_rad[1] < 0.2, "{:?}", r.max_abs_error_rad);
    // joint boxes only: the measured motion's clearance is 0 (inside a box) or none at all
    check_run(&out, 1, r, traj.samples);
}

#[test]
fn unsolvable_queries_are_reported_and_the_others_still_run() {
    let (_dir, s, _, stderr) = run(Some("shapes.toml"), &["--no-sim", "--no-figures"]);
    for k in 0..3 {
        assert!(s.queries[k].found, "query {k}: {:?}", s.queries[k].reason);
    }
    let reason = |k: usize| s.queries[k].reason.clone().unwrap_or_default();
    assert!(!s.queries[3].found && reason(3).contains("outside the reachable annulus"), "{}", reason(3));
    assert!(
        !s.queries[4].found && reason(4).contains(r#"hits obstacles[0] (circle "post")"#),
        "{}",
        reason(4)
    );
    assert!(!s.queries[5].found && reason(5).starts_with("start "), "{}", reason(5));
    assert!(reason(5).contains(r#"link 2 hits obstacles[1] (rect "shelf")"#), "{}", reason(5));
    for k in 3..6 {
        assert!(stderr.contains(&format!("query {k} (")), "{stderr}");
        assert!(s.queries[k].goal_xy_m.is_some() || k == 5);
    }
    // the XY goal with an elbow resolved to that branch (up: q2 < 0), and the path ends there
    let scene = Scene::from_toml(repo().join("scenes/shapes.toml")).unwrap();
    let g = s.queries[1].goal_rad.unwrap();
    assert!(g[1] < 0.0);
    assert_eq!(*s.queries[1].waypoints_rad.last().unwrap(), g);
    let tip = scene.arm.tip(JointPos::from(g));
    assert!((tip.x + 0.60).abs() < 1e-9 && (tip.y - 0.10).abs() < 1e-9);
    // without an elbow: the collision-free IK solution closest to the start
    let g = JointPos::from(s.queries[2].goal_rad.unwrap());
    let start = scene.queries[2].start;
    let tip = scene.arm.tip(g);
    assert!((tip.x - 0.10).abs() < 1e-9 && (tip.y + 0.55).abs() < 1e-9);
    let metric = twolink::kin::JointMetric::default();
    let cs = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).unwrap();
    assert!(cs.is_free(g));
    for other in scene.arm.ik_valid(tip).unwrap().into_iter().filter(|q| cs.is_free(*q)) {
        assert!(metric.distance(start, g) <= metric.distance(start, other) + 1e-12);
    }
}

#[test]
fn the_same_scene_and_seed_give_the_same_answers() {
    let (_a, s1, _, _) = run(Some("shapes.toml"), &["--no-sim", "--no-figures", "--seed", "5"]);
    let (_b, s2, _, _) = run(Some("shapes.toml"), &["--no-sim", "--no-figures", "--seed", "5"]);
    let strip = |s: &Summary| {
        s.queries.iter().map(|q| (q.found, q.waypoints_rad.clone(), q.reason.clone())).collect::<Vec<_>>()
    };
    assert_eq!(strip(&s1), strip(&s2));
    assert_eq!(s1.roadmap.stats, s2.roadmap.stats);
    assert_eq!(s1.roadmap.stats.seed, 5);
}

#[test]
fn a_saved_roadmap_is_reused_and_gives_the_same_answers() {
    let (dir, s1, _, _) = run(None, &["--no-sim", "--no-figures"]);
    let saved = dir.path().join("out/roadmap.json");
    let (_b, s2, _, _) = run(None, &["--no-sim", "--no-figures", "--roadmap", saved.to_str().unwrap()]);
    assert_eq!(s2.roadmap.loaded_from.as_deref(), saved.to_str());
    assert_eq!(
        (s1.roadmap.stats.counts.nodes, s1.roadmap.stats.counts.edges),
        (s2.roadmap.stats.counts.nodes, s2.roadmap.stats.counts.edges)
    );
    assert_eq!(s1.queries[0].waypoints_rad, s2.queries[0].waypoints_rad);
    // on another scene it is refused as bad input
    let out = plan_in(&repo())
        .args(["scenes/shapes.toml", "--no-sim", "--out"])
        .arg(dir.path().join("other"))
        .arg("--roadmap")
        .arg(&saved)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("different scene") && stderr.lines().count() == 1, "{stderr}");
    assert!(!dir.path().join("other/summary.json").exists());
}

#[test]
fn every_search_method_answers_the_default_query() {
    for (method, source) in
        [("astar", Source::Astar), ("random-walk", Source::RandomWalk), ("grid", Source::Grid)]
    {
        let (_d, s, raw, _) = run(None, &["--no-sim", "--no-figures", "--method", method]);
        let q = &s.queries[0];
        assert!(q.found, "{method}: {:?}", q.reason);
        assert_eq!(q.source, Some(source));
        assert_eq!(raw["queries"][0]["source"], method);
    }
}

#[test]
fn quiet_prints_nothing_and_the_summary_names_each_query() {
    let dir = tempfile::tempdir().unwrap();
    let loud = plan_in(&repo())
        .args(["--no-sim", "--no-figures", "--out"])
        .arg(dir.path().join("a"))
        .output()
        .unwrap();
    let text = String::from_utf8(loud.stdout).unwrap();
    assert!(text.contains("query 0 (around the bottle): found by astar"), "{text}");
    assert!(text.contains("C-space: 351 × 351 cells"), "{text}");
    let quiet = plan_in(&repo())
        .args(["--no-sim", "--no-figures", "-q", "--out"])
        .arg(dir.path().join("b"))
        .output()
        .unwrap();
    assert!(quiet.status.success() && quiet.stdout.is_empty() && quiet.stderr.is_empty());
}

#[test]
fn example_prints_the_default_scene() {
    let out = plan_in(&repo()).arg("--example").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let printed = Scene::from_str(&text, "example.toml".as_ref(), ".".as_ref()).unwrap();
    assert_eq!(printed.spec, Scene::default_scene().spec);
    // and the serialised form round-trips too
    let round = Scene::from_str(&printed.to_toml(), "x.toml".as_ref(), ".".as_ref()).unwrap();
    assert_eq!(round.spec, printed.spec);
}

#[test]
fn help_tells_a_new_user_what_to_run_and_what_comes_out() {
    let out = plan_in(&repo()).arg("--help").output().unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "--out",
        "--seed",
        "--plant",
        "--method",
        "--no-sim",
        "--quiet",
        "--example",
        "summary.json",
        "docs/scene.md",
        "Exit codes",
    ] {
        assert!(help.contains(needle), "--help lacks {needle}");
    }
}

/// Found while triaging a `pipeline` fuzz report (docs/fuzzing.md): a query whose start is its
/// goal is answered with one waypoint, which ctrl cannot time (it needs two), and the whole run
/// failed with "a trajectory needs at least 2 waypoints". Under `limits` timing the reference of
/// such a path lasts 0 s, which the closed loop refused.
#[test]
fn a_query_whose_start_is_its_goal_is_found_timed_and_run() {
    for trajectory in ["", "[trajectory]\ntiming = \"limits\"\nmax_velocity_rad_s = [1.0, 1.0]\n"] {
        let text = format!(
            "[arm]\npreset = \"sim\"\n[roadmap]\nnodes = 100\n{trajectory}[[queries]]\nstart_rad = [0.5, 0.5]\ngoal_rad = [0.5, 0.5]\n"
        );
        let scene = Scene::from_str(&text, "same.toml".as_ref(), ".".as_ref()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let options = twolink::Options { figures: false, ..twolink::Options::default() };
        let s = twolink::plan(&scene, &dir.path().join("out"), &options, &mut ()).unwrap();
        let q = &s.queries[0];
        assert!(q.found && q.waypoints_rad == [[0.5, 0.5]], "{q:?}");
        assert!(q.trajectory.is_some() && q.run.is_some(), "{trajectory}");
    }
}
