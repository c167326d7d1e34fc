//! The way into the crates, as polars' `enter_polars`: every call into twolink goes through
//! [`enter`] (heavy calls) or [`guard`] (calls of a few microseconds, where a thread hop would
//! cost more than it frees). Both catch a panic and turn it into a `TwolinkError` saying it is a
//! bug, and map the crates' errors through `errors.rs`, so nothing panics across the boundary.
//!
//! A heavy call answers Ctrl-C. [`enter`] hands the work to a worker thread and waits for its
//! answer in slices of [`SLICE`] with the GIL released (so other Python threads run meanwhile);
//! between two slices it takes the GIL back for `PyErr_CheckSignals`. When that raises (Ctrl-C
//! in the main thread raises `KeyboardInterrupt`; a signal handler may raise anything), the call
//! returns the exception at once and **abandons the computation: it runs to completion on its
//! worker thread and its result is dropped** (the crates have no cancellation points). Until then
//! it keeps a core busy, and whatever it writes (`Roadmap.save`, `plan`, `tune(out_dir=...)`,
//! `simulate(mcap_path=...)`) is still written, after the exception. The work never touches
//! Python objects and owns what it reads (the compiler checks: `Send + 'static`; arguments are
//! converted, and shared crate values `Arc`-cloned, before the call), so an abandoned computation
//! shares nothing with the interpreter and nothing is left half-changed on the Python side. Only
//! the main thread runs signal handlers: a call from another Python thread is not interrupted.
//!
//! Workers are reused (a call takes an idle one, and a worker that finishes goes back to the
//! idle list, at most [`IDLE_KEPT`] of them): the hop costs a wake-up rather than a thread
//! spawn, and per-thread buffers (the grid planner's search scratch) survive from call to call.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

use pyo3::{PyErr, PyResult, Python};

use crate::errors::{Error, Result};

/// How long the caller waits without the GIL before it checks for signals: the most a Ctrl-C
/// waits, beyond taking the GIL back.
const SLICE: Duration = Duration::from_millis(20);

/// The most idle workers kept; a worker finishing when that many are idle ends.
const IDLE_KEPT: usize = 4;

/// A worker's stack: the size of a main thread's on Linux, where the work ran before it had a
/// thread of its own (Rust's default for spawned threads is 2 MiB).
const STACK_BYTES: usize = 8 << 20;

type Job = Box<dyn FnOnce() + Send + 'static>;

/// The idle workers, each the sender of its job channel, and the process they belong to.
struct Pool {
    pid: u32,
    idle: Vec<Sender<Job>>,
}

static POOL: Mutex<Pool> = Mutex::new(Pool { pid: 0, idle: Vec::new() });

fn pool() -> std::sync::MutexGuard<'static, Pool> {
    let mut pool = POOL.lock().unwrap_or_else(PoisonError::into_inner);
    let pid = std::process::id();
    if pool.pid != pid {
        // a fork (multiprocessing) copied the idle list but not its threads: a job sent there
        // would never be received. The senders are forgotten, not dropped: dropping one would
        // touch channel state that a thread of the parent may have held at the fork.
        std::mem::forget(std::mem::take(&mut pool.idle));
        pool.pid = pid;
    }
    pool
}

/// Runs `f` without the GIL on a worker thread, catching panics and mapping errors, and raises
/// a pending signal's exception (`KeyboardInterrupt` for Ctrl-C) within about [`SLICE`] of the
/// signal, abandoning `f` to finish on its own (see the module doc). `f` may not touch Python
/// objects and must own what it uses (`Send + 'static`): everything is converted, or its `Arc`
/// cloned, before.
pub fn enter<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce() -> Result<T> + Send + 'static,
    T: Send + 'static,
{
    let mut rx = start(f).map_err(|e| {
        PyErr::from(std::io::Error::new(e.kind(), format!("cannot start a worker thread: {e}")))
    })?;
    loop {
        // a `Receiver` is not `Sync`: it goes into the GIL-free closure and comes back out
        let (back, got) = py.detach(move || {
            let got = rx.recv_timeout(SLICE);
            (rx, got)
        });
        rx = back;
        match got {
            Ok(r) => return r.map_err(Into::into),
            Err(RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(RecvTimeoutError::Disconnected) => {
                // the job is caught, so its thread cannot unwind before it answers; should the
                // thread die anyway, the caller is told rather than left waiting
                return Err(Error::Panic("the worker thread ended without an answer".to_string()).into());
            }
        }
    }
}

/// Runs `f` holding the GIL, catching panics and mapping errors.
pub fn guard<T>(f: impl FnOnce() -> Result<T>) -> PyResult<T> {
    caught(f).map_err(Into::into)
}

/// Starts `f` on a worker, panics caught: its answer comes on the returned channel. Fails only
/// when no thread can be started.
fn start<T, F>(f: F) -> std::io::Result<Receiver<Result<T>>>
where
    F: FnOnce() -> Result<T> + Send + 'static,
    T: Send + 'static,
{
    let (answer, rx) = mpsc::channel();
    dispatch(Box::new(move || {
        // the caller is gone when it was interrupted: the answer is dropped here
        let _ = answer.send(caught(f));
    }))?;
    Ok(rx)
}

/// Hands `job` to an idle worker, or to a new one when none is idle.
fn dispatch(job: Job) -> std::io::Result<()> {
    let idle = pool().idle.pop();
    let job = match idle {
        Some(worker) => match worker.send(job) {
            Ok(()) => return Ok(()),
            // the worker ended (it cannot, but a new one costs nothing then)
            Err(mpsc::SendError(job)) => job,
        },
        None => job,
    };
    let (tx, rx) = mpsc::channel::<Job>();
    let own = tx.clone();
    // `rx` is alive (moved into the thread below only if it starts): the send succeeds
    let _ = tx.send(job);
    std::thread::Builder::new()
        .name("twolink-worker".to_string())
        .stack_size(STACK_BYTES)
        .spawn(move || work(&rx, &own))
        .map(drop)
}

/// A worker: runs the jobs sent to it, going back to the idle list after each (`me` is its own
/// channel's sender), and ends when enough workers are idle already.
fn work(jobs: &Receiver<Job>, me: &Sender<Job>) {
    while let Ok(job) = jobs.recv() {
        job();
        let mut pool = pool();
        if pool.idle.len() >= IDLE_KEPT {
            return;
        }
        pool.idle.push(me.clone());
    }
}

fn caught<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    // The closures read their inputs and build new values (a `Pid` step also advances its own
    // two states): a panic can leave nothing shared in a broken state that a later call would
    // trust, so asserting unwind safety is sound here.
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

#[cfg(test)]
mod tests {
    use std::sync::mpsc;
    use std::time::Duration;

    use super::{Error, Result, start};

    #[test]
    fn a_panic_on_the_worker_is_an_answer() {
        let rx = start(|| -> Result<()> { panic!("boom {}", 7) }).unwrap();
        let got = rx.recv_timeout(Duration::from_secs(10)).unwrap();
        assert!(matches!(&got, Err(Error::Panic(m)) if m == "boom 7"), "{got:?}");
        // and the worker is still good for the next call
        let rx = start(|| Ok(41 + 1)).unwrap();
        assert!(matches!(rx.recv_timeout(Duration::from_secs(10)), Ok(Ok(42))));
    }

    #[test]
    fn an_abandoned_call_does_not_hold_up_the_next() {
        let (release, wait) = mpsc::channel::<()>();
        let (done, finished) = mpsc::channel::<()>();
        let abandoned = start(move || {
            let _ = wait.recv();
            let _ = done.send(());
            Ok(())
        })
        .unwrap();
        drop(abandoned); // the caller was interrupted
        let rx = start(|| Ok("next")).unwrap();
        assert!(matches!(rx.recv_timeout(Duration::from_secs(10)), Ok(Ok("next"))));
        // the abandoned one runs to completion, its answer dropped
        release.send(()).unwrap();
        finished.recv_timeout(Duration::from_secs(10)).unwrap();
    }
}
