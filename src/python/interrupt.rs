//! Long calls that heed Ctrl-C.
//!
//! Python runs signal handlers only on its main thread, and only when that thread runs
//! Python code. A long call therefore does its work on a worker thread with the GIL
//! released, while the calling thread waits for it and looks for a pending signal every
//! [`POLL`]; a signal raises the call's [`Cancel`] flag, the work ends at its next check
//! (a scored piece, a simulation step) and the signal's exception (`KeyboardInterrupt`)
//! is raised. A call that finishes sooner returns at once: the wait is on a channel.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;

use crate::errors::internal_error;
use bumpsurf::cancel::Cancel;

/// How often the waiting thread looks for a signal.
const POLL: Duration = Duration::from_millis(20);

/// The worker's stack: as large as a main thread's, since the work was written for one.
const WORKER_STACK: usize = 16 << 20;

/// Runs `work` on a worker thread, the GIL released, until it returns or Ctrl-C cancels
/// it. Panics become `InternalError`, project errors their Python classes; a signal's
/// exception wins over the `Interrupted` error it caused.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&Cancel) -> bumpsurf::Result<T> + Send,
) -> PyResult<T> {
    let cancel = Cancel::new();
    let mut signal: Option<PyErr> = None;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = mpsc::channel::<()>();
            let worker = std::thread::Builder::new()
                .name("bumpsurf-call".into())
                .stack_size(WORKER_STACK)
                .spawn_scoped(scope, {
                    let cancel = &cancel;
                    move || {
                        let outcome = catch_unwind(AssertUnwindSafe(|| work(cancel)));
                        // the receiver outlives the worker: sending cannot fail
                        let _ = done.send(());
                        outcome
                    }
                });
            let worker = worker?;
            while let Err(RecvTimeoutError::Timeout) = finished.recv_timeout(POLL) {
                if signal.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        signal = Some(e);
                        cancel.cancel();
                    }
                }
            }
            Ok::<_, std::io::Error>(worker.join().unwrap_or_else(Err))
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    match outcome {
        Ok(Ok(result)) => result.map_err(crate::errors::py_error),
        Ok(Err(payload)) => Err(internal_error(py, payload.as_ref())),
        Err(e) => Err(PyOSError::new_err(format!(
            "could not start a worker thread: {e}"
        ))),
    }
}
