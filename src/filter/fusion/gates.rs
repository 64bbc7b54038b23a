//! How far to trust a measurement (policy only, no filter maths): the chi-square gates, the
//! weight of readings whose errors are correlated in time, a fix's sigma, physically
//! impossible motion, and the policy's name for an update the maths refused.

use super::step::Core;
use crate::filter::Rejection;
use crate::filter::ekf::chi2;
use crate::filter::ekf::update::{Linearised, UpdateError};
use crate::filter::settings::FusionSettings;
use crate::gnss::GnssFix;

/// Chi-square gates for 1- and 2-dimensional innovations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Gates {
    /// NIS limit for scalar measurements.
    pub one: f64,
    /// NIS limit for positions.
    pub two: f64,
}

impl Gates {
    /// The gates at `probability`.
    pub(crate) fn new(probability: f64) -> Self {
        Self {
            one: chi2::quantile_1dof(probability),
            two: chi2::quantile_2dof(probability),
        }
    }
}

/// Variance of a reading whose error is correlated over `tau_s`, arriving `dt_s` after the
/// previous one: weighted as if readings came `tau_s` apart, `var · max(1, τ/Δt)`.
#[inline]
pub(crate) fn correlated_var(var: f64, dt_s: Option<f64>, tau_s: f64) -> f64 {
    match dt_s {
        Some(dt) if dt > 0.0 && dt < tau_s => var * (tau_s / dt),
        Some(dt) if dt <= 0.0 && tau_s > 0.0 => var * 1e3,
        _ => var,
    }
}

/// A fix's per-axis position sigma, m: its own sigma, else HDOP × UERE, else the default;
/// never below the floor.
pub(crate) fn gnss_sigma_m(fix: &GnssFix, s: &FusionSettings) -> f64 {
    let sigma = match (fix.sigma_m, fix.hdop) {
        (Some(sg), _) if sg.is_finite() && sg > 0.0 => sg,
        (_, Some(h)) if h.is_finite() && h > 0.0 => h * s.gnss_uere_m,
        _ => s.gnss_sigma_default_m,
    };
    sigma.max(s.gnss_sigma_floor_m)
}

/// Whether a fix `distance_m` from the prediction is physically impossible: farther than the
/// fastest vehicle goes in `dt_s` plus five sigma of the combined uncertainty `sigma_m`.
#[inline]
pub(crate) fn implausible_motion(
    distance_m: f64,
    dt_s: f64,
    sigma_m: f64,
    s: &FusionSettings,
) -> bool {
    distance_m.is_nan() || distance_m > s.max_speed_mps * dt_s.max(1.0) + 5.0 * sigma_m
}

/// The rejection of an update that the maths refused.
#[inline]
pub(crate) fn rejection(e: UpdateError) -> Rejection {
    match e {
        UpdateError::Gate { nis } => Rejection::Gate { nis },
        UpdateError::Numerical => Rejection::Numerical,
    }
}

/// Applies a linearised measurement with the policy's rejection mapping.
pub(super) fn apply<const M: usize>(
    core: &mut Core,
    m: &Linearised<M>,
    gate: f64,
) -> Result<(), Rejection> {
    match core.apply_gated(m, &m.r, gate) {
        Ok(_) => Ok(()),
        Err(e) => Err(rejection(e)),
    }
}
