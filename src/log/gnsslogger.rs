//! Android GnssLogger text (`gnss_log_*.txt`, v2 and v3).
//!
//! `#` header comments name each record's columns (`# Fix,Provider,LatitudeDegrees,...`);
//! the reader uses them to find its columns and falls back to the v3 layout. Records used:
//! - `Fix` from provider `GPS`: position, altitude, speed, bearing, `AccuracyMeters`
//!   (Android's 68 % horizontal radius; `sigma_m = AccuracyMeters / 1.515`, the 68 % radius
//!   of a circular 2-D Gaussian being 1.515 σ), time `UnixTimeMillis`. Fixes from `FLP`
//!   (fused) or `NLP` (network) are not GNSS: rejected as `not_gnss`.
//! - `UncalMag`/`Mag` (µT), `UncalAccel`/`Accel` (m/s², specific force), `UncalGyro`/`Gyro`
//!   (rad/s), time `utcTimeMillis`, sensor (phone) frame. When a file has both variants of a
//!   sensor, the uncalibrated one is read (calibration is this crate's job) when the header
//!   declares it, else the first seen; the other is rejected as `duplicate`.
//! - `NMEA,<sentence>,<millis>`: the sentence goes through the NMEA path; the millis give
//!   the date for time-only sentences.
//!
//! Other records (`Raw`, `Agc`, `Status`, `OrientationDeg`, `Nav`, ...) are `unsupported`.
//! Times are Unix seconds, the same clock as NMEA.

use super::stats::RejectReason;
use crate::gnss::GnssFix;
use crate::sample::Record;
use chrono::{DateTime, NaiveDate};
use std::collections::HashMap;

/// Record names GnssLogger writes.
pub(crate) const RECORD_NAMES: [&str; 16] = [
    "Fix",
    "Raw",
    "Agc",
    "Status",
    "Nav",
    "NMEA",
    "UncalMag",
    "Mag",
    "UncalAccel",
    "Accel",
    "UncalGyro",
    "Gyro",
    "OrientationDeg",
    "GameRotationVector",
    "RotationVector",
    "Pressure",
];

/// Whether `s` is a GnssLogger record name.
pub(crate) fn is_record_name(s: &str) -> bool {
    RECORD_NAMES.contains(&s)
}

/// One parsed GnssLogger line.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum GlLine<'a> {
    /// A comment or header line.
    Comment,
    /// An embedded NMEA sentence and the UTC date of its log time.
    Nmea {
        /// The sentence.
        sentence: &'a str,
        /// The date of the record's millisecond timestamp.
        utc_date: Option<NaiveDate>,
        /// The record's millisecond timestamp, s (the log's clock, for its time-jump check).
        t_s: f64,
    },
    /// A sample.
    Record(Record),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sensor {
    Mag = 0,
    Acc,
    Gyr,
}

/// GnssLogger parsing state: the header's columns and the chosen sensor variants.
#[derive(Debug, Clone, Default)]
pub(crate) struct GnssLoggerState {
    columns: HashMap<String, Vec<String>>,
    /// Per sensor: `Some(true)` reads the uncalibrated variant.
    uncal: [Option<bool>; 3],
}

fn f64_field(s: Option<&&str>) -> Result<Option<f64>, RejectReason> {
    match s.map(|s| s.trim()) {
        None | Some("") => Ok(None),
        Some(t) => match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Some(v)),
            Ok(_) => Err(RejectReason::OutOfRange),
            Err(_) => Err(RejectReason::Malformed),
        },
    }
}

fn req(s: Option<&&str>) -> Result<f64, RejectReason> {
    f64_field(s)?.ok_or(RejectReason::Malformed)
}

fn millis_to_s(ms: f64) -> Result<f64, RejectReason> {
    // 1980 .. 2100
    if !(315_964_800_000.0..4_102_444_800_000.0).contains(&ms) {
        return Err(RejectReason::OutOfRange);
    }
    Ok(ms / 1000.0)
}

impl GnssLoggerState {
    fn col(&self, record: &str, name: &str, default: usize) -> usize {
        self.columns
            .get(record)
            .and_then(|c| c.iter().position(|n| n.eq_ignore_ascii_case(name)))
            .unwrap_or(default)
    }

    /// The index of the first column of `record` whose name ends with `suffix`
    /// (case-insensitive), else `default`.
    fn col_suffix(&self, record: &str, suffix: &str, default: usize) -> usize {
        let suffix = suffix.to_ascii_lowercase();
        self.columns
            .get(record)
            .and_then(|c| {
                c.iter()
                    .position(|n| n.to_ascii_lowercase().ends_with(&suffix))
            })
            .unwrap_or(default)
    }

    fn header(&mut self, line: &str) {
        let body = line.trim_start_matches('#').trim();
        let cols: Vec<String> = body.split(',').map(|s| s.trim().to_string()).collect();
        if let Some(name) = cols.first() {
            if is_record_name(name) && cols.len() > 1 {
                let s = match name.as_str() {
                    "UncalMag" => Some(Sensor::Mag),
                    "UncalAccel" => Some(Sensor::Acc),
                    "UncalGyro" => Some(Sensor::Gyr),
                    _ => None,
                };
                if let Some(s) = s {
                    self.uncal[s as usize] = Some(true);
                }
                self.columns.insert(name.clone(), cols);
            }
        }
    }

    fn sensor(&mut self, name: &str, f: &[&str]) -> Result<Record, RejectReason> {
        let (sensor, uncal, suffix, max) = match name {
            "UncalMag" => (Sensor::Mag, true, "XMicroT", super::own::limits::MAG_UT),
            "Mag" => (Sensor::Mag, false, "XMicroT", super::own::limits::MAG_UT),
            "UncalAccel" => (Sensor::Acc, true, "XMps2", super::own::limits::ACC_MPS2),
            "Accel" => (Sensor::Acc, false, "XMps2", super::own::limits::ACC_MPS2),
            "UncalGyro" => (
                Sensor::Gyr,
                true,
                "XRadPerSec",
                super::own::limits::GYR_RAD_S,
            ),
            _ => (
                Sensor::Gyr,
                false,
                "XRadPerSec",
                super::own::limits::GYR_RAD_S,
            ),
        };
        match self.uncal[sensor as usize] {
            Some(u) if u != uncal => return Err(RejectReason::Duplicate),
            _ => {}
        }
        let t = millis_to_s(req(f.get(self.col(name, "utcTimeMillis", 1)))?)?;
        let x = self.col_suffix(name, suffix, 3);
        let mut v = [0.0; 3];
        for (k, o) in v.iter_mut().enumerate() {
            let a = req(f.get(x + k))?;
            if !(-max..=max).contains(&a) {
                return Err(RejectReason::OutOfRange);
            }
            *o = a;
        }
        self.uncal[sensor as usize] = Some(uncal);
        Ok(match sensor {
            Sensor::Mag => Record::Mag { t_s: t, ut: v },
            Sensor::Acc => Record::Acc { t_s: t, mps2: v },
            Sensor::Gyr => Record::Gyr { t_s: t, rad_s: v },
        })
    }

    fn fix(&self, f: &[&str]) -> Result<Record, RejectReason> {
        let provider = f.get(self.col("Fix", "Provider", 1)).copied().unwrap_or("");
        if provider != "GPS" && provider != "gps" {
            return if provider.is_empty() {
                Err(RejectReason::Malformed)
            } else {
                Err(RejectReason::NotGnss)
            };
        }
        let lat = req(f.get(self.col("Fix", "LatitudeDegrees", 2)))?;
        let lon = req(f.get(self.col("Fix", "LongitudeDegrees", 3)))?;
        if !(-90.0..=90.0).contains(&lat) || !(-180.0..=180.0).contains(&lon) {
            return Err(RejectReason::OutOfRange);
        }
        let ms = req(f.get(self.col("Fix", "UnixTimeMillis", 8)))?;
        let t = millis_to_s(ms)?;
        let mut fix = GnssFix::new(t, lat, lon);
        fix.utc = DateTime::from_timestamp_millis(ms as i64);
        fix.alt_m = f64_field(f.get(self.col("Fix", "AltitudeMeters", 4)))?
            .filter(|a| (-1000.0..=50_000.0).contains(a));
        fix.speed_mps = match f64_field(f.get(self.col("Fix", "SpeedMps", 5)))? {
            Some(v) if (0.0..1000.0).contains(&v) => Some(v),
            Some(_) => return Err(RejectReason::OutOfRange),
            None => None,
        };
        fix.sigma_m = match f64_field(f.get(self.col("Fix", "AccuracyMeters", 6)))? {
            Some(a) if a > 0.0 && a < 1e6 => Some(a / 1.515),
            Some(_) => return Err(RejectReason::OutOfRange),
            None => None,
        };
        fix.course_deg = match f64_field(f.get(self.col("Fix", "BearingDegrees", 7)))? {
            Some(c) if (0.0..360.0).contains(&c) => Some(c),
            Some(360.0) => Some(0.0),
            Some(_) => return Err(RejectReason::OutOfRange),
            None => None,
        };
        Ok(Record::Fix(fix))
    }

    /// Parses one line.
    ///
    /// # Errors
    /// The reason the line cannot be used.
    pub(crate) fn parse_line<'a>(&mut self, line: &'a str) -> Result<GlLine<'a>, RejectReason> {
        if line.starts_with('#') {
            self.header(line);
            return Ok(GlLine::Comment);
        }
        if let Some(rest) = line.strip_prefix("NMEA,") {
            let (sentence, ms) = rest.rsplit_once(',').ok_or(RejectReason::Malformed)?;
            let ms = req(Some(&ms))?;
            let t = millis_to_s(ms)?;
            let utc_date =
                DateTime::from_timestamp_millis((t * 1000.0) as i64).map(|d| d.date_naive());
            return Ok(GlLine::Nmea {
                sentence,
                utc_date,
                t_s: t,
            });
        }
        let f: Vec<&str> = line.split(',').collect();
        let name = f[0];
        match name {
            "Fix" => self.fix(&f).map(GlLine::Record),
            "UncalMag" | "Mag" | "UncalAccel" | "Accel" | "UncalGyro" | "Gyro" => {
                self.sensor(name, &f).map(GlLine::Record)
            }
            n if is_record_name(n) => Err(RejectReason::Unsupported),
            n if !n.is_empty() && n.bytes().all(|c| c.is_ascii_alphanumeric()) => {
                Err(RejectReason::Unsupported)
            }
            _ => Err(RejectReason::Malformed),
        }
    }
}
