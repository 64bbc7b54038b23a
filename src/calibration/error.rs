//! Why a calibration could not be computed.

use core::fmt;

/// Errors of the calibration fits. Never NaN: a fit that cannot be trusted is one of these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CalibrationError {
    /// Fewer finite samples than the model needs.
    TooFewSamples {
        /// Finite samples given.
        got: usize,
        /// Samples the method needs.
        need: usize,
    },
    /// The samples cover too few headings (sectors of 45° with data, of 8).
    SingleHeading {
        /// Sectors with data.
        sectors_8: u8,
    },
    /// The samples lie on a line (2-D) or a plane/line (3-D): the fit's equations are
    /// singular.
    Collinear {
        /// Ratio of the smallest to the largest singular value of the design.
        condition: f64,
    },
    /// The fitted conic or quadric is not an ellipse/ellipsoid (a soft-iron matrix that is not
    /// positive definite).
    NotPositiveDefinite {
        /// Smallest eigenvalue found.
        min_eigenvalue: f64,
    },
    /// The fitted surface leaves a residual too large for the data to be a circle or an
    /// ellipse (a blob at one heading, a disturbed recording, the wrong method for the data).
    PoorFit {
        /// Residual after the fit, % of the field.
        residual_after_pct: f64,
    },
    /// The iteration did not give a finite result.
    NotConverged,
    /// A place was given whose expected field is not usable.
    InvalidPlace,
}

impl fmt::Display for CalibrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CalibrationError::TooFewSamples { got, need } => {
                write!(
                    f,
                    "too few samples: {got}, the method needs at least {need}"
                )
            }
            CalibrationError::SingleHeading { sectors_8 } => write!(
                f,
                "samples cover only {sectors_8} of 8 heading sectors: drive a full circle"
            ),
            CalibrationError::Collinear { condition } => write!(
                f,
                "samples are collinear or planar (condition {condition:.2e}): not enough directions"
            ),
            CalibrationError::NotPositiveDefinite { min_eigenvalue } => write!(
                f,
                "fit is not an ellipse/ellipsoid (eigenvalue {min_eigenvalue:.3e} ≤ 0)"
            ),
            CalibrationError::PoorFit { residual_after_pct } => write!(
                f,
                "fit leaves {residual_after_pct:.1} % of the field unexplained: not a circle/ellipse"
            ),
            CalibrationError::NotConverged => write!(f, "fit did not converge to a finite result"),
            CalibrationError::InvalidPlace => {
                write!(f, "expected field at the place is not usable")
            }
        }
    }
}

impl core::error::Error for CalibrationError {}
