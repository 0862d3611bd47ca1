//! The one error type of the library.
//!
//! Every fallible public function returns [`Result`]. Variants say *what kind* of input was
//! wrong, and carry the field path (`robot.width`) or argument name, so that the Python
//! bindings and the CLI can report them without guessing.

use std::fmt::Display;

/// Everything that can go wrong in bumpsurf.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scenario field has a value the method cannot use. `path` is the field path in
    /// the scenario file (`robot.width`, `static_obstacles[2].polygon[0]`).
    #[error("{path}: {message}")]
    Scenario {
        /// Dotted field path in the scenario, with `[i]` for list items.
        path: String,
        /// What is wrong, ending with the offending value (`must be > 0, got -1`).
        message: String,
    },
    /// A function argument (not a scenario field) is unusable: wrong shape, out of range.
    #[error("{name}: {message}")]
    Argument {
        /// The argument's name as the caller sees it.
        name: String,
        /// What is wrong, with the offending value.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A data file being imported (a map, a scenario list, recorded tracks) is malformed.
    /// `at` says where in it: `line 7`, `<lanelet id="3">`.
    #[error("{file}: {at}: {message}")]
    Format {
        /// The file, as the caller named it.
        file: String,
        /// Where in the file: a line number or an element.
        at: String,
        /// What is wrong, with the offending value.
        message: String,
    },
    /// The caller asked the computation to stop (Ctrl-C in Python, a progress callback).
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// A scenario-field error: `path: message`.
    pub fn scenario(path: impl Into<String>, message: impl Display) -> Self {
        Error::Scenario {
            path: path.into(),
            message: message.to_string(),
        }
    }

    /// A data-file error: `file: at: message`.
    pub fn format(file: impl Into<String>, at: impl Into<String>, message: impl Display) -> Self {
        Error::Format {
            file: file.into(),
            at: at.into(),
            message: message.to_string(),
        }
    }

    /// An argument error: `name: message`.
    pub fn argument(name: impl Into<String>, message: impl Display) -> Self {
        Error::Argument {
            name: name.into(),
            message: message.to_string(),
        }
    }
}

/// A spline's error names its own argument (`control_points[3].x: must be finite`): it
/// becomes an [`Error::Argument`] of that name, not one prefixed twice.
impl From<crate::spline::SplineError> for Error {
    fn from(e: crate::spline::SplineError) -> Self {
        let text = e.to_string();
        match text.split_once(": ") {
            Some((name, message)) => Error::argument(name, message),
            None => Error::argument("spline", text),
        }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
