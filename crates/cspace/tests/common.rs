//! Helpers shared by the test modules.

use std::path::{Path, PathBuf};
use twolink_cspace::{CSpaceParams, CollisionMode};

pub(crate) fn here() -> &'static Path {
    Path::new(".")
}

pub(crate) fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

pub(crate) fn params(
    collision: CollisionMode,
    certified: bool,
    resolution_deg: f64,
    margin_m: f64,
) -> CSpaceParams {
    CSpaceParams {
        resolution_rad: resolution_deg.to_radians(),
        collision,
        certified,
        margin_m,
        ..Default::default()
    }
}
