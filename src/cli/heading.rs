//! `deadreckon heading`: one compass reading from the command line.

use super::CliError;
use chrono::NaiveDate;
use clap::Args;
use deadreckon::compass::{Compass, CompassConfig, Declination, ExpectedField, Point8, wmm_field};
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
    /// Latitude, degrees (WGS84), for the declination from the World Magnetic Model.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite,
          requires = "lon")]
    pub lat: Option<f64>,
    /// Longitude, degrees (WGS84).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite,
          requires = "lat")]
    pub lon: Option<f64>,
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

/// Parses `X,Y,Z` into three finite numbers.
pub(crate) fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers X,Y,Z, got {} value(s)",
            parts.len()
        ));
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = parse_finite(p)?;
    }
    Ok(v)
}

/// Parses one finite number.
pub(crate) fn parse_finite(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("'{s}' is not a finite number"))
    }
}

/// Parses `YYYY-MM-DD`.
pub(crate) fn parse_date(s: &str) -> Result<NaiveDate, String> {
    NaiveDate::parse_from_str(s.trim(), "%Y-%m-%d")
        .map_err(|_| format!("'{s}' is not a date YYYY-MM-DD"))
}

/// Today's date, UTC.
pub(crate) fn today_utc() -> NaiveDate {
    chrono::Utc::now().date_naive()
}

/// The expected field at the place the arguments name, as a usage error when the model
/// refuses it (latitude 91, a date outside the model).
pub(crate) fn expected_at(
    lat: f64,
    lon: f64,
    alt_m: Option<f64>,
    date: Option<NaiveDate>,
) -> Result<(ExpectedField, NaiveDate), CliError> {
    let date = date.unwrap_or_else(today_utc);
    let e = wmm_field(lat, lon, alt_m.unwrap_or(0.0), date)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    Ok((e, date))
}

/// Writes the whole output to stdout; a closed pipe is an I/O error, not a panic.
pub(crate) fn emit(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| CliError::Io(format!("cannot write to stdout: {e}")))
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
        super::calibrate::load(path)?.apply_to(&mut cfg);
    }
    let mut model = None;
    if let Some(d) = a.declination {
        cfg.declination = Some(Declination::from_deg(d));
    }
    if let (Some(lat), Some(lon)) = (a.lat, a.lon) {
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
