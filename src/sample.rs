//! What every source produces: one sample on the common clock (no_std).
//!
//! Readers, live sources, the simulator and embedding apps all hand [`Record`]s to
//! [`DeadReckoner`](crate::DeadReckoner).

use crate::gnss::GnssFix;

/// A reference position and motion from the log (simulator ground truth). Never fused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Time, s.
    pub t_s: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// True heading, degrees, when known.
    pub heading_deg: Option<f64>,
    /// Speed, m/s, when known.
    pub speed_mps: Option<f64>,
}

/// One sample from a log, in the vehicle frame once a mounting has been applied
/// (sensor frame before). Times are seconds on the log's common clock.
#[derive(Debug, Clone, PartialEq)]
pub enum Record {
    /// A GNSS epoch.
    Fix(GnssFix),
    /// Magnetometer, µT.
    Mag {
        /// Time, s.
        t_s: f64,
        /// Field, µT, x y z.
        ut: [f64; 3],
    },
    /// Accelerometer, specific force, m/s².
    Acc {
        /// Time, s.
        t_s: f64,
        /// Specific force, m/s², x y z.
        mps2: [f64; 3],
    },
    /// Gyroscope, rad/s.
    Gyr {
        /// Time, s.
        t_s: f64,
        /// Rate, rad/s, x y z.
        rad_s: [f64; 3],
    },
    /// Vehicle speed along its forward axis, m/s, negative in reverse.
    Spd {
        /// Time, s.
        t_s: f64,
        /// Speed, m/s.
        mps: f64,
    },
    /// A heading from a heading sentence (HDG, HDM, HDT, THS).
    Heading {
        /// Time, s.
        t_s: f64,
        /// Heading, degrees.
        heading_deg: f64,
        /// Whether referred to true north (HDT, THS) or magnetic (HDG, HDM).
        is_true: bool,
    },
    /// Ground truth.
    Truth(Truth),
}

impl Record {
    /// The record's time, s.
    pub fn t_s(&self) -> f64 {
        match self {
            Record::Fix(f) => f.t_s,
            Record::Mag { t_s, .. }
            | Record::Acc { t_s, .. }
            | Record::Gyr { t_s, .. }
            | Record::Spd { t_s, .. }
            | Record::Heading { t_s, .. } => *t_s,
            Record::Truth(t) => t.t_s,
        }
    }
}
