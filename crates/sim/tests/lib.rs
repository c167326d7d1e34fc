//! Integration tests of `twolink-sim`.

mod plant_vs_rk4;
