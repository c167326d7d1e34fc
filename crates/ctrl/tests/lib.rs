//! Integration tests of `twolink-ctrl`: the thesis' appendix 8.5 numbers, closed forms (the
//! rest-to-rest quintic, the analytic second-order step response, the continuous PID), transfer
//! functions written out by hand for the discrete PID, and properties (proptest, fixed seeds).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use twolink_ctrl::quintic::{self, Coefficients, JointState};
use twolink_ctrl::{
    AntiWindup, ControlSpec, Controller, Discretization, Error, GainPreset, JointControl, MotionLimits, Pid,
    PidParams, Profile, Quantity, Sample, StepMetrics, Timing, TorqueProfile, Trajectory, TrajectorySpec,
};
use twolink_kin::{Arm, JointLimits, JointMetric, JointPos, Vector2};

fn config(cases: u32) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(5), failure_persistence: None, ..Config::default() }
}

/// The section 5 test path: start (3π/4, π/2), goal (−π/2, −π/2), via the roadmap cells
/// (85°, −135°) and (−137°, 146°) (SPEC prints them as (1.4835, −2.3562), (−2.3911, 2.5482)).
fn thesis_path() -> [JointPos; 4] {
    [
        JointPos::new(3.0 * FRAC_PI_4, FRAC_PI_2),
        JointPos::from_degrees(85.0, -135.0),
        JointPos::from_degrees(-137.0, 146.0),
        JointPos::new(-FRAC_PI_2, -FRAC_PI_2),
    ]
}

fn spec(profile: Profile, timing: Timing) -> TrajectorySpec {
    TrajectorySpec { profile, timing, ..TrajectorySpec::default() }
}

/// True when `x` rounds to `printed` at the printed precision (MATLAB `format short`: `2.3562`,
/// `-0.0010`, `-1.6742e-06`).
fn agrees_to_printed(x: f64, printed: &str) -> bool {
    let v: f64 = printed.parse().expect("a number");
    let (mantissa, exp) = match printed.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().expect("an exponent")),
        None => (printed, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let half_ulp = 0.5 * 10f64.powi(exp - decimals);
    (x - v).abs() <= half_ulp * (1.0 + 1e-9)
}

// ---------------------------------------------------------------------------------------------
// Quintic: the thesis' appendix 8.5, boundary conditions, the 6×6 solve

/// Appendix 8.5, fig. 8.5: the first 30 rows of `finalQ1` and `finalQ2` (t, q, q̇, q̈) as printed.
#[rustfmt::skip]
const FINAL_Q1: [[&str; 4]; 30] = [
    ["0", "2.3562", "0", "0"],
    ["1.0000e-03", "2.3562", "-1.6742e-06", "-0.0033"],
    ["0.0020", "2.3562", "-6.6913e-06", "-0.0067"],
    ["0.0030", "2.3562", "-1.5043e-05", "-0.0100"],
    ["0.0040", "2.3562", "-2.6723e-05", "-0.0133"],
    ["0.0050", "2.3562", "-4.1721e-05", "-0.0167"],
    ["0.0060", "2.3562", "-6.0029e-05", "-0.0200"],
    ["0.0070", "2.3562", "-8.1641e-05", "-0.0233"],
    ["0.0080", "2.3562", "-1.0655e-04", "-0.0266"],
    ["0.0090", "2.3562", "-1.3474e-04", "-0.0298"],
    ["0.0100", "2.3562", "-1.6621e-04", "-0.0331"],
    ["0.0110", "2.3562", "-2.0096e-04", "-0.0364"],
    ["0.0120", "2.3562", "-2.3896e-04", "-0.0396"],
    ["0.0130", "2.3562", "-2.8022e-04", "-0.0429"],
    ["0.0140", "2.3562", "-3.2473e-04", "-0.0461"],
    ["0.0150", "2.3562", "-3.7248e-04", "-0.0494"],
    ["0.0160", "2.3562", "-4.2346e-04", "-0.0526"],
    ["0.0170", "2.3562", "-4.7766e-04", "-0.0558"],
    ["0.0180", "2.3562", "-5.3508e-04", "-0.0590"],
    ["0.0190", "2.3562", "-5.9570e-04", "-0.0622"],
    ["0.0200", "2.3562", "-6.5953e-04", "-0.0654"],
    ["0.0210", "2.3562", "-7.2654e-04", "-0.0686"],
    ["0.0220", "2.3562", "-7.9674e-04", "-0.0718"],
    ["0.0230", "2.3562", "-8.7011e-04", "-0.0750"],
    ["0.0240", "2.3562", "-9.4666e-04", "-0.0781"],
    ["0.0250", "2.3562", "-0.0010", "-0.0813"],
    ["0.0260", "2.3562", "-0.0011", "-0.0844"],
    ["0.0270", "2.3562", "-0.0012", "-0.0876"],
    ["0.0280", "2.3562", "-0.0013", "-0.0907"],
    ["0.0290", "2.3562", "-0.0014", "-0.0938"],
];

#[rustfmt::skip]
const FINAL_Q2: [[&str; 4]; 30] = [
    ["0", "1.5708", "0", "0"],
    ["1.0000e-03", "1.5708", "-7.5338e-06", "-0.0151"],
    ["0.0020", "1.5708", "-3.0111e-05", "-0.0301"],
    ["0.0030", "1.5708", "-6.7696e-05", "-0.0451"],
    ["0.0040", "1.5708", "-1.2025e-04", "-0.0600"],
    ["0.0050", "1.5708", "-1.8774e-04", "-0.0749"],
    ["0.0060", "1.5708", "-2.7013e-04", "-0.0898"],
    ["0.0070", "1.5708", "-3.6739e-04", "-0.1047"],
    ["0.0080", "1.5708", "-4.7947e-04", "-0.1195"],
    ["0.0090", "1.5708", "-6.0634e-04", "-0.1343"],
    ["0.0100", "1.5708", "-7.4796e-04", "-0.1490"],
    ["0.0110", "1.5708", "-9.0431e-04", "-0.1637"],
    ["0.0120", "1.5708", "-0.0011", "-0.1784"],
    ["0.0130", "1.5708", "-0.0013", "-0.1930"],
    ["0.0140", "1.5708", "-0.0015", "-0.2076"],
    ["0.0150", "1.5708", "-0.0017", "-0.2221"],
    ["0.0160", "1.5708", "-0.0019", "-0.2367"],
    ["0.0170", "1.5708", "-0.0021", "-0.2511"],
    ["0.0180", "1.5708", "-0.0024", "-0.2656"],
    ["0.0190", "1.5708", "-0.0027", "-0.2800"],
    ["0.0200", "1.5708", "-0.0030", "-0.2944"],
    ["0.0210", "1.5708", "-0.0033", "-0.3087"],
    ["0.0220", "1.5708", "-0.0036", "-0.3230"],
    ["0.0230", "1.5708", "-0.0039", "-0.3373"],
    ["0.0240", "1.5708", "-0.0043", "-0.3516"],
    ["0.0250", "1.5708", "-0.0046", "-0.3658"],
    ["0.0260", "1.5708", "-0.0050", "-0.3799"],
    ["0.0270", "1.5707", "-0.0054", "-0.3941"],
    ["0.0280", "1.5707", "-0.0058", "-0.4081"],
    ["0.0290", "1.5707", "-0.0062", "-0.4222"],
];

#[test]
fn thesis_appendix_rows_agree_to_the_printed_digits() {
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap();
    assert_eq!(traj.segment_durations_s(), [2.5, 2.5, 2.5]);
    let table = traj.table();
    for (joint, printed) in [(0, &FINAL_Q1), (1, &FINAL_Q2)] {
        let rows = table.joint(joint);
        for (k, p) in printed.iter().enumerate() {
            for c in 0..4 {
                assert!(
                    agrees_to_printed(rows[k][c], p[c]),
                    "finalQ{} row {} column {}: {} does not print as {}",
                    joint + 1,
                    k + 1,
                    c + 1,
                    rows[k][c],
                    p[c]
                );
            }
        }
    }
}

#[test]
fn spec_check_values() {
    // SPEC §3, stated directly
    let s1 = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap().sample(0.001);
    assert_eq!(format!("{:.4}", s1.q.q1), "2.3562");
    assert_eq!(format!("{:.4e}", s1.qd.x), "-1.6742e-6");
    assert_eq!(format!("{:.4}", s1.qdd.x), "-0.0033");
    assert_eq!(format!("{:.4}", s1.q.q2), "1.5708");
    assert_eq!(format!("{:.4e}", s1.qd.y), "-7.5338e-6");
    assert_eq!(format!("{:.4}", s1.qdd.y), "-0.0151");
    let s2 = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap().sample(0.002);
    assert_eq!(format!("{:.4e}", s2.qd.x), "-6.6913e-6");
    assert_eq!(format!("{:.4e}", s2.qd.y), "-3.0111e-5");
    eprintln!(
        "t = 0.001 s: q1 {:.6} qd1 {:.6e} qdd1 {:.6e} q2 {:.6} qd2 {:.6e} qdd2 {:.6e}",
        s1.q.q1, s1.qd.x, s1.qdd.x, s1.q.q2, s1.qd.y, s1.qdd.y
    );
    eprintln!("t = 0.002 s: qd1 {:.6e} qd2 {:.6e}", s2.qd.x, s2.qd.y);
}

#[test]
fn the_thesis_used_the_grid_angles_not_their_printed_roundings() {
    // With the 4-decimal waypoint of SPEC (1.4835) the t = 0.002 s velocity prints -6.6916e-06,
    // not the thesis' -6.6913e-06; the 1° grid cell 85° reproduces it.
    let rounded = [JointPos::new(3.0 * FRAC_PI_4, FRAC_PI_2), JointPos::new(1.4835, -2.3562)];
    let grid = [rounded[0], JointPos::from_degrees(85.0, -135.0)];
    let qd1 = |path: &[JointPos]| {
        let spec = TrajectorySpec { duration_s: 5.0, ..TrajectorySpec::default() }; // 1 segment of 2.5 s
        Trajectory::new(path, &spec).unwrap().sample(0.002).qd.x
    };
    assert!(!agrees_to_printed(qd1(&rounded), "-6.6913e-06"));
    assert!(agrees_to_printed(qd1(&grid), "-6.6913e-06"));
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn quintic_boundaries_are_exact(q0 in -3.0f64..3.0, qf in -3.0f64..3.0, t in 0.01f64..20.0) {
        let a = quintic::rest_to_rest(q0, qf, t, 0.0);
        let b = quintic::rest_to_rest(q0, qf, t, t);
        prop_assert_eq!((a.q, a.qd, a.qdd), (q0, 0.0, 0.0));
        prop_assert_eq!((b.q, b.qd, b.qdd), (qf, 0.0, 0.0));
    }

    #[test]
    fn the_6x6_solve_equals_the_closed_form(q0 in -3.0f64..3.0, qf in -3.0f64..3.0, t in 0.05f64..20.0) {
        let rest = |q| JointState { q, qd: 0.0, qdd: 0.0 };
        let solved = Coefficients::solve(t, rest(q0), rest(qf)).unwrap();
        let closed = Coefficients::rest_to_rest(q0, qf, t);
        for k in 0..6 {
            let scale = closed.0[k].abs().max(1e-300);
            prop_assert!((solved.0[k] - closed.0[k]).abs() <= 1e-9 * scale + 1e-12,
                "a{}: {} vs {}", k, solved.0[k], closed.0[k]);
        }
        // and the thesis' polynomial in t evaluates to the factored form everywhere
        let d = (qf - q0).abs().max(1e-3);
        for i in 0..=50 {
            let tt = t * i as f64 / 50.0;
            let (p, f) = (solved.eval(tt), quintic::rest_to_rest(q0, qf, t, tt));
            prop_assert!((p.q - f.q).abs() < 1e-9 * (1.0 + d));
            prop_assert!((p.qd - f.qd).abs() < 1e-9 * (1.0 + d / t));
            prop_assert!((p.qdd - f.qdd).abs() < 1e-9 * (1.0 + d / (t * t)));
        }
    }

    #[test]
    fn quintic_derivatives_match_finite_differences(q0 in -3.0f64..3.0, qf in -3.0f64..3.0, t in 0.5f64..10.0, s in 0.01f64..0.99) {
        let h = 1e-5 * t;
        let at = |x| quintic::rest_to_rest(q0, qf, t, x);
        let (m, c, p) = (at(s * t - h), at(s * t), at(s * t + h));
        prop_assert!((c.qd - (p.q - m.q) / (2.0 * h)).abs() < 1e-6 * (1.0 + (qf - q0).abs() / t));
        prop_assert!((c.qdd - (p.qd - m.qd) / (2.0 * h)).abs() < 1e-6 * (1.0 + (qf - q0).abs() / (t * t)));
    }
}

#[test]
fn quintic_peaks_match_the_formulas() {
    let (q0, qf, t) = (0.3f64, -1.9f64, 1.7f64);
    let d = (qf - q0).abs();
    let (mut v, mut a) = (0.0f64, 0.0f64);
    for i in 0..=200_000 {
        let s = quintic::rest_to_rest(q0, qf, t, t * i as f64 / 200_000.0);
        v = v.max(s.qd.abs());
        a = a.max(s.qdd.abs());
    }
    assert!((v - 15.0 * d / (8.0 * t)).abs() < 1e-9 * v);
    assert!((a - 10.0 / 3f64.sqrt() * d / (t * t)).abs() < 1e-6 * a);
}

// ---------------------------------------------------------------------------------------------
// Timing policies and sampling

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

// ---------------------------------------------------------------------------------------------
// Found by fuzzing (`fuzz/fuzz_targets/control.rs`, docs/fuzzing.md)

#[test]
fn distance_timing_with_a_repeated_goal_has_no_negative_duration() {
    // the prefix sums of the first two segments rounded past duration_s: the last segment, which
    // does not move, lasted −1.8e-15 s
    let a = JointPos::new(-1.926261861146633, 0.4963509033047458);
    let b = JointPos::new(0.3723990394250553, -1.926261861146633);
    let path = [JointPos::ZERO, a, b, b];
    let traj = Trajectory::new(&path, &spec(Profile::Quintic, Timing::Distance)).unwrap();
    let d = traj.segment_durations_s();
    assert!(d.iter().all(|&t| t >= 0.0), "{d:?}");
    assert_eq!(d[2], 0.0);
    assert_eq!(traj.motion_end_s(), 10.0);
    assert!(traj.segments().windows(2).all(|w| w[0].end_s == w[1].start_s));
}

#[test]
fn quintic_ends_are_exact_however_short_the_segment() {
    // T² underflows to 0: q̈ was 0/0 = NaN at t = 0 for a joint that does not move, ∞·0 for one
    // that does
    let still = [JointPos::new(0.0, -1.0); 5];
    let s = TrajectorySpec { duration_s: 1e-300, rate_hz: 1.26e-321, ..TrajectorySpec::default() };
    let traj = Trajectory::new(&still, &s).unwrap();
    let r = traj.sample(0.0);
    assert_eq!((r.q, r.qd, r.qdd), (still[0], Vector2::zeros(), Vector2::zeros()));
    for (t, q) in [(0.0, 0.0), (1e-200, 1.0)] {
        let e = quintic::rest_to_rest(0.0, 1.0, 1e-200, t);
        assert_eq!((e.q, e.qd, e.qdd), (q, 0.0, 0.0));
    }
}

#[test]
fn segments_without_representable_motion_are_rejected() {
    let path = [JointPos::ZERO, JointPos::new(1.0, 0.0)];
    // 5e-324 s / 2 rounds to 0 s for a segment that moves 1 rad
    let s = TrajectorySpec { duration_s: 5e-324, ..TrajectorySpec::default() };
    let e = Trajectory::new(&path, &s).unwrap_err();
    assert!(matches!(&e, Error::Invalid { field, .. } if field == "trajectory.duration_s"), "{e}");
    assert!(
        e.to_string().contains("segment 0 from (0.000000, 0.000000) rad to (1.000000, 0.000000) rad"),
        "{e}"
    );
    // waypoints 1e308 rad apart: Δq overflows
    let far = [JointPos::new(-1e308, 0.0), JointPos::new(1e308, 0.0)];
    assert!(Trajectory::new(&far, &spec(Profile::Linear, Timing::Equal)).is_err());
    // short but representable is fine
    let s = TrajectorySpec { duration_s: 1e-9, ..TrajectorySpec::default() };
    assert!(Trajectory::new(&path, &s).is_ok());
}

#[test]
fn the_table_ends_on_the_goal_even_when_its_row_count_rounds_down() {
    let path = [JointPos::ZERO, JointPos::new(1.0, -0.5)];
    // duration · rate = 1e-10 counted as 0: a single row, the start
    let s = TrajectorySpec { duration_s: 1e-13, ..TrajectorySpec::default() };
    let table = Trajectory::new(&path, &s).unwrap().table();
    assert_eq!(table.len(), 2);
    assert_eq!((table.rows()[0].q, table.rows()[1].q), (path[0], path[1]));
    // 1000.0000001 rows counted as 1000: the last row at 1 s was still moving under equal timing
    let s = TrajectorySpec { duration_s: 1.0000000001, ..spec(Profile::Quintic, Timing::Equal) };
    let table = Trajectory::new(&path, &s).unwrap().table();
    assert_eq!(table.len(), 1001);
    let last = table.rows()[1000];
    assert_eq!((last.t_s, last.q, last.qd), (1.0000000001, path[1], Vector2::zeros()));
}

#[test]
fn pid_output_is_the_saturated_sum_of_the_terms_it_reports() {
    // integrator 1 + (−1) = 0 and a derivative of −1e-20: the sum used to be taken as
    // (−1e-20 + 1) − 1 = 0, "unsaturated", although p + i + d = −1e-20 is below the limit 0
    let k = PidParams {
        p: 0.0,
        i: 1.0,
        d: 0.0,
        n: 1.0,
        integrator_method: Discretization::BackwardEuler,
        integrator_ic: 1.0,
        filter_ic: 1e-20,
        output_min: 0.0,
        output_max: 10.0,
        ..PidParams::default()
    };
    let o = Pid::new(k, 1.0).unwrap().step(0.0, 1.0);
    assert_eq!((o.i, o.d), (0.0, -1e-20));
    assert_eq!((o.u, o.saturated), (0.0, true));
}

// ---------------------------------------------------------------------------------------------
// Torque profiles and feed-forward

#[test]
fn linear_spikes_quintic_is_smooth() {
    let arm = Arm::sim();
    let path = thesis_path();
    let lin = Trajectory::new(&path, &spec(Profile::Linear, Timing::Thesis)).unwrap();
    let quin = Trajectory::new(&path, &spec(Profile::Quintic, Timing::Thesis)).unwrap();
    let (tl, tq) =
        (TorqueProfile::from_table(&arm, &lin.table()), TorqueProfile::from_table(&arm, &quin.table()));
    // the linear start: τ = M(q0)·(Δq/T)·rate + C(q0, Δq/T)·Δq/T
    let v0 = (path[1] - path[0]).to_vector() / 2.5;
    let tau0 = arm.mass_matrix(path[0]) * v0 * 1000.0 + arm.coriolis(path[0], v0);
    assert!((tl.torque_nm[0] - tau0).norm() < 1e-9 * tau0.norm());
    eprintln!(
        "peak torque on the thesis path (sim arm), N·m: linear {:?} at t = {:?} s, quintic {:?} at t = {:?} s",
        tl.peak_nm, tl.peak_t_s, tq.peak_nm, tq.peak_t_s
    );
    for j in 0..2 {
        assert!(tl.peak_nm[j] > 50.0 * tq.peak_nm[j], "joint {j}: {} vs {}", tl.peak_nm[j], tq.peak_nm[j]);
    }
    // the quintic's torque starts at 0 and changes by < 1 % of its peak per sample
    assert_eq!(tq.torque_nm[0], Vector2::zeros());
    for j in 0..2 {
        let jump = tq.torque_nm.windows(2).map(|w| (w[1][j] - w[0][j]).abs()).fold(0.0, f64::max);
        assert!(jump < 0.01 * tq.peak_nm[j], "joint {j}: jump {jump} vs peak {}", tq.peak_nm[j]);
    }
}

#[test]
fn torque_profile_balances_kinetic_energy() {
    // With no gravity in the plane, d/dt ½q̇ᵀMq̇ = τ·q̇: an independent check of the inverse
    // dynamics along the reference.
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap();
    let table = traj.table();
    let tp = TorqueProfile::from_table(&arm, &table);
    let rows = table.rows();
    let dt = 1.0 / table.rate_hz();
    let ke = |s: &Sample| arm.kinetic_energy(s.q, s.qd);
    let mut worst = 0.0f64;
    let peak_power = (1..rows.len()).map(|k| tp.torque_nm[k].dot(&rows[k].qd).abs()).fold(0.0, f64::max);
    for k in 1..rows.len() - 1 {
        let dke = (ke(&rows[k + 1]) - ke(&rows[k - 1])) / (2.0 * dt);
        worst = worst.max((dke - tp.torque_nm[k].dot(&rows[k].qd)).abs());
    }
    // away from the (rest) waypoints the difference is the O(dt²) error of the central difference
    assert!(worst < 1e-3 * peak_power, "worst {worst} vs peak power {peak_power}");
}

// ---------------------------------------------------------------------------------------------
// PID

fn params(p: f64, i: f64, d: f64, n: f64, b: f64, c: f64) -> PidParams {
    PidParams { p, i, d, n, b, c, ..PidParams::default() }
}

#[test]
fn pid_forward_euler_hand_computed() {
    // P 2, I 10, D 0.5, N 100, b 0.5, c 0.2, Ts 0.01 (N·Ts = 1), saturation ±20
    let k = PidParams { output_min: -20.0, output_max: 20.0, ..params(2.0, 10.0, 0.5, 100.0, 0.5, 0.2) };
    let mut pid = Pid::new(k, 0.01).unwrap();
    // k = 0: r 1, y 0. p = 2(0.5 − 0) = 1; d = 100(0.5·0.2 − 0) = 10; i = 0 → u = 11
    //        integrator ← 0 + 0.01·10·1 = 0.1; filter ← 0 + 0.01·10 = 0.1
    let o = pid.step(1.0, 0.0);
    assert_close(&[o.p, o.i, o.d, o.u], &[1.0, 0.0, 10.0, 11.0]);
    // k = 1: r 1, y 0.3. p = 2(0.5 − 0.3) = 0.4; d = 100(0.5(0.2 − 0.3) − 0.1) = −15; i = 0.1
    //        u = −14.5; integrator ← 0.1 + 0.1·0.7 = 0.17; filter ← 0.1 − 0.15 = −0.05
    let o = pid.step(1.0, 0.3);
    assert_close(&[o.p, o.i, o.d, o.u], &[0.4, 0.1, -15.0, -14.5]);
    // k = 2: r 2, y 0.5. p = 2(1 − 0.5) = 1; d = 100(0.5(0.4 − 0.5) + 0.05) = 0; i = 0.17 → 1.17
    //        integrator ← 0.17 + 0.1·1.5 = 0.32
    let o = pid.step(2.0, 0.5);
    assert_close(&[o.p, o.i, o.d, o.u], &[1.0, 0.17, 0.0, 1.17]);
    assert!(!o.saturated);
    // k = 3: r 2, y 1.5. p = −1; d = 100(0.5(0.4 − 1.5) + 0.05) = −50; i = 0.32 → −50.68 → −20
    let o = pid.step(2.0, 1.5);
    assert_close(&[o.p, o.i, o.d], &[-1.0, 0.32, -50.0]);
    assert_eq!(o.u, -20.0);
    assert!(o.saturated);
}

#[track_caller]
fn assert_close(got: &[f64], want: &[f64]) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "got {got:?}, want {want:?}");
    }
}

/// The three discretisations against their transfer functions written as difference equations
/// (an independent form of the same controller): for `α(z)`,
/// FE `i[k] = i[k−1] + I·Ts·e[k−1]`, BE `i[k] = i[k−1] + I·Ts·e[k]`,
/// TR `i[k] = i[k−1] + I·Ts/2·(e[k] + e[k−1])`;
/// filter `DN/(1 + N·α(z))`: FE `d[k] = (1 − NTs)d[k−1] + DN(e[k] − e[k−1])`,
/// BE `(1 + NTs)d[k] = d[k−1] + DN(Δe)`, TR `(1 + NTs/2)d[k] = (1 − NTs/2)d[k−1] + DN(Δe)`.
#[test]
fn pid_discretisations_match_their_difference_equations() {
    let (p, i, d, n, b, c, ts) = (3.0, 4.0, 0.7, 50.0, 0.8, 0.6, 0.004);
    let input: Vec<(f64, f64)> = (0..200)
        .map(|k| {
            let t = k as f64 * ts;
            (if t < 0.3 { 1.0 } else { -0.5 }, (7.0 * t).sin() * 0.8)
        })
        .collect();
    for method in [Discretization::ForwardEuler, Discretization::BackwardEuler, Discretization::Trapezoidal] {
        let k = PidParams {
            integrator_method: method,
            filter_method: method,
            integrator_ic: 0.25,
            ..params(p, i, d, n, b, c)
        };
        let mut pid = Pid::new(k, ts).unwrap();
        let (mut i_prev, mut e_prev, mut d_prev, mut ed_prev) = (0.25, 0.0, 0.0, 0.0);
        for (step, &(r, y)) in input.iter().enumerate() {
            let (e, ed) = (r - y, c * r - y);
            let i_ref = match (method, step) {
                (Discretization::ForwardEuler, 0) => 0.25,
                (Discretization::ForwardEuler, _) => i_prev + i * ts * e_prev,
                (Discretization::BackwardEuler, _) => i_prev + i * ts * e,
                (Discretization::Trapezoidal, _) => i_prev + i * ts / 2.0 * (e + e_prev),
            };
            let de = d * n * (ed - ed_prev);
            let d_ref = match method {
                Discretization::ForwardEuler => (1.0 - n * ts) * d_prev + de,
                Discretization::BackwardEuler => (d_prev + de) / (1.0 + n * ts),
                Discretization::Trapezoidal => ((1.0 - n * ts / 2.0) * d_prev + de) / (1.0 + n * ts / 2.0),
            };
            let o = pid.step(r, y);
            let u_ref = p * (b * r - y) + i_ref + d_ref;
            assert!((o.i - i_ref).abs() < 1e-12, "{method:?} step {step}: i {} vs {i_ref}", o.i);
            assert!((o.d - d_ref).abs() < 1e-10, "{method:?} step {step}: d {} vs {d_ref}", o.d);
            assert!((o.u - u_ref).abs() < 1e-10);
            (i_prev, e_prev, d_prev, ed_prev) = (i_ref, e, d_ref, ed);
        }
    }
}

#[test]
fn pid_converges_to_the_continuous_block() {
    // A smooth error from rest: r = 0, y = −t² (b = c = 1, zero initial conditions). The
    // continuous block gives p = P·t², i = I·t³/3 and, for the filtered derivative of D·t²,
    // d = 2D·(t − (1 − e^{−N t})/N). At t = 0.1 s the discretisation error halves with Ts for the
    // Euler methods and quarters for trapezoidal.
    let (p, i, d, n) = (20.0, 3.0, 2.0, 100.0f64);
    let t_end = 0.1f64;
    let exact =
        p * t_end * t_end + i * t_end.powi(3) / 3.0 + 2.0 * d * (t_end - (1.0 - (-n * t_end).exp()) / n);
    let error = |method, ts: f64| {
        let k =
            PidParams { integrator_method: method, filter_method: method, ..params(p, i, d, n, 1.0, 1.0) };
        let mut pid = Pid::new(k, ts).unwrap();
        let steps = (t_end / ts).round() as usize;
        let mut u = 0.0;
        for step in 0..=steps {
            let t = step as f64 * ts;
            u = pid.step(0.0, -t * t).u;
        }
        (u - exact).abs()
    };
    for (method, order) in [
        (Discretization::ForwardEuler, 1.0),
        (Discretization::BackwardEuler, 1.0),
        (Discretization::Trapezoidal, 2.0),
    ] {
        let (e1, e2) = (error(method, 1e-3), error(method, 5e-4));
        let ratio = e1 / e2;
        assert!(
            (ratio - 2f64.powf(order)).abs() < 0.25 * 2f64.powf(order),
            "{method:?}: {e1} / {e2} = {ratio}"
        );
        assert!(e1 < 0.02 * exact, "{method:?} error {e1} of {exact}");
    }
}

/// A joint that cannot move for `stuck_s` (stiction, a blocked link) and is then free:
/// `J·q̈ = τ − c·q̇` with J = 0.02 kg·m², c = 0.3 N·m·s (unsaturated, the loop's step response
/// overshoots ≈ 5 %), 1 ms semi-implicit Euler; torque = the PID output with the lab joint 2
/// gains (P 9.5, I 1.8, D 0.2, N 100, ±3.14); the reference steps 0 → `target` at t = 0.
struct WindupRun {
    /// Integrator output at the release.
    integrator_at_release: f64,
    /// Largest |integrator output| over the run.
    integrator_peak: f64,
    /// Metrics of the response from the release on (times from the release), 30 s recorded.
    after: StepMetrics,
}

fn windup_run(anti_windup: AntiWindup, kb: f64, target: f64, stuck_s: f64) -> WindupRun {
    let ts = 0.001;
    let k = PidParams { anti_windup, kb, ..PidParams::lab(1) };
    let mut pid = Pid::new(k, ts).expect("valid lab gains");
    let (j, c) = (0.02, 0.3);
    let (mut q, mut qd) = (0.0f64, 0.0f64);
    let mut integrator_at_release = 0.0;
    let mut peak = 0.0f64;
    let (mut times, mut values) = (Vec::new(), Vec::new());
    let steps = ((stuck_s + 30.0) / ts).round() as usize;
    let release = (stuck_s / ts).round() as usize;
    for step in 0..steps {
        let out = pid.step(target, q);
        peak = peak.max(out.i.abs());
        if step < release {
            continue;
        }
        if step == release {
            integrator_at_release = out.i;
        }
        times.push(step as f64 * ts);
        values.push(q);
        qd += ts * (out.u - c * qd) / j;
        q += ts * qd;
    }
    let after = StepMetrics::from_response(&times, &values, 0.0, target).expect("a measurable response");
    WindupRun { integrator_at_release, integrator_peak: peak, after }
}

/// Two wind-up scenarios, each stuck for 2 s and for 10 s:
/// A, the thesis' lab step of joint 2 (0 → π/2): the P term alone saturates the output;
/// B, a 0.2 rad step: P alone does not saturate, the growing integrator does (classic wind-up).
/// Run with `--nocapture` for the table in the closing note.
#[test]
fn anti_windup_bounds_the_integrator_and_recovers_faster() {
    let (i_gain, p_gain, limit) = (1.8, 9.5, twolink_ctrl::LAB_OUTPUT_LIMIT);
    let kb_ti = i_gain / p_gain; // Kb = 1/Ti
    let variants = [
        ("none", AntiWindup::None, 1.0),
        ("clamping", AntiWindup::Clamping, 1.0),
        ("back-calc Kb=1", AntiWindup::BackCalculation, 1.0),
        ("back-calc Kb=1/Ti", AntiWindup::BackCalculation, kb_ti),
    ];
    let scenarios = [("A", FRAC_PI_2), ("B", 0.2)];
    let stuck = [2.0, 10.0];
    eprintln!(
        "scenario  anti-windup         stuck_s  i@release  |i|max  overshoot%  settle2%_s  settle1%_s    IAE"
    );
    let mut runs = Vec::new();
    for (name, target) in scenarios {
        for (label, aw, kb) in variants {
            for s in stuck {
                let r = windup_run(aw, kb, target, s);
                let show = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.3}"));
                eprintln!(
                    "{name:<9} {label:<19} {s:>6} {:>10.3} {:>7.3} {:>11.2} {:>11} {:>11} {:>7.3}",
                    r.integrator_at_release,
                    r.integrator_peak,
                    r.after.overshoot_pct,
                    show(r.after.settling_time_2pct_s),
                    show(r.after.settling_time_1pct_s),
                    r.after.iae
                );
                runs.push(((name, label, s), r));
            }
        }
    }
    let get = |name: &str, label: &str, s: f64| {
        &runs.iter().find(|((n, l, st), _)| *n == name && *l == label && *st == s).expect("a run").1
    };
    let settle = |r: &WindupRun| r.after.settling_time_2pct_s.unwrap_or(f64::INFINITY);
    for (name, target) in scenarios {
        // without anti-windup the integrator grows with the time stuck, I·e·t
        for s in stuck {
            let r = get(name, "none", s);
            let grown = i_gain * target * s;
            assert!(
                (r.integrator_at_release - grown).abs() < 0.01 * grown,
                "{name} {s}: {}",
                r.integrator_at_release
            );
        }
        // with it, the integrator is bounded whatever the time stuck: clamping holds it where
        // the output saturated (at most max(0, limit − P·e), plus the filter's transient), back-calculation drives it to its
        // fixed point i* = limit − P·e + I·e/Kb
        let clamp_bound = (limit - p_gain * target).max(0.0) + 0.05;
        for s in stuck {
            assert!(get(name, "clamping", s).integrator_peak <= clamp_bound, "{name} {s}");
            for (label, kb) in [("back-calc Kb=1", 1.0), ("back-calc Kb=1/Ti", kb_ti)] {
                let fixed = limit - p_gain * target + i_gain * target / kb;
                assert!(get(name, label, s).integrator_peak <= fixed.abs() + 0.05, "{name} {label} {s}");
            }
        }
        // after 10 s stuck every anti-windup variant settles sooner than none
        for (label, _, _) in &variants[1..] {
            assert!(settle(get(name, label, 10.0)) < settle(get(name, "none", 10.0)), "{name} {label}");
        }
    }
    // A: clamping holds the integrator at 0 (saturated from the first sample) and settles within
    // half a second, whatever the time stuck
    for s in stuck {
        assert_eq!(get("A", "clamping", s).integrator_at_release, 0.0);
        assert!(settle(get("A", "clamping", s)) < 0.5);
        assert!(settle(get("A", "back-calc Kb=1/Ti", s)) < settle(get("A", "none", s)));
    }
    // A with Kb = 1: the saturated P term drives the integrator negative (i* = 3.14 − 9.5·π/2 +
    // 1.8·π/2 < 0), so the joint stops short and creeps in: no overshoot, slow settling
    assert!(get("A", "back-calc Kb=1", 10.0).integrator_at_release < -8.0);
    assert_eq!(get("A", "back-calc Kb=1", 10.0).after.overshoot_pct, 0.0);
}

#[test]
fn clamping_resumes_when_the_error_reverses() {
    // saturated high with a positive error: the integrator holds; then the error turns negative
    // while still saturated (P large): integrating down is allowed.
    let k = PidParams {
        p: 100.0,
        i: 5.0,
        d: 0.0,
        output_min: -1.0,
        output_max: 1.0,
        anti_windup: AntiWindup::Clamping,
        integrator_ic: 2.0,
        ..PidParams::default()
    };
    let mut pid = Pid::new(k, 0.01).unwrap();
    pid.step(1.0, 0.0);
    assert_eq!(pid.state().integrator, 2.0);
    let o = pid.step(0.0, 0.0 + 0.005); // p = −0.5, i = 2 → v = 1.5 > 1, error < 0
    assert!(o.saturated);
    assert!((pid.state().integrator - (2.0 - 0.01 * 5.0 * 0.005)).abs() < 1e-15);
}

#[test]
fn back_calculation_settles_at_its_fixed_point() {
    // held saturated with constant error e, back-calculation drives the integrator to the value
    // where I·e + Kb·(u − v) = 0, i.e. i* = limit − p + I·e/Kb, for every discretisation
    for method in [Discretization::ForwardEuler, Discretization::BackwardEuler, Discretization::Trapezoidal] {
        let k = PidParams {
            p: 3.0,
            i: 2.0,
            d: 0.0,
            kb: 4.0,
            output_min: -1.0,
            output_max: 1.0,
            anti_windup: AntiWindup::BackCalculation,
            integrator_method: method,
            ..PidParams::default()
        };
        let mut pid = Pid::new(k, 0.001).unwrap();
        let mut o = pid.step(1.0, 0.0);
        for _ in 0..20_000 {
            o = pid.step(1.0, 0.0);
        }
        let fixed = 1.0 - 3.0 + 2.0 * 1.0 / 4.0;
        assert!((o.i - fixed).abs() < 1e-9, "{method:?}: {} vs {fixed}", o.i);
        assert_eq!(o.u, 1.0);
    }
}

// ---------------------------------------------------------------------------------------------
// Step metrics vs the analytic second-order system

/// Unit step response of `ωn²/(s² + 2ζωn·s + ωn²)`, 0 < ζ < 1.
fn second_order(zeta: f64, wn: f64, t: f64) -> f64 {
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let phi = zeta.acos();
    1.0 - (-zeta * wn * t).exp() / (1.0 - zeta * zeta).sqrt() * (wd * t + phi).sin()
}

/// The exact settling time into ±band by bisection on the analytic response: the last time
/// `|y − 1| = band`, found by scanning back from the envelope bound.
fn exact_settling(zeta: f64, wn: f64, band: f64) -> f64 {
    let f = |t: f64| (second_order(zeta, wn, t) - 1.0).abs() - band;
    // beyond this the envelope e^{−ζωn t}/√(1−ζ²) is inside the band
    let t_env = -(band * (1.0 - zeta * zeta).sqrt()).ln() / (zeta * wn);
    let h = 1e-3 / wn;
    let mut t = t_env;
    while f(t) <= 0.0 {
        t -= h;
    }
    let (mut lo, mut hi) = (t, t + h);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// The first time the analytic response reaches `level`, by bisection.
fn exact_crossing(zeta: f64, wn: f64, level: f64) -> f64 {
    let h = 1e-3 / wn;
    let mut t = 0.0;
    while second_order(zeta, wn, t + h) < level {
        t += h;
    }
    let (mut lo, mut hi) = (t, t + h);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if second_order(zeta, wn, mid) < level { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn step_metrics_match_the_analytic_second_order_system() {
    for zeta in [0.1, 0.3, 0.5, 0.7, 0.9] {
        for wn in [1.0, 5.0, 20.0] {
            let wd = wn * (1.0f64 - zeta * zeta).sqrt();
            let dt = 2e-4 / wn;
            let t_end = 2.0 * exact_settling(zeta, wn, 0.01) + 2.0 / wn;
            let n = (t_end / dt) as usize;
            let times: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
            for (initial, target) in [(0.0, 1.0), (0.3, -1.7)] {
                let values: Vec<f64> =
                    times.iter().map(|&t| initial + (target - initial) * second_order(zeta, wn, t)).collect();
                let m = StepMetrics::from_response(&times, &values, initial, target).unwrap();
                let os = 100.0 * (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
                let what = format!("ζ {zeta} ωn {wn} step {initial} → {target}");
                assert!(
                    (m.overshoot_pct - os).abs() < 1e-5 * os.max(1.0),
                    "{what}: overshoot {} vs {os}",
                    m.overshoot_pct
                );
                assert!((m.peak_time_s.unwrap() - PI / wd).abs() <= dt, "{what}: peak time");
                let rise = exact_crossing(zeta, wn, 0.9) - exact_crossing(zeta, wn, 0.1);
                assert!(
                    (m.rise_time_s.unwrap() - rise).abs() < 1e-6 / wn,
                    "{what}: rise {} vs {rise}",
                    m.rise_time_s.unwrap()
                );
                for (got, band) in [(m.settling_time_2pct_s, 0.02), (m.settling_time_1pct_s, 0.01)] {
                    let want = exact_settling(zeta, wn, band);
                    assert!(
                        (got.unwrap() - want).abs() < 1e-6 / wn,
                        "{what}: settling {band}: {got:?} vs {want}"
                    );
                }
                assert!(m.steady_state_error.abs() < 1e-3 * (target - initial).abs());
            }
        }
    }
}

#[test]
fn step_metrics_iae_and_never_settling_responses() {
    let times: Vec<f64> = (0..=100_000).map(|k| k as f64 * 1e-4).collect(); // 10 s
    // first order: IAE = τ(1 − e^{−T/τ})
    let first: Vec<f64> = times.iter().map(|t| 1.0 - (-t / 0.5).exp()).collect();
    let m = StepMetrics::from_response(&times, &first, 0.0, 1.0).unwrap();
    assert!((m.iae - 0.5 * (1.0 - (-20f64).exp())).abs() < 1e-8);
    assert_eq!((m.overshoot_pct, m.peak_time_s), (0.0, None));
    // undamped: y = 1 − cos t never settles, overshoots 100 %, ∫|cos| over 10 s = 6 + sin(10 − 3π)
    let undamped: Vec<f64> = times.iter().map(|t| 1.0 - t.cos()).collect();
    let m = StepMetrics::from_response(&times, &undamped, 0.0, 1.0).unwrap();
    assert_eq!((m.settling_time_2pct_s, m.settling_time_1pct_s), (None, None));
    assert!((m.overshoot_pct - 100.0).abs() < 1e-6);
    assert!((m.peak_time_s.unwrap() - PI).abs() < 1e-4);
    assert!((m.iae - (6.0 + (10.0 - 3.0 * PI).sin())).abs() < 1e-6);
    // a slow ramp that never reaches 90 %: no rise time, no settling, the error is what is left
    let ramp: Vec<f64> = times.iter().map(|t| -0.05 * t).collect(); // a negative step to −1
    let m = StepMetrics::from_response(&times, &ramp, 0.0, -1.0).unwrap();
    assert_eq!((m.rise_time_s, m.settling_time_2pct_s), (None, None));
    assert!((m.steady_state_error - (-0.5)).abs() < 1e-12);
    // settling to a wrong value: within 2 % but not 1 %
    let off: Vec<f64> = times.iter().map(|t| 0.985 * (1.0 - (-t * 3.0).exp())).collect();
    let m = StepMetrics::from_response(&times, &off, 0.0, 1.0).unwrap();
    assert!(m.settling_time_2pct_s.is_some() && m.settling_time_1pct_s.is_none());
    assert!((m.steady_state_error - 0.015).abs() < 1e-6);
    // already inside the band
    let m = StepMetrics::settling_time_s(&[0.0, 1.0], &[0.995, 1.0], 0.0, 1.0, 0.01).unwrap();
    assert_eq!(m, Some(0.0));
}

#[test]
fn step_metrics_reject_unusable_responses() {
    let bad = |t: &[f64], y: &[f64], a: f64, b: f64| {
        matches!(StepMetrics::from_response(t, y, a, b), Err(Error::BadResponse { .. }))
    };
    assert!(bad(&[0.0, 1.0], &[0.0], 0.0, 1.0));
    assert!(bad(&[0.0], &[0.0], 0.0, 1.0));
    assert!(bad(&[0.0, 1.0], &[0.0, 1.0], 1.0, 1.0));
    assert!(bad(&[0.0, 0.0], &[0.0, 1.0], 0.0, 1.0));
    assert!(bad(&[0.0, 1.0], &[0.0, f64::NAN], 0.0, 1.0));
    assert!(bad(&[0.0, 1.0], &[0.0, 1.0], 0.0, f64::INFINITY));
}

// ---------------------------------------------------------------------------------------------
// Scene tables and the two-joint controller

#[test]
fn trajectory_spec_parses_and_rejects_unknown_fields() {
    let s: TrajectorySpec = toml::from_str(
        r#"
        profile = "linear"
        timing = "distance"
        duration_s = 4.5
        rate_hz = 500
        "#,
    )
    .unwrap();
    assert_eq!(
        (s.profile, s.timing, s.duration_s, s.rate_hz),
        (Profile::Linear, Timing::Distance, 4.5, 500.0)
    );
    assert_eq!(toml::from_str::<TrajectorySpec>("").unwrap(), TrajectorySpec::default());
    assert!(toml::from_str::<TrajectorySpec>("profile = \"cubic\"").is_err());
    assert!(toml::from_str::<TrajectorySpec>("max_speed = [1.0, 1.0]").is_err());
    let lim: TrajectorySpec = toml::from_str(
        "timing = \"limits\"\nmax_velocity_rad_s = [1.0, 2.0]\nmax_acceleration_rad_s2 = [3.0, 4.0]",
    )
    .unwrap();
    lim.validate().unwrap();
    assert_eq!(lim.motion_limits().max_acceleration_rad_s2, [3.0, 4.0]);
    // round trip
    let back: TrajectorySpec = toml::from_str(&toml::to_string(&lim).unwrap()).unwrap();
    assert_eq!(back, lim);
}

#[test]
fn control_spec_overrides_and_errors() {
    let s: ControlSpec = toml::from_str(
        r#"
        preset = "sim"
        sample_time_s = 0.002
        integrator_method = "trapezoidal"
        filter_method = "backward-euler"
        anti_windup = "clamping"
        feedforward = true
        d = [20.0, 1.5]
        output_limits = [[-inf, inf], [-5.0, 5.0]]
        initial_integrator = [0.1, -0.1]
        "#,
    )
    .unwrap();
    let [j1, j2] = s.params().unwrap();
    assert_eq!((j1.p, j1.i, j1.d, j1.output_max), (20.0, 0.7, 20.0, f64::INFINITY));
    assert_eq!((j2.d, j2.output_min, j2.integrator_ic), (1.5, -5.0, -0.1));
    assert_eq!(
        (j1.integrator_method, j1.filter_method),
        (Discretization::Trapezoidal, Discretization::BackwardEuler)
    );
    assert_eq!(j2.anti_windup, AntiWindup::Clamping);
    let c = s.build(&Arm::sim()).unwrap();
    assert!(c.has_feedforward());
    assert_eq!(c.pid(0).map(Pid::sample_time_s), Some(0.002));

    let lab: ControlSpec = toml::from_str("preset = \"lab\"").unwrap();
    assert_eq!(lab.params().unwrap(), GainPreset::Lab.params());
    assert!(toml::from_str::<ControlSpec>("gain = 1.0").is_err());
    assert!(toml::from_str::<ControlSpec>("anti_windup = \"clamp\"").is_err());

    let err = |text: &str| toml::from_str::<ControlSpec>(text).unwrap().params().unwrap_err().to_string();
    assert_eq!(err("p = [-1.0, 2.0]"), "control.p[0] = -1 is out of range: must be zero or positive");
    assert_eq!(err("sample_time_s = 0.0"), "control.sample_time_s = 0 is out of range: must be positive");
    assert_eq!(
        err("back_calculation_gain = [1.0, -2.0]"),
        "control.back_calculation_gain[1] = -2 is out of range: must be zero or positive"
    );
    assert!(err("output_limits = [[1.0, -1.0], [-1.0, 1.0]]").starts_with("control.output_limits[0]: "));
    assert!(err("sample_time_s = 0.05").starts_with("control.n[0]: n = 100 with sample_time_s = 0.05"));
    let scale: ControlSpec = toml::from_str("output_to_torque_nm = [1.0, nan]").unwrap();
    assert_eq!(
        scale.build(&Arm::sim()).unwrap_err().to_string(),
        "control.output_to_torque_nm[1] must be a finite number, got NaN"
    );
}

#[test]
fn controller_adds_feedforward_to_the_two_pids() {
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap();
    let params = [PidParams::sim(0), PidParams::sim(1)];
    let joints = params.map(JointControl::Pid);
    let mut ctrl = Controller::new(joints, 0.001, [2.0, 0.5], [1.0, 1.0], true, arm).unwrap();
    let mut pids = [Pid::new(params[0], 0.001).unwrap(), Pid::new(params[1], 0.001).unwrap()];
    for k in 0..100 {
        let r = traj.sample(1.0 + k as f64 * 1e-3);
        let y = JointPos::new(r.q.q1 + 0.01, r.q.q2 - 0.02);
        let out = ctrl.step(&r, y);
        let u = [pids[0].step(r.q.q1, y.q1).u, pids[1].step(r.q.q2, y.q2).u];
        let ff = arm.inverse_dynamics(r.q, r.qd, r.qdd);
        assert_eq!(out.feedforward_nm, ff);
        assert_eq!(out.torque_nm, Vector2::new(2.0 * u[0], 0.5 * u[1]) + ff);
        assert_eq!(out.command, [out.torque_nm.x, out.torque_nm.y]);
    }
    ctrl.reset();
    assert_eq!(ctrl.pid(0).map(|p| p.state().integrator), Some(0.0));
    assert!(
        Controller::new(joints, 0.0, [1.0, 1.0], [1.0, 1.0], false, arm)
            .unwrap_err()
            .to_string()
            .starts_with("joint1.sample_time_s")
    );
}

#[test]
fn a_drive_plant_gets_commands_and_a_free_joint_none() {
    // a plant whose command is a drive unit worth 0.25 N·m on joint 1: the feed-forward torque is
    // converted into commands, the PID output is the command itself; joint 2 is free
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).unwrap();
    let joints = [JointControl::Pid(PidParams::lab(0)), JointControl::Free];
    let mut ctrl = Controller::new(joints, 0.001, [1.0, 1.0], [0.25, 4.0], true, arm).unwrap();
    let mut pid = Pid::new(PidParams::lab(0), 0.001).unwrap();
    assert_eq!(ctrl.controlled(), [true, false]);
    assert!(ctrl.pid(1).is_none());
    for k in 0..50 {
        let r = traj.sample(1.0 + k as f64 * 1e-3);
        let y = JointPos::new(r.q.q1 - 0.003, r.q.q2 + 0.5);
        let out = ctrl.step(&r, y);
        let ff = arm.inverse_dynamics(r.q, r.qd, r.qdd);
        assert_eq!(out.command[0], pid.step(r.q.q1, y.q1).u + ff.x / 0.25);
        assert_eq!(out.command[1], 0.0, "a free joint is not commanded");
        assert_eq!(out.feedback[1], twolink_ctrl::PidOutput::default());
        assert_eq!(out.torque_nm, Vector2::new(0.25 * out.command[0], 0.0));
    }
    let e = Controller::new(joints, 0.001, [1.0, 1.0], [0.0, 1.0], false, arm).unwrap_err();
    assert_eq!(e.to_string(), "torque_per_command_nm[0] = 0 is out of range: must be positive");
}

/// Closed loop on `twolink-kin`'s forward dynamics (the sim arm, 1 ms semi-implicit Euler) along
/// the thesis path with the thesis' simulation gains: SPEC §6 says joint 1 lagged less than
/// 0.1 rad; with the computed-torque feed-forward the lag should shrink.
fn tracking_error(feedforward: bool) -> [f64; 2] {
    let arm = Arm::sim();
    let traj = Trajectory::new(&thesis_path(), &TrajectorySpec::default()).expect("the thesis path");
    let spec = ControlSpec { feedforward, ..ControlSpec::default() };
    let mut ctrl = spec.build(&arm).expect("the default controller");
    let ts = 0.001;
    let mut q = traj.start();
    let mut qd = Vector2::zeros();
    let mut worst = [0.0f64; 2];
    for k in 0..10_000 {
        let r = traj.sample(k as f64 * ts);
        for j in 0..2 {
            worst[j] = worst[j].max((r.q[j] - q[j]).abs());
        }
        let tau = ctrl.step(&r, q).torque_nm;
        qd += ts * arm.forward_dynamics(q, qd, tau);
        q = q + JointPos::from_vector(ts * qd);
    }
    worst
}

#[test]
fn thesis_gains_track_the_thesis_path() {
    // On this rigid model the feedback alone lags ≈ 0.12 rad (joint 1) and ≈ 0.16 rad (joint 2,
    // pushed by joint 1's centrifugal torque) during the 3.9 rad second segment; the thesis
    // reports < 0.1 rad for joint 1 on its Simscape model. The feed-forward removes nearly all of it.
    let fb = tracking_error(false);
    let ff = tracking_error(true);
    eprintln!("max tracking error, rad: feedback only {fb:?}, with feed-forward {ff:?}");
    for j in 0..2 {
        assert!(fb[j] < 0.2, "joint {} lags {} rad", j + 1, fb[j]);
        assert!(ff[j] < 0.01 * fb[j], "joint {}: {} vs {}", j + 1, ff[j], fb[j]);
    }
}
