//! How good a calibration is: residuals before and after, heading coverage, fitted field
//! against the model, conditioning.

use super::normalise::is_finite3;
use crate::compass::IronCorrection;
use crate::math::{atan2, sqrt};
use nalgebra::Matrix3;

/// The quality of one calibration.
///
/// # Units
/// `*_in` in the input unit; `fitted_*_ut` and `expected_*_ut` in the corrected unit (µT when
/// a place was given); percentages of the field.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
pub struct CalibrationReport {
    /// Finite samples used.
    pub samples: usize,
    /// Non-finite samples skipped.
    pub samples_skipped: usize,
    /// RMS of `|raw| − mean |raw|` (horizontal part for 2-D fits), input unit.
    pub residual_before_in: f64,
    /// RMS of `|m| − R` after correction, expressed in the input unit.
    pub residual_after_in: f64,
    /// `residual_before_in` as % of the fitted field radius.
    #[cfg_attr(feature = "std", serde(default))]
    pub residual_before_pct: f64,
    /// `residual_after` as % of the corrected field.
    #[cfg_attr(feature = "std", serde(default))]
    pub residual_after_pct: f64,
    /// 45° heading sectors with data after correction (0–8), headings taken level.
    #[cfg_attr(feature = "std", serde(default))]
    pub coverage_8: u8,
    /// 22.5° heading sectors with data (0–16).
    pub coverage_16: u8,
    /// Mean corrected total field (3-D fits) or horizontal field (2-D fits).
    pub fitted_field_ut: f64,
    /// Mean corrected horizontal field, corrected unit.
    pub fitted_horizontal_ut: f64,
    /// The model's horizontal intensity at the place, µT.
    pub expected_horizontal_ut: Option<f64>,
    /// The model's total intensity at the place, µT.
    pub expected_total_ut: Option<f64>,
    /// Largest over smallest singular value of the soft-iron matrix (1 = no soft iron).
    pub eigenvalue_ratio: f64,
    /// Smallest over largest eigenvalue of the directions' second moment (3-D fits: 1/1 for
    /// an even sphere, near 0 for level-only data; 2-D fits: horizontal directions).
    pub direction_ratio: f64,
}

fn rms_dev(vals: impl Iterator<Item = f64> + Clone, centre: f64) -> f64 {
    let mut n = 0usize;
    let mut ss = 0.0;
    for v in vals {
        ss += (v - centre) * (v - centre);
        n += 1;
    }
    if n == 0 { 0.0 } else { sqrt(ss / n as f64) }
}

fn mean(vals: impl Iterator<Item = f64>) -> f64 {
    let mut n = 0usize;
    let mut s = 0.0;
    for v in vals {
        s += v;
        n += 1;
    }
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// Heading sectors with data: `(of 8, of 16)`, from level headings `atan2(−y, x)`.
pub(crate) fn coverage(points: impl Iterator<Item = [f64; 3]>) -> (u8, u8) {
    let mut s16 = [false; 16];
    let mut s8 = [false; 8];
    for m in points {
        if m[0] == 0.0 && m[1] == 0.0 {
            continue;
        }
        let h = crate::angle::wrap_deg_360(atan2(-m[1], m[0]).to_degrees());
        s16[crate::angle::sector_index(h, 16)] = true;
        s8[crate::angle::sector_index(h, 8)] = true;
    }
    (
        s8.iter().filter(|b| **b).count() as u8,
        s16.iter().filter(|b| **b).count() as u8,
    )
}

/// The report of a correction on its samples. `dims` 2 measures the horizontal field.
pub(crate) fn report(
    samples: &[[f64; 3]],
    c: &IronCorrection,
    dims: usize,
    radius_in: f64,
    expected_horizontal_ut: Option<f64>,
    expected_total_ut: Option<f64>,
) -> CalibrationReport {
    let finite = || samples.iter().filter(|p| is_finite3(p));
    let n = finite().count();
    let mag = |p: &[f64; 3]| {
        if dims == 2 {
            sqrt(p[0] * p[0] + p[1] * p[1])
        } else {
            sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
        }
    };
    let raw = finite().map(mag);
    let before = rms_dev(raw.clone(), mean(raw));
    let corrected = || finite().map(|p| c.apply(*p));
    let cm = corrected().map(|m| mag(&m));
    let fitted = mean(cm.clone());
    let after = rms_dev(cm, fitted);
    let s = Matrix3::from_fn(|i, j| c.soft_iron[i][j]);
    let (smin, smax) = if dims == 2 {
        let sv = s.fixed_view::<2, 2>(0, 0).into_owned().singular_values();
        (sv.min(), sv.max())
    } else {
        let sv = s.singular_values();
        (sv.min(), sv.max())
    };
    let scale = if dims == 2 {
        sqrt((s[(0, 0)] * s[(1, 1)] - s[(0, 1)] * s[(1, 0)]).abs())
    } else {
        super::unit_fit::cbrt_pos(s.determinant().abs())
    };
    // direction spread
    let mut m2 = Matrix3::<f64>::zeros();
    for m in corrected() {
        let v = if dims == 2 { [m[0], m[1], 0.0] } else { m };
        let l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if l > 0.0 {
            let u = nalgebra::Vector3::new(v[0] / l, v[1] / l, v[2] / l);
            m2 += u * u.transpose();
        }
    }
    let e = m2.symmetric_eigenvalues();
    let mut ev = [e[0], e[1], e[2]];
    ev.sort_unstable_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
    let direction_ratio = if dims == 2 {
        if ev[2] > 0.0 { ev[1] / ev[2] } else { 0.0 }
    } else if ev[2] > 0.0 {
        ev[0] / ev[2]
    } else {
        0.0
    };
    let (c8, c16) = coverage(corrected());
    let pct = |x: f64, of: f64| if of > 0.0 { 100.0 * x / of } else { 0.0 };
    CalibrationReport {
        samples: n,
        samples_skipped: samples.len() - n,
        residual_before_in: before,
        residual_after_in: if scale > 0.0 { after / scale } else { 0.0 },
        residual_before_pct: pct(before, radius_in),
        residual_after_pct: pct(after, fitted),
        coverage_8: c8,
        coverage_16: c16,
        fitted_field_ut: fitted,
        fitted_horizontal_ut: mean(corrected().map(|m| sqrt(m[0] * m[0] + m[1] * m[1]))),
        expected_horizontal_ut,
        expected_total_ut,
        eigenvalue_ratio: if smin > 0.0 { smax / smin } else { f64::MAX },
        direction_ratio,
    }
}
