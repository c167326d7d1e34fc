//! twolink: collision-free motion planning and control for two-joint planar (SCARA-like) arms.
//!
//! The root package ties the library crates together; today it re-exports them under one name.
//! The arm model, kinematics and dynamics live in [`kin`]; obstacles and the C-space in [`cspace`].

pub use twolink_cspace as cspace;
pub use twolink_ctrl as ctrl;
pub use twolink_kin as kin;
pub use twolink_prm as prm;
pub use twolink_sim as sim;
