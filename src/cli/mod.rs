//! Command-line front end. One file per subcommand; bad arguments exit 2 with one line on
//! stderr, unreadable input exits 1, never a panic.

use clap::{Parser, Subcommand};

mod drift;
mod simulate;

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
    /// A simulated drive with ground truth, in the crate's own log format.
    Simulate(simulate::SimulateArgs),
    /// How far each method drifts through GNSS outages (the drift benchmark).
    Drift(drift::DriftArgs),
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
        Command::Simulate(a) => simulate::run(&a),
        Command::Drift(a) => drift::run(&a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("deadreckon: {}", e.message());
            e.code()
        }
    }
}
