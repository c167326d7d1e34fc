//! The errors of `twolink-sim`: invalid plant or run parameters, and log-file failures.

use std::path::PathBuf;

use twolink_kin::param::{FieldOf, ParamError};

/// Everything that can go wrong in `twolink-sim`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is NaN, infinite or out of range, or a combination of parameters is invalid
    /// ([`ParamError::Invalid`]; `field` uses the scene-file name, e.g.
    /// `plant.friction.coulomb_nm[1]`): kin's [`ParamError`], the one vocabulary of bad
    /// parameters.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The start pose is not a valid configuration of the arm.
    #[error("start pose: {0}")]
    Start(#[from] twolink_kin::Error),
    /// A joint's controller could not be built from its parameters.
    #[error("joint{joint} controller: {source}")]
    Control {
        /// 1 or 2.
        joint: usize,
        /// The controller's error (it names the parameter).
        source: twolink_ctrl::Error,
    },
    /// Another `twolink-ctrl` error (e.g. a response with no step to measure).
    #[error(transparent)]
    Ctrl(#[from] twolink_ctrl::Error),
    /// The simulation diverged (a state became NaN or infinite).
    #[error("the simulation diverged at t = {t_s} s: {what} is not finite")]
    Diverged {
        /// Simulated time of the step that failed, seconds.
        t_s: f64,
        /// Which quantity became non-finite.
        what: &'static str,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The Foxglove SDK's MCAP writer failed.
    #[error("mcap log {path}: {source}")]
    Log {
        /// The file.
        path: PathBuf,
        /// The SDK's error.
        source: foxglove::FoxgloveError,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The field of an [`Error::Param`] (`e.field()`: `plant.step_s`).
impl FieldOf for Error {
    fn param_error(&self) -> Option<&ParamError> {
        if let Error::Param(p) = self { Some(p) } else { None }
    }
}
