//! Merges the cloudpose smartphone driving dataset (an iPhone X running SensorLog, and the
//! car's own CAN logger) into one log of the crate's format, on one clock:
//!
//! `cargo run --release -p deadreckon-tools --bin cloudpose_to_log -- PHONE.csv CAR.csv OUT.log
//! [--car-gps-truth]`
//!
//! - Clock: Unix seconds (UTC). Both files write local time without a zone; the phone's
//!   offset from UTC is the difference between its first `loggingTime(txt)` and
//!   `locationTimestamp_since1970(s)`, rounded to 15 minutes (−05:00 for the Austin drive),
//!   and the car's `Time` is taken in the same zone (the converter prints the median
//!   distance between the two GPS tracks at equal times as a check of that).
//! - From the phone: `FIX` when `locationTimestamp_since1970(s)` changes, at the row's
//!   logging time (UTC = the location timestamp), with speed, course (when ≥ 0) and the
//!   horizontal accuracy (a 68 % radius, written as per-axis σ = radius / 1.515, as the
//!   reader's SensorLog preset does); the phone's own compass as a true heading
//!   (`locationTrueHeading(°)`, when ≥ 0; iOS fuses its magnetometer for it) — SensorLog's
//!   calibrated field `motionMagneticField*` is all zeros in this file, so no `MAG`;
//!   `ACC` = accelerometer (g) × −9.80665 (iOS reports the negative of the specific force);
//!   `GYR` rad/s, phone frame.
//! - From the car: `SPD` = `Speed (MPH)` × 0.44704 m/s (CAN speed; no reverse in this drive).
//!   With `--car-gps-truth`, the car logger's GPS track also becomes `TRUTH` records (an
//!   independent GPS, not ground truth; off by default, so that the drift benchmark scores
//!   against withheld phone fixes).
//!
//! Records are sorted by time. Rows that do not parse are counted and reported on stderr.

use chrono::{DateTime, NaiveDateTime, Utc};
use deadreckon::gnss::GnssFix;
use deadreckon::log::{Record, Truth};
use deadreckon::units::STANDARD_GRAVITY_MPS2;
use std::collections::HashMap;

fn naive_s(s: &str) -> Option<f64> {
    let t = NaiveDateTime::parse_from_str(s.trim(), "%Y-%m-%d %H:%M:%S%.f").ok()?;
    Some(t.and_utc().timestamp_micros() as f64 / 1e6)
}

struct Table {
    cols: HashMap<String, usize>,
    rows: Vec<Vec<String>>,
}

fn table(path: &str) -> Result<Table, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut lines = text.lines();
    let head = lines.next().ok_or_else(|| format!("{path}: empty"))?;
    let cols = head
        .split(',')
        .enumerate()
        .map(|(i, c)| (c.trim().to_string(), i))
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    Ok(Table { cols, rows })
}

impl Table {
    fn col(&self, name: &str) -> Result<usize, String> {
        self.cols
            .get(name)
            .copied()
            .ok_or_else(|| format!("no column {name}"))
    }
}

fn num(row: &[String], i: usize) -> Option<f64> {
    let v: f64 = row.get(i)?.trim().parse().ok()?;
    v.is_finite().then_some(v)
}

/// What the merge did.
#[derive(Debug, Clone, Default)]
pub struct MergeStats {
    /// Phone fixes written.
    pub phone_fixes: usize,
    /// Speed records written.
    pub spd: u64,
    /// The phone's offset from UTC, s.
    pub offset_s: f64,
    /// Rows that did not parse: phone, car.
    pub bad_rows: (u64, u64),
    /// Distances between the phone and car GPS at equal times (±50 ms), m, sorted.
    pub gps_dists_m: Vec<f64>,
}

/// Reads both files and merges them into records sorted by time.
///
/// # Errors
/// A file that cannot be read, or lacks a column.
pub fn merge(
    phone_path: &str,
    car_path: &str,
    truth: bool,
) -> Result<(Vec<Record>, MergeStats), String> {
    let phone = table(phone_path)?;
    let car = table(car_path)?;
    let (c_log, c_fix) = (
        phone.col("loggingTime(txt)")?,
        phone.col("locationTimestamp_since1970(s)")?,
    );
    let (c_lat, c_lon, c_alt) = (
        phone.col("locationLatitude(WGS84)")?,
        phone.col("locationLongitude(WGS84)")?,
        phone.col("locationAltitude(m)")?,
    );
    let (c_v, c_crs, c_hacc, c_hdg) = (
        phone.col("locationSpeed(m/s)")?,
        phone.col("locationCourse(°)")?,
        phone.col("locationHorizontalAccuracy(m)")?,
        phone.col("locationTrueHeading(°)")?,
    );
    let c_acc = [
        phone.col("accelerometerAccelerationX(G)")?,
        phone.col("accelerometerAccelerationY(G)")?,
        phone.col("accelerometerAccelerationZ(G)")?,
    ];
    let c_gyr = [
        phone.col("gyroRotationX(rad/s)")?,
        phone.col("gyroRotationY(rad/s)")?,
        phone.col("gyroRotationZ(rad/s)")?,
    ];
    // The zone: first row's naive logging time minus its location time, to 15 min.
    let offset_s = phone
        .rows
        .iter()
        .find_map(|r| Some(naive_s(r.get(c_log)?)? - num(r, c_fix)?))
        .map(|d| (d / 900.0).round() * 900.0)
        .ok_or("phone file: no row with both times")?;

    let mut out: Vec<Record> = Vec::new();
    let mut bad_phone = 0u64;
    let mut last_fix_time = None;
    let mut phone_fixes: Vec<(f64, f64, f64)> = Vec::new();
    for r in &phone.rows {
        let Some(t) = r.get(c_log).and_then(|s| naive_s(s)).map(|s| s - offset_s) else {
            bad_phone += 1;
            continue;
        };
        if let (Some(ft), Some(lat), Some(lon)) = (num(r, c_fix), num(r, c_lat), num(r, c_lon)) {
            if last_fix_time != Some(ft) && lat.abs() <= 90.0 && lon.abs() <= 180.0 {
                last_fix_time = Some(ft);
                let mut f = GnssFix::new(t, lat, lon);
                f.utc = DateTime::<Utc>::from_timestamp_micros((ft * 1e6).round() as i64);
                f.alt_m = num(r, c_alt).filter(|a| (-1000.0..=50_000.0).contains(a));
                f.speed_mps = num(r, c_v).filter(|v| (0.0..1000.0).contains(v));
                f.course_deg = num(r, c_crs).filter(|c| (0.0..360.0).contains(c));
                f.sigma_m = num(r, c_hacc)
                    .filter(|a| *a > 0.0 && *a < 1e6)
                    .map(|a| a / 1.515);
                phone_fixes.push((t, lat, lon));
                out.push(Record::Fix(f));
            }
        }
        if let Some(h) = num(r, c_hdg).filter(|h| (0.0..360.0).contains(h)) {
            out.push(Record::Heading {
                t_s: t,
                heading_deg: h,
                is_true: true,
            });
        }
        let acc: Option<Vec<f64>> = c_acc.iter().map(|&i| num(r, i)).collect();
        if let Some(a) = acc {
            out.push(Record::Acc {
                t_s: t,
                mps2: [0, 1, 2].map(|k| a[k] * -STANDARD_GRAVITY_MPS2),
            });
        }
        let gyr: Option<Vec<f64>> = c_gyr.iter().map(|&i| num(r, i)).collect();
        if let Some(g) = gyr {
            out.push(Record::Gyr {
                t_s: t,
                rad_s: [g[0], g[1], g[2]],
            });
        }
    }
    let (k_t, k_v) = (car.col("Time")?, car.col("Speed (MPH)")?);
    let (k_lat, k_lon) = (
        car.col("Latitude / Y Position (Degrees)")?,
        car.col("Longitude / X Position (Degrees)")?,
    );
    let mut bad_car = 0u64;
    let mut spd = 0u64;
    let mut dists: Vec<f64> = Vec::new();
    let mut j = 0;
    for r in &car.rows {
        let Some(t) = r.get(k_t).and_then(|s| naive_s(s)).map(|s| s - offset_s) else {
            bad_car += 1;
            continue;
        };
        if let Some(mph) = num(r, k_v).filter(|v| (0.0..300.0).contains(v)) {
            out.push(Record::Spd {
                t_s: t,
                mps: mph * 0.44704,
            });
            spd += 1;
        }
        if let (Some(lat), Some(lon)) = (num(r, k_lat), num(r, k_lon)) {
            if truth {
                out.push(Record::Truth(Truth {
                    t_s: t,
                    lat_deg: lat,
                    lon_deg: lon,
                    heading_deg: None,
                    speed_mps: num(r, k_v).map(|v| v * 0.44704),
                }));
            }
            while j + 1 < phone_fixes.len() && phone_fixes[j + 1].0 <= t {
                j += 1;
            }
            if let Some(&(tp, la, lo)) = phone_fixes.get(j) {
                if (t - tp).abs() < 0.05 {
                    dists.push(deadreckon::geodesy::horizontal_distance_m(la, lo, lat, lon));
                }
            }
        }
    }
    out.sort_by(|a, b| a.t_s().total_cmp(&b.t_s()));
    dists.sort_by(f64::total_cmp);
    Ok((
        out,
        MergeStats {
            phone_fixes: phone_fixes.len(),
            spd,
            offset_s,
            bad_rows: (bad_phone, bad_car),
            gps_dists_m: dists,
        },
    ))
}
