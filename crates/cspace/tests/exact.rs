//! The exact continuous segment check.

use crate::common::*;
use crate::reference::random_scene;
use crate::reference::{random_arm, varied_scene};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{CSpace, CSpaceParams, Checker, CollisionMode, ObstacleSpec, Obstacles, Part};
use twolink_kin::{Arm, JointPos, interpolate};

/// The exact distance of the collision bodies of `mode` at `q` (parry, the point checker).
fn body_distance(checker: &Checker, mode: CollisionMode, q: JointPos) -> f64 {
    match mode {
        CollisionMode::FullLink => checker.clearance(q),
        _ => checker.tip_clearance(q),
    }
}

/// Dense samples along `a → b`, spaced so that no body point moves more than `spacing_m` between
/// two samples (the motion bound of the links, computed here from the arm's reach).
fn dense(arm: &Arm, a: JointPos, b: JointPos, spacing_m: f64) -> impl Iterator<Item = JointPos> {
    let d = b - a;
    let reach = arm.reach_max_m() + 0.2;
    let travel = reach * (d.q1.abs() + (d.q1 + d.q2).abs());
    let n = ((travel / spacing_m).ceil() as usize).max(1);
    (0..=n).map(move |k| interpolate(a, b, k as f64 / n as f64))
}

#[test]
fn exact_segments_are_never_free_where_dense_sampling_finds_contact() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (mut free, mut blocked, mut near) = (0usize, 0usize, 0usize);
    for scene in 0..6 {
        let (arm, cs, mode) = varied_scene(scene, &mut rng, 0.01);
        let margin = cs.params().margin_m;
        let checker = cs.checker();
        let lim = *arm.limits();
        for _ in 0..40 {
            let a =
                JointPos::new(rng.random_range(lim.lo.q1..lim.hi.q1), rng.random_range(lim.lo.q2..lim.hi.q2));
            let span = rng.random_range(0.05..0.3);
            let b = a + JointPos::new(rng.random_range(-span..span), rng.random_range(-span..span));
            if !lim.contains(b) {
                continue;
            }
            let min = dense(&arm, a, b, 2e-4)
                .map(|q| body_distance(checker, mode, q))
                .fold(f64::INFINITY, f64::min);
            let exact = cs.segment_free_exact(a, b);
            if exact {
                // free: every dense sample clear of the margin
                assert!(min > margin, "scene {scene}: {a} → {b} exactly free, but a sample is {min} m away");
                free += 1;
            } else {
                // not free: where it stopped is within margin + ε, and the dense walk (samples 0.2 mm
                // of travel apart) gets within 0.1 mm of that
                let c = cs.segment_contact_exact(a, b).expect("a stop");
                let at = body_distance(checker, mode, c.at);
                assert!(at <= margin + twolink_cspace::EXACT_EPS_M + 1e-12, "scene {scene}: stop at {at} m");
                assert!(!c.contacts.is_empty() && !c.budget, "scene {scene}: {c:?}");
                assert!(min <= margin + 1e-4, "scene {scene}: not free but the dense minimum is {min}");
                blocked += 1;
            }
            if (min - margin).abs() < 0.01 {
                near += 1;
            }
        }
    }
    assert!(free > 40 && blocked > 40 && near > 10, "{free} free, {blocked} blocked, {near} near");
}

#[test]
fn exact_agrees_with_the_certified_grid_far_from_obstacles() {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let mut agreed = [0usize; 2];
    for scene in 0..3 {
        let arm = if scene == 0 { Arm::sim() } else { random_arm(&mut rng) };
        let (specs, _) = random_scene(&mut rng, &arm);
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let cs = CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, true, 1.0, 0.0)).unwrap();
        let lim = *arm.limits();
        for _ in 0..200 {
            let a =
                JointPos::new(rng.random_range(lim.lo.q1..lim.hi.q1), rng.random_range(lim.lo.q2..lim.hi.q2));
            let span = 30.0 * cs.resolution_rad();
            let b = a + JointPos::new(rng.random_range(-span..span), rng.random_range(-span..span));
            if !lim.contains(b) {
                continue;
            }
            let grid = cs.segment_free(a, b);
            let min =
                dense(&arm, a, b, 2e-3).map(|q| cs.checker().clearance(q)).fold(f64::INFINITY, f64::min);
            // the certified grid is sound: whatever it accepts is exactly free
            if grid {
                assert!(cs.segment_free_exact(a, b), "scene {scene}: grid-free {a} → {b} not exactly free");
                agreed[1] += 1;
            }
            // far from obstacles (every sample 3 cm clear: more than the growth plus a cell's travel)
            // both accept; through an obstacle both refuse
            if min > 0.03 {
                assert!(grid && cs.segment_free_exact(a, b), "scene {scene}: {a} → {b} {min} m clear");
            }
            if min == 0.0 {
                assert!(!grid && !cs.segment_free_exact(a, b));
                agreed[0] += 1;
            }
        }
    }
    assert!(agreed[0] > 25 && agreed[1] > 100, "{agreed:?}");
}

#[test]
fn exact_segment_decides_a_graze_at_the_tolerance() {
    // q2 = 0: the arm is straight and its farthest point, link 2's outer corner, circles the base
    // at R; a disk on the x axis at R + r + δ is missed by exactly δ as q1 sweeps through 0
    let arm = Arm::sim();
    let b2 = arm.links()[1].body();
    let r_far = (arm.a1() + b2.x_max_m).hypot(b2.half_width_m);
    let eps = twolink_cspace::EXACT_EPS_M;
    for (delta, margin, free) in [
        (1e-3, 0.0, true),
        (2.0 * eps, 0.0, true),
        (0.5 * eps, 0.0, false),
        (-1e-6, 0.0, false),
        (0.004 + 2.0 * eps, 0.004, true),
        (0.004 + 0.5 * eps, 0.004, false),
    ] {
        let r = 0.05;
        let specs = [ObstacleSpec::Circle {
            name: Some("post".into()),
            center_m: [r_far + r + delta, 0.0],
            radius_m: r,
        }];
        let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
        let cs =
            CSpace::build(&arm, &obstacles, &params(CollisionMode::FullLink, true, 1.0, margin)).unwrap();
        let (a, b) = (JointPos::new(-0.4, 0.0), JointPos::new(0.4, 0.0));
        assert_eq!(cs.segment_free_exact(a, b), free, "δ = {delta}, margin {margin}");
        assert_eq!(cs.segment_free_exact(b, a), free, "reversed, δ = {delta}");
        // the certified grid refuses all of them: the corner passes within its growth bound
        assert!(!cs.segment_free(a, b));
        if !free {
            let c = cs.segment_contact_exact(a, b).unwrap();
            // the corner at angle −atan(hw / (a1 + x_max)) reaches the axis at q1 = atan(...)
            let t_touch = 0.5 - (b2.half_width_m / (arm.a1() + b2.x_max_m)).atan() / 0.8;
            assert!((c.t - t_touch).abs() < 0.01, "t {} vs {t_touch}", c.t);
            assert_eq!((c.contacts[0].part, c.contacts[0].name.as_deref()), (Part::Link2, Some("post")));
        }
        // a wider clearance asked: refused when δ is below it
        assert_eq!(cs.segment_clear_exact(a, b, 5e-4), delta - margin > 5e-4 + eps);
    }
}

#[test]
fn exact_segment_against_joint_boxes_limits_and_nan() {
    let arm = Arm::sim();
    let specs = [ObstacleSpec::JointBox {
        name: Some("keep-out".into()),
        min_rad: [-0.25, -0.25],
        max_rad: [0.25, 0.25],
    }];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    // past the corner (0.25, 0.25) along the anti-diagonal: touching the closed box counts
    let through_corner = (JointPos::new(0.0, 0.5), JointPos::new(0.5, 0.0));
    assert!(!cs.segment_free_exact(through_corner.0, through_corner.1));
    let c = cs.segment_contact_exact(through_corner.0, through_corner.1).unwrap();
    // (the crossing is found within JOINT_BOX_EPS_RAD of the faces: 2e-12 of t at 0.5 rad per unit)
    assert!((c.t - 0.5).abs() < 1e-11 && c.contacts[0].part == Part::Joints, "{c:?}");
    let beside = (JointPos::new(0.0, 0.51), JointPos::new(0.51, 0.0));
    assert!(
        cs.segment_free_exact(beside.0, beside.1) && cs.segment_contact_exact(beside.0, beside.1).is_none()
    );
    // a segment along an axis through the box, and one inside it
    assert!(!cs.segment_free_exact(JointPos::new(-1.0, 0.0), JointPos::new(1.0, 0.0)));
    assert!(!cs.segment_free_exact(JointPos::new(0.1, 0.1), JointPos::new(0.1, 0.1)));
    // beyond the limits or NaN: never free
    let out = JointPos::new(3.2, 0.0);
    assert!(!cs.segment_free_exact(JointPos::new(2.0, 1.0), out) && !cs.is_free_exact(out));
    let c = cs.segment_contact_exact(JointPos::new(2.0, 1.0), out).unwrap();
    assert_eq!((c.t, c.contacts.len()), (1.0, 0));
    let nan = JointPos::new(f64::NAN, 0.0);
    assert!(!cs.segment_free_exact(nan, JointPos::new(1.0, 1.0)) && !cs.is_free_exact(nan));
    // a point segment is its point
    let q = JointPos::new(1.0, 1.0);
    assert!(cs.segment_free_exact(q, q) && cs.is_free_exact(q));
}

/// Segments that run along a joint box's face, or end next to it, one or a few ulps outside: the
/// soak found a straight segment at `q2 = max + 1 ulp` that the exact check called free while
/// `interpolate` put one of its points on the face, inside the closed box, and a segment ending
/// one ulp below a face that it called blocked. The exact check must agree with every
/// interpolated point, and a segment that only crosses a face within rounding of a corner is
/// refused rather than called free.
#[test]
fn exact_segment_next_to_joint_box_faces_agrees_with_its_points() {
    let arm = Arm::sim();
    let (min, max) = ([0.5074951929447276, -0.5271362899215669], [1.572081867115735, -0.07380680521300881]);
    let specs = [ObstacleSpec::JointBox { name: None, min_rad: min, max_rad: max }];
    let obstacles = Obstacles::from_specs(&arm, &specs, here()).unwrap();
    let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    let up = |x: f64, n: i32| (0..n).fold(x, |x, _| x.next_up());
    let down = |x: f64, n: i32| (0..n).fold(x, |x, _| x.next_down());
    // along the upper q2 face, 1–3 ulps above it, q1 across the box (the soak's case)
    for n in 1..=3 {
        let (a, b) = (JointPos::new(0.748009, up(max[1], n)), JointPos::new(0.807348, up(max[1], n)));
        assert!(cs.segment_free_exact(a, b), "{n} ulps above the face");
        assert!((0..=1000).all(|k| cs.is_free_exact(interpolate(a, b, k as f64 / 1000.0))));
        // and on the face itself: in the closed box
        let on = JointPos::new(a.q1, max[1]);
        assert!(!cs.segment_free_exact(on, JointPos::new(b.q1, max[1])) && !cs.is_free_exact(on));
    }
    // from far below, ending 1 ulp below the lower q2 face (the soak's other case), and ending on it
    let from = JointPos::new(0.67475631028424, -1.2);
    for (end, free) in [(down(min[1], 1), true), (min[1], false)] {
        let goal = JointPos::new(0.9, end);
        assert_eq!(cs.segment_free_exact(from, goal), free, "end {end}");
        assert_eq!(cs.segment_contact_exact(from, goal).is_none(), free);
    }
    // random segments through a ±4 ulp neighbourhood of the box's corners, either joint moving
    // or not: free only when every interpolated point is, and a refusal names the box
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut free, mut refused) = (0, 0);
    for _ in 0..20_000 {
        let corner = [[min[0], max[0]][rng.random_range(0..2)], [min[1], max[1]][rng.random_range(0..2)]];
        let jitter = |x: f64, rng: &mut ChaCha8Rng| {
            let n = rng.random_range(-4..=4);
            if n >= 0 { up(x, n) } else { down(x, -n) }
        };
        let through = JointPos::new(jitter(corner[0], &mut rng), jitter(corner[1], &mut rng));
        let dir = JointPos::new(
            [0.0, rng.random_range(-0.3..0.3)][rng.random_range(0..2)],
            rng.random_range(-0.3..0.3),
        );
        let s = rng.random_range(0.0..1.0);
        let (a, b) = (through - dir * s, through + dir * (1.0 - s));
        if cs.segment_free_exact(a, b) {
            free += 1;
            let ts = (0..=64).map(|k| k as f64 / 64.0).chain([s]);
            assert!(ts.map(|t| interpolate(a, b, t)).all(|q| cs.is_free_exact(q)), "{a} → {b}");
        } else {
            refused += 1;
            let c = cs.segment_contact_exact(a, b).unwrap();
            assert_eq!(c.contacts.iter().map(|c| c.part).collect::<Vec<_>>(), [Part::Joints], "{c:?}");
        }
    }
    assert!(free > 1000 && refused > 1000, "{free} free, {refused} refused");
}

/// A certified free cell keeps more than `margin + ε` (the exact check's standard of free) at
/// every configuration: the growth carries `CERTIFIED_SLACK_M`. A disk placed so that the tip at a
/// cell's centre clears it by the growth's motion bound plus 0.5 µm blocks the cell (with 1 nm of
/// slack it would be free); plus 1.5 µm leaves it free (the slack is no larger than it says).
#[test]
fn certified_cells_keep_the_exact_checks_tolerance() {
    let arm = Arm::sim();
    let margin = 0.004;
    let p = params(CollisionMode::Tip, true, 1.0, margin);
    let probe = CSpace::build(&arm, &Obstacles::from_specs(&arm, &[], here()).unwrap(), &p).unwrap();
    let motion = probe.growth().tip_m - twolink_cspace::CERTIFIED_SLACK_M;
    const { assert!(twolink_cspace::CERTIFIED_SLACK_M > twolink_cspace::EXACT_EPS_M) };
    let [i, j] = probe.cell_of(JointPos::new(0.3, 0.8)).unwrap();
    let tip = arm.tip(probe.center(i, j));
    let radius = 0.05;
    for (extra, free) in [(0.5e-6, false), (1.5e-6, true)] {
        let c = tip + twolink_kin::Vector2::new(1.0, 0.0) * (radius + margin + motion + extra);
        let specs = [ObstacleSpec::Circle { name: None, center_m: [c.x, c.y], radius_m: radius }];
        let cs = CSpace::build(&arm, &Obstacles::from_specs(&arm, &specs, here()).unwrap(), &p).unwrap();
        assert_eq!(cs.is_free_cell(i, j), free, "tip clears the disk by the motion bound + {extra} m");
    }
}
