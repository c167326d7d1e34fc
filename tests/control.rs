//! Issue 17's tracking goal, end to end through the root library: the default scene with
//! `timing = "smooth"` on the lab plant (friction, stiction, drive, encoders, noise) tracks within
//! 0.01 rad at worst with the plant-aware feed-forward (kin's rigid arm plus the plant's rotor
//! inertia and friction), and feedback alone does not reach it.

use twolink::{Options, Scene, compute};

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
