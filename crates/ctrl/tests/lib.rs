//! Integration tests of `twolink-ctrl`: the thesis' appendix 8.5 numbers, closed forms (the
//! rest-to-rest quintic, the analytic second-order step response, the continuous PID), transfer
//! functions written out by hand for the discrete PID, and properties (proptest, fixed seeds).

mod common;
mod fuzz_found;
mod pid;
mod quintic;
mod scene_tables;
mod step_metrics;
mod timing;
mod torque;
