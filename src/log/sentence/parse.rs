//! One parser a sentence type: the fields read strictly, then (for the types `nmea` knows)
//! the gate through `nmea::parse_str`.

use super::envelope::{checksum, envelope, gate};
use super::field::{
    Fields, alt_field, course_field, date_ddmmyy, faa_kind, geoid_sep_field, gga_kind, hdop_field,
    num, num_in, pos, sats_field, signed_angle, speed_knots, tod, uint,
};
use super::{FixData, Gll, Gsa, Gst, HeadingData, R, Rmc, Sentence, Tod, Vtg, Zda};
use crate::gnss::FixKind;
use crate::log::stats::RejectReason;
use chrono::NaiveDate;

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

fn parse_gga(line: &str, f: &Fields<'_>) -> R<Sentence> {
    let tod = tod(f.get(0))?;
    let pos = pos(f, 1)?;
    let q = uint(f.get(5))?.ok_or(RejectReason::Malformed)?;
    let kind = gga_kind(q)?;
    let data = fix_data(f, tod, pos, kind, 10)?;
    num_in(f.get(12), 0.0, 1e6)?; // age of differential data
    gate(line, Some(f.get(0)))?;
    Ok(Sentence::Gga(data))
}

/// GGA's and GNS's fix data: the fields they share after the fix kind, satellites (6), HDOP
/// (7) and altitude (8), and the geoid separation (field `sep_field`: 10 in GGA, 9 in GNS).
fn fix_data(
    f: &Fields<'_>,
    tod: Option<Tod>,
    pos: Option<(f64, f64)>,
    kind: FixKind,
    sep_field: usize,
) -> R<FixData> {
    Ok(FixData {
        tod,
        pos,
        kind,
        sats: sats_field(f.get(6))?,
        hdop: hdop_field(f.get(7))?,
        alt_m: alt_field(f.get(8))?,
        geoid_sep_m: geoid_sep_field(f.get(sep_field))?,
    })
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
    let data = fix_data(f, tod, pos, kind, 9)?;
    num_in(f.get(10), 0.0, 1e6)?;
    gate(line, Some(f.get(0)))?;
    Ok(Sentence::Gns(data))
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
