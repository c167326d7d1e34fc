//! The errors of `twolink-prm`: invalid `[roadmap]`/`[search]` parameters and unreadable,
//! corrupt or mismatched roadmap files. A query that finds no path is not an error of this kind:
//! it answers with a [`crate::NoPath`] reason.

use std::path::PathBuf;

/// Everything that can go wrong in `twolink-prm` outside a query.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A `[roadmap]` or `[search]` parameter is bad: `roadmap.neighbors = 0 must be at least 1`.
    #[error("{field}{} {problem}", twolink_kin::param::fmt_assigned(*value))]
    Param {
        /// The field, with its table: `roadmap.neighbors`, `search.walks`, `roadmap.joint_weights[1]`.
        field: String,
        /// The offending number, when the problem is about one number.
        value: Option<f64>,
        /// What is wrong, e.g. "must be at least 1".
        problem: String,
    },
    /// A roadmap file cannot be written, read or parsed, or its content is inconsistent.
    #[error("roadmap file {}: {problem}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        problem: String,
    },
    /// A roadmap file was written by an unknown format version.
    #[error("roadmap file {}: format version {found} is not supported (this build reads version {supported})", path.display())]
    Version {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u64,
        /// The version this build reads and writes.
        supported: u64,
    },
    /// A roadmap (from a file or built earlier) belongs to a different scene than the C-space it
    /// is used with.
    #[error("roadmap{} was built for a different scene: {what}", fmt_path(path))]
    SceneMismatch {
        /// The file, when the roadmap came from one.
        path: Option<PathBuf>,
        /// What differs, e.g. "resolution 1° in the file, 0.5° here", or the fingerprints.
        what: String,
    },
    /// An error of the arm model (joint weights, limits).
    #[error(transparent)]
    Kin(#[from] twolink_kin::Error),
}

fn fmt_path(path: &Option<PathBuf>) -> String {
    match path {
        Some(p) => format!(" file {}", p.display()),
        None => String::new(),
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// The scene-file field the error is about, when it is about one (`roadmap.nodes`).
    pub fn field(&self) -> Option<String> {
        match self {
            Error::Param { field, .. } => Some(field.clone()),
            _ => None,
        }
    }

    /// An [`Error::Param`] about one number.
    pub(crate) fn param(field: impl Into<String>, value: f64, problem: impl Into<String>) -> Error {
        Error::Param { field: field.into(), value: Some(value), problem: problem.into() }
    }

    /// An [`Error::File`].
    pub(crate) fn file(path: &std::path::Path, problem: impl Into<String>) -> Error {
        Error::File { path: path.to_path_buf(), problem: problem.into() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_field() {
        let e = Error::param("roadmap.neighbors", 0.0, "must be at least 1");
        assert_eq!(e.to_string(), "roadmap.neighbors = 0 must be at least 1");
        let e = Error::SceneMismatch { path: Some("a.json".into()), what: "x".into() };
        assert_eq!(e.to_string(), "roadmap file a.json was built for a different scene: x");
        let e = Error::SceneMismatch { path: None, what: "x".into() };
        assert_eq!(e.to_string(), "roadmap was built for a different scene: x");
    }
}
