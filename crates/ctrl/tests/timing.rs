//! Timing policies and sampling.

use crate::common::*;
use proptest::prelude::*;
use twolink_ctrl::{Error, MotionLimits, Profile, Quantity, Timing, Trajectory, TrajectorySpec};
use twolink_kin::{JointLimits, JointMetric, JointPos, Vector2};

#[test]
fn thesis_timing_pads_with_the_goal_at_rest() {
    let path = thesis_path();
    let traj = Trajectory::new(&path, &TrajectorySpec::default()).unwrap();
    assert_eq!(traj.duration_s(), 10.0);
    assert_eq!(traj.motion_end_s(), 7.5);
    let table = traj.table();
    assert_eq!(table.len(), 10_001);
    assert_eq!(table.rows()[0].t_s, 0.0);
    assert_eq!(table.rows()[10_000].t_s, 10.0);
    for s in &table.rows()[7_500..] {
        assert_eq!(s.q, path[3]);
        assert_eq!((s.qd, s.qdd), (Vector2::zeros(), Vector2::zeros()));
    }
    assert_ne!(table.rows()[7_499].q, path[3]);
    // waypoints are passed exactly, at rest
    for (i, q) in path.iter().enumerate().take(3) {
        let s = traj.sample(2.5 * i as f64);
        assert_eq!(s.q, *q);
        assert_eq!((s.qd, s.qdd), (Vector2::zeros(), Vector2::zeros()));
    }
}

#[test]
fn thesis_timing_shares_by_n_plus_one() {
    for n in 1..6 {
        let path: Vec<JointPos> = (0..=n).map(|i| JointPos::new(0.1 * i as f64, -0.2 * i as f64)).collect();
        let traj = Trajectory::new(&path, &TrajectorySpec { duration_s: 12.0, ..TrajectorySpec::default() })
            .unwrap();
        for d in traj.segment_durations_s() {
            assert!((d - 12.0 / (n as f64 + 1.0)).abs() < 1e-12);
        }
    }
}

#[test]
fn equal_timing_ends_exactly_at_the_duration() {
    let path = thesis_path();
    let traj = Trajectory::new(&path, &spec(Profile::Quintic, Timing::Equal)).unwrap();
    let d = traj.segment_durations_s();
    for di in &d {
        assert!((di - 10.0 / 3.0).abs() < 1e-12);
    }
    assert_eq!(traj.motion_end_s(), 10.0);
    let table = traj.table();
    let last = table.rows().last().unwrap();
    assert_eq!((last.t_s, last.q, last.qd), (10.0, path[3], Vector2::zeros()));
}

#[test]
fn distance_timing_is_proportional_to_joint_distance() {
    let path = thesis_path();
    let traj = Trajectory::new(&path, &spec(Profile::Quintic, Timing::Distance)).unwrap();
    let metric = JointMetric::default();
    let len = metric.path_length(&path);
    for (i, d) in traj.segment_durations_s().iter().enumerate() {
        assert!((d - 10.0 * metric.distance(path[i], path[i + 1]) / len).abs() < 1e-12);
    }
    assert_eq!(traj.motion_end_s(), 10.0);
}

#[test]
fn samples_outside_the_trajectory_are_at_rest() {
    let path = thesis_path();
    for timing in [Timing::Thesis, Timing::Equal, Timing::Distance] {
        for profile in [Profile::Linear, Profile::Quintic] {
            let traj = Trajectory::new(&path, &spec(profile, timing)).unwrap();
            for t in [-1.0, -1e-9, f64::NAN, f64::NEG_INFINITY] {
                let s = traj.sample(t);
                assert_eq!((s.q, s.qd, s.qdd), (path[0], Vector2::zeros(), Vector2::zeros()));
            }
            for t in [traj.motion_end_s(), 10.0, 11.0, 1e9, f64::INFINITY] {
                let s = traj.sample(t);
                assert_eq!((s.q, s.qd, s.qdd), (path[3], Vector2::zeros(), Vector2::zeros()));
            }
        }
    }
}

#[test]
fn repeated_waypoints_are_harmless() {
    let a = JointPos::new(0.2, 0.3);
    let b = JointPos::new(-0.5, 1.0);
    for timing in [Timing::Thesis, Timing::Equal, Timing::Distance] {
        let traj = Trajectory::new(&[a, a, b, b], &spec(Profile::Quintic, timing)).unwrap();
        let table = traj.table();
        assert!(table.rows().iter().all(|s| s.q.is_finite() && s.qd.iter().all(|v| v.is_finite())));
        assert_eq!(table.rows().last().unwrap().q, b);
    }
    // start = goal
    let traj = Trajectory::new(&[a, a], &spec(Profile::Quintic, Timing::Distance)).unwrap();
    assert!(traj.table().rows().iter().all(|s| s.q == a));
    let limits =
        TrajectorySpec { max_velocity_rad_s: Some([1.0, 1.0]), ..spec(Profile::Quintic, Timing::Limits) };
    let traj = Trajectory::new(&[a, a], &limits).unwrap();
    assert_eq!(traj.duration_s(), 0.0);
    assert_eq!(traj.table().len(), 1);
}

#[test]
fn bad_trajectories_are_rejected_with_the_field() {
    let path = thesis_path();
    let err = |s: TrajectorySpec| Trajectory::new(&path, &s).unwrap_err().to_string();
    assert_eq!(
        err(TrajectorySpec { duration_s: -1.0, ..TrajectorySpec::default() }),
        "trajectory.duration_s = -1 is out of range: must be positive"
    );
    assert_eq!(
        err(TrajectorySpec { rate_hz: f64::NAN, ..TrajectorySpec::default() }),
        "trajectory.rate_hz must be a finite number, got NaN"
    );
    assert_eq!(
        err(TrajectorySpec { max_acceleration_rad_s2: Some([1.0, 0.0]), ..TrajectorySpec::default() }),
        "trajectory.max_acceleration_rad_s2[1] = 0 is out of range: must be positive"
    );
    assert!(err(spec(Profile::Quintic, Timing::Limits)).starts_with("trajectory.max_velocity_rad_s: "));
    let linear_limits =
        TrajectorySpec { max_velocity_rad_s: Some([1.0, 1.0]), ..spec(Profile::Linear, Timing::Limits) };
    assert!(err(linear_limits).starts_with("trajectory.timing: \"limits\" needs profile = \"quintic\""));
    assert!(
        err(TrajectorySpec { rate_hz: 1e7, ..TrajectorySpec::default() }).starts_with("trajectory.rate_hz")
    );
    let slow =
        TrajectorySpec { max_velocity_rad_s: Some([1e-6, 1e-6]), ..spec(Profile::Quintic, Timing::Limits) };
    assert!(err(slow).starts_with("trajectory.rate_hz: the limits give a"));
    assert!(matches!(
        Trajectory::new(&path[..1], &TrajectorySpec::default()),
        Err(Error::TooFewWaypoints { count: 1 })
    ));
    let nan = [path[0], JointPos::new(f64::NAN, 0.0)];
    assert!(matches!(
        Trajectory::new(&nan, &TrajectorySpec::default()),
        Err(Error::NonFiniteWaypoint { index: 1, .. })
    ));
}

/// Paths of 2–6 waypoints inside ±2.5 rad whose every segment moves at least 0.1 rad on some
/// joint (so each segment spans enough 1 kHz samples to resolve its peaks to well under 1 %).
fn paths() -> impl Strategy<Value = Vec<JointPos>> {
    (
        -2.0f64..2.0,
        -2.0f64..2.0,
        prop::collection::vec((0.1f64..1.5, -1.5f64..1.5, any::<bool>(), any::<bool>()), 1..6),
    )
        .prop_map(|(q1, q2, steps)| {
            let mut q = JointPos::new(q1, q2);
            let mut out = vec![q];
            for (big, other, swap, negate) in steps {
                let big = if negate { -big } else { big };
                let (mut d1, mut d2) = if swap { (other, big) } else { (big, other) };
                if (q.q1 + d1).abs() > 2.5 {
                    d1 = -d1;
                }
                if (q.q2 + d2).abs() > 2.5 {
                    d2 = -d2;
                }
                q = JointPos::new(q.q1 + d1, q.q2 + d2);
                out.push(q);
            }
            out
        })
}

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn limits_timing_touches_a_limit_on_every_segment_and_never_exceeds(
        path in paths(),
        v in (0.3f64..3.0, 0.3f64..3.0),
        a in (0.5f64..10.0, 0.5f64..10.0),
        which in 0usize..3,
    ) {
        let (vel, acc) = match which {
            0 => (Some([v.0, v.1]), Some([a.0, a.1])),
            1 => (Some([v.0, v.1]), None),
            _ => (None, Some([a.0, a.1])),
        };
        let s = TrajectorySpec { max_velocity_rad_s: vel, max_acceleration_rad_s2: acc, ..spec(Profile::Quintic, Timing::Limits) };
        let traj = Trajectory::new(&path, &s).unwrap();
        let table = traj.table();
        let limits = s.motion_limits();
        prop_assert!(table.check(&JointLimits::thesis(), &limits).is_ok());
        prop_assert!((traj.duration_s() - traj.segment_durations_s().iter().sum::<f64>()).abs() < 1e-9);
        for seg in traj.segments() {
            let mut usage = 0.0f64;
            for row in table.rows().iter().filter(|r| r.t_s >= seg.start_s && r.t_s <= seg.end_s) {
                for j in 0..2 {
                    usage = usage.max(row.qd[j].abs() / limits.max_velocity_rad_s[j]);
                    usage = usage.max(row.qdd[j].abs() / limits.max_acceleration_rad_s2[j]);
                }
            }
            prop_assert!(usage >= 0.99, "segment {:?} uses only {:.4} of its limits", seg, usage);
            prop_assert!(usage <= 1.0 + 1e-9);
        }
    }
}

#[test]
fn limits_timing_on_the_thesis_path() {
    let s = TrajectorySpec {
        max_velocity_rad_s: Some([1.0, 1.5]),
        max_acceleration_rad_s2: Some([2.0, 3.0]),
        ..spec(Profile::Quintic, Timing::Limits)
    };
    let traj = Trajectory::new(&thesis_path(), &s).unwrap();
    let table = traj.table();
    table.check(&JointLimits::thesis(), &s.motion_limits()).unwrap();
    let limits = s.motion_limits();
    for seg in traj.segments() {
        let rows = table.rows().iter().filter(|r| r.t_s >= seg.start_s && r.t_s <= seg.end_s);
        let mut usage = [0.0f64; 4]; // v1, v2, a1, a2 as fractions of their limits
        for r in rows {
            for j in 0..2 {
                usage[j] = usage[j].max(r.qd[j].abs() / limits.max_velocity_rad_s[j]);
                usage[2 + j] = usage[2 + j].max(r.qdd[j].abs() / limits.max_acceleration_rad_s2[j]);
            }
        }
        eprintln!(
            "segment {:.4} s: |q̇1|, |q̇2|, |q̈1|, |q̈2| reach {usage:.4?} of their limits",
            seg.duration_s()
        );
        let top = usage.iter().copied().fold(0.0, f64::max);
        assert!((0.99..=1.0 + 1e-9).contains(&top), "{usage:?}");
    }
}

#[test]
fn the_check_names_the_sample_joint_and_quantity() {
    let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, 2.0)];
    let table = Trajectory::new(&path, &TrajectorySpec::default()).unwrap().table();
    let joints = JointLimits::thesis();
    assert!(table.check(&joints, &MotionLimits::NONE).is_ok());
    // 2 rad in 5 s: peak q̇2 = 15·2/40 = 0.75 rad/s at t = 2.5 s
    let slow = MotionLimits { max_velocity_rad_s: [1.0, 0.7], ..MotionLimits::NONE };
    let Err(Error::SampleBeyondLimits { t_s, joint, quantity, value, limit }) = table.check(&joints, &slow)
    else {
        panic!("expected a velocity violation");
    };
    assert_eq!((joint, quantity, limit), (1, Quantity::Velocity, 0.7));
    assert!(value > 0.7 && t_s > 0.0 && t_s < 2.5);
    // a waypoint beyond ±175°
    let far = [JointPos::new(0.0, 0.0), JointPos::from_degrees(0.0, 178.0)];
    let table = Trajectory::new(&far, &TrajectorySpec::default()).unwrap().table();
    assert!(matches!(
        table.check(&joints, &MotionLimits::NONE),
        Err(Error::SampleBeyondLimits { joint: 1, quantity: Quantity::Position, .. })
    ));
    // the linear profile's velocity steps break any acceleration limit
    let lin = Trajectory::new(&path, &spec(Profile::Linear, Timing::Thesis)).unwrap().table();
    let acc = MotionLimits { max_acceleration_rad_s2: [100.0, 100.0], ..MotionLimits::NONE };
    assert!(matches!(
        lin.check(&joints, &acc),
        Err(Error::SampleBeyondLimits { t_s: 0.0, quantity: Quantity::Acceleration, .. })
    ));
}

#[test]
fn linear_profile_rows() {
    let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, -2.0), JointPos::new(1.0, 0.0)];
    let s = TrajectorySpec {
        profile: Profile::Linear,
        timing: Timing::Equal,
        duration_s: 4.0,
        rate_hz: 100.0,
        ..TrajectorySpec::default()
    };
    let traj = Trajectory::new(&path, &s).unwrap();
    let rows = traj.table();
    let rows = rows.rows();
    assert_eq!(rows.len(), 401);
    // constant velocity 1/2 and -1 in segment 1, 0 and 1 in segment 2
    assert_eq!(rows[50].qd, Vector2::new(0.5, -1.0));
    assert_eq!(rows[50].q, JointPos::new(0.25, -0.5));
    assert_eq!(rows[300].qd, Vector2::new(0.0, 1.0));
    // the steps appear as one-sample accelerations Δq̇·rate; zero elsewhere
    assert_eq!(rows[0].qdd, Vector2::new(50.0, -100.0));
    assert_eq!(rows[200].qdd, Vector2::new(-50.0, 200.0));
    assert_eq!(rows[400].qdd, Vector2::new(0.0, -100.0));
    let spikes = rows.iter().filter(|r| r.qdd != Vector2::zeros()).count();
    assert_eq!(spikes, 3);
    assert_eq!(rows[400].q, path[2]);
}

#[test]
fn csv_round_trips() {
    let traj =
        Trajectory::new(&thesis_path(), &TrajectorySpec { rate_hz: 50.0, ..TrajectorySpec::default() })
            .unwrap();
    let table = traj.table();
    let mut buf = Vec::new();
    table.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_s,q1_rad,qd1_rad_s,qdd1_rad_s2,q2_rad,qd2_rad_s,qdd2_rad_s2"));
    let parsed: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(parsed.len(), table.len());
    for (row, s) in parsed.iter().zip(table.rows()) {
        assert_eq!(row, &vec![s.t_s, s.q.q1, s.qd.x, s.qdd.x, s.q.q2, s.qd.y, s.qdd.y]);
    }
}

#[test]
fn sample_counts_for_fractional_durations() {
    let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, 0.0)];
    for (duration_s, rate_hz, rows) in
        [(10.0, 1000.0, 10_001), (0.3, 1000.0, 301), (2.5005, 1000.0, 2502), (1.0, 3.0, 4)]
    {
        let s = TrajectorySpec { duration_s, rate_hz, ..TrajectorySpec::default() };
        let traj = Trajectory::new(&path, &s).unwrap();
        let table = traj.table();
        assert_eq!(table.len(), rows, "{duration_s} s at {rate_hz} Hz");
        let last = table.rows().last().unwrap();
        assert!(last.t_s >= duration_s - 1e-12);
        assert_eq!(last.q, path[1]);
    }
}
