//! Command-line front end: it parses arguments and prints; the library decides. One file
//! per subcommand; bad arguments exit 2 with one line on stderr, unreadable input exits 1,
//! never a panic.
//!
//! The command files import only the shared files below them, never each other:
//! [`args`] (shared options, value parsers, option values), [`config`] (library settings
//! from them), [`input`] (opening `FILE|-|DIR`), [`output`] (writing stdout) and [`error`]
//! (exit statuses). `calibrate_plot` belongs to `calibrate`; `track` (the replay CSV and
//! tracks) to `replay` and `live`, which writes the same rows.

use clap::{Parser, Subcommand};
use error::CliError;

mod args;
mod calibrate;
mod calibrate_plot;
mod config;
mod declination;
mod drift;
mod error;
mod fixes;
mod heading;
mod input;
mod live;
mod output;
mod replay;
mod simulate;
mod track;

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
    /// Magnetic and true heading from one magnetometer (and accelerometer) reading.
    Heading(heading::HeadingArgs),
    /// Declination and the expected field from the World Magnetic Model.
    Declination(declination::DeclinationArgs),
    /// Fit a hard/soft-iron calibration (and a deviation curve from GNSS course) to a log.
    Calibrate(calibrate::CalibrateArgs),
    /// A simulated drive with ground truth, in the crate's own log format.
    Simulate(simulate::SimulateArgs),
    /// How far each method drifts through GNSS outages (the drift benchmark).
    Drift(drift::DriftArgs),
    /// Print the GNSS epochs of a log as CSV (or JSON lines), with an accounting summary.
    Fixes(fixes::FixesArgs),
    /// Replay a log through a navigator: an estimate every few seconds, outages included.
    Replay(replay::ReplayArgs),
    /// Read a receiver and sensors as they arrive; serve the fused fix as NMEA (with
    /// dead-reckoning flags), gpsd-style JSON or CSV.
    Live(live::LiveArgs),
}

/// Parses the arguments, runs the command, and returns the exit status.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if !e.use_stderr() {
                let _ = e.print(); // --help, --version
                return 0;
            }
            // One line on stderr: clap's message without its usage block.
            let text = e.render().to_string();
            let msg: Vec<&str> = text
                .lines()
                .take_while(|l| !l.starts_with("Usage:"))
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with("For more information"))
                .collect();
            let msg = msg.join(" ");
            eprintln!("deadreckon: {}", msg.trim_start_matches("error: "));
            return 2;
        }
    };
    let result: Result<(), CliError> = match cli.command {
        Command::Heading(a) => heading::run(&a),
        Command::Declination(a) => declination::run(&a),
        Command::Calibrate(a) => calibrate::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Drift(a) => drift::run(&a),
        Command::Fixes(a) => fixes::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Live(a) => live::run(a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("deadreckon: {}", e.message());
            e.code()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_well_formed() {
        // clap's own consistency checks (ids, `requires`, the renamed shared options).
        Cli::command().debug_assert();
    }
}
