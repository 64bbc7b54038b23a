//! Library settings from the shared arguments: the model's field at a place, a calibration
//! file, the pipeline, the simulator.

use super::args::{NavArgs, YawSource};
use super::error::CliError;
use chrono::NaiveDate;
use deadreckon::calibration::CalibrationFile;
use deadreckon::compass::{ExpectedField, wmm_field};
use deadreckon::filter::FusionSettings;
use deadreckon::pipeline::{DeadReckonerError, PipelineConfig};
use deadreckon::sim::SimConfig;

/// Today's date, UTC.
fn today_utc() -> NaiveDate {
    chrono::Utc::now().date_naive()
}

/// The expected field at the place the arguments name (height 0 and today by default),
/// as a usage error when the model refuses it (latitude 91, a date outside the model).
pub fn expected_at(
    lat: f64,
    lon: f64,
    alt_m: Option<f64>,
    date: Option<NaiveDate>,
) -> Result<(ExpectedField, NaiveDate), CliError> {
    let date = date.unwrap_or_else(today_utc);
    let e = wmm_field(lat, lon, alt_m.unwrap_or(0.0), date)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    Ok((e, date))
}

/// Reads and validates a calibration file (`--cal`).
pub fn load_cal(path: &str) -> Result<CalibrationFile, CliError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| CliError::Io(format!("--cal {path}: {e}")))?;
    CalibrationFile::from_json(&text).map_err(|e| CliError::Usage(format!("--cal {path}: {e}")))
}

/// The pipeline settings (`--cal`, `--yaw-source`, `--reorder-window-s`) and the fusion
/// settings (`--gnss-latency-s`) that `replay`'s and `live`'s navigator options describe.
pub fn nav_configs(a: &NavArgs) -> Result<(PipelineConfig, FusionSettings), CliError> {
    let mut cfg = pipeline_config(a.cal.as_deref(), a.yaw_source)?;
    cfg.reorder_window_s = a.reorder_window_s;
    let settings = FusionSettings {
        gnss_latency_s: a.gnss_latency_s,
        ..FusionSettings::default()
    };
    Ok((cfg, settings))
}

/// The pipeline settings `--cal` and `--yaw-source` describe (the defaults otherwise).
pub fn pipeline_config(
    cal: Option<&str>,
    yaw_source: Option<YawSource>,
) -> Result<PipelineConfig, CliError> {
    let mut cfg = PipelineConfig::default();
    YawSource::apply(yaw_source, &mut cfg);
    if let Some(path) = cal {
        load_cal(path)?.apply_to(&mut cfg.compass);
    }
    Ok(cfg)
}

/// The simulator settings `--minutes` and `--gnss-hz` describe (shared by `simulate` and
/// `drift`).
pub fn sim_config(minutes: f64, gnss_hz: f64) -> Result<SimConfig, CliError> {
    if !(minutes.is_finite() && minutes > 0.0 && minutes <= 240.0) {
        return Err(CliError::Usage(format!(
            "--minutes must be in (0, 240], got {minutes}"
        )));
    }
    let mut cfg = SimConfig {
        duration_s: minutes * 60.0,
        ..SimConfig::default()
    };
    cfg.gnss.rate_hz = gnss_hz;
    Ok(cfg)
}

/// A dead reckoner's construction error as a usage error.
pub fn dr_error(e: DeadReckonerError) -> CliError {
    match e {
        DeadReckonerError::ReorderWindow(_) => CliError::Usage(format!("--reorder-window-s: {e}")),
        DeadReckonerError::Compass(_) => CliError::Usage(e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minutes_are_checked_and_set() {
        let c = sim_config(2.5, 5.0).unwrap();
        assert_eq!(c.duration_s, 150.0);
        assert_eq!(c.gnss.rate_hz, 5.0);
        for bad in [0.0, -1.0, 240.5, f64::NAN] {
            assert!(sim_config(bad, 1.0).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_missing_calibration_file_is_an_io_error() {
        let e = pipeline_config(Some("/nonexistent/cal.json"), None).unwrap_err();
        assert_eq!(e.code(), 1);
        assert!(
            pipeline_config(None, Some(YawSource::Gravity))
                .unwrap()
                .yaw_from_gravity
        );
    }

    #[test]
    fn the_model_refuses_a_bad_place_as_a_usage_error() {
        let day = NaiveDate::from_ymd_opt(2025, 6, 1);
        let (e, d) = expected_at(48.0, 11.0, None, day).unwrap();
        assert_eq!(Some(d), day);
        assert!(e.total_nt > 40_000.0);
        assert_eq!(expected_at(91.0, 0.0, None, day).unwrap_err().code(), 2);
    }
}
