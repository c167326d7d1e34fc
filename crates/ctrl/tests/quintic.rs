//! Quintic: the thesis' appendix 8.5, boundary conditions, the 6×6 solve.

use crate::common::*;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use twolink_ctrl::quintic::{self, Coefficients, JointState};
use twolink_ctrl::{Trajectory, TrajectorySpec};
use twolink_kin::JointPos;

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
