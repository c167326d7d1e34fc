//! Validation of scalar parameters: the one set of checks every crate's scene tables use, so a
//! bad number reads the same everywhere. kin, ctrl and sim wrap a [`ParamError`] unchanged in
//! their `Error::Param` (`#[error(transparent)]`, `From`, so the `?` operator does it), and each
//! of their errors answers `field()` with the scene-file name it is about. A value that is wrong
//! only with the others ([`ParamError::Invalid`], `field: problem`) is one of them too.

/// A parameter that failed validation. `field` is the scene-file name of the value, e.g.
/// `plant.step_s` or `link_lengths_m[0]`.
/// Exhaustive on purpose: the two ways a single number is bad, and a value that is wrong with
/// the others (or missing when they need it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// NaN or infinite.
    #[error("{field} must be a finite number, got {value}")]
    NonFinite {
        /// The parameter, named as in the scene file.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// Outside its allowed range.
    #[error("{field} = {value} is out of range: {expected}")]
    OutOfRange {
        /// The parameter, named as in the scene file.
        field: String,
        /// The offending value.
        value: f64,
        /// What the value must satisfy, e.g. "must be positive".
        expected: &'static str,
    },
    /// Wrong together with other values, or absent when they need it:
    /// `trajectory.timing: "limits" needs profile = "quintic" …`.
    #[error("{field}: {problem}")]
    Invalid {
        /// The parameter, named as in the scene file.
        field: String,
        /// What is wrong, as a sentence fragment.
        problem: String,
    },
}

impl ParamError {
    /// The scene-file name of the value.
    ///
    /// ```
    /// assert_eq!(twolink_kin::param::finite("plant.step_s", f64::NAN).unwrap_err().field(), "plant.step_s");
    /// ```
    pub fn field(&self) -> &str {
        match self {
            ParamError::NonFinite { field, .. }
            | ParamError::OutOfRange { field, .. }
            | ParamError::Invalid { field, .. } => field,
        }
    }
}

/// An error that may be about one parameter: the one way to ask it for the field (`e.field()`),
/// for the crates whose errors wrap a [`ParamError`] (ctrl's, sim's).
///
/// # Examples
/// ```
/// use twolink_kin::param::{FieldOf, ParamError, finite};
/// struct Wrapped(ParamError);
/// impl FieldOf for Wrapped {
///     fn param_error(&self) -> Option<&ParamError> {
///         Some(&self.0)
///     }
/// }
/// let e = Wrapped(finite("control.p[1]", f64::NAN).unwrap_err());
/// assert_eq!(e.field(), Some("control.p[1]"));
/// ```
pub trait FieldOf {
    /// The [`ParamError`] inside, when the error is about one parameter.
    fn param_error(&self) -> Option<&ParamError>;

    /// The scene-file field the error is about, when it is about one.
    fn field(&self) -> Option<&str> {
        self.param_error().map(ParamError::field)
    }
}

/// `value` if it is finite.
///
/// # Errors
/// [`ParamError::NonFinite`] naming `field`.
///
/// # Examples
/// ```
/// use twolink_kin::param::finite;
/// assert_eq!(finite("x_m", 1.5), Ok(1.5));
/// assert_eq!(finite("x_m", f64::NAN).unwrap_err().to_string(), "x_m must be a finite number, got NaN");
/// ```
pub fn finite(field: impl Into<String>, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() { Ok(value) } else { Err(ParamError::NonFinite { field: field.into(), value }) }
}

/// `value` if it is finite and positive.
///
/// # Errors
/// [`ParamError::NonFinite`] or [`ParamError::OutOfRange`] naming `field`.
///
/// # Examples
/// ```
/// use twolink_kin::param::positive;
/// assert!(positive("radius_m", 0.1).is_ok());
/// assert_eq!(positive("radius_m", 0.0).unwrap_err().to_string(), "radius_m = 0 is out of range: must be positive");
/// ```
pub fn positive(field: impl Into<String>, value: f64) -> Result<f64, ParamError> {
    let field = field.into();
    if finite(field.as_str(), value)? > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::OutOfRange { field, value, expected: "must be positive" })
    }
}

/// `value` if it is finite and zero or positive.
///
/// # Errors
/// [`ParamError::NonFinite`] or [`ParamError::OutOfRange`] naming `field`.
///
/// # Examples
/// ```
/// use twolink_kin::param::non_negative;
/// assert!(non_negative("overhang_m", 0.0).is_ok());
/// assert!(non_negative("overhang_m", -0.01).is_err());
/// ```
pub fn non_negative(field: impl Into<String>, value: f64) -> Result<f64, ParamError> {
    let field = field.into();
    if finite(field.as_str(), value)? >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::OutOfRange { field, value, expected: "must be zero or positive" })
    }
}

/// `" = v"` for a number and nothing without one: the middle of a `field = v problem` message
/// (cspace's and prm's parameter errors).
///
/// ```
/// use twolink_kin::param::fmt_assigned;
/// assert_eq!(format!("neighbors{} must be at least 1", fmt_assigned(Some(0.0))), "neighbors = 0 must be at least 1");
/// assert_eq!(fmt_assigned(None), "");
/// ```
pub fn fmt_assigned(value: Option<f64>) -> String {
    match value {
        Some(v) => format!(" = {v}"),
        None => String::new(),
    }
}
