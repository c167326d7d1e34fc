//! The errors of the root library: a scene that cannot be read or is invalid (always with the
//! file, line and field), an output folder that cannot be written, and failures of a stage.

use std::path::PathBuf;

/// Everything that can go wrong in loading a scene or running the pipeline. Each message is
/// complete on one line (the underlying errors are part of it, not a separate source).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The scene file cannot be read.
    #[error("cannot read scene file {}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The scene is invalid: TOML syntax, an unknown or mistyped field, a bad value.
    /// Displays as `scene.toml:12:1: arm.link_lengths_m[1] = -0.4 is out of range: must be positive`.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Scene {
        /// The scene file (`<built-in default scene>` for the default).
        path: PathBuf,
        /// 1-based line of the offending key or value.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The field, dotted with indices (`obstacles[2].size_m[0]`); empty when unknown.
        field: String,
        /// What is wrong, naming the field.
        message: String,
    },
    /// The output folder cannot be created or written.
    #[error("cannot write to output folder {}: {error}", path.display())]
    OutputDir {
        /// The folder.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A file of the run cannot be written (after the output folder was usable).
    #[error("cannot write {}: {error}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A saved roadmap (`--roadmap`) cannot be used: unreadable, corrupt, another version, or
    /// built for another scene. The message (prm's) names the file.
    #[error("{error}")]
    Roadmap {
        /// The file.
        path: PathBuf,
        /// What prm said.
        error: twolink_prm::Error,
    },
    /// The roadmap cannot be saved as `roadmap.json`.
    #[error("cannot write {}: {error}", path.display())]
    SaveRoadmap {
        /// The file.
        path: PathBuf,
        /// What prm said.
        error: twolink_prm::Error,
    },
    /// The planner failed outside a query (not the user's input).
    #[error("roadmap: {error}")]
    Planner {
        /// What prm said.
        error: twolink_prm::Error,
    },
    /// A figure cannot be drawn.
    #[error("cannot draw {name}: {problem}")]
    Figure {
        /// The figure's file name.
        name: String,
        /// What the plotting backend said.
        problem: String,
    },
    /// The closed-loop simulation failed (diverged, bad log).
    #[error("query {query}: simulation failed: {error}")]
    Sim {
        /// The query's index.
        query: usize,
        /// The simulator's error.
        error: twolink_sim::Error,
    },
    /// A trajectory could not be built.
    #[error("query {query}: trajectory: {error}")]
    Trajectory {
        /// The query's index.
        query: usize,
        /// The trajectory's error.
        error: twolink_ctrl::Error,
    },
    /// A logged run or a `control.toml` cannot be used (`plan identify`, `step_test` gains): the
    /// message names the file and what is wrong.
    #[error("{}: {problem}", path.display())]
    Log {
        /// The file.
        path: PathBuf,
        /// Why.
        problem: String,
    },
    /// A control run (tuning, step test) failed.
    #[error("control: {error}")]
    Control {
        /// The simulator's error.
        error: twolink_sim::Error,
    },
}

impl Error {
    /// True when the error is the user's input (the scene, its files, the output folder, a
    /// roadmap file): the `plan` binary exits with code 2 for these.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Error::Read { .. }
                | Error::Scene { .. }
                | Error::OutputDir { .. }
                | Error::Roadmap { .. }
                | Error::Log { .. }
        )
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
