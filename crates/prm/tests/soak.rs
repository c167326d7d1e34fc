//! The soak test: thousands of random scenes and queries ([`scenario::Scenario::draw`] from a seeded
//! generator), every planner answer checked by [`audit::audit`] — every returned path densely
//! against the exact geometry, every "no path" reason against the grid planner and a flood fill.
//!
//! `soak_small` (a few dozen scenes) runs with the normal tests; the full run is ignored by
//! default (`docs/soak.md`):
//!
//! ```text
//! cargo test --release -p twolink-prm --test soak -- --ignored --nocapture
//! ```
//!
//! `TWOLINK_SOAK_SCENES` changes the number of scenes of the full run, `TWOLINK_SOAK_FIRST` the
//! first one. Scene `k` is drawn from
//! `ChaCha8Rng::seed_from_u64(SEED + k)`, so any one of them can be rerun alone.

#[path = "soak/audit.rs"]
mod audit;
#[path = "soak/scenario.rs"]
mod scenario;

use std::time::Instant;

use audit::{Tally, audit};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use scenario::{Options, Scenario};

/// Seed of scene 0.
const SEED: u64 = 0x50A4_0000;

fn soak(first: u64, scenes: u64, opts: &Options) -> Tally {
    let t0 = Instant::now();
    let mut tally = Tally::default();
    for k in first..first + scenes {
        let scenario = Scenario::draw(&mut ChaCha8Rng::seed_from_u64(SEED + k), opts);
        audit(&scenario, &mut tally, &format!("scene {k}"));
    }
    println!("{}\n{scenes} scenes in {:.1} s", tally.table(), t0.elapsed().as_secs_f64());
    for v in &tally.violations {
        println!("violation: {v}");
    }
    tally
}

#[test]
fn soak_small() {
    // to stay fast in debug builds: coarser dense checks than the full run's 0.1°, fewer
    // searches by tip length
    let t = soak(0, 20, &Options { dense_step_rad: 0.5f64.to_radians(), tip_cost: 0.1, ..Options::soak() });
    assert!(t.is_clean(), "{}", t.violations.join("\n"));
    assert!(t.paths_checked > 0 && t.dense_checks > 0);
}

#[test]
#[ignore = "minutes in release: cargo test --release -p twolink-prm --test soak -- --ignored --nocapture"]
fn soak_full() {
    let scenes = std::env::var("TWOLINK_SOAK_SCENES").ok().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let first = std::env::var("TWOLINK_SOAK_FIRST").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    let t = soak(first, scenes, &Options::soak());
    assert!(t.is_clean(), "{}", t.violations.join("\n"));
}
