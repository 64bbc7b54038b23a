//! NMEA 0183 sentence validation and parsing.
//!
//! In layers, a file each: `envelope` (the `$...*hh` frame and the checksum), `field` (the
//! strict readers of numbers, times, positions and dates) and `parse` (one parser a
//! sentence type, into the types here).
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

use crate::gnss::FixKind;
use chrono::NaiveDate;

mod envelope;
mod field;
mod parse;
#[cfg(test)]
mod tests;

pub use envelope::checksum;
pub use parse::parse_sentence;
pub(crate) use parse::parse_sentence_with;

/// A parse result: the value, or why the sentence cannot be used.
type R<T> = Result<T, super::stats::RejectReason>;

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

/// A validated GGA or GNS (they carry the same fix data; [`Sentence::Gga`] and
/// [`Sentence::Gns`] tell them apart): time, position and fix data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixData {
    /// Time of day.
    pub tod: Option<Tod>,
    /// Latitude and longitude, degrees.
    pub pos: Option<(f64, f64)>,
    /// Fix kind: GGA's quality digit; GNS's mode characters (the best constellation's).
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
    Gga(FixData),
    /// RMC.
    Rmc(Rmc),
    /// GNS.
    Gns(FixData),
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

impl Sentence {
    /// The time of day of a sentence that starts or joins an epoch by its time (GGA, RMC,
    /// GNS, GLL, GST; `None` for the others, and when the field is empty).
    pub fn epoch_tod(&self) -> Option<Tod> {
        match self {
            Sentence::Gga(g) | Sentence::Gns(g) => g.tod,
            Sentence::Rmc(r) => r.tod,
            Sentence::Gll(g) => g.tod,
            Sentence::Gst(g) => g.tod,
            _ => None,
        }
    }
}
