//! Save and load.

use crate::common::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use twolink_kin::{Arm, JointMetric, JointPos};
use twolink_prm::{Error, Method, NoPath, Roadmap, RoadmapParams, SearchParams};

#[test]
fn save_and_load_round_trip() {
    let arm = Arm::sim();
    let specs = [circle("c", 0.6, 0.1, 0.05)];
    let cs = cspace(&arm, &specs, 2.0);
    let p = RoadmapParams { nodes: 300, metric: JointMetric::new([1.0, 0.7]).unwrap(), ..Default::default() };
    let rm = Roadmap::build(&cs, &p, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("roadmap.json");
    rm.save(&path).unwrap();
    let back = Roadmap::load(&path, &cs).unwrap();
    assert_eq!(back.nodes(), rm.nodes());
    assert_eq!(back.edges(), rm.edges());
    assert_eq!(back.stats(), rm.stats());
    assert_eq!(back.params(), rm.params());
    let (a, b) = (JointPos::new(-1.0, -1.0), JointPos::new(2.0, 1.5));
    for method in [Method::Astar, Method::RandomWalk] {
        let q1 = rm.query(&cs, a, b, &search(method, true), &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
        let q2 = back.query(&cs, a, b, &search(method, true), &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
        assert_eq!(q1, q2);
    }
    // another scene: moved obstacle, other resolution
    let moved = cspace(&arm, &[circle("c", 0.6, 0.12, 0.05)], 2.0);
    let e = Roadmap::load(&path, &moved).unwrap_err();
    assert!(
        e.to_string()
            .contains("was built for a different scene: the arm, collision settings or obstacles differ"),
        "{e}"
    );
    let e = rm.query(&moved, a, b, &SearchParams::default(), &mut ChaCha8Rng::seed_from_u64(2)).unwrap_err();
    assert!(matches!(e, NoPath::WrongScene { .. }));
    assert!(rm.check_scene(&moved).is_err() && rm.check_scene(&cs).is_ok());
    let coarse = cspace(&arm, &specs, 5.0);
    let e = Roadmap::load(&path, &coarse).unwrap_err();
    assert!(e.to_string().ends_with("resolution 2° in the file, 5° here"), "{e}");
}

#[test]
fn corrupt_files_are_errors() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("c", 0.6, 0.1, 0.05)], 2.0);
    let rm = roadmap(&cs, 100, 1);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("roadmap.json");
    rm.save(&path).unwrap();
    let good = std::fs::read_to_string(&path).unwrap();
    let json: serde_json_value::Value = serde_json_value::from_str(&good);
    let write = |text: &str| {
        let p = dir.path().join("bad.json");
        std::fs::write(&p, text).unwrap();
        Roadmap::load(&p, &cs).unwrap_err().to_string()
    };
    assert!(write(&good[..good.len() / 2]).contains("not a roadmap file"));
    assert!(write("").contains("not a roadmap file"));
    assert!(write(&good.replace("twolink-roadmap", "other")).contains("format is \"other\""));
    assert!(
        write(&good.replace("\"version\":1", "\"version\":7")).contains("format version 7 is not supported")
    );
    assert!(write(&good.replacen("\"draws\"", "\"extra\":1,\"draws\"", 1)).contains("unknown field"));
    // a blocked cell as a node, an edge out of range, an edge through the obstacle
    let blocked = (0..cs.shape()[0])
        .flat_map(|i| (0..cs.shape()[1]).map(move |j| (i, j)))
        .find(|&(i, j)| !cs.is_free_cell(i, j))
        .unwrap();
    let mut j = json.clone();
    j.set_node(0, [blocked.0 as u32, blocked.1 as u32]);
    assert!(write(&j.text()).contains("nodes[0]"), "{}", write(&j.text()));
    let mut j = json.clone();
    j.push_edge([0, 100]);
    assert!(write(&j.text()).contains("must join two nodes below 100"));
    // a far edge: find two nodes whose segment is blocked
    let (a, b) = (0..100u32)
        .flat_map(|a| (a + 1..100).map(move |b| (a, b)))
        .find(|&(a, b)| !cs.segment_free(rm.node(a), rm.node(b)))
        .unwrap();
    let mut j = json.clone();
    j.set_edges(vec![[a, b]]);
    assert!(write(&j.text()).contains("is not collision-free in this C-space"));
    let mut j = json.clone();
    let e0 = rm.edges()[0];
    j.set_edges(vec![e0, e0]);
    assert!(write(&j.text()).contains("out of order or repeated"));
    assert!(
        write(&good.replace("\"joint_weights\":[1.0,1.0]", "\"joint_weights\":[1.0,-1.0]"))
            .contains("joint_weights")
    );
    // unreadable
    let e = Roadmap::load(&dir.path().join("missing.json"), &cs).unwrap_err();
    assert!(matches!(e, Error::File { .. }) && e.to_string().contains("cannot read"));
}

/// A minimal JSON editor for the corrupt-file test (the file has a fixed shape).
mod serde_json_value {
    #[derive(Clone)]
    pub struct Value {
        head: String,
        nodes: Vec<[u32; 2]>,
        edges: Vec<[u32; 2]>,
    }

    pub fn from_str(s: &str) -> Value {
        let n = s.find("\"nodes\":[").unwrap();
        let e = s.find(",\"edges\":[").unwrap();
        let parse = |t: &str| -> Vec<[u32; 2]> {
            t.trim_matches(|c| c == '[' || c == ']')
                .split("],[")
                .filter(|x| !x.is_empty())
                .map(|x| {
                    let v: Vec<u32> = x.split(',').map(|y| y.parse().unwrap()).collect();
                    [v[0], v[1]]
                })
                .collect()
        };
        Value {
            head: s[..n].to_string(),
            nodes: parse(&s[n + 8..e]),
            edges: parse(s[e + 9..].trim_end_matches('}')),
        }
    }

    impl Value {
        pub fn set_node(&mut self, k: usize, c: [u32; 2]) {
            self.nodes[k] = c;
        }
        pub fn push_edge(&mut self, e: [u32; 2]) {
            self.edges.push(e);
        }
        pub fn set_edges(&mut self, e: Vec<[u32; 2]>) {
            self.edges = e;
        }
        pub fn text(&self) -> String {
            let list = |v: &[[u32; 2]]| {
                v.iter().map(|x| format!("[{},{}]", x[0], x[1])).collect::<Vec<_>>().join(",")
            };
            format!("{}\"nodes\":[{}],\"edges\":[{}]}}", self.head, list(&self.nodes), list(&self.edges))
        }
    }
}
