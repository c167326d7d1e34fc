//! Invalid input: exit code 2, one line on stderr naming the file, line and field (snapshotted),
//! and no output files.

use crate::common::plan_in;

const QUERY: &str = "[[queries]]\nstart_rad = [0.0, 0.0]\ngoal_rad = [1.0, 0.5]\n";

/// Runs `plan bad.toml --out out <extra>` in a fresh folder holding `scene` as `bad.toml`;
/// returns stderr after checking the exit code, the single line and the absence of outputs.
fn reject(scene: Option<&str>, extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = plan_in(dir.path());
    if let Some(text) = scene {
        std::fs::write(dir.path().join("bad.toml"), text).unwrap();
        cmd.arg("bad.toml");
    }
    let out = cmd.args(["--out", "out"]).args(extra).output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(out.stdout.is_empty());
    let out_dir = dir.path().join("out");
    if out_dir.is_dir() {
        let left: Vec<_> = std::fs::read_dir(&out_dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(left.is_empty(), "files left behind: {left:?}");
    }
    stderr
}

macro_rules! bad {
    ($name:ident, $scene:expr) => {
        bad!($name, $scene, &[]);
    };
    ($name:ident, $scene:expr, $extra:expr) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(stringify!($name), reject($scene, $extra));
        }
    };
}

bad!(missing_file, None, &["nope.toml"]);
bad!(toml_syntax, Some("[arm\npreset = \"lab\"\n"));
bad!(unknown_field, Some("[cspace]\nresolution = 1.0\n"));
bad!(unknown_table, Some("[roadmaps]\nnodes = 10\n"));
bad!(
    unknown_obstacle_field,
    Some("[[obstacles]]\nkind = \"circle\"\ncenter_m = [0.5, 0.1]\nradius = 0.04\n")
);
bad!(unknown_obstacle_kind, Some("[[obstacles]]\nkind = \"sphere\"\ncenter_m = [0.5, 0.1]\n"));
bad!(missing_obstacle_field, Some("[[obstacles]]\nkind = \"circle\"\ncenter_m = [0.5, 0.1]\n"));
bad!(mistyped_field, Some("[arm]\nlink_lengths_m = [0.45, \"long\"]\n"));
bad!(mistyped_enum, Some("[search]\nmethod = \"dijkstra\"\n"));
bad!(
    nan_value,
    Some("[[obstacles]]\nkind = \"circle\"\nname = \"bottle\"\ncenter_m = [0.5, nan]\nradius_m = 0.04\n")
);
bad!(negative_length, Some("name = \"x\"\n\n[arm]\npreset = \"lab\"\nlink_lengths_m = [0.45, -0.3]\n"));
bad!(
    negative_radius,
    Some(
        "[[obstacles]]\nkind = \"circle\"\ncenter_m = [0.5, 0.1]\nradius_m = 0.04\n\n[[obstacles]]\nkind = \"circle\"\nname = \"cup\"\ncenter_m = [0.5, 0.1]\nradius_m = -0.04\n"
    )
);
bad!(limits_beyond_180, Some("[arm]\njoint_limits_deg = [[-190.0, 175.0], [-175.0, 175.0]]\n"));
bad!(limits_not_ordered, Some("[arm]\njoint_limits_deg = [[-175.0, 175.0], [90.0, -90.0]]\n"));
bad!(
    start_beyond_limits,
    Some(&format!("{QUERY}\n[[queries]]\nstart_rad = [3.1, 0.0]\ngoal_rad = [1.0, 0.5]\n"))
);
bad!(goal_beyond_limits, Some("[[queries]]\nstart_rad = [0.0, 0.0]\ngoal_rad = [1.0, -3.1]\n"));
bad!(
    waypoint_beyond_limits,
    Some("[[queries]]\nstart_rad = [0.0, 0.0]\nwaypoints_rad = [[1.0, 0.5], [3.14, 0.0]]\n")
);
bad!(two_goals, Some("[[queries]]\nstart_rad = [0.0, 0.0]\ngoal_rad = [1.0, 0.5]\ngoal_xy_m = [0.5, 0.2]\n"));
bad!(no_goal, Some("[[queries]]\nstart_rad = [0.0, 0.0]\n"));
bad!(elbow_without_xy, Some("[[queries]]\nstart_rad = [0.0, 0.0]\ngoal_rad = [1.0, 0.5]\nelbow = \"up\"\n"));
bad!(resolution_too_fine, Some("[cspace]\nresolution_deg = 0.001\n"));
bad!(resolution_too_coarse, Some("[cspace]\nresolution_deg = 45.0\n"));
bad!(resolution_negative, Some("[cspace]\nresolution_deg = -1.0\n"));
bad!(trajectory_duration, Some("[trajectory]\nduration_s = 0.0\n"));
bad!(control_gain, Some("[control]\nn = [100.0, -5.0]\n"));
bad!(sample_time_mismatch, Some("[control]\nsample_time_s = 0.002\n"));
bad!(plant_field, Some("[plant]\npreset = \"lab\"\n[plant.drive]\ncommand_limit = -1.0\n"));
bad!(
    plant_override_conflict,
    Some("[plant]\npreset = \"lab\"\n[plant.drive]\ncommand_limit = 2.0\n"),
    &["--plant", "ideal"]
);
// the lab plant's drive converts the controller output: a torque factor cannot apply
bad!(
    output_to_torque_with_a_drive,
    Some("[control]\noutput_to_torque_nm = [2.0, 2.0]\n[plant]\npreset = \"lab\"\n")
);
bad!(roadmap_field, Some("[roadmap]\nneighbors = 0\n"));
bad!(search_field, Some("[search]\nmethod = \"random-walk\"\nwalks = 0\n"));
bad!(
    image_missing,
    Some(
        "[[obstacles]]\nkind = \"image\"\nimage = \"nothere.png\"\nresolution_m = 0.01\norigin_m = [0.0, 0.0]\n"
    )
);

#[test]
fn unwritable_output_folder() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a_file"), "not a folder").unwrap();
    let out = plan_in(dir.path()).args(["--out", "a_file/out", "--no-sim"]).output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    insta::assert_snapshot!("unwritable_output_folder", stderr);
    assert_eq!(std::fs::read_to_string(dir.path().join("a_file")).unwrap(), "not a folder");
}

#[test]
fn missing_out_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = plan_in(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--out"));
}
