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
use super::report::CalibrationReport;
use crate::compass::{CompassConfig, DeviationCurve, IronCorrection, PaperCalibration};
use serde::{Deserialize, Serialize};

/// The deviation part of the file: the curve, its sector table and the quality of the fit,
/// stored as one flat object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StoredDeviation {
    /// The curve's coefficients (`a_deg` … `e_deg`).
    #[serde(flatten)]
    pub curve: DeviationCurve,
    /// 16-sector table, degrees (null where no data).
    pub table_16_deg: [Option<f64>; 16],
    /// The fit's quality (`samples`, `rms_*_deg`, `full_curve`).
    #[serde(flatten)]
    pub stats: DeviationStats,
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
    pub paper: Option<PaperCalibration>,
    /// Quality.
    pub report: CalibrationReport,
    /// Course-based deviation, when fitted.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub deviation: Option<StoredDeviation>,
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
            paper: c.paper,
            report: c.report,
            deviation: deviation.map(|(curve, t, stats)| StoredDeviation {
                curve,
                table_16_deg: t.deviation_deg,
                stats,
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
        let mut f: CalibrationFile = serde_json::from_str(text).map_err(FileError::Parse)?;
        // The report repeats three top-level keys; files written before it did lack them.
        f.report.residual_before_pct = f.residual_before_pct;
        f.report.residual_after_pct = f.residual_after_pct;
        f.report.coverage_8 = f.coverage_8;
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
        self.deviation.map(|d| d.curve)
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
    fn a_file_without_the_reports_repeated_keys_still_reads() {
        // The layout before the report carried the top-level percentages and coverage, and
        // before the deviation object carried its coverage.
        let text = r#"{"method": "ellipse", "hard_iron": [3.0, -1.0, 0.0],
            "soft_iron": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            "residual_before_pct": 15.0, "residual_after_pct": 0.5, "samples": 360,
            "coverage_8": 8, "unit": "input",
            "report": {"samples": 360, "samples_skipped": 0, "residual_before_in": 3.0,
                "residual_after_in": 0.1, "coverage_16": 16, "fitted_field_ut": 20.0,
                "fitted_horizontal_ut": 20.0, "expected_horizontal_ut": null,
                "expected_total_ut": null, "eigenvalue_ratio": 1.0, "direction_ratio": 0.9},
            "deviation": {"a_deg": 1.5, "b_deg": 0.0, "c_deg": -0.5, "d_deg": 0.0, "e_deg": 0.0,
                "table_16_deg": [null, null, null, null, null, null, null, null,
                    null, null, null, null, null, null, null, null],
                "samples": 40, "rms_before_deg": 2.0, "rms_after_deg": 0.5,
                "rms_after_table_deg": 0.6, "full_curve": true}}"#;
        let f = CalibrationFile::from_json(text).unwrap();
        assert_eq!(f.report.residual_before_pct, 15.0);
        assert_eq!(f.report.residual_after_pct, 0.5);
        assert_eq!(f.report.coverage_8, 8);
        let d = f.deviation.unwrap();
        assert_eq!(
            (d.curve.a_deg, d.curve.c_deg, d.stats.samples),
            (1.5, -0.5, 40)
        );
        assert!(d.stats.full_curve);
        assert_eq!(d.stats.coverage_8, 0);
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
