//! Simulated drives with ground truth (std).
//!
//! A [`Scenario`] builds a road; `trajectory::drive` drives it under the vehicle's
//! kinematic limits; the `sensors` turn the true motion into what a magnetometer,
//! accelerometer, gyro, speed sensor and GNSS receiver would log, each with the errors its
//! [`SimConfig`] section documents. [`simulate`] does all three and returns time-ordered
//! [`Record`]s, TRUTH included, ready for [`crate::log::own::write_record`].
//!
//! Everything is deterministic for a seed: each sensor draws from its own ChaCha8 stream.
//!
//! ```
//! use deadreckon::sim::{simulate, Scenario, SimConfig};
//! let cfg = SimConfig { duration_s: 60.0, ..SimConfig::default() };
//! let drive = simulate(Scenario::City, &cfg, 7).unwrap();
//! assert!(drive.records.len() > 4000);
//! ```
//!
//! [`Record`]: crate::log::Record

pub(crate) mod config;
pub(crate) mod drive;
pub(crate) mod scenario;
pub(crate) mod sensors;
#[cfg(test)]
pub(crate) mod straight;
pub(crate) mod trajectory;

pub use config::{
    AccConfig, GnssConfig, GyroConfig, MAX_DURATION_S, MagConfig, MountConfig, SimConfig,
    SpeedConfig, VehicleConfig,
};
pub use drive::{
    CAL_FIT_S, SimCalibration, SimCalibrationError, SimDrive, simulate, uncalibrated_warning,
};
pub use scenario::{Scenario, UnknownScenario};
pub use trajectory::{Env, Segment, Shape, Trajectory, TruthState};

use core::fmt;

/// Why a drive could not be simulated.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// A parameter out of range: its name and value.
    InvalidConfig {
        /// The parameter, as `section.field`.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A road segment that cannot be driven.
    InvalidRoad(String),
    /// The World Magnetic Model rejected the place or date.
    Wmm(String),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::InvalidConfig { field, value } => {
                write!(f, "simulator parameter {field} out of range: {value}")
            }
            SimError::InvalidRoad(m) => write!(f, "invalid road: {m}"),
            SimError::Wmm(m) => write!(f, "world magnetic model: {m}"),
        }
    }
}

impl std::error::Error for SimError {}
