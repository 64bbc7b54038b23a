//! The turn rate from the compass's own headings, for a vehicle without a gyro: the
//! centripetal term (speed × turn rate) that the tilt must not mistake for a lean.
//!
//! Each heading's change from the one before, over the time between them, is smoothed with a
//! first-order low-pass, and [`DEADBAND_RAD_S`] comes off its size. Headings further apart than [`MAX_GAP_S`] start it again, and the
//! rate decays to zero once headings stop, so a stale turn never tilts later readings.

use crate::angle::wrap_deg_180;

/// Headings further apart than this do not make a rate, s.
pub(crate) const MAX_GAP_S: f64 = 1.0;
/// The low-pass's time constant, s: short against a turn (several seconds), long against the
/// compass's noise between two readings.
pub(crate) const TIME_CONSTANT_S: f64 = 0.5;

/// Rates below this are the compass's noise, not a turn, rad/s.
pub(crate) const DEADBAND_RAD_S: f64 = 0.08;

/// A low-passed heading rate.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct HeadingRate {
    last: Option<(f64, f64)>,
    rate_rad_s: f64,
}

impl HeadingRate {
    /// Adds a heading (degrees, any north) at `t_s`.
    pub(crate) fn push(&mut self, t_s: f64, heading_deg: f64) {
        match self.last {
            Some((t0, h0)) if t_s > t0 && t_s - t0 <= MAX_GAP_S => {
                let dt = t_s - t0;
                let raw = wrap_deg_180(heading_deg - h0).to_radians() / dt;
                let a = dt / (TIME_CONSTANT_S + dt);
                self.rate_rad_s += a * (raw - self.rate_rad_s);
            }
            Some((t0, _)) if t_s <= t0 => return,
            _ => self.rate_rad_s = 0.0,
        }
        self.last = Some((t_s, heading_deg));
    }

    /// The rate at `t_s`, rad/s, positive turning right; zero when the last heading is older
    /// than [`MAX_GAP_S`].
    pub(crate) fn rate_rad_s(&self, t_s: f64) -> f64 {
        match self.last {
            Some((t0, _)) if t_s - t0 <= MAX_GAP_S => {
                let r = self.rate_rad_s;
                r.signum() * (r.abs() - DEADBAND_RAD_S).max(0.0)
            }
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_turn_gives_its_rate_and_a_stop_in_readings_gives_zero() {
        let mut r = HeadingRate::default();
        // 10 °/s to the right, through north, at 10 Hz.
        for k in 0..50 {
            let t = 0.1 * k as f64;
            r.push(t, (350.0 + 10.0 * t) % 360.0);
        }
        // The dead band comes off the rate.
        assert!((r.rate_rad_s(4.9) - (10f64.to_radians() - DEADBAND_RAD_S)).abs() < 1e-3);
        // Noise below the dead band is no turn.
        let mut n = HeadingRate::default();
        for k in 0..50 {
            n.push(0.05 * k as f64, 90.0 + if k % 2 == 0 { 0.1 } else { -0.1 });
        }
        assert_eq!(n.rate_rad_s(2.45), 0.0);
        assert_eq!(r.rate_rad_s(4.9 + MAX_GAP_S + 0.1), 0.0);
        // After a gap the rate starts again from zero.
        r.push(10.0, 0.0);
        assert_eq!(r.rate_rad_s(10.0), 0.0);
        // A reading out of order is ignored.
        r.push(9.0, 90.0);
        assert_eq!(r.rate_rad_s(10.0), 0.0);
    }
}
