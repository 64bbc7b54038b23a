//! The errors: the CLI's two kinds, raised with the CLI's message (without the program's
//! name). A usage error (the CLI's exit status 2) is `deadreckon.UsageError`, a `ValueError`;
//! input that cannot be read (exit status 1) is `deadreckon.InputError`, an `OSError`.

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::{PyNotImplementedError, PyOSError, PyValueError};

create_exception!(
    deadreckon,
    UsageError,
    PyValueError,
    "A bad argument: the message is the command line's for the same mistake."
);
create_exception!(
    deadreckon,
    InputError,
    PyOSError,
    "Input that cannot be read (a missing file, a read error, a CSV without the mapped columns)."
);

/// What ends a call, as the CLI's `CliError`: built without the GIL, raised with it.
#[derive(Debug)]
pub enum Failure {
    /// Bad arguments.
    Usage(String),
    /// Unreadable input.
    Io(String),
    /// Asked for what does not exist yet.
    NotImplemented(String),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Usage(m) => UsageError::new_err(m),
            Failure::Io(m) => InputError::new_err(m),
            Failure::NotImplemented(m) => PyNotImplementedError::new_err(m),
        }
    }
}

/// A usage error.
pub fn usage(m: impl Into<String>) -> Failure {
    Failure::Usage(m.into())
}
