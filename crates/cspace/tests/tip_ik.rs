//! Tip vs the thesis' IK transform.

use crate::common::*;
use twolink_cspace::{CSpace, CollisionMode, ObstacleSpec, Obstacles};
use twolink_kin::Arm;

/// The SCENE.md example's workspace obstacles (circle, rectangle, triangle, taught bottle).
pub(crate) fn thesis_style_specs() -> Vec<ObstacleSpec> {
    let text = r#"
        [[obstacles]]
        kind = "circle"
        center_m = [0.45, 0.10]
        radius_m = 0.04

        [[obstacles]]
        kind = "rect"
        center_m = [0.0, 0.55]
        size_m = [0.30, 0.05]
        angle_deg = 0.0

        [[obstacles]]
        kind = "polygon"
        vertices_m = [[0.3, -0.4], [0.5, -0.4], [0.4, -0.25]]

        [[obstacles]]
        kind = "taught-circle"
        joints_rad = [[0.10, 1.20], [0.25, 1.00], [0.18, 0.80]]
    "#;
    let t: toml::Table = toml::from_str(text).expect("valid TOML");
    t["obstacles"].clone().try_into().expect("valid obstacles")
}

/// Counts of the comparison: `(differing, holes, extras, cells)`; holes are cells `tip` blocks
/// and `tip-ik` leaves free, extras the other way round.
fn tip_vs_tip_ik(arm: &Arm, obstacles: &Obstacles) -> (usize, usize, usize, usize, CSpace, CSpace) {
    let tip = CSpace::build(arm, obstacles, &params(CollisionMode::Tip, false, 1.0, 0.0)).expect("tip build");
    let ik =
        CSpace::build(arm, obstacles, &params(CollisionMode::TipIk, false, 1.0, 0.0)).expect("tip-ik build");
    let [n1, n2] = tip.shape();
    let (mut holes, mut extras) = (0, 0);
    for i in 0..n1 {
        for j in 0..n2 {
            match (tip.is_free_cell(i, j), ik.is_free_cell(i, j)) {
                (false, true) => holes += 1,
                (true, false) => extras += 1,
                _ => {}
            }
        }
    }
    (holes + extras, holes, extras, n1 * n2, tip, ik)
}

#[test]
fn tip_and_tip_ik_differ_only_along_borders_and_in_ik_holes() {
    let arm = Arm::sim();
    let obstacles = Obstacles::from_specs(&arm, &thesis_style_specs(), here()).unwrap();
    let (differ, holes, extras, cells, tip, ik) = tip_vs_tip_ik(&arm, &obstacles);
    let fraction = differ as f64 / cells as f64;
    eprintln!(
        "tip vs tip-ik (sim arm, SCENE.md obstacles, 1°): {differ} of {cells} cells differ ({:.3} %): \
         {holes} holes (tip blocks, tip-ik free), {extras} extras (tip-ik blocks, tip free); \
         tip blocks {}, tip-ik blocks {}",
        100.0 * fraction,
        cells - tip.free_count(),
        cells - ik.free_count()
    );
    // An extra comes from a workspace cell whose centre is in the obstacle but whose IK image
    // rounds to a C-space cell whose centre's tip is just outside: within the workspace cell's
    // half diagonal plus the tip's move within half a C-space cell.
    let d = 1f64.to_radians();
    let border = 0.005 / 2f64.sqrt() + (arm.a1() + arm.a2()) * d / 2.0 + arm.a2() * d / 2.0;
    let [n1, n2] = tip.shape();
    let mut interior_holes = 0;
    let mut hole_q2_deg = Vec::new();
    for i in 0..n1 {
        for j in 0..n2 {
            let dist = obstacles.distance_to_point(arm.tip(tip.center(i, j)));
            if tip.is_free_cell(i, j) && !ik.is_free_cell(i, j) {
                assert!(dist <= border, "extra cell ({i}, {j}) is {dist} m from any obstacle");
            }
            if !tip.is_free_cell(i, j)
                && ik.is_free_cell(i, j)
                && (1..n1 - 1).contains(&i)
                && (1..n2 - 1).contains(&j)
            {
                hole_q2_deg.push(tip.center(i, j).q2.to_degrees().round());
                let all_blocked = (i - 1..=i + 1).all(|a| (j - 1..=j + 1).all(|b| !tip.is_free_cell(a, b)));
                interior_holes += usize::from(all_blocked);
            }
        }
    }
    eprintln!(
        "of the holes, {interior_holes} lie inside the tip obstacle region (all 8 neighbours blocked); \
         their q2 in degrees: {hole_q2_deg:?}"
    );
    assert!(fraction < 0.02, "{fraction}");
    // C-space cells into which no 0.5 cm workspace sample maps: their workspace footprint (a
    // sheared parallelogram of area a1·a2·|sin q2|·Δ²) can fall between the lattice points
    assert!(holes > 0, "the IK transform of a 0.5 cm grid leaves holes");
}
