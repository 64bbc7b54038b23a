//! Settings from keyword arguments, checked as the command line checks the same options and
//! refused with its messages: the reader options every log-reading function takes, the
//! pipeline's (`cal`, `yaw_source`, `reorder_window_s`) and the navigator's.

use crate::errors::{Failure, usage};
use crate::kwargs::Kwargs;
use chrono::NaiveDate;
use deadreckon::calibration::CalibrationFile;
use deadreckon::filter::{FusionSettings, Method};
use deadreckon::log::{CsvMapping, Format, Mount, ReadOptions};
use deadreckon::pipeline::{MountMode, PipelineConfig};
use deadreckon::sim::SimConfig;
use pyo3::prelude::*;

/// The reader options' keyword names.
pub const READER_OPTIONS: [&str; 9] = [
    "format",
    "date",
    "map",
    "mount",
    "rollover_floor",
    "uere_m",
    "time_reset_after",
    "accept_no_checksum",
    "time_jump_s",
];

/// clap's message for a value outside a fixed list, as the CLI prints it on one line.
pub fn invalid_value(flag: &str, metavar: &str, value: &str, possible: &[&str]) -> Failure {
    usage(format!(
        "invalid value '{value}' for '--{flag} <{metavar}>' [possible values: {}]",
        possible.join(", ")
    ))
}

/// One of `possible` by name (exactly, or ignoring case and blanks when `lenient`, as the
/// CLI's `--scenario` and `--methods`).
pub fn choose<'a>(
    flag: &str,
    metavar: &str,
    value: &str,
    possible: &[&'a str],
    lenient: bool,
) -> Result<&'a str, Failure> {
    let found = if lenient {
        possible
            .iter()
            .find(|p| p.eq_ignore_ascii_case(value.trim()))
    } else {
        possible.iter().find(|p| **p == value)
    };
    found
        .copied()
        .ok_or_else(|| invalid_value(flag, metavar, value.trim(), possible))
}

fn parse_date(flag: &str, metavar: &str, s: &str) -> Result<NaiveDate, Failure> {
    NaiveDate::parse_from_str(s.trim(), "%Y-%m-%d").map_err(|_| {
        usage(format!(
            "invalid value '{s}' for '--{flag} <{metavar}>': '{s}' is not a date YYYY-MM-DD"
        ))
    })
}

/// The reader options in `kw` (the defaults for those not given) and the mounting `mount`
/// names.
pub struct Reading {
    /// The reader options, a fixed `mount` applied by the reader (as `fixes` applies it).
    pub options: ReadOptions,
    /// `auto` (the default) or the fixed mounting.
    pub mount: MountMode,
    /// `mount` as given, for the warnings.
    pub mount_given: Option<String>,
}

impl Reading {
    /// The reader options for a pipeline that applies the mounting itself (`replay`,
    /// `drift`): the reader leaves the samples as logged.
    pub fn unmounted(&self) -> ReadOptions {
        let mut o = self.options.clone();
        o.mount = Mount::IDENTITY;
        o
    }
}

/// `mount`: `auto` (any case, the default) or a mounting, as `--mount` reads it.
fn mount_mode(given: Option<&str>) -> Result<MountMode, Failure> {
    match given.map(str::trim) {
        None => Ok(MountMode::Auto),
        Some(m) if m.eq_ignore_ascii_case("auto") => Ok(MountMode::Auto),
        Some(m) => m
            .parse::<Mount>()
            .map(MountMode::Fixed)
            .map_err(|e| usage(format!("--mount {m}: {e}"))),
    }
}

/// The reader options and the mounting in `kw`, checked in the command line's order.
pub fn read_options(kw: &mut Kwargs<'_>) -> PyResult<Reading> {
    let mut o = ReadOptions::default();
    if let Some(f) = kw.str("format")? {
        let names = ["auto", "nmea", "log", "gnsslogger", "csv"];
        let name = choose("format", "FORMAT", &f, &names, false)?;
        o.format = name.parse::<Format>().map_err(usage)?;
    }
    if let Some(d) = kw.date_text("date")? {
        o.epoch.time.date = Some(parse_date("date", "DATE", &d)?);
    }
    if let Some(d) = kw.date_text("rollover_floor")? {
        o.epoch.time.rollover_floor = parse_date("rollover-floor", "ROLLOVER_FLOOR", &d)?;
    }
    if let Some(u) = kw.f64("uere_m")? {
        if !(u.is_finite() && u > 0.0) {
            return Err(usage(format!("--uere-m {u}: want a positive number")).into());
        }
        o.epoch.uere_m = u;
    }
    o.accept_no_checksum = kw.bool("accept_no_checksum")?.unwrap_or(false);
    if let Some(n) = kw.u64("time_reset_after")? {
        let n = u32::try_from(n).map_err(|_| {
            usage(format!(
                "invalid value '{n}' for '--time-reset-after <N>': {n} is not in 0..=4294967295"
            ))
        })?;
        o.epoch.time_reset_after = (n > 0).then_some(n);
    }
    if let Some(j) = kw.f64("time_jump_s")? {
        if j.is_nan() || j <= 0.0 {
            return Err(usage(format!(
                "--time-jump-s {j}: want a positive number of seconds (inf: off)"
            ))
            .into());
        }
        o.time_jump_s = j;
    }
    let mount_given = kw.str("mount")?;
    let mount = mount_mode(mount_given.as_deref())?;
    if let MountMode::Fixed(m) = mount {
        o.mount = m;
    }
    if let Some(m) = kw.str("map")? {
        o.csv = Some(parse_map(&m)?);
    }
    Ok(Reading {
        options: o,
        mount,
        mount_given,
    })
}

/// `map`: a mapping, or `@FILE` holding one.
fn parse_map(m: &str) -> Result<CsvMapping, Failure> {
    let text = match m.strip_prefix('@') {
        Some(path) => {
            std::fs::read_to_string(path).map_err(|e| usage(format!("--map {m}: {e}")))?
        }
        None => m.to_string(),
    };
    text.parse::<CsvMapping>()
        .map_err(|e| usage(format!("--map: {e}")))
}

/// Reads and validates a calibration file (`cal`).
pub fn load_cal(path: &str) -> Result<CalibrationFile, Failure> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Failure::Io(format!("--cal {path}: {e}")))?;
    CalibrationFile::from_json(&text).map_err(|e| usage(format!("--cal {path}: {e}")))
}

/// The pipeline settings in `kw`: `cal`, `yaw_source` (`"z"` or `"gravity"`) and
/// `reorder_window_s`.
pub fn pipeline_config(kw: &mut Kwargs<'_>) -> PyResult<PipelineConfig> {
    let mut cfg = PipelineConfig::default();
    if let Some(y) = yaw_source(kw)? {
        cfg.yaw_from_gravity = y;
    }
    if let Some(path) = kw.str("cal")? {
        load_cal(&path)?.apply_to(&mut cfg.compass);
    }
    if let Some(w) = kw.f64("reorder_window_s")? {
        cfg.reorder_window_s = w;
    }
    Ok(cfg)
}

/// `yaw_source`: `Some(true)` for `gravity`, `Some(false)` for `z`.
pub fn yaw_source(kw: &mut Kwargs<'_>) -> PyResult<Option<bool>> {
    match kw.str("yaw_source")? {
        None => Ok(None),
        Some(s) => Ok(Some(
            choose("yaw-source", "YAW_SOURCE", &s, &["z", "gravity"], false)? == "gravity",
        )),
    }
}

/// A navigator by name (`method`).
pub fn method(name: &str) -> Result<Method, Failure> {
    let names: Vec<&str> = NAVIGATORS.to_vec();
    let n = choose("method", "METHOD", name, &names, false)?;
    Method::from_name(n).ok_or_else(|| usage(format!("unknown method {n}")))
}

/// The navigators in the order `replay --help` lists them.
pub const NAVIGATORS: [&str; 4] = ["fusion", "hold", "cv", "paper"];

/// The fusion settings with a receiver latency, checked.
pub fn fusion_with_latency(latency_s: f64) -> Result<FusionSettings, Failure> {
    let settings = FusionSettings {
        gnss_latency_s: latency_s,
        ..FusionSettings::default()
    };
    settings
        .validate()
        .map_err(|e| usage(format!("--gnss-latency-s {latency_s}: {e}")))?;
    Ok(settings)
}

/// The simulator settings `minutes` and `gnss_hz` describe, checked as `--minutes`.
pub fn sim_config(minutes: f64, gnss_hz: f64) -> Result<SimConfig, Failure> {
    if !(minutes.is_finite() && minutes > 0.0 && minutes <= 240.0) {
        return Err(usage(format!(
            "--minutes must be in (0, 240], got {minutes}"
        )));
    }
    let mut cfg = SimConfig {
        duration_s: minutes * 60.0,
        ..SimConfig::default()
    };
    cfg.gnss.rate_hz = gnss_hz;
    Ok(cfg)
}
