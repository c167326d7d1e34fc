//! The errors of `twolink-cspace`: invalid obstacles (each naming the obstacle and the field),
//! invalid C-space parameters, unreadable occupancy images, and arm errors passed through.

use std::fmt;
use std::path::PathBuf;

/// Which obstacle an error is about: its index in the scene's `[[obstacles]]` list, its kind and,
/// when given, its name. Displays as `obstacles[2] (rect "shelf")`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObstacleRef {
    /// Position in the obstacle list, from 0.
    pub index: usize,
    /// The scene-file `kind` (`"circle"`, `"rect"`, ...).
    pub kind: &'static str,
    /// The optional `name` of the obstacle.
    pub name: Option<String>,
}

impl fmt::Display for ObstacleRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.name {
            Some(name) => write!(f, "obstacles[{}] ({} {:?})", self.index, self.kind, name),
            None => write!(f, "obstacles[{}] ({})", self.index, self.kind),
        }
    }
}

/// Everything that can go wrong in `twolink-cspace`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An obstacle has a bad field: `obstacles[2] (rect "shelf"): size_m[0] = -0.1 must be positive`.
    #[error("{obstacle}: {field}{} {problem}", twolink_kin::param::fmt_assigned(*value))]
    Obstacle {
        /// The obstacle.
        obstacle: ObstacleRef,
        /// The field, named as in the scene file (`size_m[0]`, `vertices_m[3]`, `joints_rad`).
        field: String,
        /// The offending number, when the problem is about one number.
        value: Option<f64>,
        /// What is wrong, e.g. "must be positive", "must be a finite number".
        problem: String,
    },
    /// An occupancy image or its map YAML file cannot be read or decoded.
    #[error("{obstacle}: cannot read {}: {problem}", path.display())]
    Image {
        /// The obstacle.
        obstacle: ObstacleRef,
        /// The file.
        path: PathBuf,
        /// What went wrong.
        problem: String,
    },
    /// A `[cspace]` parameter is bad: `cspace.resolution_deg = -1 must be positive`.
    #[error("cspace.{field}{} {problem}", twolink_kin::param::fmt_assigned(*value))]
    Param {
        /// The field of the `[cspace]` table.
        field: &'static str,
        /// The offending number, if any.
        value: Option<f64>,
        /// What is wrong.
        problem: String,
    },
    /// An error of the arm model (FK/IK, limits).
    #[error(transparent)]
    Kin(#[from] twolink_kin::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// The scene-file field the error is about, when it is about one (`obstacles[2].size_m[0]`,
    /// `obstacles[0].image`, `cspace.resolution_deg`).
    pub fn field(&self) -> Option<String> {
        match self {
            Error::Obstacle { obstacle, field, .. } => Some(format!("obstacles[{}].{field}", obstacle.index)),
            Error::Image { obstacle, .. } => Some(format!("obstacles[{}].image", obstacle.index)),
            Error::Param { field, .. } => Some(format!("cspace.{field}")),
            // a kin error's field is the arm's, not the table's
            Error::Kin(_) => None,
        }
    }
}

impl ObstacleRef {
    /// An [`Error::Obstacle`] about one number of this obstacle.
    pub(crate) fn bad_value(
        &self,
        field: impl Into<String>,
        value: f64,
        problem: impl Into<String>,
    ) -> Error {
        Error::Obstacle {
            obstacle: self.clone(),
            field: field.into(),
            value: Some(value),
            problem: problem.into(),
        }
    }

    /// An [`Error::Obstacle`] about a field as a whole.
    pub(crate) fn bad_field(&self, field: impl Into<String>, problem: impl Into<String>) -> Error {
        Error::Obstacle { obstacle: self.clone(), field: field.into(), value: None, problem: problem.into() }
    }

    /// Checks that a number is finite.
    pub(crate) fn finite(&self, field: impl Into<String>, value: f64) -> Result<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.bad_value(field, value, "must be a finite number"))
        }
    }

    /// Checks that a number is finite and positive.
    pub(crate) fn positive(&self, field: impl Into<String>, value: f64) -> Result<f64> {
        let field = field.into();
        let v = self.finite(field.clone(), value)?;
        if v > 0.0 { Ok(v) } else { Err(self.bad_value(field, v, "must be positive")) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obstacle_error_reads_like_the_brief() {
        let r = ObstacleRef { index: 2, kind: "rect", name: Some("shelf".into()) };
        let e = r.positive("size_m[0]", -0.1).unwrap_err();
        assert_eq!(e.to_string(), r#"obstacles[2] (rect "shelf"): size_m[0] = -0.1 must be positive"#);
        let r = ObstacleRef { index: 0, kind: "circle", name: None };
        let e = r.finite("radius_m", f64::NAN).unwrap_err();
        assert_eq!(e.to_string(), "obstacles[0] (circle): radius_m = NaN must be a finite number");
    }
}
