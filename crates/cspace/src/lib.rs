//! Obstacles and the configuration space of a two-link planar arm: the scene's obstacles
//! validated into exact geometry, the thesis' workspace grid, and the bit-packed C-space grid the
//! planner searches, built with collision of the whole links (the thesis left that as future
//! work, SPEC §4), plus an exact checker that says which link hits which obstacle.
//!
//! Conventions (those of `twolink-kin`): workspace in metres in the base frame, joint angles in
//! radians; the C-space spans the joint limits (no wrap-around), row index `i` ↔ `q1`, column
//! `j` ↔ `q2`, cell `(i, j)` centred at `(lo1 + iΔ, lo2 + jΔ)`.
//!
//! Where to start: [`Obstacles::from_specs`] (validation), [`CSpace::build`] (the builders and the
//! certified bound, in `cspace.rs`), `sweep.rs` for the exact angular sweep,
//! [`Checker`] for the exact reference (the only user of parry), [`ExactSpace`] for the exact
//! checks from the scene alone (no grid).
//!
//! ```
//! use twolink_cspace::{CSpace, CSpaceSpec, ObstacleSpec, Obstacles};
//! use twolink_kin::{Arm, JointPos};
//!
//! let arm = Arm::sim();
//! let specs = vec![
//!     ObstacleSpec::Circle { name: Some("bottle".into()), center_m: [0.45, 0.10], radius_m: 0.04 },
//!     ObstacleSpec::JointBox { name: None, min_rad: [0.5, -0.5], max_rad: [1.0, 0.5] },
//! ];
//! let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
//! let params = CSpaceSpec::default().params().unwrap(); // 1°, full-link, certified
//! let cs = CSpace::build(&arm, &obstacles, &params).unwrap();
//! assert_eq!(cs.shape(), [351, 351]);
//! assert!(!cs.is_free(JointPos::new(0.7, 0.0)));        // inside the joint box
//! let q = JointPos::new(0.2, 0.0);                        // link 1 lies across the bottle
//! assert!(!cs.is_free(q));
//! assert_eq!(cs.explain(q)[0].to_string(), r#"link 1 hits obstacles[0] (circle "bottle")"#);
//! assert!(cs.free_fraction() > 0.5 && cs.free_fraction() < 1.0);
//! ```
#![warn(missing_docs)]

mod band;
mod collision;
mod cspace;
mod error;
mod exact;
mod fingerprint;
mod free;
mod geom;
mod grid;
mod image;
mod obstacle;
mod polygon;
mod spec;
mod sweep;
mod taught;
mod workspace;

pub use band::{BandResolver, MAX_SUBDIVISION};
pub use collision::{Checker, Contact, Part};
pub use cspace::{BAND_CLEARANCE_M, CERTIFIED_SLACK_M, CSpace, Growth, SegmentContact};
pub use error::{Error, ObstacleRef, Result};
pub use exact::{EXACT_EPS_M, JOINT_BOX_EPS_RAD, MAX_EVALS};
pub use free::ExactSpace;
pub use geom::ConvexPolygon;
pub use obstacle::{Geometry, Obstacle, Obstacles, Outline};
pub use spec::{
    BodyShape, CSpaceParams, CSpaceSpec, CollisionMode, ImageSpec, MAX_CELLS, MapMode, ObstacleSpec, Unknown,
};
pub use taught::{MIN_FLATNESS, circle_through};
pub use workspace::{CellState, THESIS_CELL_M, WorkspaceGrid};
