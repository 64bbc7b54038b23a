//! NMEA field formats. Every function writes nothing for a value it cannot format (not
//! finite, out of range), so the field stays empty, as NMEA means "unknown".

use chrono::{DateTime, Datelike, Timelike, Utc};
use core::fmt::{self, Write};

/// Decimals of arc minutes written in latitude and longitude (1e-6 minute ≈ 2 mm).
pub(crate) const MINUTE_DECIMALS: u32 = 6;

/// Latitude `ddmm.mmmmmm,N` or longitude `dddmm.mmmmmm,E` (two fields), rounded to
/// [`MINUTE_DECIMALS`] decimals of a minute with the carry into the degrees.
pub(crate) fn angle(w: &mut impl Write, deg: f64, is_lat: bool) -> fmt::Result {
    let limit = if is_lat { 90.0 } else { 180.0 };
    if !(deg.is_finite() && deg.abs() <= limit) {
        return w.write_str(",");
    }
    let scale = 10u64.pow(MINUTE_DECIMALS);
    let micro_min = libm::round(deg.abs() * 60.0 * scale as f64) as u64;
    let per_deg = 60 * scale;
    let d = micro_min / per_deg;
    let rem = micro_min % per_deg;
    let (m, f) = (rem / scale, rem % scale);
    let hemi = match (is_lat, deg < 0.0) {
        (true, false) => 'N',
        (true, true) => 'S',
        (false, false) => 'E',
        (false, true) => 'W',
    };
    if is_lat {
        write!(w, "{d:02}{m:02}.{f:06},{hemi}")
    } else {
        write!(w, "{d:03}{m:02}.{f:06},{hemi}")
    }
}

/// `utc` rounded to a centisecond (the resolution written).
pub(crate) fn round_cs(utc: DateTime<Utc>) -> Option<DateTime<Utc>> {
    let ms = utc.timestamp_millis();
    let cs = ms.div_euclid(10) + i64::from(ms.rem_euclid(10) >= 5);
    DateTime::from_timestamp_millis(cs.checked_mul(10)?)
}

/// Time of day `hhmmss.ss` of a time already rounded by [`round_cs`].
pub(crate) fn time(w: &mut impl Write, utc: Option<DateTime<Utc>>) -> fmt::Result {
    match utc {
        Some(u) => write!(
            w,
            "{:02}{:02}{:02}.{:02}",
            u.hour(),
            u.minute(),
            u.second(),
            u.timestamp_subsec_millis() / 10
        ),
        None => Ok(()),
    }
}

/// Date `ddmmyy`.
pub(crate) fn date(w: &mut impl Write, utc: Option<DateTime<Utc>>) -> fmt::Result {
    match utc {
        Some(u) => write!(
            w,
            "{:02}{:02}{:02}",
            u.day(),
            u.month(),
            u.year().rem_euclid(100)
        ),
        None => Ok(()),
    }
}

/// A course or heading `[0, 360)` with `decimals` decimals (a value that rounds to 360
/// is written as 0).
pub(crate) fn course(w: &mut impl Write, deg: f64, decimals: usize) -> fmt::Result {
    if !deg.is_finite() {
        return Ok(());
    }
    let scale = libm::pow(10.0, decimals as f64);
    let r = libm::round(deg * scale) / scale;
    let r = if (0.0..360.0).contains(&r) { r } else { 0.0 };
    write!(w, "{r:.decimals$}")
}

/// A non-negative number with `decimals` decimals, empty when not finite or beyond `max`.
pub(crate) fn number(w: &mut impl Write, x: f64, decimals: usize, max: f64) -> fmt::Result {
    if x.is_finite() && x.abs() <= max {
        // `-0.0` prints as `-0.000`: write a plain zero.
        let x = if x == 0.0 { 0.0 } else { x };
        write!(w, "{x:.decimals$}")
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::String;

    fn ang(deg: f64, lat: bool) -> String {
        let mut s = String::new();
        angle(&mut s, deg, lat).unwrap();
        s
    }

    #[test]
    fn angles_round_with_carry() {
        assert_eq!(ang(48.1372, true), "4808.232000,N");
        assert_eq!(ang(-33.5, true), "3330.000000,S");
        assert_eq!(ang(11.5756, false), "01134.536000,E");
        assert_eq!(ang(-0.5, false), "00030.000000,W");
        // 59.99999996 minutes rounds up into the next degree.
        assert_eq!(ang(10.0 + 59.999_999_96 / 60.0, true), "1100.000000,N");
        assert_eq!(ang(f64::NAN, true), ",");
        assert_eq!(ang(91.0, true), ",");
    }

    #[test]
    fn time_and_date_round_to_centiseconds() {
        let u = DateTime::from_timestamp_millis(1_780_300_799_996).unwrap();
        let r = round_cs(u).unwrap();
        let mut s = String::new();
        time(&mut s, Some(r)).unwrap();
        s.push(',');
        date(&mut s, Some(r)).unwrap();
        // 2026-06-01T07:59:59.996 → 08:00:00.00 the same day.
        assert_eq!(s, "080000.00,010626");
    }

    #[test]
    fn numbers() {
        let mut s = String::new();
        number(&mut s, -0.0, 2, 10.0).unwrap();
        s.push(',');
        number(&mut s, 12.345, 1, 10.0).unwrap();
        s.push(',');
        number(&mut s, f64::INFINITY, 1, 10.0).unwrap();
        assert_eq!(s, "0.00,,");
    }
}
