//! One output epoch as NMEA sentences: GGA, RMC, VTG, HDT (when the heading is known), GSA.
//!
//! The order is the one gpsd 3.22 turns into the right mode: GGA first (its satellite
//! count, zero while dead reckoning, would otherwise turn gpsd's mode to "no fix" after the
//! RMC), then RMC, whose valid status sets gpsd's 2-D/3-D mode again; GSA comes last in
//! every epoch, so that readers that find the end of a cycle by its last sentence (gpsd) see
//! the same one each time. (gpsd cannot use the very first GGA's time before an RMC has
//! given the year; every later epoch has it.)
//!
//! - Position, speed and course are the estimate's; course over ground is the heading, or
//!   the heading + 180° while reversing; speed over ground is the speed's magnitude.
//! - HDOP is derived from the estimate's sigma, `√(σe² + σn²) / UERE`, the inverse of the
//!   reader's `sigma = HDOP × UERE / √2` per axis: reading the output back gives the
//!   estimate's sigma.
//! - Altitude and satellite count are the newest fused fix's, held through dead reckoning:
//!   the estimate still rests on that fix. A count the receiver did not give is written as
//!   the least a fix of its kind uses (4 with an altitude, 3 without). gpsd 3.22 takes a GGA
//!   with fewer than 3 satellites as "no fix" and reports it at once, so a dead-reckoning
//!   epoch written with 0 would reach apps as a fix that drops out every second. An unknown
//!   altitude is left empty.

use super::Talker;
use super::fields;
use super::line::Line;
use super::status::Solution;
use crate::angle::wrap_deg_360;
use crate::filter::Estimate;
use crate::gnss::PLAUSIBLE_ALT_M;
use crate::units::{KMH_PER_MPS, KNOTS_PER_MPS};
use chrono::{DateTime, Utc};
use core::fmt::Write;

/// Largest HDOP written.
pub(crate) const MAX_HDOP: f64 = 99.9;

/// Everything one epoch's sentences say.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NmeaEpoch {
    /// UTC of the epoch; empty time fields without it.
    pub utc: Option<DateTime<Utc>>,
    /// The estimate; ignored when `solution` has no position.
    pub estimate: Option<Estimate>,
    /// What the position is.
    pub solution: Solution,
    /// Altitude above mean sea level of the newest fix, m.
    pub alt_m: Option<f64>,
    /// Satellites used by the newest fix.
    pub sats: Option<u8>,
    /// UERE for HDOP, m.
    pub uere_m: f64,
    /// HDT is written while the heading sigma is at most this, degrees.
    pub heading_max_sigma_deg: f64,
}

/// HDOP from an estimate's sigma: `√(σe² + σn²) / UERE`, at most [`MAX_HDOP`].
pub(crate) fn hdop(e: &Estimate, uere_m: f64) -> Option<f64> {
    let h = libm::hypot(e.sigma_e_m, e.sigma_n_m) / uere_m;
    h.is_finite().then_some(h.min(MAX_HDOP))
}

/// Course over ground and speed over ground (m/s) of an estimate.
pub(crate) fn course_and_sog(e: &Estimate) -> (f64, f64) {
    if e.speed_mps < 0.0 {
        (wrap_deg_360(e.heading_deg + 180.0), -e.speed_mps)
    } else {
        (wrap_deg_360(e.heading_deg), e.speed_mps)
    }
}

/// Writes the epoch's sentences to `out`, one call per sentence (CR LF included). Returns
/// the number of sentences that did not fit in [`super::MAX_SENTENCE_LEN`] and were left
/// out (none for any estimate the navigators give; counted by the caller).
pub fn write_epoch(e: &NmeaEpoch, talker: Talker, out: &mut dyn FnMut(&[u8])) -> u32 {
    let utc = e.utc.and_then(fields::round_cs);
    let est = e.estimate.filter(|_| e.solution.has_position());
    let flags = e.solution.flags();
    let tk = talker.as_str();
    let alt = e
        .alt_m
        .filter(|a| a.is_finite() && PLAUSIBLE_ALT_M.contains(a));
    let mut overlong = 0;
    let mut emit = |l: &mut Line| match l.finish() {
        Ok(s) => out(s),
        Err(_) => overlong += 1,
    };
    let q = char::from(flags.gga_quality);
    let st = char::from(flags.rmc_status);
    let m = char::from(flags.faa_mode);

    // GGA
    let mut l = Line::new();
    let _ = write!(l, "{tk}GGA,");
    let _ = fields::time(&mut l, utc);
    let _ = l.write_char(',');
    match &est {
        Some(x) => {
            let _ = fields::angle(&mut l, x.lat_deg, true);
            let _ = l.write_char(',');
            let _ = fields::angle(&mut l, x.lon_deg, false);
            let sats = e.sats.unwrap_or(if alt.is_some() { 4 } else { 3 });
            let _ = write!(l, ",{q},{:02},", sats.min(99));
            if let Some(h) = hdop(x, e.uere_m) {
                let _ = fields::number(&mut l, h, if h < 10.0 { 2 } else { 1 }, MAX_HDOP);
            }
            let _ = l.write_char(',');
            if let Some(a) = alt {
                let _ = fields::number(&mut l, a, 1, 50_000.0);
            }
            let _ = l.write_str(",M,,M,,");
        }
        None => {
            let _ = write!(l, ",,,,{q},00,,,M,,M,,");
        }
    }
    emit(&mut l);

    // RMC
    let mut l = Line::new();
    let _ = write!(l, "{tk}RMC,");
    let _ = fields::time(&mut l, utc);
    let _ = write!(l, ",{st},");
    match &est {
        Some(x) => {
            let (cog, sog) = course_and_sog(x);
            let _ = fields::angle(&mut l, x.lat_deg, true);
            let _ = l.write_char(',');
            let _ = fields::angle(&mut l, x.lon_deg, false);
            let _ = l.write_char(',');
            let _ = fields::number(&mut l, sog * KNOTS_PER_MPS, 3, 9999.0);
            let _ = l.write_char(',');
            let _ = fields::course(&mut l, cog, 2);
        }
        None => {
            let _ = l.write_str(",,,,,");
        }
    }
    let _ = l.write_char(',');
    let _ = fields::date(&mut l, utc);
    let _ = write!(l, ",,,{m}");
    emit(&mut l);

    // VTG
    let mut l = Line::new();
    let _ = write!(l, "{tk}VTG,");
    match &est {
        Some(x) => {
            let (cog, sog) = course_and_sog(x);
            let _ = fields::course(&mut l, cog, 2);
            let _ = l.write_str(",T,,M,");
            let _ = fields::number(&mut l, sog * KNOTS_PER_MPS, 3, 9999.0);
            let _ = l.write_str(",N,");
            let _ = fields::number(&mut l, sog * KMH_PER_MPS, 3, 9999.0);
        }
        None => {
            let _ = l.write_str(",T,,M,,N,");
        }
    }
    let _ = write!(l, ",K,{m}");
    emit(&mut l);

    // HDT
    if let Some(x) = &est {
        if x.heading_sigma_deg.is_finite() && x.heading_sigma_deg <= e.heading_max_sigma_deg {
            let mut l = Line::new();
            let _ = write!(l, "{tk}HDT,");
            let _ = fields::course(&mut l, wrap_deg_360(x.heading_deg), 1);
            let _ = l.write_str(",T");
            emit(&mut l);
        }
    }

    // GSA
    let mut l = Line::new();
    let mode = match (&est, flags.valid, alt.is_some()) {
        (Some(_), true, true) => '3',
        (Some(_), true, false) => '2',
        _ => '1',
    };
    let _ = write!(l, "{tk}GSA,A,{mode},,,,,,,,,,,,,,");
    if let Some(h) = est.as_ref().and_then(|x| hdop(x, e.uere_m)) {
        let _ = fields::number(&mut l, h, if h < 10.0 { 2 } else { 1 }, MAX_HDOP);
    }
    let _ = l.write_char(',');
    emit(&mut l);
    overlong
}
