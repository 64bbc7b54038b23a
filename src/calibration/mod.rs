//! Magnetometer calibration for vehicles: the paper's min/max, 2-D ellipse, 3-D sphere and
//! ellipsoid fits with an automatic choice and a quality report; the fit of the compass
//! deviation curve from GNSS course (the pairs it takes, `pairs`); online hard-iron
//! tracking and disturbance detection; a drive's calibration samples and the calibration
//! file (std).
//!
//! Every fit produces the one correction type of the compass,
//! [`IronCorrection`](crate::compass::IronCorrection) (`m = S·(raw − h)`, body frame, before
//! levelling). Frames and signs: [conventions](crate::conventions).

pub(crate) mod deviation;
pub(crate) mod ellipse;
pub(crate) mod ellipsoid;
pub(crate) mod error;
#[cfg(feature = "std")]
pub(crate) mod file;
pub(crate) mod fit;
pub(crate) mod lm;
pub(crate) mod normalise;
pub(crate) mod online;
pub(crate) mod pairs;
pub(crate) mod report;
#[cfg(feature = "std")]
pub(crate) mod samples;
pub(crate) mod sphere;
pub(crate) mod unit_fit;
pub(crate) mod vertical;
pub(crate) mod z_offset;

#[cfg(test)]
mod tests;

pub use deviation::{DeviationFit, DeviationGate, MIN_DEVIATION_PAIRS, SectorTable};
pub use error::CalibrationError;
#[cfg(feature = "std")]
pub use file::{CalibrationFile, PlaceJson};
pub use fit::{Calibration, FitMethod, FitSettings, fit, fit_auto, z_observed};
pub use online::{OnlineCalibrator, OnlineOutcome, OnlineSettings};
pub use pairs::{DeviationPairs, deviation_pairs};
pub use report::CalibrationReport;
#[cfg(feature = "std")]
pub use samples::{CalibrationSamples, looks_like_xyz, parse_xyz};
pub use z_offset::{ZOffset, heading_error_from_z_error_deg};
