//! Trajectories, the PID, step metrics and very short closed-loop runs on arbitrary finite
//! inputs.
//!
//! Every number is finite, drawn in one of two regimes chosen per input: *plausible* (angles
//! within ±20 rad, durations 1 ms–1000 s, gains up to 10⁴, ...), where every output must also be
//! finite, or *hostile* (any finite `f64`, including 1e308 and subnormals, mixed with special
//! values), where only the structural invariants below must hold.
//!
//! Checks:
//! - `Trajectory::new` (both profiles, all four timing policies, repeated waypoints, tiny and
//!   huge durations, limits): if it builds, the segments tile `[0, motion_end_s]` with finite,
//!   non-negative durations; `sample` is the start at rest at 0 (exactly; quintic) and before,
//!   the goal at rest from the motion's end on, and each waypoint exactly at its segment's start;
//!   under `limits` timing the sampled table passes `Table::check` against the limits; plausible:
//!   every sample, peak and table row is finite and within the analytic peaks.
//! - `Pid` (all anti-windup modes and discretisations): the output stays within the output
//!   limits, `saturated` says whether it was clamped, `reset` replays the same outputs bit for
//!   bit; plausible: finite.
//! - `StepMetrics::from_response`: times and percentages in range (plausible).
//! - `sim::run` (ideal or lab plant, PID or free joints, trajectory or step reference, feed-
//!   forward) for at most 64 steps: no panic; a run that returns is finite and has the rows it
//!   promises. A run of more than 2·10⁷ steps must be refused (not attempted).
#![no_main]

use arbitrary::{Arbitrary, Unstructured};
use libfuzzer_sys::fuzz_target;
use twolink::ctrl::{
    AntiWindup, Discretization, Pid, PidParams, Profile, StepMetrics, Timing, Trajectory, TrajectorySpec,
};
use twolink::kin::{Arm, JointLimits, JointPos};
use twolink::sim::{JointControl, PlantParams, Reference, RunOptions, run};

/// Numbers drawn from the fuzzer's bytes in the input's regime.
struct Gen<'a, 'b> {
    u: &'b mut Unstructured<'a>,
    plausible: bool,
}

const SPECIAL: [f64; 14] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-300,
    -1e-300,
    5e-324,
    1e-12,
    std::f64::consts::PI,
    1e12,
    1e300,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
];

impl Gen<'_, '_> {
    fn bits(&mut self) -> u64 {
        u64::arbitrary(self.u).unwrap_or(0)
    }

    fn unit(&mut self) -> f64 {
        f64::from(u32::arbitrary(self.u).unwrap_or(0)) / f64::from(u32::MAX)
    }

    fn pick(&mut self, n: usize) -> usize {
        self.u.int_in_range(0..=n - 1).unwrap_or(0)
    }

    fn flag(&mut self) -> bool {
        bool::arbitrary(self.u).unwrap_or(false)
    }

    /// Any finite number (hostile), or one in `[lo, hi]` (plausible).
    fn num(&mut self, lo: f64, hi: f64) -> f64 {
        if self.plausible {
            return lo + (hi - lo) * self.unit();
        }
        match self.pick(4) {
            0 => SPECIAL[self.pick(SPECIAL.len())],
            1 => lo + (hi - lo) * self.unit(),
            _ => {
                let x = f64::from_bits(self.bits());
                if x.is_finite() { x } else { 0.0 }
            }
        }
    }

    /// A positive number spread over `[lo, hi]` logarithmically (plausible), or any finite one.
    fn scale(&mut self, lo: f64, hi: f64) -> f64 {
        if self.plausible {
            return lo * (hi / lo).powf(self.unit());
        }
        self.num(lo, hi)
    }
}

fn finite(q: JointPos) -> bool {
    q.q1.is_finite() && q.q2.is_finite()
}

fn trajectory(g: &mut Gen<'_, '_>) -> Option<Trajectory> {
    let n = g.pick(8);
    let mut waypoints: Vec<JointPos> = Vec::with_capacity(n);
    for _ in 0..n {
        let repeat = !waypoints.is_empty() && g.pick(3) == 0;
        let q = match waypoints.last() {
            Some(&last) if repeat => last,
            _ => JointPos::new(g.num(-20.0, 20.0), g.num(-20.0, 20.0)),
        };
        waypoints.push(q);
    }
    let limits = |g: &mut Gen<'_, '_>| g.flag().then(|| [g.scale(0.01, 100.0), g.scale(0.01, 100.0)]);
    let spec = TrajectorySpec {
        profile: if g.flag() { Profile::Quintic } else { Profile::Linear },
        timing: [Timing::Thesis, Timing::Equal, Timing::Distance, Timing::Limits][g.pick(4)],
        duration_s: g.scale(1e-3, 1e3),
        rate_hz: g.scale(1.0, 1e4),
        max_velocity_rad_s: limits(g),
        max_acceleration_rad_s2: limits(g),
    };
    if std::env::var_os("TWOLINK_FUZZ_DEBUG").is_some() {
        eprintln!("plausible: {}\nwaypoints: {waypoints:?}\nspec: {spec:?}", g.plausible);
    }
    let traj = Trajectory::new(&waypoints, &spec).ok()?;
    let segs = traj.segments();
    assert_eq!(segs.len(), waypoints.len() - 1);
    assert_eq!(segs[0].start_s, 0.0);
    for (k, s) in segs.iter().enumerate() {
        assert!(
            s.duration_s().is_finite() && s.duration_s() >= 0.0,
            "segment {k} lasts {} s",
            s.duration_s()
        );
        if let Some(next) = segs.get(k + 1) {
            assert_eq!(s.end_s, next.start_s, "segments {k} and {} do not meet", k + 1);
        }
        assert_eq!((s.from, s.to), (waypoints[k], waypoints[k + 1]));
    }
    let (end, total) = (traj.motion_end_s(), traj.duration_s());
    assert!(end.is_finite() && end <= total, "the motion ends at {end} s, after the trajectory's {total} s");
    let (start, goal) = (waypoints[0], waypoints[n - 1]);
    for t in [-1.0, f64::NEG_INFINITY, f64::NAN] {
        let s = traj.sample(t);
        assert_eq!((s.q, s.qd.norm(), s.qdd.norm()), (start, 0.0, 0.0), "before the start (t = {t})");
    }
    for t in [end, total, total + 1.0, f64::INFINITY] {
        let s = traj.sample(t);
        assert_eq!((s.q, s.qd.norm(), s.qdd.norm()), (goal, 0.0, 0.0), "after the end (t = {t})");
    }
    if spec.profile == Profile::Quintic && end > 0.0 {
        let s = traj.sample(0.0);
        assert_eq!((s.q, s.qd.norm(), s.qdd.norm()), (start, 0.0, 0.0), "at t = 0");
    }
    for s in segs.iter().filter(|s| s.start_s < end) {
        assert_eq!(traj.sample(s.start_s).q, s.from, "at the start of a segment ({} s)", s.start_s);
    }
    if g.plausible {
        let peaks_v = traj.peak_velocities_rad_s();
        let peaks_a = traj.peak_accelerations_rad_s2();
        for k in 0..=64 {
            let t = total * f64::from(k) / 64.0;
            let s = traj.sample(t);
            assert!(finite(s.q) && s.qd.iter().chain(&s.qdd).all(|v| v.is_finite()), "t = {t}: {s:?}");
            if let Some(i) = segs.iter().position(|seg| seg.start_s <= t && t < seg.end_s) {
                for j in 0..2 {
                    assert!(
                        s.qd[j].abs() <= peaks_v[i][j] * (1.0 + 1e-9) + 1e-12,
                        "t = {t}: q̇ above its peak"
                    );
                    if spec.profile == Profile::Quintic {
                        assert!(
                            s.qdd[j].abs() <= peaks_a[i][j] * (1.0 + 1e-9) + 1e-9,
                            "t = {t}: q̈ above its peak"
                        );
                    }
                }
            }
        }
    }
    if traj.sample_count() <= 20_000 {
        let table = traj.table();
        assert_eq!(table.len(), traj.sample_count());
        let last = table.rows()[table.len() - 1];
        assert_eq!(last.q, goal, "the table ends on the goal");
        if g.plausible {
            assert!(
                table.rows().iter().all(|r| finite(r.q) && r.qd.iter().chain(&r.qdd).all(|v| v.is_finite()))
            );
        }
        if spec.timing == Timing::Limits {
            let anywhere =
                JointLimits { lo: JointPos::new(f64::MIN, f64::MIN), hi: JointPos::new(f64::MAX, f64::MAX) };
            if let Err(e) = table.check(&anywhere, traj.motion_limits()) {
                panic!("a limits-timed trajectory breaks its limits: {e}");
            }
        }
        table.write_csv(std::io::sink()).expect("writing to a sink");
    }
    Some(traj)
}

fn pid_params(g: &mut Gen<'_, '_>) -> PidParams {
    let (lo, hi) = if g.flag() {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        let (a, b) = (g.num(-10.0, 10.0), g.num(-10.0, 10.0));
        (a.min(b), a.max(b))
    };
    let methods = [Discretization::ForwardEuler, Discretization::BackwardEuler, Discretization::Trapezoidal];
    PidParams {
        p: g.scale(1e-3, 1e4),
        i: g.scale(1e-3, 1e4),
        d: g.scale(1e-3, 1e3),
        n: g.scale(1.0, 1e3),
        b: g.num(-2.0, 2.0),
        c: g.num(-2.0, 2.0),
        output_min: lo,
        output_max: hi,
        anti_windup: [AntiWindup::None, AntiWindup::Clamping, AntiWindup::BackCalculation][g.pick(3)],
        kb: g.scale(1e-3, 1e3),
        integrator_method: methods[g.pick(3)],
        filter_method: methods[g.pick(3)],
        integrator_ic: g.num(-10.0, 10.0),
        filter_ic: g.num(-10.0, 10.0),
    }
}

fn pid(g: &mut Gen<'_, '_>) {
    let params = pid_params(g);
    let Ok(mut pid) = Pid::new(params, g.scale(1e-4, 0.1)) else { return };
    if std::env::var_os("TWOLINK_FUZZ_DEBUG").is_some() {
        eprintln!("pid: {params:?}, sample time {} s", pid.sample_time_s());
    }
    let signal: Vec<(f64, f64)> = (0..g.pick(64)).map(|_| (g.num(-20.0, 20.0), g.num(-20.0, 20.0))).collect();
    let mut first = Vec::with_capacity(signal.len());
    for &(r, y) in &signal {
        let out = pid.step(r, y);
        if !out.u.is_nan() {
            assert!(out.u >= params.output_min && out.u <= params.output_max, "{out:?} beyond the limits");
        }
        // u = sat((p + d) + i), exactly, and `saturated` says whether the sum was clamped
        let sum = (out.p + out.d) + out.i;
        if !sum.is_nan() {
            assert_eq!(out.u, sum.clamp(params.output_min, params.output_max), "{out:?}");
            assert_eq!(out.saturated, out.u != sum, "{out:?}");
        }
        if g.plausible {
            assert!(
                out.u.is_finite() && out.p.is_finite() && out.i.is_finite() && out.d.is_finite(),
                "{out:?}"
            );
        }
        first.push(out);
    }
    pid.reset();
    for (&(r, y), before) in signal.iter().zip(&first) {
        let out = pid.step(r, y);
        let bits = |o: &twolink::ctrl::PidOutput| [o.u, o.p, o.i, o.d].map(f64::to_bits);
        assert_eq!(bits(&out), bits(before), "a reset controller does not repeat itself");
    }
}

fn metrics(g: &mut Gen<'_, '_>) {
    let n = g.pick(32) + 1;
    let mut t = g.num(-10.0, 10.0);
    let mut times = Vec::with_capacity(n);
    let mut values = Vec::with_capacity(n);
    for _ in 0..n {
        times.push(t);
        values.push(g.num(-5.0, 5.0));
        t += g.scale(1e-4, 1.0);
    }
    let (initial, target) = (g.num(-5.0, 5.0), g.num(-5.0, 5.0));
    let Ok(m) = StepMetrics::from_response(&times, &values, initial, target) else { return };
    let span = times[n - 1] - times[0];
    assert!(m.overshoot_pct >= 0.0 || m.overshoot_pct.is_nan());
    if g.plausible {
        let within = |x: Option<f64>| x.is_none_or(|x| (-1e-9..=span * (1.0 + 1e-12) + 1e-12).contains(&x));
        assert!(m.overshoot_pct.is_finite() && m.iae.is_finite() && m.iae >= 0.0, "{m:?}");
        assert!(
            within(m.peak_time_s) && within(m.settling_time_2pct_s) && within(m.settling_time_1pct_s),
            "{m:?}"
        );
        assert!(m.rise_time_s.is_none_or(|r| r >= 0.0 && r <= span * (1.0 + 1e-12) + 1e-12), "{m:?}");
        if let (Some(s2), Some(s1)) = (m.settling_time_2pct_s, m.settling_time_1pct_s) {
            assert!(s2 <= s1 + 1e-12, "settles into 1 % before 2 %: {m:?}");
        }
    }
}

fn closed_loop(g: &mut Gen<'_, '_>, traj: Option<Trajectory>) {
    let arm = if g.flag() { Arm::sim() } else { Arm::lab() };
    let mut plant = if g.flag() { PlantParams::ideal() } else { PlantParams::lab() };
    plant.step_s = g.scale(1e-4, 0.1);
    plant.substeps = g.pick(8) + 1;
    let lim = *arm.limits();
    let within = |g: &mut Gen<'_, '_>| {
        let (a, b) = (g.unit(), g.unit());
        JointPos::new(lim.lo.q1 + a * (lim.hi.q1 - lim.lo.q1), lim.lo.q2 + b * (lim.hi.q2 - lim.lo.q2))
    };
    let reference = match traj {
        Some(t) if g.flag() => Reference::Trajectory(t),
        _ => Reference::Step {
            from: within(g),
            to: JointPos::new(g.num(-4.0, 4.0), g.num(-4.0, 4.0)),
            at_s: g.num(0.0, 0.05),
        },
    };
    let joint = |g: &mut Gen<'_, '_>| match g.pick(3) {
        0 => JointControl::Free,
        1 => JointControl::Pid(if g.flag() { PidParams::sim(0) } else { PidParams::lab(1) }),
        _ => JointControl::Pid(pid_params(g)),
    };
    let joints = [joint(g), joint(g)];
    let steps = if g.pick(8) == 0 { g.num(0.0, 1e12) } else { g.num(0.0, 64.0) };
    let opts = RunOptions {
        duration_s: steps * plant.step_s,
        feedforward: g.flag(),
        output_gain: [g.num(-2.0, 2.0), g.num(-2.0, 2.0)],
        start: g.flag().then(|| within(g)),
    };
    let rows = (opts.duration_s / plant.step_s).round();
    if (64.0..2e7).contains(&rows) {
        return; // a legitimate but slow run
    }
    let result = run(&arm, &plant, &reference, joints, &opts, None);
    if std::env::var_os("TWOLINK_FUZZ_DEBUG").is_some() {
        eprintln!(
            "run: {rows} steps: {}",
            result.as_ref().map_or_else(|e| e.to_string(), |r| format!("{} rows", r.samples.len()))
        );
    }
    match result {
        Ok(out) => {
            assert!(rows < 2e7, "a run of {rows} steps was attempted");
            assert_eq!(out.samples.len() as f64, rows + 1.0);
            for s in &out.samples {
                assert!(finite(s.q) && s.qd.iter().chain(&s.torque_nm).all(|v| v.is_finite()), "{s:?}");
            }
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let plausible = bool::arbitrary(&mut u).unwrap_or(true);
    let mut g = Gen { u: &mut u, plausible };
    let traj = trajectory(&mut g);
    pid(&mut g);
    metrics(&mut g);
    if g.flag() {
        closed_loop(&mut g, traj);
    }
});
