//! Magnetometer calibration for vehicles: the paper's min/max, 2-D ellipse, 3-D sphere and
//! ellipsoid fits with an automatic choice and a quality report; the fit of the compass
//! deviation curve from GNSS course (the pairs it takes, [`pairs`]); online hard-iron
//! tracking and disturbance detection; a drive's calibration samples and the calibration
//! file (std).
//!
//! Every fit produces the one correction type of the compass,
//! [`IronCorrection`](crate::compass::IronCorrection) (`m = S·(raw − h)`, body frame, before
//! levelling). Frames and signs: [conventions](crate::conventions).

pub mod deviation;
pub mod ellipse;
pub mod ellipsoid;
pub mod error;
#[cfg(feature = "std")]
pub mod file;
pub mod fit;
pub mod lm;
pub mod normalise;
pub mod online;
pub mod pairs;
pub mod report;
#[cfg(feature = "std")]
pub mod samples;
pub mod sphere;
pub mod unit_fit;
pub mod vertical;
pub mod z_offset;

#[cfg(test)]
mod tests;

pub use deviation::{DeviationFit, DeviationGate, MIN_DEVIATION_PAIRS, SectorTable};
pub use error::CalibrationError;
pub use fit::{Calibration, FitMethod, FitSettings, fit, fit_auto, z_observed};
pub use online::{OnlineCalibrator, OnlineOutcome, OnlineSettings};
pub use pairs::{DeviationPairs, deviation_pairs};
pub use report::CalibrationReport;
#[cfg(feature = "std")]
pub use samples::CalibrationSamples;
pub use z_offset::ZOffset;
