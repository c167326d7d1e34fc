//! Helpers shared by the test modules.

use proptest::test_runner::{Config, RngSeed};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use twolink_ctrl::{Profile, Timing, TrajectorySpec};
use twolink_kin::JointPos;

pub(crate) fn config(cases: u32) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(5), failure_persistence: None, ..Config::default() }
}

/// The section 5 test path: start (3π/4, π/2), goal (−π/2, −π/2), via the roadmap cells
/// (85°, −135°) and (−137°, 146°) (SPEC prints them as (1.4835, −2.3562), (−2.3911, 2.5482)).
pub(crate) fn thesis_path() -> [JointPos; 4] {
    [
        JointPos::new(3.0 * FRAC_PI_4, FRAC_PI_2),
        JointPos::from_degrees(85.0, -135.0),
        JointPos::from_degrees(-137.0, 146.0),
        JointPos::new(-FRAC_PI_2, -FRAC_PI_2),
    ]
}

pub(crate) fn spec(profile: Profile, timing: Timing) -> TrajectorySpec {
    TrajectorySpec { profile, timing, ..TrajectorySpec::default() }
}

/// True when `x` rounds to `printed` at the printed precision (MATLAB `format short`: `2.3562`,
/// `-0.0010`, `-1.6742e-06`).
pub(crate) fn agrees_to_printed(x: f64, printed: &str) -> bool {
    let v: f64 = printed.parse().expect("a number");
    let (mantissa, exp) = match printed.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().expect("an exponent")),
        None => (printed, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let half_ulp = 0.5 * 10f64.powi(exp - decimals);
    (x - v).abs() <= half_ulp * (1.0 + 1e-9)
}
