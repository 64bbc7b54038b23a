//! The compass chain: raw magnetometer (+ accelerometer) → calibrated body vector → levelled
//! → magnetic heading → true heading, with quality flags. Maths lives in the sibling files;
//! this file holds the policy (when to flag) and its settings.
//!
//! Order: the iron correction is applied to the raw body-frame vector *before* levelling
//! (the iron tilts with the vehicle); see [`iron`](super::iron).

use super::declination::{Declination, ExpectedField};
use super::deviation::DeviationCurve;
use super::error::CompassError;
use super::flags::CompassFlags;
use super::heading::{MagneticHeading, TrueHeading};
use super::iron::IronCorrection;
use super::tilt::level_field_sc;
use crate::math::{atan, atan2, sin, sqrt};
use crate::units::STANDARD_GRAVITY_MPS2;

/// Settings of the [`Compass`], validated once by [`Compass::new`].
/// Frames and signs: [conventions](crate::conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompassConfig {
    /// Hard- and soft-iron correction applied to the raw body-frame field.
    /// Default: identity.
    pub iron: IronCorrection,
    /// Compass deviation curve from a course-aided calibration
    /// ([`DeviationCurve`]), applied to the magnetic
    /// heading after levelling: `ψ + δ(ψ)`. It must have been fitted on headings from the
    /// same iron correction. Default: `None`.
    pub deviation: Option<DeviationCurve>,
    /// Declination for true heading. When `None`, the declination of `expected` is used;
    /// when both are `None`, no true heading is reported. Default: `None`.
    pub declination: Option<Declination>,
    /// The field the World Magnetic Model expects here, for the disturbance and pole checks.
    /// Default: `None` (no disturbance check).
    pub expected: Option<ExpectedField>,
    /// Gravity, m/s². Default: 9.80665 (standard gravity).
    pub gravity_mps2: f64,
    /// Tilt is flagged unreliable when `| |a| − g |` exceeds this, m/s². Default: 0.3
    /// (about 0.03 g). The test is second order in horizontal acceleration: braking at
    /// 3 m/s² moves |a| by only 0.45 m/s² while it tilts the apparent pitch by 17°, so
    /// pass the known vehicle acceleration to `read` whenever speed is known.
    pub accel_tolerance_mps2: f64,
    /// Disturbance when the corrected field magnitude differs from the expected total
    /// intensity by more than this fraction. Default: 0.15. Only used when
    /// `check_field_magnitude` is set and `expected` is known.
    pub field_tolerance_frac: f64,
    /// Compare the field magnitude with `expected` (needs the corrected field in µT).
    /// Default: `true`. Set `false` when readings are in counts or another unit; the dip
    /// check, being unit-free, still runs.
    pub check_field_magnitude: bool,
    /// Disturbance when the measured dip differs from the expected inclination by more than
    /// this, degrees. Default: 8.
    pub dip_tolerance_deg: f64,
    /// Near the magnetic pole when the measured |dip| exceeds this, degrees (unit-free).
    /// Default: 84 (where the horizontal part is about 6 µT of a 57 µT field).
    pub max_dip_deg: f64,
    /// Near the magnetic pole when the expected horizontal intensity is below this, nT.
    /// Default: 6000 (the WMM "caution zone" edge).
    pub min_horizontal_nt: f64,
}

impl Default for CompassConfig {
    fn default() -> Self {
        CompassConfig {
            iron: IronCorrection::identity(),
            deviation: None,
            declination: None,
            expected: None,
            gravity_mps2: STANDARD_GRAVITY_MPS2,
            accel_tolerance_mps2: 0.3,
            field_tolerance_frac: 0.15,
            check_field_magnitude: true,
            dip_tolerance_deg: 8.0,
            max_dip_deg: 84.0,
            min_horizontal_nt: 6000.0,
        }
    }
}

/// One compass reading with its quality.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompassReading {
    /// Magnetic heading; `None` when undefined (zero horizontal field).
    pub magnetic: Option<MagneticHeading>,
    /// True heading, when a declination is known and the heading is defined.
    pub true_heading: Option<TrueHeading>,
    /// Roll used for levelling, degrees, positive right side down (0 when level was assumed).
    pub roll_deg: f64,
    /// Pitch used for levelling, degrees, positive nose up (0 when level was assumed).
    pub pitch_deg: f64,
    /// Magnitude of the corrected field, in the corrected unit (µT for the crate's fits).
    pub field_ut: f64,
    /// Dip of the corrected field below the levelled horizontal, degrees, positive down.
    pub dip_deg: f64,
    /// Quality flags.
    pub flags: CompassFlags,
}

/// A heading with its flags, without the attitude and dip angles: the lean per-sample path
/// ([`Compass::heading`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompassHeading {
    /// Magnetic heading; `None` when undefined.
    pub magnetic: Option<MagneticHeading>,
    /// True heading, when a declination is known and the heading is defined.
    pub true_heading: Option<TrueHeading>,
    /// Quality flags (the same as [`Compass::read`] gives).
    pub flags: CompassFlags,
}

/// The compass chain. Cheap to call per sample: the declination, the expected field and the
/// dip thresholds are computed once per position change ([`Compass::set_expected`]), not
/// per reading.
///
/// ```
/// use deadreckon::compass::{Compass, CompassConfig, Declination};
/// let c = Compass::new(CompassConfig {
///     declination: Some(Declination::from_deg(2.0)),
///     ..CompassConfig::default()
/// }).unwrap();
/// // level, facing east: x = 0, y = −H
/// let r = c.read([0.0, -20.0, 40.0], Some([0.0, 0.0, -9.81]), None).unwrap();
/// assert!((r.magnetic.unwrap().deg() - 90.0).abs() < 1e-9);
/// assert!((r.true_heading.unwrap().deg() - 92.0).abs() < 1e-9);
/// assert!(!r.flags.any());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compass {
    cfg: CompassConfig,
    /// The declination in use (configured, else the expected field's).
    declination: Option<Declination>,
    /// `s(sin)` of the dip band that is not a disturbance, `[lo, hi]`, with `s(x) = x·|x|`
    /// (sign-preserving square); `None` without `expected`.
    dip_sin_band: Option<(f64, f64)>,
    /// sin² of `max_dip_deg`.
    pole_dip_sin2: f64,
    /// Allowed band of the squared field magnitude, µT²: `[(F−tol)², (F+tol)²]`.
    field2_band: Option<(f64, f64)>,
    /// The expected horizontal intensity is below `min_horizontal_nt`.
    expected_near_pole: bool,
}

/// What every reading shares: the corrected, levelled field and the tilt's sines/cosines.
struct Core {
    lv: [f64; 3],
    /// Squared horizontal and total magnitudes (the lean path needs no square roots).
    h2: f64,
    field2: f64,
    sr: f64,
    cr: f64,
    sp: f64,
    cp: f64,
    magnetic: Option<MagneticHeading>,
    flags: CompassFlags,
}

/// `atan2(y, x)`, through the cheaper `atan(y/x)` when x > 0 (the usual case for roll, and
/// always for pitch and dip, whose x is a length). glibc's `atan2` costs about twice `atan`;
/// for x > 0 the two agree to an ulp or two.
#[inline]
fn atan2_fast(y: f64, x: f64) -> f64 {
    if x > 0.0 { atan(y / x) } else { atan2(y, x) }
}

fn positive(what: &'static str, value: f64) -> Result<(), CompassError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(CompassError::InvalidConfig { what, value })
    }
}

fn check_expected(e: &ExpectedField) -> Result<(), CompassError> {
    let all = [
        e.declination_deg,
        e.inclination_deg,
        e.horizontal_nt,
        e.north_nt,
        e.east_nt,
        e.down_nt,
        e.declination_sigma_deg,
    ];
    if all.iter().any(|v| !v.is_finite()) {
        return Err(CompassError::InvalidConfig {
            what: "expected",
            value: f64::NAN,
        });
    }
    positive("expected.total_nt", e.total_nt)
}

/// Sign-preserving square, monotonic: compares `a < b` as `ssq(a) < ssq(b)`.
#[inline]
fn ssq(x: f64) -> f64 {
    x * x.abs()
}

fn clamp_deg_sin(deg: f64) -> f64 {
    sin(deg.clamp(-90.0, 90.0).to_radians())
}

impl Compass {
    /// Validates the settings once.
    ///
    /// # Errors
    /// [`CompassError::InvalidConfig`] for a non-finite iron correction or expected field, or
    /// a tolerance that is not positive and finite.
    pub fn new(cfg: CompassConfig) -> Result<Self, CompassError> {
        if !cfg.iron.is_finite() {
            return Err(CompassError::InvalidConfig {
                what: "iron",
                value: f64::NAN,
            });
        }
        if let Some(e) = &cfg.expected {
            check_expected(e)?;
        }
        if cfg.deviation.is_some_and(|d| !d.is_finite()) {
            return Err(CompassError::InvalidConfig {
                what: "deviation",
                value: f64::NAN,
            });
        }
        positive("gravity_mps2", cfg.gravity_mps2)?;
        positive("accel_tolerance_mps2", cfg.accel_tolerance_mps2)?;
        positive("field_tolerance_frac", cfg.field_tolerance_frac)?;
        positive("dip_tolerance_deg", cfg.dip_tolerance_deg)?;
        positive("max_dip_deg", cfg.max_dip_deg)?;
        if !(cfg.min_horizontal_nt.is_finite() && cfg.min_horizontal_nt >= 0.0) {
            return Err(CompassError::InvalidConfig {
                what: "min_horizontal_nt",
                value: cfg.min_horizontal_nt,
            });
        }
        let pole_dip_sin2 = ssq(clamp_deg_sin(cfg.max_dip_deg));
        let mut c = Compass {
            cfg,
            declination: None,
            dip_sin_band: None,
            pole_dip_sin2,
            field2_band: None,
            expected_near_pole: false,
        };
        c.derive();
        Ok(c)
    }

    /// Recomputes what depends on the place (once per position change).
    fn derive(&mut self) {
        let cfg = &self.cfg;
        self.declination = cfg
            .declination
            .or_else(|| cfg.expected.map(|e| e.declination()));
        match &cfg.expected {
            Some(e) => {
                self.dip_sin_band = Some((
                    ssq(clamp_deg_sin(e.inclination_deg - cfg.dip_tolerance_deg)),
                    ssq(clamp_deg_sin(e.inclination_deg + cfg.dip_tolerance_deg)),
                ));
                let total = e.total_ut();
                let tol = cfg.field_tolerance_frac * total;
                let lo = (total - tol).max(0.0);
                self.field2_band = cfg
                    .check_field_magnitude
                    .then_some((lo * lo, (total + tol) * (total + tol)));
                self.expected_near_pole = e.horizontal_nt < cfg.min_horizontal_nt;
            }
            None => {
                self.dip_sin_band = None;
                self.field2_band = None;
                self.expected_near_pole = false;
            }
        }
    }

    /// The validated settings.
    pub fn config(&self) -> &CompassConfig {
        &self.cfg
    }

    /// A new expected field (the vehicle moved to a new place): call once per position
    /// change, not per sample. Its declination is used unless a fixed one was configured.
    ///
    /// # Errors
    /// [`CompassError::InvalidConfig`] for a non-finite field; the compass is unchanged.
    pub fn set_expected(&mut self, expected: ExpectedField) -> Result<(), CompassError> {
        check_expected(&expected)?;
        self.cfg.expected = Some(expected);
        self.derive();
        Ok(())
    }

    /// The declination in use: the configured one, else the expected field's.
    pub fn declination(&self) -> Option<Declination> {
        self.declination
    }

    /// One reading with attitude and dip.
    ///
    /// # Units
    /// `mag_body_ut`: field in the body frame, µT (any unit if the magnitude check is off);
    /// `accel_body_mps2`: specific force, body frame, m/s² (`None`: level assumed, flagged
    /// `tilt_unreliable`); `vehicle_accel_mps2`: the vehicle's own acceleration in the body
    /// frame to remove from the accelerometer (see
    /// [`vehicle_accel_body`](super::tilt::vehicle_accel_body)).
    ///
    /// An accelerometer reading of (nearly) zero length after removing the vehicle's
    /// acceleration gives no tilt: level is assumed and `tilt_unreliable` set.
    ///
    /// # Errors
    /// [`CompassError::NonFiniteInput`] for NaN/inf in any input.
    pub fn read(
        &self,
        mag_body_ut: [f64; 3],
        accel_body_mps2: Option<[f64; 3]>,
        vehicle_accel_mps2: Option<[f64; 3]>,
    ) -> Result<CompassReading, CompassError> {
        let c = self.core(mag_body_ut, accel_body_mps2, vehicle_accel_mps2)?;
        let field = sqrt(c.field2);
        let dip_deg = if c.field2 > 0.0 {
            atan2_fast(c.lv[2], sqrt(c.h2)).to_degrees()
        } else {
            0.0
        };
        Ok(CompassReading {
            magnetic: c.magnetic,
            true_heading: self.true_of(c.magnetic),
            // `+ 0.0` turns −0.0 into 0.0 for printing.
            roll_deg: atan2_fast(c.sr, c.cr).to_degrees() + 0.0,
            pitch_deg: atan2_fast(c.sp, c.cp).to_degrees() + 0.0,
            field_ut: field,
            dip_deg,
            flags: c.flags,
        })
    }

    /// The lean per-sample path: heading and flags only (no roll, pitch or dip angles, so
    /// one `atan2` per sample). Same inputs, flags and errors as [`Compass::read`].
    ///
    /// # Errors
    /// As [`Compass::read`].
    pub fn heading(
        &self,
        mag_body_ut: [f64; 3],
        accel_body_mps2: Option<[f64; 3]>,
        vehicle_accel_mps2: Option<[f64; 3]>,
    ) -> Result<CompassHeading, CompassError> {
        let c = self.core(mag_body_ut, accel_body_mps2, vehicle_accel_mps2)?;
        Ok(CompassHeading {
            magnetic: c.magnetic,
            true_heading: self.true_of(c.magnetic),
            flags: c.flags,
        })
    }

    #[inline]
    fn true_of(&self, m: Option<MagneticHeading>) -> Option<TrueHeading> {
        match (m, self.declination) {
            (Some(mh), Some(d)) => Some(mh.to_true(d)),
            _ => None,
        }
    }

    #[inline]
    fn core(
        &self,
        mag_body_ut: [f64; 3],
        accel_body_mps2: Option<[f64; 3]>,
        vehicle_accel_mps2: Option<[f64; 3]>,
    ) -> Result<Core, CompassError> {
        if !mag_body_ut.iter().all(|v| v.is_finite()) {
            return Err(CompassError::NonFiniteInput {
                what: "mag_body_ut",
            });
        }
        let cfg = &self.cfg;
        let mut flags = CompassFlags::default();
        let m = cfg.iron.apply(mag_body_ut);

        // Tilt: sines and cosines straight from the gravity direction, no trigonometry.
        let (mut sr, mut cr, mut sp, mut cp) = (0.0, 1.0, 0.0, 1.0);
        match accel_body_mps2 {
            None => flags.tilt_unreliable = true,
            Some(a) => {
                if !a.iter().all(|v| v.is_finite()) {
                    return Err(CompassError::NonFiniteInput {
                        what: "accel_body_mps2",
                    });
                }
                let f = match vehicle_accel_mps2 {
                    None => a,
                    Some(v) => {
                        if !v.iter().all(|x| x.is_finite()) {
                            return Err(CompassError::NonFiniteInput {
                                what: "vehicle_accel_mps2",
                            });
                        }
                        [a[0] - v[0], a[1] - v[1], a[2] - v[2]]
                    }
                };
                // down = −f/|f| = (−sin φ, sin θ cos φ, cos θ cos φ)
                let q2 = f[1] * f[1] + f[2] * f[2];
                let q = sqrt(q2);
                let n = sqrt(f[0] * f[0] + q2);
                if (n - cfg.gravity_mps2).abs() > cfg.accel_tolerance_mps2 {
                    flags.tilt_unreliable = true;
                }
                if n > 1e-3 * cfg.gravity_mps2 {
                    let inv_n = 1.0 / n;
                    sp = f[0] * inv_n;
                    cp = q * inv_n;
                    if q > 1e-12 * n {
                        let inv_q = 1.0 / q;
                        sr = -f[1] * inv_q;
                        cr = -f[2] * inv_q;
                    }
                } else {
                    flags.tilt_unreliable = true;
                }
            }
        }
        let lv = level_field_sc(m, sr, cr, sp, cp);
        let h2 = lv[0] * lv[0] + lv[1] * lv[1];
        let field2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];

        let magnetic = if h2 > 0.0 {
            let psi = atan2(-lv[1], lv[0]).to_degrees();
            Some(MagneticHeading::from_deg(match &cfg.deviation {
                None => psi,
                Some(d) => psi + d.deviation_deg(psi),
            }))
        } else {
            flags.heading_undefined = true;
            None
        };

        // Dip checks on sin(dip) = ZH/|B| against thresholds computed once, compared as
        // sign-preserving squares: no trigonometry and no square root per sample.
        let s_dip = ssq(lv[2]); // = ssq(sin dip)·|B|²
        if s_dip.abs() > self.pole_dip_sin2 * field2 || self.expected_near_pole {
            flags.near_magnetic_pole = true;
        }
        if let Some((lo, hi)) = self.dip_sin_band {
            if s_dip < lo * field2 || s_dip > hi * field2 {
                flags.magnetic_disturbance = true;
            }
        }
        if let Some((lo, hi)) = self.field2_band {
            if field2 < lo || field2 > hi {
                flags.magnetic_disturbance = true;
            }
        }
        Ok(Core {
            lv,
            h2,
            field2,
            sr,
            cr,
            sp,
            cp,
            magnetic,
            flags,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::diff_deg;
    use crate::compass::declination::wmm_field;
    use crate::compass::tilt::Tilt;
    use crate::compass::tilt::tests::{accel_at, field_ned, ned_to_body};
    use chrono::NaiveDate;
    use proptest::prelude::*;

    fn expected_here() -> ExpectedField {
        wmm_field(
            48.1,
            11.6,
            500.0,
            NaiveDate::from_ymd_opt(2026, 6, 1).unwrap(),
        )
        .unwrap()
    }

    fn body_field(e: &ExpectedField, yaw_mag_deg: f64, tilt: Tilt) -> [f64; 3] {
        ned_to_body(
            field_ned(e.horizontal_ut(), e.inclination_deg),
            yaw_mag_deg,
            tilt,
        )
    }

    /// raw = S⁻¹·m + h for a known S, h.
    fn iron() -> (IronCorrection, impl Fn([f64; 3]) -> [f64; 3]) {
        let c = IronCorrection {
            soft_iron: [[1.1, 0.05, 0.0], [0.05, 0.9, 0.02], [0.0, 0.02, 1.0]],
            hard_iron: [30.0, -12.0, 8.0],
        };
        let s =
            nalgebra::Matrix3::from_row_slice(&[1.1, 0.05, 0.0, 0.05, 0.9, 0.02, 0.0, 0.02, 1.0]);
        let inv = s.try_inverse().unwrap();
        let distort = move |m: [f64; 3]| {
            let v = inv * nalgebra::Vector3::from(m);
            [v[0] + 30.0, v[1] - 12.0, v[2] + 8.0]
        };
        (c, distort)
    }

    #[test]
    fn clean_reading_has_no_flags() {
        let e = expected_here();
        let (c, distort) = iron();
        let compass = Compass::new(CompassConfig {
            iron: c,
            expected: Some(e),
            ..CompassConfig::default()
        })
        .unwrap();
        let tilt = Tilt::from_deg(4.0, -7.0);
        let raw = distort(body_field(&e, 123.0, tilt));
        let r = compass
            .read(raw, Some(accel_at(123.0, tilt)), None)
            .unwrap();
        assert!(!r.flags.any(), "{:?}", r.flags);
        assert!(diff_deg(r.magnetic.unwrap().deg(), 123.0).abs() < 1e-9);
        let t = r.true_heading.unwrap().deg();
        assert!(diff_deg(t, 123.0 + e.declination_deg).abs() < 1e-9);
        assert!((r.roll_deg - 4.0).abs() < 1e-9 && (r.pitch_deg + 7.0).abs() < 1e-9);
        assert!((r.field_ut - e.total_ut()).abs() < 1e-9);
        assert!((r.dip_deg - e.inclination_deg).abs() < 1e-9);
    }

    #[test]
    fn flags_disturbance_tilt_pole_undefined() {
        let e = expected_here();
        let compass = Compass::new(CompassConfig {
            expected: Some(e),
            ..CompassConfig::default()
        })
        .unwrap();
        let m = body_field(&e, 10.0, Tilt::LEVEL);
        let g = accel_at(10.0, Tilt::LEVEL);
        // 30 % stronger field: disturbance
        let r = compass
            .read([m[0] * 1.3, m[1] * 1.3, m[2] * 1.3], Some(g), None)
            .unwrap();
        assert!(r.flags.magnetic_disturbance);
        // braking at 3 m/s², unknown to the compass: tilt unreliable
        let r = compass
            .read(m, Some([g[0] + 3.0, g[1], g[2]]), None)
            .unwrap();
        assert!(r.flags.tilt_unreliable);
        // ... and known: removed, reading clean
        let r = compass
            .read(m, Some([g[0] + 3.0, g[1], g[2]]), Some([3.0, 0.0, 0.0]))
            .unwrap();
        assert!(!r.flags.any());
        // no accelerometer: level assumed, flagged
        let r = compass.read(m, None, None).unwrap();
        assert!(r.flags.tilt_unreliable && r.magnetic.is_some());
        // free fall: level assumed, flagged, no NaN
        let r = compass.read(m, Some([0.0; 3]), None).unwrap();
        assert!(r.flags.tilt_unreliable && r.roll_deg == 0.0 && r.pitch_deg == 0.0);
        // vertical field: heading undefined, near the pole
        let r = compass.read([0.0, 0.0, 50.0], Some(g), None).unwrap();
        assert!(r.flags.heading_undefined && r.flags.near_magnetic_pole);
        assert!(r.magnetic.is_none() && r.true_heading.is_none());
        // zero field: undefined, no NaN
        let r = compass.read([0.0; 3], Some(g), None).unwrap();
        assert!(r.flags.heading_undefined && r.dip_deg == 0.0);
        // bad input is an error
        assert!(compass.read([f64::NAN, 0.0, 0.0], None, None).is_err());
        assert!(
            compass
                .read(m, Some([0.0, f64::INFINITY, 0.0]), None)
                .is_err()
        );
        assert!(compass.read(m, Some(g), Some([f64::NAN; 3])).is_err());
    }

    #[test]
    fn dip_thresholds_match_the_angles() {
        let e = expected_here();
        let compass = Compass::new(CompassConfig {
            expected: Some(e),
            check_field_magnitude: false,
            ..CompassConfig::default()
        })
        .unwrap();
        // dip 7.9° and 8.1° off the expected inclination: just inside, just outside
        for (off, disturbed) in [(7.9, false), (-7.9, false), (8.1, true), (-8.1, true)] {
            let m = ned_to_body(field_ned(20.0, e.inclination_deg + off), 30.0, Tilt::LEVEL);
            let r = compass
                .read(m, Some(accel_at(30.0, Tilt::LEVEL)), None)
                .unwrap();
            assert_eq!(r.flags.magnetic_disturbance, disturbed, "{off}");
            assert!((r.dip_deg - e.inclination_deg - off).abs() < 1e-9);
            let h = compass
                .heading(m, Some(accel_at(30.0, Tilt::LEVEL)), None)
                .unwrap();
            assert_eq!(h.flags, r.flags);
        }
    }

    #[test]
    fn deviation_curve_is_applied_to_the_magnetic_heading() {
        let dev = DeviationCurve {
            a_deg: 2.0,
            b_deg: 1.0,
            ..Default::default()
        };
        let compass = Compass::new(CompassConfig {
            deviation: Some(dev),
            ..CompassConfig::default()
        })
        .unwrap();
        let m = ned_to_body(field_ned(20.0, 60.0), 90.0, Tilt::LEVEL);
        let r = compass
            .read(m, Some(accel_at(90.0, Tilt::LEVEL)), None)
            .unwrap();
        assert!((r.magnetic.unwrap().deg() - 93.0).abs() < 1e-9);
        let bad = DeviationCurve {
            a_deg: f64::NAN,
            ..Default::default()
        };
        assert!(
            Compass::new(CompassConfig {
                deviation: Some(bad),
                ..CompassConfig::default()
            })
            .is_err()
        );
    }

    #[test]
    fn config_is_validated() {
        let bad = CompassConfig {
            accel_tolerance_mps2: -1.0,
            ..CompassConfig::default()
        };
        assert!(Compass::new(bad).is_err());
        let mut iron = IronCorrection::identity();
        iron.hard_iron[1] = f64::NAN;
        assert!(
            Compass::new(CompassConfig {
                iron,
                ..CompassConfig::default()
            })
            .is_err()
        );
        let mut e = expected_here();
        e.total_nt = 0.0;
        assert!(
            Compass::new(CompassConfig {
                expected: Some(e),
                ..CompassConfig::default()
            })
            .is_err()
        );
        let mut c = Compass::new(CompassConfig::default()).unwrap();
        assert!(c.declination().is_none());
        c.set_expected(expected_here()).unwrap();
        assert!(c.declination().is_some());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        #[test]
        fn chain_recovers_heading_through_iron_and_tilt(
            yaw in 0.0f64..360.0,
            roll in -80.0f64..80.0,
            pitch in -80.0f64..80.0,
            dip in 0.0f64..80.0,
        ) {
            let (c, distort) = iron();
            let compass = Compass::new(CompassConfig { iron: c, ..CompassConfig::default() }).unwrap();
            let tilt = Tilt::from_deg(roll, pitch);
            let raw = distort(ned_to_body(field_ned(20.0, dip), yaw, tilt));
            let r = compass.read(raw, Some(accel_at(yaw, tilt)), None).unwrap();
            prop_assert!(diff_deg(r.magnetic.unwrap().deg(), yaw).abs() < 1e-9);
            prop_assert!((r.roll_deg - roll).abs() < 1e-9);
            prop_assert!((r.pitch_deg - pitch).abs() < 1e-9);
            prop_assert!(r.true_heading.is_none());
            let lean = compass.heading(raw, Some(accel_at(yaw, tilt)), None).unwrap();
            prop_assert_eq!(lean.magnetic, r.magnetic);
            prop_assert_eq!(lean.flags, r.flags);
        }
    }
}
