//! The physics plant of the two-link arm, closed-loop runs and MCAP logs.
#![warn(missing_docs)]

mod error;
pub mod foxglove;
mod log;
mod params;
mod plant;
mod record;
mod rk4;
mod run;

pub use error::{Error, Result};
pub use log::{LogCompression, LogOptions, LogSummary, McapLog, TOPICS, time_ns};
pub use params::{Drive, Encoder, Friction, Noise, PlantParams};
pub use plant::{Actuation, Plant, PlantState};
pub use record::{COLUMNS, Run, RunSample, TrackingErrors};
pub use rk4::{integrate_rk4, rk4_step};
pub use run::{JointControl, Reference, RunOptions, run};
mod spec;
pub use spec::{DriveSpec, EncoderSpec, FrictionSpec, NoiseSpec, PlantPreset, PlantSpec};
