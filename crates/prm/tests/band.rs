//! The blocked cells resolved into squares: passages narrower than a cell, open and closed.

use crate::common::*;
use twolink_cspace::{BAND_CLEARANCE_M, CSpace};
use twolink_kin::{Arm, JointMetric, JointPos};
use twolink_prm::{BandAnswer, NoPath, SearchParams, plan_grid};

/// A joint-space wall across q1 ∈ [−0.1, 0.1] over all of q2, open between `lo_deg` and
/// `hi_deg` (none when equal), at 1°.
fn wall(lo_deg: f64, hi_deg: f64) -> CSpace {
    let arm = Arm::sim();
    let (lo, hi) = (lo_deg.to_radians(), hi_deg.to_radians());
    let specs = if lo < hi {
        vec![jbox([-0.1, -3.2], [0.1, lo]), jbox([-0.1, hi], [0.1, 3.2])]
    } else {
        vec![jbox([-0.1, -3.2], [0.1, 3.2])]
    };
    cspace(&arm, &specs, 1.0)
}

const A: JointPos = JointPos { q1: -1.0, q2: 0.5 };
const B: JointPos = JointPos { q1: 1.0, q2: 0.5 };

#[test]
fn a_gap_narrower_than_a_cell_between_its_centres_is_found() {
    // 0.3° wide, between the cell centres at 30° and 31°: closed on the certified grid and
    // through the band of cell centres
    let cs = wall(30.2, 30.5);
    let band = |q: JointPos| {
        let [i, j] = cs.cell_of(q).unwrap();
        (cs.region(i, j), cs.band_region(i, j))
    };
    let (a, b) = (band(A), band(B));
    assert!(a.0 != b.0 && a.1.is_some() && a.1 != b.1, "{a:?} {b:?}");
    let p = plan_grid(&cs, &JointMetric::default(), A, B, &SearchParams::default()).unwrap();
    assert_eq!((p.waypoints[0], *p.waypoints.last().unwrap()), (A, B));
    assert_collision_free(&cs, &p.waypoints);
    assert!(p.waypoints.windows(2).all(|w| cs.segment_free_exact(w[0], w[1])));
    // through the gap: where the path crosses q1 = 0, q2 lies inside it
    let cross = p.waypoints.windows(2).find(|w| w[0].q1 < 0.0 && w[1].q1 >= 0.0).unwrap();
    let t = -cross[0].q1 / (cross[1].q1 - cross[0].q1);
    let q2 = (cross[0].q2 + t * (cross[1].q2 - cross[0].q2)).to_degrees();
    assert!((30.2..=30.5).contains(&q2), "crosses at q2 = {q2}°");
    // the raw path too is free everywhere: every move lies in free squares or cells
    let raw = plan_grid(
        &cs,
        &JointMetric::default(),
        A,
        B,
        &SearchParams { shortcut: false, ..Default::default() },
    )
    .unwrap();
    assert!(raw.waypoints.windows(2).all(|w| cs.segment_free_exact(w[0], w[1])));
}

#[test]
fn a_closed_wall_is_proven_closed_with_the_clearance() {
    let cs = wall(0.0, 0.0);
    match plan_grid(&cs, &JointMetric::default(), A, B, &SearchParams::default()) {
        Err(NoPath::Separated { band: Some(BandAnswer { proven: true, clearance_m, .. }), .. }) => {
            assert_eq!(clearance_m, BAND_CLEARANCE_M)
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_gap_narrower_than_a_square_is_not_found_and_not_claimed_closed() {
    // 1e-5 rad: less than a square (1/32° ≈ 5.5e-4 rad), inside one cell column
    let lo = 30.3f64;
    let cs = wall(lo, lo + 1e-5f64.to_degrees());
    let e = plan_grid(&cs, &JointMetric::default(), A, B, &SearchParams::default()).unwrap_err();
    match &e {
        NoPath::Separated { band: Some(b), .. } => {
            assert!(!b.proven && b.resolved_cells > 0, "{b:?}");
            assert!(e.to_string().contains("a narrower passage is not ruled out"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}
