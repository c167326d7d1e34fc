//! One joint's Simulink "PID Controller (2DOF)" in discrete time (SPEC §6).
//!
//! Parallel form with setpoint weights `b`, `c` and a first-order derivative filter `N`:
//!
//! ```text
//! u = sat( P·(b·r − y) + I·α_I(z)·(r − y) + D·N / (1 + N·α_F(z)) · (c·r − y) )
//! ```
//!
//! where `α(z)` is the discrete integrator chosen per branch ([`Discretization`], Simulink's
//! "Integrator method" and "Filter method"), with sample time `Ts`:
//!
//! | method | `α(z)` | one step, state `x`, input `w`, output `v` |
//! |---|---|---|
//! | forward Euler (Simulink's default) | `Ts/(z − 1)` | `v = x`; `x ← x + Ts·w` |
//! | backward Euler | `Ts·z/(z − 1)` | `v = x + Ts·w`; `x ← v` |
//! | trapezoidal (Tustin) | `(Ts/2)(z + 1)/(z − 1)` | `v = x + (Ts/2)·w`; `x ← v + (Ts/2)·w` |
//!
//! Both branches carry a state like Simulink's block: the integrator state (after the gain `I`,
//! so its value is the I term) and the filter state (the integrator inside the derivative
//! filter's feedback loop: `d = N·(D·(c·r − y) − filter)`). Their initial values are
//! [`PidParams::integrator_ic`] and [`PidParams::filter_ic`]; [`Pid::reset`] returns to them.
//!
//! The thesis' blocks were continuous-time; at the simulation's `Ts = 1 ms` with `N = 100`,
//! `N·Ts = 0.1`, so the forward-Euler filter pole sits at `z = 0.9` (continuous `e^{−0.1} ≈
//! 0.905`); trapezoidal is the closest to the continuous block. Forward Euler needs
//! `N·Ts < 2` to be stable, which [`Pid::new`] checks.
//!
//! Anti-windup ([`AntiWindup`]), when the sum `v = p + i + d` passes the output limits:
//! - `None`: the integrator keeps integrating `I·(r − y)`.
//! - `Clamping` (Simulink's "clamping", conditional integration): the integrator input is set to 0
//!   while the output is saturated and `I·(r − y)` has the sign of the excess `v − u`.
//! - `BackCalculation`: the integrator input is `I·(r − y) + Kb·(u − v)`.
//!
//! For backward Euler and trapezoidal the integrator output depends on this step's input, so the
//! saturation test and the back-calculation term are solved exactly for the step (no algebraic
//! loop is left and no extra delay is introduced).
//!
//! [`Pid::step`] is allocation-free and branch-light: a few multiplications per call.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use twolink_kin::param::{ParamError, finite, non_negative, positive};

/// The lab controllers' output saturation, ±3.14 drive units (the thesis' setting, ±10 V after
/// scaling; the number is the thesis', not π).
#[allow(clippy::approx_constant)]
pub const LAB_OUTPUT_LIMIT: f64 = 3.14;

/// A discrete integrator (Simulink's "Integrator method" / "Filter method").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Discretization {
    /// `Ts/(z − 1)`: the output is the state; the default of Simulink's discrete PID.
    #[default]
    ForwardEuler,
    /// `Ts·z/(z − 1)`.
    BackwardEuler,
    /// `(Ts/2)·(z + 1)/(z − 1)`, Tustin.
    Trapezoidal,
}

impl Discretization {
    /// `(g, h)` of the step `v = x + g·w`, `x ← v + h·w` (`g + h = Ts`).
    fn split(self, ts: f64) -> (f64, f64) {
        match self {
            Discretization::ForwardEuler => (0.0, ts),
            Discretization::BackwardEuler => (ts, 0.0),
            Discretization::Trapezoidal => (0.5 * ts, 0.5 * ts),
        }
    }
}

/// What the integrator does while the output saturates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AntiWindup {
    /// No protection (the thesis' blocks).
    #[default]
    None,
    /// Stop integrating while integrating would push further into saturation.
    Clamping,
    /// Feed `Kb·(u − v)` back into the integrator input.
    BackCalculation,
}

/// Gains and options of one joint's controller. Units: `u` is in the controller's output unit
/// (N·m for the `sim` preset, whose output drives the joint torque; drive units for the `lab`
/// preset, ±3.14 ↔ ±10 V), `r` and `y` in radians.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PidParams {
    /// Proportional gain `P`, output unit per radian.
    pub p: f64,
    /// Integral gain `I`, output unit per radian-second.
    pub i: f64,
    /// Derivative gain `D`, output unit per rad/s.
    pub d: f64,
    /// Derivative filter coefficient `N`, 1/s (typical 100).
    pub n: f64,
    /// Setpoint weight of the proportional branch (1 in both presets).
    pub b: f64,
    /// Setpoint weight of the derivative branch (1 in both presets).
    pub c: f64,
    /// Lower output limit (`f64::NEG_INFINITY` for none).
    pub output_min: f64,
    /// Upper output limit (`f64::INFINITY` for none).
    pub output_max: f64,
    /// Anti-windup method.
    pub anti_windup: AntiWindup,
    /// Back-calculation gain `Kb`, 1/s (Simulink's default 1); used by
    /// [`AntiWindup::BackCalculation`] only.
    pub kb: f64,
    /// Discretisation of the integrator.
    pub integrator_method: Discretization,
    /// Discretisation of the derivative filter.
    pub filter_method: Discretization,
    /// Initial (and reset) value of the integrator state, output units.
    pub integrator_ic: f64,
    /// Initial (and reset) value of the derivative filter's state, output units: the derivative
    /// term is `N·(D·(c·r − y) − filter)`, so with `filter_ic = D·(c·r₀ − y₀)` it starts at 0.
    pub filter_ic: f64,
}

impl Default for PidParams {
    /// Simulink's block defaults: `P = 1`, `I = 1`, `D = 0`, `N = 100`, `b = c = 1`, no
    /// saturation, no anti-windup, `Kb = 1`, forward Euler, zero initial conditions.
    fn default() -> Self {
        Self {
            p: 1.0,
            i: 1.0,
            d: 0.0,
            n: 100.0,
            b: 1.0,
            c: 1.0,
            output_min: f64::NEG_INFINITY,
            output_max: f64::INFINITY,
            anti_windup: AntiWindup::None,
            kb: 1.0,
            integrator_method: Discretization::ForwardEuler,
            filter_method: Discretization::ForwardEuler,
            integrator_ic: 0.0,
            filter_ic: 0.0,
        }
    }
}

impl PidParams {
    /// The thesis' simulation gains (figs. 6.7–6.8): joint 1 `P 20, I 0.7, D 25`, joint 2
    /// `P 20, I 3, D 2`; `N = 100`, `b = c = 1`, no output saturation. Output in N·m.
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    ///
    /// ```
    /// let p = twolink_ctrl::PidParams::sim(0);
    /// assert_eq!((p.p, p.i, p.d, p.n), (20.0, 0.7, 25.0, 100.0));
    /// ```
    pub fn sim(joint: usize) -> Self {
        let (p, i, d) = match joint {
            0 => (20.0, 0.7, 25.0),
            1 => (20.0, 3.0, 2.0),
            _ => panic!("joint index {joint} out of range (0 or 1)"),
        };
        Self { p, i, d, ..Self::default() }
    }

    /// The thesis' final lab gains (fig. 6.12, appendix 8.6.2): joint 1 `P 39.5, I 0.5, D 1.2`,
    /// joint 2 `P 9.5, I 1.8, D 0.2`; `N = 100`, `b = c = 1`, output saturated at ±3.14 (drive
    /// units, scaled to ±10 V outside the controller).
    ///
    /// # Panics
    /// If `joint` is not 0 or 1.
    pub fn lab(joint: usize) -> Self {
        let (p, i, d) = match joint {
            0 => (39.5, 0.5, 1.2),
            1 => (9.5, 1.8, 0.2),
            _ => panic!("joint index {joint} out of range (0 or 1)"),
        };
        Self { p, i, d, output_min: -LAB_OUTPUT_LIMIT, output_max: LAB_OUTPUT_LIMIT, ..Self::default() }
    }

    /// Checks every field for a controller stepping every `sample_time_s` (errors name the field
    /// as written here: `n`, `output_min`, …).
    ///
    /// # Errors
    /// As [`Pid::new`].
    pub fn validate(&self, sample_time_s: f64) -> Result<()> {
        self.check(sample_time_s, &|f| f.to_string())
    }

    /// Checks every field; `field(name)` turns a field name (`p`, `output_min`, …) into the name
    /// an error should carry.
    pub(crate) fn check(&self, sample_time_s: f64, field: &dyn Fn(&str) -> String) -> Result<()> {
        positive(field("sample_time_s"), sample_time_s)?;
        non_negative(field("p"), self.p)?;
        non_negative(field("i"), self.i)?;
        non_negative(field("d"), self.d)?;
        positive(field("n"), self.n)?;
        finite(field("b"), self.b)?;
        finite(field("c"), self.c)?;
        non_negative(field("kb"), self.kb)?;
        finite(field("integrator_ic"), self.integrator_ic)?;
        finite(field("filter_ic"), self.filter_ic)?;
        for (name, v) in [("output_min", self.output_min), ("output_max", self.output_max)] {
            if v.is_nan() {
                return Err(twolink_kin::param::ParamError::NonFinite { field: field(name), value: v }.into());
            }
        }
        if self.output_min >= self.output_max {
            return Err(Error::from(ParamError::Invalid {
                field: field("output_min"),
                problem: format!(
                    "lower output limit {} must be below the upper limit {}",
                    self.output_min, self.output_max
                ),
            }));
        }
        if self.d > 0.0 && self.filter_method == Discretization::ForwardEuler && self.n * sample_time_s >= 2.0
        {
            return Err(Error::from(ParamError::Invalid {
                field: field("n"),
                problem: format!(
                    "n = {} with sample_time_s = {sample_time_s}: the forward-Euler derivative filter is \
                     unstable unless n·sample_time_s < 2 (use a smaller n or another filter_method)",
                    self.n
                ),
            }));
        }
        Ok(())
    }
}

/// What one controller step produced. `u = sat(p + i + d)`: exactly `(p + d) + i` of the values
/// reported, clamped to the output limits.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PidOutput {
    /// The (saturated) controller output.
    pub u: f64,
    /// The proportional term `P·(b·r − y)`.
    pub p: f64,
    /// The integrator output used in this step.
    pub i: f64,
    /// The derivative (filter) output `N·(D·(c·r − y) − filter)`.
    pub d: f64,
    /// True when `(p + d) + i` was beyond an output limit (so `u` is the limit).
    pub saturated: bool,
}

/// The two states of a controller (output units).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PidState {
    /// The integrator's state `x`: the next step's I term is `x` (forward Euler), `x + Ts·w`
    /// (backward Euler) or `x + (Ts/2)·w` (trapezoidal), `w` being that step's integrator input.
    pub integrator: f64,
    /// The derivative filter's state.
    pub filter: f64,
}

/// One joint's discrete 2-DOF PID controller at a fixed sample time. Construct with [`Pid::new`].
///
/// ```
/// use twolink_ctrl::{Pid, PidParams};
/// // P only: u = P·(b·r − y)
/// let mut pid = Pid::new(PidParams { p: 2.0, i: 0.0, ..PidParams::default() }, 0.001).unwrap();
/// let out = pid.step(1.0, 0.25);
/// assert_eq!(out.u, 1.5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid {
    params: PidParams,
    sample_time_s: f64,
    // precomputed step constants
    g_i: f64,
    h_i: f64,
    g_f: f64,
    h_f: f64,
    /// `N / (1 + N·g_f)`
    n_eff: f64,
    state: PidState,
}

impl Pid {
    /// A controller with the given parameters stepping every `sample_time_s` seconds, its states
    /// at their initial conditions.
    ///
    /// # Errors
    /// [`Error::Param`] for a non-finite or negative gain, `N ≤ 0`,
    /// `sample_time_s ≤ 0`, a NaN limit; [`ParamError::Invalid`] for `output_min ≥ output_max` or an
    /// unstable forward-Euler filter (`D > 0` and `N·Ts ≥ 2`). Fields are named as in
    /// [`PidParams`] (`n`, `output_min`, …).
    pub fn new(params: PidParams, sample_time_s: f64) -> Result<Pid> {
        params.check(sample_time_s, &|f| f.to_string())?;
        Ok(Self::new_unchecked(params, sample_time_s))
    }

    pub(crate) fn new_unchecked(params: PidParams, sample_time_s: f64) -> Pid {
        let (g_i, h_i) = params.integrator_method.split(sample_time_s);
        let (g_f, h_f) = params.filter_method.split(sample_time_s);
        Pid {
            params,
            sample_time_s,
            g_i,
            h_i,
            g_f,
            h_f,
            n_eff: params.n / (1.0 + params.n * g_f),
            state: PidState { integrator: params.integrator_ic, filter: params.filter_ic },
        }
    }

    /// The parameters.
    pub fn params(&self) -> &PidParams {
        &self.params
    }

    /// The sample time, seconds.
    pub fn sample_time_s(&self) -> f64 {
        self.sample_time_s
    }

    /// The current states.
    pub fn state(&self) -> PidState {
        self.state
    }

    /// Overwrites the states (e.g. to start from a logged run, or bumpless transfer).
    pub fn set_state(&mut self, state: PidState) {
        self.state = state;
    }

    /// Resets both states to their initial conditions (Simulink's external reset).
    pub fn reset(&mut self) {
        self.state = PidState { integrator: self.params.integrator_ic, filter: self.params.filter_ic };
    }

    /// One sample: reference `r` and measurement `y` (radians) in, the output out; advances the
    /// states by one sample time. Inputs must be finite (a NaN poisons the states until
    /// [`Pid::reset`]).
    #[inline]
    pub fn step(&mut self, reference: f64, measured: f64) -> PidOutput {
        let k = &self.params;
        let (r, y) = (reference, measured);
        let (lo, hi) = (k.output_min, k.output_max);
        let x_i = self.state.integrator;
        let x_f = self.state.filter;

        let p = k.p * (k.b * r - y);
        // derivative filter: d = N·(D·e_d − (x_f + g_f·d))  ⇒  d = N_eff·(D·e_d − x_f)
        let d = self.n_eff * (k.d * (k.c * r - y) - x_f);
        let pd = p + d;

        let w_free = k.i * (r - y);
        // the sum of the terms as reported (not `pd + x_i + g_i·w_free`, which rounds differently
        // and could call an output beyond a limit unsaturated)
        let i_free = x_i + self.g_i * w_free;
        let v_free = pd + i_free;
        let (w, i, v) = if v_free > hi || v_free < lo {
            let limit = if v_free > hi { hi } else { lo };
            match k.anti_windup {
                AntiWindup::None => (w_free, i_free, v_free),
                AntiWindup::Clamping => {
                    if w_free * (v_free - limit) > 0.0 {
                        (0.0, x_i, pd + x_i)
                    } else {
                        (w_free, i_free, v_free)
                    }
                }
                AntiWindup::BackCalculation => {
                    // i = x + g·(w_free + Kb·(limit − pd − i)), solved for i
                    let g = self.g_i;
                    let i = (x_i + g * (w_free + k.kb * (limit - pd))) / (1.0 + g * k.kb);
                    let v = pd + i;
                    (w_free + k.kb * (limit - v), i, v)
                }
            }
        } else {
            (w_free, i_free, v_free)
        };
        let u = v.clamp(lo, hi);

        self.state.integrator = i + self.h_i * w;
        self.state.filter = x_f + (self.g_f + self.h_f) * d;
        PidOutput { u, p, i, d, saturated: v != u }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate() {
        for j in 0..2 {
            Pid::new(PidParams::sim(j), 0.001).unwrap();
            Pid::new(PidParams::lab(j), 0.001).unwrap();
        }
    }

    #[test]
    fn bad_params_name_the_field() {
        let e = Pid::new(PidParams { n: 0.0, ..PidParams::default() }, 0.001).unwrap_err();
        assert_eq!(e.to_string(), "n = 0 is out of range: must be positive");
        let e = Pid::new(PidParams::sim(0), -1.0).unwrap_err();
        assert_eq!(e.to_string(), "sample_time_s = -1 is out of range: must be positive");
        let e = Pid::new(PidParams { output_min: 1.0, output_max: 1.0, ..PidParams::default() }, 0.001)
            .unwrap_err();
        assert!(e.to_string().starts_with("output_min: lower output limit 1 must be below"), "{e}");
        let unstable = PidParams { d: 1.0, n: 100.0, ..PidParams::default() };
        assert!(matches!(
            Pid::new(unstable, 0.02),
            Err(Error::Param(twolink_kin::param::ParamError::Invalid { .. }))
        ));
        let tustin = PidParams { filter_method: Discretization::Trapezoidal, ..unstable };
        assert!(Pid::new(tustin, 0.02).is_ok());
    }

    #[test]
    fn reset_returns_to_initial_conditions() {
        let params = PidParams { integrator_ic: 0.3, filter_ic: -0.1, d: 1.0, ..PidParams::default() };
        let mut pid = Pid::new(params, 0.01).unwrap();
        let first = pid.step(1.0, 0.0);
        assert_eq!(first.i, 0.3);
        for _ in 0..10 {
            pid.step(1.0, 0.0);
        }
        assert_ne!(pid.state(), PidState { integrator: 0.3, filter: -0.1 });
        pid.reset();
        assert_eq!(pid.state(), PidState { integrator: 0.3, filter: -0.1 });
        assert_eq!(pid.step(1.0, 0.0), first);
    }
}
