//! Explanations, joint boxes, workspace grid, images, fingerprints.

use crate::common::*;
use crate::tip_ik::thesis_style_specs;
use std::f64::consts::PI;
use twolink_cspace::{
    BodyShape, CSpace, CSpaceParams, CellState, CollisionMode, Geometry, ObstacleSpec, Obstacles, Part,
    WorkspaceGrid,
};
use twolink_kin::{Arm, JointPos, Point2};

#[test]
fn explain_names_the_link_and_the_obstacle() {
    let arm = Arm::sim();
    let specs = vec![
        ObstacleSpec::Circle { name: Some("far".into()), center_m: [-0.8, 0.0], radius_m: 0.05 },
        ObstacleSpec::Rect {
            name: Some("shelf".into()),
            center_m: [0.5, 0.3],
            size_m: [0.2, 0.05],
            angle_deg: 0.0,
        },
    ];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    // link 1 along +x (clear of the shelf at y 0.275..0.325), link 2 straight up from (0.5, 0)
    let q = JointPos::new(0.0, PI / 2.0);
    let c = cs.explain(q);
    assert_eq!(c.len(), 1);
    assert_eq!((c[0].part, c[0].obstacle, c[0].name.as_deref()), (Part::Link2, 1, Some("shelf")));
    assert!(!cs.is_free(q));
    // clearance: link 2 pointing along -y from the elbow at (0.5, 0) is 0.275 − 0.05 away
    let q = JointPos::new(0.0, -PI / 2.0);
    assert!(cs.checker().is_free_exact(q, 0.0));
    assert!((cs.checker().clearance(q) - (0.275 - 0.05)).abs() < 1e-9);
    assert!(cs.checker().contacts(q, 0.25).iter().any(|c| c.part == Part::Link1 && c.obstacle == 1));
}

#[test]
fn joint_boxes_block_centres_or_touched_cells() {
    let arm = Arm::sim();
    let specs = [ObstacleSpec::JointBox { name: None, min_rad: [0.5, -0.5], max_rad: [1.0, 0.5] }];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    for certified in [false, true] {
        let cs =
            CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, certified, 1.0, 0.0)).unwrap();
        let [n1, n2] = cs.shape();
        let half = cs.resolution_rad() / 2.0;
        for i in 0..n1 {
            for j in 0..n2 {
                let c = cs.center(i, j);
                let blocked = if certified {
                    c.q1 + half >= 0.5 && c.q1 - half <= 1.0 && c.q2 + half >= -0.5 && c.q2 - half <= 0.5
                } else {
                    (0.5..=1.0).contains(&c.q1) && (-0.5..=0.5).contains(&c.q2)
                };
                let near_edge = [c.q1 - 0.5, c.q1 - 1.0, c.q2 + 0.5, c.q2 - 0.5]
                    .iter()
                    .any(|x| (x.abs() - if certified { half } else { 0.0 }).abs() < 1e-9);
                if !near_edge {
                    assert_eq!(cs.is_free_cell(i, j), !blocked, "certified {certified}, ({i}, {j})");
                }
            }
        }
        assert_eq!(cs.explain(JointPos::new(0.7, 0.0))[0].part, Part::Joints);
    }
}

#[test]
fn workspace_grid_is_the_thesis_361_square() {
    let arm = Arm::sim();
    let obstacles = Obstacles::from_specs(&arm, &thesis_style_specs(), here()).unwrap();
    let g = WorkspaceGrid::build(&arm, &obstacles, 0.0, 0.005).unwrap();
    assert_eq!(g.shape(), [361, 361]);
    let reachable = g.count(CellState::Free) + g.count(CellState::Obstacle);
    // Gauss circle problem: lattice points in a radius-180 disk ≈ π·180², error ≪ perimeter
    let expected = PI * 180.0 * 180.0;
    assert!((reachable as f64 - expected).abs() < 2.0 * PI * 180.0, "{reachable}");
    // the 4 × 4 cm circle's cells: ≈ π·8² = 201 lattice points
    let circle_cells =
        g.obstacle_cells().filter(|(_, _, p)| (p - Point2::new(0.45, 0.10)).norm() <= 0.04 + 1e-12).count();
    assert!((circle_cells as f64 - PI * 64.0).abs() < 2.0 * PI * 8.0, "{circle_cells}");
    assert_eq!(g.thesis_values()[0], -99);
    assert_eq!(g.state_at(Point2::new(0.0, 0.55)), Some(CellState::Obstacle));
    // margin grows obstacles
    let grown = WorkspaceGrid::build(&arm, &obstacles, 0.02, 0.005).unwrap();
    assert!(grown.count(CellState::Obstacle) > g.count(CellState::Obstacle));
    assert_eq!(grown.state_at(Point2::new(0.45, 0.155)), Some(CellState::Obstacle));
}

pub(crate) fn image_spec(toml_text: &str) -> ObstacleSpec {
    let t: toml::Table = toml::from_str(toml_text).expect("valid TOML");
    let v: Vec<ObstacleSpec> = t["obstacles"].clone().try_into().expect("valid obstacles");
    v[0].clone()
}

#[test]
fn image_obstacle_matches_the_equivalent_rectangle_exactly() {
    let arm = Arm::sim();
    let from_yaml = image_spec(
        "[[obstacles]]\nkind = \"image\"\nname = \"map\"\nyaml = \"block.yaml\"\nunknown = \"free\"\n",
    );
    let inline = image_spec(
        "[[obstacles]]\nkind = \"image\"\nimage = \"block.pgm\"\nresolution_m = 0.0625\norigin_m = [0.25, -0.25]\nunknown = \"free\"\n",
    );
    let rect =
        ObstacleSpec::Rect { name: None, center_m: [0.5, 0.09375], size_m: [0.25, 0.1875], angle_deg: 0.0 };
    let build = |spec: &ObstacleSpec| {
        let o = Obstacles::from_specs(&arm, std::slice::from_ref(spec), &data_dir()).unwrap();
        CSpace::build(&arm, &o, &params(CollisionMode::FullLink, true, 2.0, 0.01)).unwrap()
    };
    let (a, b, c) = (build(&from_yaml), build(&inline), build(&rect));
    assert_eq!(a.to_u8(), c.to_u8());
    assert_eq!(b.to_u8(), c.to_u8());
    assert!(a.free_fraction() < 1.0);
    // unknown as obstacle (the default) adds the grey band at x 0.875..1.0 (beyond the tip's
    // reach of 0.9 only partly)
    let with_unknown = image_spec("[[obstacles]]\nkind = \"image\"\nyaml = \"block.yaml\"\n");
    let o = Obstacles::from_specs(&arm, &[with_unknown], &data_dir()).unwrap();
    match o.as_slice()[0].geometry() {
        Geometry::Region { pieces } => assert_eq!(pieces.len(), 2),
        g => panic!("{g:?}"),
    }
    assert_eq!(o.distance_to_point(Point2::new(0.9, 0.2)), 0.0);
    assert!(o.distance_to_point(Point2::new(0.8, 0.2)) > 0.07);
}

#[test]
fn png_images_read_like_pgm() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (16u32, 8u32);
    let pgm = std::fs::read_to_string(data_dir().join("block.pgm")).unwrap();
    let values: Vec<u8> =
        pgm.lines().skip(4).flat_map(|l| l.split_whitespace().map(|v| v.parse::<u8>().unwrap())).collect();
    // RGBA: the same grey in each channel, opaque
    let rgba: Vec<u8> = values.iter().flat_map(|&v| [v, v, v, 255]).collect();
    let path = dir.path().join("block.png");
    let file = std::fs::File::create(&path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(&rgba).unwrap();
    let arm = Arm::sim();
    let spec = |img: &str| {
        image_spec(&format!(
            "[[obstacles]]\nkind = \"image\"\nimage = \"{img}\"\nresolution_m = 0.0625\norigin_m = [0.25, -0.25]\n"
        ))
    };
    let a = Obstacles::from_specs(&arm, &[spec(path.to_str().unwrap())], here()).unwrap();
    let b = Obstacles::from_specs(&arm, &[spec("block.pgm")], &data_dir()).unwrap();
    assert_eq!(a.as_slice()[0].geometry(), b.as_slice()[0].geometry());
}

#[test]
fn fingerprint_is_stable_and_tracks_what_the_grid_depends_on() {
    let arm = Arm::sim();
    let specs = thesis_style_specs();
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let p = CSpaceParams { resolution_rad: 2f64.to_radians(), ..Default::default() };
    let fp = CSpace::build(&arm, &obstacles, &p).unwrap().fingerprint();
    // fixed by FNV-1a over the documented inputs: a change here invalidates saved roadmaps
    assert_eq!(fp, 0x68ac_00b4_a270_5d71_u64, "fingerprint changed: {fp:#018x}");
    // names do not matter
    let mut named = specs.clone();
    if let ObstacleSpec::Circle { name, .. } = &mut named[0] {
        *name = Some("renamed".into());
    }
    let o2 = Obstacles::from_specs(&arm, &named, here()).unwrap();
    assert_eq!(CSpace::build(&arm, &o2, &p).unwrap().fingerprint(), fp);
    // everything else does
    let variants = [
        CSpaceParams { margin_m: 0.01, ..p },
        CSpaceParams { certified: false, ..p },
        CSpaceParams { collision: CollisionMode::Tip, ..p },
        CSpaceParams { link_body: BodyShape::Capsule, ..p },
        CSpaceParams { resolution_rad: 3f64.to_radians(), ..p },
    ];
    for v in variants {
        assert_ne!(CSpace::build(&arm, &obstacles, &v).unwrap().fingerprint(), fp, "{v:?}");
    }
    assert_ne!(CSpace::build(&Arm::lab(), &obstacles, &p).unwrap().fingerprint(), fp);
    let mut moved = specs;
    if let ObstacleSpec::Circle { center_m, .. } = &mut moved[0] {
        center_m[0] += 1e-9;
    }
    let o3 = Obstacles::from_specs(&arm, &moved, here()).unwrap();
    assert_ne!(CSpace::build(&arm, &o3, &p).unwrap().fingerprint(), fp);
}
