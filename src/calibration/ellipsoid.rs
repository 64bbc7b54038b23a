//! 3-D ellipsoid fit: hard iron plus symmetric soft iron (full) or axis-aligned soft iron
//! (diagonal). Algebraic first, then Levenberg–Marquardt on the residual `|S·(u − h)| − 1`.
//!
//! Algebraic step, in normalised coordinates: the quadric
//! `uᵀMu + 2gᵀu = 1` (M symmetric; diagonal for the diagonal model) by linear least squares;
//! centre `u₀ = −M⁻¹g`, `k = 1 + u₀ᵀMu₀`, `A = M/k` must be positive definite, `S = √A`.

use super::error::CalibrationError;
use super::lm::{levenberg_marquardt, parameter_sigmas};
use super::normalise::{Normaliser, solve_normal};
use super::unit_fit::{UnitFit, cbrt_pos, sym3_sqrt, to_rows};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Fewest samples for the full model (9 unknowns, with margin).
pub(crate) const MIN_SAMPLES: usize = 15;

/// Which soft-iron matrix the ellipsoid may have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SoftIron {
    /// Axis-aligned scale factors only (6 unknowns).
    Diagonal,
    /// Any symmetric positive definite matrix (9 unknowns).
    Full,
}

fn sym_from(p: &[f64]) -> Matrix3<f64> {
    // p = [s11, s22, s33, s12, s13, s23]
    Matrix3::new(p[0], p[3], p[4], p[3], p[1], p[5], p[4], p[5], p[2])
}

/// Fits an ellipsoid to the samples.
///
/// # Errors
/// [`CalibrationError::TooFewSamples`], [`CalibrationError::Collinear`] (the samples do not
/// span 3-D: level driving only, or a line), [`CalibrationError::NotPositiveDefinite`],
/// [`CalibrationError::NotConverged`].
pub(crate) fn fit_ellipsoid(
    samples: &[[f64; 3]],
    model: SoftIron,
) -> Result<UnitFit, CalibrationError> {
    let nz = Normaliser::new_3d(samples, MIN_SAMPLES)?;
    let pts = || nz.points(samples, 3);

    // Algebraic fit: 9 unknowns (full) or 6 (diagonal), solved in a 9×9 system with unused
    // rows pinned to zero for the diagonal model.
    let mut ata = SMatrix::<f64, 9, 9>::zeros();
    let mut atb = SVector::<f64, 9>::zeros();
    for u in pts() {
        let [x, y, z] = u;
        let phi = SVector::<f64, 9>::from([
            x * x,
            y * y,
            z * z,
            2.0 * x * y,
            2.0 * x * z,
            2.0 * y * z,
            2.0 * x,
            2.0 * y,
            2.0 * z,
        ]);
        ata += phi * phi.transpose();
        atb += phi;
    }
    if model == SoftIron::Diagonal {
        for k in 3..6 {
            for j in 0..9 {
                ata[(k, j)] = 0.0;
                ata[(j, k)] = 0.0;
            }
            ata[(k, k)] = 1.0;
            atb[k] = 0.0;
        }
    }
    let q = solve_normal(&ata, &atb)?;
    let m = sym_from(&[q[0], q[1], q[2], q[3], q[4], q[5]]);
    let g = Vector3::new(q[6], q[7], q[8]);
    let m_inv = m
        .try_inverse()
        .ok_or(CalibrationError::NotPositiveDefinite {
            min_eigenvalue: 0.0,
        })?;
    let u0 = -(m_inv * g);
    let k = 1.0 + (u0.transpose() * m * u0)[0];
    if !(k > 0.0 && k.is_finite()) {
        return Err(CalibrationError::NotPositiveDefinite { min_eigenvalue: k });
    }
    let s0 = sym3_sqrt(&(m / k))
        .map_err(|min_eigenvalue| CalibrationError::NotPositiveDefinite { min_eigenvalue })?;

    // Geometric refinement: x = [h(3), s11, s22, s33, s12, s13, s23].
    let x0 = SVector::<f64, 9>::from([
        u0[0],
        u0[1],
        u0[2],
        s0[(0, 0)],
        s0[(1, 1)],
        s0[(2, 2)],
        s0[(0, 1)],
        s0[(0, 2)],
        s0[(1, 2)],
    ]);
    let full = model == SoftIron::Full;
    let mut eval = |x: &SVector<f64, 9>,
                    mut jac: Option<(&mut SMatrix<f64, 9, 9>, &mut SVector<f64, 9>)>|
     -> f64 {
        if let Some((jtj, jtr)) = jac.as_mut() {
            jtj.fill(0.0);
            jtr.fill(0.0);
        }
        let s = sym_from(&[x[3], x[4], x[5], x[6], x[7], x[8]]);
        let mut cost = 0.0;
        for u in pts() {
            let d = Vector3::new(u[0] - x[0], u[1] - x[1], u[2] - x[2]);
            let v = s * d;
            let n = v.norm();
            let r = n - 1.0;
            cost += r * r;
            if let Some((jtj, jtr)) = jac.as_mut() {
                let inv = if n > 0.0 { 1.0 / n } else { 0.0 };
                let dh = -(s.transpose() * v) * inv;
                let mut j = SVector::<f64, 9>::from([
                    dh[0],
                    dh[1],
                    dh[2],
                    v[0] * d[0] * inv,
                    v[1] * d[1] * inv,
                    v[2] * d[2] * inv,
                    (v[0] * d[1] + v[1] * d[0]) * inv,
                    (v[0] * d[2] + v[2] * d[0]) * inv,
                    (v[1] * d[2] + v[2] * d[1]) * inv,
                ]);
                if !full {
                    j[6] = 0.0;
                    j[7] = 0.0;
                    j[8] = 0.0;
                }
                **jtj += j * j.transpose();
                **jtr += j * r;
            }
        }
        if !full {
            if let Some((jtj, _)) = jac.as_mut() {
                for k in 6..9 {
                    jtj[(k, k)] = 1.0;
                }
            }
        }
        cost
    };
    let (x, _) = levenberg_marquardt(x0, 50, &mut eval);
    let (mut jtj, mut jtr) = (SMatrix::<f64, 9, 9>::zeros(), SVector::<f64, 9>::zeros());
    let cost = eval(&x, Some((&mut jtj, &mut jtr)));
    // the diagonal model's pinned cross terms are not parameters
    let free = if full { 9 } else { 6 };
    let sigma = parameter_sigmas(&jtj, cost, nz.n + 9 - free, None);
    if !x.iter().all(|v| v.is_finite()) {
        return Err(CalibrationError::NotConverged);
    }
    let s = sym_from(&[x[3], x[4], x[5], x[6], x[7], x[8]]);
    let min = s.symmetric_eigenvalues().min();
    if min.is_nan() || min <= 0.0 {
        return Err(CalibrationError::NotPositiveDefinite {
            min_eigenvalue: min,
        });
    }
    let radius_in = nz.scale / cbrt_pos(s.determinant());
    let s_in = s / nz.scale;
    if !radius_in.is_finite() {
        return Err(CalibrationError::NotConverged);
    }
    Ok(UnitFit {
        hard_iron: [
            nz.mean[0] + nz.scale * x[0],
            nz.mean[1] + nz.scale * x[1],
            nz.mean[2] + nz.scale * x[2],
        ],
        soft_unit: to_rows(&s_in),
        radius_in,
        dims: 3,
        hard_iron_sigma_in: sigma.map(|s| [s[0] * nz.scale, s[1] * nz.scale, s[2] * nz.scale]),
    })
}
