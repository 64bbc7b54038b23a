//! Nearby iron: the correction m = S·(raw − h) that every calibration produces, and the
//! paper's min/max method (AN-203 eqs. 5–7) that is the first way to get one.
//!
//! The correction belongs on the raw body-frame vector, before levelling: hard and soft iron
//! are fixed to the vehicle, so they tilt with it. The paper applies it after levelling,
//! which is exact only on level ground (see the test `paper_order_is_wrong_on_a_slope`).

use core::fmt;

/// A hard- and soft-iron correction, `m = S·(raw − h)`, in the body frame.
///
/// `soft_iron` S is 3×3, row-major (`soft_iron[row][col]`); `hard_iron` h is in the raw
/// unit. See the [conventions](crate::conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IronCorrection {
    /// Soft-iron matrix S, row-major, dimensionless (or raw unit → output unit).
    pub soft_iron: [[f64; 3]; 3],
    /// Hard-iron offset h, in the raw unit.
    pub hard_iron: [f64; 3],
}

impl Default for IronCorrection {
    fn default() -> Self {
        Self::identity()
    }
}

impl IronCorrection {
    /// No correction: S = I, h = 0.
    pub fn identity() -> Self {
        IronCorrection {
            soft_iron: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            hard_iron: [0.0; 3],
        }
    }

    /// `S·(raw − h)`.
    ///
    /// # Units
    /// `raw` in the unit the correction was fitted in; the result in the unit S scales to
    /// (µT for the crate's fits when a place is given).
    #[inline]
    pub fn apply(&self, raw: [f64; 3]) -> [f64; 3] {
        let d = [
            raw[0] - self.hard_iron[0],
            raw[1] - self.hard_iron[1],
            raw[2] - self.hard_iron[2],
        ];
        let s = &self.soft_iron;
        [
            s[0][0] * d[0] + s[0][1] * d[1] + s[0][2] * d[2],
            s[1][0] * d[0] + s[1][1] * d[1] + s[1][2] * d[2],
            s[2][0] * d[0] + s[2][1] * d[1] + s[2][2] * d[2],
        ]
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.soft_iron.iter().flatten().all(|v| v.is_finite())
            && self.hard_iron.iter().all(|v| v.is_finite())
    }

    /// Whether this is the identity (no correction).
    pub fn is_identity(&self) -> bool {
        *self == Self::identity()
    }
}

/// Why a min/max calibration failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IronError {
    /// A min or max is NaN or infinite.
    NonFinite,
    /// An axis has zero (or negative) range: the circle was not driven.
    DegenerateSpan {
        /// The axis, `'x'` or `'y'`.
        axis: char,
        /// Its min.
        min: f64,
        /// Its max.
        max: f64,
    },
    /// No samples were given.
    NoSamples,
}

impl fmt::Display for IronError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IronError::NonFinite => write!(f, "min/max values must be finite"),
            IronError::DegenerateSpan { axis, min, max } => write!(
                f,
                "{axis} axis has no span (min {min}, max {max}): drive a full circle"
            ),
            IronError::NoSamples => write!(f, "no samples for the min/max calibration"),
        }
    }
}

impl core::error::Error for IronError {}

/// The extremes of X and Y recorded while driving a level circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinMax {
    /// Smallest X reading.
    pub x_min: f64,
    /// Largest X reading.
    pub x_max: f64,
    /// Smallest Y reading.
    pub y_min: f64,
    /// Largest Y reading.
    pub y_max: f64,
}

impl MinMax {
    /// The extremes of a set of (x, y) readings; non-finite samples are skipped.
    ///
    /// # Errors
    /// [`IronError::NoSamples`] when no finite sample is given.
    pub fn from_samples<I: IntoIterator<Item = (f64, f64)>>(samples: I) -> Result<Self, IronError> {
        let mut mm: Option<MinMax> = None;
        for (x, y) in samples {
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            mm = Some(match mm {
                None => MinMax {
                    x_min: x,
                    x_max: x,
                    y_min: y,
                    y_max: y,
                },
                Some(m) => MinMax {
                    x_min: m.x_min.min(x),
                    x_max: m.x_max.max(x),
                    y_min: m.y_min.min(y),
                    y_max: m.y_max.max(y),
                },
            });
        }
        mm.ok_or(IronError::NoSamples)
    }
}

/// The paper's calibration in its own convention: `X = Xsf·Xreading + Xoff`,
/// `Y = Ysf·Yreading + Yoff` (eq. 5).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
pub struct PaperCalibration {
    /// X scale factor (eq. 6).
    pub xsf: f64,
    /// Y scale factor (eq. 6).
    pub ysf: f64,
    /// X offset (eq. 7), in the reading unit.
    pub xoff: f64,
    /// Y offset (eq. 7), in the reading unit.
    pub yoff: f64,
}

impl PaperCalibration {
    /// AN-203 eqs. (6)–(7):
    ///
    /// ```text
    /// Xsf = max(1, (Ymax − Ymin)/(Xmax − Xmin))    Ysf = max(1, (Xmax − Xmin)/(Ymax − Ymin))
    /// Xoff = ((Xmax − Xmin)/2 − Xmax)·Xsf          Yoff = ((Ymax − Ymin)/2 − Ymax)·Ysf
    /// ```
    ///
    /// # Errors
    /// [`IronError::NonFinite`], [`IronError::DegenerateSpan`] for a zero range.
    ///
    /// ```
    /// use deadreckon::compass::{MinMax, PaperCalibration};
    /// // AN-203's worked example, in counts
    /// let p = PaperCalibration::from_min_max(&MinMax {
    ///     x_min: -3298.0, x_max: 2338.0, y_min: -3147.0, y_max: 1763.0,
    /// }).unwrap();
    /// assert_eq!(p.xsf, 1.0);
    /// assert!((p.ysf - 5636.0 / 4910.0).abs() < 1e-12);
    /// assert!((p.xoff - 480.0).abs() < 1e-9);
    /// ```
    pub fn from_min_max(mm: &MinMax) -> Result<Self, IronError> {
        let vals = [mm.x_min, mm.x_max, mm.y_min, mm.y_max];
        if vals.iter().any(|v| !v.is_finite()) {
            return Err(IronError::NonFinite);
        }
        let xs = mm.x_max - mm.x_min;
        let ys = mm.y_max - mm.y_min;
        if xs <= 0.0 {
            return Err(IronError::DegenerateSpan {
                axis: 'x',
                min: mm.x_min,
                max: mm.x_max,
            });
        }
        if ys <= 0.0 {
            return Err(IronError::DegenerateSpan {
                axis: 'y',
                min: mm.y_min,
                max: mm.y_max,
            });
        }
        let xsf = (ys / xs).max(1.0);
        let ysf = (xs / ys).max(1.0);
        Ok(PaperCalibration {
            xsf,
            ysf,
            xoff: (xs / 2.0 - mm.x_max) * xsf,
            yoff: (ys / 2.0 - mm.y_max) * ysf,
        })
    }

    /// Eq. (5) on one reading.
    pub fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        (self.xsf * x + self.xoff, self.ysf * y + self.yoff)
    }

    /// The same correction as `m = S·(raw − h)`: S = diag(Xsf, Ysf, 1),
    /// h = (−Xoff/Xsf, −Yoff/Ysf, 0) (the ellipse's centre). Z is left as read.
    pub fn to_correction(&self) -> IronCorrection {
        IronCorrection {
            soft_iron: [[self.xsf, 0.0, 0.0], [0.0, self.ysf, 0.0], [0.0, 0.0, 1.0]],
            hard_iron: [-self.xoff / self.xsf, -self.yoff / self.ysf, 0.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::diff_deg;
    use crate::compass::heading::heading_atan2;
    use crate::compass::tilt::tests::{field_ned, ned_to_body};
    use crate::compass::tilt::{Tilt, level_field};

    const PAPER: MinMax = MinMax {
        x_min: -3298.0,
        x_max: 2338.0,
        y_min: -3147.0,
        y_max: 1763.0,
    };

    #[test]
    fn paper_worked_example() {
        let p = PaperCalibration::from_min_max(&PAPER).unwrap();
        assert_eq!(p.xsf, 1.0);
        assert!((p.ysf - 5636.0 / 4910.0).abs() < 1e-12);
        assert!((p.ysf - 1.148).abs() < 5e-4);
        assert!((p.xoff - 480.0).abs() < 1e-9);
        assert!((p.yoff - 794.3).abs() < 0.05, "{}", p.yoff);
        // with the paper's rounded Ysf = 1.15: 692 · 1.15 = 795.8, printed "795"
        let yoff_rounded = (4910.0 / 2.0 - PAPER.y_max) * 1.15;
        assert!((yoff_rounded - 795.8).abs() < 1e-9);
        // eq. (5) and S·(raw − h) agree
        let c = p.to_correction();
        for (x, y) in [(100.0, -200.0), (-3298.0, 1763.0), (0.0, 0.0)] {
            let (ex, ey) = p.apply(x, y);
            let m = c.apply([x, y, 7.0]);
            assert!((m[0] - ex).abs() < 1e-9 && (m[1] - ey).abs() < 1e-9);
            assert_eq!(m[2], 7.0);
        }
        // the corrected circle is centred and round
        let (x0, _) = p.apply(PAPER.x_min, 0.0);
        let (x1, _) = p.apply(PAPER.x_max, 0.0);
        let (_, y0) = p.apply(0.0, PAPER.y_min);
        let (_, y1) = p.apply(0.0, PAPER.y_max);
        assert!((x0 + x1).abs() < 1e-9 && (y0 + y1).abs() < 1e-9);
        assert!(((x1 - x0) - (y1 - y0)).abs() < 1e-9);
    }

    #[test]
    fn degenerate_spans_are_errors() {
        let mut mm = PAPER;
        mm.x_max = mm.x_min;
        assert!(matches!(
            PaperCalibration::from_min_max(&mm),
            Err(IronError::DegenerateSpan { axis: 'x', .. })
        ));
        let mut mm = PAPER;
        mm.y_min = f64::NAN;
        assert_eq!(
            PaperCalibration::from_min_max(&mm),
            Err(IronError::NonFinite)
        );
        assert_eq!(
            MinMax::from_samples(core::iter::empty()),
            Err(IronError::NoSamples)
        );
        let mm = MinMax::from_samples([(1.0, 2.0), (f64::NAN, 0.0), (-1.0, 5.0)]).unwrap();
        assert_eq!(
            (mm.x_min, mm.x_max, mm.y_min, mm.y_max),
            (-1.0, 1.0, 2.0, 5.0)
        );
    }

    #[test]
    fn identity_is_identity() {
        let c = IronCorrection::identity();
        assert_eq!(c.apply([1.0, -2.0, 3.0]), [1.0, -2.0, 3.0]);
        assert!(c.is_identity() && c.is_finite());
    }

    /// The vehicle's iron, fixed to the body: raw = S⁻¹·m + h with S = diag(1, 1.15, 1).
    fn distort(m: [f64; 3]) -> [f64; 3] {
        [m[0] + 7.0, m[1] / 1.15 + 12.0, m[2] - 5.0]
    }

    #[test]
    fn paper_order_is_wrong_on_a_slope() {
        // calibrate from a level circle, as the paper does
        let level = Tilt::LEVEL;
        let field = field_ned(20.0, 65.0);
        let circle = (0..360).map(|d| {
            let r = distort(ned_to_body(field, d as f64, level));
            (r[0], r[1])
        });
        let p = PaperCalibration::from_min_max(&MinMax::from_samples(circle).unwrap()).unwrap();
        let mut corr = p.to_correction();
        corr.hard_iron[2] = -5.0; // z offset known (from a 3-D fit); the paper ignores Z
        // now drive on a 10° slope (nose up) with a little bank
        let tilt = Tilt::from_deg(3.0, 10.0);
        let mut worst_paper: f64 = 0.0;
        let mut worst_body: f64 = 0.0;
        for yaw in (0..360).step_by(15) {
            let yaw = yaw as f64;
            let raw = distort(ned_to_body(field, yaw, tilt));
            // crate order: correct in the body frame, then level
            let b = level_field(corr.apply(raw), tilt);
            let hb = heading_atan2(b[0], b[1]).unwrap().deg();
            // paper order: level the raw reading, then apply eq. (5)
            let l = level_field([raw[0], raw[1], raw[2] + 5.0], tilt);
            let (xp, yp) = p.apply(l[0], l[1]);
            let hp = heading_atan2(xp, yp).unwrap().deg();
            worst_body = worst_body.max(diff_deg(hb, yaw).abs());
            worst_paper = worst_paper.max(diff_deg(hp, yaw).abs());
        }
        assert!(worst_body < 1e-9, "body-frame order {worst_body}°");
        assert!(worst_paper > 1.0, "paper order only {worst_paper}°");
    }
}
