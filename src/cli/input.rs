//! Options every log-reading command shares (`--format`, `--date`, `--map`, `--mount`, ...)
//! and opening `FILE|-|DIR`.

use super::CliError;
use clap::Args;
use deadreckon::log::{CsvMapping, Format, Mount, ReadOptions, Record, Stats};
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
    /// Every file of a directory, read whole and merged by time.
    Dir(Vec<PathBuf>),
}

impl Source {
    /// Opens `FILE`, `-` or a directory.
    pub fn open(input: &str) -> Result<Source, CliError> {
        if input == "-" {
            return Ok(Source::Stdin);
        }
        let p = Path::new(input);
        if p.is_dir() {
            return Ok(Source::Dir(dir_files(p)?));
        }
        let f = File::open(p).map_err(|e| CliError::Io(format!("{input}: {e}")))?;
        let len = f.metadata().map(|m| m.len()).unwrap_or(0);
        Ok(Source::File(f, len))
    }
}

/// The files of a directory, sorted by name.
pub fn dir_files(p: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(p)
        .map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    Ok(v)
}

/// Reads every file of a directory and merges the records by time (stable, so records of
/// one time keep their file order). A `.csv` file is read as CSV when the format is `auto`;
/// a file of another kind (Sensor Logger's barometer.csv) is skipped with a note on stderr.
pub fn read_dir_records(
    files: &[PathBuf],
    o: &ReadOptions,
) -> Result<(Vec<Record>, Stats), CliError> {
    let mut all = Vec::new();
    let mut stats = Stats::default();
    for p in files {
        let f = File::open(p).map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
        let mut fo = o.clone();
        if fo.format == Format::Auto && p.extension().is_some_and(|e| e == "csv") {
            fo.format = Format::Csv;
        }
        let (recs, s) = match deadreckon::log::read_all(io::BufReader::new(f), &fo) {
            Ok(x) => x,
            Err(deadreckon::log::ReadError::Format(m)) => {
                eprintln!("deadreckon: {}: skipped: {m}", p.display());
                continue;
            }
            Err(e) => return Err(CliError::Io(format!("{}: {e}", p.display()))),
        };
        stats.merge(&s);
        all.extend(recs);
    }
    all.sort_by(|x, y| x.t_s().total_cmp(&y.t_s()));
    Ok((all, stats))
}
