//! The AN-203 compass and what goes past it.
//!
//! One file per concept: [`eight_point`](mod@eight_point) (comparators, no trigonometry), [`heading`]
//! (eq. 3 and the magnetic/true heading types), [`tilt`] (eq. 4 and the vector form),
//! [`iron`] (eqs. 5–7 and the correction `m = S·(raw − h)`), [`deviation`] (the curve
//! `ψ + δ(ψ)` left after the iron correction), [`declination`] (the World Magnetic Model), [`requirement`] (sensor sensitivity), and [`chain`] (the [`Compass`]).
//! Frames and signs: [conventions](crate::conventions).

pub mod chain;
pub mod declination;
pub mod deviation;
pub mod eight_point;
pub mod error;
pub mod flags;
pub mod heading;
pub mod iron;
pub mod requirement;
pub mod tilt;

pub use chain::{Compass, CompassConfig, CompassHeading, CompassReading};
pub use declination::{
    Declination, DeclinationError, DeclinationSource, ExpectedField, wmm_declination, wmm_field,
};
pub use deviation::DeviationCurve;
pub use eight_point::{AxisLevel, Point8, eight_point};
pub use error::CompassError;
pub use flags::CompassFlags;
pub use heading::{MagneticHeading, TrueHeading, heading_atan2, heading_eq3};
pub use iron::{IronCorrection, IronError, MinMax, PaperCalibration};
pub use requirement::{heading_resolution_deg, required_sensitivity};
pub use tilt::{
    Tilt, heading_vector_deg, level_field, tilt_compensate_an203, tilt_from_accel,
    vehicle_accel_body,
};
