//! What one output epoch becomes: NMEA sentences or a gpsd-style JSON `TPV` line (CSV is
//! the command line's, which owns the replay format).

use crate::filter::Estimate;
use crate::nmea_out::{self, NmeaEpoch, Solution, Talker};
use chrono::{DateTime, Utc};
use std::fmt::Write as _;

/// One output epoch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutEpoch {
    /// Time on the stream's clock, s.
    pub t_s: f64,
    /// UTC of that time, when the stream has given one.
    pub utc: Option<DateTime<Utc>>,
    /// The estimate; `None` before initialisation and past the dead-reckoning horizon.
    pub estimate: Option<Estimate>,
    /// What the position is.
    pub solution: Solution,
    /// Altitude of the newest fix, m.
    pub alt_m: Option<f64>,
    /// Satellites used by the newest fix.
    pub sats: Option<u8>,
    /// Motion sensors (speed, yaw rate, compass) were fused since the previous epoch.
    pub sensors: bool,
}

/// An output format.
pub trait EpochFormat: Send {
    /// Written first to every output and to every client when it connects (a CSV header).
    fn header(&self) -> Option<Vec<u8>> {
        None
    }
    /// Appends one epoch to `out`.
    fn epoch(&mut self, e: &OutEpoch, out: &mut Vec<u8>);
}

/// `--emit nmea`.
#[derive(Debug, Clone)]
pub struct NmeaFormat {
    /// Talker of every sentence.
    pub talker: Talker,
    /// UERE for HDOP, m.
    pub uere_m: f64,
    /// HDT is written while the heading sigma is at most this, degrees.
    pub heading_max_sigma_deg: f64,
    /// Sentences left out for being too long (none expected).
    pub overlong: u64,
}

impl NmeaFormat {
    /// Default UERE for HDOP, m (the reader's default, so reading the output back gives the
    /// estimate's sigma).
    pub const DEFAULT_UERE_M: f64 = 5.0;
    /// Default largest heading sigma for HDT, degrees.
    pub const DEFAULT_HEADING_MAX_SIGMA_DEG: f64 = 10.0;

    /// The format with a talker and the defaults.
    pub fn new(talker: Talker) -> Self {
        Self {
            talker,
            uere_m: Self::DEFAULT_UERE_M,
            heading_max_sigma_deg: Self::DEFAULT_HEADING_MAX_SIGMA_DEG,
            overlong: 0,
        }
    }
}

impl EpochFormat for NmeaFormat {
    fn epoch(&mut self, e: &OutEpoch, out: &mut Vec<u8>) {
        let n = NmeaEpoch {
            utc: e.utc,
            estimate: e.estimate,
            solution: e.solution,
            alt_m: e.alt_m,
            sats: e.sats,
            uere_m: self.uere_m,
            heading_max_sigma_deg: self.heading_max_sigma_deg,
        };
        let bad = nmea_out::write_epoch(&n, self.talker, &mut |s| out.extend_from_slice(s));
        self.overlong = self.overlong.saturating_add(u64::from(bad));
    }
}

/// gpsd's TPV `status`: 1 GNSS, 2 DGPS, 5 dead reckoning, 6 GNSS + dead reckoning (a fix
/// with motion sensors fused), 0 no fix.
pub(crate) fn gpsd_status(e: &OutEpoch) -> u8 {
    match e.solution {
        Solution::NoFix => 0,
        Solution::DeadReckoning | Solution::Degraded { gnss: false, .. } => 5,
        Solution::Gnss { differential }
        | Solution::Degraded {
            gnss: true,
            differential,
        } => {
            if e.sensors {
                6
            } else if differential {
                2
            } else {
                1
            }
        }
    }
}

/// gpsd's TPV `mode`: 1 no fix (degraded included: gpsd reads RMC status V so), 3 with an
/// altitude, 2 without.
pub(crate) fn gpsd_mode(e: &OutEpoch) -> u8 {
    if !e.solution.flags().valid || e.estimate.is_none() {
        1
    } else if e.alt_m.is_some() {
        3
    } else {
        2
    }
}

/// `--emit json`: one gpsd-style `TPV` object per line: `class`, `mode`, `status`, `time`,
/// `lat`, `lon`, `altMSL`, `track`, `speed`, `eph`, `epx`, `epy` and a `deadreckon` object
/// with the navigator's `mode`, `radius95_m` and `since_fix_s`. `eph` is the 95 % radius;
/// `epx` and `epy` are the 95 % half-widths along longitude and latitude (1.96 σ).
#[derive(Debug, Clone, Copy, Default)]
pub struct JsonFormat;

/// `epx` and `epy` in sigmas: the 95 % half-width of a 1-D Gaussian (`√χ²₁(0.95)`,
/// `filter::ekf::radius95::K95_1D`) to two decimals.
const EP95_SIGMAS: f64 = 1.96;

fn num(s: &mut String, key: &str, v: f64, decimals: usize) {
    if v.is_finite() {
        let v = if v == 0.0 { 0.0 } else { v };
        let _ = write!(s, ",\"{key}\":{v:.decimals$}");
    }
}

impl EpochFormat for JsonFormat {
    fn epoch(&mut self, e: &OutEpoch, out: &mut Vec<u8>) {
        let mut s = String::with_capacity(320);
        let _ = write!(
            s,
            "{{\"class\":\"TPV\",\"mode\":{},\"status\":{}",
            gpsd_mode(e),
            gpsd_status(e)
        );
        if let Some(u) = e.utc.and_then(nmea_out::fields::round_cs) {
            let _ = write!(
                s,
                ",\"time\":\"{}\"",
                u.to_rfc3339_opts(chrono::SecondsFormat::Millis, true)
            );
        }
        if let Some(x) = e.estimate.filter(|_| e.solution.has_position()) {
            let (track, speed) = nmea_out::epoch::course_and_sog(&x);
            num(&mut s, "lat", x.lat_deg, 9);
            num(&mut s, "lon", x.lon_deg, 9);
            if let Some(a) = e.alt_m {
                num(&mut s, "altMSL", a, 3);
            }
            num(&mut s, "track", track, 4);
            num(&mut s, "speed", speed, 3);
            num(&mut s, "eph", x.radius95_m, 3);
            num(&mut s, "epx", EP95_SIGMAS * x.sigma_e_m, 3);
            num(&mut s, "epy", EP95_SIGMAS * x.sigma_n_m, 3);
            let _ = write!(s, ",\"deadreckon\":{{\"mode\":\"{}\"", x.mode.as_str());
            num(&mut s, "radius95_m", x.radius95_m, 3);
            num(&mut s, "since_fix_s", x.since_fix_s, 3);
            s.push('}');
        } else {
            s.push_str(",\"deadreckon\":{\"mode\":\"init\"}");
        }
        s.push_str("}\n");
        out.extend_from_slice(s.as_bytes());
    }
}
