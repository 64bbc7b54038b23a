//! The calibration methods, the automatic choice among them, and the scaling of the result
//! to the field the World Magnetic Model expects at the place.

use super::ellipse::fit_ellipse;
use super::ellipsoid::{SoftIron, fit_ellipsoid};
use super::error::CalibrationError;
use super::normalise::is_finite3;
use super::report::{CalibrationReport, coverage, report};
use super::sphere::fit_sphere;
use super::unit_fit::UnitFit;
use super::vertical::{
    Horizontal, ModelField, VerticalSettings, fit_with_model, level_rule, z_couplings,
};
use super::z_offset::ZOffset;
use crate::compass::{ExpectedField, IronCorrection, MinMax, PaperCalibration};
use crate::math::{sin, sqrt};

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
    /// Where the z offset (`correction.hard_iron[2]`) comes from and how well it is known.
    pub z_offset: ZOffset,
}

impl Calibration {
    /// One-sigma error of the corrected vertical field at a tilt of `tilt_deg`, corrected
    /// unit ([`ZOffset::vertical_sigma_at_tilt`]); `None` when the z offset is unobserved
    /// and the data are too flat to bound it.
    pub fn vertical_sigma_at_tilt(&self, tilt_deg: f64) -> Option<f64> {
        let h = self.report.fitted_horizontal_ut;
        let z = self
            .report
            .expected_total_ut
            .zip(self.report.expected_horizontal_ut)
            .map(|(f, eh)| sqrt((f * f - eh * eh).max(0.0)))
            .unwrap_or(0.0);
        self.z_offset
            .vertical_sigma_at_tilt(self.correction.soft_iron[2][2], h, z, tilt_deg)
    }

    /// The worst heading error over all headings that a one-sigma error of the corrected
    /// vertical field causes at a tilt of `tilt_deg`, degrees
    /// ([`heading_error_from_z_error_deg`](super::z_offset::heading_error_from_z_error_deg)).
    pub fn z_heading_cost_deg(&self, tilt_deg: f64) -> Option<f64> {
        self.vertical_sigma_at_tilt(tilt_deg).map(|dz| {
            super::z_offset::heading_error_from_z_error_deg(
                dz,
                self.report.fitted_horizontal_ut,
                tilt_deg,
            )
        })
    }

    /// What one input unit of error in the z offset costs the heading at a tilt of
    /// `tilt_deg`, degrees (at most): the unit's share of the corrected vertical field.
    pub fn heading_cost_per_input_unit_deg(&self, tilt_deg: f64) -> f64 {
        super::z_offset::heading_error_from_z_error_deg(
            self.correction.soft_iron[2][2],
            self.report.fitted_horizontal_ut,
            tilt_deg,
        )
    }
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
    /// For [`fit_auto`]: 3-D methods also need the z offset observed: its one-sigma
    /// uncertainty times the z scale at most this fraction of the corrected field. Default
    /// 0.01 (0.5 µT of a 50 µT field). An error `δz` in the vertical field turns the
    /// heading at a tilt τ by up to `asin(δz·sin τ / H)` (`z_offset`):
    /// 0.01·F at 10° is 0.23° at a dip of 64° and 0.38° at 75°, leaving room for the
    /// linearised sigma understating a nearly flat fit's real spread a few times. The
    /// car-park circles of a few degrees' tilt give 3–8 % and fit in 2-D; a sensor turned
    /// through all directions gives 0.02–0.8 % (the larger where the field is weak) and
    /// fits in 3-D.
    pub max_z_offset_sigma_3d: f64,
    /// For [`fit_auto`]: a richer model must cut the residual by at least this factor to be
    /// chosen. Default 0.8 (20 % better).
    pub richer_gain: f64,
    /// For the 2-D methods with a place: the z scale's one-sigma prior, as a fraction of the
    /// mean horizontal scale (`vertical`). Default 0.15.
    pub z_scale_prior_sigma: f64,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            min_sectors_8: 4,
            max_residual_pct: 20.0,
            min_direction_ratio_3d: 0.05,
            max_z_offset_sigma_3d: 0.01,
            richer_gain: 0.8,
            z_scale_prior_sigma: 0.15,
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
            hard_iron_sigma_in: None,
        },
        paper,
    ))
}

/// The scaled correction of a 2-D fit with its z row (see [`vertical`](super::vertical)):
/// the couplings of z to the horizontal field from the regression (with or without a
/// place); with a place the z offset from the model's vertical field, and for the ellipse
/// the refinement against the model's field. Returns the correction, the z offset's source,
/// and whether the report is 3-D (the refinement fits the total field).
fn level_correction(
    samples: &[[f64; 3]],
    method: FitMethod,
    u: &UnitFit,
    place: Option<&ExpectedField>,
    settings: &FitSettings,
) -> Result<(IronCorrection, ZOffset, bool), CalibrationError> {
    let target = match place {
        Some(e) => e.horizontal_ut(),
        None => u.radius_in,
    };
    let s = &u.soft_unit;
    let hz = Horizontal {
        s_xy: [
            [s[0][0] * target, s[0][1] * target],
            [s[1][0] * target, s[1][1] * target],
        ],
        h_xy: [u.hard_iron[0], u.hard_iron[1]],
    };
    let k0 = s[2][2] * target;
    let c = z_couplings(samples, &hz).map_or([0.0; 2], |z| z.c);
    let Some(e) = place else {
        // Nothing tells the z offset from the vertical field: left uncorrected.
        let sigma_in = three_d_z_sigma_in(samples);
        return Ok((
            super::vertical::correction(&hz, c, k0, 0.0),
            ZOffset::Unobserved { sigma_in },
            false,
        ));
    };
    let field = ModelField {
        total: e.total_ut(),
        down: e.down_ut(),
    };
    let rule = level_rule(samples, &hz, c, k0, field.down).ok_or(CalibrationError::NotConverged)?;
    let vs = VerticalSettings {
        z_scale_prior_sigma: settings.z_scale_prior_sigma,
        ..VerticalSettings::default()
    };
    if method == FitMethod::Ellipse {
        // the horizontal part refined; when that wanders, the z row alone on the level fit
        let z_row_only = VerticalSettings { rounds: 0, ..vs };
        let refined = fit_with_model(samples, &hz, k0, field, &vs).filter(|m| {
            keeps_coverage(samples, &m.correction, &rule)
                && stays_near(
                    &m.correction,
                    &rule,
                    u.radius_in,
                    refine_allowance(field, m.tilt_rms_deg),
                )
        });
        if let Some(m) = refined.or_else(|| fit_with_model(samples, &hz, k0, field, &z_row_only)) {
            return Ok((
                m.correction,
                ZOffset::Model {
                    sigma_in: m.z_offset_sigma_in,
                    z_scale_sigma: m.z_scale_sigma,
                    refined: true,
                },
                true,
            ));
        }
    }
    // The level rule: z scale = mean horizontal scale, known to the prior's sigma; the z
    // offset trades against it through the vertical field, h_z = … − Z/k.
    let z_scale_sigma = settings.z_scale_prior_sigma;
    let sigma_in = (field.down / k0).abs() * z_scale_sigma;
    Ok((
        rule,
        ZOffset::Model {
            sigma_in,
            z_scale_sigma,
            refined: false,
        },
        false,
    ))
}

/// Whether the refined correction `refined` covers at least as many heading sectors as the
/// level rule `rule`: on a drive that does not turn through every heading the refinement
/// can move the centre off the arc the data draw, and is not taken then.
fn keeps_coverage(samples: &[[f64; 3]], refined: &IronCorrection, rule: &IronCorrection) -> bool {
    let of = |c: &IronCorrection| {
        coverage(
            samples
                .iter()
                .filter(|p| is_finite3(p))
                .map(|p| c.apply(*p)),
        )
    };
    let (r8, r16) = of(refined);
    let (l8, l16) = of(rule);
    r8 >= l8 && r16 >= l16
}

/// How far, as a fraction, the refinement may move the level fit's horizontal part
/// (the check that the refined horizontal part stays near the level fit's).
pub(crate) const MAX_REFINE_SHIFT: f64 = 0.1;

/// How far the refinement may move the level fit at a place of field `field` on data
/// tilting by `tilt_rms_deg`: [`MAX_REFINE_SHIFT`] plus twice the tilt's displacement of
/// the horizontal components, `2·|Z|·sin τ / H`, the bias it gives a conic fit at most.
fn refine_allowance(field: ModelField, tilt_rms_deg: f64) -> f64 {
    let h = field.horizontal();
    let tilt = if h > 0.0 {
        2.0 * field.down.abs() * sin(tilt_rms_deg.to_radians()).abs() / h
    } else {
        0.0
    };
    MAX_REFINE_SHIFT + if tilt.is_finite() { tilt } else { 0.0 }
}

/// Whether the refined correction's horizontal block and centre stay within `allowance`
/// ([`refine_allowance`]) of the level fit's (of its mean horizontal scale, and of the
/// horizontal radius `radius_in` in the input unit). The refinement corrects the bias the
/// tilt gives a conic fit and fits the z row; a larger move is the fit wandering along a
/// direction the near-level data do not pin (seen on drives with field anomalies and few
/// full circles), and only the z row is fitted then, on the level fit's horizontal part.
fn stays_near(
    refined: &IronCorrection,
    rule: &IronCorrection,
    radius_in: f64,
    allowance: f64,
) -> bool {
    let (a, b) = (&refined.soft_iron, &rule.soft_iron);
    let scale = sqrt((b[0][0] * b[1][1] - b[0][1] * b[1][0]).abs());
    let s_ok = (0..2).all(|i| (0..2).all(|j| (a[i][j] - b[i][j]).abs() <= allowance * scale));
    let h_ok =
        (0..2).all(|i| (refined.hard_iron[i] - rule.hard_iron[i]).abs() <= allowance * radius_in);
    s_ok && h_ok
}

/// The one-sigma uncertainty of the z offset a 3-D fit would give on these samples (full
/// ellipsoid, else diagonal, else sphere), `None` when none can be fitted.
fn three_d_z_sigma_in(samples: &[[f64; 3]]) -> Option<f64> {
    fit_ellipsoid(samples, SoftIron::Full)
        .or_else(|_| fit_ellipsoid(samples, SoftIron::Diagonal))
        .or_else(|_| fit_sphere(samples))
        .ok()
        .and_then(|u| u.hard_iron_sigma_in)
        .map(|s| s[2])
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
        if !(e.total_nt.is_finite()
            && e.total_nt > 0.0
            && e.horizontal_nt.is_finite()
            && e.down_nt.is_finite())
        {
            return Err(CalibrationError::InvalidPlace);
        }
    }
    let (correction, z_offset, report_3d) = if u.dims == 2 {
        level_correction(samples, method, u, place, settings)?
    } else {
        let target = match place {
            Some(e) => e.total_ut(),
            None => u.radius_in,
        };
        let mut s = u.soft_unit;
        for row in s.iter_mut() {
            for v in row.iter_mut() {
                *v *= target;
            }
        }
        (
            IronCorrection {
                soft_iron: s,
                hard_iron: u.hard_iron,
            },
            ZOffset::Fitted {
                sigma_in: u.hard_iron_sigma_in.map(|s| s[2]),
            },
            true,
        )
    };
    if !correction.is_finite() {
        return Err(CalibrationError::NotConverged);
    }
    // the radius the "before" residual is a share of: the fitted surface's, in input units
    let radius_in = if u.dims == 2 && report_3d {
        place.map_or(u.radius_in, |e| {
            u.radius_in * e.total_nt / e.horizontal_nt.max(f64::MIN_POSITIVE)
        })
    } else {
        u.radius_in
    };
    let rep = report(
        samples,
        &correction,
        if report_3d { 3 } else { 2 },
        radius_in,
        place.map(|e| e.horizontal_ut()),
        place.map(|e| e.total_ut()),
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
        z_offset,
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

/// Whether a 3-D calibration observes its z offset: one-sigma uncertainty times the z scale
/// at most `settings.max_z_offset_sigma_3d` of the corrected field.
pub fn z_observed(c: &Calibration, settings: &FitSettings) -> bool {
    let ZOffset::Fitted {
        sigma_in: Some(sigma_in),
    } = c.z_offset
    else {
        return false;
    };
    let field = c.report.fitted_field_ut;
    field > 0.0
        && c.correction.soft_iron[2][2].abs() * sigma_in <= settings.max_z_offset_sigma_3d * field
}

/// The automatic choice: a 3-D method only when the data observe the z offset — they leave
/// the horizontal plane (direction ratio of a sphere fit at least
/// `settings.min_direction_ratio_3d`) and the chosen 3-D fit pins its z offset
/// ([`z_observed`]) — choosing the simplest of offset-only (sphere), diagonal and full
/// ellipsoid whose residual a richer one does not beat by the factor
/// `settings.richer_gain`; with a place, a 3-D fit that misses that mark is still taken when
/// it knows the vertical field at 10° of tilt at least twice as well as the level fit
/// with the model does. Otherwise the 2-D ellipse, with a place constrained by the
/// model's field (`vertical`), falling back to min/max when the conic
/// fails.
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
        if z_observed(&best, settings) {
            return Ok(best);
        }
        let level = fit(samples, FitMethod::Ellipse, place, settings);
        if let Ok(l) = &level {
            if better_vertical(&best, l) {
                return Ok(best);
            }
        }
        return level.or_else(|e| fit(samples, FitMethod::MinMax, place, settings).map_err(|_| e));
    }
    match fit(samples, FitMethod::Ellipse, place, settings) {
        Ok(c) => Ok(c),
        Err(e) => fit(samples, FitMethod::MinMax, place, settings).map_err(|_| e),
    }
}

/// The tilt at which [`fit_auto`] compares the vertical field's uncertainty of a 3-D fit
/// and of the level fit with the model, degrees.
pub(crate) const COMPARE_TILT_DEG: f64 = 10.0;

/// Whether the 3-D fit `three_d` knows the corrected vertical field at
/// [`COMPARE_TILT_DEG`] of tilt at least twice as well as the level fit `level` constrained
/// by the model ([`Calibration::vertical_sigma_at_tilt`]; the factor allows for the
/// linearised sigma of a nearly flat 3-D fit understating its spread). `false` without a
/// place: the level fit then knows nothing of z, and [`z_observed`] alone decides.
fn better_vertical(three_d: &Calibration, level: &Calibration) -> bool {
    if !matches!(level.z_offset, ZOffset::Model { .. }) {
        return false;
    }
    match (
        three_d.vertical_sigma_at_tilt(COMPARE_TILT_DEG),
        level.vertical_sigma_at_tilt(COMPARE_TILT_DEG),
    ) {
        (Some(a), Some(b)) => a <= 0.5 * b,
        _ => false,
    }
}
