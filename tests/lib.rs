//! End-to-end tests of the `plan` binary and the root library: the committed scenes run and
//! their outputs are checked against independent computations (paths re-checked through
//! `cspace` from the written summary.json, the npy grid against a fresh C-space build, PNGs
//! decoded, MCAP logs read back), every bad-input case exits 2 with one snapshotted line and no
//! outputs, and the default scene places the bottle as the thesis did.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod bad_input;
mod cold;
mod common;
mod control;
mod runs;
mod scene;
mod serve;
