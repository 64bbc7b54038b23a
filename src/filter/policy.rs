//! When to fuse (policy only, no filter maths): gates, measurement weights from flags and
//! rates, the GNSS consistency chains behind initialisation, reacquisition and resets, the
//! heading-bias start, and stop detection.

use super::ekf::chi2;
use super::settings::{DisturbedHeading, FusionSettings};
use super::{HeadingObs, Rejection};
use crate::gnss::GnssFix;
use crate::math::{atan2, sqrt};

/// Chi-square gates for 1- and 2-dimensional innovations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gates {
    /// NIS limit for scalar measurements.
    pub one: f64,
    /// NIS limit for positions.
    pub two: f64,
}

impl Gates {
    /// The gates at `probability`.
    pub fn new(probability: f64) -> Self {
        Self {
            one: chi2::quantile_1dof(probability),
            two: chi2::quantile_2dof(probability),
        }
    }
}

/// Variance of a reading whose error is correlated over `tau_s`, arriving `dt_s` after the
/// previous one: weighted as if readings came `tau_s` apart, `var · max(1, τ/Δt)`.
#[inline]
pub fn correlated_var(var: f64, dt_s: Option<f64>, tau_s: f64) -> f64 {
    match dt_s {
        Some(dt) if dt > 0.0 && dt < tau_s => var * (tau_s / dt),
        Some(dt) if dt <= 0.0 && tau_s > 0.0 => var * 1e3,
        _ => var,
    }
}

/// The sigma (degrees) to fuse a compass reading with, or why it must not be fused.
///
/// # Errors
/// `Rejection::Flagged` for an undefined heading, a heading near the magnetic pole, or a
/// disturbed one under [`DisturbedHeading::Skip`].
pub fn heading_sigma_deg(obs: &HeadingObs, s: &FusionSettings) -> Result<f64, Rejection> {
    if obs.flags.heading_undefined || obs.flags.near_magnetic_pole {
        return Err(Rejection::Flagged);
    }
    let own = if obs.sigma_deg.is_finite() && obs.sigma_deg > 0.0 {
        obs.sigma_deg
    } else {
        0.0
    };
    let mut sigma = own.max(s.heading_sigma_floor_deg);
    if obs.flags.tilt_unreliable {
        sigma *= s.tilt_unreliable_sigma_factor;
    }
    if obs.flags.magnetic_disturbance {
        match s.disturbed_heading {
            DisturbedHeading::Skip => return Err(Rejection::Flagged),
            DisturbedHeading::Inflate(k) => sigma *= k,
        }
    }
    Ok(sigma)
}

/// A fix's per-axis position sigma, m: its own sigma, else HDOP × UERE, else the default;
/// never below the floor.
pub fn gnss_sigma_m(fix: &GnssFix, s: &FusionSettings) -> f64 {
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
pub fn implausible_motion(distance_m: f64, dt_s: f64, sigma_m: f64, s: &FusionSettings) -> bool {
    distance_m.is_nan() || distance_m > s.max_speed_mps * dt_s.max(1.0) + 5.0 * sigma_m
}

/// A chain of GNSS fixes whose offsets from the filter's prediction (or from each other,
/// before initialisation) agree: the evidence behind initialisation, reacquisition after an
/// outage and a reset after persistent disagreement.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Chain {
    /// First fix of the chain, s; `None` when empty.
    pub start_t_s: Option<f64>,
    /// Last fix of the chain, s.
    pub last_t_s: f64,
    /// Last fix's offset east, m.
    pub off_e_m: f64,
    /// Last fix's offset north, m.
    pub off_n_m: f64,
    /// Last fix's per-axis sigma, m.
    pub sigma_m: f64,
    /// Fixes in the chain.
    pub len: u32,
}

impl Chain {
    /// Empties the chain.
    pub fn clear(&mut self) {
        *self = Chain::default();
    }

    /// Offers a fix with offset `(off_e, off_n)` and sigma; `drift_mps` is how fast the
    /// offset may legitimately change (the vehicle's motion before initialisation, the DR
    /// drift after). Extends the chain when consistent with its last fix, else restarts it
    /// at this fix. Returns the chain length after the offer.
    pub fn offer(
        &mut self,
        t_s: f64,
        off_e_m: f64,
        off_n_m: f64,
        sigma_m: f64,
        drift_mps: f64,
        max_age_s: f64,
    ) -> u32 {
        let consistent = match self.start_t_s {
            Some(_) => {
                let dt = t_s - self.last_t_s;
                let de = off_e_m - self.off_e_m;
                let dn = off_n_m - self.off_n_m;
                let tol = 4.0 * sqrt(sigma_m * sigma_m + self.sigma_m * self.sigma_m)
                    + drift_mps * dt.max(0.0);
                (0.0..=max_age_s).contains(&dt) && de * de + dn * dn <= tol * tol
            }
            None => false,
        };
        if consistent {
            self.len = self.len.saturating_add(1);
        } else {
            self.start_t_s = Some(t_s);
            self.len = 1;
        }
        self.last_t_s = t_s;
        self.off_e_m = off_e_m;
        self.off_n_m = off_n_m;
        self.sigma_m = sigma_m;
        self.len
    }

    /// How long the chain has lasted, s (0 when empty).
    pub fn duration_s(&self) -> f64 {
        self.start_t_s.map_or(0.0, |t0| self.last_t_s - t0)
    }
}

/// Circular mean of angle samples (radians), for the heading bias start.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CircularMean {
    sin_sum: f64,
    cos_sum: f64,
    /// Samples taken.
    pub count: u32,
}

impl CircularMean {
    /// Adds a sample.
    pub fn add(&mut self, rad: f64) {
        let (s, c) = crate::math::sin_cos(rad);
        self.sin_sum += s;
        self.cos_sum += c;
        self.count = self.count.saturating_add(1);
    }

    /// The mean direction and the mean resultant length `R̄ ∈ [0, 1]` (1: all equal).
    pub fn mean(&self) -> Option<(f64, f64)> {
        if self.count == 0 {
            return None;
        }
        let n = self.count as f64;
        let r = crate::math::hypot(self.sin_sum, self.cos_sum) / n;
        (r > 1e-9).then(|| (atan2(self.sin_sum, self.cos_sum), r))
    }
}

/// Stop detection from the speed readings: stopped once every reading for `hold_s` has been
/// below the stop speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StopDetector {
    slow_since_s: Option<f64>,
}

impl StopDetector {
    /// Seconds of continuous slow readings before the vehicle counts as stopped.
    pub const HOLD_S: f64 = 0.5;

    /// Takes a speed reading; returns whether the vehicle is stopped.
    pub fn observe(&mut self, t_s: f64, speed_mps: f64, stop_speed_mps: f64) -> bool {
        if speed_mps.abs() < stop_speed_mps {
            let t0 = *self.slow_since_s.get_or_insert(t_s);
            t_s - t0 >= Self::HOLD_S
        } else {
            self.slow_since_s = None;
            false
        }
    }

    /// Whether the last readings say stopped at `t_s`.
    pub fn is_stopped(&self, t_s: f64) -> bool {
        self.slow_since_s.is_some_and(|t0| t_s - t0 >= Self::HOLD_S)
    }
}

/// The vehicle's longitudinal acceleration from successive speed estimates, low-passed over
/// `TAU_S`: the compass's tilt errors follow it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AccelTracker {
    last: Option<(f64, f64)>,
    /// Filtered longitudinal acceleration, m/s².
    pub accel_mps2: f64,
}

impl AccelTracker {
    /// Low-pass time constant, s.
    pub const TAU_S: f64 = 0.5;

    /// Takes the speed estimate `v_mps` at `t_s`.
    pub fn observe(&mut self, t_s: f64, v_mps: f64) {
        if let Some((t0, v0)) = self.last {
            let dt = t_s - t0;
            if dt <= 0.0 {
                return;
            }
            let a = (v_mps - v0) / dt;
            let g = (dt / Self::TAU_S).min(1.0);
            if a.is_finite() {
                self.accel_mps2 += g * (a - self.accel_mps2);
            }
        }
        self.last = Some((t_s, v_mps));
    }
}
