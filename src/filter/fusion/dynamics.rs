//! What the motion says about the vehicle (policy only): stopped (then it does not turn: the
//! zero-rate pseudo-measurement, which also calibrates the gyro bias) and accelerating (the
//! compass's tilt errors follow the horizontal acceleration).

use super::step::Core;
use super::{Fusion, gates::apply};
use crate::filter::ekf::state::{V, W};
use crate::filter::ekf::update_yaw;
use crate::math::hypot;

/// Sigma of the zero-rate pseudo-measurement while stopped, rad/s.
const ZERO_RATE_SIGMA_RAD_S: f64 = 0.003;
/// The zero-rate pseudo-measurement is skipped while the turn-rate estimate exceeds this, rad/s.
const ZERO_RATE_MAX_RAD_S: f64 = 0.03;
/// Interval between zero-rate pseudo-measurements while stopped, s.
const ZERO_RATE_INTERVAL_S: f64 = 0.1;

/// Stop detection from the speed readings: stopped once every reading for `hold_s` has been
/// below the stop speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct StopDetector {
    slow_since_s: Option<f64>,
}

impl StopDetector {
    /// Seconds of continuous slow readings before the vehicle counts as stopped.
    pub(crate) const HOLD_S: f64 = 0.5;

    /// Takes a speed reading; returns whether the vehicle is stopped.
    pub(crate) fn observe(&mut self, t_s: f64, speed_mps: f64, stop_speed_mps: f64) -> bool {
        if speed_mps.abs() < stop_speed_mps {
            let t0 = *self.slow_since_s.get_or_insert(t_s);
            t_s - t0 >= Self::HOLD_S
        } else {
            self.slow_since_s = None;
            false
        }
    }

    /// Whether the last readings say stopped at `t_s`.
    pub(crate) fn is_stopped(&self, t_s: f64) -> bool {
        self.slow_since_s.is_some_and(|t0| t_s - t0 >= Self::HOLD_S)
    }
}

/// The vehicle's longitudinal acceleration from successive speed estimates, low-passed over
/// `TAU_S`: the compass's tilt errors follow it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct AccelTracker {
    last: Option<(f64, f64)>,
    /// Filtered longitudinal acceleration, m/s².
    pub accel_mps2: f64,
}

impl AccelTracker {
    /// Low-pass time constant, s.
    pub(crate) const TAU_S: f64 = 0.5;

    /// Takes the speed estimate `v_mps` at `t_s`.
    pub(crate) fn observe(&mut self, t_s: f64, v_mps: f64) {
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

impl Fusion {
    /// While stopped, the vehicle does not turn: `ω = 0` (which also calibrates the gyro
    /// bias). Silently skipped when it fails its gate.
    pub(super) fn zero_rate(&self, core: &mut Core, t_s: f64) {
        if core
            .last_zero_rate_t_s
            .is_some_and(|t| t_s - t < ZERO_RATE_INTERVAL_S)
        {
            return;
        }
        if core.state.x[W].abs() > ZERO_RATE_MAX_RAD_S {
            // The gyro says it turns: not stopped after all (creeping below the cut-off).
            return;
        }
        core.last_zero_rate_t_s = Some(t_s);
        let m = update_yaw::zero_rate(&core.state.x, ZERO_RATE_SIGMA_RAD_S * ZERO_RATE_SIGMA_RAD_S);
        let _ = apply(core, &m, self.gates.one);
    }

    /// Horizontal acceleration, m/s²: longitudinal from the speed estimate, lateral `v·ω`.
    pub(super) fn horizontal_accel_mps2(&self, core: &Core) -> f64 {
        hypot(core.accel.accel_mps2, core.state.x[V] * core.state.x[W])
    }
}
