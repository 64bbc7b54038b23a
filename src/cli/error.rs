//! The errors that end a command and the exit status each maps to.

/// Errors that end a command, with the exit status they map to.
#[derive(Debug)]
pub enum CliError {
    /// Bad arguments: exit status 2.
    Usage(String),
    /// Input could not be read, output could not be written: exit status 1.
    Io(String),
}

impl CliError {
    /// The exit status.
    pub fn code(&self) -> i32 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Io(_) => 1,
        }
    }

    /// The message, without the program's name.
    pub fn message(&self) -> &str {
        match self {
            CliError::Usage(m) | CliError::Io(m) => m,
        }
    }
}
