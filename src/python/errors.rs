//! The Python exception hierarchy, mirrored from [`bumpsurf::Error`].
//!
//! ```text
//! BumpsurfError(Exception)
//! ├── ScenarioError(BumpsurfError, ValueError)   a scenario field is wrong
//! ├── ArgumentError(BumpsurfError, ValueError)   a function argument is wrong
//! ├── FileError(BumpsurfError, OSError)          a file could not be read or written
//! ├── FormatError(BumpsurfError, ValueError)     an imported data file is malformed
//! └── InternalError(BumpsurfError)               a bug: a Rust panic, caught at the border
//! ```
//! `Error::Interrupted` becomes `KeyboardInterrupt`. Classes with two bases cannot be
//! declared with `create_exception!`, so they are made with `type(...)` when the module is
//! first imported.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

use bumpsurf::Error;

pyo3::create_exception!(
    bumpsurf_rs,
    BumpsurfError,
    PyException,
    "Base class of every error bumpsurf raises."
);

/// A lazily made exception class.
type ClassCell = PyOnceLock<Py<PyType>>;

static SCENARIO_ERROR: ClassCell = PyOnceLock::new();
static ARGUMENT_ERROR: ClassCell = PyOnceLock::new();
static FILE_ERROR: ClassCell = PyOnceLock::new();
static INTERNAL_ERROR: ClassCell = PyOnceLock::new();
static FORMAT_ERROR: ClassCell = PyOnceLock::new();

fn make_class<'py>(
    py: Python<'py>,
    name: &str,
    bases: Bound<'py, PyTuple>,
    doc: &str,
) -> PyResult<Py<PyType>> {
    let namespace = PyDict::new(py);
    namespace.set_item("__module__", "bumpsurf_rs")?;
    namespace.set_item("__doc__", doc)?;
    let class = py
        .import("builtins")?
        .getattr("type")?
        .call1((name, bases, namespace))?;
    Ok(class.cast_into::<PyType>()?.unbind())
}

fn class<'py>(py: Python<'py>, cell: &ClassCell) -> Bound<'py, PyType> {
    cell.get(py)
        .expect("exception classes are made when the module is imported")
        .bind(py)
        .clone()
}

/// Makes the exception classes and adds them to the module.
pub fn register<'py>(m: &Bound<'py, PyModule>) -> PyResult<()> {
    let py = m.py();
    let base = py.get_type::<BumpsurfError>();
    m.add("BumpsurfError", &base)?;
    let with = |other: Bound<'py, PyType>| PyTuple::new(py, [base.clone(), other]);
    let classes: [(&ClassCell, &str, Bound<'py, PyTuple>, &str); 5] = [
        (
            &SCENARIO_ERROR,
            "ScenarioError",
            with(py.get_type::<PyValueError>())?,
            "A scenario field has a value the method cannot use; the message starts with the field path.",
        ),
        (
            &ARGUMENT_ERROR,
            "ArgumentError",
            with(py.get_type::<PyValueError>())?,
            "A function argument is unusable (wrong shape, out of range); the message starts with its name.",
        ),
        (
            &FILE_ERROR,
            "FileError",
            with(py.get_type::<PyOSError>())?,
            "A file could not be read or written.",
        ),
        (
            &FORMAT_ERROR,
            "FormatError",
            with(py.get_type::<PyValueError>())?,
            "An imported data file (map, scenario list, tracks) is malformed; the message names the file and the line or element.",
        ),
        (
            &INTERNAL_ERROR,
            "InternalError",
            PyTuple::new(py, [base.clone()])?,
            "A bug in bumpsurf (a Rust panic caught at the Python border); please report it.",
        ),
    ];
    for (cell, name, bases, doc) in classes {
        let made = make_class(py, name, bases, doc)?;
        m.add(name, made.bind(py))?;
        let _ = cell.set(py, made);
    }
    Ok(())
}

/// The Python exception a library error becomes: its class by the variant, its message the
/// error's own (which starts with the field, argument or file it names).
pub fn py_error(error: Error) -> PyErr {
    Python::attach(|py| {
        let message = error.to_string();
        match error {
            Error::Scenario { .. } => PyErr::from_type(class(py, &SCENARIO_ERROR), message),
            Error::Argument { .. } => PyErr::from_type(class(py, &ARGUMENT_ERROR), message),
            Error::Io { .. } => PyErr::from_type(class(py, &FILE_ERROR), message),
            Error::Format { .. } => PyErr::from_type(class(py, &FORMAT_ERROR), message),
            Error::Interrupted => PyKeyboardInterrupt::new_err(message),
            // a variant added to the library later is still one of ours
            _ => PyErr::from_type(py.get_type::<BumpsurfError>(), message),
        }
    })
}

/// An argument error raised from the bindings themselves.
pub fn argument_error(name: &str, message: impl std::fmt::Display) -> PyErr {
    py_error(Error::argument(name, message))
}

/// An integer argument within `min..=max`, or the project's error naming it: Python's ints
/// are unbounded, and a negative or huge one must not become an `OverflowError` (or an
/// allocation that aborts the process).
pub fn int_in(name: &str, value: i128, min: u64, max: u64) -> PyResult<u64> {
    if value < i128::from(min) || value > i128::from(max) {
        return Err(argument_error(
            name,
            format!("must be between {min} and {max}, got {value}"),
        ));
    }
    Ok(value as u64)
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// Runs `f`, turning a Rust panic into `InternalError` so that no `PanicException` ever
/// reaches Python.
pub fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => Python::attach(|py| Err(internal_error(py, payload.as_ref()))),
    }
}

/// Runs `f` with the GIL released (long work), panics caught, errors converted.
pub fn detached<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> bumpsurf::Result<T> + Send,
) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(result) => result.map_err(py_error),
        Err(payload) => Err(internal_error(py, payload.as_ref())),
    }
}

/// The `InternalError` a caught Rust panic becomes.
pub fn internal_error(py: Python<'_>, payload: &(dyn Any + Send)) -> PyErr {
    PyErr::from_type(
        class(py, &INTERNAL_ERROR),
        format!("internal error (please report): {}", panic_message(payload)),
    )
}
