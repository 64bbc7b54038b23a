//! 2-D ellipse fit for level driving in circles: general conic least squares, so rotated
//! ellipses (cross-coupled soft iron) are handled, unlike the paper's min/max.
//!
//! In normalised coordinates (see [`Normaliser`]) the conic
//! `a·u² + b·uv + c·v² + d·u + e·v = 1` is fitted by linear least squares (the origin, the
//! data's mean, lies inside the ellipse, so the constant term is never zero). Its centre
//! solves `2Q·u₀ = −(d, e)` with `Q = [[a, b/2], [b/2, c]]`, and `(u − u₀)ᵀ·Q/k·(u − u₀) = 1`
//! with `k = 1 + u₀ᵀQu₀`. The soft-iron block is the symmetric square root of `Q/k`.

use super::error::CalibrationError;
use super::normalise::{Normaliser, solve_normal};
use super::unit_fit::{UnitFit, sym2_sqrt};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// Fewest samples for the conic (5 unknowns, with margin).
pub(crate) const MIN_SAMPLES: usize = 8;

/// Fits an ellipse to the x–y components of the samples (z ignored).
///
/// # Errors
/// [`CalibrationError::TooFewSamples`], [`CalibrationError::Collinear`] (singular design:
/// points on a line), [`CalibrationError::NotPositiveDefinite`] (a hyperbola or parabola).
pub(crate) fn fit_ellipse(samples: &[[f64; 3]]) -> Result<UnitFit, CalibrationError> {
    let nz = Normaliser::new(samples, 2, MIN_SAMPLES)?;
    let mut ata = SMatrix::<f64, 5, 5>::zeros();
    let mut atb = SVector::<f64, 5>::zeros();
    for [u, v, _] in nz.points(samples, 2) {
        let phi = SVector::<f64, 5>::from([u * u, u * v, v * v, u, v]);
        ata += phi * phi.transpose();
        atb += phi;
    }
    let x = solve_normal(&ata, &atb)?;
    let q = Matrix2::new(x[0], x[1] / 2.0, x[1] / 2.0, x[2]);
    let l = Vector2::new(x[3], x[4]);
    let two_q_inv = (q * 2.0)
        .try_inverse()
        .ok_or(CalibrationError::NotPositiveDefinite {
            min_eigenvalue: 0.0,
        })?;
    let u0 = -(two_q_inv * l);
    let k = 1.0 + (u0.transpose() * q * u0)[0];
    if !(k > 0.0 && k.is_finite()) {
        return Err(CalibrationError::NotPositiveDefinite { min_eigenvalue: k });
    }
    let a = q / k;
    let s = sym2_sqrt(&a)
        .map_err(|min_eigenvalue| CalibrationError::NotPositiveDefinite { min_eigenvalue })?;
    let det = a.determinant();
    // geometric mean of the semi-axes 1/√λ, in input units
    let radius_in = nz.scale / crate::math::sqrt(crate::math::sqrt(det));
    let s_in = s / nz.scale;
    let mean_scale = crate::math::sqrt(s_in.determinant().abs());
    let fit = UnitFit {
        hard_iron: [
            nz.mean[0] + nz.scale * u0[0],
            nz.mean[1] + nz.scale * u0[1],
            0.0,
        ],
        soft_unit: [
            [s_in[(0, 0)], s_in[(0, 1)], 0.0],
            [s_in[(1, 0)], s_in[(1, 1)], 0.0],
            [0.0, 0.0, mean_scale],
        ],
        radius_in,
        dims: 2,
        hard_iron_sigma_in: None,
    };
    if fit.soft_unit.iter().flatten().all(|v| v.is_finite()) && radius_in.is_finite() {
        Ok(fit)
    } else {
        Err(CalibrationError::NotConverged)
    }
}
