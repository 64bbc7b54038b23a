//! Command-line front end. One file per subcommand; bad arguments exit 2 with one line on
//! stderr, unreadable input exits 1, never a panic.

use clap::{Parser, Subcommand};

mod fixes;

/// Errors that end a command, with the exit status they map to.
#[derive(Debug)]
pub enum CliError {
    /// Bad arguments: exit status 2.
    Usage(String),
    /// Input could not be read, output could not be written: exit status 1.
    Io(String),
}

impl CliError {
    fn code(&self) -> i32 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Io(_) => 1,
        }
    }
    fn message(&self) -> &str {
        match self {
            CliError::Usage(m) | CliError::Io(m) => m,
        }
    }
}

#[derive(Parser)]
#[command(
    name = "deadreckon",
    version,
    about = "Compass, NMEA and dead reckoning through GPS outages"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the GNSS epochs of a log as CSV (or JSON lines), with an accounting summary.
    Fixes(fixes::FixesArgs),
}

/// Parses the arguments, runs the command, and returns the exit status.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result: Result<(), CliError> = match cli.command {
        Command::Fixes(a) => fixes::run(a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("deadreckon: {}", e.message());
            e.code()
        }
    }
}
