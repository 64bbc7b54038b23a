//! The `$...*hh` envelope: start character, checksum, address; and the gate through
//! `nmea::parse_str`.

use super::R;
use crate::log::stats::RejectReason;

/// Checks the `$...*hh` envelope. Returns the address (talker + type) and the data after
/// the first comma.
pub(super) fn envelope(line: &str) -> R<(&str, &str)> {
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

/// The NMEA checksum of a sentence body (the bytes between `$` and `*`): their XOR.
#[inline]
pub fn checksum(body: &str) -> u8 {
    crate::nmea_out::checksum(body.as_bytes())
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

pub(super) fn gate(line: &str, time_field: Option<&str>) -> R<()> {
    if nmea_accepts(line, time_field) {
        Ok(())
    } else {
        Err(RejectReason::Malformed)
    }
}
