//! The fusion filter's settings from keyword arguments (`Fusion(**settings)`), by the
//! library's field names, and what it has learned as a dict.

use crate::errors::usage;
use crate::kwargs::Kwargs;
use deadreckon::filter::{DisturbedHeading, FusionSettings, Learned};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Sets the `f64` fields of `FusionSettings` named in the list from `kw`.
macro_rules! numbers {
    ($kw:expr, $s:expr, [$($field:ident),* $(,)?]) => {
        $( if let Some(v) = $kw.f64(stringify!($field))? { $s.$field = v; } )*
    };
}

/// `FusionSettings::default()` with the fields given in `kw`, checked by the library.
pub fn fusion_settings(kw: &mut Kwargs<'_>) -> PyResult<FusionSettings> {
    let mut s = FusionSettings::default();
    numbers!(
        kw,
        s,
        [
            accel_sigma_mps2,
            heading_rw_no_gyro_deg_per_sqrt_s,
            position_rw_m_per_sqrt_s,
            speed_scale_rw_per_sqrt_s,
            heading_bias_rw_deg_per_sqrt_s,
            deviation_rw_deg_per_sqrt_s,
            gyro_scale_rw_per_sqrt_s,
            init_speed_scale_sigma,
            init_heading_bias_sigma_deg,
            init_deviation_sigma_deg,
            init_gyro_scale_sigma,
            speed_sigma_mps,
            heading_sigma_floor_deg,
            heading_correlation_s,
            tilt_unreliable_sigma_factor,
            heading_sigma_per_accel_deg_per_mps2,
            gnss_sigma_default_m,
            gnss_uere_m,
            gnss_sigma_floor_m,
            gnss_correlation_s,
            gnss_speed_sigma_mps,
            gnss_latency_s,
            gnss_latency_sigma_s,
            gate_probability,
            course_min_speed_mps,
            stop_speed_mps,
            max_speed_mps,
            reset_after_s,
            gnss_timeout_s,
            degraded_radius95_m,
            max_predict_step_s,
            dr_horizon_s,
            reorder_tolerance_s,
            motion_window_s,
        ]
    );
    // Keywords kept from before the library's fields were renamed: the rates in degrees/s,
    // as their names say (the library holds rad/s), and rad/s² spelled `rads2`.
    if let Some(v) = kw.f64("yaw_accel_sigma_rads2")? {
        s.yaw_accel_sigma_rad_s2 = v;
    }
    if let Some(v) = kw.f64("yaw_accel_sigma_no_gyro_rads2")? {
        s.yaw_accel_sigma_no_gyro_rad_s2 = v;
    }
    if let Some(v) = kw.f64("gyro_bias_rw_dps_per_sqrt_s")? {
        s.gyro_bias_rw_rad_s_per_sqrt_s = v.to_radians();
    }
    if let Some(v) = kw.f64("init_gyro_bias_sigma_dps")? {
        s.init_gyro_bias_sigma_rad_s = v.to_radians();
    }
    if let Some(v) = kw.f64("yaw_rate_sigma_dps")? {
        s.yaw_rate_sigma_rad_s = v.to_radians();
    }
    s.heading_bias_init_deg = kw.f64("heading_bias_init_deg")?;
    if let Some(n) = kw.u64("heading_bias_init_pairs")? {
        s.heading_bias_init_pairs = u32::try_from(n).unwrap_or(u32::MAX);
    }
    // "skip", or the factor (> 1) by which a disturbed reading's sigma is inflated.
    if let Some(v) = kw.any("disturbed_heading")? {
        s.disturbed_heading = match v.extract::<f64>() {
            Ok(f) => DisturbedHeading::Inflate(f),
            Err(_) if v.extract::<String>().is_ok_and(|t| t == "skip") => DisturbedHeading::Skip,
            Err(_) => {
                return Err(usage("disturbed_heading: want \"skip\" or a factor > 1").into());
            }
        };
    }
    s.validate().map_err(|e| usage(e.to_string()))?;
    Ok(s)
}

/// What the filter has learned, by the library's field names.
pub fn learned<'py>(py: Python<'py>, l: &Learned) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("speed_scale", l.speed_scale)?;
    d.set_item("speed_scale_sigma", l.speed_scale_sigma)?;
    d.set_item("heading_bias_deg", l.heading_bias_deg)?;
    d.set_item("heading_bias_sigma_deg", l.heading_bias_sigma_deg)?;
    d.set_item("heading_bias_known", l.heading_bias_known)?;
    d.set_item("deviation_deg", l.deviation_deg.to_vec())?;
    // Keys in degrees/s, as their names say (the library's fields are in rad/s).
    d.set_item("gyro_bias_dps", l.gyro_bias_rad_s.to_degrees())?;
    d.set_item("gyro_bias_sigma_dps", l.gyro_bias_sigma_rad_s.to_degrees())?;
    d.set_item("gyro_scale_error", l.gyro_scale_error)?;
    d.set_item("gyro_scale_error_sigma", l.gyro_scale_error_sigma)?;
    Ok(d)
}
