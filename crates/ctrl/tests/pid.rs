//! PID.

use std::f64::consts::FRAC_PI_2;
use twolink_ctrl::{AntiWindup, Discretization, Pid, PidParams, StepMetrics};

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
