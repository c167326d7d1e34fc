//! Given paths.

use crate::common::*;
use twolink_cspace::Part;
use twolink_kin::{Arm, JointMetric, JointPos};
use twolink_prm::{End, NoPath, PathPlan, Source};

#[test]
fn a_given_path_is_checked_with_the_same_reasons() {
    let arm = Arm::sim();
    let cs = cspace(&arm, &[circle("bottle", 0.7, 0.0, 0.04)], 2.0);
    let good = vec![
        JointPos::new(-1.0, 0.0),
        JointPos::new(-1.0, 2.0),
        JointPos::new(0.6, 2.0),
        JointPos::new(0.6, 0.0),
    ];
    let p = PathPlan::check(&cs, good.clone()).unwrap();
    assert_eq!((p.source, p.segments()), (Source::Given, 3));
    assert!((p.joint_length_rad - JointMetric::default().path_length(&good)).abs() < 1e-12);
    let bad = vec![JointPos::new(-1.0, 0.0), JointPos::new(0.6, 0.0)];
    let e = PathPlan::check(&cs, bad).unwrap_err();
    let NoPath::SegmentBlocked { index: 0, contacts, .. } = &e else { panic!("{e}") };
    assert_eq!(contacts[0].part, Part::Link2);
    assert!(e.to_string().contains(r#"link 2 hits obstacles[0] (circle "bottle")"#), "{e}");
    let e = PathPlan::check(&cs, vec![JointPos::new(-1.0, 0.0), JointPos::ZERO, JointPos::new(0.6, 2.0)])
        .unwrap_err();
    assert!(matches!(e, NoPath::InCollision { end: End::Waypoint(1), .. }), "{e}");
    assert_eq!(PathPlan::check(&cs, vec![]).unwrap_err(), NoPath::Empty);
}
