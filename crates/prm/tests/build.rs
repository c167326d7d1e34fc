//! The build.

use crate::common::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use twolink_cspace::ObstacleSpec;
use twolink_kin::{Arm, JointMetric, JointPos};
use twolink_prm::{
    Connection, End, Error, Method, NoPath, Roadmap, RoadmapParams, RoadmapSpec, SearchParams,
};

#[test]
fn same_seed_same_roadmap_bit_for_bit() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("c", 0.6, 0.1, 0.05), jbox([0.5, -0.5], [1.0, 0.5])], 2.0);
    let a = roadmap(&cs, 300, 11);
    let b = roadmap(&cs, 300, 11);
    let c = roadmap(&cs, 300, 12);
    let bits = |r: &Roadmap| r.nodes().iter().map(|q| [q.q1.to_bits(), q.q2.to_bits()]).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.edges(), b.edges());
    assert_eq!(a.stats(), b.stats());
    assert_ne!(bits(&a), bits(&c));
    // the random walk too, given the same generator state
    let (s, g) = (JointPos::new(-1.0, -1.0), JointPos::new(2.0, 1.5));
    let walk = search(Method::RandomWalk, true);
    let p1 = a.query(&cs, s, g, &walk, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
    let p2 = b.query(&cs, s, g, &walk, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
    assert_eq!(p1, p2);
}

#[test]
fn nodes_are_distinct_free_cells_and_edges_are_free() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("c", 0.6, 0.1, 0.05)], 2.0);
    let rm = roadmap(&cs, 400, 3);
    let mut cells: Vec<[u32; 2]> = rm.cells().to_vec();
    for (k, &[i, j]) in cells.iter().enumerate() {
        assert!(cs.is_free_cell(i as usize, j as usize));
        assert_eq!(rm.nodes()[k], cs.center(i as usize, j as usize));
    }
    cells.sort_unstable();
    cells.dedup();
    assert_eq!(cells.len(), 400);
    assert!(rm.edges().windows(2).all(|w| w[0] < w[1]));
    assert!(rm.edges().iter().all(|&[a, b]| a < b && cs.segment_free(rm.node(a), rm.node(b))));
    // neighbour lists agree with the edges
    let deg: usize = (0..400).map(|u| rm.neighbors(u).len()).sum();
    assert_eq!(deg, 2 * rm.edges().len());
}

/// Without obstacles every segment is free, so node `i` must be joined to exactly its
/// `min(i, k)` nearest earlier nodes: checked against a brute-force sort, for k-NN and PRM*.
#[test]
fn each_node_joins_its_nearest_earlier_nodes() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[], 2.0);
    for connection in [Connection::Knn, Connection::PrmStar] {
        let metric = JointMetric::new([1.0, 0.6]).unwrap();
        let p = RoadmapParams { nodes: 300, neighbors: 7, connection, metric, ..Default::default() };
        let rm = Roadmap::build(&cs, &p, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
        for i in 1..300u32 {
            let k = connection.k(i as usize + 1, 7).min(i as usize);
            let mut back: Vec<f64> = rm
                .neighbors(i)
                .iter()
                .filter(|x| x.0 < i)
                .map(|x| metric.distance(rm.node(i), rm.node(x.0)))
                .collect();
            back.sort_by(f64::total_cmp);
            let mut all: Vec<f64> = (0..i).map(|j| metric.distance(rm.node(i), rm.node(j))).collect();
            all.sort_by(f64::total_cmp);
            assert_eq!(back.len(), k, "{connection:?} node {i}");
            // equal distances may swap members at the k-th place: the distances must agree
            for (x, y) in back.iter().zip(&all[..k]) {
                assert!((x - y).abs() < 1e-12, "{connection:?} node {i}: {back:?} vs {:?}", &all[..k]);
            }
        }
        let s = rm.stats();
        assert_eq!((s.components, s.largest_component, s.isolated), (1, 300, 0));
    }
}

#[test]
fn components_match_a_breadth_first_search() {
    let arm = Arm::sim();
    // a wall with a gap: sparse roadmaps split into pieces
    let cs = cspace(&arm, &[jbox([-0.2, -3.1], [0.2, 1.0]), jbox([-0.2, 1.1], [0.2, 3.1])], 2.0);
    let rm = roadmap(&cs, 60, 1);
    let n = rm.nodes().len();
    let mut label = vec![usize::MAX; n];
    let mut comps = Vec::new();
    for s in 0..n {
        if label[s] != usize::MAX {
            continue;
        }
        let mut stack = vec![s];
        label[s] = comps.len();
        let mut size = 0;
        while let Some(u) = stack.pop() {
            size += 1;
            for &(v, _) in rm.neighbors(u as u32) {
                if label[v as usize] == usize::MAX {
                    label[v as usize] = comps.len();
                    stack.push(v as usize);
                }
            }
        }
        comps.push(size);
    }
    let s = rm.stats();
    assert_eq!(s.components, comps.len());
    assert_eq!(s.largest_component, *comps.iter().max().unwrap());
    assert_eq!(s.isolated, comps.iter().filter(|&&c| c == 1).count());
    assert!(s.components > 1);
}

#[test]
fn a_nearly_full_cspace_ends_with_a_partial_roadmap() {
    let arm = Arm::sim();
    // everything blocked but a 3 × 3-cell pocket around (2.0, 2.0)
    let lim = 3.06;
    let specs = [
        jbox([-lim, -lim], [lim, 1.93]),
        jbox([-lim, 2.07], [lim, lim]),
        jbox([-lim, 1.9], [1.93, 2.1]),
        jbox([2.07, 1.9], [lim, 2.1]),
    ];
    let cs = cspace(&arm, &specs, 2.0);
    let free = cs.free_count();
    assert!(free > 0 && free < 10, "{free}");
    let rm = roadmap(&cs, 1000, 1);
    let s = rm.stats();
    assert_eq!((s.nodes, s.requested), (free, 1000));
    // a draw bound stops it too
    let p = RoadmapParams { nodes: 1000, max_draws: Some(40), ..Default::default() };
    let cs2 = cspace(&arm, &[], 2.0);
    let rm = Roadmap::build(&cs2, &p, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert_eq!(rm.stats().draws, 40);
    assert!(rm.stats().nodes <= 40);
    // nothing free: an empty roadmap, and a query says why
    let full = cspace(&arm, &[jbox([-lim, -lim], [lim, lim])], 2.0);
    let rm = roadmap(&full, 100, 1);
    assert_eq!(rm.stats().nodes, 0);
    let e = rm.query(
        &full,
        JointPos::ZERO,
        JointPos::new(1.0, 1.0),
        &SearchParams::default(),
        &mut ChaCha8Rng::seed_from_u64(1),
    );
    assert!(matches!(e, Err(NoPath::InCollision { end: End::Start, .. })));
}

#[test]
fn scene_tables_parse_and_validate() {
    let spec: RoadmapSpec = toml::from_str(
        "nodes = 200\nneighbors = 9\nseed = 4\nconnection = \"prm-star\"\njoint_weights = [1.0, 0.5]",
    )
    .unwrap();
    let p = spec.params().unwrap();
    assert_eq!((p.nodes, p.neighbors, p.connection), (200, 9, Connection::PrmStar));
    assert_eq!(p.metric.weights(), [1.0, 0.5]);
    assert!(toml::from_str::<RoadmapSpec>("nodes = 10\ncolour = 3").is_err());
    let e = RoadmapSpec { nodes: 0, ..Default::default() }.params().unwrap_err();
    assert!(matches!(&e, Error::Param { field, .. } if field == "roadmap.nodes"));
    // the committed bench scene parses with the cspace and prm types
    let text = std::fs::read_to_string(scenes().join("clutter.toml")).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let r: RoadmapSpec = table["roadmap"].clone().try_into().unwrap();
    assert_eq!(r, RoadmapSpec::default());
    let obstacles: Vec<ObstacleSpec> = table["obstacles"].clone().try_into().unwrap();
    assert_eq!(obstacles.len(), 15);
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}
