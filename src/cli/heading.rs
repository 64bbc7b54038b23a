//! `deadreckon heading`: one compass reading from the command line.

use super::args::{PlaceArgs, parse_date, parse_finite, parse_vec3};
use super::config::{expected_at, load_cal};
use super::error::CliError;
use super::output::emit;
use chrono::NaiveDate;
use clap::Args;
use deadreckon::compass::{Compass, CompassConfig, Declination, Point8};
use std::fmt::Write as _;

/// Arguments of `deadreckon heading`.
#[derive(Args, Debug)]
pub struct HeadingArgs {
    /// Magnetometer reading in the body frame (x forward, y right, z down), any consistent
    /// unit (µT, mG, counts).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    pub mag: [f64; 3],
    /// Accelerometer specific force, m/s², body frame (level at rest: 0,0,-9.81). Without it
    /// the sensor is taken as level.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_vec3)]
    pub accel: Option<[f64; 3]>,
    /// Known declination, degrees east-positive.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite,
          conflicts_with_all = ["lat", "lon"])]
    pub declination: Option<f64>,
    #[command(flatten)]
    pub place: PlaceArgs,
    /// Height above the WGS84 ellipsoid, m (default 0).
    #[arg(long = "alt-m", value_name = "M", allow_hyphen_values = true,
          value_parser = parse_finite, requires = "lat")]
    pub alt_m: Option<f64>,
    /// Date for the model, YYYY-MM-DD (default today, UTC).
    #[arg(long, value_name = "YYYY-MM-DD", value_parser = parse_date, requires = "lat")]
    pub date: Option<NaiveDate>,
    /// Calibration file from `deadreckon calibrate`: its hard/soft-iron correction is applied
    /// to `--mag` (body frame, before levelling), then its deviation curve. When the file is
    /// scaled to µT the field magnitude is checked against the model too.
    #[arg(long, value_name = "FILE")]
    pub cal: Option<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

fn num(x: f64) -> serde_json::Value {
    serde_json::Number::from_f64(x)
        .map(serde_json::Value::Number)
        .unwrap_or(serde_json::Value::Null)
}

/// Runs `deadreckon heading`.
pub fn run(a: &HeadingArgs) -> Result<(), CliError> {
    let mut cfg = CompassConfig {
        // Readings may be in any unit: only the unit-free checks (dip) run.
        check_field_magnitude: false,
        ..CompassConfig::default()
    };
    if let Some(path) = &a.cal {
        load_cal(path)?.apply_to(&mut cfg);
    }
    let mut model = None;
    if let Some(d) = a.declination {
        cfg.declination = Some(Declination::from_deg(d));
    }
    if let Some((lat, lon)) = a.place.lat_lon() {
        let (e, date) = expected_at(lat, lon, a.alt_m, a.date)?;
        cfg.expected = Some(e);
        model = Some((e.model, date));
    }
    let compass = Compass::new(cfg).map_err(|e| CliError::Usage(e.to_string()))?;
    let r = compass
        .read(a.mag, a.accel, None)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let decl = compass.declination();
    let point = r.magnetic.map(|m| Point8::from_heading_deg(m.deg()));
    let flags: Vec<&str> = r.flags.names().collect();
    let mut out = String::new();

    if a.json {
        let v = serde_json::json!({
            "magnetic_heading_deg": r.magnetic.map(|m| num(m.deg())),
            "true_heading_deg": r.true_heading.map(|t| num(t.deg())),
            "point8": point.map(Point8::name),
            "roll_deg": num(r.roll_deg),
            "pitch_deg": num(r.pitch_deg),
            "declination_deg": decl.map(|d| num(d.deg())),
            "flags": flags,
        });
        return emit(&format!("{v}\n"));
    }
    match r.magnetic {
        Some(m) => {
            let _ = writeln!(out, "magnetic heading: {:.1}°", m.deg());
        }
        None => {
            let _ = writeln!(out, "magnetic heading: undefined (no horizontal field)");
        }
    }
    match (r.true_heading, decl) {
        (Some(t), Some(d)) => {
            let src = match model {
                Some((name, date)) => format!("{name}, {date}"),
                None => "given".to_string(),
            };
            let _ = writeln!(
                out,
                "true heading:     {:.1}° (declination {:+.2}°, {src})",
                t.deg(),
                d.deg()
            );
        }
        _ => {
            let _ = writeln!(
                out,
                "true heading:     unknown (give --declination or --lat/--lon)"
            );
        }
    }
    let _ = writeln!(
        out,
        "8-point:          {}",
        point.map(Point8::name).unwrap_or("undefined")
    );
    let _ = writeln!(out, "roll:             {:.1}°", r.roll_deg);
    let _ = writeln!(out, "pitch:            {:.1}°", r.pitch_deg);
    if a.accel.is_none() {
        let _ = writeln!(out, "tilt:             level assumed (no --accel)");
    }
    if !flags.is_empty() {
        let _ = writeln!(out, "flags:            {}", flags.join(" "));
    }
    emit(&out)
}
