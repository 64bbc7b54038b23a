//! 3-D sphere fit: hard iron only. Algebraic first (`|u|² = 2h·u + c`, linear), then
//! Gauss–Newton/Levenberg–Marquardt on the geometric residual `|u − h| − r`.

use super::error::CalibrationError;
use super::lm::{levenberg_marquardt, parameter_sigmas};
use super::normalise::{Normaliser, solve_normal};
use super::unit_fit::UnitFit;
use crate::math::sqrt;
use nalgebra::{SMatrix, SVector};

/// Fewest samples (4 unknowns, with margin).
pub(crate) const MIN_SAMPLES: usize = 8;

/// Fits a sphere to the samples.
///
/// # Errors
/// [`CalibrationError::TooFewSamples`], [`CalibrationError::Collinear`] (coplanar or
/// collinear points), [`CalibrationError::NotPositiveDefinite`] (imaginary radius),
/// [`CalibrationError::NotConverged`].
pub(crate) fn fit_sphere(samples: &[[f64; 3]]) -> Result<UnitFit, CalibrationError> {
    let nz = Normaliser::new_3d(samples, MIN_SAMPLES)?;
    let pts = || nz.points(samples, 3);
    let mut ata = SMatrix::<f64, 4, 4>::zeros();
    let mut atb = SVector::<f64, 4>::zeros();
    for u in pts() {
        let phi = SVector::<f64, 4>::from([2.0 * u[0], 2.0 * u[1], 2.0 * u[2], 1.0]);
        ata += phi * phi.transpose();
        atb += phi * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    }
    let x = solve_normal(&ata, &atb)?;
    let r2 = x[3] + x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    if r2.is_nan() || r2 <= 0.0 {
        return Err(CalibrationError::NotPositiveDefinite { min_eigenvalue: r2 });
    }
    let x0 = SVector::<f64, 4>::from([x[0], x[1], x[2], sqrt(r2)]);
    let mut eval = |x: &SVector<f64, 4>,
                    mut jac: Option<(&mut SMatrix<f64, 4, 4>, &mut SVector<f64, 4>)>|
     -> f64 {
        if let Some((jtj, jtr)) = jac.as_mut() {
            jtj.fill(0.0);
            jtr.fill(0.0);
        }
        let mut cost = 0.0;
        for u in pts() {
            let d = [u[0] - x[0], u[1] - x[1], u[2] - x[2]];
            let n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            let r = n - x[3];
            cost += r * r;
            if let Some((jtj, jtr)) = jac.as_mut() {
                let inv = if n > 0.0 { 1.0 / n } else { 0.0 };
                let j = SVector::<f64, 4>::from([-d[0] * inv, -d[1] * inv, -d[2] * inv, -1.0]);
                **jtj += j * j.transpose();
                **jtr += j * r;
            }
        }
        cost
    };
    let (x, _) = levenberg_marquardt(x0, 30, &mut eval);
    let (mut jtj, mut jtr) = (SMatrix::<f64, 4, 4>::zeros(), SVector::<f64, 4>::zeros());
    let cost = eval(&x, Some((&mut jtj, &mut jtr)));
    let sigma = parameter_sigmas(&jtj, cost, nz.n, None);
    let r = x[3];
    if !(r > 0.0 && x.iter().all(|v| v.is_finite())) {
        return Err(CalibrationError::NotConverged);
    }
    let radius_in = r * nz.scale;
    let s = 1.0 / radius_in;
    Ok(UnitFit {
        hard_iron: [
            nz.mean[0] + nz.scale * x[0],
            nz.mean[1] + nz.scale * x[1],
            nz.mean[2] + nz.scale * x[2],
        ],
        soft_unit: [[s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, s]],
        radius_in,
        dims: 3,
        hard_iron_sigma_in: sigma.map(|s| [s[0] * nz.scale, s[1] * nz.scale, s[2] * nz.scale]),
    })
}
