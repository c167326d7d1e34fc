//! Automatic tuning of each joint's 2-DOF PID on the physics plant, against step-response specs
//! (the thesis tuned by hand: "since the system had no transfer function, automatic tuning could
//! not be done").
//!
//! Per joint, the thesis' step test ([`crate::step_test`]: 0 → π/4 for joint 1, 0 → π/2 for joint
//! 2, the other joint held) is run on the plant itself (friction, stiction, drive clamp, encoder,
//! noise), and a pattern search over `P, I, D, N, b, c` (logarithmic steps for the gains and `N`,
//! linear in `[0, 1]` for the setpoint weights) minimises
//!
//! ```text
//! cost = t_2% / T_spec + 4·(max(0, OS − 0.6·OS_spec) / OS_spec)² + IAE / (|step|·T_spec)
//! ```
//!
//! (`t_2%` = 2·duration when the response never settles), with the output saturated at the
//! drive's command limit and clamping anti-windup. The search starts from a pole placement on the
//! joint's largest inertia (`P = Jω²/K`, `D = 2Jω/K`, `I = Pω/5`, `ω = 8/T_spec`), multiplies one
//! gain at a time by a factor (2, then √2, …, down to 1.04) and keeps what lowers the cost;
//! deterministic for a given plant (seeded noise).
//!
//! **Robustness.** The result is then stepped on the plant with each parameter of the drive and
//! friction (drive gain, rotor inertia, viscous and Coulomb friction, breakaway torque, current
//! loop lag) at ×0.7 and ×1.3 (both joints together), and with all of them at the slow and at the
//! lively corner; when one overshoots beyond `robust_overshoot_pct`, the search runs again with
//! the worst three variants' overshoot in the cost. The worst case is reported.
//!
//! **Noise.** The high-frequency gain `P + D·N` may pass one step of the measurement (an encoder
//! count, or 3σ of the noise without an encoder) to at most
//! [`TuneSpec::noise_command_fraction`] of the command limit (default 10 %): points beyond cost
//! infinity, and the start is scaled into the bound (`N` first, down to 10, then the gains).
//!
//! **Tracking.** Steps alone favour derivative-on-measurement (`c = 0`) and a setpoint weight
//! `b < 1`, which make a joint lag a moving reference by about `D·(1 − c)·q̇ / P`. Given the
//! scene's path (timed as the scene times it), a second pattern search starts from both joints'
//! step optima (or from them with `c = 1`, or `b = c = 1`, on both joints, when that is better)
//! and moves either joint's six coordinates, or its three gains together, each joint with its own
//! step size. It minimises `Σ_j e_j / e_j⁰`, `e_j` being joint j's largest
//! `|reference − true angle|` along the path up to the motion's end plus the settling goal, and
//! `e_j⁰` its value at the start. A point must keep both joints' nominal steps within the
//! overshoot and settling goals, each joint held by the other's gains at that point. An
//! improvement is taken only when every variant of the moved joint stays within the robust goal;
//! a variant that breaks it joins that joint's step checks. The path run stops once the sum
//! reaches the best so far, and the stage judges at most 24 points (each a path run and two step
//! tests: `plan tune` stays within 30 s).
//!
//! Joint 2 is tuned first (with joint 1 held by the baseline gains), then joint 1 with joint 2
//! held by its tuned gains.

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use twolink_ctrl::{AntiWindup, PidParams, StepMetrics, Trajectory};
use twolink_kin::Arm;

use crate::{
    Drive, Friction, JointControl, Other, PlantModel, PlantParams, Reference, Result, RunOptions, RunSample,
    TrackingErrors, run, run::run_while, step::step_test_while, step_test,
};

/// The specs of [`tune`] (serialized as `tune.json`'s `spec`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TuneSpec {
    /// Largest overshoot of the nominal plant, percent (default 5).
    pub overshoot_pct: f64,
    /// 2 % settling time goal per joint, seconds (default 1.5 and 1.0).
    pub settling_s: [f64; 2],
    /// Step of each joint's test, radians (default π/4 and π/2, the thesis').
    pub step_rad: [f64; 2],
    /// Largest overshoot with the plant parameters varied, percent (default 10).
    pub robust_overshoot_pct: f64,
    /// Relative variation of the plant parameters for the robustness check (default 0.3).
    pub variation: f64,
    /// Largest command swing that one step of the measurement (an encoder count, or three
    /// standard deviations of the noise without an encoder) may cause through the controller's
    /// high-frequency gain `P + D·N`, as a fraction of the command limit (default 0.1; the
    /// thesis' lab gains use 0.014 on the lab plant).
    pub noise_command_fraction: f64,
}

impl Default for TuneSpec {
    fn default() -> Self {
        Self {
            overshoot_pct: 5.0,
            settling_s: [1.5, 1.0],
            step_rad: [FRAC_PI_4, FRAC_PI_2],
            robust_overshoot_pct: 10.0,
            variation: 0.3,
            noise_command_fraction: 0.1,
        }
    }
}

/// The step metrics the tuner reports (a serialisable subset of [`StepMetrics`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StepSummary {
    /// Overshoot, percent of the step.
    pub overshoot_pct: f64,
    /// 2 % settling time, seconds (`None`: not settled within the run).
    pub settling_time_2pct_s: Option<f64>,
    /// 1 % settling time, seconds.
    pub settling_time_1pct_s: Option<f64>,
    /// 10–90 % rise time, seconds.
    pub rise_time_s: Option<f64>,
    /// Target − final measured value, radians.
    pub steady_state_error_rad: f64,
    /// Integral of the absolute error, rad·s.
    pub iae: f64,
}

impl From<StepMetrics> for StepSummary {
    fn from(m: StepMetrics) -> Self {
        Self {
            overshoot_pct: m.overshoot_pct,
            settling_time_2pct_s: m.settling_time_2pct_s,
            settling_time_1pct_s: m.settling_time_1pct_s,
            rise_time_s: m.rise_time_s,
            steady_state_error_rad: m.steady_state_error,
            iae: m.iae,
        }
    }
}

/// The worst plant variant of the robustness check.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WorstCase {
    /// Which variant, e.g. `"coulomb ×1.3"`.
    pub variant: String,
    /// Its step metrics with the tuned gains.
    pub metrics: StepSummary,
}

/// One joint's result.
#[derive(Clone, Debug, PartialEq)]
pub struct JointTune {
    /// The tuned parameters.
    pub params: PidParams,
    /// The step search's optimum, before the tracking stage (equal to `params` without a path,
    /// or when the stage found nothing better).
    pub step_params: PidParams,
    /// Their step metrics on the nominal plant.
    pub metrics: StepSummary,
    /// The baseline gains' metrics on the same plant and test (the baseline on both joints).
    pub baseline: StepSummary,
    /// The worst overshoot over the plant variants.
    pub worst: WorstCase,
    /// Step runs the search made.
    pub evaluations: usize,
}

/// The result of [`tune`].
#[derive(Clone, Debug, PartialEq)]
pub struct Tuned {
    /// Joint 1 and joint 2.
    pub joints: [JointTune; 2],
    /// The specs used.
    pub spec: TuneSpec,
}

impl Tuned {
    /// The tuned parameters of both joints.
    pub fn params(&self) -> [PidParams; 2] {
        [self.joints[0].params, self.joints[1].params]
    }
}

/// The duration of joint `j`'s step runs: long enough to see the settling goal twice over.
fn test_duration_s(spec: &TuneSpec, j: usize) -> f64 {
    (2.5 * spec.settling_s[j]).max(2.0)
}

/// The plant variants of the robustness check: name and parameters.
pub fn plant_variants(plant: &PlantParams, variation: f64) -> Vec<(String, PlantParams)> {
    let lo = 1.0 - variation;
    let hi = 1.0 + variation;
    let mut out = Vec::new();
    let scale = |f: &dyn Fn(&mut Drive, &mut Friction, f64), k: f64| {
        let mut p = *plant;
        let mut d = p.drive.unwrap_or_else(Drive::lab);
        let mut fr = p.friction.unwrap_or_else(Friction::lab);
        f(&mut d, &mut fr, k);
        for j in 0..2 {
            fr.breakaway_nm[j] = fr.breakaway_nm[j].max(fr.coulomb_nm[j]);
        }
        if p.drive.is_some() {
            p.drive = Some(d);
        }
        if p.friction.is_some() {
            p.friction = Some(fr);
        }
        p
    };
    type Knob = (&'static str, fn(&mut Drive, &mut Friction, f64));
    let knobs: [Knob; 6] = [
        ("drive gain", |d, _, k| d.torque_per_amp_nm = d.torque_per_amp_nm.map(|x| x * k)),
        ("rotor inertia", |d, _, k| d.rotor_inertia_kg_m2 = d.rotor_inertia_kg_m2.map(|x| x * k)),
        ("viscous", |_, f, k| f.viscous_nm_s_rad = f.viscous_nm_s_rad.map(|x| x * k)),
        ("coulomb", |_, f, k| f.coulomb_nm = f.coulomb_nm.map(|x| x * k)),
        ("breakaway", |_, f, k| f.breakaway_nm = f.breakaway_nm.map(|x| x * k)),
        ("current lag", |d, _, k| d.current_time_constant_s *= k),
    ];
    for (name, f) in knobs {
        for k in [lo, hi] {
            out.push((format!("{name} ×{k}"), scale(&f, k)));
        }
    }
    // the corners: every parameter against the controller, and every one for it
    let all = |g: f64, r: f64| {
        move |d: &mut Drive, f: &mut Friction, _k: f64| {
            d.torque_per_amp_nm = d.torque_per_amp_nm.map(|x| x * g);
            d.rotor_inertia_kg_m2 = d.rotor_inertia_kg_m2.map(|x| x * r);
            f.viscous_nm_s_rad = f.viscous_nm_s_rad.map(|x| x * r);
            f.coulomb_nm = f.coulomb_nm.map(|x| x * r);
            f.breakaway_nm = f.breakaway_nm.map(|x| x * r);
        }
    };
    out.push((format!("slow corner (gain ×{lo}, inertia and friction ×{hi})"), scale(&all(lo, hi), 1.0)));
    out.push((format!("lively corner (gain ×{hi}, inertia and friction ×{lo})"), scale(&all(hi, lo), 1.0)));
    out
}

struct Problem<'a> {
    arm: &'a Arm,
    joint: usize,
    spec: &'a TuneSpec,
    other: PidParams,
    output_limit: f64,
    /// The largest high-frequency gain `P + D·N` ([`TuneSpec::noise_command_fraction`]), output
    /// unit per radian (infinite when the measurement is exact or the output unbounded).
    noise_gain_max: f64,
    /// Nominal plant first, then the variants whose overshoot enters the cost.
    plants: Vec<PlantParams>,
    evaluations: usize,
    /// Costs of the points seen, by the bits of `x` ([`Problem::cost`]).
    cache: HashMap<[u64; 6], f64>,
}

/// The nominal plant's part of the cost (module doc).
fn nominal_cost(spec: &TuneSpec, j: usize, settle_s: f64, overshoot_pct: f64, iae: f64) -> f64 {
    let t_spec = spec.settling_s[j];
    let os = (overshoot_pct - 0.6 * spec.overshoot_pct).max(0.0) / spec.overshoot_pct;
    settle_s / t_spec + 4.0 * os * os + iae / (spec.step_rad[j].abs() * t_spec)
}

/// A plant variant's part of the cost: its overshoot beyond 80 % of the robust goal.
fn variant_cost(spec: &TuneSpec, overshoot_pct: f64) -> f64 {
    let os = (overshoot_pct - 0.8 * spec.robust_overshoot_pct).max(0.0) / spec.robust_overshoot_pct;
    4.0 * os * os
}

/// Lower bounds of a step response's metrics (as [`StepMetrics::from_response`] defines them,
/// step from 0) from the samples so far: each can only grow as the record goes on.
struct ResponseBound {
    target: f64,
    last: Option<(f64, f64)>,
    z_max: f64,
    /// The last sample outside the 2 % band: the settling time is at least this.
    settling_at_least_s: f64,
    iae: f64,
}

impl ResponseBound {
    fn new(target: f64) -> Self {
        Self { target, last: None, z_max: f64::NEG_INFINITY, settling_at_least_s: 0.0, iae: 0.0 }
    }

    /// Adds the sample `(t_s, y)`, with the same arithmetic as `StepMetrics::from_response`.
    fn push(&mut self, t_s: f64, y: f64) {
        let (initial, target) = (0.0, self.target);
        let z = (y - initial) / (target - initial);
        if z > self.z_max {
            self.z_max = z;
        }
        if (z - 1.0).abs() > 0.02 {
            self.settling_at_least_s = t_s;
        }
        if let Some((t0, y0)) = self.last {
            let (e0, e1) = (target - y0, target - y);
            let dt = t_s - t0;
            self.iae += if e0 * e1 >= 0.0 {
                0.5 * (e0.abs() + e1.abs()) * dt
            } else {
                0.5 * (e0 * e0 + e1 * e1) / (e0.abs() + e1.abs()) * dt
            };
        }
        self.last = Some((t_s, y));
    }

    fn overshoot_pct(&self) -> f64 {
        100.0 * (self.z_max - 1.0).max(0.0)
    }
}

/// Search coordinates → parameters: `[ln P, ln I, ln D, ln N, b, c]`.
fn params_of(x: &[f64; 6], limit: f64) -> PidParams {
    PidParams {
        p: x[0].exp(),
        i: x[1].exp(),
        d: x[2].exp(),
        n: x[3].exp().min(1900.0),
        b: x[4].clamp(0.0, 1.0),
        c: x[5].clamp(0.0, 1.0),
        output_min: -limit,
        output_max: limit,
        anti_windup: AntiWindup::Clamping,
        ..PidParams::default()
    }
}

impl Problem<'_> {
    fn gains(&self, p: PidParams) -> [PidParams; 2] {
        if self.joint == 0 { [p, self.other] } else { [self.other, p] }
    }

    fn metrics(&mut self, plant: &PlantParams, p: PidParams) -> Result<StepMetrics> {
        self.evaluations += 1;
        let (j, target) = (self.joint, self.spec.step_rad[self.joint]);
        let run =
            step_test(self.arm, plant, j, target, self.gains(p), Other::Held, test_duration_s(self.spec, j))?;
        run.step_metrics(j, 0.0, target)
    }

    /// The cost of `x` (module doc), or `f64::INFINITY` once it is sure to be at least `limit`
    /// (the search only takes a cost below its best: a run stops as soon as the cost's lower
    /// bound so far reaches it). Costs are remembered per `x` for the current plants: the search
    /// revisits the point it came from, and its best only falls, so a point rejected once is
    /// rejected again.
    fn cost(&mut self, x: &[f64; 6], limit: f64) -> Result<f64> {
        let key = x.map(f64::to_bits);
        if let Some(&c) = self.cache.get(&key) {
            return Ok(c);
        }
        let c = if self.too_noisy(x) { f64::INFINITY } else { self.cost_bounded(x, limit)? };
        self.cache.insert(key, c);
        Ok(c)
    }

    fn cost_bounded(&mut self, x: &[f64; 6], limit: f64) -> Result<f64> {
        let p = params_of(x, self.output_limit);
        let (j, spec) = (self.joint, *self.spec);
        let duration = test_duration_s(&spec, j);
        let plants = self.plants.clone();
        let mut c = 0.0;
        for (k, plant) in plants.iter().enumerate() {
            let nominal = k == 0;
            let base = c;
            // every term of the cost only grows with the record: its value on the samples so
            // far is a lower bound of the final one
            let beyond = |b: &ResponseBound| {
                let lower = if nominal {
                    nominal_cost(&spec, j, b.settling_at_least_s, b.overshoot_pct(), b.iae)
                } else {
                    variant_cost(&spec, b.overshoot_pct())
                };
                base + lower >= limit
            };
            let Some(m) = self.step_until(plant, p, beyond)? else { return Ok(f64::INFINITY) };
            if nominal {
                let settle = m.settling_time_2pct_s.unwrap_or(2.0 * duration);
                c += nominal_cost(&spec, j, settle, m.overshoot_pct, m.iae);
            } else {
                c += variant_cost(&spec, m.overshoot_pct);
            }
        }
        Ok(c)
    }

    /// The joint's step test of `p` on `plant`, or `None` as soon as `stop` says of the record
    /// so far ([`ResponseBound`]) that the result cannot be used.
    fn step_until(
        &mut self,
        plant: &PlantParams,
        p: PidParams,
        mut stop: impl FnMut(&ResponseBound) -> bool,
    ) -> Result<Option<StepMetrics>> {
        let (j, target) = (self.joint, self.spec.step_rad[self.joint]);
        let mut bound = ResponseBound::new(target);
        let mut stopped = false;
        let go_on = |s: &RunSample| {
            bound.push(s.t_s, s.measured[j]);
            stopped = stop(&bound);
            !stopped
        };
        self.evaluations += 1;
        let duration = test_duration_s(self.spec, j);
        let run = step_test_while(self.arm, plant, j, target, self.gains(p), Other::Held, duration, go_on)?;
        if stopped { Ok(None) } else { Ok(Some(run.step_metrics(j, 0.0, target)?)) }
    }

    /// Whether `x`'s high-frequency gain `P + D·N` passes one measurement step to the command as
    /// more than [`TuneSpec::noise_command_fraction`] of its limit.
    fn too_noisy(&self, x: &[f64; 6]) -> bool {
        let p = params_of(x, self.output_limit);
        p.p + p.d * p.n > self.noise_gain_max
    }

    /// Whether `p` keeps the specs the tracking stage may not give up: the nominal step's
    /// overshoot and 2 % settling goals, and the robust overshoot goal on the variants the step
    /// search has taken in. Each run stops as soon as its record breaks them.
    fn keeps_step_specs(&mut self, p: PidParams) -> Result<bool> {
        let (j, spec) = (self.joint, *self.spec);
        for (k, plant) in self.plants.clone().iter().enumerate() {
            let (overshoot_max, settle_max) = if k == 0 {
                (spec.overshoot_pct, spec.settling_s[j])
            } else {
                (spec.robust_overshoot_pct, f64::INFINITY)
            };
            let broken =
                |b: &ResponseBound| b.overshoot_pct() > overshoot_max || b.settling_at_least_s > settle_max;
            let Some(m) = self.step_until(plant, p, broken)? else { return Ok(false) };
            let settled = k > 0 || m.settling_time_2pct_s.is_some_and(|t| t <= settle_max);
            if m.overshoot_pct > overshoot_max || !settled {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Pattern search from `x` (see the module doc).
    fn search(&mut self, mut x: [f64; 6]) -> Result<[f64; 6]> {
        self.cache.clear();
        let mut best = self.cost(&x, f64::INFINITY)?;
        let mut step = std::f64::consts::LN_2;
        while step > 0.04 {
            let mut improved = false;
            for i in 0..6 {
                for sign in [1.0, -1.0] {
                    let Some(y) = moved(&x, i, sign, step) else { continue };
                    let c = self.cost(&y, best)?;
                    if c < best {
                        (best, x, improved) = (c, y, true);
                        break;
                    }
                }
            }
            if !improved {
                step *= std::f64::consts::FRAC_1_SQRT_2;
            }
        }
        Ok(x)
    }
}

/// The pattern search's move `i` of `x` by `sign · step`: the logarithm of one gain or of `N`
/// (`i` < 4; `N` kept in [10, 1900]), one setpoint weight by `0.36 · step` (`i` = 4, 5; kept in
/// [0, 1], `None` when that leaves it where it is), or all three gains together (`i` = 6).
fn moved(x: &[f64; 6], i: usize, sign: f64, step: f64) -> Option<[f64; 6]> {
    let mut y = *x;
    match i {
        0..=2 => y[i] += sign * step,
        3 => y[3] = (y[3] + sign * step).clamp(10f64.ln(), 1900f64.ln()),
        4 | 5 => {
            y[i] = (y[i] + sign * 0.36 * step).clamp(0.0, 1.0);
            if y[i] == x[i] {
                return None;
            }
        }
        _ => {
            for g in &mut y[..3] {
                *g += sign * step;
            }
        }
    }
    Some(y)
}

/// The most points the tracking stage judges ([`Tracking::search`]).
const TRACKING_EVALUATIONS: usize = 24;

/// The tracking stage (module doc): both joints' search points, moved together, and what it
/// needs to judge them.
struct Tracking<'a, 'p> {
    problems: &'p mut [Problem<'a>; 2],
    reference: &'a Trajectory,
    /// Each joint's largest error at the start point, radians: the objective's units.
    scale_rad: [f64; 2],
    /// Objectives seen, by the bits of both points (for one search: a bounded run's infinity
    /// holds against that search's best only).
    cache: HashMap<[[u64; 6]; 2], f64>,
    /// Points judged so far.
    evaluated: usize,
    /// The plant variants of the robustness check.
    variants: &'a [(String, PlantParams)],
    /// Per joint, the largest overshoot a variant may have at an accepted point: the robust
    /// goal, or the step optimum's worst if that is above it.
    robust_max_pct: [f64; 2],
}

impl Tracking<'_, '_> {
    /// `Σ_j e_j / scale_j` of the path run with both points' gains, `e_j` = joint j's largest
    /// `|reference − true angle|` up to the motion's end plus its settling goal; or
    /// `f64::INFINITY` when a point is too noisy or breaks its joint's step specs with the
    /// other point's gains holding the other joint, or once the sum so far reaches `limit` (the
    /// largest errors only grow with the record).
    fn cost(&mut self, xs: &[[f64; 6]; 2], limit: f64) -> Result<f64> {
        let key = xs.map(|x| x.map(f64::to_bits));
        if let Some(&c) = self.cache.get(&key) {
            return Ok(c);
        }
        self.evaluated += 1;
        let c = self.cost_uncached(xs, limit)?;
        self.cache.insert(key, c);
        Ok(c)
    }

    fn cost_uncached(&mut self, xs: &[[f64; 6]; 2], limit: f64) -> Result<f64> {
        if self.problems.iter().zip(xs).any(|(p, x)| p.too_noisy(x)) {
            return Ok(f64::INFINITY);
        }
        let gains = [0, 1].map(|j| params_of(&xs[j], self.problems[j].output_limit));
        for j in 0..2 {
            let problem = &mut self.problems[j];
            problem.other = gains[1 - j];
            if !problem.keeps_step_specs(gains[j])? {
                return Ok(f64::INFINITY);
            }
        }
        let e = self.path_errors(gains, limit)?;
        let c = e[0] / self.scale_rad[0] + e[1] / self.scale_rad[1];
        Ok(if c >= limit { f64::INFINITY } else { c })
    }

    /// Each joint's largest `|reference − true angle|` along the path with `gains`, radians, up
    /// to the motion's end plus the longer settling goal (the rest after adds nothing but time);
    /// the run stops once `Σ_j e_j / scale_j` reaches `limit`.
    fn path_errors(&mut self, gains: [PidParams; 2], limit: f64) -> Result<[f64; 2]> {
        let p = &mut self.problems[0];
        let plant = p.plants[0];
        let end_s = self.reference.motion_end_s() + p.spec.settling_s[0].max(p.spec.settling_s[1]);
        let opts = RunOptions {
            duration_s: end_s.min(self.reference.duration_s()).max(plant.step_s),
            ..RunOptions::default()
        };
        let (scale, mut worst) = (self.scale_rad, [0.0f64; 2]);
        let go_on = |s: &RunSample| {
            let e = s.reference.q - s.q;
            worst = [worst[0].max(e.q1.abs()), worst[1].max(e.q2.abs())];
            worst[0] / scale[0] + worst[1] / scale[1] < limit
        };
        p.evaluations += 1;
        let reference = Reference::Trajectory(self.reference.clone());
        run_while(p.arm, &plant, &reference, gains.map(JointControl::Pid), &opts, None, go_on)?;
        Ok(worst)
    }

    /// Whether joint `j` of `xs` keeps every variant's overshoot within its bound; if not, the
    /// worst variant joins the joint's step checks, so that the search does not come back to it.
    fn robust(&mut self, j: usize, xs: &[[f64; 6]; 2]) -> Result<bool> {
        let problem = &mut self.problems[j];
        problem.other = params_of(&xs[1 - j], problem.output_limit);
        let (order, _) = worst_case(problem, self.variants, params_of(&xs[j], problem.output_limit))?;
        let (i, overshoot_pct) = order[0];
        if overshoot_pct <= self.robust_max_pct[j] {
            return Ok(true);
        }
        problem.plants.push(self.variants[i].1);
        self.cache.clear();
        Ok(false)
    }

    /// The search's start: the step optima `xs`, or the same with derivative on the error
    /// (`c = 1`), or with both setpoint weights at 1 (`b = c = 1`) on both joints, whichever
    /// follows the path best while keeping the step specs and both joints robust.
    fn start(&mut self, xs: [[f64; 6]; 2]) -> Result<[[f64; 6]; 2]> {
        let mut best = (self.cost(&xs, f64::INFINITY)?, xs);
        for weights in [&[5][..], &[4, 5][..]] {
            let mut ys = xs;
            for y in &mut ys {
                for &i in weights {
                    y[i] = 1.0;
                }
            }
            if ys == best.1 {
                continue;
            }
            let c = self.cost(&ys, best.0)?;
            if c < best.0 && self.robust(0, &ys)? && self.robust(1, &ys)? {
                best = (c, ys);
            }
        }
        Ok(best.1)
    }

    /// Pattern search over both points from `xs`: rounds of every move of [`moved`] on one
    /// joint (the setpoint weights and the stiffness first), the joints in turn, each with its
    /// own step (factors of 2 down to 1.1, shrunk after a round of that joint without a gain),
    /// for at most [`TRACKING_EVALUATIONS`] points: a point costs a path run and two step tests.
    fn search(&mut self, mut xs: [[f64; 6]; 2]) -> Result<[[f64; 6]; 2]> {
        let mut best = self.cost(&xs, f64::INFINITY)?;
        let mut step = [std::f64::consts::LN_2; 2];
        while step.iter().any(|&s| s > 0.1) {
            for j in 0..2 {
                if step[j] <= 0.1 {
                    continue;
                }
                let mut improved = false;
                for i in [5, 4, 6, 0, 2, 1, 3] {
                    for sign in [1.0, -1.0] {
                        if self.evaluated >= TRACKING_EVALUATIONS {
                            return Ok(xs);
                        }
                        let Some(y) = moved(&xs[j], i, sign, step[j]) else { continue };
                        let mut ys = xs;
                        ys[j] = y;
                        let c = self.cost(&ys, best)?;
                        if c < best && self.robust(j, &ys)? {
                            (best, xs, improved) = (c, ys, true);
                            break;
                        }
                    }
                }
                if !improved {
                    step[j] *= std::f64::consts::FRAC_1_SQRT_2;
                }
            }
        }
        Ok(xs)
    }
}

/// Tunes both joints on `plant` (see the module doc); `baseline` are the gains to compare with
/// (the thesis' lab gains) and hold joint 1 while joint 2 is tuned. With a `reference` (the
/// scene's path, timed), the tracking stage then follows it as closely as the step specs allow.
///
/// # Errors
/// A [`TuneSpec::noise_command_fraction`] that is not positive, or the runs' errors ([`run`]).
pub fn tune(
    arm: &Arm,
    plant: &PlantParams,
    spec: &TuneSpec,
    baseline: [PidParams; 2],
    reference: Option<&Trajectory>,
) -> Result<Tuned> {
    twolink_kin::param::positive("tune.noise_command_fraction", spec.noise_command_fraction)?;
    let model = PlantModel::of(arm, plant);
    let limit = if model.command_limit.is_finite() { model.command_limit } else { baseline[0].output_max };
    let variants = plant_variants(plant, spec.variation);
    let noise_step_rad = noise_step_rad(plant);
    let mut tuned = baseline;
    let mut problems: Vec<Problem<'_>> = Vec::with_capacity(2);
    let mut xs = [[0.0; 6]; 2];
    let mut worst: Vec<Worst> = Vec::with_capacity(2);
    let mut step_params = baseline;
    for j in [1, 0] {
        let mut problem = Problem {
            arm,
            joint: j,
            spec,
            other: tuned[1 - j],
            output_limit: limit,
            noise_gain_max: spec.noise_command_fraction * limit / noise_step_rad[j],
            plants: vec![*plant],
            evaluations: 0,
            cache: HashMap::new(),
        };
        // pole placement on the largest inertia
        let inertia = (0..=32)
            .map(|k| {
                let q2 = -std::f64::consts::PI + std::f64::consts::TAU * f64::from(k) / 32.0;
                arm.mass_matrix(twolink_kin::JointPos::new(0.0, q2))[(j, j)]
            })
            .fold(0.0, f64::max)
            + model.rotor_inertia_kg_m2[j];
        let w = 8.0 / spec.settling_s[j];
        let k = model.torque_per_unit_nm[j];
        let p0 = inertia * w * w / k;
        let mut x0 = [p0.ln(), (p0 * w / 5.0).ln(), (2.0 * inertia * w / k).ln(), 100f64.ln(), 1.0, 0.0];
        // into the noise bound: the filter first, down to N = 10, then all three gains
        while problem.too_noisy(&x0) && x0[3] > 10f64.ln() + 1e-9 {
            x0[3] = (x0[3] - std::f64::consts::LN_2).max(10f64.ln());
        }
        while problem.too_noisy(&x0) {
            for g in &mut x0[..3] {
                *g -= std::f64::consts::LN_2;
            }
        }
        let mut x = problem.search(x0)?;
        let mut w = worst_case(&mut problem, &variants, params_of(&x, limit))?;
        if w.0[0].1 > spec.robust_overshoot_pct {
            problem.plants.extend(w.0.iter().take(3).map(|(i, _)| variants[*i].1));
            x = problem.search(x)?;
            w = worst_case(&mut problem, &variants, params_of(&x, limit))?;
        }
        tuned[j] = params_of(&x, limit);
        step_params[j] = tuned[j];
        xs[j] = x;
        problems.push(problem);
        worst.push(w);
    }
    problems.reverse();
    worst.reverse();
    let mut problems: [Problem<'_>; 2] = problems.try_into().unwrap_or_else(|_| unreachable!("two joints"));
    if let Some(reference) = reference {
        // the tracking stage from both step optima (module doc)
        let robust_max_pct = [0, 1].map(|j| spec.robust_overshoot_pct.max(worst[j].0[0].1));
        let mut tracking = Tracking {
            problems: &mut problems,
            reference,
            scale_rad: [1.0; 2],
            cache: HashMap::new(),
            evaluated: 0,
            variants: &variants,
            robust_max_pct,
        };
        let e0 = tracking.path_errors(tuned, f64::INFINITY)?;
        tracking.scale_rad = e0.map(|e| e.max(1e-9));
        let start = tracking.start(xs)?;
        let ys = tracking.search(start)?;
        if ys != xs {
            // each accepted point kept its joint robust with the other joint's gains then;
            // checked again with both final
            let gains = [0, 1].map(|j| params_of(&ys[j], limit));
            let mut w = Vec::with_capacity(2);
            for (j, problem) in problems.iter_mut().enumerate() {
                problem.other = gains[1 - j];
                w.push(worst_case(problem, &variants, gains[j])?);
            }
            if (0..2).all(|j| w[j].0[0].1 <= robust_max_pct[j]) {
                (xs, tuned, worst) = (ys, gains, w);
            }
        }
    }
    let mut joints = Vec::with_capacity(2);
    for (j, (mut problem, w)) in problems.into_iter().zip(worst).enumerate() {
        let params = params_of(&xs[j], limit);
        // the tuned gains on both joints, against the baseline gains on both (as the thesis
        // measured its step tests)
        problem.other = baseline[1 - j];
        let baseline_metrics = problem.metrics(plant, baseline[j])?.into();
        problem.other = tuned[1 - j];
        let metrics = problem.metrics(plant, params)?.into();
        let (i, _) = w.0[0];
        joints.push(JointTune {
            params,
            step_params: step_params[j],
            metrics,
            baseline: baseline_metrics,
            worst: WorstCase { variant: variants[i].0.clone(), metrics: w.1 },
            evaluations: problem.evaluations,
        });
    }
    let [j1, j2]: [JointTune; 2] = joints.try_into().unwrap_or_else(|_| unreachable!("two joints"));
    Ok(Tuned { joints: [j1, j2], spec: *spec })
}

/// The step of the measurement each joint's controller sees, radians: an encoder count, or
/// three standard deviations of the noise without an encoder (0 for an exact measurement).
fn noise_step_rad(plant: &PlantParams) -> [f64; 2] {
    let count = plant.encoder.map_or([0.0; 2], |e| e.resolution_rad());
    let noise = plant.noise.map_or([0.0; 2], |n| n.std_rad.map(|s| 3.0 * s));
    std::array::from_fn(|j| if count[j] > 0.0 { count[j] } else { noise[j] })
}

/// The variants of the robustness check sorted by overshoot (worst first, `(index, overshoot
/// percent)`), and the worst one's metrics.
type Worst = (Vec<(usize, f64)>, StepSummary);

/// The variants sorted by overshoot (worst first), and the worst one's metrics.
fn worst_case(
    problem: &mut Problem<'_>,
    variants: &[(String, PlantParams)],
    params: PidParams,
) -> Result<Worst> {
    let mut all = Vec::with_capacity(variants.len());
    let mut metrics = Vec::with_capacity(variants.len());
    for (i, (_, v)) in variants.iter().enumerate() {
        let m = problem.metrics(v, params)?;
        all.push((i, m.overshoot_pct));
        metrics.push(m);
    }
    all.sort_by(|a, b| b.1.total_cmp(&a.1));
    let worst = metrics[all[0].0].into();
    Ok((all, worst))
}

/// Tracking of `reference` with `gains` on `plant` (the tuner's check on the scene's path):
/// max and RMS errors of the run.
///
/// # Errors
/// [`run`]'s errors.
pub fn tracking(
    arm: &Arm,
    plant: &PlantParams,
    reference: &Trajectory,
    gains: [PidParams; 2],
    feedforward: bool,
) -> Result<TrackingErrors> {
    let opts = RunOptions {
        duration_s: reference.duration_s().max(plant.step_s),
        feedforward,
        ..RunOptions::default()
    };
    let joints = [JointControl::Pid(gains[0]), JointControl::Pid(gains[1])];
    let out = run(arm, plant, &Reference::Trajectory(reference.clone()), joints, &opts, None)?;
    Ok(out.tracking_errors(arm))
}
