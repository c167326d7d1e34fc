//! Integration tests of `twolink-prm`: every returned path checked by the segment check and
//! densely by the exact geometry over random scenes; A* against the random walk and the grid
//! optimum; the build's semantics against brute-force nearest neighbours; the no-path reasons;
//! save/load and corrupt files; the thesis test of SPEC §5.
#![allow(clippy::unwrap_used)] // helpers outside #[test] functions

mod band;
mod build;
mod common;
mod given_paths;
mod queries;
mod random_scenes;
mod save_load;
mod thesis;
