//! The way into the crates, as polars' `enter_polars`: every call into twolink goes through
//! [`enter`] (heavy calls: the GIL is released while Rust works, so other Python threads run)
//! or [`guard`] (calls of a few microseconds, where releasing the GIL would cost more than it
//! frees). Both catch a panic and turn it into a `TwolinkError` saying it is a bug, and map the
//! crates' errors through `errors.rs`, so nothing panics across the boundary.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::{PyResult, Python};

use crate::errors::{Error, Result};

/// Runs `f` without the GIL, catching panics and mapping errors. `f` may not touch Python
/// objects (the compiler checks: it must be `Send`); everything it needs is converted before.
pub fn enter<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce() -> Result<T> + Send,
    T: Send,
{
    py.detach(|| caught(f)).map_err(Into::into)
}

/// Runs `f` holding the GIL, catching panics and mapping errors.
pub fn guard<T>(f: impl FnOnce() -> Result<T>) -> PyResult<T> {
    caught(f).map_err(Into::into)
}

fn caught<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    // The closures only read their inputs and build new values: nothing they share can be left
    // half-modified by a panic, so asserting unwind safety is sound here.
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            Err(Error::Panic(msg))
        }
    }
}
