//! Identification of the drive and friction of each joint from a logged run: the commands sent
//! and the measured (encoder) angles, on an arm whose rigid mass model is known (kin's preset).
//!
//! Per joint `j` the plant obeys, while the joint moves,
//!
//! ```text
//! K_j·u_j = τ_rigid,j(q, q̇, q̈) + J_j·q̈_j + b_j·q̇_j + τ_c,j·sgn(q̇_j)
//! ```
//!
//! (drive gain `K`, rotor inertia `J`, viscous `b`, Coulomb `τ_c`), which is linear in
//! `(K, J, b, τ_c)`. The measured angles are smoothed by a zero-phase Gaussian (σ =
//! [`SMOOTHING_S`]) and differentiated through the kernel's exact derivatives, so `q̈` and `u`
//! pass through the same filter and the linear terms stay exact; `τ_rigid` (kin's inverse
//! dynamics) is evaluated on the smoothed motion. Samples where the joint is slow (`|q̇| <`
//! [`MOVING_RAD_S`]) or the command is clamped are left out: stick-slip and reversals are where
//! the moving model does not hold. The regression `τ_rigid = K·u − J·q̈ − b·q̇ − τ_c·sgn(q̇)` is then
//! solved by least squares with Huber weights (iteratively reweighted, robust to the samples where
//! a slip starts or ends inside the filter's window).
//!
//! The rigid torque is computed on lightly smoothed angles (σ = 10 ms) and then smoothed by σ
//! like the linear terms: the bias of its nonlinear terms (which held joint 1's rotor inertia,
//! 3.5 % of that joint's inertia, 12 % high) shrinks with the square of the first σ.
//!
//! **Breakaway.** While a joint sticks, its friction holds whatever net torque acts on it, up to
//! the breakaway torque; the plant's friction keeps that bound until the joint is faster than the
//! at-rest threshold (1e-3 rad/s), then drops to the Coulomb torque. A joint counts as stuck when
//! its reading stays within two encoder counts over ±15 ms; after every stuck phase of at least
//! 40 ms, the moment `t_b` the joint broke free is fitted to the readings that follow (up to 12
//! counts or 100 ms): for each candidate `t_b` up to 250 ms back, the breakaway is the logged net
//! torque `K·u − τ_rigid` at `t_b` itself (raw: the friction held every torque below it until
//! then, and a smoothed command would mix in the larger torques that follow a break), and the
//! plant's own friction law, from rest at `t_b` and driven by the logged commands (held by that
//! breakaway until the velocity passes the threshold, then the Coulomb and viscous terms),
//! predicts the departure; the candidate whose departure fits the readings best (least squares)
//! gives one estimate. `τ_rigid` here is what the other joint's motion asks of the stuck joint
//! (lightly smoothed, σ = 10 ms), and zero where the other joint's own readings say it is stuck
//! too: a second derivative of the encoder's steps is noise, not a reaction (it held joint 2's
//! estimates up to 25 % high). Slips whose break lands on an end of the search, or whose
//! departure the model misses by more than a count RMS, are left out. The breakaway is the median
//! of the estimates (at least the Coulomb torque); a log without a clean slip leaves it
//! unidentified (`None`).

use nalgebra::{Matrix4, Vector4};
use twolink_kin::{Arm, JointPos, Vector2};

use crate::{Error, Result};
use twolink_kin::param::ParamError;

/// σ of the Gaussian smoothing of the measured angles, seconds.
pub const SMOOTHING_S: f64 = 0.05;
/// σ of the light smoothing of the angles the rigid torque is computed from, seconds.
const RIGID_SMOOTHING_S: f64 = 0.01;
/// Samples slower than this are left out of the moving model, rad/s.
pub const MOVING_RAD_S: f64 = 0.05;
/// How far before the first reading that leaves a stuck value the onset of a slip is searched,
/// seconds.
const ONSET_SEARCH_S: f64 = 0.25;
/// The departure after a slip is compared with the model for at most this long, seconds ...
const SLIP_WINDOW_S: f64 = 0.1;
/// ... or until the reading is this many counts away from the rest.
const SLIP_COUNTS: f64 = 12.0;
/// A joint counts as stuck where its reading stays within two counts over ± this long, seconds.
const STUCK_HALF_WINDOW_S: f64 = 0.015;
/// The at-rest threshold of the friction model the breakaway belongs to (the lab preset's, which
/// the `[plant]` table of the result keeps), rad/s.
const STICK_VELOCITY_RAD_S: f64 = crate::params::lab::STICK_VELOCITY_RAD_S;

/// The columns [`identify`] reads from a log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IdentLog {
    /// Sample times, seconds (uniform step).
    pub t_s: Vec<f64>,
    /// Measured angles per joint, radians.
    pub q_meas_rad: [Vec<f64>; 2],
    /// The commands the drive received (after its clamp), per joint.
    pub command: [Vec<f64>; 2],
}

/// What [`identify`] found for one joint.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct JointIdent {
    /// Joint torque per unit of command, N·m.
    pub torque_per_unit_nm: f64,
    /// Reflected rotor inertia, kg·m².
    pub rotor_inertia_kg_m2: f64,
    /// Viscous friction, N·m·s/rad.
    pub viscous_nm_s_rad: f64,
    /// Coulomb friction, N·m.
    pub coulomb_nm: f64,
    /// Breakaway torque, N·m (`None`: no slip after a stuck phase in the log).
    pub breakaway_nm: Option<f64>,
    /// Moving samples used.
    pub samples: usize,
    /// Slips the breakaway was read from.
    pub slips: usize,
    /// RMS residual of the torque regression, N·m.
    pub rms_residual_nm: f64,
}

/// The result of [`identify`], per joint.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Identified {
    /// Joint 1 and joint 2.
    pub joints: [JointIdent; 2],
}

/// A zero-phase Gaussian kernel and its first two derivatives (per sample step `h`).
fn kernels(h: f64, sigma_s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let sigma = sigma_s / h;
    let half = (4.0 * sigma).ceil() as i64;
    let g: Vec<f64> = (-half..=half).map(|i| (-0.5 * (i as f64 / sigma).powi(2)).exp()).collect();
    let sum: f64 = g.iter().sum();
    let g: Vec<f64> = g.iter().map(|x| x / sum).collect();
    let s2 = sigma * sigma;
    // d/dt and d²/dt² of the kernel, in per-second units
    let g1: Vec<f64> = (-half..=half).zip(&g).map(|(i, w)| -(i as f64) / s2 * w / h).collect();
    let g2: Vec<f64> = (-half..=half)
        .zip(&g)
        .map(|(i, w)| ((i as f64).powi(2) / (s2 * s2) - 1.0 / s2) * w / (h * h))
        .collect();
    // `convolve` sums w_i·x_{k+o} (o = i − half): the derivative of the smoothed signal needs the
    // time-reversed kernel (g2 is symmetric)
    let mut g1: Vec<f64> = g1.into_iter().rev().collect();
    // the truncated kernels, made exact on polynomials: g1 takes the slope of a line, g2 sees no
    // constant (the truncation would leak it) and takes the curvature of a parabola
    let off = |i: usize| (i as f64 - half as f64) * h;
    let s1: f64 = g1.iter().enumerate().map(|(i, w)| w * off(i)).sum();
    g1.iter_mut().for_each(|w| *w /= s1);
    let mean2: f64 = g2.iter().sum();
    let mut g2: Vec<f64> = g2.iter().zip(&g).map(|(w, w0)| w - mean2 * w0).collect();
    let s2: f64 = g2.iter().enumerate().map(|(i, w)| w * 0.5 * off(i) * off(i)).sum();
    g2.iter_mut().for_each(|w| *w /= s2);
    (g, g1, g2)
}

/// `Σ w_i·x_{k+i−half}` for every `k` whose window is inside the record (others `NaN`).
fn convolve(x: &[f64], w: &[f64]) -> Vec<f64> {
    let half = w.len() / 2;
    let n = x.len();
    (0..n)
        .map(|k| {
            if k < half || k + half >= n {
                return f64::NAN;
            }
            w.iter().enumerate().map(|(i, wi)| wi * x[k + i - half]).sum()
        })
        .collect()
}

/// Fits the drive and friction of both joints of `arm` to `log` (see the module doc).
///
/// # Errors
/// [`ParamError::Invalid`] (field `log`) for columns of different lengths, fewer than 1 s of samples,
/// a non-uniform or non-increasing time, non-finite values, or a joint that never moves.
pub fn identify(arm: &Arm, log: &IdentLog) -> Result<Identified> {
    let bad = |problem: String| Error::from(ParamError::Invalid { field: "log".into(), problem });
    let n = log.t_s.len();
    if [&log.q_meas_rad[0], &log.q_meas_rad[1], &log.command[0], &log.command[1]].iter().any(|c| c.len() != n)
    {
        return Err(bad("the time, angle and command columns have different lengths".into()));
    }
    if n < 3 {
        return Err(bad(format!("{n} samples: too few")));
    }
    let h = (log.t_s[n - 1] - log.t_s[0]) / (n - 1) as f64;
    if !(h > 0.0 && h.is_finite()) {
        return Err(bad("the time does not increase".into()));
    }
    if let Some(k) = (1..n).find(|&k| ((log.t_s[k] - log.t_s[k - 1]) - h).abs() > 0.01 * h) {
        return Err(bad(format!(
            "the time step is not uniform at row {k} ({} s after {} s; step {h} s)",
            log.t_s[k],
            log.t_s[k - 1]
        )));
    }
    if (n as f64) * h < 1.0 {
        return Err(bad(format!("{:.3} s of samples: at least 1 s is needed", n as f64 * h)));
    }
    for (name, col) in [
        ("q1_meas_rad", &log.q_meas_rad[0]),
        ("q2_meas_rad", &log.q_meas_rad[1]),
        ("cmd1", &log.command[0]),
        ("cmd2", &log.command[1]),
    ] {
        if let Some(k) = col.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!("{name} at row {k} is not finite")));
        }
    }
    let (g0, g1, _) = kernels(h, SMOOTHING_S);
    let qd: [Vec<f64>; 2] = std::array::from_fn(|j| convolve(&log.q_meas_rad[j], &g1));
    let umax: [f64; 2] = std::array::from_fn(|j| log.command[j].iter().fold(0.0f64, |m, v| m.max(v.abs())));
    // the regression's signals: the rigid torque of the lightly smoothed motion (σ =
    // RIGID_SMOOTHING_S, which keeps the bias of its nonlinear terms small), then smoothed by σ =
    // SMOOTHING_S as every linear term is (so both pass the same two filters)
    let (f0, f1, f2) = kernels(h, RIGID_SMOOTHING_S);
    let light = |k: &[f64]| -> [Vec<f64>; 2] { std::array::from_fn(|j| convolve(&log.q_meas_rad[j], k)) };
    let (qa, qda, qdda) = (light(&f0), light(&f1), light(&f2));
    let rigid_light: Vec<Vector2> = (0..n)
        .map(|k| {
            if qa[0][k].is_nan() {
                return Vector2::new(f64::NAN, f64::NAN);
            }
            arm.inverse_dynamics(
                JointPos::new(qa[0][k], qa[1][k]),
                Vector2::new(qda[0][k], qda[1][k]),
                Vector2::new(qdda[0][k], qdda[1][k]),
            )
        })
        .collect();
    let twice = |x: &[f64]| convolve(x, &g0);
    let rigid: [Vec<f64>; 2] =
        std::array::from_fn(|j| twice(&rigid_light.iter().map(|r| r[j]).collect::<Vec<_>>()));
    let qd_fit: [Vec<f64>; 2] = std::array::from_fn(|j| twice(&qda[j]));
    let qdd_fit: [Vec<f64>; 2] = std::array::from_fn(|j| twice(&qdda[j]));
    let u: [Vec<f64>; 2] = std::array::from_fn(|j| twice(&convolve(&log.command[j], &f0)));
    let half = g0.len() / 2 + f0.len() / 2;
    let mut joints = [None, None];
    for j in 0..2 {
        // a clamped command anywhere in the window breaks the linear model less than it hides the
        // drive gain: leave those samples out
        let clamped: Vec<bool> = {
            let near = |v: f64| v.abs() >= 0.999 * umax[j] && umax[j] > 0.0;
            let raw: Vec<bool> = log.command[j].iter().map(|v| near(*v)).collect();
            let mut out = vec![false; n];
            let mut last = None;
            for k in 0..n {
                if raw[k] {
                    last = Some(k);
                }
                out[k] = last.is_some_and(|l| k - l <= half);
            }
            let mut next = None;
            for k in (0..n).rev() {
                if raw[k] {
                    next = Some(k);
                }
                out[k] |= next.is_some_and(|x| x - k <= half);
            }
            out
        };
        // a reversal anywhere in the window: the smoothed sign is not the sign of the smoothed
        // velocity there
        let slow_near: Vec<bool> = {
            let slow: Vec<bool> = qd[j].iter().map(|v| v.is_nan() || v.abs() < MOVING_RAD_S).collect();
            let mut out = vec![false; n];
            let mut last: Option<usize> = None;
            for k in 0..n {
                if slow[k] {
                    last = Some(k);
                }
                out[k] = last.is_some_and(|l| k - l <= half);
            }
            let mut next: Option<usize> = None;
            for k in (0..n).rev() {
                if slow[k] {
                    next = Some(k);
                }
                out[k] |= next.is_some_and(|x| x - k <= half);
            }
            out
        };
        let rows: Vec<usize> =
            (0..n).filter(|&k| !rigid[j][k].is_nan() && !clamped[k] && !slow_near[k]).collect();
        if rows.len() < 50 {
            return Err(bad(format!(
                "joint {} moves faster than {MOVING_RAD_S} rad/s (unclamped) in only {} samples: nothing to fit",
                j + 1,
                rows.len()
            )));
        }
        // y = K·u − J·q̈ − b·q̇ − τc·sgn(q̇)
        let x = |k: usize| Vector4::new(u[j][k], -qdd_fit[j][k], -qd_fit[j][k], -qd_fit[j][k].signum());
        let y = |k: usize| rigid[j][k];
        let mut w = vec![1.0; rows.len()];
        let mut theta = Vector4::zeros();
        let mut rms = 0.0;
        for _ in 0..8 {
            let mut a = Matrix4::zeros();
            let mut b = Vector4::zeros();
            for (i, &k) in rows.iter().enumerate() {
                let xk = x(k);
                a += w[i] * xk * xk.transpose();
                b += w[i] * xk * y(k);
            }
            theta = a.lu().solve(&b).ok_or_else(|| {
                bad(format!(
                    "joint {}: the log does not excite the drive and friction enough to separate them",
                    j + 1
                ))
            })?;
            let r: Vec<f64> = rows.iter().map(|&k| y(k) - x(k).dot(&theta)).collect();
            rms = (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt();
            // Huber weights at 1.5× the median absolute residual
            let mut abs: Vec<f64> = r.iter().map(|v| v.abs()).collect();
            abs.sort_by(f64::total_cmp);
            let c = 1.5 * abs[abs.len() / 2].max(1e-12) / 0.6745;
            w = r.iter().map(|v| if v.abs() <= c { 1.0 } else { c / v.abs() }).collect();
        }
        let (k_gain, rotor, viscous, coulomb) = (theta[0], theta[1], theta[2], theta[3]);
        let estimates =
            breakaway_events(arm, j, log, [&qa, &qda, &qdda], MovingFit { k_gain, rotor, viscous, coulomb });
        // a robust statistic over the events: the median
        let breakaway = median(&estimates).map(|s| s.max(coulomb));
        joints[j] = Some(JointIdent {
            torque_per_unit_nm: k_gain,
            rotor_inertia_kg_m2: rotor,
            viscous_nm_s_rad: viscous,
            coulomb_nm: coulomb,
            breakaway_nm: breakaway,
            samples: rows.len(),
            slips: estimates.len(),
            rms_residual_nm: rms,
        });
    }
    let [Some(a), Some(b)] = joints else { unreachable!("both joints are fitted above") };
    Ok(Identified { joints: [a, b] })
}

/// The moving model of one joint as [`identify`] fitted it.
#[derive(Clone, Copy, Debug)]
struct MovingFit {
    k_gain: f64,
    rotor: f64,
    viscous: f64,
    coulomb: f64,
}

/// The median of `v` (`None` when empty).
fn median(v: &[f64]) -> Option<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    match s.len() {
        0 => None,
        l if l % 2 == 1 => Some(s[m]),
        _ => Some(0.5 * (s[m - 1] + s[m])),
    }
}

/// The breakaway torque of joint `j` at each slip out of a stuck phase of the log (see the
/// module doc): the moment it broke free is fitted to the measured departure with the plant's
/// friction law, and the logged net torque on the joint at that moment is one estimate.
fn breakaway_events(
    arm: &Arm,
    j: usize,
    log: &IdentLog,
    [q, qd, qdd]: [&[Vec<f64>; 2]; 3],
    fit: MovingFit,
) -> Vec<f64> {
    let meas = &log.q_meas_rad[j];
    let n = meas.len();
    let h = (log.t_s[n - 1] - log.t_s[0]) / (n - 1) as f64;
    let res = stuck_window_counts(meas);
    let stuck = stuck_flags(meas, res, (STUCK_HALF_WINDOW_S / h).round() as usize);
    let min_len = (0.04 / h).round() as usize;
    let back = (ONSET_SEARCH_S / h).round() as usize;
    let ahead = (SLIP_WINDOW_S / h).round() as usize;
    // the other joint stands still where its own readings say it is stuck: its smoothed
    // acceleration there is the encoder's noise through a second derivative, not a reaction
    let other_meas = &log.q_meas_rad[1 - j];
    let other_stuck =
        stuck_flags(other_meas, stuck_window_counts(other_meas), (STUCK_HALF_WINDOW_S / h).round() as usize);
    // what the other joint's motion asks of joint j while j itself stands still, and j's inertia
    let other = |i: usize| -> (f64, f64) {
        let pos = JointPos::new(q[0][i], q[1][i]);
        let (v, a) = if other_stuck[i] {
            (Vector2::zeros(), Vector2::zeros())
        } else if j == 0 {
            (Vector2::new(0.0, qd[1][i]), Vector2::new(0.0, qdd[1][i]))
        } else {
            (Vector2::new(qd[0][i], 0.0), Vector2::new(qdd[0][i], 0.0))
        };
        (arm.inverse_dynamics(pos, v, a)[j], arm.mass_matrix(pos)[(j, j)] + fit.rotor)
    };
    let mut estimates = Vec::new();
    let mut k = 0;
    while k < n {
        if !stuck[k] {
            k += 1;
            continue;
        }
        let s = k;
        while k < n && stuck[k] {
            k += 1;
        }
        let e = k;
        if e - s < min_len || e >= n {
            continue;
        }
        // where the joint rests: the mean reading (the noise dithers the encoder)
        let rest = meas[s..e].iter().sum::<f64>() / (e - s) as f64;
        // the slip: the first reading after the phase's middle 1.5 counts away from the rest
        let Some(slip) = ((s + e) / 2..n).find(|&i| (meas[i] - rest).abs() > 1.5 * res) else {
            continue;
        };
        let dir = (meas[slip] - rest).signum();
        let lo = s.max(slip.saturating_sub(back));
        let mut hi = (slip + ahead).min(n - 1);
        if let Some(far) = (slip..=hi).find(|&i| (meas[i] - rest).abs() > SLIP_COUNTS * res) {
            hi = far;
        }
        if (lo..=hi).any(|i| q[0][i].is_nan()) {
            continue;
        }
        let terms: Vec<(f64, f64)> = (lo..=hi).map(other).collect();
        // the moment `tb` the joint broke free, and the breakaway with it: the logged torque on
        // the joint at `tb` (the friction held everything below it until then). Each candidate
        // is judged by how well the plant's own friction law, started at rest at `tb`, explains
        // the measured departure: the breakaway holds the joint until its velocity passes the
        // at-rest threshold, the Coulomb torque and the viscous term act after that
        let net_at = |i: usize| fit.k_gain * log.command[j][i] - terms[i - lo].0;
        let mut best = (f64::INFINITY, slip);
        for tb in lo..=slip {
            let breakaway = net_at(tb) * dir;
            if breakaway.is_nan() || breakaway <= 0.0 {
                continue;
            }
            let (mut v, mut d) = (0.0f64, 0.0f64);
            let mut sse: f64 = (lo..=tb).map(|i| (meas[i] - rest).powi(2)).sum();
            for i in tb..hi {
                let (_, inertia) = terms[i - lo];
                let net = net_at(i);
                if v.abs() <= STICK_VELOCITY_RAD_S {
                    // held by up to the breakaway: moves only by what exceeds it
                    let excess = net * dir - breakaway;
                    v = if excess > 0.0 { v + dir * excess / inertia * h } else { 0.0 };
                } else {
                    v += (net - dir * fit.coulomb - fit.viscous * v) / inertia * h;
                    if v * dir < 0.0 {
                        v = 0.0;
                    }
                }
                d += v * h;
                sse += (meas[i + 1] - rest - d).powi(2);
                if sse >= best.0 {
                    break;
                }
            }
            if sse < best.0 {
                best = (sse, tb);
            }
        }
        let tb = best.1;
        // a break at either end of the search, or a departure the model does not follow to
        // within a count (RMS), is not a clean slip from rest: left out
        let rms = (best.0 / (hi - lo + 1) as f64).sqrt();
        if tb == lo || tb == slip || rms > res {
            continue;
        }
        let net = net_at(tb) * dir;
        if net.is_finite() && net > 0.0 {
            estimates.push(net);
        }
    }
    estimates
}

/// The encoder's count from the data: the smallest non-zero step between consecutive readings.
fn stuck_window_counts(q: &[f64]) -> f64 {
    let step = q.windows(2).map(|w| (w[1] - w[0]).abs()).filter(|d| *d > 1e-12).fold(f64::INFINITY, f64::min);
    if step.is_finite() { step } else { 1e-4 }
}

/// `stuck[k]`: the reading stays within two counts over `k ± half`.
fn stuck_flags(q: &[f64], count: f64, half: usize) -> Vec<bool> {
    let n = q.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(half), (k + half).min(n - 1));
            let (lo, hi) =
                q[a..=b].iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
            hi - lo <= 2.0 * count * (1.0 + 1e-9)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A log generated from the model itself (no plant, no noise): the fit is exact up to the
    /// smoothing's bias.
    #[test]
    fn recovers_the_model_it_was_generated_from() {
        let arm = Arm::lab();
        let (k, jr, b, c) = ([1.0, 1.33], [0.02, 0.01], [0.37, 0.41], [0.45, 0.052]);
        let h = 0.001;
        let mut log = IdentLog::default();
        for i in 0..8000 {
            let t = i as f64 * h;
            let q = [
                0.8 * (1.3 * t).sin() + 0.3 * (3.1 * t).sin(),
                1.1 * (0.9 * t + 0.5).sin() + 0.2 * (4.3 * t).cos(),
            ];
            let qd = [
                0.8 * 1.3 * (1.3 * t).cos() + 0.3 * 3.1 * (3.1 * t).cos(),
                1.1 * 0.9 * (0.9 * t + 0.5).cos() - 0.2 * 4.3 * (4.3 * t).sin(),
            ];
            let qdd = [
                -0.8 * 1.69 * (1.3 * t).sin() - 0.3 * 9.61 * (3.1 * t).sin(),
                -1.1 * 0.81 * (0.9 * t + 0.5).sin() - 0.2 * 18.49 * (4.3 * t).cos(),
            ];
            let tau = arm.inverse_dynamics(
                JointPos::new(q[0], q[1]),
                Vector2::new(qd[0], qd[1]),
                Vector2::new(qdd[0], qdd[1]),
            );
            log.t_s.push(t);
            for j in 0..2 {
                let total = tau[j] + jr[j] * qdd[j] + b[j] * qd[j] + c[j] * qd[j].signum();
                log.q_meas_rad[j].push(q[j]);
                log.command[j].push(total / k[j]);
            }
        }
        let id = identify(&arm, &log).unwrap();
        for j in 0..2 {
            let g = id.joints[j];
            let got = [g.torque_per_unit_nm, g.rotor_inertia_kg_m2, g.viscous_nm_s_rad, g.coulomb_nm];
            let want = [k[j], jr[j], b[j], c[j]];
            // the rotor inertia is a few percent of the joint's inertia: the smoothing of the
            // rigid term (σ = 50 ms on motions up to 0.7 Hz) biases it by about 6 %
            for (i, (x, y)) in got.iter().zip(want).enumerate() {
                let tol = if i == 1 { 0.08 } else { 0.03 };
                assert!((x - y).abs() < tol * y, "joint {}: {got:?} vs {want:?}", j + 1);
            }
        }
    }
}
