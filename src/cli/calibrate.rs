//! `deadreckon calibrate FILE`: hard/soft-iron fit from MAG records, deviation curve from
//! FIX (or NMEA) course while driving straight, the calibration file, and an SVG plot.

use super::args::{FitMethodArg, FormatArg, InputArgs, PlaceArgs, parse_finite};
use super::calibrate_plot;
use super::config::expected_at;
use super::error::CliError;
use super::input::{Source, read_records};
use super::output::emit;
use clap::Args;
use deadreckon::calibration::heading_error_from_z_error_deg;
use deadreckon::calibration::{
    Calibration, DeviationFit, DeviationGate, FitSettings, MIN_DEVIATION_PAIRS, ZOffset, fit,
    fit_auto, z_observed,
};
use deadreckon::calibration::{CalibrationFile, PlaceJson};
use deadreckon::calibration::{CalibrationSamples, looks_like_xyz, parse_xyz};
use deadreckon::compass::ExpectedField;
use std::io::Read as _;

/// Arguments of `deadreckon calibrate`.
///
/// The shared `--lat/--lon`, `--date` and `--format` say what they mean here; `--date` is
/// listed after `--lon`, where it has always been: flattened options are numbered in field
/// order (`--method` 0, `--lat` 1, `--lon` 2, `--out` 3, ...) and ties sort by name.
#[derive(Args, Debug)]
#[command(
    mut_arg("lat", |a| a.help(
        "Latitude of the calibration place, degrees: scales the result to the model's field \
         (µT) and checks it")),
    mut_arg("lon", |a| a.help("Longitude, degrees")),
    mut_arg("date", |a| a.value_name("YYYY-MM-DD").display_order(3).help(
        "Date of the drive, YYYY-MM-DD: for the model, and for logs whose sentences carry \
         no date. Default: the first fix's UTC date, else today")),
    mut_arg("format", |a| a.help("Input format of the log")),
)]
pub struct CalibrateArgs {
    /// Log to calibrate from (any reader format; `-` for stdin; a directory of per-sensor
    /// files), or a plain text file of `x y z` magnetometer readings, one a line.
    pub input: String,
    /// Fit method.
    #[arg(long, value_enum, default_value_t = FitMethodArg::Auto)]
    pub method: FitMethodArg,
    #[command(flatten)]
    pub place: PlaceArgs,
    /// Write the calibration file here (JSON).
    #[arg(long, value_name = "FILE")]
    pub out: Option<String>,
    /// Write an SVG plot of raw and corrected points with the fit.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<String>,
    /// Print the calibration file's content on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub read: InputArgs,
    /// Slowest speed for a course-based deviation pair, m/s.
    #[arg(long, default_value_t = 5.0, value_parser = parse_finite)]
    pub min_speed_mps: f64,
}

/// Reads the input: a plain `x y z` dump (recognised from its first lines when the format
/// is `auto`), else through the reader.
fn read_input(a: &CalibrateArgs) -> Result<CalibrationSamples, CliError> {
    let o = a.read.read_options()?;
    if let Source::File(f, _) = Source::open(&a.input)? {
        let mut buf = vec![0u8; 4096];
        let n = (&f).read(&mut buf).unwrap_or(0);
        let head = String::from_utf8_lossy(&buf[..n]);
        if a.read.format == FormatArg::Auto && looks_like_xyz(&head) {
            let text = std::fs::read_to_string(&a.input)
                .map_err(|e| CliError::Io(format!("{}: {e}", a.input)))?;
            let xyz = parse_xyz(&text).ok_or_else(|| {
                CliError::Usage(format!("{}: a line is not three numbers x y z", a.input))
            })?;
            return Ok(CalibrationSamples::from_mag(xyz));
        }
    }
    let (records, _) = read_records(&a.input, &o)?;
    Ok(CalibrationSamples::from_records(records))
}

/// The tilt at which the `warning:` line prices a z offset error, degrees.
const WARN_TILT_DEG: f64 = 10.0;

/// What the calibration does not know of its z offset, when that matters: a level fit
/// without a place (the z offset unobserved, left at 0), or a 3-D fit whose z offset the
/// data do not pin ([`z_observed`]). With the heading it costs at [`WARN_TILT_DEG`] of tilt.
fn z_warning(cal: &Calibration, settings: &FitSettings) -> Option<String> {
    let per_unit = cal.heading_cost_per_input_unit_deg(WARN_TILT_DEG);
    let h_in = cal.report.fitted_horizontal_ut / cal.correction.soft_iron[2][2].abs();
    let as_large = heading_error_from_z_error_deg(1.0, 1.0, WARN_TILT_DEG);
    match cal.z_offset {
        ZOffset::Unobserved { .. } => Some(format!(
            "the z offset is unobserved: the data are too level to tell it from the vertical \
             field and no place was given, so it is left at 0; each input unit of error in it \
             turns the heading by up to {per_unit:.2}° at {WARN_TILT_DEG:.0}° tilt (a z hard \
             iron as large as the horizontal field, {h_in:.2} input units: up to \
             {as_large:.1}°); give --lat/--lon to take it from the World Magnetic Model"
        )),
        ZOffset::Fitted { sigma_in } if !z_observed(cal, settings) => {
            let cost = match (sigma_in, cal.z_heading_cost_deg(WARN_TILT_DEG)) {
                (Some(s), Some(d)) => format!("±{s:.2} input units (1σ), up to {d:.2}°"),
                _ => "unbounded".to_string(),
            };
            Some(format!(
                "the z offset is poorly observed by this 3-D fit: the data tilt too little; \
                 its error costs the heading at {WARN_TILT_DEG:.0}° tilt: {cost} (each input \
                 unit {per_unit:.2}°); --method auto with --lat/--lon fits it in 2-D \
                 with the World Magnetic Model's field"
            ))
        }
        _ => None,
    }
}

/// Runs `deadreckon calibrate`.
pub fn run(a: &CalibrateArgs) -> Result<(), CliError> {
    let d = read_input(a)?;
    if d.mag.is_empty() {
        return Err(CliError::Usage(format!(
            "{}: no magnetometer samples (MAG records or x y z lines)",
            a.input
        )));
    }
    let date = a.read.date.or_else(|| d.first_fix_date());
    let place: Option<(ExpectedField, PlaceJson)> = match a.place.lat_lon() {
        Some((lat, lon)) => {
            let (e, day) = expected_at(lat, lon, None, date)?;
            Some((
                e,
                PlaceJson {
                    lat_deg: lat,
                    lon_deg: lon,
                    date: day.to_string(),
                },
            ))
        }
        None => None,
    };
    let samples = d.mag_readings();
    let settings = FitSettings::default();
    let expected = place.as_ref().map(|(e, _)| e);
    let cal = match a.method.fit_method() {
        None => fit_auto(&samples, expected, &settings),
        Some(m) => fit(&samples, m, expected, &settings),
    }
    .map_err(|e| CliError::Usage(format!("{}: {e}", a.input)))?;
    if let Some(w) = z_warning(&cal, &settings) {
        eprintln!("warning: {w}");
    }

    let gate = DeviationGate {
        min_speed_mps: a.min_speed_mps,
        ..DeviationGate::default()
    };
    let pairs: Vec<(f64, f64)> = d.deviation_pairs(cal.correction, gate, date).collect();
    let deviation = DeviationFit::fit_pairs(pairs.iter().copied()).ok();
    let file = CalibrationFile::new(&cal, deviation, place.as_ref().map(|(_, p)| p.clone()));
    let text = file.to_json();
    if let Some(path) = &a.out {
        std::fs::write(path, format!("{text}\n"))
            .map_err(|e| CliError::Io(format!("{path}: {e}")))?;
    }
    if let Some(path) = &a.plot {
        calibrate_plot::plot(path, &samples, &cal)
            .map_err(|e| CliError::Io(format!("{path}: {e}")))?;
    }
    if a.json {
        return emit(&format!("{text}\n"));
    }
    let r = &cal.report;
    let mut out = String::new();
    use std::fmt::Write as _;
    let _ = writeln!(out, "method:       {}", cal.method.name());
    let _ = writeln!(
        out,
        "samples:      {} ({} skipped)",
        r.samples, r.samples_skipped
    );
    let h = cal.correction.hard_iron;
    let _ = writeln!(
        out,
        "hard iron:    [{:.3}, {:.3}, {:.3}] (input unit)",
        h[0], h[1], h[2]
    );
    for (i, row) in cal.correction.soft_iron.iter().enumerate() {
        let _ = writeln!(
            out,
            "{}[{:.6}, {:.6}, {:.6}]",
            if i == 0 {
                "soft iron:    "
            } else {
                "              "
            },
            row[0],
            row[1],
            row[2]
        );
    }
    let unit = if cal.scaled_to_place {
        "µT"
    } else {
        "input unit"
    };
    let _ = writeln!(
        out,
        "residual:     {:.3} -> {:.3} (input unit), {:.2} % -> {:.2} % of the field",
        r.residual_before_in, r.residual_after_in, r.residual_before_pct, r.residual_after_pct
    );
    let _ = writeln!(
        out,
        "coverage:     {}/8 and {}/16 heading sectors; direction ratio {:.3}; eigenvalue ratio {:.3}",
        r.coverage_8, r.coverage_16, r.direction_ratio, r.eigenvalue_ratio
    );
    let _ = writeln!(
        out,
        "fitted field: {:.2} {unit} (horizontal {:.2})",
        r.fitted_field_ut, r.fitted_horizontal_ut
    );
    if let (Some(eh), Some(et)) = (r.expected_horizontal_ut, r.expected_total_ut) {
        let _ = writeln!(out, "model field:  {et:.2} µT (horizontal {eh:.2})");
    }
    if let Some(p) = &cal.paper {
        let _ = writeln!(
            out,
            "paper:        Xsf {:.4} Ysf {:.4} Xoff {:.2} Yoff {:.2}",
            p.xsf, p.ysf, p.xoff, p.yoff
        );
    }
    match &file.deviation {
        Some(dv) => {
            let _ = writeln!(
                out,
                "deviation:    A {:+.2} B {:+.2} C {:+.2} D {:+.2} E {:+.2} deg from {} course pairs; RMS vs course {:.2}° -> {:.2}° (table {:.2}°){}",
                dv.curve.a_deg,
                dv.curve.b_deg,
                dv.curve.c_deg,
                dv.curve.d_deg,
                dv.curve.e_deg,
                dv.stats.samples,
                dv.stats.rms_before_deg,
                dv.stats.rms_after_deg,
                dv.stats.rms_after_table_deg,
                if dv.stats.full_curve {
                    ""
                } else {
                    " (constant only: too few headings)"
                }
            );
        }
        None => {
            let _ = writeln!(
                out,
                "deviation:    none ({} course pairs while moving straight with a known declination; need {MIN_DEVIATION_PAIRS})",
                pairs.len()
            );
        }
    }
    emit(&out)
}
