//! Integration tests of `twolink-sim` (one binary, as STYLE.md asks).

mod closed_loop;
mod mcap_log;
mod plant;
mod plant_vs_rk4;
mod spec;
