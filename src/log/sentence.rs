//! NMEA 0183 sentence validation and parsing.
//!
//! Every sentence passes an envelope check first: `$` or `!`, a `*hh` checksum that matches
//! (hex digits, either case; `*+3` is malformed), nothing after the checksum, no `*` in the
//! body, an address of a two-character talker (letters or digits: `GP`, `GN`, `24`) and a
//! three-letter type. Proprietary (`$P...`) and encapsulated (`!AIVDM`) sentences are
//! well-formed but unsupported.
//!
//! GGA, RMC, GNS, GSA, GST and ZDA must also be accepted by [`nmea::parse_str`] (the
//! stateless parser; `nmea::Nmea` is never used, see `hazards.md`). Because that parser
//! accepts NaN, `inf`, exponents, out-of-range values and `0927nan` times, the values are
//! then read again from the raw fields under strict rules:
//! - a number is `-?digits[.digits]` (or `.digits`): no `+`, no exponent, no `nan`/`inf`;
//! - a time is `hhmmss[.f…]` with hh < 24, mm < 60, ss < 60, or ss = 60 at 23:59 (a leap
//!   second, which `nmea` rejects: such a sentence is re-checked by `nmea` with second 59);
//!   fractions beyond nanoseconds are truncated, so `235959.9999999999` stays in second 59;
//! - latitude `ddmm.m…` ≤ 90°, longitude `dddmm.m…` ≤ 180°, minutes < 60, hemisphere letter
//!   required;
//! - two-digit RMC (and, leniently, ZDA) years 83–99 are 19xx, 00–82 are 20xx; ZDA years
//!   outside 1980–2200 are out of range.
//!
//! VTG (the crate drops a km/h-only speed), GLL (the crate rejects NMEA 2.x lines without a
//! mode field) and the heading sentences HDG, HDM, HDT and THS (missing or incomplete in
//! the crate) are parsed here entirely.
//!
//! Lower-case checksum hex digits are accepted (NMEA says upper case; receivers differ).

use super::stats::RejectReason;
use crate::gnss::FixKind;
use chrono::NaiveDate;

/// Nanoseconds in a day.
pub(crate) const DAY_NS: u64 = 86_400_000_000_000;

/// Time of day, UTC: nanoseconds since midnight. A leap second `23:59:60.f` is
/// `DAY_NS + f`, so ordering stays natural.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Tod(pub u64);

impl Tod {
    /// Whether this is inside a leap second (23:59:60).
    pub fn is_leap(self) -> bool {
        self.0 >= DAY_NS
    }
}

/// A validated GGA: time, position and fix data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gga {
    /// Time of day.
    pub tod: Option<Tod>,
    /// Latitude and longitude, degrees.
    pub pos: Option<(f64, f64)>,
    /// Fix kind from the quality digit.
    pub kind: FixKind,
    /// Satellites used.
    pub sats: Option<u8>,
    /// Horizontal dilution of precision.
    pub hdop: Option<f64>,
    /// Altitude above mean sea level, m (`None` when outside −1000…50 000 m).
    pub alt_m: Option<f64>,
    /// Geoid separation, m (`None` when empty or implausible).
    pub geoid_sep_m: Option<f64>,
}

/// A validated RMC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rmc {
    /// Time of day.
    pub tod: Option<Tod>,
    /// Date.
    pub date: Option<NaiveDate>,
    /// Position, degrees.
    pub pos: Option<(f64, f64)>,
    /// Fix kind from the status and FAA mode.
    pub kind: FixKind,
    /// Speed over ground, m/s.
    pub speed_mps: Option<f64>,
    /// Course over ground, degrees true, `[0, 360)`.
    pub course_deg: Option<f64>,
    /// Magnetic variation, degrees east-positive.
    pub mag_var_deg: Option<f64>,
}

/// A validated GNS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gns {
    /// Time of day.
    pub tod: Option<Tod>,
    /// Position, degrees.
    pub pos: Option<(f64, f64)>,
    /// Fix kind from the mode characters (the best constellation's).
    pub kind: FixKind,
    /// Satellites used.
    pub sats: Option<u8>,
    /// HDOP.
    pub hdop: Option<f64>,
    /// Altitude MSL, m.
    pub alt_m: Option<f64>,
    /// Geoid separation, m (`None` when empty or implausible).
    pub geoid_sep_m: Option<f64>,
}

/// A validated GLL.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gll {
    /// Time of day (absent in NMEA 1.x GLL).
    pub tod: Option<Tod>,
    /// Position, degrees.
    pub pos: Option<(f64, f64)>,
    /// Fix kind from status and mode.
    pub kind: FixKind,
}

/// A validated VTG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vtg {
    /// Course over ground, degrees true.
    pub course_deg: Option<f64>,
    /// Speed over ground, m/s (from knots, else from km/h).
    pub speed_mps: Option<f64>,
    /// FAA mode `N` (not valid): the values are not to be used.
    pub invalid: bool,
    /// FAA mode `E`: receiver dead reckoning.
    pub dr: bool,
}

/// A validated GSA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gsa {
    /// Fix mode: 1 none, 2 2D, 3 3D.
    pub mode: u8,
    /// HDOP.
    pub hdop: Option<f64>,
}

/// A validated GST.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gst {
    /// Time of day.
    pub tod: Option<Tod>,
    /// Horizontal position sigma per axis, m: `sqrt((σ_lat² + σ_lon²) / 2)`.
    pub sigma_m: Option<f64>,
}

/// A validated ZDA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zda {
    /// Time of day.
    pub tod: Option<Tod>,
    /// Date (all of day, month, year present).
    pub date: Option<NaiveDate>,
}

/// A heading sentence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingData {
    /// Heading, degrees, `[0, 360)`: magnetic for HDG (sensor heading plus deviation) and
    /// HDM; true for HDT and THS.
    pub heading_deg: f64,
    /// Whether referred to true north.
    pub is_true: bool,
    /// HDG's magnetic variation, degrees east-positive.
    pub variation_deg: Option<f64>,
}

/// A validated sentence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sentence {
    /// GGA.
    Gga(Gga),
    /// RMC.
    Rmc(Rmc),
    /// GNS.
    Gns(Gns),
    /// GLL.
    Gll(Gll),
    /// VTG.
    Vtg(Vtg),
    /// GSA.
    Gsa(Gsa),
    /// GST.
    Gst(Gst),
    /// ZDA.
    Zda(Zda),
    /// HDG, HDM, HDT, THS. `None` when the sentence says it has no valid heading
    /// (empty field, THS mode `V`).
    Heading(Option<HeadingData>),
    /// A valid sentence that `nmea::parse_str` accepts and epochs do not use (GSV, TXT,
    /// VHW, ...).
    Other,
}

type R<T> = Result<T, RejectReason>;

const MAX_FIELDS: usize = 40;

/// Fields of the body after the address, split at commas, without allocation.
struct Fields<'a> {
    f: [&'a str; MAX_FIELDS],
    n: usize,
}

impl<'a> Fields<'a> {
    fn split(data: &'a str) -> R<Self> {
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
    fn get(&self, i: usize) -> &'a str {
        if i < self.n { self.f[i] } else { "" }
    }
}

/// Checks the `$...*hh` envelope. Returns the address (talker + type) and the data after
/// the first comma.
fn envelope(line: &str) -> R<(&str, &str)> {
    let b = line.as_bytes();
    if b.is_empty() || !(b[0] == b'$' || b[0] == b'!') {
        return Err(RejectReason::Malformed);
    }
    let star = match b.iter().rposition(|&c| c == b'*') {
        Some(s) => s,
        None => return Err(RejectReason::NoChecksum),
    };
    let tail = b.len() - star - 1;
    if tail > 2 {
        return Err(RejectReason::TrailingBytes);
    }
    if tail < 2 {
        return Err(RejectReason::Malformed);
    }
    let hex = |c: u8| -> R<u8> {
        match c {
            b'0'..=b'9' => Ok(c - b'0'),
            b'A'..=b'F' => Ok(c - b'A' + 10),
            b'a'..=b'f' => Ok(c - b'a' + 10),
            _ => Err(RejectReason::Malformed),
        }
    };
    let want = (hex(b[star + 1])? << 4) | hex(b[star + 2])?;
    let body = &b[1..star];
    let mut got = 0u8;
    let mut bad = false;
    for &c in body {
        got ^= c;
        bad |= c == b'*' || c >= 0x80;
    }
    if got != want {
        return Err(RejectReason::Checksum);
    }
    if bad {
        return Err(RejectReason::Malformed);
    }
    if b[0] == b'!' {
        return Err(RejectReason::Unsupported);
    }
    let body = &line[1..star];
    let (addr, data) = match body.as_bytes().iter().position(|&c| c == b',') {
        Some(c) => (&body[..c], &body[c + 1..]),
        None => return Err(RejectReason::Malformed),
    };
    let a = addr.as_bytes();
    if a.first() == Some(&b'P') {
        return Err(RejectReason::Unsupported);
    }
    if a.len() != 5
        || !a[..2]
            .iter()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit())
        || !a[2..].iter().all(|c| c.is_ascii_uppercase())
    {
        return Err(RejectReason::Malformed);
    }
    Ok((addr, data))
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
fn num_in(f: &str, lo: f64, hi: f64) -> R<Option<f64>> {
    match num(f)? {
        Some(v) if v >= lo && v <= hi => Ok(Some(v)),
        Some(_) => Err(RejectReason::OutOfRange),
        None => Ok(None),
    }
}

/// Strict unsigned integer; empty is `None`.
fn uint(f: &str) -> R<Option<u32>> {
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

fn pos(f: &Fields<'_>, i: usize) -> R<Option<(f64, f64)>> {
    let lat = lat_lon_field(f.get(i), f.get(i + 1), true)?;
    let lon = lat_lon_field(f.get(i + 2), f.get(i + 3), false)?;
    match (lat, lon) {
        (Some(a), Some(o)) => Ok(Some((a, o))),
        (None, None) => Ok(None),
        _ => Err(RejectReason::Malformed),
    }
}

/// Strict `ddmmyy`; two-digit years 83–99 are 19xx, 00–82 are 20xx.
fn date_ddmmyy(f: &str) -> R<Option<NaiveDate>> {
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

fn hdop_field(f: &str) -> R<Option<f64>> {
    match num(f)? {
        // 0 means "unknown" on many receivers without a fix.
        Some(0.0) => Ok(None),
        Some(v) if v > 0.0 && v < 1000.0 => Ok(Some(v)),
        Some(_) => Err(RejectReason::OutOfRange),
        None => Ok(None),
    }
}

fn sats_field(f: &str) -> R<Option<u8>> {
    match uint(f)? {
        Some(v) => u8::try_from(v)
            .map(Some)
            .map_err(|_| RejectReason::OutOfRange),
        None => Ok(None),
    }
}

/// Altitude: syntax errors reject, implausible values are dropped (hazard D9).
fn alt_field(f: &str) -> R<Option<f64>> {
    Ok(num(f)?.filter(|v| (-1000.0..=50_000.0).contains(v)))
}

/// Geoid separation: syntax errors reject, implausible values are dropped.
fn geoid_sep_field(f: &str) -> R<Option<f64>> {
    Ok(num(f)?.filter(|v| crate::gnss::PLAUSIBLE_GEOID_SEP_M.contains(v)))
}

fn speed_knots(f: &str) -> R<Option<f64>> {
    Ok(num_in(f, 0.0, 1000.0)?.map(|kn| kn * 1852.0 / 3600.0))
}

/// Course in `[0, 360)`; exactly 360 is read as 0.
fn course_field(f: &str) -> R<Option<f64>> {
    match num_in(f, 0.0, 360.0)? {
        Some(360.0) => Ok(Some(0.0)),
        other => Ok(other),
    }
}

fn signed_angle(v: &str, hemi: &str, max: f64) -> R<Option<f64>> {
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
fn faa_kind(c: u8) -> R<FixKind> {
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

fn gga_kind(q: u32) -> R<FixKind> {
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

/// Runs `nmea::parse_str`, re-checking a leap-second sentence with second 59 (the crate
/// rejects second 60).
fn nmea_accepts(line: &str, time_field: Option<&str>) -> bool {
    if nmea::parse_str(line).is_ok() {
        return true;
    }
    let Some(t) = time_field else { return false };
    if !(t.len() >= 6 && &t[..6] == "235960") {
        return false;
    }
    let Some(star) = line.rfind('*') else {
        return false;
    };
    let body = line[1..star].replacen("235960", "235959", 1);
    let cs = checksum(&body);
    let fixed = format!("{}{body}*{cs:02X}", &line[..1]);
    nmea::parse_str(&fixed).is_ok()
}

fn gate(line: &str, time_field: Option<&str>) -> R<()> {
    if nmea_accepts(line, time_field) {
        Ok(())
    } else {
        Err(RejectReason::Malformed)
    }
}

fn parse_gga(line: &str, f: &Fields<'_>) -> R<Sentence> {
    let tod = tod(f.get(0))?;
    let pos = pos(f, 1)?;
    let q = uint(f.get(5))?.ok_or(RejectReason::Malformed)?;
    let kind = gga_kind(q)?;
    let sats = sats_field(f.get(6))?;
    let hdop = hdop_field(f.get(7))?;
    let alt_m = alt_field(f.get(8))?;
    let geoid_sep_m = geoid_sep_field(f.get(10))?;
    num_in(f.get(12), 0.0, 1e6)?; // age of differential data
    gate(line, Some(f.get(0)))?;
    Ok(Sentence::Gga(Gga {
        tod,
        pos,
        kind,
        sats,
        hdop,
        alt_m,
        geoid_sep_m,
    }))
}

fn parse_rmc(line: &str, f: &Fields<'_>) -> R<Sentence> {
    let tod = tod(f.get(0))?;
    let status = f.get(1);
    let pos = pos(f, 2)?;
    let speed_mps = speed_knots(f.get(6))?;
    let course_deg = course_field(f.get(7))?;
    let date = date_ddmmyy(f.get(8))?;
    let mag_var_deg = signed_angle(f.get(9), f.get(10), 180.0)?;
    let mode = f.get(11).as_bytes().first().copied();
    let kind = match (status, mode) {
        ("E", _) | (_, Some(b'E')) => FixKind::Dr,
        ("V", _) => FixKind::None,
        ("A", Some(m)) => faa_kind(m)?,
        ("A", None) => FixKind::Gps,
        _ => return Err(RejectReason::Malformed),
    };
    gate(line, Some(f.get(0)))?;
    Ok(Sentence::Rmc(Rmc {
        tod,
        date,
        pos,
        kind,
        speed_mps,
        course_deg,
        mag_var_deg,
    }))
}

fn parse_gns(line: &str, f: &Fields<'_>) -> R<Sentence> {
    let tod = tod(f.get(0))?;
    let pos = pos(f, 1)?;
    let rank = |k: FixKind| match k {
        FixKind::Rtk => 7,
        FixKind::RtkFloat => 6,
        FixKind::Dgps => 5,
        FixKind::Gps => 4,
        FixKind::Dr => 3,
        FixKind::Manual => 2,
        FixKind::Sim => 1,
        FixKind::None => 0,
    };
    let mut kind = FixKind::None;
    let modes = f.get(5).as_bytes();
    if modes.is_empty() {
        return Err(RejectReason::Malformed);
    }
    for &c in modes {
        let k = faa_kind(c)?;
        if rank(k) > rank(kind) {
            kind = k;
        }
    }
    let sats = sats_field(f.get(6))?;
    let hdop = hdop_field(f.get(7))?;
    let alt_m = alt_field(f.get(8))?;
    let geoid_sep_m = geoid_sep_field(f.get(9))?;
    num_in(f.get(10), 0.0, 1e6)?;
    gate(line, Some(f.get(0)))?;
    Ok(Sentence::Gns(Gns {
        tod,
        pos,
        kind,
        sats,
        hdop,
        alt_m,
        geoid_sep_m,
    }))
}

fn parse_gsa(line: &str, f: &Fields<'_>) -> R<Sentence> {
    if !matches!(f.get(0), "A" | "M" | "") {
        return Err(RejectReason::Malformed);
    }
    let mode = uint(f.get(1))?.ok_or(RejectReason::Malformed)?;
    if !(1..=3).contains(&mode) {
        return Err(RejectReason::OutOfRange);
    }
    for i in 2..f.n {
        num(f.get(i))?;
    }
    // 12 PRN fields: pdop, hdop, vdop follow (and a system id in NMEA 4.1).
    if f.n == 17 || f.n == 18 {
        // All fields checked above; the crate's GSA parser refuses valid sentences with
        // an empty VDOP, so it is not the gate here.
        let hdop = hdop_field(f.get(15))?;
        return Ok(Sentence::Gsa(Gsa {
            mode: mode as u8,
            hdop,
        }));
    }
    let hdop = match nmea::parse_str(line) {
        Ok(nmea::ParseResult::GSA(g)) => match g.hdop {
            // f32 from the crate: go through its shortest decimal form so 1.4 stays 1.4.
            Some(h) => hdop_field(&h.to_string()).map_err(|_| RejectReason::OutOfRange)?,
            None => None,
        },
        Ok(_) => return Err(RejectReason::Malformed),
        Err(_) => return Err(RejectReason::Malformed),
    };
    Ok(Sentence::Gsa(Gsa {
        mode: mode as u8,
        hdop,
    }))
}

fn parse_gst(line: &str, f: &Fields<'_>) -> R<Sentence> {
    let tod = tod(f.get(0))?;
    for i in 1..=7 {
        num_in(f.get(i), 0.0, 1e6)?;
    }
    let lat = num(f.get(5))?;
    let lon = num(f.get(6))?;
    let sigma_m = match (lat, lon) {
        (Some(a), Some(o)) => Some(((a * a + o * o) / 2.0).sqrt()),
        _ => None,
    };
    gate(line, Some(f.get(0)))?;
    Ok(Sentence::Gst(Gst { tod, sigma_m }))
}

fn parse_zda(line: &str, f: &Fields<'_>) -> R<Sentence> {
    let tod = tod(f.get(0))?;
    let d = uint(f.get(1))?;
    let m = uint(f.get(2))?;
    let y = uint(f.get(3))?;
    // Zone hours may carry a `+` (`+00`, seen in the wild).
    num_in(f.get(4).strip_prefix('+').unwrap_or(f.get(4)), -13.0, 13.0)?;
    num_in(f.get(5), 0.0, 59.0)?;
    // Some plotters write a two-digit year; read it as RMC's (83–99 → 19xx, else 20xx).
    let two_digit = f.get(3).len() == 2;
    let y = y.map(|y| match (two_digit, y) {
        (true, 83..) => 1900 + y,
        (true, _) => 2000 + y,
        _ => y,
    });
    let date = match (d, m, y) {
        (Some(d), Some(m), Some(y)) if (1980..=2200).contains(&y) => {
            Some(NaiveDate::from_ymd_opt(y as i32, m, d).ok_or(RejectReason::OutOfRange)?)
        }
        (Some(_), Some(_), Some(_)) => return Err(RejectReason::OutOfRange),
        (None, None, None) => None,
        _ => return Err(RejectReason::Malformed),
    };
    if !two_digit && !f.get(4).starts_with('+') {
        // The crate refuses two-digit years and `+` zones; every field is checked above.
        gate(line, Some(f.get(0)))?;
    }
    Ok(Sentence::Zda(Zda { tod, date }))
}

fn parse_vtg(f: &Fields<'_>) -> R<Sentence> {
    // NMEA 2+: course,T,course,M,knots,N,kmh,K[,mode]; NMEA 1.x: course,course,knots,kmh.
    let (course, knots, kmh, mode) = if f.get(1) == "T" || f.n >= 8 {
        if !matches!(f.get(1), "T" | "")
            || !matches!(f.get(3), "M" | "")
            || !matches!(f.get(5), "N" | "")
            || !matches!(f.get(7), "K" | "")
        {
            return Err(RejectReason::Malformed);
        }
        num_in(f.get(2), 0.0, 360.0)?;
        (f.get(0), f.get(4), f.get(6), f.get(8))
    } else if f.n == 4 {
        num_in(f.get(1), 0.0, 360.0)?;
        (f.get(0), f.get(2), f.get(3), "")
    } else {
        return Err(RejectReason::Malformed);
    };
    let course_deg = course_field(course)?;
    let kn = speed_knots(knots)?;
    let kph = num_in(kmh, 0.0, 2000.0)?.map(|v| v / 3.6);
    let mode = mode.as_bytes().first().copied();
    let kind = match mode {
        Some(m) => faa_kind(m)?,
        None => FixKind::Gps,
    };
    Ok(Sentence::Vtg(Vtg {
        course_deg,
        speed_mps: kn.or(kph),
        invalid: kind == FixKind::None,
        dr: kind == FixKind::Dr,
    }))
}

fn parse_gll(f: &Fields<'_>) -> R<Sentence> {
    if f.n < 4 || f.n > 7 {
        return Err(RejectReason::Malformed);
    }
    let pos = pos(f, 0)?;
    let tod = tod(f.get(4))?;
    let mode = f.get(6).as_bytes().first().copied();
    let kind = match (f.get(5), mode) {
        (_, Some(b'E')) => FixKind::Dr,
        ("V", _) => FixKind::None,
        ("A", Some(m)) => faa_kind(m)?,
        ("A", None) | ("", None) => FixKind::Gps,
        _ => return Err(RejectReason::Malformed),
    };
    Ok(Sentence::Gll(Gll { tod, pos, kind }))
}

fn heading(v: &str) -> R<Option<f64>> {
    match num(v)? {
        Some(x) if (0.0..360.0).contains(&x) => Ok(Some(x)),
        Some(360.0) => Ok(Some(0.0)),
        Some(_) => Err(RejectReason::OutOfRange),
        None => Ok(None),
    }
}

fn parse_heading(kind: &str, f: &Fields<'_>) -> R<Sentence> {
    let data = match kind {
        "HDG" => {
            if f.n != 5 {
                return Err(RejectReason::Malformed);
            }
            let h = heading(f.get(0))?;
            let dev = signed_angle(f.get(1), f.get(2), 180.0)?;
            let var = signed_angle(f.get(3), f.get(4), 180.0)?;
            h.map(|h| HeadingData {
                heading_deg: crate::angle::wrap_deg_360(h + dev.unwrap_or(0.0)),
                is_true: false,
                variation_deg: var,
            })
        }
        "HDM" | "HDT" => {
            let letter = if kind == "HDM" { "M" } else { "T" };
            if f.n != 2 || !matches!(f.get(1), l if l == letter || l.is_empty()) {
                return Err(RejectReason::Malformed);
            }
            heading(f.get(0))?.map(|h| HeadingData {
                heading_deg: h,
                is_true: kind == "HDT",
                variation_deg: None,
            })
        }
        _ => {
            // THS: heading, mode (A E M S V).
            if f.n != 2 {
                return Err(RejectReason::Malformed);
            }
            let h = heading(f.get(0))?;
            match f.get(1) {
                "A" | "E" | "M" | "S" => h.map(|h| HeadingData {
                    heading_deg: h,
                    is_true: true,
                    variation_deg: None,
                }),
                "V" => None,
                _ => return Err(RejectReason::Malformed),
            }
        }
    };
    Ok(Sentence::Heading(data))
}

/// The NMEA checksum of a sentence body (the bytes between `$` and `*`): their XOR.
#[inline]
pub fn checksum(body: &str) -> u8 {
    crate::nmea_out::checksum(body.as_bytes())
}

/// As [`parse_sentence`], with the policy for sentences without a `*hh` checksum: when
/// `accept_no_checksum` is true they are checked as if they had the right one (some old
/// receivers send none; gpsd accepts them). Off by default in the reader (hazard A3).
///
/// # Errors
/// As [`parse_sentence`].
pub(crate) fn parse_sentence_with(line: &str, accept_no_checksum: bool) -> R<Sentence> {
    if accept_no_checksum && line.starts_with('$') && !line.contains('*') && line.is_ascii() {
        let cs = checksum(&line[1..]);
        return parse_sentence(&format!("{line}*{cs:02X}"));
    }
    parse_sentence(line)
}

/// Validates and parses one NMEA sentence (without its line end).
///
/// # Errors
/// The [`RejectReason`] that explains why the sentence cannot be used.
pub fn parse_sentence(line: &str) -> R<Sentence> {
    let (addr, data) = envelope(line)?;
    let kind = &addr[2..];
    if !matches!(
        kind,
        "GGA"
            | "RMC"
            | "GNS"
            | "GSA"
            | "GST"
            | "ZDA"
            | "VTG"
            | "GLL"
            | "HDG"
            | "HDM"
            | "HDT"
            | "THS"
    ) {
        return parse_other(line, kind, data);
    }
    let f = Fields::split(data)?;
    match kind {
        "GGA" => parse_gga(line, &f),
        "RMC" => parse_rmc(line, &f),
        "GNS" => parse_gns(line, &f),
        "GSA" => parse_gsa(line, &f),
        "GST" => parse_gst(line, &f),
        "ZDA" => parse_zda(line, &f),
        "VTG" => parse_vtg(&f),
        "GLL" => parse_gll(&f),
        _ => parse_heading(kind, &f),
    }
}

/// A sentence epochs do not use: the crate's parser decides.
fn parse_other(line: &str, kind: &str, data: &str) -> R<Sentence> {
    match nmea::parse_str(line) {
        Ok(nmea::ParseResult::Unsupported(_)) => Err(RejectReason::Unsupported),
        Ok(_) => Ok(Sentence::Other),
        Err(nmea::Error::Unknown(_))
        | Err(nmea::Error::Unsupported(_))
        | Err(nmea::Error::DisabledSentence) => Err(RejectReason::Unsupported),
        // GSV's parser is sound: a failure is a bad sentence. Other parsers of the crate
        // reject valid sentences (GBS with empty fields): a sentence epochs do not use
        // and the crate cannot parse is `unsupported`.
        // `$GPGSV,1,1,00` (no satellite in view) is valid; the crate refuses it.
        Err(_) if kind == "GSV" => {
            let f = Fields::split(data)?;
            if f.n == 3 && num(f.get(2))? == Some(0.0) {
                Ok(Sentence::Other)
            } else {
                Err(RejectReason::Malformed)
            }
        }
        Err(_) => Err(RejectReason::Unsupported),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn strict_numbers() {
        for bad in ["nan", "inf", "1e5", "+5", "5.5.5", "-", ".", "0x10", " 1"] {
            assert!(num(bad).is_err(), "{bad}");
        }
        assert_eq!(num("").unwrap(), None);
        assert_eq!(num("-0").unwrap(), Some(0.0));
        assert_eq!(num(".5").unwrap(), Some(0.5));
        assert_eq!(num("5.").unwrap(), Some(5.0));
        assert!(tod("0927nan").is_err());
        assert!(tod("235960").unwrap().unwrap().is_leap());
        assert!(tod("125960").is_err());
        assert!(!tod("235959.9999999999").unwrap().unwrap().is_leap());
        assert!(
            lat_lon_field("4870.038", "N", true).is_err(),
            "minutes >= 60"
        );
        assert!(lat_lon_field("9959.9999", "N", true).is_err());
        assert!(lat_lon_field("25500.0000", "E", false).is_err());
    }

    #[test]
    fn sentences_nmea_gets_wrong() {
        let cs = |b: &str| format!("${b}*{:02X}", checksum(b));
        // VTG with km/h only.
        match parse_sentence(&cs("GPVTG,054.7,T,034.4,M,,N,036.0,K,A")).unwrap() {
            Sentence::Vtg(v) => assert!((v.speed_mps.unwrap() - 10.0).abs() < 1e-12),
            s => panic!("{s:?}"),
        }
        // NMEA 2.x GLL without the mode field.
        assert!(matches!(
            parse_sentence(&cs("GPGLL,4916.45,N,12311.12,W,225444,A")).unwrap(),
            Sentence::Gll(_)
        ));
        // HDG: deviation and variation signs.
        match parse_sentence(&cs("HCHDG,101.1,2.0,W,7.1,E")).unwrap() {
            Sentence::Heading(Some(h)) => {
                assert!((h.heading_deg - 99.1).abs() < 1e-9 && !h.is_true);
                assert_eq!(h.variation_deg, Some(7.1));
            }
            s => panic!("{s:?}"),
        }
        assert!(matches!(
            parse_sentence(&cs("GPTHS,77.5,V")).unwrap(),
            Sentence::Heading(None)
        ));
        // Leap second accepted in GGA.
        match parse_sentence(&cs(
            "GPGGA,235960,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
        )) {
            Ok(Sentence::Gga(g)) => {
                assert!(g.tod.unwrap().is_leap());
                assert_eq!((g.alt_m, g.geoid_sep_m), (Some(545.4), Some(46.9)));
            }
            s => panic!("{s:?}"),
        }
        // Geoid separation: empty or implausible is unknown.
        for (sep, want) in [("", None), ("-32.5", Some(-32.5)), ("999.0", None)] {
            let line = cs(&format!(
                "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,{sep},M,,"
            ));
            match parse_sentence(&line) {
                Ok(Sentence::Gga(g)) => assert_eq!(g.geoid_sep_m, want, "{sep}"),
                s => panic!("{s:?}"),
            }
        }
        match parse_sentence(&cs(
            "GNGNS,112257.00,3844.24011,N,00908.43828,W,AN,03,10.5,25.0,51.2,,",
        )) {
            Ok(Sentence::Gns(g)) => assert_eq!((g.alt_m, g.geoid_sep_m), (Some(25.0), Some(51.2))),
            s => panic!("{s:?}"),
        }
        // Values nmea accepts that are wrong.
        for bad in [
            "GPGGA,123519,9959.99,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
            "GPGGA,123519,4807.038,N,25500.000,W,1,08,0.9,545.4,M,46.9,M,,",
            "GPRMC,123519,A,4807.038,N,01131.000,E,-5.0,084.4,230394,003.1,W",
            "GPRMC,123519,A,4807.038,N,01131.000,E,nan,084.4,230394,003.1,W",
            "GPRMC,123519,A,4807.038,N,01131.000,E,5.0,720.0,230394,003.1,W",
            "GPGGA,0927nan,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
            "GPGGA,123519,4807.038,N,01131.000,E,1,08,-1,545.4,M,46.9,M,,",
        ] {
            assert!(parse_sentence(&cs(bad)).is_err(), "{bad}");
        }
        let good = cs("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
        assert_eq!(
            parse_sentence(&format!("{good}GARBAGE")),
            Err(RejectReason::TrailingBytes)
        );
        assert_eq!(
            parse_sentence(&good.replace("*", "*+")[..good.len()]),
            Err(RejectReason::Malformed)
        );
        assert_eq!(
            parse_sentence(
                &good
                    .to_lowercase()
                    .replace("$gpgga", "$GPGGA")
                    .replace(",n,", ",N,")
                    .replace(",e,", ",E,")
                    .replace(",m,", ",M,")
            )
            .map(|_| ()),
            Ok(())
        );
        assert_eq!(parse_sentence("$PSRF105,1"), Err(RejectReason::NoChecksum));
        // Receiver dead reckoning is labelled.
        match parse_sentence(&cs(
            "GPRMC,123519,A,4807.038,N,01131.000,E,5.0,84.4,230324,003.1,W,E",
        )) {
            Ok(Sentence::Rmc(r)) => assert_eq!(r.kind, FixKind::Dr),
            s => panic!("{s:?}"),
        }
    }

    proptest! {
        #[test]
        fn fast_number_path_matches_std(m in 0u64..1_000_000_000_000_000, k in 0usize..15, neg in any::<bool>()) {
            let digits = m.to_string();
            let s = if k > 0 && k < digits.len() {
                format!("{}{}.{}", if neg { "-" } else { "" }, &digits[..digits.len() - k], &digits[digits.len() - k..])
            } else {
                format!("{}{digits}", if neg { "-" } else { "" })
            };
            prop_assert_eq!(num(&s).unwrap(), Some(s.parse::<f64>().unwrap()));
        }

        #[test]
        fn corrupted_checksum_is_always_rejected(i in 1usize..60, b in 0x20u8..0x7f) {
            let good = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
            let mut v = good.as_bytes().to_vec();
            let i = i % (v.len() - 4) + 1;
            prop_assume!(v[i] != b);
            v[i] = b;
            let s = String::from_utf8(v).unwrap();
            prop_assert!(parse_sentence(&s).is_err());
        }
    }
}
