//! Converts a GENIVI positioning log (`<ms>$GVxxx,...`, the log-replayer's v1 format, fields
//! separated by `,` or `;`) into the crate's own log:
//!
//! `cargo run --release -p deadreckon-tools --bin genivi_to_log -- IN.gvsl OUT.log [--date YYYY-MM-DD]
//! [--fix-sigma-m M] [--reverse-code N] [--with-course]`
//!
//! What is read (the GENIVI Munich log, `../shared/data/real/genivi/logfile-munich1.gvsl`):
//! - `GVVEHSP;<status>;<km/h>`: CAN vehicle speed → `SPD` in m/s, signed by the latest
//!   `GVDRVDIR,<status>,<code>`. In the Munich log code 1 is forward (every sample above
//!   2.1 km/h, GPS course agreeing), 2 comes only at standstill (mean speed 0.003 km/h) and 0
//!   only for 0.7 s while pulling away (0.2 → 2.1 km/h, continuous into code 1): none is
//!   reverse. `--reverse-code N` names the code that means reverse, if a log has one.
//! - `GVGYRO,<status>,<yaw deg/s>,<x>`: yaw rate, counter-clockwise positive → `GYR` with
//!   `z = −rate` in rad/s (the crate's yaw rate is positive turning right about body z down),
//!   x = y = 0 (not measured).
//! - `GVGPSP,<status>,<lat>,<lon>,<x>` with the `GVGPSC,<status>,<speed m/s>,<course deg>,<x>`
//!   of the same epoch (within 0.5 s) → `FIX`. Positions have 4 decimals (11 m north, 7 m
//!   east at 48° N); `--fix-sigma-m` is the per-axis 1σ written as the accuracy (default 11).
//!   The `GVGPSC` speed is written; its heading is not, unless `--with-course`: in the Munich
//!   log it sits a steady 76° (σ 3.7° over 10 s baselines) clockwise of the direction in
//!   which the positions move (5.4 km due south along one road, at the GPSC speed), so one
//!   of the two is not what it claims, and the positions are what the filter is scored on.
//! - `GVODO` (odometer) is counted and not converted.
//!
//! Time: `T` is the log's millisecond clock in seconds. The log carries no date and no time
//! of day; `--date` (default 2009-04-01, the day of the NMEA log from the same archive) gives
//! the fixes a nominal UTC of that day's midnight plus the clock, so that date-dependent
//! models (declination) have a date. The time of day is not known.
//!
//! Lines that do not parse are counted by message type and reported on stderr; records come
//! out sorted by time (the log prints a few `GVGPSC` lines before the `GVGPSP` of a slightly
//! earlier time).

use chrono::{DateTime, NaiveDate, Utc};
use deadreckon::gnss::GnssFix;
use deadreckon::log::Record;
use std::collections::BTreeMap;
use std::io::BufRead;

/// One parsed GENIVI line.
enum Line {
    Speed { t_ms: u64, kmh: f64 },
    Dir { code: i64 },
    Gyro { t_ms: u64, dps: f64 },
    Pos { t_ms: u64, lat: f64, lon: f64 },
    Course { t_ms: u64, mps: f64, deg: f64 },
    Other,
}

fn num(s: Option<&str>) -> Option<f64> {
    let v: f64 = s?.trim().parse().ok()?;
    v.is_finite().then_some(v)
}

fn parse(line: &str) -> Option<(String, Line)> {
    let (t, rest) = line.trim().split_once('$')?;
    let t_ms: u64 = t.trim().parse().ok()?;
    let mut f = rest.split([',', ';']);
    let id = f.next()?.to_string();
    let l = match id.as_str() {
        "GVVEHSP" => {
            f.next()?;
            Line::Speed {
                t_ms,
                kmh: num(f.next())?,
            }
        }
        "GVDRVDIR" => {
            f.next()?;
            Line::Dir {
                code: f.next()?.trim().parse().ok()?,
            }
        }
        "GVGYRO" => {
            f.next()?;
            Line::Gyro {
                t_ms,
                dps: num(f.next())?,
            }
        }
        "GVGPSP" => {
            f.next()?;
            let lat = num(f.next())?;
            let lon = num(f.next())?;
            if lat.abs() > 90.0 || lon.abs() > 180.0 {
                return None;
            }
            Line::Pos { t_ms, lat, lon }
        }
        "GVGPSC" => {
            f.next()?;
            let mps = num(f.next())?;
            let deg = num(f.next())?;
            if !(0.0..1000.0).contains(&mps) || !(0.0..=360.0).contains(&deg) {
                return None;
            }
            Line::Course {
                t_ms,
                mps,
                deg: deg % 360.0,
            }
        }
        _ => Line::Other,
    };
    Some((id, l))
}

/// Converter settings (see the module docs).
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Date for the nominal UTC.
    pub date: NaiveDate,
    /// Per-axis 1σ of a fix, m.
    pub sigma_m: f64,
    /// The `GVDRVDIR` code that means reverse, if any.
    pub reverse_code: Option<i64>,
    /// Write the `GVGPSC` heading as the fix's course.
    pub with_course: bool,
}

/// Lines read and lines that did not parse, by message type.
pub type Counts = BTreeMap<String, (u64, u64)>;

/// Converts a GENIVI log into records sorted by time.
pub fn convert<R: BufRead>(input: R, o: &Options) -> (Vec<Record>, Counts) {
    let (date, sigma_m, reverse_code, with_course) =
        (o.date, o.sigma_m, o.reverse_code, o.with_course);
    let midnight: DateTime<Utc> = date.and_hms_opt(0, 0, 0).unwrap_or_default().and_utc();

    let mut records: Vec<(u64, Record)> = Vec::new();
    let mut counts: Counts = BTreeMap::new();
    let mut sign = 1.0_f64;
    let mut pos: Option<(u64, f64, f64)> = None;
    let mut course: Option<(u64, f64, f64)> = None;
    let fix = |t_ms: u64, lat: f64, lon: f64, c: Option<(f64, f64)>| {
        let t_s = t_ms as f64 / 1000.0;
        let mut fx = GnssFix::new(t_s, lat, lon);
        fx.utc = midnight.checked_add_signed(chrono::Duration::milliseconds(t_ms as i64));
        fx.sigma_m = Some(sigma_m);
        if let Some((v, c)) = c {
            fx.speed_mps = Some(v);
            if with_course {
                fx.course_deg = Some(c);
            }
        }
        (t_ms, Record::Fix(fx))
    };
    for line in input.lines() {
        let Ok(line) = line else {
            counts.entry("unreadable".into()).or_default().1 += 1;
            break;
        };
        if line.trim().is_empty() {
            continue;
        }
        let Some((id, l)) = parse(&line) else {
            let id = line
                .split_once('$')
                .map(|(_, r)| r.split([',', ';']).next().unwrap_or("").to_string())
                .unwrap_or_else(|| "?".into());
            counts.entry(id).or_default().1 += 1;
            continue;
        };
        counts.entry(id).or_default().0 += 1;
        match l {
            Line::Speed { t_ms, kmh } => records.push((
                t_ms,
                Record::Spd {
                    t_s: t_ms as f64 / 1000.0,
                    mps: sign * kmh / 3.6,
                },
            )),
            Line::Dir { code } => {
                sign = if Some(code) == reverse_code {
                    -1.0
                } else {
                    1.0
                }
            }
            Line::Gyro { t_ms, dps } => records.push((
                t_ms,
                Record::Gyr {
                    t_s: t_ms as f64 / 1000.0,
                    rad_s: [0.0, 0.0, -dps.to_radians()],
                },
            )),
            Line::Pos { t_ms, lat, lon } => {
                // A position with the course of its epoch, if that came first.
                match course.take() {
                    Some((tc, v, c)) if tc.abs_diff(t_ms) <= 500 => {
                        records.push(fix(t_ms, lat, lon, Some((v, c))));
                    }
                    _ => {
                        if let Some((tp, la, lo)) = pos.take() {
                            records.push(fix(tp, la, lo, None));
                        }
                        pos = Some((t_ms, lat, lon));
                    }
                }
            }
            Line::Course { t_ms, mps, deg } => match pos.take() {
                Some((tp, la, lo)) if tp.abs_diff(t_ms) <= 500 => {
                    records.push(fix(tp, la, lo, Some((mps, deg))));
                }
                other => {
                    if let Some((tp, la, lo)) = other {
                        records.push(fix(tp, la, lo, None));
                    }
                    course = Some((t_ms, mps, deg));
                }
            },
            Line::Other => {}
        }
    }
    if let Some((tp, la, lo)) = pos.take() {
        records.push(fix(tp, la, lo, None));
    }
    records.sort_by_key(|(t, _)| *t);
    (records.into_iter().map(|(_, r)| r).collect(), counts)
}
