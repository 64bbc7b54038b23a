//! Conditioning of the samples before a fit: finite samples only, centred on their mean and
//! scaled to unit RMS distance, so that the algebraic fits see numbers near 1.

use super::error::CalibrationError;

/// Mean and scale of a sample set: `u = (p − mean) / scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Normaliser {
    /// Mean of the samples, input unit.
    pub mean: [f64; 3],
    /// RMS distance from the mean, input unit (> 0).
    pub scale: f64,
    /// Finite samples used.
    pub n: usize,
}

/// 3-D fits need samples off one plane: covariance eigenvalue ratio at least this (a car
/// rocking by ±5° gives about 0.008; level-only driving with 0.2 µT noise about 1e-4).
pub(crate) const MIN_PLANARITY_3D: f64 = 1e-3;

/// Whether every component is finite.
#[inline]
pub(crate) fn is_finite3(p: &[f64; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}

impl Normaliser {
    /// From the finite samples (non-finite ones are skipped); `dims` 2 uses x and y only.
    ///
    /// # Errors
    /// [`CalibrationError::TooFewSamples`] below `need`; [`CalibrationError::Collinear`] when
    /// all samples coincide.
    pub(crate) fn new(
        samples: &[[f64; 3]],
        dims: usize,
        need: usize,
    ) -> Result<Self, CalibrationError> {
        let mut n = 0usize;
        let mut sum = [0.0; 3];
        for p in samples.iter().filter(|p| is_finite3(p)) {
            n += 1;
            for k in 0..dims {
                sum[k] += p[k];
            }
        }
        if n < need {
            return Err(CalibrationError::TooFewSamples { got: n, need });
        }
        let nf = n as f64;
        let mean = [sum[0] / nf, sum[1] / nf, sum[2] / nf];
        let mut ss = 0.0;
        for p in samples.iter().filter(|p| is_finite3(p)) {
            for k in 0..dims {
                let d = p[k] - mean[k];
                ss += d * d;
            }
        }
        let scale = crate::math::sqrt(ss / nf);
        if !(scale.is_finite() && scale > 0.0) {
            return Err(CalibrationError::Collinear { condition: 0.0 });
        }
        Ok(Normaliser { mean, scale, n })
    }

    /// Ratio of the smallest to the largest eigenvalue of the samples' covariance: near 0 when
    /// they lie in a plane (level driving only) or on a line.
    pub(crate) fn planarity(&self, samples: &[[f64; 3]]) -> f64 {
        let mut c = nalgebra::Matrix3::<f64>::zeros();
        for p in samples.iter().filter(|p| is_finite3(p)) {
            let u = nalgebra::Vector3::from(self.apply(p, 3));
            c += u * u.transpose();
        }
        let e = c.symmetric_eigenvalues();
        let (mn, mx) = (e.min(), e.max());
        if mx > 0.0 { (mn / mx).max(0.0) } else { 0.0 }
    }

    /// As [`Normaliser::new`] in 3-D, and the samples must span 3-D (`planarity` at least
    /// [`MIN_PLANARITY_3D`]), as a sphere or ellipsoid fit needs.
    ///
    /// # Errors
    /// As [`Normaliser::new`]; [`CalibrationError::Collinear`] with the planarity as the
    /// condition when the samples lie near a plane.
    pub(crate) fn new_3d(samples: &[[f64; 3]], need: usize) -> Result<Self, CalibrationError> {
        let nz = Self::new(samples, 3, need)?;
        let planarity = nz.planarity(samples);
        if planarity < MIN_PLANARITY_3D {
            return Err(CalibrationError::Collinear {
                condition: planarity,
            });
        }
        Ok(nz)
    }

    /// The finite samples, normalised in `dims` dimensions.
    pub(crate) fn points<'a>(
        &'a self,
        samples: &'a [[f64; 3]],
        dims: usize,
    ) -> impl Iterator<Item = [f64; 3]> + 'a {
        samples
            .iter()
            .filter(|p| is_finite3(p))
            .map(move |p| self.apply(p, dims))
    }

    /// The normalised sample (components beyond `dims` are 0).
    #[inline]
    pub(crate) fn apply(&self, p: &[f64; 3], dims: usize) -> [f64; 3] {
        let mut u = [0.0; 3];
        for k in 0..dims {
            u[k] = (p[k] - self.mean[k]) / self.scale;
        }
        u
    }
}

/// Solves the normal equations `AᵀA x = Aᵀb` of an algebraic fit.
///
/// # Errors
/// [`CalibrationError::Collinear`] with the eigenvalue ratio of `AᵀA` as the condition when
/// it is at most 1e-12 (or `AᵀA` is not positive definite): the samples do not determine the
/// fit.
pub(crate) fn solve_normal<const D: usize>(
    ata: &nalgebra::SMatrix<f64, D, D>,
    atb: &nalgebra::SVector<f64, D>,
) -> Result<nalgebra::SVector<f64, D>, CalibrationError>
where
    nalgebra::Const<D>: nalgebra::DimSub<nalgebra::U1>,
    nalgebra::DefaultAllocator:
        nalgebra::allocator::Allocator<nalgebra::DimDiff<nalgebra::Const<D>, nalgebra::U1>>,
{
    let eig = ata.symmetric_eigenvalues();
    let condition = eig.min() / eig.max();
    if condition.is_nan() || condition <= 1e-12 {
        return Err(CalibrationError::Collinear { condition });
    }
    cholesky_solve(ata, atb).ok_or(CalibrationError::Collinear { condition })
}

/// `AᵀA x = Aᵀb` by Cholesky, `None` when `AᵀA` is not positive definite. (Apart from
/// [`solve_normal`] so that the eigenvalue bounds there do not confuse the solve's types.)
fn cholesky_solve<const D: usize>(
    ata: &nalgebra::SMatrix<f64, D, D>,
    atb: &nalgebra::SVector<f64, D>,
) -> Option<nalgebra::SVector<f64, D>> {
    ata.cholesky().map(|c| c.solve(atb))
}
