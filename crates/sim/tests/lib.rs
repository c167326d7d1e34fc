//! Integration tests of `twolink-sim` (one binary, as STYLE.md asks).
// helpers outside #[test] functions unwrap too: a failure there is a test failure
#![allow(clippy::unwrap_used)]

mod closed_loop;
mod control;
mod mcap_log;
mod plant;
mod plant_vs_rk4;
mod spec;
