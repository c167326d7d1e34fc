//! The numbers of the prm closing note, in release: `cargo run --release -p twolink-prm --example
//! prm_report`. On `scenes/clutter.toml` (1°, 1000 nodes, K = 15) and two more scenes: roadmap
//! statistics, success of A* and the random walk, the mean ratio of the shortcut A* path to the
//! grid optimum, A* vs random-walk costs, and the thesis test of SPEC §5.

use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
use twolink_kin::{Arm, JointPos};
use twolink_prm::{Method, PathPlan, Roadmap, RoadmapParams, SearchParams, plan_grid};

fn load(name: &str) -> Vec<ObstacleSpec> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(name);
    let table: toml::Table =
        toml::from_str(&std::fs::read_to_string(path).expect("scene file")).expect("toml");
    table["obstacles"].clone().try_into().expect("obstacles")
}

fn build(specs: &[ObstacleSpec]) -> CSpace {
    let arm = Arm::sim();
    let obstacles = Obstacles::from_specs(&arm, specs, ".".as_ref()).expect("obstacles");
    CSpace::build(&arm, &obstacles, &CSpaceParams::default()).expect("cspace")
}

fn main() {
    let scenes: Vec<(&str, Vec<ObstacleSpec>)> = vec![
        ("clutter.toml", load("clutter.toml")),
        (
            "two circles + wall",
            vec![
                ObstacleSpec::Circle { name: None, center_m: [0.6, 0.1], radius_m: 0.05 },
                ObstacleSpec::Circle { name: None, center_m: [-0.2, 0.55], radius_m: 0.04 },
                ObstacleSpec::Rect { name: None, center_m: [0.0, -0.7], size_m: [0.4, 0.05], angle_deg: 0.0 },
            ],
        ),
        ("thesis-boxes.toml", load("thesis-boxes.toml")),
    ];
    let mut all_ratios = Vec::new();
    for (name, specs) in &scenes {
        let cs = build(specs);
        let rm = Roadmap::build(&cs, &RoadmapParams::default(), &mut ChaCha8Rng::seed_from_u64(1))
            .expect("roadmap");
        let s = rm.stats();
        println!(
            "{name}: free {:.3}, roadmap {} nodes, {} edges, {} components (largest {}), {} isolated, {} draws",
            cs.free_fraction(),
            s.nodes,
            s.edges,
            s.components,
            s.largest_component,
            s.isolated,
            s.draws
        );
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let [n1, n2] = cs.shape();
        let (mut ratios, mut raw_ratios, mut walk_vs_astar, mut segs) = (vec![], vec![], vec![], vec![]);
        let (mut tried, mut grid_ok, mut astar_ok, mut walk_ok) = (0, 0, 0, 0);
        while tried < 100 {
            let a = cs.center(rng.random_range(0..n1), rng.random_range(0..n2));
            let b = cs.center(rng.random_range(0..n1), rng.random_range(0..n2));
            if !cs.is_free(a) || !cs.is_free(b) || cs.segment_free(a, b) {
                continue;
            }
            tried += 1;
            let Ok(grid) =
                plan_grid(&cs, rm.metric(), a, b, &SearchParams { shortcut: false, ..Default::default() })
            else {
                continue;
            };
            grid_ok += 1;
            let q = |method, shortcut| {
                rm.query(
                    &cs,
                    a,
                    b,
                    &SearchParams { method, shortcut, ..Default::default() },
                    &mut ChaCha8Rng::seed_from_u64(3),
                )
            };
            let (Ok(astar), Ok(astar_raw)) = (q(Method::Astar, true), q(Method::Astar, false)) else {
                continue;
            };
            astar_ok += 1;
            ratios.push(astar.joint_length_rad / grid.joint_length_rad);
            raw_ratios.push(astar_raw.joint_length_rad / grid.joint_length_rad);
            segs.push(astar.segments() as f64);
            if let Ok(walk) = q(Method::RandomWalk, false) {
                walk_ok += 1;
                walk_vs_astar.push(walk.joint_length_rad / astar_raw.joint_length_rad);
            }
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "  {tried} queries without a straight path: grid path {grid_ok}, A* {astar_ok}, random walk {walk_ok}\n  A*+shortcut / grid optimum: mean {:.4} (min {:.4}, max {:.4}); raw A* / grid: mean {:.4}; mean segments {:.2}\n  raw walk / raw A* (≥ 1): mean {:.4}, min {:.4}",
            mean(&ratios),
            min(&ratios),
            ratios.iter().copied().fold(0.0, f64::max),
            mean(&raw_ratios),
            mean(&segs),
            mean(&walk_vs_astar),
            min(&walk_vs_astar),
        );
        all_ratios.extend(ratios);
    }
    println!(
        "all scenes: A*+shortcut / grid optimum mean {:.4} over {} queries",
        all_ratios.iter().sum::<f64>() / all_ratios.len() as f64,
        all_ratios.len()
    );

    // the thesis test
    let cs = build(&load("thesis-boxes.toml"));
    let (a, d) = (JointPos::new(3.0 * PI / 4.0, FRAC_PI_2), JointPos::new(-FRAC_PI_2, -FRAC_PI_2));
    let thesis =
        PathPlan::check(&cs, vec![a, JointPos::new(1.4835, -2.3562), JointPos::new(-2.3911, 2.5482), d])
            .expect("thesis path");
    println!(
        "thesis test: the thesis path is free here: 3 segments, joint {:.3} rad, tip {:.3} m",
        thesis.joint_length_rad, thesis.tip_length_m
    );
    let rm =
        Roadmap::build(&cs, &RoadmapParams::default(), &mut ChaCha8Rng::seed_from_u64(1)).expect("roadmap");
    for method in [Method::Astar, Method::RandomWalk, Method::Grid] {
        for cost in [twolink_prm::Cost::Joint, twolink_prm::Cost::Tip] {
            let p = rm
                .query(
                    &cs,
                    a,
                    d,
                    &SearchParams { method, cost, ..Default::default() },
                    &mut ChaCha8Rng::seed_from_u64(1),
                )
                .expect("thesis query");
            println!(
                "  {:11} cost {:5}: {} segments (raw {}), joint {:.3} rad, tip {:.3} m, via {:?}",
                method.as_str(),
                cost.as_str(),
                p.segments(),
                p.raw.len() - 1,
                p.joint_length_rad,
                p.tip_length_m,
                p.waypoints[1..p.waypoints.len() - 1]
                    .iter()
                    .map(|q| [(q.q1 * 1e4).round() / 1e4, (q.q2 * 1e4).round() / 1e4])
                    .collect::<Vec<_>>()
            );
        }
    }
}
