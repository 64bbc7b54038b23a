//! One GNSS epoch, assembled from whatever the receiver sent.

use chrono::{DateTime, Utc};

/// Plausible GNSS altitudes, m: a value outside is a corrupted field, not a place (hazard
/// D9), and is dropped.
pub const PLAUSIBLE_ALT_M: core::ops::RangeInclusive<f64> = -1000.0..=50_000.0;

/// Plausible geoid separations, m: the geoid lies within about −107 m … +86 m of the WGS84
/// ellipsoid everywhere (EGM96); a value outside is a corrupted field and is dropped.
pub const PLAUSIBLE_GEOID_SEP_M: core::ops::RangeInclusive<f64> = -200.0..=200.0;

/// What kind of position a fix is. `Dr` is the receiver's own dead reckoning: kept and
/// labelled, never fused as GNSS truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FixKind {
    /// No position (GGA quality 0, RMC status V).
    None,
    /// Autonomous GNSS.
    Gps,
    /// Differential / SBAS.
    Dgps,
    /// RTK fixed.
    Rtk,
    /// RTK float.
    RtkFloat,
    /// Receiver dead reckoning (GGA quality 6, FAA mode E, RMC status E).
    Dr,
    /// Manual input (GGA quality 7).
    Manual,
    /// Simulator (GGA quality 8).
    Sim,
}

impl FixKind {
    /// The name used in CSV and JSON output: `none gps dgps rtk rtk-float dr manual sim`.
    pub fn as_str(self) -> &'static str {
        match self {
            FixKind::None => "none",
            FixKind::Gps => "gps",
            FixKind::Dgps => "dgps",
            FixKind::Rtk => "rtk",
            FixKind::RtkFloat => "rtk-float",
            FixKind::Dr => "dr",
            FixKind::Manual => "manual",
            FixKind::Sim => "sim",
        }
    }

    /// Parses [`FixKind::as_str`]'s names.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "none" => FixKind::None,
            "gps" => FixKind::Gps,
            "dgps" => FixKind::Dgps,
            "rtk" => FixKind::Rtk,
            "rtk-float" => FixKind::RtkFloat,
            "dr" => FixKind::Dr,
            "manual" => FixKind::Manual,
            "sim" => FixKind::Sim,
            _ => return None,
        })
    }

    /// Whether a fix of this kind is a real satellite position that a filter may fuse.
    /// `Sim` counts: simulated logs stand in for a receiver.
    pub fn is_gnss_position(self) -> bool {
        matches!(
            self,
            FixKind::Gps | FixKind::Dgps | FixKind::Rtk | FixKind::RtkFloat | FixKind::Sim
        )
    }
}

/// One GNSS epoch.
///
/// `t_s` is the time on the log's common clock (the logger's `T` for the crate's own log,
/// seconds since the Unix epoch for plain NMEA); `utc` is the receiver's own time when known.
#[derive(Debug, Clone, PartialEq)]
pub struct GnssFix {
    /// Time on the common clock, s.
    pub t_s: f64,
    /// Receiver UTC time, when known.
    pub utc: Option<DateTime<Utc>>,
    /// Latitude, degrees north, WGS84.
    pub lat_deg: f64,
    /// Longitude, degrees east, WGS84.
    pub lon_deg: f64,
    /// Altitude, m: above mean sea level (the geoid) for NMEA, as the source gives it
    /// otherwise. [`ellipsoidal_height_m`](Self::ellipsoidal_height_m) is the height above
    /// the WGS84 ellipsoid.
    pub alt_m: Option<f64>,
    /// Geoid separation N, m: the height of the geoid (mean sea level) above the WGS84
    /// ellipsoid here, as NMEA GGA and GNS report it with the altitude; `None` when the
    /// source gives none.
    pub geoid_sep_m: Option<f64>,
    /// Fix kind.
    pub kind: FixKind,
    /// Satellites used.
    pub sats: Option<u8>,
    /// Horizontal dilution of precision.
    pub hdop: Option<f64>,
    /// Speed over ground, m/s.
    pub speed_mps: Option<f64>,
    /// Course over ground, degrees true, `[0, 360)`.
    pub course_deg: Option<f64>,
    /// Horizontal position standard deviation per axis (east and north), m.
    pub sigma_m: Option<f64>,
    /// Magnetic variation, degrees, east-positive.
    pub mag_var_deg: Option<f64>,
}

impl GnssFix {
    /// Height above the WGS84 ellipsoid, m, which the World Magnetic Model and the geodesy
    /// take: `alt_m + geoid_sep_m`. Without a geoid separation `alt_m` is taken as it is:
    /// right for sources that give the ellipsoidal height (Android's `Location`, the
    /// simulator), and off by the geoid separation (|N| < 110 m) for a mean-sea-level
    /// altitude, which moves the modelled field by a few nT and the declination by well
    /// under 0.01°. `None` without an altitude.
    pub fn ellipsoidal_height_m(&self) -> Option<f64> {
        self.alt_m.map(|h| h + self.geoid_sep_m.unwrap_or(0.0))
    }

    /// A fix with a position and nothing else known.
    pub fn new(t_s: f64, lat_deg: f64, lon_deg: f64) -> Self {
        Self {
            t_s,
            utc: None,
            lat_deg,
            lon_deg,
            alt_m: None,
            geoid_sep_m: None,
            kind: FixKind::Gps,
            sats: None,
            hdop: None,
            speed_mps: None,
            course_deg: None,
            sigma_m: None,
            mag_var_deg: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipsoidal_height_adds_the_geoid_separation_when_known() {
        let mut f = GnssFix::new(0.0, 48.1, 11.6);
        assert_eq!(f.ellipsoidal_height_m(), None);
        f.alt_m = Some(520.0);
        assert_eq!(f.ellipsoidal_height_m(), Some(520.0));
        f.geoid_sep_m = Some(47.0);
        assert_eq!(f.ellipsoidal_height_m(), Some(567.0));
        f.alt_m = None;
        assert_eq!(f.ellipsoidal_height_m(), None);
    }
}
