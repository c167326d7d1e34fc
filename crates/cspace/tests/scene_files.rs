//! Scene files and bad input.

use crate::checker::image_spec;
use crate::common::*;
use crate::tip_ik::thesis_style_specs;
use twolink_cspace::{
    BodyShape, CSpace, CSpaceParams, CSpaceSpec, CollisionMode, Error, ObstacleSpec, Obstacles,
};
use twolink_kin::{Arm, JointPos};

#[test]
fn scene_tables_parse_with_defaults_and_reject_unknown_fields() {
    let spec: CSpaceSpec = toml::from_str("").unwrap();
    assert_eq!(spec, CSpaceSpec::default());
    assert_eq!(
        (spec.resolution_deg, spec.collision, spec.margin_m, spec.certified),
        (1.0, CollisionMode::FullLink, 0.0, true)
    );
    let spec: CSpaceSpec =
        toml::from_str("resolution_deg = 0.5\ncollision = \"tip-ik\"\ncertified = false").unwrap();
    assert_eq!(spec.collision, CollisionMode::TipIk);
    let spec: CSpaceSpec = toml::from_str("link_body = \"capsule\"").unwrap();
    assert_eq!(spec.params().unwrap().link_body, BodyShape::Capsule);
    assert!(toml::from_str::<CSpaceSpec>("link_body = \"cylinder\"").is_err());
    assert!(
        toml::from_str::<CSpaceSpec>("resolution = 1.0").unwrap_err().to_string().contains("unknown field")
    );
    assert!(toml::from_str::<CSpaceSpec>("collision = \"links\"").is_err());
    let specs = thesis_style_specs();
    assert_eq!(specs.len(), 4);
    let kinds: Vec<&str> = specs.iter().map(|s| s.kind()).collect();
    assert_eq!(kinds, ["circle", "rect", "polygon", "taught-circle"]);
    for bad in [
        "[[obstacles]]\nkind = \"circle\"\ncenter_m = [0.0, 0.0]\nradius_m = 0.1\ncolour = \"red\"\n",
        "[[obstacles]]\nkind = \"image\"\nyaml = \"a.yaml\"\nres = 1\n",
        "[[obstacles]]\nkind = \"blob\"\n",
        "[[obstacles]]\nkind = \"circle\"\ncenter_m = [0.0, 0.0]\n",
    ] {
        let t: toml::Table = toml::from_str(bad).unwrap();
        assert!(t["obstacles"].clone().try_into::<Vec<ObstacleSpec>>().is_err(), "{bad}");
    }
    // round trip through TOML
    #[derive(serde::Serialize, serde::Deserialize)]
    struct Scene {
        obstacles: Vec<ObstacleSpec>,
    }
    let text = toml::to_string(&Scene { obstacles: specs.clone() }).unwrap();
    assert_eq!(toml::from_str::<Scene>(&text).unwrap().obstacles, specs);
}

fn err_of(specs: Vec<ObstacleSpec>) -> String {
    Obstacles::from_specs(&Arm::sim(), &specs, &data_dir()).expect_err("bad obstacle").to_string()
}

#[test]
fn bad_obstacles_are_reported_by_index_name_and_field() {
    let circle =
        |c: [f64; 2], r: f64| ObstacleSpec::Circle { name: Some("c".into()), center_m: c, radius_m: r };
    let ok = circle([0.0, 0.0], 0.1);
    assert_eq!(
        err_of(vec![ok.clone(), circle([f64::NAN, 0.0], 0.1)]),
        r#"obstacles[1] (circle "c"): center_m[0] = NaN must be a finite number"#
    );
    assert_eq!(
        err_of(vec![circle([0.0, 0.0], -0.1)]),
        r#"obstacles[0] (circle "c"): radius_m = -0.1 must be positive"#
    );
    assert_eq!(
        err_of(vec![circle([0.0, f64::INFINITY], 0.1)]),
        r#"obstacles[0] (circle "c"): center_m[1] = inf must be a finite number"#
    );
    let rect = ObstacleSpec::Rect {
        name: Some("shelf".into()),
        center_m: [0.0, 0.55],
        size_m: [0.3, 0.0],
        angle_deg: 0.0,
    };
    assert_eq!(
        err_of(vec![ok.clone(), ok.clone(), rect]),
        r#"obstacles[2] (rect "shelf"): size_m[1] = 0 must be positive"#
    );
    let rect =
        ObstacleSpec::Rect { name: None, center_m: [0.0, 0.55], size_m: [0.3, 0.1], angle_deg: f64::NAN };
    assert_eq!(err_of(vec![rect]), "obstacles[0] (rect): angle_deg = NaN must be a finite number");
    let poly = |v: Vec<[f64; 2]>| ObstacleSpec::Polygon { name: None, vertices_m: v };
    assert!(
        err_of(vec![poly(vec![[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]])])
            .starts_with("obstacles[0] (polygon): vertices_m")
    );
    assert!(
        err_of(vec![poly(vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])])
            .contains("not a simple polygon")
    );
    assert!(err_of(vec![poly(vec![[0.0, 0.0], [1.0, 0.0]])]).contains("at least 3 vertices"));
    let taught = ObstacleSpec::TaughtCircle {
        name: Some("bottle".into()),
        joints_rad: vec![[0.1, 0.5], [0.2, 0.5], [0.3, 0.5]],
    };
    // q2 fixed, q1 varying: the tip moves on a circle about the base, never collinear — but the
    // same reading three times is
    assert!(Obstacles::from_specs(&Arm::sim(), &[taught], here()).is_ok());
    let taught = ObstacleSpec::TaughtCircle { name: Some("bottle".into()), joints_rad: vec![[0.1, 0.5]; 3] };
    assert!(
        err_of(vec![taught])
            .starts_with(r#"obstacles[0] (taught-circle "bottle"): joints_rad the three tip points"#)
    );
    let taught =
        ObstacleSpec::TaughtCircle { name: None, joints_rad: vec![[0.1, 0.5], [0.2, f64::NAN], [0.3, 0.5]] };
    assert_eq!(
        err_of(vec![taught]),
        "obstacles[0] (taught-circle): joints_rad[1][1] = NaN must be a finite number"
    );
    let jb = ObstacleSpec::JointBox { name: None, min_rad: [0.5, 0.5], max_rad: [0.4, 1.0] };
    assert_eq!(err_of(vec![jb]), "obstacles[0] (joint-box): max_rad[0] = 0.4 must be above min_rad[0] = 0.5");
    // images
    let img = |t: &str| image_spec(&format!("[[obstacles]]\nkind = \"image\"\nname = \"map\"\n{t}"));
    let e = err_of(vec![img("yaml = \"missing.yaml\"\n")]);
    assert!(
        e.starts_with(r#"obstacles[0] (image "map"): cannot read "#) && e.contains("missing.yaml"),
        "{e}"
    );
    let e = err_of(vec![img("image = \"block.pgm\"\nresolution_m = -1.0\norigin_m = [0.0, 0.0]\n")]);
    assert_eq!(e, r#"obstacles[0] (image "map"): resolution_m = -1 must be positive"#);
    let e = err_of(vec![img("image = \"block.pgm\"\norigin_m = [0.0, 0.0]\n")]);
    assert!(e.contains("resolution_m is required"), "{e}");
    let e = err_of(vec![img("yaml = \"block.yaml\"\nresolution_m = 0.1\n")]);
    assert!(e.contains("resolution_m must not be given together with yaml"), "{e}");
    let e = err_of(vec![img("image = \"block.yaml\"\nresolution_m = 0.1\norigin_m = [0.0, 0.0]\n")]);
    assert!(e.contains("not a PGM (P2/P5) or PNG image"), "{e}");
    let e = err_of(vec![img(
        "image = \"block.pgm\"\nresolution_m = 0.1\norigin_m = [0.0, 0.0]\nfree_thresh = 0.9\n",
    )]);
    assert!(e.contains("free_thresh = 0.9 must not exceed occupied_thresh"), "{e}");
}

#[test]
fn bad_cspace_parameters_are_named() {
    let arm = Arm::sim();
    let none = Obstacles::default();
    let err = |p: CSpaceParams| CSpace::build(&arm, &none, &p).unwrap_err().to_string();
    assert!(
        err(CSpaceParams { resolution_rad: 0.01f64.to_radians(), ..Default::default() })
            .starts_with("cspace.resolution_deg = 0.01")
    );
    assert!(
        err(CSpaceParams { resolution_rad: 0.01f64.to_radians(), ..Default::default() })
            .contains("more than 100000000")
    );
    assert!(
        err(CSpaceParams { resolution_rad: f64::NAN, ..Default::default() })
            .starts_with("cspace.resolution_deg = NaN")
    );
    assert!(err(CSpaceParams { margin_m: -0.1, ..Default::default() }).starts_with("cspace.margin_m = -0.1"));
    assert!(
        err(CSpaceParams { margin_m: f64::INFINITY, ..Default::default() })
            .starts_with("cspace.margin_m = inf")
    );
    assert!(
        err(CSpaceParams { collision: CollisionMode::TipIk, ..Default::default() })
            .starts_with("cspace.certified = true cannot")
    );
    let spec = CSpaceSpec { resolution_deg: -1.0, ..Default::default() };
    assert_eq!(
        spec.params().unwrap_err().to_string(),
        "cspace.resolution_deg = -1 must be a positive finite number"
    );
    // 0.1° is fine: 3501² ≈ 1.2·10⁷ cells
    let cs = CSpace::build(
        &arm,
        &none,
        &CSpaceParams { resolution_rad: 0.1f64.to_radians(), ..Default::default() },
    )
    .unwrap();
    assert_eq!(cs.shape(), [3501, 3501]);
    assert_eq!(cs.free_fraction(), 1.0);
    assert!(matches!(
        CSpace::build(&arm, &none, &CSpaceParams { margin_m: -1.0, ..Default::default() }),
        Err(Error::Param { field: "margin_m", .. })
    ));
}

#[test]
fn queries_outside_the_limits_or_not_finite_are_not_free() {
    let arm = Arm::sim();
    let cs = CSpace::build(&arm, &Obstacles::default(), &CSpaceParams::default()).unwrap();
    assert!(cs.is_free(JointPos::new(0.0, 0.0)));
    assert!(!cs.is_free(JointPos::new(3.1, 0.0)));
    assert!(!cs.is_free(JointPos::new(f64::NAN, 0.0)));
    assert!(!cs.segment_free(JointPos::new(0.0, 0.0), JointPos::new(0.0, 3.1)));
    assert!(!cs.segment_free(JointPos::new(0.0, f64::NAN), JointPos::new(0.0, 0.0)));
    assert!(cs.segment_free(JointPos::new(-3.0, -3.0), JointPos::new(3.0, 3.0)));
    assert!(!cs.is_free_cell(351, 0));
    let u8s = cs.to_u8();
    assert_eq!(u8s.len(), 351 * 351);
    assert!(u8s.iter().all(|&b| b == 1));
}
