//! The physics plant of the two-link arm, closed-loop runs and MCAP logs.
#![warn(missing_docs)]

mod error;
mod params;
mod plant;

pub use error::{Error, Result};
pub use params::{Drive, Encoder, Friction, Noise, PlantParams};
pub use plant::{Actuation, Plant, PlantState};
mod rk4;
pub use rk4::{integrate_rk4, rk4_step};
