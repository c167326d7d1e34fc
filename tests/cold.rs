//! Queries without a roadmap (issue 18): `method = "grid"` and `"direct"` build no roadmap and
//! write no `roadmap.json`; their paths are collision-free at every configuration (checked here
//! densely by the exact geometry); `plan_ms` of a grid query covers the C-space build it needed.

use twolink::Scene;
use twolink::cspace::CSpace;
use twolink::kin::{JointPos, interpolate};

const SCENE: &str = r#"
[arm]
preset = "sim"
[[obstacles]]
kind = "circle"
center_m = [0.6, 0.1]
radius_m = 0.06
[[obstacles]]
kind = "rect"
center_m = [-0.3, 0.5]
size_m = [0.3, 0.08]
angle_deg = 20.0
[[queries]]
start_rad = [-1.2, 0.3]
goal_rad = [1.0, -0.4]
[[queries]]
start_rad = [2.5, 0.5]
goal_rad = [-2.0, -1.0]
"#;

fn run(method: &str) -> (twolink::Summary, std::path::PathBuf, tempfile::TempDir, CSpace) {
    let text = format!("{SCENE}[search]\nmethod = \"{method}\"\n");
    let scene = Scene::from_str(&text, "cold.toml".as_ref(), ".".as_ref()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let options = twolink::Options { figures: false, simulate: false, ..twolink::Options::default() };
    let s = twolink::plan(&scene, &out, &options, &mut ()).unwrap();
    let cs = CSpace::build(&scene.arm, &scene.obstacles, &scene.cspace).unwrap();
    (s, out, dir, cs)
}

#[test]
fn grid_and_direct_build_no_roadmap_and_return_free_paths() {
    for (method, source) in [("grid", "grid"), ("direct", "direct"), ("astar", "astar")] {
        let (s, out, _dir, cs) = run(method);
        let roadmap = method == "astar";
        assert_eq!(out.join("roadmap.json").exists(), roadmap, "{method}");
        assert_eq!(s.files.iter().any(|f| f == "roadmap.json"), roadmap, "{method}");
        assert_eq!(s.roadmap.stats.counts.nodes > 0, roadmap, "{method}");
        for q in &s.queries {
            assert!(q.found, "{method}: {:?}", q.reason);
            assert_eq!(q.source.as_ref().map(twolink_kin::name::serde_name), Some(source), "{method}");
            // every 0.05° along the path collision-free by the exact geometry
            let w: Vec<JointPos> = q.waypoints_rad.iter().map(|&p| JointPos::from(p)).collect();
            for seg in w.windows(2) {
                let n = 200;
                for k in 0..=n {
                    let p = interpolate(seg[0], seg[1], k as f64 / n as f64);
                    assert!(cs.checker().is_free_exact(p, cs.params().margin_m), "{method}: {p}");
                }
            }
            if method == "grid" {
                // the grid query needed the C-space: its time is in the query's
                assert!(q.plan_ms >= s.timing_ms.cspace, "{} < {}", q.plan_ms, s.timing_ms.cspace);
            }
        }
    }
}

#[test]
fn direct_is_deterministic() {
    let (a, _, _da, _) = run("direct");
    let (b, _, _db, _) = run("direct");
    let w = |s: &twolink::Summary| s.queries.iter().map(|q| q.waypoints_rad.clone()).collect::<Vec<_>>();
    assert_eq!(w(&a), w(&b));
}
