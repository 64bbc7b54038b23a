//! The crate's own log format (`docs/log-format.md`): one record a line, comma-separated,
//! `#` starts a comment line. This file holds the writer; reading goes through the same
//! accounting as every other format; [`parse_line`] parses one line.

use super::decimal;
use super::fields::{self, split_comma};
use super::stats::RejectReason;
use crate::gnss::GnssFix;
use crate::sample::{Record, Truth};
use std::io::{self, Write};

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// Writes one `T,NMEA,<sentence>` line.
pub fn write_nmea<W: Write>(w: &mut W, t_s: f64, sentence: &str) -> io::Result<()> {
    writeln!(w, "{t_s},NMEA,{}", sentence.trim_end_matches(['\r', '\n']))
}

/// Writes one `T,FIX,...` line. The horizontal accuracy field carries `sigma_m`.
pub fn write_fix<W: Write>(w: &mut W, f: &GnssFix) -> io::Result<()> {
    let utc = f
        .utc
        .map(|u| u.to_rfc3339_opts(chrono::SecondsFormat::AutoSi, true))
        .unwrap_or_default();
    writeln!(
        w,
        "{},FIX,{},{},{},{},{},{},{}",
        f.t_s,
        utc,
        f.lat_deg,
        f.lon_deg,
        opt(f.alt_m),
        opt(f.sigma_m),
        opt(f.speed_mps),
        opt(f.course_deg)
    )
}

/// Writes one record as a line of the crate's log format. Floats use Rust's shortest
/// round-trip representation, so reading the line back gives the same `f64`s.
pub fn write_record<W: Write>(w: &mut W, r: &Record) -> io::Result<()> {
    match r {
        Record::Fix(f) => write_fix(w, f),
        Record::Mag { t_s, ut } => writeln!(w, "{t_s},MAG,{},{},{}", ut[0], ut[1], ut[2]),
        Record::Acc { t_s, mps2 } => writeln!(w, "{t_s},ACC,{},{},{}", mps2[0], mps2[1], mps2[2]),
        Record::Gyr { t_s, rad_s } => {
            writeln!(w, "{t_s},GYR,{},{},{}", rad_s[0], rad_s[1], rad_s[2])
        }
        Record::Spd { t_s, mps } => writeln!(w, "{t_s},SPD,{mps}"),
        Record::Heading {
            t_s,
            heading_deg,
            is_true,
        } => {
            // Heading records travel as NMEA heading sentences.
            let body = if *is_true {
                format!("HCHDT,{heading_deg:.1},T")
            } else {
                format!("HCHDM,{heading_deg:.1},M")
            };
            let cs = super::sentence::checksum(&body);
            write_nmea(w, *t_s, &format!("${body}*{cs:02X}"))
        }
        Record::Truth(Truth {
            t_s,
            lat_deg,
            lon_deg,
            heading_deg,
            speed_mps,
        }) => writeln!(
            w,
            "{t_s},TRUTH,{lat_deg},{lon_deg},{},{}",
            opt(*heading_deg),
            opt(*speed_mps)
        ),
    }
}

/// One parsed line of the crate's own log.
#[derive(Debug, Clone, PartialEq)]
pub enum OwnLine<'a> {
    /// `T,NMEA,<sentence>`: the sentence still to be validated.
    Nmea {
        /// Logger time, s.
        t_s: f64,
        /// The NMEA sentence.
        sentence: &'a str,
    },
    /// Any other record.
    Record(Record),
}

#[inline]
fn field_f64(s: &str) -> Result<f64, RejectReason> {
    opt_f64(s)?.ok_or(RejectReason::Malformed)
}

#[inline]
fn opt_f64(s: &str) -> Result<Option<f64>, RejectReason> {
    if s.is_empty() {
        return Ok(None);
    }
    if let Some(v) = decimal::exact(s) {
        return Ok(Some(v));
    }
    // Rust's float syntax, as the writer produces it; `inf` and `NaN` are not values.
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        Ok(_) => Err(RejectReason::OutOfRange),
        Err(_) => Err(RejectReason::Malformed),
    }
}

fn in_range(v: f64, lo: f64, hi: f64) -> Result<f64, RejectReason> {
    if v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(RejectReason::OutOfRange)
    }
}

fn opt_in_range(v: Option<f64>, lo: f64, hi: f64) -> Result<Option<f64>, RejectReason> {
    v.map(|x| in_range(x, lo, hi)).transpose()
}

/// Largest magnitudes accepted for sensor axes: beyond any vehicle sensor's full scale.
pub mod limits {
    /// Magnetometer, µT (Earth's field is below 70 µT; 10 mT saturates any MEMS part).
    pub const MAG_UT: f64 = 10_000.0;
    /// Accelerometer, m/s² (about 100 g).
    pub const ACC_MPS2: f64 = 1_000.0;
    /// Gyroscope, rad/s (about 5700 °/s).
    pub const GYR_RAD_S: f64 = 100.0;
    /// Vehicle speed, m/s.
    pub const SPEED_MPS: f64 = 150.0;
}

/// The `N` comma-separated fields of `s`, [`RejectReason::Malformed`] for another count.
fn fields<const N: usize>(s: &str) -> Result<[&str; N], RejectReason> {
    fields::fields(s).ok_or(RejectReason::Malformed)
}

#[inline]
fn vec3(rest: &str, max: f64) -> Result<[f64; 3], RejectReason> {
    let f = fields::<3>(rest)?;
    let mut v = [0.0; 3];
    for (o, s) in v.iter_mut().zip(f) {
        *o = in_range(field_f64(s)?, -max, max)?;
    }
    Ok(v)
}

/// Parses one non-comment line of the crate's own log.
///
/// # Errors
/// [`RejectReason::Malformed`] for syntax and field counts, [`RejectReason::Unsupported`]
/// for an unknown record type, [`RejectReason::OutOfRange`] for non-finite or implausible
/// values.
#[inline]
pub fn parse_line(line: &str) -> Result<OwnLine<'_>, RejectReason> {
    let (t, rest) = split_comma(line).ok_or(RejectReason::Malformed)?;
    let t_s = field_f64(t)?;
    if t_s < 0.0 {
        return Err(RejectReason::OutOfRange);
    }
    let (kind, rest) = split_comma(rest).unwrap_or((rest, ""));
    if kind == "NMEA" {
        return Ok(OwnLine::Nmea {
            t_s,
            sentence: rest,
        });
    }
    let rec = match kind {
        "FIX" => {
            let f = fields::<7>(rest)?;
            let utc = if f[0].is_empty() {
                None
            } else {
                Some(
                    chrono::DateTime::parse_from_rfc3339(f[0])
                        .map_err(|_| RejectReason::Malformed)?
                        .with_timezone(&chrono::Utc),
                )
            };
            let mut fix = GnssFix::new(
                t_s,
                in_range(field_f64(f[1])?, -90.0, 90.0)?,
                in_range(field_f64(f[2])?, -180.0, 180.0)?,
            );
            fix.utc = utc;
            fix.alt_m = opt_in_range(opt_f64(f[3])?, -1000.0, 50_000.0)?;
            fix.sigma_m = opt_in_range(opt_f64(f[4])?, 0.0, 1e6)?;
            fix.speed_mps = opt_in_range(opt_f64(f[5])?, 0.0, 1000.0)?;
            fix.course_deg = match opt_f64(f[6])? {
                Some(c) if (0.0..360.0).contains(&c) => Some(c),
                Some(_) => return Err(RejectReason::OutOfRange),
                None => None,
            };
            Record::Fix(fix)
        }
        "MAG" => Record::Mag {
            t_s,
            ut: vec3(rest, limits::MAG_UT)?,
        },
        "ACC" => Record::Acc {
            t_s,
            mps2: vec3(rest, limits::ACC_MPS2)?,
        },
        "GYR" => Record::Gyr {
            t_s,
            rad_s: vec3(rest, limits::GYR_RAD_S)?,
        },
        "SPD" => {
            let [mps] = fields::<1>(rest)?;
            Record::Spd {
                t_s,
                mps: in_range(field_f64(mps)?, -limits::SPEED_MPS, limits::SPEED_MPS)?,
            }
        }
        "TRUTH" => {
            let f = fields::<4>(rest)?;
            Record::Truth(Truth {
                t_s,
                lat_deg: in_range(field_f64(f[0])?, -90.0, 90.0)?,
                lon_deg: in_range(field_f64(f[1])?, -180.0, 180.0)?,
                heading_deg: match opt_f64(f[2])? {
                    Some(h) if (0.0..360.0).contains(&h) => Some(h),
                    Some(_) => return Err(RejectReason::OutOfRange),
                    None => None,
                },
                speed_mps: opt_in_range(opt_f64(f[3])?, -limits::SPEED_MPS, limits::SPEED_MPS)?,
            })
        }
        k if !k.is_empty() && k.bytes().all(|c| c.is_ascii_uppercase()) => {
            return Err(RejectReason::Unsupported);
        }
        _ => return Err(RejectReason::Malformed),
    };
    Ok(OwnLine::Record(rec))
}
