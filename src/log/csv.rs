//! CSV with a column mapping, for phone apps and loggers.
//!
//! A mapping names, for each quantity, the column that holds it, optionally scaled:
//! `time=seconds,lat=latitude,lon=longitude,acc_x=ax*9.80665,...` (on the command line), or
//! the same `key=column` pairs one per line in a small file (`#` comments). Keys:
//!
//! | key | quantity | unit after scaling |
//! |---|---|---|
//! | `time` | sample time (numbers: seconds, scaled; text: ISO-8601 / `yyyy-mm-dd hh:mm:ss[.f][±hh:mm]`) | s since the Unix epoch |
//! | `fix_time` | time of the position (a fix is emitted when it changes) | s |
//! | `lat`, `lon` | position | degrees |
//! | `alt` | altitude | m |
//! | `speed`, `course` | speed and course over ground (negative = unknown, as iOS writes) | m/s, degrees |
//! | `hacc` | horizontal accuracy, 68 % radius (`sigma_m = hacc / 1.515`) | m |
//! | `mag_x` `mag_y` `mag_z` | magnetometer, sensor frame | µT |
//! | `acc_x` `acc_y` `acc_z` | specific force, sensor frame | m/s² |
//! | `gyr_x` `gyr_y` `gyr_z` | rate, sensor frame | rad/s |
//! | `spd` | vehicle speed along its forward axis | m/s |
//!
//! A column is named by its header text, or by `#N`, the N-th column from 1 (for headers
//! that repeat names, as RepoIMU's `X;Y;Z` under each sensor).
//!
//! Options: `sep=;` (default: `,` or `;`, whichever the header has more of), `tz=+hh:mm`
//! or `tz=auto` for text times without an offset (`auto`: the offset, rounded to 15 min,
//! between the first row's `time` and its numeric `fix_time`), `header=N` (the header is
//! the N-th non-comment line, default 1).
//!
//! Without a mapping the reader recognises two apps by their headers: Sensor Logger (one
//! CSV per sensor: `gps.csv` latitude/longitude/..., `magnetometer.csv` mag_x..., `imu.csv`
//! a_x.../w_x...) and SensorLog (one wide CSV: `loggingTime(txt)`,
//! `locationLatitude(WGS84)`, `motionMagneticFieldX(µT)`, `accelerometerAccelerationX(G)`,
//! ...; iOS accelerations are in g with the sign of gravity, so the preset scales them by
//! −9.80665 to get specific force).

use super::stats::RejectReason;
use crate::gnss::GnssFix;
use crate::sample::Record;
use chrono::{DateTime, FixedOffset, NaiveDateTime};
use std::fmt;
use std::str::FromStr;

/// The quantities a mapping can name.
pub(crate) const KEYS: [&str; 18] = [
    "time", "fix_time", "lat", "lon", "alt", "speed", "course", "hacc", "mag_x", "mag_y", "mag_z",
    "acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z", "spd",
];

#[derive(Debug, Clone, PartialEq)]
struct Col {
    name: String,
    scale: f64,
}

/// Time-zone handling for text times without an offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tz {
    /// A fixed offset, seconds east of UTC.
    Fixed(i32),
    /// Estimated from the first row (see the module docs).
    Auto,
}

/// A CSV column mapping.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvMapping {
    cols: Vec<Option<Col>>,
    /// Field separator; `None` picks `,` or `;` from the header.
    pub sep: Option<char>,
    /// Offset for text times without one.
    pub tz: Tz,
    /// Header line number among non-comment lines, from 1.
    pub header: usize,
    /// A preset: mapped columns absent from the header are ignored instead of an error.
    pub lenient: bool,
}

/// A bad mapping.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MappingError(pub String);

impl fmt::Display for MappingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "bad CSV mapping: {}", self.0)
    }
}

impl std::error::Error for MappingError {}

fn key_index(k: &str) -> Option<usize> {
    KEYS.iter().position(|x| *x == k)
}

impl CsvMapping {
    fn empty() -> Self {
        Self {
            cols: vec![None; KEYS.len()],
            sep: None,
            tz: Tz::Fixed(0),
            header: 1,
            lenient: false,
        }
    }

    fn set(&mut self, key: &str, col: &str) -> Result<(), MappingError> {
        let i = key_index(key).ok_or_else(|| {
            MappingError(format!(
                "unknown key `{key}` (want one of {})",
                KEYS.join(" ")
            ))
        })?;
        let (name, scale) = match col.rsplit_once('*') {
            Some((n, s)) => match s.trim().parse::<f64>() {
                Ok(v) if v.is_finite() && v != 0.0 => (n.trim(), v),
                _ => return Err(MappingError(format!("bad scale in `{col}`"))),
            },
            None => (col.trim(), 1.0),
        };
        if name.is_empty() {
            return Err(MappingError(format!("`{key}` names no column")));
        }
        self.cols[i] = Some(Col {
            name: name.to_string(),
            scale,
        });
        Ok(())
    }

    fn col(&self, key: &str) -> Option<&Col> {
        key_index(key).and_then(|i| self.cols[i].as_ref())
    }

    /// The Sensor Logger (Android/iOS app) preset for one of its per-sensor files.
    pub fn sensor_logger() -> Self {
        let mut m = Self::empty();
        m.lenient = true;
        for (k, c) in [
            ("time", "time"),
            ("lat", "latitude"),
            ("lon", "longitude"),
            ("alt", "altitude"),
            ("speed", "speed"),
            ("course", "bearing"),
            ("hacc", "horizontalAccuracy"),
            ("mag_x", "mag_x"),
            ("mag_y", "mag_y"),
            ("mag_z", "mag_z"),
            ("acc_x", "a_x"),
            ("acc_y", "a_y"),
            ("acc_z", "a_z"),
            ("gyr_x", "w_x"),
            ("gyr_y", "w_y"),
            ("gyr_z", "w_z"),
        ] {
            let _ = m.set(k, c);
        }
        m
    }

    /// The SensorLog (iOS app) preset for its wide CSV.
    pub fn sensorlog() -> Self {
        let mut m = Self::empty();
        m.lenient = true;
        m.tz = Tz::Auto;
        let g = "*-9.80665";
        for (k, c) in [
            ("time", "loggingTime(txt)".to_string()),
            ("fix_time", "locationTimestamp_since1970(s)".to_string()),
            ("lat", "locationLatitude(WGS84)".to_string()),
            ("lon", "locationLongitude(WGS84)".to_string()),
            ("alt", "locationAltitude(m)".to_string()),
            ("speed", "locationSpeed(m/s)".to_string()),
            ("course", "locationCourse(°)".to_string()),
            ("hacc", "locationHorizontalAccuracy(m)".to_string()),
            ("mag_x", "motionMagneticFieldX(µT)".to_string()),
            ("mag_y", "motionMagneticFieldY(µT)".to_string()),
            ("mag_z", "motionMagneticFieldZ(µT)".to_string()),
            ("acc_x", format!("accelerometerAccelerationX(G){g}")),
            ("acc_y", format!("accelerometerAccelerationY(G){g}")),
            ("acc_z", format!("accelerometerAccelerationZ(G){g}")),
            ("gyr_x", "gyroRotationX(rad/s)".to_string()),
            ("gyr_y", "gyroRotationY(rad/s)".to_string()),
            ("gyr_z", "gyroRotationZ(rad/s)".to_string()),
        ] {
            let _ = m.set(k, &c);
        }
        m
    }

    /// Picks a preset from a header line, if one fits.
    pub fn preset_for(header: &str) -> Option<Self> {
        let cols: Vec<&str> = header.split([',', ';']).map(str::trim).collect();
        let has = |c: &str| cols.contains(&c);
        if has("loggingTime(txt)") {
            Some(Self::sensorlog())
        } else if has("time")
            && ((has("latitude") && has("longitude")) || has("mag_x") || has("a_x") || has("w_x"))
        {
            Some(Self::sensor_logger())
        } else {
            None
        }
    }
}

impl FromStr for CsvMapping {
    type Err = MappingError;

    /// `key=column[*scale]` pairs separated by commas or newlines; `#` starts a comment
    /// line.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut m = Self::empty();
        for part in s
            .lines()
            .filter(|l| !l.trim_start().starts_with('#'))
            .flat_map(|l| l.split(','))
        {
            let part = part.trim();
            if part.is_empty() {
                continue;
            }
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| MappingError(format!("`{part}`: want key=column")))?;
            let (k, v) = (k.trim(), v.trim());
            match k {
                "sep" => {
                    let mut ch = v.chars();
                    m.sep = match (ch.next(), ch.next()) {
                        (Some(c), None) => Some(c),
                        _ => return Err(MappingError(format!("sep=`{v}`: one character"))),
                    };
                }
                "tz" => m.tz = parse_tz(v)?,
                "header" => {
                    m.header = v
                        .parse::<usize>()
                        .ok()
                        .filter(|n| *n >= 1)
                        .ok_or_else(|| MappingError(format!("header=`{v}`")))?;
                }
                _ => m.set(k, v)?,
            }
        }
        if m.col("time").is_none() {
            return Err(MappingError("no `time` column".into()));
        }
        Ok(m)
    }
}

fn parse_tz(v: &str) -> Result<Tz, MappingError> {
    if v == "auto" {
        return Ok(Tz::Auto);
    }
    if v == "Z" || v == "UTC" {
        return Ok(Tz::Fixed(0));
    }
    let bad = || MappingError(format!("tz=`{v}`: want +hh:mm, Z or auto"));
    let (sign, rest) = match v.as_bytes().first() {
        Some(b'+') => (1, &v[1..]),
        Some(b'-') => (-1, &v[1..]),
        _ => return Err(bad()),
    };
    let (h, m) = rest.split_once(':').unwrap_or((rest, "0"));
    let h: i32 = h.parse().map_err(|_| bad())?;
    let m: i32 = m.parse().map_err(|_| bad())?;
    if h > 14 || m > 59 {
        return Err(bad());
    }
    Ok(Tz::Fixed(sign * (h * 3600 + m * 60)))
}

/// What went wrong with a CSV line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum CsvLineError {
    /// The line is rejected.
    Reject(RejectReason),
    /// The input cannot be read with this mapping (its header lacks a mapped column).
    Fatal(String),
}

impl From<RejectReason> for CsvLineError {
    fn from(r: RejectReason) -> Self {
        CsvLineError::Reject(r)
    }
}

/// CSV reading state: the mapping resolved against the header.
#[derive(Debug, Clone)]
pub(crate) struct CsvState {
    mapping: Option<CsvMapping>,
    sep: char,
    idx: Vec<Option<usize>>,
    rows_before_header: usize,
    have_header: bool,
    tz_s: Option<i32>,
    last_fix_time: Option<f64>,
}

fn parse_text_time(s: &str, tz_s: i32) -> Option<f64> {
    let s = s.trim();
    if let Ok(d) = DateTime::parse_from_rfc3339(s) {
        return Some(d.timestamp_micros() as f64 * 1e-6);
    }
    for f in [
        "%Y-%m-%d %H:%M:%S%.f%:z",
        "%Y-%m-%dT%H:%M:%S%.f%:z",
        "%Y-%m-%d %H:%M:%S%.f%z",
    ] {
        if let Ok(d) = DateTime::<FixedOffset>::parse_from_str(s, f) {
            return Some(d.timestamp_micros() as f64 * 1e-6);
        }
    }
    for f in ["%Y-%m-%d %H:%M:%S%.f", "%Y-%m-%dT%H:%M:%S%.f"] {
        if let Ok(d) = NaiveDateTime::parse_from_str(s, f) {
            return Some(d.and_utc().timestamp_micros() as f64 * 1e-6 - f64::from(tz_s));
        }
    }
    None
}

impl CsvState {
    /// State for a mapping (or presets when `None`).
    pub(crate) fn new(mapping: Option<CsvMapping>) -> Self {
        Self {
            mapping,
            sep: ',',
            idx: vec![None; KEYS.len()],
            rows_before_header: 0,
            have_header: false,
            tz_s: None,
            last_fix_time: None,
        }
    }

    /// Whether the caller gave a mapping.
    pub(crate) fn has_mapping(&self) -> bool {
        self.mapping.is_some()
    }

    fn header(&mut self, line: &str) -> Result<(), CsvLineError> {
        let m = match self.mapping.take() {
            Some(m) => m,
            None => CsvMapping::preset_for(line).ok_or_else(|| {
                CsvLineError::Fatal(
                    "CSV header not recognised: give a column mapping (--map)".to_string(),
                )
            })?,
        };
        self.sep = m.sep.unwrap_or_else(|| {
            if line.matches(';').count() > line.matches(',').count() {
                ';'
            } else {
                ','
            }
        });
        let names: Vec<&str> = line
            .split(self.sep)
            .map(|s| s.trim().trim_matches('"'))
            .collect();
        for (i, c) in m.cols.iter().enumerate() {
            if let Some(c) = c {
                // `#N` names the N-th column (from 1), for headers with repeated names.
                let by_index = c
                    .name
                    .strip_prefix('#')
                    .and_then(|n| n.parse::<usize>().ok())
                    .filter(|n| *n >= 1 && *n <= names.len())
                    .map(|n| n - 1);
                let pos = by_index.or_else(|| names.iter().position(|n| *n == c.name));
                if pos.is_none() && !m.lenient {
                    return Err(CsvLineError::Fatal(format!(
                        "CSV header has no column `{}` (mapped to `{}`)",
                        c.name, KEYS[i]
                    )));
                }
                self.idx[i] = pos;
            }
        }
        if self.idx[0].is_none() {
            return Err(CsvLineError::Fatal(
                "CSV header has no time column".to_string(),
            ));
        }
        if let Tz::Fixed(s) = m.tz {
            self.tz_s = Some(s);
        }
        self.mapping = Some(m);
        self.have_header = true;
        Ok(())
    }

    fn cell<'a>(&self, f: &[&'a str], key: usize) -> Option<&'a str> {
        self.idx[key]
            .and_then(|i| f.get(i))
            .map(|s| s.trim().trim_matches('"'))
            .filter(|s| !s.is_empty())
    }

    fn scale(&self, key: usize) -> f64 {
        self.mapping
            .as_ref()
            .and_then(|m| m.cols[key].as_ref())
            .map(|c| c.scale)
            .unwrap_or(1.0)
    }

    fn num(&self, f: &[&str], key: &str) -> Result<Option<f64>, RejectReason> {
        let k = key_index(key).unwrap_or(0);
        match self.cell(f, k) {
            None => Ok(None),
            Some(s) => match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v * self.scale(k))),
                Ok(_) => Err(RejectReason::OutOfRange),
                Err(_) => Err(RejectReason::Malformed),
            },
        }
    }

    fn vec3(
        &self,
        f: &[&str],
        keys: [&str; 3],
        max: f64,
    ) -> Result<Option<[f64; 3]>, RejectReason> {
        let mut v = [0.0; 3];
        for (o, k) in v.iter_mut().zip(keys) {
            match self.num(f, k)? {
                Some(x) if x.abs() <= max => *o = x,
                Some(_) => return Err(RejectReason::OutOfRange),
                None => return Ok(None),
            }
        }
        Ok(Some(v))
    }

    fn time(&mut self, f: &[&str]) -> Result<f64, RejectReason> {
        let raw = self.cell(f, 0).ok_or(RejectReason::Malformed)?;
        if let Ok(v) = raw.parse::<f64>() {
            return if v.is_finite() {
                Ok(v * self.scale(0))
            } else {
                Err(RejectReason::OutOfRange)
            };
        }
        let tz = match self.tz_s {
            Some(s) => s,
            None => {
                // tz=auto: from this row's numeric fix time.
                let naive = parse_text_time(raw, 0).ok_or(RejectReason::Malformed)?;
                let fix = self.num(f, "fix_time")?.ok_or(RejectReason::Malformed)?;
                let off = ((naive - fix) / 900.0).round() as i32 * 900;
                if off.abs() > 14 * 3600 {
                    return Err(RejectReason::OutOfRange);
                }
                self.tz_s = Some(off);
                off
            }
        };
        parse_text_time(raw, tz).ok_or(RejectReason::Malformed)
    }

    /// Parses one line into the samples of its row.
    ///
    /// # Errors
    /// A rejected row, or a header the mapping does not fit.
    pub(crate) fn parse_line(&mut self, line: &str) -> Result<Vec<Record>, CsvLineError> {
        if line.starts_with('#') {
            return Ok(Vec::new());
        }
        if !self.have_header {
            self.rows_before_header += 1;
            let want = self.mapping.as_ref().map(|m| m.header).unwrap_or(1);
            if self.rows_before_header < want {
                return Ok(Vec::new());
            }
            self.header(line)?;
            return Ok(Vec::new());
        }
        let f: Vec<&str> = line.split(self.sep).collect();
        let t = self.time(&f)?;
        if t < 0.0 {
            return Err(RejectReason::OutOfRange.into());
        }
        let mut out = Vec::new();
        let mut row_fix = None;
        let lat = self.num(&f, "lat")?;
        let lon = self.num(&f, "lon")?;
        if let (Some(lat), Some(lon)) = (lat, lon) {
            let fix_time = self.num(&f, "fix_time")?;
            let new = match fix_time {
                Some(ft) => self.last_fix_time != Some(ft),
                None => true,
            };
            if new {
                if !(-90.0..=90.0).contains(&lat) || !(-180.0..=180.0).contains(&lon) {
                    return Err(RejectReason::OutOfRange.into());
                }
                // The fix is placed on the common clock at the row that brought it (its
                // position time is often a fraction of a second older, and placing it there
                // would put it before the other sensors of the previous row, out of time
                // order); its own time goes to `utc`.
                let ft = fix_time.unwrap_or(t);
                let mut fix = GnssFix::new(t, lat, lon);
                fix.utc = DateTime::from_timestamp_micros((ft * 1e6).round() as i64);
                fix.alt_m = self
                    .num(&f, "alt")?
                    .filter(|a| (-1000.0..=50_000.0).contains(a));
                fix.speed_mps = self.num(&f, "speed")?.filter(|v| *v >= 0.0 && *v < 1000.0);
                fix.course_deg = self
                    .num(&f, "course")?
                    .filter(|c| *c >= 0.0 && *c <= 360.0)
                    .map(crate::angle::wrap_deg_360);
                fix.sigma_m = self
                    .num(&f, "hacc")?
                    .filter(|a| *a > 0.0 && *a < 1e6)
                    .map(|a| a / 1.515);
                self.last_fix_time = fix_time;
                row_fix = Some(fix);
            }
        }
        use super::own::limits;
        if let Some(ut) = self.vec3(&f, ["mag_x", "mag_y", "mag_z"], limits::MAG_UT)? {
            out.push(Record::Mag { t_s: t, ut });
        }
        if let Some(mps2) = self.vec3(&f, ["acc_x", "acc_y", "acc_z"], limits::ACC_MPS2)? {
            out.push(Record::Acc { t_s: t, mps2 });
        }
        if let Some(rad_s) = self.vec3(&f, ["gyr_x", "gyr_y", "gyr_z"], limits::GYR_RAD_S)? {
            out.push(Record::Gyr { t_s: t, rad_s });
        }
        if let Some(v) = self.num(&f, "spd")? {
            if v.abs() > limits::SPEED_MPS {
                return Err(RejectReason::OutOfRange.into());
            }
            out.push(Record::Spd { t_s: t, mps: v });
        }
        // The row's samples in the fusion order of equal times (pipeline::reorder::rank):
        // speed, gyroscope, accelerometer, magnetometer, then the fix.
        out.reverse();
        out.extend(row_fix.map(Record::Fix));
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mapping_parses() {
        let m: CsvMapping = "time=t*0.001, lat=la, lon=lo\nmag_x=mx".parse().unwrap();
        assert_eq!(m.col("time").unwrap().scale, 0.001);
        assert!("lat=x".parse::<CsvMapping>().is_err(), "no time");
        assert!("time=t,bogus=x".parse::<CsvMapping>().is_err());
        assert!("time=t*abc".parse::<CsvMapping>().is_err());
        assert_eq!(parse_tz("-05:00").unwrap(), Tz::Fixed(-18_000));
    }

    #[test]
    fn sensor_logger_rows() {
        let mut s = CsvState::new(None);
        assert!(s.parse_line("time,mag_z,mag_y,mag_x").unwrap().is_empty());
        let r = s
            .parse_line("2023-08-06 10:48:05-04:00,77.8,112.0,-39.9")
            .unwrap();
        assert_eq!(
            r,
            vec![Record::Mag {
                t_s: 1_691_333_285.0,
                ut: [-39.9, 112.0, 77.8]
            }]
        );
        assert_eq!(
            s.parse_line("2023-08-06 10:48:06-04:00,nan,1,1"),
            Err(CsvLineError::Reject(RejectReason::OutOfRange))
        );
    }

    #[test]
    fn columns_by_index_and_second_header_line() {
        let m: CsvMapping = "sep=;,header=2,time=#1,acc_x=#2,acc_y=#3,acc_z=#4"
            .parse()
            .unwrap();
        let mut s = CsvState::new(Some(m));
        assert!(
            s.parse_line("Time (s);IMU Acceleration;;")
                .unwrap()
                .is_empty()
        );
        assert!(s.parse_line(";X;Y;Z").unwrap().is_empty());
        assert_eq!(
            s.parse_line("0.08;-0.07;0.21;9.79").unwrap(),
            vec![Record::Acc {
                t_s: 0.08,
                mps2: [-0.07, 0.21, 9.79]
            }]
        );
    }

    #[test]
    fn unknown_header_is_fatal() {
        let mut s = CsvState::new(None);
        assert!(matches!(s.parse_line("a,b,c"), Err(CsvLineError::Fatal(_))));
    }
}
