//! Options every log-reading command shares (`--format`, `--date`, `--map`, `--mount`, ...)
//! and opening `FILE|-|DIR`.

use super::CliError;
use clap::Args;
use deadreckon::log::{CsvMapping, Format, Mount, ReadOptions, Record, Stats, read_all};
use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};

/// How to read a log.
#[derive(Args, Debug, Clone)]
pub struct InputArgs {
    /// Input format.
    #[arg(long, default_value = "auto", value_parser = ["auto", "nmea", "log", "gnsslogger", "csv"])]
    pub format: String,
    /// Date for inputs whose sentences carry none (GGA-only logs), YYYY-MM-DD.
    #[arg(long)]
    pub date: Option<String>,
    /// CSV column mapping: `key=column[*scale],...`, or `@FILE` with one pair a line.
    #[arg(long)]
    pub map: Option<String>,
    /// Sensor mounting: an axis remap (`x=-z,y=x,z=-y`) or `rpy=ROLL,PITCH,YAW` degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub mount: Option<String>,
    /// Receiver dates before this are moved forward 1024 weeks (GPS week rollover),
    /// YYYY-MM-DD. Default 2000-01-01.
    #[arg(long)]
    pub rollover_floor: Option<String>,
    /// User-equivalent range error (1σ, m) for sigma_m from HDOP. Default 5.
    #[arg(long)]
    pub uere_m: Option<f64>,
    /// Accept a new timeline after N consecutive epochs that went back in time (receiver
    /// reset, concatenated logs); off by default (time going backwards is rejected).
    #[arg(long, value_name = "N")]
    pub time_reset_after: Option<u32>,
    /// Accept NMEA sentences without a `*hh` checksum (rejected as no_checksum by default).
    #[arg(long)]
    pub accept_no_checksum: bool,
}

/// Parses `--mount`.
pub fn parse_mount(m: &str) -> Result<Mount, CliError> {
    m.parse::<Mount>()
        .map_err(|e| CliError::Usage(format!("--mount {m}: {e}")))
}

/// Parses `--map`: a mapping, or `@FILE` holding one.
pub fn parse_map(m: &str) -> Result<CsvMapping, CliError> {
    let text = match m.strip_prefix('@') {
        Some(path) => {
            std::fs::read_to_string(path).map_err(|e| CliError::Usage(format!("--map {m}: {e}")))?
        }
        None => m.to_string(),
    };
    text.parse::<CsvMapping>()
        .map_err(|e| CliError::Usage(format!("--map: {e}")))
}

/// Parses a `YYYY-MM-DD` argument.
pub fn parse_date(s: &str, what: &str) -> Result<chrono::NaiveDate, CliError> {
    chrono::NaiveDate::parse_from_str(s, "%Y-%m-%d")
        .map_err(|_| CliError::Usage(format!("{what} `{s}`: want YYYY-MM-DD")))
}

impl InputArgs {
    /// The reader options these arguments describe.
    pub fn read_options(&self) -> Result<ReadOptions, CliError> {
        let mut o = ReadOptions {
            format: self.format.parse::<Format>().map_err(CliError::Usage)?,
            ..Default::default()
        };
        if let Some(d) = &self.date {
            o.epoch.time.date = Some(parse_date(d, "--date")?);
        }
        if let Some(d) = &self.rollover_floor {
            o.epoch.time.rollover_floor = parse_date(d, "--rollover-floor")?;
        }
        if let Some(u) = self.uere_m {
            if !(u.is_finite() && u > 0.0) {
                return Err(CliError::Usage(format!(
                    "--uere-m {u}: want a positive number"
                )));
            }
            o.epoch.uere_m = u;
        }
        o.accept_no_checksum = self.accept_no_checksum;
        if let Some(n) = self.time_reset_after {
            if n == 0 {
                return Err(CliError::Usage("--time-reset-after: want N ≥ 1".into()));
            }
            o.epoch.time_reset_after = Some(n);
        }
        if let Some(m) = &self.mount {
            o.mount = parse_mount(m)?;
        }
        if let Some(m) = &self.map {
            o.csv = Some(parse_map(m)?);
        }
        Ok(o)
    }
}

/// A log source: one file, stdin, or a directory of per-sensor files.
pub enum Source {
    /// Standard input.
    Stdin,
    /// One file, with its size in bytes.
    File(File, u64),
    /// A directory: its files merged by time ([`deadreckon::log::Merge`]).
    Dir(PathBuf),
}

impl Source {
    /// Opens `FILE`, `-` or a directory.
    pub fn open(input: &str) -> Result<Source, CliError> {
        if input == "-" {
            return Ok(Source::Stdin);
        }
        let p = Path::new(input);
        if p.is_dir() {
            return Ok(Source::Dir(p.to_path_buf()));
        }
        let f = File::open(p).map_err(|e| CliError::Io(format!("{input}: {e}")))?;
        let len = f.metadata().map(|m| m.len()).unwrap_or(0);
        Ok(Source::File(f, len))
    }
}

/// Reads a whole log (file, `-` or directory) into memory, for the commands that need every
/// record at once (the drift benchmark, calibration). Files of a directory are merged by
/// time.
pub fn read_records(input: &str, o: &ReadOptions) -> Result<(Vec<Record>, Stats), CliError> {
    match Source::open(input)? {
        Source::Dir(dir) => {
            let mut merged = deadreckon::log::Merge::open_dir(&dir, o)
                .map_err(|e| CliError::Io(format!("{input}: {e}")))?;
            for (p, why) in merged.skipped() {
                eprintln!("deadreckon: {}: skipped: {why}", p.display());
            }
            let recs = merged
                .by_ref()
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| CliError::Io(e.to_string()))?;
            Ok((recs, merged.stats()))
        }
        Source::File(f, _) => read_all(io::BufReader::with_capacity(1 << 16, f), o)
            .map_err(|e| CliError::Io(format!("{input}: {e}"))),
        Source::Stdin => {
            read_all(io::stdin().lock(), o).map_err(|e| CliError::Io(format!("stdin: {e}")))
        }
    }
}
