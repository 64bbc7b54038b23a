//! The AN-203 compass and what goes past it.
//!
//! One file per concept: `eight_point` (comparators, no trigonometry), `heading`
//! (eq. 3 and the magnetic/true heading types), `tilt` (eq. 4 and the vector form),
//! `iron` (eqs. 5–7 and the correction `m = S·(raw − h)`), `deviation` (the curve
//! `ψ + δ(ψ)` left after the iron correction), `declination` (the World Magnetic Model), `requirement` (sensor sensitivity), and `chain` (the [`Compass`]).
//! Frames and signs: [conventions](crate::conventions).

pub(crate) mod chain;
pub(crate) mod declination;
pub(crate) mod deviation;
pub(crate) mod eight_point;
pub(crate) mod error;
pub(crate) mod flags;
pub(crate) mod heading;
pub(crate) mod iron;
pub(crate) mod requirement;
pub(crate) mod tilt;

pub use chain::{Compass, CompassConfig, CompassHeading, CompassReading};
pub use declination::{
    Declination, DeclinationError, DeclinationSource, ExpectedField, wmm_declination, wmm_field,
};
pub use deviation::DeviationCurve;
pub use eight_point::{AxisLevel, Point8, eight_point};
pub use error::CompassError;
pub use flags::CompassFlags;
pub use heading::{Heading, MagneticHeading, TrueHeading, heading_atan2, heading_eq3};
pub use iron::{IronCorrection, IronError, MinMax, PaperCalibration};
pub use requirement::{heading_resolution_deg, required_sensitivity};
pub use tilt::{
    Tilt, heading_vector_deg, level_field, tilt_compensate_an203, tilt_from_accel,
    vehicle_accel_body,
};
