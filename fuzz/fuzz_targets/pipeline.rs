//! Arbitrary small scenes and queries → C-space → roadmap → queries (A* and the random walk,
//! shortcut off and on) and the grid planner.
//!
//! The input is decoded by the soak test's scenario generator (`crates/prm/tests/soak/scenario.rs`,
//! included below with the checks of `audit.rs`), each decision taken from the fuzzer's bytes:
//! arm preset or a custom arm, up to six obstacles of every kind (circles, rectangles, polygons,
//! taught circles, joint boxes) with bounded finite values, a coarse grid (2°–10°), any collision
//! mode, certified or not, margin, link body, roadmap nodes/neighbours/connection/weights/draw
//! bound/seed, search settings and up to three queries with ends in free cells, near contact
//! (0.5–6 mm from an obstacle by the exact geometry, usually in a blocked cell), on cell centres,
//! cell boundaries, joint limits, at the start or beyond the limits.
//!
//! Checks (`audit`): no panic; every returned path's segments pass the exact continuous check
//! `CSpace::segment_free_exact` and a dense exact point check (0.25° steps), certified or not;
//! exactly free ends are never refused; every "no path" reason holds, and "no path exists" agrees
//! with `plan_grid` and an independent flood fill of the free and band cells (certified grids).
//! Any violation panics.
#![no_main]

#[path = "../../crates/prm/tests/soak/audit.rs"]
mod audit;
#[path = "../../crates/prm/tests/soak/scenario.rs"]
mod scenario;

use arbitrary::{Arbitrary, Unstructured};
use audit::Tally;
use libfuzzer_sys::fuzz_target;
use scenario::{Draw, Options, Scenario};

/// The fuzzer's bytes as a [`Draw`] source (an exhausted input gives zeros).
struct Bytes<'a, 'b>(&'b mut Unstructured<'a>);

impl Draw for Bytes<'_, '_> {
    fn unit(&mut self) -> f64 {
        f64::from(u16::arbitrary(self.0).unwrap_or(0)) / f64::from(u16::MAX)
    }
    fn below(&mut self, n: usize) -> usize {
        self.0.int_in_range(0..=n - 1).unwrap_or(0)
    }
    fn seed(&mut self) -> u64 {
        u64::arbitrary(self.0).unwrap_or(0)
    }
}

/// A scenario drawn from the bytes.
#[derive(Debug)]
struct Input(Scenario);

impl<'a> Arbitrary<'a> for Input {
    fn arbitrary(u: &mut Unstructured<'a>) -> arbitrary::Result<Self> {
        Ok(Input(Scenario::draw(&mut Bytes(u), &Options::fuzz())))
    }
}

fuzz_target!(|input: Input| {
    if std::env::var_os("TWOLINK_FUZZ_DEBUG").is_some() {
        eprintln!("{:#?}", input.0);
    }
    let mut tally = Tally::default();
    audit::audit(&input.0, &mut tally, "fuzz input");
    assert!(tally.is_clean(), "{}", tally.violations.join("\n"));
});
