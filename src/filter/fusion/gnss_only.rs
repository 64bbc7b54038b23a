//! The motion model with GNSS alone (policy only): no speed, yaw-rate or heading sample in
//! the last [`super::SOURCE_RECENT_S`]. The turn rate and the along-track acceleration are
//! first-order Gauss-Markov processes, mean-reverting with the time constants of real
//! driving: through an outage the turn rate decays from the one the fixes last showed (the
//! position goes on about straight, as constant velocity does), and the heading's and
//! speed's variances grow as this vehicle's have been seen to vary.
//!
//! The time constants come from the 1 Hz RMC course and speed of a real 31-minute, 12 km
//! city drive (Munich): the autocorrelation of the turn rate falls to 0.3 after 1 s, that of
//! the along-track acceleration to 0.4 after 1 s and 0.27 after 2 s. The spreads are learned
//! from the fixes themselves ([`DrivingSpread`]): a highway turns and accelerates less than
//! a city, and the radius follows.

use crate::filter::ekf::predict::ProcessNoise;
use crate::math::sqrt;

/// Time constant of the turn rate, s.
pub(super) const YAW_RATE_TAU_S: f64 = 1.0;
/// Time constant of the along-track acceleration, s.
pub(super) const ACCEL_TAU_S: f64 = 2.0;
/// Spread of the turn rate before any fix has shown one (the city drive's 0.11), rad/s.
pub(super) const YAW_RATE_SIGMA_PRIOR_RAD_S: f64 = 0.1;
/// Spread of the acceleration before any fix has shown one (the city drive's 1.0), m/s².
pub(super) const ACCEL_SIGMA_PRIOR_MPS2: f64 = 1.0;
/// Least spread of the turn rate, rad/s (a motorway's curves).
pub(super) const YAW_RATE_SIGMA_MIN_RAD_S: f64 = 0.01;
/// Least spread of the acceleration, m/s².
pub(super) const ACCEL_SIGMA_MIN_MPS2: f64 = 0.1;
/// Window of the learned spreads, s.
pub(super) const SPREAD_WINDOW_S: f64 = 120.0;
/// Acceleration noise while fixes arrive, (m/s²)²/Hz: loose, so that the speed and position
/// follow the receiver's between fixes rather than lag it.
pub(super) const TRACKING_ACCEL_PSD: f64 = 36.0;

/// Mean squares of the turn rate and the along-track acceleration over the last
/// [`SPREAD_WINDOW_S`] of fixes (exponentially weighted), from the filter's turn rate and
/// speed after each fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct DrivingSpread {
    last: Option<(f64, f64)>,
    yaw_rate_mean_sq_rad2_s2: f64,
    accel_mean_sq_m2_s4: f64,
}

impl Default for DrivingSpread {
    fn default() -> Self {
        Self {
            last: None,
            yaw_rate_mean_sq_rad2_s2: YAW_RATE_SIGMA_PRIOR_RAD_S * YAW_RATE_SIGMA_PRIOR_RAD_S,
            accel_mean_sq_m2_s4: ACCEL_SIGMA_PRIOR_MPS2 * ACCEL_SIGMA_PRIOR_MPS2,
        }
    }
}

impl DrivingSpread {
    /// Takes the turn rate and speed after a fix at `t_s`. Non-finite values and gaps of
    /// more than 5 s between fixes (across which no acceleration is seen) are skipped.
    pub(super) fn observe(&mut self, t_s: f64, yaw_rate_rad_s: f64, speed_mps: f64) {
        if !(t_s.is_finite() && yaw_rate_rad_s.is_finite() && speed_mps.is_finite()) {
            return;
        }
        if let Some((t0, v0)) = self.last {
            let dt = t_s - t0;
            if dt > 0.0 && dt <= 5.0 {
                let g = (dt / SPREAD_WINDOW_S).min(1.0);
                let a = (speed_mps - v0) / dt;
                self.yaw_rate_mean_sq_rad2_s2 +=
                    g * (yaw_rate_rad_s * yaw_rate_rad_s - self.yaw_rate_mean_sq_rad2_s2);
                self.accel_mean_sq_m2_s4 += g * (a * a - self.accel_mean_sq_m2_s4);
            }
        }
        self.last = Some((t_s, speed_mps));
    }

    /// Spread of the turn rate, rad/s.
    pub(super) fn yaw_rate_sigma_rad_s(&self) -> f64 {
        sqrt(self.yaw_rate_mean_sq_rad2_s2).max(YAW_RATE_SIGMA_MIN_RAD_S)
    }

    /// Spread of the along-track acceleration, m/s².
    pub(super) fn accel_sigma_mps2(&self) -> f64 {
        sqrt(self.accel_mean_sq_m2_s4).max(ACCEL_SIGMA_MIN_MPS2)
    }
}

/// The GNSS-only process noise from `free` (the noise without a gyro). The turn rate reverts
/// with [`YAW_RATE_TAU_S`] under the white yaw acceleration `2σ²/τ` that keeps its spread at
/// `σ` (the learned spread in an outage, [`YAW_RATE_SIGMA_PRIOR_RAD_S`] while fixes
/// arrive). In an outage the speed, with no acceleration state, takes the random walk `2σ²τ` that
/// integrating a Gauss-Markov acceleration gives beyond `τ`; while fixes arrive it takes
/// [`TRACKING_ACCEL_PSD`].
pub(super) fn process_noise(
    free: &ProcessNoise,
    spread: &DrivingSpread,
    in_outage: bool,
) -> ProcessNoise {
    let sw = if in_outage {
        spread.yaw_rate_sigma_rad_s()
    } else {
        YAW_RATE_SIGMA_PRIOR_RAD_S
    };
    let sa = spread.accel_sigma_mps2();
    ProcessNoise {
        yaw_accel: 2.0 * sw * sw / YAW_RATE_TAU_S,
        yaw_accel_into_heading: true,
        yaw_rate_tau_s: YAW_RATE_TAU_S,
        accel: if in_outage {
            2.0 * sa * sa * ACCEL_TAU_S
        } else {
            TRACKING_ACCEL_PSD
        },
        ..*free
    }
}

/// Spread of the turn rate with a speed sensor and no heading sensor, rad/s: above the
/// city prior, since with the speed known the radius is all heading (`docs/filter.md`).
pub(super) const YAW_RATE_SIGMA_SPEED_ONLY_RAD_S: f64 = 0.15;

/// The process noise with a speed sensor but neither a gyro nor a compass: the turn rate
/// reverts as with GNSS alone, at [`YAW_RATE_SIGMA_SPEED_ONLY_RAD_S`] (not the spread
/// learned from the last fixes: the error comes from turns they did not show), and the
/// speed keeps `free`'s acceleration noise (the odometer measures it).
pub(super) fn process_noise_speed_only(free: &ProcessNoise) -> ProcessNoise {
    let sw = YAW_RATE_SIGMA_SPEED_ONLY_RAD_S;
    ProcessNoise {
        yaw_accel: 2.0 * sw * sw / YAW_RATE_TAU_S,
        yaw_accel_into_heading: true,
        yaw_rate_tau_s: YAW_RATE_TAU_S,
        ..*free
    }
}

/// `q` in an outage without a speed sensor (a gyro or a compass present): the speed takes
/// the random walk of GNSS alone's Gauss-Markov acceleration, `2σ²τ` at the learned spread
/// (if it exceeds `q`'s).
pub(super) fn without_speed_in_outage(q: &ProcessNoise, spread: &DrivingSpread) -> ProcessNoise {
    let sa = spread.accel_sigma_mps2();
    ProcessNoise {
        accel: q.accel.max(2.0 * sa * sa * ACCEL_TAU_S),
        ..*q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spread_follows_the_driving() {
        let mut s = DrivingSpread::default();
        assert_eq!(s.yaw_rate_sigma_rad_s(), YAW_RATE_SIGMA_PRIOR_RAD_S);
        // Half an hour of a steady 0.02 rad/s turn at a steady speed.
        for k in 0..1800 {
            s.observe(f64::from(k), 0.02, 30.0);
        }
        assert!((s.yaw_rate_sigma_rad_s() - 0.02).abs() < 1e-3);
        assert_eq!(s.accel_sigma_mps2(), ACCEL_SIGMA_MIN_MPS2);
        // Bad input changes nothing.
        let before = s;
        s.observe(f64::NAN, 0.0, 0.0);
        assert_eq!(s, before);
    }

    #[test]
    fn outage_noise_scales_with_the_spread() {
        let free = ProcessNoise {
            accel: 1.0,
            yaw_accel: 0.09,
            yaw_accel_into_heading: true,
            heading: 1e-4,
            position: 1e-3,
            speed_scale: 0.0,
            heading_bias: 0.0,
            deviation: 0.0,
            gyro_bias: 0.0,
            gyro_scale: 0.0,
            yaw_rate_tau_s: f64::INFINITY,
        };
        let s = DrivingSpread::default();
        let q = process_noise(&free, &s, true);
        assert!((q.yaw_accel - 2.0 * 0.01 / YAW_RATE_TAU_S).abs() < 1e-12);
        assert!((q.accel - 2.0 * ACCEL_TAU_S).abs() < 1e-12);
        assert_eq!(q.yaw_rate_tau_s, YAW_RATE_TAU_S);
        assert_eq!(process_noise(&free, &s, false).accel, TRACKING_ACCEL_PSD);
        let q = without_speed_in_outage(&free, &s);
        assert!(
            (q.accel - 2.0 * ACCEL_TAU_S).abs() < 1e-12,
            "the prior's 1 m/s²"
        );
        assert_eq!(q.yaw_accel, free.yaw_accel);
        let q = process_noise_speed_only(&free);
        assert_eq!(q.accel, free.accel);
        assert!((q.yaw_accel - 2.0 * 0.0225 / YAW_RATE_TAU_S).abs() < 1e-12);
        assert_eq!(q.yaw_rate_tau_s, YAW_RATE_TAU_S);
    }
}
