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
        if let Some(m) = &self.mount {
            o.mount = m
                .parse::<Mount>()
                .map_err(|e| CliError::Usage(format!("--mount {m}: {e}")))?;
        }
        if let Some(m) = &self.map {
            let text = match m.strip_prefix('@') {
                Some(path) => std::fs::read_to_string(path)
                    .map_err(|e| CliError::Usage(format!("--map {m}: {e}")))?,
                None => m.clone(),
            };
            o.csv = Some(
                text.parse::<CsvMapping>()
                    .map_err(|e| CliError::Usage(format!("--map: {e}")))?,
            );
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
            let mut v: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| CliError::Io(format!("{input}: {e}")))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file())
                .collect();
            v.sort();
            return Ok(Source::Dir(v));
        }
        let f = File::open(p).map_err(|e| CliError::Io(format!("{input}: {e}")))?;
        let len = f.metadata().map(|m| m.len()).unwrap_or(0);
        Ok(Source::File(f, len))
    }
}

/// Reads every file of a directory and merges the records by time (stable, so records of
/// one time keep their file order).
pub fn read_dir_records(
    files: &[PathBuf],
    o: &ReadOptions,
) -> Result<(Vec<Record>, Stats), CliError> {
    let mut all = Vec::new();
    let mut stats = Stats::default();
    for p in files {
        let f = File::open(p).map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
        let (recs, s) = deadreckon::log::read_all(io::BufReader::new(f), o)
            .map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
        stats.merge(&s);
        all.extend(recs);
    }
    all.sort_by(|x, y| x.t_s().total_cmp(&y.t_s()));
    Ok((all, stats))
}
