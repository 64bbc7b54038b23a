//! `deadreckon calibrate FILE`: hard/soft-iron fit from MAG records, deviation curve from
//! FIX (or NMEA) course while driving straight, the calibration file, and an SVG plot.

use super::CliError;
use super::heading::{emit, parse_date, parse_finite};
use super::input::{Source, read_records};
use chrono::NaiveDate;
use clap::Args;
use deadreckon::calibration::deviation::{DeviationFit, DeviationGate};
use deadreckon::calibration::file::{CalibrationFile, PlaceJson};
use deadreckon::calibration::{Calibration, FitMethod, FitSettings, fit, fit_auto};
use deadreckon::compass::tilt::{Tilt, level_field, tilt_from_accel};
use deadreckon::compass::{ExpectedField, wmm_declination, wmm_field};
use deadreckon::log::{Format, ReadOptions, Record};
use std::io;

/// Arguments of `deadreckon calibrate`.
#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// Log to calibrate from (any reader format; `-` for stdin; a directory of per-sensor
    /// files), or a plain text file of `x y z` magnetometer readings, one a line.
    pub input: String,
    /// Fit method.
    #[arg(long, default_value = "auto",
          value_parser = ["auto", "minmax", "ellipse", "sphere", "ellipsoid", "ellipsoid_diagonal"])]
    pub method: String,
    /// Latitude of the calibration place, degrees: scales the result to the model's field
    /// (µT) and checks it.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite,
          requires = "lon")]
    pub lat: Option<f64>,
    /// Longitude, degrees.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = parse_finite,
          requires = "lat")]
    pub lon: Option<f64>,
    /// Date of the drive, YYYY-MM-DD: for the model, and for logs whose sentences carry no
    /// date. Default: the first fix's UTC date, else today.
    #[arg(long, value_name = "YYYY-MM-DD", value_parser = parse_date)]
    pub date: Option<NaiveDate>,
    /// Write the calibration file here (JSON).
    #[arg(long, value_name = "FILE")]
    pub out: Option<String>,
    /// Write an SVG plot of raw and corrected points with the fit.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<String>,
    /// Print the calibration file's content on stdout.
    #[arg(long)]
    pub json: bool,
    /// Input format of the log.
    #[arg(long, default_value = "auto", value_parser = ["auto", "nmea", "log", "gnsslogger", "csv"])]
    pub format: String,
    /// CSV column mapping: `key=column[*scale],...`, or `@FILE` with one pair a line.
    #[arg(long)]
    pub map: Option<String>,
    /// Sensor mounting: an axis remap (`x=-z,y=x,z=-y`) or `rpy=ROLL,PITCH,YAW` degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub mount: Option<String>,
    /// Slowest speed for a course-based deviation pair, m/s.
    #[arg(long, default_value_t = 5.0, value_parser = parse_finite)]
    pub min_speed_mps: f64,
}

/// The samples a log gives the calibration.
#[derive(Debug, Default)]
pub struct CalData {
    /// (t, mag) in the body frame, input unit.
    pub mag: Vec<(f64, [f64; 3])>,
    /// (t, accel) m/s².
    pub acc: Vec<(f64, [f64; 3])>,
    /// GNSS epochs.
    pub fixes: Vec<deadreckon::gnss::GnssFix>,
}

/// Plain `x y z` lines (whitespace or comma separated, `#` comments): a raw magnetometer dump.
/// Returns `None` when any non-comment line is not three numbers.
pub fn parse_xyz(text: &str) -> Option<Vec<[f64; 3]>> {
    let mut out = Vec::new();
    for line in text.lines() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = l
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()?;
        if v.len() != 3 {
            return None;
        }
        out.push([v[0], v[1], v[2]]);
    }
    Some(out)
}

fn read_options(a: &CalibrateArgs) -> Result<ReadOptions, CliError> {
    let mut o = ReadOptions {
        format: a.format.parse::<Format>().map_err(CliError::Usage)?,
        ..Default::default()
    };
    if let Some(d) = a.date {
        o.epoch.time.date = Some(d);
    }
    if let Some(m) = &a.mount {
        o.mount = super::input::parse_mount(m)?;
    }
    if let Some(m) = &a.map {
        o.csv = Some(super::input::parse_map(m)?);
    }
    Ok(o)
}

/// Reads the input: through `crate::log`, or as a plain `x y z` dump.
fn read_input(a: &CalibrateArgs) -> Result<CalData, CliError> {
    let o = read_options(a)?;
    let records = match Source::open(&a.input)? {
        Source::Dir(_) => read_records(&a.input, &o)?.0,
        Source::Stdin => {
            deadreckon::log::read_all(io::stdin().lock(), &o)
                .map_err(|e| CliError::Io(format!("stdin: {e}")))?
                .0
        }
        Source::File(f, _) => {
            // A plain `x y z` dump is recognised from its first lines; anything else streams
            // through the reader.
            let mut head = String::new();
            {
                use std::io::Read as _;
                let mut buf = vec![0u8; 4096];
                let n = (&f).read(&mut buf).unwrap_or(0);
                head.push_str(&String::from_utf8_lossy(&buf[..n]));
            }
            let first_lines: String = head.lines().take(5).collect::<Vec<_>>().join("\n");
            let looks_xyz =
                a.format == "auto" && parse_xyz(&first_lines).is_some_and(|v| !v.is_empty());
            if looks_xyz {
                let text = std::fs::read_to_string(&a.input)
                    .map_err(|e| CliError::Io(format!("{}: {e}", a.input)))?;
                let xyz = parse_xyz(&text).ok_or_else(|| {
                    CliError::Usage(format!("{}: a line is not three numbers x y z", a.input))
                })?;
                return Ok(CalData {
                    mag: xyz
                        .into_iter()
                        .enumerate()
                        .map(|(i, m)| (i as f64, m))
                        .collect(),
                    ..CalData::default()
                });
            }
            let f = std::fs::File::open(&a.input)
                .map_err(|e| CliError::Io(format!("{}: {e}", a.input)))?;
            deadreckon::log::read_all(io::BufReader::with_capacity(1 << 16, f), &o)
                .map_err(|e| CliError::Io(format!("{}: {e}", a.input)))?
                .0
        }
    };
    let mut d = CalData::default();
    for r in records {
        match r {
            Record::Mag { t_s, ut } => d.mag.push((t_s, ut)),
            Record::Acc { t_s, mps2 } => d.acc.push((t_s, mps2)),
            Record::Fix(f) => d.fixes.push(f),
            _ => {}
        }
    }
    d.mag.sort_by(|x, y| x.0.total_cmp(&y.0));
    d.acc.sort_by(|x, y| x.0.total_cmp(&y.0));
    d.fixes.sort_by(|x, y| x.t_s.total_cmp(&y.t_s));
    Ok(d)
}

/// The sample of a time-sorted series nearest to `t`, within `max_dt_s`.
fn nearest(series: &[(f64, [f64; 3])], t: f64, max_dt_s: f64) -> Option<[f64; 3]> {
    let i = series.partition_point(|(ts, _)| *ts < t);
    [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|k| series.get(k))
        .filter(|(ts, _)| (ts - t).abs() <= max_dt_s)
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        .map(|(_, v)| *v)
}

/// Pairs of (compass heading with the fitted correction, GNSS course made magnetic) while
/// moving straight, and the deviation fit over them.
pub fn deviation_pairs(
    d: &CalData,
    cal: &Calibration,
    gate: &DeviationGate,
    date: Option<NaiveDate>,
) -> Vec<(f64, f64)> {
    let mut pairs = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    for f in &d.fixes {
        let (Some(course), Some(speed)) = (f.course_deg, f.speed_mps) else {
            prev = None;
            continue;
        };
        let rate = match prev {
            Some((t0, c0)) if f.t_s > t0 => deadreckon::angle::diff_deg(course, c0) / (f.t_s - t0),
            _ => f64::INFINITY,
        };
        prev = Some((f.t_s, course));
        if !gate.accept(speed, rate) {
            continue;
        }
        // The model's declination at the fix; else the receiver's magnetic variation.
        let decl_deg = f
            .utc
            .map(|u| u.date_naive())
            .or(date)
            .and_then(|day| wmm_declination(f.lat_deg, f.lon_deg, f.alt_m.unwrap_or(0.0), day).ok())
            .map(|d| d.deg())
            .or(f.mag_var_deg.filter(|v| v.is_finite()));
        let Some(decl_deg) = decl_deg else {
            continue;
        };
        let Some(m) = nearest(&d.mag, f.t_s, 0.5) else {
            continue;
        };
        let tilt = nearest(&d.acc, f.t_s, 0.5)
            .and_then(|a| tilt_from_accel(a).ok())
            .unwrap_or(Tilt::LEVEL);
        let lv = level_field(cal.correction.apply(m), tilt);
        if lv[0] == 0.0 && lv[1] == 0.0 {
            continue;
        }
        let compass = deadreckon::angle::wrap_deg_360((-lv[1]).atan2(lv[0]).to_degrees());
        let reference = deadreckon::angle::wrap_deg_360(course - decl_deg);
        pairs.push((compass, reference));
    }
    pairs
}

fn usage<E: std::fmt::Display>(e: E) -> CliError {
    CliError::Usage(e.to_string())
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
    let date = a
        .date
        .or_else(|| d.fixes.iter().find_map(|f| f.utc.map(|u| u.date_naive())));
    let place: Option<(ExpectedField, PlaceJson)> = match (a.lat, a.lon) {
        (Some(lat), Some(lon)) => {
            let day = date.unwrap_or_else(super::heading::today_utc);
            let e = wmm_field(lat, lon, 0.0, day).map_err(usage)?;
            Some((
                e,
                PlaceJson {
                    lat_deg: lat,
                    lon_deg: lon,
                    date: day.to_string(),
                },
            ))
        }
        _ => None,
    };
    let samples: Vec<[f64; 3]> = d.mag.iter().map(|(_, m)| *m).collect();
    let settings = FitSettings::default();
    let expected = place.as_ref().map(|(e, _)| e);
    let cal = match a.method.as_str() {
        "auto" => fit_auto(&samples, expected, &settings),
        name => {
            let m = FitMethod::from_name(name)
                .ok_or_else(|| CliError::Usage(format!("--method {name}: unknown")))?;
            fit(&samples, m, expected, &settings)
        }
    }
    .map_err(|e| CliError::Usage(format!("{}: {e}", a.input)))?;

    let gate = DeviationGate {
        min_speed_mps: a.min_speed_mps,
        ..DeviationGate::default()
    };
    let pairs = deviation_pairs(&d, &cal, &gate, date);
    let deviation = if pairs.len() >= 10 {
        DeviationFit::fit_pairs(pairs.iter().copied()).ok()
    } else {
        None
    };
    let file = CalibrationFile::new(&cal, deviation, place.as_ref().map(|(_, p)| p.clone()));
    let text = file.to_json();
    if let Some(path) = &a.out {
        std::fs::write(path, format!("{text}\n"))
            .map_err(|e| CliError::Io(format!("{path}: {e}")))?;
    }
    if let Some(path) = &a.plot {
        super::calibrate_plot::plot(path, &samples, &cal)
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
                dv.a_deg,
                dv.b_deg,
                dv.c_deg,
                dv.d_deg,
                dv.e_deg,
                dv.samples,
                dv.rms_before_deg,
                dv.rms_after_deg,
                dv.rms_after_table_deg,
                if dv.full_curve {
                    ""
                } else {
                    " (constant only: too few headings)"
                }
            );
        }
        None => {
            let _ = writeln!(
                out,
                "deviation:    none ({} course pairs while moving straight with a known declination; need 10)",
                pairs.len()
            );
        }
    }
    emit(&out)
}

/// Pipeline settings with a calibration file's correction and deviation curve.
pub fn pipeline_with_cal(
    path: &str,
    mut cfg: deadreckon::pipeline::PipelineConfig,
) -> Result<deadreckon::pipeline::PipelineConfig, CliError> {
    let f = load(path)?;
    cfg.compass.iron = f.correction();
    cfg.compass.deviation = f.deviation_curve();
    cfg.compass.check_field_magnitude = f.is_ut();
    Ok(cfg)
}

/// Reads and validates a calibration file.
pub fn load(path: &str) -> Result<CalibrationFile, CliError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| CliError::Io(format!("--cal {path}: {e}")))?;
    CalibrationFile::from_json(&text).map_err(|e| CliError::Usage(format!("--cal {path}: {e}")))
}
