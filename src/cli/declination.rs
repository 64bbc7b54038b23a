//! `deadreckon declination`: the World Magnetic Model at a place and date.

use super::args::{parse_date, parse_finite};
use super::config::expected_at;
use super::error::CliError;
use super::output::emit;
use chrono::NaiveDate;
use clap::Args;
use std::fmt::Write as _;

/// Arguments of `deadreckon declination`.
#[derive(Args, Debug)]
pub struct DeclinationArgs {
    /// Latitude, degrees (WGS84, north-positive).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite)]
    pub lat: f64,
    /// Longitude, degrees (WGS84, east-positive; 0–360 accepted).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite)]
    pub lon: f64,
    /// Height above the WGS84 ellipsoid, m (default 0).
    #[arg(long = "alt-m", value_name = "M", allow_hyphen_values = true, value_parser = parse_finite)]
    pub alt_m: Option<f64>,
    /// Date, YYYY-MM-DD (default today, UTC).
    #[arg(long, value_name = "YYYY-MM-DD", value_parser = parse_date)]
    pub date: Option<NaiveDate>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `deadreckon declination`.
pub fn run(a: &DeclinationArgs) -> Result<(), CliError> {
    let (e, date) = expected_at(a.lat, a.lon, a.alt_m, a.date)?;
    if a.json {
        let v = serde_json::json!({
            "declination_deg": e.declination_deg,
            "inclination_deg": e.inclination_deg,
            "horizontal_nt": e.horizontal_nt,
            "total_nt": e.total_nt,
            "north_nt": e.north_nt,
            "east_nt": e.east_nt,
            "down_nt": e.down_nt,
            "declination_sigma_deg": e.declination_sigma_deg,
            "model": e.model,
        });
        return emit(&format!("{v}\n"));
    }
    let mut out = String::new();
    let ew = if e.declination_deg >= 0.0 { "E" } else { "W" };
    let _ = writeln!(
        out,
        "declination: {:+.2}° ({:.2}° {ew}) ± {:.2}° (1σ)",
        e.declination_deg,
        e.declination_deg.abs(),
        e.declination_sigma_deg
    );
    let _ = writeln!(
        out,
        "inclination: {:+.2}° (positive down)",
        e.inclination_deg
    );
    let _ = writeln!(out, "horizontal:  {:.1} nT", e.horizontal_nt);
    let _ = writeln!(out, "total:       {:.1} nT", e.total_nt);
    let _ = writeln!(
        out,
        "north/east/down: {:.1} / {:.1} / {:.1} nT",
        e.north_nt, e.east_nt, e.down_nt
    );
    let _ = writeln!(
        out,
        "model:       {} at {:.5}, {:.5}, {} m, {date}",
        e.model,
        a.lat,
        a.lon,
        a.alt_m.unwrap_or(0.0)
    );
    emit(&out)
}
