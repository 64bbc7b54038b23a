//! The calibration methods, the automatic choice among them, and the scaling of the result
//! to the field the World Magnetic Model expects at the place.

use super::ellipse::fit_ellipse;
use super::ellipsoid::{SoftIron, fit_ellipsoid};
use super::error::CalibrationError;
use super::normalise::is_finite3;
use super::report::{CalibrationReport, coverage, report};
use super::sphere::fit_sphere;
use super::unit_fit::UnitFit;
use crate::compass::{ExpectedField, IronCorrection, MinMax, PaperCalibration};

/// A calibration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FitMethod {
    /// AN-203's min/max (eqs. 5–7): axis-aligned ellipse, level circle.
    MinMax,
    /// General conic: rotated ellipse, level circle.
    Ellipse,
    /// Sphere: hard iron only, 3-D data.
    Sphere,
    /// Ellipsoid with axis-aligned soft iron, 3-D data.
    EllipsoidDiagonal,
    /// Ellipsoid with full symmetric soft iron, 3-D data.
    Ellipsoid,
}

impl FitMethod {
    /// The name used on the command line and in the calibration file.
    pub fn name(self) -> &'static str {
        match self {
            FitMethod::MinMax => "minmax",
            FitMethod::Ellipse => "ellipse",
            FitMethod::Sphere => "sphere",
            FitMethod::EllipsoidDiagonal => "ellipsoid_diagonal",
            FitMethod::Ellipsoid => "ellipsoid",
        }
    }

    /// Parses a name written by [`FitMethod::name`].
    pub fn from_name(s: &str) -> Option<FitMethod> {
        Some(match s {
            "minmax" => FitMethod::MinMax,
            "ellipse" => FitMethod::Ellipse,
            "sphere" => FitMethod::Sphere,
            "ellipsoid_diagonal" => FitMethod::EllipsoidDiagonal,
            "ellipsoid" => FitMethod::Ellipsoid,
            _ => return None,
        })
    }

    /// 2 for the horizontal (level-circle) methods, 3 for the others.
    pub fn dims(self) -> usize {
        match self {
            FitMethod::MinMax | FitMethod::Ellipse => 2,
            _ => 3,
        }
    }
}

/// A calibration: the correction, how it was found, and how good it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// The method that produced it.
    pub method: FitMethod,
    /// `m = S·(raw − h)`, scaled so that |m| is the model's field at the place (µT) when a
    /// place was given, else the fitted mean radius (input unit).
    pub correction: IronCorrection,
    /// The paper's own figures, for [`FitMethod::MinMax`].
    pub paper: Option<PaperCalibration>,
    /// Quality.
    pub report: CalibrationReport,
    /// Whether the correction is scaled to µT from a place (else to the input unit).
    pub scaled_to_place: bool,
}

/// Limits the automatic choice and the quality checks use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// Fewest 45° sectors with data (of 8) before a fit is accepted. Default 4 (half a
    /// circle; the fit needs curvature from at least that).
    pub min_sectors_8: u8,
    /// Residual after the fit above this % of the field means the data describe no
    /// circle or ellipse (a blob at one heading). Default 20.
    pub max_residual_pct: f64,
    /// For [`fit_auto`]: 3-D methods need the directions' eigenvalue ratio above this
    /// (the data leave the horizontal plane). Default 0.05.
    pub min_direction_ratio_3d: f64,
    /// For [`fit_auto`]: 3-D methods also need the samples' covariance eigenvalue ratio
    /// (min/max) above this: a car rocking a few degrees on hilly roads gives about 0.01, a
    /// hand-rotated sensor 0.3–0.5. Default 0.02.
    pub min_planarity_3d: f64,
    /// For [`fit_auto`]: a richer model must cut the residual by at least this factor to be
    /// chosen. Default 0.8 (20 % better).
    pub richer_gain: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            min_sectors_8: 4,
            max_residual_pct: 20.0,
            min_direction_ratio_3d: 0.05,
            min_planarity_3d: 0.02,
            richer_gain: 0.8,
        }
    }
}

fn unit_minmax(samples: &[[f64; 3]]) -> Result<(UnitFit, PaperCalibration), CalibrationError> {
    let finite: usize = samples.iter().filter(|p| is_finite3(p)).count();
    if finite < 4 {
        return Err(CalibrationError::TooFewSamples {
            got: finite,
            need: 4,
        });
    }
    let mm = MinMax::from_samples(
        samples
            .iter()
            .filter(|p| is_finite3(p))
            .map(|p| (p[0], p[1])),
    )
    .map_err(|_| CalibrationError::TooFewSamples { got: 0, need: 4 })?;
    let paper = PaperCalibration::from_min_max(&mm)
        .map_err(|_| CalibrationError::Collinear { condition: 0.0 })?;
    let c = paper.to_correction();
    let radius_in = ((mm.x_max - mm.x_min) * paper.xsf) / 2.0;
    let s = 1.0 / radius_in;
    Ok((
        UnitFit {
            hard_iron: c.hard_iron,
            soft_unit: [
                [paper.xsf * s, 0.0, 0.0],
                [0.0, paper.ysf * s, 0.0],
                [0.0, 0.0, crate::math::sqrt(paper.xsf * paper.ysf) * s],
            ],
            radius_in,
            dims: 2,
        },
        paper,
    ))
}

/// Scales a unit fit to the place (or its own radius) and writes the report.
fn finish(
    samples: &[[f64; 3]],
    method: FitMethod,
    u: &UnitFit,
    paper: Option<PaperCalibration>,
    place: Option<&ExpectedField>,
    settings: &FitSettings,
) -> Result<Calibration, CalibrationError> {
    if let Some(e) = place {
        if !(e.total_nt.is_finite() && e.total_nt > 0.0 && e.horizontal_nt.is_finite()) {
            return Err(CalibrationError::InvalidPlace);
        }
    }
    let target = match place {
        Some(e) if u.dims == 2 => e.horizontal_nt / 1000.0,
        Some(e) => e.total_nt / 1000.0,
        None => u.radius_in,
    };
    let mut s = u.soft_unit;
    for row in s.iter_mut() {
        for v in row.iter_mut() {
            *v *= target;
        }
    }
    let mut h = u.hard_iron;
    if u.dims == 2 {
        // Level driving cannot separate a z offset from the vertical field, unless the place
        // says what the vertical field is: h_z = mean z − Z/s_zz.
        if let Some(e) = place {
            let n = samples.iter().filter(|p| is_finite3(p)).count().max(1) as f64;
            let mean_z: f64 = samples
                .iter()
                .filter(|p| is_finite3(p))
                .map(|p| p[2])
                .sum::<f64>()
                / n;
            if s[2][2] > 0.0 {
                h[2] = mean_z - (e.down_nt / 1000.0) / s[2][2];
            }
        }
    }
    let correction = IronCorrection {
        soft_iron: s,
        hard_iron: h,
    };
    if !correction.is_finite() {
        return Err(CalibrationError::NotConverged);
    }
    let rep = report(
        samples,
        &correction,
        u.dims,
        u.radius_in,
        place.map(|e| e.horizontal_nt / 1000.0),
        place.map(|e| e.total_nt / 1000.0),
    );
    if rep.coverage_8 < settings.min_sectors_8 {
        return Err(CalibrationError::SingleHeading {
            sectors_8: rep.coverage_8,
        });
    }
    if rep.residual_after_pct.is_nan() || rep.residual_after_pct > settings.max_residual_pct {
        return Err(CalibrationError::PoorFit {
            residual_after_pct: rep.residual_after_pct,
        });
    }
    Ok(Calibration {
        method,
        correction,
        paper,
        report: rep,
        scaled_to_place: place.is_some(),
    })
}

/// One method on the samples.
///
/// # Units
/// Samples in any unit (the body frame, x forward, y right, z down); with a place the
/// correction outputs µT.
///
/// # Errors
/// The method's [`CalibrationError`]; [`CalibrationError::SingleHeading`] when the corrected
/// data cover fewer than `settings.min_sectors_8` sectors or fit no circle.
pub fn fit(
    samples: &[[f64; 3]],
    method: FitMethod,
    place: Option<&ExpectedField>,
    settings: &FitSettings,
) -> Result<Calibration, CalibrationError> {
    let (paper, u) = match method {
        FitMethod::MinMax => {
            let (u, p) = unit_minmax(samples)?;
            (Some(p), u)
        }
        FitMethod::Ellipse => (None, fit_ellipse(samples)?),
        FitMethod::Sphere => (None, fit_sphere(samples)?),
        FitMethod::EllipsoidDiagonal => (None, fit_ellipsoid(samples, SoftIron::Diagonal)?),
        FitMethod::Ellipsoid => (None, fit_ellipsoid(samples, SoftIron::Full)?),
    };
    finish(samples, method, &u, paper, place, settings)
}

/// The automatic choice: 3-D methods when the data leave the horizontal plane (samples'
/// covariance ratio above `settings.min_planarity_3d` and direction ratio of a sphere fit
/// above `settings.min_direction_ratio_3d`), choosing the
/// simplest of offset-only (sphere), diagonal and full ellipsoid whose residual a richer one
/// does not beat by the factor `settings.richer_gain`; otherwise the 2-D ellipse (falling
/// back to min/max when the conic fails).
///
/// # Errors
/// The last method's error when none succeeds.
pub fn fit_auto(
    samples: &[[f64; 3]],
    place: Option<&ExpectedField>,
    settings: &FitSettings,
) -> Result<Calibration, CalibrationError> {
    let sphere = fit(samples, FitMethod::Sphere, place, settings);
    let three_d =
        matches!(&sphere, Ok(c) if c.report.direction_ratio >= settings.min_direction_ratio_3d);
    if three_d {
        let mut best = sphere?;
        for m in [FitMethod::EllipsoidDiagonal, FitMethod::Ellipsoid] {
            if let Ok(c) = fit(samples, m, place, settings) {
                if c.report.residual_after_pct
                    < settings.richer_gain * best.report.residual_after_pct
                {
                    best = c;
                }
            }
        }
        return Ok(best);
    }
    match fit(samples, FitMethod::Ellipse, place, settings) {
        Ok(c) => Ok(c),
        Err(e) => fit(samples, FitMethod::MinMax, place, settings).map_err(|_| e),
    }
}

/// Heading coverage of raw samples around their mean (for a quick look before fitting).
pub fn raw_coverage(samples: &[[f64; 3]]) -> (u8, u8) {
    let n = samples.iter().filter(|p| is_finite3(p)).count().max(1) as f64;
    let mut m = [0.0; 3];
    for p in samples.iter().filter(|p| is_finite3(p)) {
        for k in 0..3 {
            m[k] += p[k] / n;
        }
    }
    coverage(
        samples
            .iter()
            .filter(|p| is_finite3(p))
            .map(|p| [p[0] - m[0], p[1] - m[1], p[2] - m[2]]),
    )
}
