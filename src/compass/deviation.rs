//! Compass deviation: the classic curve a ship's compass adjuster uses,
//!
//! ```text
//! δ(ψ) = A + B·sin ψ + C·cos ψ + D·sin 2ψ + E·cos 2ψ        corrected = ψ + δ(ψ)
//! ```
//!
//! with ψ the compass (magnetic) heading after the iron correction and levelling, and
//! δ = reference − compass. The [`Compass`](super::Compass) applies the curve; a
//! course-aided calibration (`calibration::DeviationFit`) produces it.

use crate::angle::wrap_deg_360;
use crate::math::{cos, sin};

/// The deviation curve's coefficients, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
pub struct DeviationCurve {
    /// A: constant (index error, mounting yaw).
    pub a_deg: f64,
    /// B: coefficient of sin ψ (fore-aft hard iron).
    pub b_deg: f64,
    /// C: coefficient of cos ψ (athwartships hard iron).
    pub c_deg: f64,
    /// D: coefficient of sin 2ψ (soft iron).
    pub d_deg: f64,
    /// E: coefficient of cos 2ψ (soft iron).
    pub e_deg: f64,
}

impl DeviationCurve {
    /// δ(ψ), degrees.
    pub fn deviation_deg(&self, compass_deg: f64) -> f64 {
        let p = compass_deg.to_radians();
        self.a_deg
            + self.b_deg * sin(p)
            + self.c_deg * cos(p)
            + self.d_deg * sin(2.0 * p)
            + self.e_deg * cos(2.0 * p)
    }

    /// The corrected heading ψ + δ(ψ), `[0, 360)` degrees.
    pub fn apply(&self, compass_deg: f64) -> f64 {
        wrap_deg_360(compass_deg + self.deviation_deg(compass_deg))
    }

    /// Whether all five coefficients are finite.
    pub fn is_finite(&self) -> bool {
        [self.a_deg, self.b_deg, self.c_deg, self.d_deg, self.e_deg]
            .iter()
            .all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_term_at_its_peak() {
        let c = DeviationCurve {
            a_deg: 1.0,
            b_deg: 2.0,
            c_deg: 3.0,
            d_deg: 4.0,
            e_deg: 5.0,
        };
        // ψ = 0: A + C + E; ψ = 90: A + B − E; ψ = 45: A + (B + C)/√2 + D.
        assert!((c.deviation_deg(0.0) - 9.0).abs() < 1e-12);
        assert!((c.deviation_deg(90.0) - (-2.0)).abs() < 1e-12);
        let s = core::f64::consts::FRAC_1_SQRT_2;
        assert!((c.deviation_deg(45.0) - (1.0 + 5.0 * s + 4.0)).abs() < 1e-12);
        assert_eq!(DeviationCurve::default().deviation_deg(123.0), 0.0);
    }

    #[test]
    fn apply_wraps_into_0_360() {
        let c = DeviationCurve {
            a_deg: 5.0,
            ..DeviationCurve::default()
        };
        assert!((c.apply(358.0) - 3.0).abs() < 1e-12);
        let back = DeviationCurve {
            a_deg: -5.0,
            ..DeviationCurve::default()
        };
        assert!((back.apply(2.0) - 357.0).abs() < 1e-12);
    }

    #[test]
    fn a_non_finite_coefficient_is_seen() {
        assert!(DeviationCurve::default().is_finite());
        for k in 0..5 {
            let mut v = [0.0; 5];
            v[k] = f64::NAN;
            let c = DeviationCurve {
                a_deg: v[0],
                b_deg: v[1],
                c_deg: v[2],
                d_deg: v[3],
                e_deg: v[4],
            };
            assert!(!c.is_finite(), "{k}");
        }
    }
}
