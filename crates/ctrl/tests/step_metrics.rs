//! Step metrics vs the analytic second-order system.

use std::f64::consts::PI;
use twolink_ctrl::{Error, StepMetrics};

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
