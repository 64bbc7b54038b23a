//! The calibration file (JSON, std): the correction, the deviation curve and the report, as
//! `deadreckon calibrate` writes it and `heading --cal` (and `replay`, `drift`) read it.
//!
//! Top-level keys (stable, scripts read them): `method`, `hard_iron` `[x, y, z]`,
//! `soft_iron` (3×3, row-major), `residual_before_pct`, `residual_after_pct`, `samples`,
//! `coverage_8`; `paper` `{xsf, ysf, xoff, yoff}` for min/max; `unit` (`"uT"` when scaled to
//! the model's field at a place, else `"input"`); `report`; `deviation` when a course-based
//! deviation curve was fitted; `place` when one was given.

use super::deviation::{DeviationStats, SectorTable};
use super::fit::{Calibration, FitMethod};
use crate::compass::{CompassConfig, DeviationCurve, IronCorrection};
use serde::{Deserialize, Serialize};

/// The paper's figures in its own convention (X = Xsf·Xreading + Xoff).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperJson {
    /// X scale factor.
    pub xsf: f64,
    /// Y scale factor.
    pub ysf: f64,
    /// X offset, input unit.
    pub xoff: f64,
    /// Y offset, input unit.
    pub yoff: f64,
}

/// The report, as stored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReportJson {
    /// Finite samples used.
    pub samples: usize,
    /// Non-finite samples skipped.
    pub samples_skipped: usize,
    /// Residual before, input unit.
    pub residual_before_in: f64,
    /// Residual after, input unit.
    pub residual_after_in: f64,
    /// Sectors of 22.5° with data.
    pub coverage_16: u8,
    /// Mean corrected field.
    pub fitted_field_ut: f64,
    /// Mean corrected horizontal field.
    pub fitted_horizontal_ut: f64,
    /// Model's horizontal intensity at the place, µT.
    pub expected_horizontal_ut: Option<f64>,
    /// Model's total intensity at the place, µT.
    pub expected_total_ut: Option<f64>,
    /// Largest over smallest singular value of S.
    pub eigenvalue_ratio: f64,
    /// Direction spread (min/max eigenvalue of the directions' second moment).
    pub direction_ratio: f64,
}

/// The deviation part, as stored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DeviationJson {
    /// A, degrees.
    pub a_deg: f64,
    /// B (sin ψ), degrees.
    pub b_deg: f64,
    /// C (cos ψ), degrees.
    pub c_deg: f64,
    /// D (sin 2ψ), degrees.
    pub d_deg: f64,
    /// E (cos 2ψ), degrees.
    pub e_deg: f64,
    /// 16-sector table, degrees (null where no data).
    pub table_16_deg: [Option<f64>; 16],
    /// Pairs used.
    pub samples: usize,
    /// RMS compass − course before, degrees.
    pub rms_before_deg: f64,
    /// RMS after the curve, degrees.
    pub rms_after_deg: f64,
    /// RMS after the table, degrees.
    pub rms_after_table_deg: f64,
    /// Whether all five terms were fitted.
    pub full_curve: bool,
}

/// Where the calibration was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaceJson {
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Date, YYYY-MM-DD.
    pub date: String,
}

/// The calibration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// The method's name ([`FitMethod::name`]).
    pub method: String,
    /// h, input unit.
    pub hard_iron: [f64; 3],
    /// S, row-major.
    pub soft_iron: [[f64; 3]; 3],
    /// Residual before, % of the field.
    pub residual_before_pct: f64,
    /// Residual after, % of the field.
    pub residual_after_pct: f64,
    /// Samples used.
    pub samples: usize,
    /// 45° sectors with data (0–8).
    pub coverage_8: u8,
    /// `"uT"` or `"input"`.
    pub unit: String,
    /// The paper's figures (min/max only).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub paper: Option<PaperJson>,
    /// Quality.
    pub report: ReportJson,
    /// Course-based deviation, when fitted.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub deviation: Option<DeviationJson>,
    /// Where it was made, when given.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub place: Option<PlaceJson>,
}

/// Why a calibration file could not be used.
#[derive(Debug)]
pub enum FileError {
    /// Not valid JSON for a calibration file.
    Parse(serde_json::Error),
    /// Values that are not finite, or an unknown method.
    Invalid(String),
}

impl core::fmt::Display for FileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FileError::Parse(e) => write!(f, "not a calibration file: {e}"),
            FileError::Invalid(m) => write!(f, "invalid calibration file: {m}"),
        }
    }
}

impl std::error::Error for FileError {}

impl CalibrationFile {
    /// From a fit, with an optional deviation fit and place.
    pub fn new(
        c: &Calibration,
        deviation: Option<(DeviationCurve, SectorTable, DeviationStats)>,
        place: Option<PlaceJson>,
    ) -> Self {
        let r = &c.report;
        CalibrationFile {
            method: c.method.name().to_string(),
            hard_iron: c.correction.hard_iron,
            soft_iron: c.correction.soft_iron,
            residual_before_pct: r.residual_before_pct,
            residual_after_pct: r.residual_after_pct,
            samples: r.samples,
            coverage_8: r.coverage_8,
            unit: if c.scaled_to_place { "uT" } else { "input" }.to_string(),
            paper: c.paper.map(|p| PaperJson {
                xsf: p.xsf,
                ysf: p.ysf,
                xoff: p.xoff,
                yoff: p.yoff,
            }),
            report: ReportJson {
                samples: r.samples,
                samples_skipped: r.samples_skipped,
                residual_before_in: r.residual_before_in,
                residual_after_in: r.residual_after_in,
                coverage_16: r.coverage_16,
                fitted_field_ut: r.fitted_field_ut,
                fitted_horizontal_ut: r.fitted_horizontal_ut,
                expected_horizontal_ut: r.expected_horizontal_ut,
                expected_total_ut: r.expected_total_ut,
                eigenvalue_ratio: r.eigenvalue_ratio,
                direction_ratio: r.direction_ratio,
            },
            deviation: deviation.map(|(c, t, s)| DeviationJson {
                a_deg: c.a_deg,
                b_deg: c.b_deg,
                c_deg: c.c_deg,
                d_deg: c.d_deg,
                e_deg: c.e_deg,
                table_16_deg: t.deviation_deg,
                samples: s.samples,
                rms_before_deg: s.rms_before_deg,
                rms_after_deg: s.rms_after_deg,
                rms_after_table_deg: s.rms_after_table_deg,
                full_curve: s.full_curve,
            }),
            place,
        }
    }

    /// Parses and validates a file's text.
    ///
    /// # Errors
    /// `FileError::Parse` for bad JSON, `FileError::Invalid` for non-finite values or an
    /// unknown method.
    pub fn from_json(text: &str) -> Result<Self, FileError> {
        let f: CalibrationFile = serde_json::from_str(text).map_err(FileError::Parse)?;
        if FitMethod::from_name(&f.method).is_none() {
            return Err(FileError::Invalid(format!("unknown method '{}'", f.method)));
        }
        if !f.correction().is_finite() {
            return Err(FileError::Invalid("non-finite hard or soft iron".into()));
        }
        if f.deviation_curve().is_some_and(|c| !c.is_finite()) {
            return Err(FileError::Invalid("non-finite deviation curve".into()));
        }
        Ok(f)
    }

    /// Pretty JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|_| "{}".to_string())
    }

    /// The correction it holds.
    pub fn correction(&self) -> IronCorrection {
        IronCorrection {
            soft_iron: self.soft_iron,
            hard_iron: self.hard_iron,
        }
    }

    /// The deviation curve it holds.
    pub fn deviation_curve(&self) -> Option<DeviationCurve> {
        self.deviation.map(|d| DeviationCurve {
            a_deg: d.a_deg,
            b_deg: d.b_deg,
            c_deg: d.c_deg,
            d_deg: d.d_deg,
            e_deg: d.e_deg,
        })
    }

    /// Whether the correction outputs µT (scaled to the model's field at a place).
    pub fn is_ut(&self) -> bool {
        self.unit == "uT"
    }

    /// Sets a compass up with this file: its iron correction, its deviation curve (none when
    /// the file has none), and the field-magnitude check when the correction outputs µT
    /// (otherwise only the unit-free checks run).
    pub fn apply_to(&self, compass: &mut CompassConfig) {
        compass.iron = self.correction();
        compass.deviation = self.deviation_curve();
        compass.check_field_magnitude = self.is_ut();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::{FitSettings, fit};

    /// A level circle of radius 20 around a hard iron of (3, −1, 0), one reading a degree.
    fn circle() -> Vec<[f64; 3]> {
        (0..360)
            .map(|k| {
                let a = (k as f64).to_radians();
                [3.0 + 20.0 * a.cos(), -1.0 + 20.0 * a.sin(), 30.0]
            })
            .collect()
    }

    #[test]
    fn a_file_round_trips_and_sets_a_compass_up() {
        let cal = fit(&circle(), FitMethod::Ellipse, None, &FitSettings::default()).unwrap();
        let curve = DeviationCurve {
            a_deg: 1.5,
            c_deg: -0.5,
            ..DeviationCurve::default()
        };
        let stats = DeviationStats {
            samples: 40,
            coverage_8: 8,
            rms_before_deg: 2.0,
            rms_after_deg: 0.5,
            rms_after_table_deg: 0.6,
            full_curve: true,
        };
        let dev = (curve, SectorTable::default(), stats);
        let file = CalibrationFile::new(&cal, Some(dev), None);
        let back = CalibrationFile::from_json(&file.to_json()).unwrap();
        assert_eq!(back.method, "ellipse");
        let (h0, h1) = (file.correction().hard_iron, back.correction().hard_iron);
        assert!(
            (0..3).all(|k| (h0[k] - h1[k]).abs() < 1e-12),
            "{h0:?} {h1:?}"
        );
        assert_eq!(back.deviation_curve(), Some(curve));
        assert!(!back.is_ut());

        let mut compass = CompassConfig::default();
        back.apply_to(&mut compass);
        assert_eq!(compass.iron, back.correction());
        assert_eq!(compass.deviation, Some(curve));
        assert!(!compass.check_field_magnitude);

        // A µT file without a deviation curve clears a curve set before and turns the
        // magnitude check on.
        let ut = CalibrationFile {
            unit: "uT".into(),
            deviation: None,
            ..file
        };
        ut.apply_to(&mut compass);
        assert_eq!(compass.deviation, None);
        assert!(compass.check_field_magnitude);
    }

    #[test]
    fn bad_files_are_refused() {
        let cal = fit(&circle(), FitMethod::Ellipse, None, &FitSettings::default()).unwrap();
        let file = CalibrationFile::new(&cal, None, None);
        let unknown = CalibrationFile {
            method: "magic".into(),
            ..file.clone()
        };
        assert!(matches!(
            CalibrationFile::from_json(&unknown.to_json()),
            Err(FileError::Invalid(_))
        ));
        assert!(matches!(
            CalibrationFile::from_json("{"),
            Err(FileError::Parse(_))
        ));
    }
}
