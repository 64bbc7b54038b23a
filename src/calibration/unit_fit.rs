//! What every geometric fit produces before it is scaled to a field: the centre and the
//! matrix that maps the fitted ellipse/ellipsoid onto the unit circle/sphere.

use nalgebra::{Matrix2, Matrix3};

/// A fitted surface: `|S_unit·(p − h)| = 1` on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct UnitFit {
    /// Hard iron h (the centre), input unit. z is 0 for 2-D fits.
    pub hard_iron: [f64; 3],
    /// S_unit, row-major, 1/input unit. For 2-D fits the z row and column are
    /// `[0, 0, s]` with `s` the mean horizontal scale.
    pub soft_unit: [[f64; 3]; 3],
    /// Geometric-mean radius of the fitted surface, input unit.
    pub radius_in: f64,
    /// 2 for the horizontal fits (min/max, ellipse), 3 for sphere and ellipsoid.
    pub dims: usize,
    /// One-sigma uncertainty of `hard_iron` from the fit's linearised covariance, input
    /// unit (3-D fits; `None` for the 2-D fits and when the covariance is singular).
    pub hard_iron_sigma_in: Option<[f64; 3]>,
}

/// Square root of a symmetric positive definite 2×2, or `None` with the smallest eigenvalue.
pub(crate) fn sym2_sqrt(m: &Matrix2<f64>) -> Result<Matrix2<f64>, f64> {
    let e = m.symmetric_eigen();
    let min = e.eigenvalues.min();
    if !(min > 0.0 && min.is_finite()) {
        return Err(min);
    }
    let d = Matrix2::from_diagonal(&e.eigenvalues.map(crate::math::sqrt));
    Ok(e.eigenvectors * d * e.eigenvectors.transpose())
}

/// Square root of a symmetric positive definite 3×3, or `Err` with the smallest eigenvalue.
pub(crate) fn sym3_sqrt(m: &Matrix3<f64>) -> Result<Matrix3<f64>, f64> {
    let e = m.symmetric_eigen();
    let min = e.eigenvalues.min();
    if !(min > 0.0 && min.is_finite()) {
        return Err(min);
    }
    let d = Matrix3::from_diagonal(&e.eigenvalues.map(crate::math::sqrt));
    Ok(e.eigenvectors * d * e.eigenvectors.transpose())
}

/// Cube root of a positive number (NaN-free: non-positive input gives 0).
pub(crate) fn cbrt_pos(x: f64) -> f64 {
    if x > 0.0 && x.is_finite() {
        crate::math::exp(crate::math::ln(x) / 3.0)
    } else {
        0.0
    }
}

/// Row-major array of a 3×3.
pub(crate) fn to_rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}
