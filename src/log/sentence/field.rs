//! Strict readers of the fields of a sentence: numbers (no `+`, exponent, `nan` or `inf`),
//! times of day, latitudes and longitudes, dates, and the fix kinds of the mode characters.

use super::{R, Tod};
use crate::gnss::FixKind;
use crate::log::stats::RejectReason;
use chrono::NaiveDate;

const MAX_FIELDS: usize = 40;

/// Fields of the body after the address, split at commas, without allocation.
pub(super) struct Fields<'a> {
    f: [&'a str; MAX_FIELDS],
    pub(super) n: usize,
}

impl<'a> Fields<'a> {
    pub(super) fn split(data: &'a str) -> R<Self> {
        let mut f = [""; MAX_FIELDS];
        let mut n = 0;
        let mut start = 0;
        let b = data.as_bytes();
        // Commas are ASCII, so slicing at them keeps `str` boundaries.
        for (i, &c) in b.iter().enumerate() {
            if c == b',' {
                if n == MAX_FIELDS - 1 {
                    return Err(RejectReason::Malformed);
                }
                f[n] = &data[start..i];
                n += 1;
                start = i + 1;
            }
        }
        f[n] = &data[start..];
        n += 1;
        Ok(Self { f, n })
    }
    /// Field `i`, empty when absent.
    pub(super) fn get(&self, i: usize) -> &'a str {
        if i < self.n { self.f[i] } else { "" }
    }
}

/// Strict decimal number: `-?digits[.digits]` or `-?.digits`; empty is `None`.
pub(crate) fn num(f: &str) -> R<Option<f64>> {
    if f.is_empty() {
        return Ok(None);
    }
    let b = f.as_bytes();
    let neg = b[0] == b'-';
    let start = usize::from(neg);
    let mut digits = 0u32;
    let mut dots = 0;
    let mut frac_digits = 0u32;
    let mut mantissa = 0u64;
    for &c in &b[start..] {
        match c {
            b'0'..=b'9' => {
                digits += 1;
                if dots == 1 {
                    frac_digits += 1;
                }
                mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(c - b'0'));
            }
            b'.' => dots += 1,
            _ => return Err(RejectReason::Malformed),
        }
    }
    if digits == 0 || dots > 1 {
        return Err(RejectReason::Malformed);
    }
    if digits <= 15 {
        // mantissa < 2^53 and 10^k exact: one correctly rounded division, the same value
        // `str::parse` gives.
        const POW10: [f64; 16] = [
            1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
        ];
        let v = mantissa as f64 / POW10[frac_digits as usize];
        return Ok(Some(if neg { -v } else { v }));
    }
    match f.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        Ok(_) => Err(RejectReason::OutOfRange),
        Err(_) => Err(RejectReason::Malformed),
    }
}

/// A number that must lie in `[lo, hi]`.
pub(super) fn num_in(f: &str, lo: f64, hi: f64) -> R<Option<f64>> {
    match num(f)? {
        Some(v) if v >= lo && v <= hi => Ok(Some(v)),
        Some(_) => Err(RejectReason::OutOfRange),
        None => Ok(None),
    }
}

/// Strict unsigned integer; empty is `None`.
pub(super) fn uint(f: &str) -> R<Option<u32>> {
    if f.is_empty() {
        return Ok(None);
    }
    if f.len() > 9 || !f.bytes().all(|c| c.is_ascii_digit()) {
        return Err(RejectReason::Malformed);
    }
    f.parse::<u32>()
        .map(Some)
        .map_err(|_| RejectReason::Malformed)
}

fn digits2(b: &[u8]) -> u64 {
    u64::from(b[0] - b'0') * 10 + u64::from(b[1] - b'0')
}

/// Strict `hhmmss[.f…]` time of day; empty is `None`.
pub(crate) fn tod(f: &str) -> R<Option<Tod>> {
    if f.is_empty() {
        return Ok(None);
    }
    let b = f.as_bytes();
    if b.len() < 6 || !b[..6].iter().all(|c| c.is_ascii_digit()) {
        return Err(RejectReason::Malformed);
    }
    let mut frac_ns = 0u64;
    if b.len() > 6 {
        if b[6] != b'.' || b.len() == 7 || !b[7..].iter().all(|c| c.is_ascii_digit()) {
            return Err(RejectReason::Malformed);
        }
        let mut scale = 100_000_000u64;
        for &c in b[7..].iter().take(9) {
            frac_ns += u64::from(c - b'0') * scale;
            scale /= 10;
        }
    }
    let (h, m, s) = (digits2(&b[0..2]), digits2(&b[2..4]), digits2(&b[4..6]));
    let leap = s == 60 && h == 23 && m == 59;
    if h > 23 || m > 59 || (s > 59 && !leap) {
        return Err(RejectReason::OutOfRange);
    }
    Ok(Some(Tod(((h * 60 + m) * 60 + s) * 1_000_000_000 + frac_ns)))
}

/// Strict `(d)ddmm.m…` plus hemisphere; both empty is `None`.
pub(crate) fn lat_lon_field(v: &str, hemi: &str, is_lat: bool) -> R<Option<f64>> {
    if v.is_empty() && hemi.is_empty() {
        return Ok(None);
    }
    let sign = match (is_lat, hemi) {
        (true, "N") | (false, "E") => 1.0,
        (true, "S") | (false, "W") => -1.0,
        _ => return Err(RejectReason::Malformed),
    };
    let b = v.as_bytes();
    let int_len = b.iter().position(|&c| c == b'.').unwrap_or(b.len());
    if int_len < 3 || b.first() == Some(&b'-') {
        return Err(RejectReason::Malformed);
    }
    let x = match num(v)? {
        Some(x) => x,
        None => return Err(RejectReason::Malformed),
    };
    let deg = (x / 100.0).floor();
    let min = x - deg * 100.0;
    let max = if is_lat { 90.0 } else { 180.0 };
    let d = deg + min / 60.0;
    if min >= 60.0 || d > max {
        return Err(RejectReason::OutOfRange);
    }
    Ok(Some(sign * d))
}

pub(super) fn pos(f: &Fields<'_>, i: usize) -> R<Option<(f64, f64)>> {
    let lat = lat_lon_field(f.get(i), f.get(i + 1), true)?;
    let lon = lat_lon_field(f.get(i + 2), f.get(i + 3), false)?;
    match (lat, lon) {
        (Some(a), Some(o)) => Ok(Some((a, o))),
        (None, None) => Ok(None),
        _ => Err(RejectReason::Malformed),
    }
}

/// Strict `ddmmyy`; two-digit years 83–99 are 19xx, 00–82 are 20xx.
pub(super) fn date_ddmmyy(f: &str) -> R<Option<NaiveDate>> {
    if f.is_empty() {
        return Ok(None);
    }
    let b = f.as_bytes();
    if b.len() != 6 || !b.iter().all(|c| c.is_ascii_digit()) {
        return Err(RejectReason::Malformed);
    }
    let (d, m, y) = (digits2(&b[0..2]), digits2(&b[2..4]), digits2(&b[4..6]));
    let year = if y >= 83 { 1900 + y } else { 2000 + y };
    NaiveDate::from_ymd_opt(year as i32, m as u32, d as u32)
        .map(Some)
        .ok_or(RejectReason::OutOfRange)
}

pub(super) fn hdop_field(f: &str) -> R<Option<f64>> {
    match num(f)? {
        // 0 means "unknown" on many receivers without a fix.
        Some(0.0) => Ok(None),
        Some(v) if v > 0.0 && v < 1000.0 => Ok(Some(v)),
        Some(_) => Err(RejectReason::OutOfRange),
        None => Ok(None),
    }
}

pub(super) fn sats_field(f: &str) -> R<Option<u8>> {
    match uint(f)? {
        Some(v) => u8::try_from(v)
            .map(Some)
            .map_err(|_| RejectReason::OutOfRange),
        None => Ok(None),
    }
}

/// Altitude: syntax errors reject, implausible values are dropped (hazard D9).
pub(super) fn alt_field(f: &str) -> R<Option<f64>> {
    Ok(num(f)?.filter(|v| (-1000.0..=50_000.0).contains(v)))
}

/// Geoid separation: syntax errors reject, implausible values are dropped.
pub(super) fn geoid_sep_field(f: &str) -> R<Option<f64>> {
    Ok(num(f)?.filter(|v| crate::gnss::PLAUSIBLE_GEOID_SEP_M.contains(v)))
}

pub(super) fn speed_knots(f: &str) -> R<Option<f64>> {
    Ok(num_in(f, 0.0, 1000.0)?.map(|kn| kn * 1852.0 / 3600.0))
}

/// Course in `[0, 360)`; exactly 360 is read as 0.
pub(super) fn course_field(f: &str) -> R<Option<f64>> {
    match num_in(f, 0.0, 360.0)? {
        Some(360.0) => Ok(Some(0.0)),
        other => Ok(other),
    }
}

pub(super) fn signed_angle(v: &str, hemi: &str, max: f64) -> R<Option<f64>> {
    let x = match num_in(v, 0.0, max)? {
        Some(x) => x,
        None => return Ok(None),
    };
    match hemi {
        "E" => Ok(Some(x)),
        "W" => Ok(Some(-x)),
        _ => Err(RejectReason::Malformed),
    }
}

/// FAA mode character to a fix kind.
pub(super) fn faa_kind(c: u8) -> R<FixKind> {
    Ok(match c {
        b'A' => FixKind::Gps,
        b'D' | b'P' => FixKind::Dgps,
        b'R' => FixKind::Rtk,
        b'F' => FixKind::RtkFloat,
        b'E' => FixKind::Dr,
        b'M' => FixKind::Manual,
        b'S' => FixKind::Sim,
        b'N' | b'V' => FixKind::None,
        _ => return Err(RejectReason::Malformed),
    })
}

pub(super) fn gga_kind(q: u32) -> R<FixKind> {
    Ok(match q {
        0 => FixKind::None,
        1 | 3 => FixKind::Gps,
        2 | 9 => FixKind::Dgps,
        4 => FixKind::Rtk,
        5 => FixKind::RtkFloat,
        6 => FixKind::Dr,
        7 => FixKind::Manual,
        8 => FixKind::Sim,
        _ => return Err(RejectReason::OutOfRange),
    })
}
