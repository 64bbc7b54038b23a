//! `deadreckon simulate [SCENARIO] [--seed N] [--minutes M] [--out FILE]`: a simulated drive
//! in the crate's own log format, TRUTH records included.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::PathBuf;

use clap::Args;

use super::args::{ScenarioArg, Trimmed};
use super::config::sim_config;
use super::error::CliError;
use deadreckon::log::write_record;
use deadreckon::sim::{Scenario, simulate};

/// Arguments of `simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Scenario: city highway hills tunnel canyon mixed.
    #[arg(default_value = "mixed", value_parser = Trimmed::<ScenarioArg>::new(), ignore_case = true,
          hide_possible_values = true)]
    pub scenario: ScenarioArg,
    /// Random seed (the same seed gives the same drive).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Length of the drive, minutes.
    #[arg(long, default_value_t = 30.0)]
    pub minutes: f64,
    /// GNSS fix rate, Hz (1–10).
    #[arg(long, default_value_t = 1.0)]
    pub gnss_hz: f64,
    /// Output file (stdout without it).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let scenario = Scenario::from(a.scenario);
    let cfg = sim_config(a.minutes, a.gnss_hz)?;
    let drive = simulate(scenario, &cfg, a.seed).map_err(|e| CliError::Usage(e.to_string()))?;
    let header = format!(
        "# deadreckon simulate {scenario} --seed {} --minutes {} --gnss-hz {}\n# origin {} {} date {}\n",
        a.seed,
        a.minutes,
        a.gnss_hz,
        cfg.origin.lat_deg,
        cfg.origin.lon_deg,
        cfg.start_utc.to_rfc3339()
    );
    let write = |mut w: &mut dyn Write| -> io::Result<()> {
        w.write_all(header.as_bytes())?;
        for r in &drive.records {
            write_record(&mut w, r)?;
        }
        w.flush()
    };
    match &a.out {
        Some(p) => {
            let f = File::create(p).map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
            write(&mut BufWriter::new(f)).map_err(|e| CliError::Io(format!("{}: {e}", p.display())))
        }
        None => {
            let out = io::stdout();
            let mut w = BufWriter::new(out.lock());
            match write(&mut w) {
                // A closed pipe (`| head`) is not an error.
                Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
                r => r.map_err(|e| CliError::Io(format!("stdout: {e}"))),
            }
        }
    }
}
