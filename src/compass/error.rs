//! Why the compass could not produce a reading.

use core::fmt;

/// Errors of the compass chain and its building blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CompassError {
    /// An input value is NaN or infinite.
    NonFiniteInput {
        /// Which input (`"mag_body_ut"`, `"accel_body_mps2"`, ...).
        what: &'static str,
    },
    /// A configuration value is out of range or not finite.
    InvalidConfig {
        /// Which setting.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// x = y = 0: the horizontal field is zero and no heading exists.
    ZeroHorizontalField,
    /// The accelerometer reading has zero length (free fall): no tilt can be derived.
    ZeroAcceleration,
    /// The eight-point comparators gave a combination that is no direction (both axes Mid):
    /// the field is weaker than `sin 22.5°` of the full scale.
    NoEightPointDirection,
    /// A full-scale value that is zero, negative or not finite.
    InvalidFullScale {
        /// The offending value.
        full_scale: f64,
    },
}

impl fmt::Display for CompassError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CompassError::NonFiniteInput { what } => write!(f, "{what} is not finite"),
            CompassError::InvalidConfig { what, value } => {
                write!(f, "invalid compass setting {what} = {value}")
            }
            CompassError::ZeroHorizontalField => {
                write!(f, "horizontal field is zero (x = y = 0): heading undefined")
            }
            CompassError::ZeroAcceleration => {
                write!(f, "accelerometer reading has zero length: tilt undefined")
            }
            CompassError::NoEightPointDirection => write!(
                f,
                "both axes below the sin 22.5° threshold: field weaker than the full scale assumes"
            ),
            CompassError::InvalidFullScale { full_scale } => {
                write!(
                    f,
                    "full scale must be positive and finite, got {full_scale}"
                )
            }
        }
    }
}

impl core::error::Error for CompassError {}
