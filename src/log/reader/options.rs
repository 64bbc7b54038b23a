//! What a reader is told: the input format and the reading options.

use crate::log::csv::CsvMapping;
use crate::log::epoch::EpochOptions;
use crate::log::mount::Mount;
use chrono::NaiveDate;
use std::fmt;
use std::str::FromStr;

/// Input formats. Names (for `--format`): `auto nmea log gnsslogger csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Format {
    /// Decide from the first bytes.
    #[default]
    Auto,
    /// NMEA 0183 text (binary runs are skipped and counted).
    Nmea,
    /// The crate's own log (`docs/log-format.md`).
    Log,
    /// Android GnssLogger text.
    GnssLogger,
    /// CSV with a column mapping (or a recognised app's header).
    Csv,
}

impl Format {
    /// The `--format` name.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Auto => "auto",
            Format::Nmea => "nmea",
            Format::Log => "log",
            Format::GnssLogger => "gnsslogger",
            Format::Csv => "csv",
        }
    }
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "auto" => Format::Auto,
            "nmea" => Format::Nmea,
            "log" => Format::Log,
            "gnsslogger" => Format::GnssLogger,
            "csv" => Format::Csv,
            _ => {
                return Err(format!(
                    "unknown format `{s}` (want auto, nmea, log, gnsslogger or csv)"
                ));
            }
        })
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Reader settings.
#[derive(Debug, Clone)]
pub struct ReadOptions {
    /// Input format; [`Format::Auto`] by default.
    pub format: Format,
    /// Epoch assembly and time reconstruction (caller's date, week-rollover floor, UERE).
    pub epoch: EpochOptions,
    /// Sensor-to-body mounting applied to MAG, ACC and GYR samples.
    pub mount: Mount,
    /// CSV column mapping; `None` recognises Sensor Logger and SensorLog headers.
    pub csv: Option<CsvMapping>,
    /// Accept NMEA sentences without a `*hh` checksum. By default they are accepted only
    /// until the stream has shown a valid checksum (a receiver that never sends one, as NMEA
    /// 0183 before 2.0 allowed), and rejected as `no_checksum` after that: in a stream with
    /// checksums, a sentence without one is truncated or glued.
    pub accept_no_checksum: bool,
    /// A line more than this far ahead of its stream's clock is held until the lines after
    /// it confirm the new time (a real pause) or go on from the old one (a corrupted stamp,
    /// rejected as `time_jump`), s; see `jump`. Default 5 s: well above
    /// the spacing of a running logger's lines (at most 1 s for a 1 Hz receiver, 0.01–0.1 s for sensors)
    /// and the offset between a phone's sensor and GNSS clocks (up to about a second), so an
    /// ordinary log is never held back; and small, because a corrupted stamp less than this
    /// ahead is accepted and costs the lines of its stream up to that far after it
    /// (`time_backwards`). A hold costs a real pause only a few lines of delay.
    /// `f64::INFINITY` (or NaN, or a value ≤ 0) turns the check off.
    pub time_jump_s: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            format: Format::default(),
            epoch: EpochOptions::default(),
            mount: Mount::default(),
            csv: None,
            accept_no_checksum: false,
            time_jump_s: DEFAULT_TIME_JUMP_S,
        }
    }
}

/// The default [`ReadOptions::time_jump_s`], s.
pub(crate) const DEFAULT_TIME_JUMP_S: f64 = 5.0;

impl ReadOptions {
    /// Options with a date for inputs that carry none.
    pub fn with_date(mut self, d: NaiveDate) -> Self {
        self.epoch.time.date = Some(d);
        self
    }
}
