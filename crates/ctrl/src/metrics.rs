//! Step-response metrics of a sampled response (SPEC §6 compares overshoot and the 2 %/1 %
//! settling times with the lab measurements).
//!
//! Definitions. The step goes from `initial` to `target` at `times[0]`; every time reported is
//! measured from `times[0]`. The response is normalised, `z = (y − initial)/(target − initial)`,
//! so a negative step is measured like a positive one. Between samples the response is taken as
//! linear.
//! - **Overshoot** `100·max(0, max z − 1)` %: how far the response passes the target, as a
//!   percentage of the step; **peak time**: when `max z` occurs (only if it overshoots).
//! - **Rise time** (10–90 %): from the first time `z` reaches 0.1 to the first time it reaches
//!   0.9; `None` if it never reaches 0.9.
//! - **Settling time** in a band of `±ε` (2 % and 1 %): the earliest time after which
//!   `|z − 1| ≤ ε` for the rest of the record, i.e. `|y − target| ≤ ε·|target − initial|` (the band
//!   is a fraction of the step, centred on the target, not on the final value). `None` if the last
//!   sample is outside the band: the response never settles within the record. A response that
//!   never leaves the band settles at 0.
//! - **Steady-state error** `target − y_last`, in the signal's units.
//! - **IAE** `∫|target − y| dt` over the record (exact for the piecewise-linear response).

use crate::error::{Error, Result};

/// Metrics of one step response. See the module doc for the definitions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// The value before the step.
    pub initial: f64,
    /// The value asked for.
    pub target: f64,
    /// The last sample.
    pub final_value: f64,
    /// Overshoot, percent of the step (≥ 0).
    pub overshoot_pct: f64,
    /// Time of the overshoot peak, seconds after the step (`None` without overshoot).
    pub peak_time_s: Option<f64>,
    /// 10–90 % rise time, seconds (`None` if 90 % is never reached).
    pub rise_time_s: Option<f64>,
    /// Settling time into ±2 % of the step, seconds after the step (`None` if not settled).
    pub settling_time_2pct_s: Option<f64>,
    /// Settling time into ±1 % of the step, seconds after the step (`None` if not settled).
    pub settling_time_1pct_s: Option<f64>,
    /// `target − final_value`, the signal's units.
    pub steady_state_error: f64,
    /// Integral of the absolute error over the record, units·seconds.
    pub iae: f64,
}

impl StepMetrics {
    /// Measures a response sampled at `times` (seconds, strictly increasing; the step is at
    /// `times[0]`) with values `values`, stepping from `initial` to `target`.
    ///
    /// # Errors
    /// [`Error::BadResponse`] when the lengths differ, there are fewer than 2 samples, a time or
    /// value is not finite, time does not increase, or `target == initial`.
    ///
    /// # Examples
    /// ```
    /// use twolink_ctrl::StepMetrics;
    /// // a first-order response 1 − e^{−t}, sampled every 1 ms for 10 s, stepping down 2 → 1
    /// let t: Vec<f64> = (0..=10_000).map(|k| k as f64 * 1e-3).collect();
    /// let y: Vec<f64> = t.iter().map(|t| 2.0 - (1.0 - (-t).exp())).collect();
    /// let m = StepMetrics::from_response(&t, &y, 2.0, 1.0).unwrap();
    /// assert_eq!(m.overshoot_pct, 0.0);
    /// assert!((m.rise_time_s.unwrap() - 9f64.ln()).abs() < 1e-6); // ln 0.9/0.1
    /// assert!((m.settling_time_2pct_s.unwrap() - 50f64.ln()).abs() < 1e-6);
    /// ```
    pub fn from_response(times: &[f64], values: &[f64], initial: f64, target: f64) -> Result<Self> {
        let bad = |problem: String| Err(Error::BadResponse { problem });
        if times.len() != values.len() {
            return bad(format!("{} times but {} values", times.len(), values.len()));
        }
        if times.len() < 2 {
            return bad(format!("needs at least 2 samples, got {}", times.len()));
        }
        if !initial.is_finite() || !target.is_finite() {
            return bad(format!("initial = {initial} and target = {target} must be finite"));
        }
        if target == initial {
            return bad(format!("target = initial = {target}: there is no step to measure"));
        }
        if let Some(k) = (0..times.len()).find(|&k| !times[k].is_finite() || !values[k].is_finite()) {
            return bad(format!("sample {k} (t = {}, y = {}) is not finite", times[k], values[k]));
        }
        if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
            return bad(format!(
                "time does not increase at sample {k} ({} after {})",
                times[k],
                times[k - 1]
            ));
        }

        let t0 = times[0];
        let step = target - initial;
        let z = |k: usize| (values[k] - initial) / step;
        let n = times.len();

        // peak of the normalised response (first occurrence)
        let (k_max, z_max) = (0..n)
            .map(|k| (k, z(k)))
            .fold((0, f64::NEG_INFINITY), |best, (k, v)| if v > best.1 { (k, v) } else { best });
        let overshoot_pct = 100.0 * (z_max - 1.0).max(0.0);
        let peak_time_s = (z_max > 1.0).then(|| times[k_max] - t0);

        let rise_time_s = match (first_crossing(times, &z, 0.1), first_crossing(times, &z, 0.9)) {
            (Some(a), Some(b)) => Some(b - a),
            _ => None,
        };

        let iae = (1..n)
            .map(|k| {
                let (e0, e1) = (target - values[k - 1], target - values[k]);
                let dt = times[k] - times[k - 1];
                if e0 * e1 >= 0.0 {
                    0.5 * (e0.abs() + e1.abs()) * dt
                } else {
                    // the error crosses zero inside the interval: two triangles
                    0.5 * (e0 * e0 + e1 * e1) / (e0.abs() + e1.abs()) * dt
                }
            })
            .sum();

        Ok(Self {
            initial,
            target,
            final_value: values[n - 1],
            overshoot_pct,
            peak_time_s,
            rise_time_s,
            settling_time_2pct_s: settling(times, &z, 0.02),
            settling_time_1pct_s: settling(times, &z, 0.01),
            steady_state_error: target - values[n - 1],
            iae,
        })
    }

    /// The settling time into a band of `±band` (a fraction of the step, e.g. 0.05 for 5 %),
    /// seconds after the step, by the definition of the module doc.
    ///
    /// # Errors
    /// As [`StepMetrics::from_response`], and [`Error::BadResponse`] unless `band` is finite and
    /// positive.
    pub fn settling_time_s(
        times: &[f64],
        values: &[f64],
        initial: f64,
        target: f64,
        band: f64,
    ) -> Result<Option<f64>> {
        if !(band.is_finite() && band > 0.0) {
            return Err(Error::BadResponse { problem: format!("band = {band} must be positive") });
        }
        Self::from_response(times, values, initial, target)?;
        let step = target - initial;
        Ok(settling(times, &|k| (values[k] - initial) / step, band))
    }
}

/// The first time the normalised response reaches `level`, seconds after `times[0]`
/// (interpolated).
fn first_crossing(times: &[f64], z: &dyn Fn(usize) -> f64, level: f64) -> Option<f64> {
    if z(0) >= level {
        return Some(0.0);
    }
    (1..times.len()).find(|&k| z(k) >= level).map(|k| {
        let (za, zb) = (z(k - 1), z(k));
        let f = (level - za) / (zb - za);
        times[k - 1] + f * (times[k] - times[k - 1]) - times[0]
    })
}

/// Settling into `|z − 1| ≤ band` for the rest of the record, seconds after `times[0]`.
fn settling(times: &[f64], z: &dyn Fn(usize) -> f64, band: f64) -> Option<f64> {
    let n = times.len();
    let outside = |k: usize| (z(k) - 1.0).abs() > band;
    if outside(n - 1) {
        return None;
    }
    let Some(k_out) = (0..n).rev().find(|&k| outside(k)) else {
        return Some(0.0);
    };
    // the response enters the band for good between k_out and k_out + 1: interpolate where
    // |z − 1| falls to the band edge it crosses
    let (za, zb) = (z(k_out), z(k_out + 1));
    let edge = if za > 1.0 { 1.0 + band } else { 1.0 - band };
    let f = ((edge - za) / (zb - za)).clamp(0.0, 1.0);
    Some(times[k_out] + f * (times[k_out + 1] - times[k_out]) - times[0])
}
