//! The `[plant]` scene table.

use twolink_sim::{Drive, Encoder, PlantParams, PlantSpec};

fn parse(s: &str) -> PlantSpec {
    toml::from_str(s).unwrap()
}

#[test]
fn presets_and_defaults() {
    assert_eq!(parse("").params().unwrap(), PlantParams::ideal());
    assert_eq!(parse("preset = \"lab\"").params().unwrap(), PlantParams::lab());
    assert_eq!(parse("preset = \"real\"").params().unwrap(), PlantParams::lab());
}

#[test]
fn overrides_apply_per_imperfection() {
    let p = parse(
        r#"
        preset = "ideal"
        step_s = 0.0005
        substeps = 8
        [encoder]
        enabled = true
        counts_per_rev = [4096, 22800]
        [drive]
        enabled = true
        amps_per_volt = [1.0, 2.0]
        "#,
    )
    .params()
    .unwrap();
    assert_eq!((p.step_s, p.substeps), (0.0005, 8));
    assert_eq!(p.encoder, Some(Encoder { counts_per_rev: [4096, 22800] }));
    assert_eq!(p.drive, Some(Drive { amps_per_volt: [1.0, 2.0], ..Drive::lab() }));
    assert!(p.friction.is_none() && p.noise.is_none());
}

#[test]
fn errors_name_the_field() {
    let cases = [
        ("step_s = 0.0", "plant.step_s = 0 is out of range: must be positive"),
        ("substeps = 0", "plant.substeps = 0 is out of range: must be 1 to 64"),
        (
            "preset = \"lab\"\n[friction]\ncoulomb_nm = [0.1, -0.2]",
            "plant.friction.coulomb_nm[1] = -0.2 is out of range: must be zero or positive",
        ),
        (
            "preset = \"lab\"\n[noise]\nstd_rad = [0.0, nan]",
            "plant.noise.std_rad[1] must be a finite number, got NaN",
        ),
        (
            "preset = \"lab\"\n[encoder]\ncounts_per_rev = [2, 22800]",
            "plant.encoder.counts_per_rev[0] = 2 is out of range: must be at least 4",
        ),
        (
            "[noise]\nseed = 3",
            "plant.noise: values are given but the noise is off (add `enabled = true`, or remove them)",
        ),
    ];
    for (text, message) in cases {
        assert_eq!(parse(text).params().unwrap_err().to_string(), message, "{text}");
    }
    for unknown in ["substep = 4", "[friction]\ncoulomb = 1.0", "preset = \"simscape\""] {
        let e = toml::from_str::<PlantSpec>(unknown).unwrap_err().to_string();
        assert!(e.contains("unknown"), "{unknown}: {e}");
    }
}

#[test]
fn round_trips_through_toml() {
    let spec = parse("preset = \"lab\"\n[noise]\nseed = 9\n[drive]\nenabled = false");
    let text = toml::to_string(&spec).unwrap();
    assert_eq!(parse(&text), spec);
}
