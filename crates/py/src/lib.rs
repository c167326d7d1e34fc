//! The Python binding of twolink (`import twolink`), built by maturin as the extension module
//! `twolink._twolink` (abi3, CPython ≥ 3.9) of the mixed package in `python/twolink`.
//!
//! Thin wrappers only: each function converts its arguments (`convert.rs`: numpy arrays, lists,
//! numbers, names, checked for type, shape and finiteness), calls the twolink crates, and
//! converts the answer back (owned numpy arrays, dicts). No algorithm lives here. Every call goes
//! through `entry.rs` (heavy ones release the GIL; panics and errors are caught there) and every
//! error becomes a Python exception in one place (`errors.rs`).
//!
//! | Python | Rust |
//! |---|---|
//! | `Arm` (`arm.rs`) | `twolink_kin::Arm`: presets, FK, IK, Jacobian, dynamics |
//! | `Obstacle` (`obstacle.rs`) | `twolink_cspace::ObstacleSpec` |
//! | `Scene` (`scene.rs`) | `twolink::Scene`: scene files, or built in code |
//! | `CSpace` (`cspace.rs`) | `twolink_cspace::CSpace`: the grid, segment check, exact checker |
//! | `Roadmap`, `Path`, `plan_grid`, `check_path` (`roadmap.rs`) | `twolink_prm` |
//! | `Trajectory` (`trajectory.rs`) | `twolink_ctrl::Trajectory` and its table |
//! | `Pid`, `step_metrics` (`control.rs`) | `twolink_ctrl::Pid`, `StepMetrics` |
//! | `simulate` (`sim.rs`) | `twolink_sim::run` and `McapLog` |
//! | `plan` (`plan.rs`) | `twolink::plan`, the `plan` binary's pipeline |
//! | `step_test`, `identify`, `tune` (`tune.rs`) | `twolink_sim::step_test`, `twolink::control` (identification, tuning) |
#![warn(missing_docs)]

use pyo3::prelude::*;

mod arm;
mod control;
mod convert;
mod cspace;
mod entry;
mod errors;
mod obstacle;
mod plan;
mod roadmap;
mod scene;
mod sim;
mod trajectory;
mod tune;

/// The extension module `twolink._twolink`; `twolink/__init__.py` re-exports it.
#[pymodule]
fn _twolink(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<arm::Arm>()?;
    m.add_class::<obstacle::Obstacle>()?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<cspace::CSpace>()?;
    m.add_class::<roadmap::Roadmap>()?;
    m.add_class::<roadmap::Path>()?;
    m.add_class::<trajectory::Trajectory>()?;
    m.add_class::<control::Pid>()?;
    m.add_function(wrap_pyfunction!(roadmap::plan_grid, m)?)?;
    m.add_function(wrap_pyfunction!(roadmap::plan_query, m)?)?;
    m.add_function(wrap_pyfunction!(roadmap::check_path, m)?)?;
    m.add_function(wrap_pyfunction!(control::step_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(tune::step_test, m)?)?;
    m.add_function(wrap_pyfunction!(tune::identify, m)?)?;
    m.add_function(wrap_pyfunction!(tune::tune, m)?)?;
    Ok(())
}
