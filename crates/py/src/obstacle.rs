//! `twolink.Obstacle`: one `[[obstacles]]` entry of a scene (cspace's `ObstacleSpec`), built in
//! code. Workspace obstacles in metres in the arm's base frame, joint boxes in radians.
//!
//! Each constructor checks its numbers at once with cspace's own validation (a negative radius,
//! a self-intersecting polygon raise `ParameterError`); a taught circle needs the arm (its three
//! readings go through FK), so it is validated when a `Scene` is built with it.

use std::path::Path;

use pyo3::prelude::*;
use twolink_cspace::{Obstacle as CsObstacle, ObstacleSpec};
use twolink_kin::Arm as KinArm;

use crate::convert::{self, pair, pair_list, real, to_py};
use crate::entry::guard;
use crate::errors::Error;

/// An obstacle of a scene.
#[pyclass(frozen, module = "twolink", eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    pub(crate) spec: ObstacleSpec,
}

/// Validates a spec that does not depend on the arm; the message names the field as the scene
/// file does (`radius_m = -1 must be positive`).
fn checked(spec: ObstacleSpec) -> PyResult<Obstacle> {
    guard(|| match CsObstacle::from_spec(&KinArm::sim(), 0, &spec, Path::new(".")) {
        Ok(_) => Ok(()),
        Err(twolink_cspace::Error::Obstacle { field, value, problem, .. }) => {
            Err(Error::Parameter(match value {
                Some(v) => format!("{field} = {v} {problem}"),
                None => format!("{field} {problem}"),
            }))
        }
        Err(e) => Err(e.into()),
    })?;
    Ok(Obstacle { spec })
}

#[pymethods]
impl Obstacle {
    /// A disk: centre `[x, y]` and radius, metres.
    #[staticmethod]
    #[pyo3(signature = (center_m, radius_m, *, name = None))]
    fn circle(
        center_m: &Bound<'_, PyAny>,
        radius_m: &Bound<'_, PyAny>,
        name: Option<String>,
    ) -> PyResult<Obstacle> {
        checked(ObstacleSpec::Circle {
            name,
            center_m: pair(center_m, "center_m")?,
            radius_m: real(radius_m, "radius_m")?,
        })
    }

    /// A rectangle: centre and full size `[along x, along y]`, metres, rotated by `angle_deg`
    /// counter-clockwise about its centre.
    #[staticmethod]
    #[pyo3(signature = (center_m, size_m, *, angle_deg = None, name = None))]
    fn rect(
        center_m: &Bound<'_, PyAny>,
        size_m: &Bound<'_, PyAny>,
        angle_deg: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
    ) -> PyResult<Obstacle> {
        checked(ObstacleSpec::Rect {
            name,
            center_m: pair(center_m, "center_m")?,
            size_m: pair(size_m, "size_m")?,
            angle_deg: angle_deg.map(|a| real(a, "angle_deg")).transpose()?.unwrap_or(0.0),
        })
    }

    /// A simple polygon (convex or not), vertices `(n, 2)` in metres, counter-clockwise (a
    /// clockwise one is reversed).
    #[staticmethod]
    #[pyo3(signature = (vertices_m, *, name = None))]
    fn polygon(vertices_m: &Bound<'_, PyAny>, name: Option<String>) -> PyResult<Obstacle> {
        checked(ObstacleSpec::Polygon { name, vertices_m: pair_list(vertices_m, "vertices_m")? })
    }

    /// A cylinder taught by touching it with the tip at three points: three joint readings
    /// `(3, 2)` in radians, turned into a circle by the scene's arm.
    #[staticmethod]
    #[pyo3(signature = (joints_rad, *, name = None))]
    fn taught_circle(joints_rad: &Bound<'_, PyAny>, name: Option<String>) -> PyResult<Obstacle> {
        let joints = pair_list(joints_rad, "joints_rad")?;
        if joints.len() != 3 {
            return Err(convert::value_error(
                "joints_rad",
                "three joint readings (shape (3, 2))",
                format!("shape ({}, 2)", joints.len()),
            ));
        }
        Ok(Obstacle { spec: ObstacleSpec::TaughtCircle { name, joints_rad: joints } })
    }

    /// A box of joint space, `min_rad ≤ q ≤ max_rad` (radians).
    #[staticmethod]
    #[pyo3(signature = (min_rad, max_rad, *, name = None))]
    fn joint_box(
        min_rad: &Bound<'_, PyAny>,
        max_rad: &Bound<'_, PyAny>,
        name: Option<String>,
    ) -> PyResult<Obstacle> {
        checked(ObstacleSpec::JointBox {
            name,
            min_rad: pair(min_rad, "min_rad")?,
            max_rad: pair(max_rad, "max_rad")?,
        })
    }

    /// The scene-file `kind`: `"circle"`, `"rect"`, `"polygon"`, `"taught-circle"`, `"joint-box"`
    /// or `"image"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.spec.kind()
    }

    /// The optional name.
    #[getter]
    fn name(&self) -> Option<&str> {
        self.spec.name()
    }

    /// The obstacle as its `[[obstacles]]` table: a dict with `kind` and the fields.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.spec)
    }

    fn __repr__(&self) -> String {
        let fields = serde_json::to_value(&self.spec)
            .ok()
            .and_then(|v| v.as_object().cloned())
            .map(|o| {
                o.iter()
                    .filter(|(k, _)| k.as_str() != "kind")
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default();
        format!("Obstacle.{}({fields})", self.spec.kind().replace('-', "_"))
    }
}
