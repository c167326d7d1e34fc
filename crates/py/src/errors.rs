//! The exception tree and the one conversion of twolink's errors into Python exceptions.
//!
//! ```text
//! Exception
//! └── TwolinkError                 every error of the twolink crates
//!     ├── SceneError               a scene file or a Scene built in code is invalid (.path, .line, .column, .field)
//!     ├── ParameterError           a parameter a crate rejects (a negative radius, nodes = 0, ...)
//!     ├── UnreachableError         no valid IK solution (outside the annulus, beyond the limits)
//!     └── NoPathError              no collision-free path (.reason: the sentence of summary.json)
//!         └── CollisionError       start, goal, a waypoint or a segment collides
//! ```
//!
//! Bad argument types, shapes and non-finite numbers are caught before any crate is called
//! (`convert.rs`) and raise `TypeError`/`ValueError`; files that do not exist raise
//! `FileNotFoundError` (and other I/O failures the matching `OSError`). A panic in Rust is a bug:
//! [`crate::entry`] catches it and raises `TwolinkError` saying so, never PyO3's
//! `PanicException` (a `BaseException`, which `except Exception` would miss).

use std::path::PathBuf;

use pyo3::exceptions::{
    PyException, PyFileExistsError, PyFileNotFoundError, PyIsADirectoryError, PyNotADirectoryError,
    PyOSError, PyPermissionError,
};
use pyo3::prelude::*;
use pyo3::{PyErr, Python, create_exception};
use twolink_prm::NoPath;

create_exception!(twolink, TwolinkError, PyException, "The base class of every error twolink raises.");
create_exception!(
    twolink,
    SceneError,
    TwolinkError,
    "A scene is invalid: its message names the file, line and field (attributes path, line, column, field)."
);
create_exception!(
    twolink,
    ParameterError,
    TwolinkError,
    "A parameter is out of range or inconsistent (the message names it)."
);
create_exception!(
    twolink,
    UnreachableError,
    TwolinkError,
    "A workspace point has no valid IK solution: outside the reachable annulus or beyond the joint limits."
);
create_exception!(
    twolink,
    NoPathError,
    TwolinkError,
    "No collision-free path was found; `reason` says why (the sentence plan's summary.json carries)."
);
create_exception!(
    twolink,
    CollisionError,
    NoPathError,
    "The start, the goal, a waypoint or a segment of a path is in collision (a NoPathError)."
);

/// Every failure a call into the crates can end in. Converted into a Python exception by the
/// one `From<Error> for PyErr` below.
#[derive(Debug)]
pub enum Error {
    /// The arm model (parameters, IK).
    Kin(twolink_kin::Error),
    /// Obstacles and the C-space.
    CSpace(twolink_cspace::Error),
    /// The planner outside a query (parameters, roadmap files).
    Prm(twolink_prm::Error),
    /// A query or path check with no collision-free answer.
    NoPath(NoPath),
    /// Trajectories, controllers, step metrics.
    Ctrl(twolink_ctrl::Error),
    /// The plant, the closed loop, the MCAP log.
    Sim(twolink_sim::Error),
    /// The scene and the pipeline.
    Plan(twolink::Error),
    /// A file of the binding's own (a roadmap to load) cannot be opened.
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A scene built in code is invalid (no file or line to point at, only the field).
    SceneInCode {
        /// The field, dotted with indices (`obstacles[1].radius_m`).
        field: String,
        /// What is wrong, naming the field.
        message: String,
    },
    /// A value the binding checks itself before calling a crate.
    Parameter(String),
    /// A panic caught at the boundary: a bug.
    Panic(String),
}

macro_rules! from_errors {
    ($($variant:ident($ty:ty)),* $(,)?) => {
        $(impl From<$ty> for Error {
            fn from(e: $ty) -> Self {
                Error::$variant(e)
            }
        })*
    };
}

from_errors!(
    Kin(twolink_kin::Error),
    CSpace(twolink_cspace::Error),
    Prm(twolink_prm::Error),
    NoPath(NoPath),
    Ctrl(twolink_ctrl::Error),
    Sim(twolink_sim::Error),
    Plan(twolink::Error),
);

/// `Result` with the binding's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The `OSError` subclass Python raises for this I/O error, with `errno`, `strerror` and
/// `filename` set as Python's own `open` sets them.
fn os_error(path: &std::path::Path, error: &std::io::Error) -> PyErr {
    use std::io::ErrorKind as K;
    let file = path.display().to_string();
    // Python's own wording: "No such file or directory", without Rust's " (os error 2)"
    let text = error.to_string();
    let strerror = match text.rfind(" (os error ") {
        Some(k) => text[..k].to_string(),
        None => text,
    };
    let args = (error.raw_os_error().unwrap_or(0), strerror, file);
    match error.kind() {
        K::NotFound => PyFileNotFoundError::new_err(args),
        K::PermissionDenied => PyPermissionError::new_err(args),
        K::AlreadyExists => PyFileExistsError::new_err(args),
        K::IsADirectory => PyIsADirectoryError::new_err(args),
        K::NotADirectory => PyNotADirectoryError::new_err(args),
        _ => PyOSError::new_err(args),
    }
}

fn kin_error(e: &twolink_kin::Error) -> PyErr {
    use twolink_kin::Error as K;
    match e {
        K::OutsideWorkspace { .. } | K::BeyondLimits { .. } => UnreachableError::new_err(e.to_string()),
        _ => ParameterError::new_err(e.to_string()),
    }
}

fn no_path_error(e: &NoPath) -> PyErr {
    let reason = e.to_string();
    let err = match e {
        NoPath::InCollision { .. } | NoPath::BlockedCell { .. } | NoPath::SegmentBlocked { .. } => {
            CollisionError::new_err(reason.clone())
        }
        _ => NoPathError::new_err(reason.clone()),
    };
    with_attrs(err, &[("reason", Attr::Str(reason))])
}

/// Sets attributes on the exception's value (best effort: an exception without them is still
/// the right exception).
fn with_attrs(err: PyErr, attrs: &[(&str, Attr)]) -> PyErr {
    Python::attach(|py| {
        let value = err.value(py);
        for (name, v) in attrs {
            let _ = match v {
                Attr::Str(s) => value.setattr(*name, s.as_str()),
                Attr::Int(i) => value.setattr(*name, *i),
                Attr::None => value.setattr(*name, py.None()),
            };
        }
    });
    err
}

/// An attribute value of an exception.
enum Attr {
    Str(String),
    Int(usize),
    None,
}

fn plan_error(e: &twolink::Error) -> PyErr {
    use twolink::Error as P;
    match e {
        P::Read { path, error } | P::OutputDir { path, error } | P::Write { path, error } => {
            os_error(path, error)
        }
        P::Scene { path, line, column, field, .. } => with_attrs(
            SceneError::new_err(e.to_string()),
            &[
                ("path", Attr::Str(path.display().to_string())),
                ("line", Attr::Int(*line)),
                ("column", Attr::Int(*column)),
                ("field", if field.is_empty() { Attr::None } else { Attr::Str(field.clone()) }),
            ],
        ),
        P::Trajectory { error: twolink_ctrl::Error::SampleBeyondLimits { .. }, .. } => {
            TwolinkError::new_err(e.to_string())
        }
        P::Trajectory { .. } => ParameterError::new_err(e.to_string()),
        _ => TwolinkError::new_err(e.to_string()),
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        match &e {
            Error::Kin(k) => kin_error(k),
            Error::CSpace(twolink_cspace::Error::Kin(k)) => kin_error(k),
            Error::CSpace(c) => ParameterError::new_err(c.to_string()),
            Error::Prm(twolink_prm::Error::Param { .. }) => ParameterError::new_err(e.to_string()),
            Error::Prm(twolink_prm::Error::Kin(k)) => kin_error(k),
            Error::Prm(_) => TwolinkError::new_err(e.to_string()),
            Error::NoPath(n) => no_path_error(n),
            Error::Ctrl(_) => ParameterError::new_err(e.to_string()),
            Error::Sim(twolink_sim::Error::Io { path, source }) => os_error(path, source),
            Error::Sim(
                twolink_sim::Error::Param(_)
                | twolink_sim::Error::Control { .. }
                | twolink_sim::Error::Ctrl(_),
            ) => ParameterError::new_err(e.to_string()),
            Error::Sim(twolink_sim::Error::Start(k)) => kin_error(k),
            Error::Sim(_) => TwolinkError::new_err(e.to_string()),
            Error::Plan(p) => plan_error(p),
            Error::Io { path, error } => os_error(path, error),
            Error::SceneInCode { field, message } => with_attrs(
                SceneError::new_err(message.clone()),
                &[
                    ("path", Attr::None),
                    ("line", Attr::None),
                    ("column", Attr::None),
                    ("field", if field.is_empty() { Attr::None } else { Attr::Str(field.clone()) }),
                ],
            ),
            Error::Parameter(m) => ParameterError::new_err(m.clone()),
            Error::Panic(m) => {
                TwolinkError::new_err(format!("internal error (a bug in twolink, please report it): {m}"))
            }
        }
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Kin(x) => x.fmt(f),
            Error::CSpace(x) => x.fmt(f),
            Error::Prm(x) => x.fmt(f),
            Error::NoPath(x) => x.fmt(f),
            Error::Ctrl(x) => x.fmt(f),
            Error::Sim(x) => x.fmt(f),
            Error::Plan(x) => x.fmt(f),
            Error::Io { path, error } => write!(f, "{}: {error}", path.display()),
            Error::SceneInCode { message, .. } => f.write_str(message),
            Error::Parameter(m) | Error::Panic(m) => f.write_str(m),
        }
    }
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TwolinkError", py.get_type::<TwolinkError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("UnreachableError", py.get_type::<UnreachableError>())?;
    m.add("NoPathError", py.get_type::<NoPathError>())?;
    m.add("CollisionError", py.get_type::<CollisionError>())?;
    Ok(())
}
