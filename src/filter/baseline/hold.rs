//! `hold`: the last accepted fix, as if the vehicle had stopped.

use super::base::{Base, fix_and_speed_baseline};
use super::{BaselineConfig, K95};
use crate::filter::estimate::UNIFORM_HEADING_SIGMA_DEG;
use crate::filter::{Counters, Estimate, Input, Navigator, Outcome};

/// `hold`: the last accepted fix.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hold {
    base: Base,
}

fix_and_speed_baseline!(Hold, "hold");

impl Hold {
    /// The estimate at `t_s` ([`Navigator::estimate`]).
    fn extrapolate(&self, t_s: f64) -> Option<Estimate> {
        let (a, t) = self.base.at(t_s)?;
        let tau = t - a.t_s;
        let accel = if self.base.speed.is_some() {
            0.0
        } else {
            0.5 * self.base.cfg.hold_accel_mps2 * tau * tau
        };
        let r95 = K95 * a.sigma_m + self.base.dist_at(&a, t) + accel;
        self.base.estimate(
            &a,
            t,
            0.0,
            0.0,
            a.course_deg.unwrap_or(0.0),
            UNIFORM_HEADING_SIGMA_DEG,
            0.0,
            r95,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_drive::{LAT, LON, drive_east, fix, heading};
    use super::*;
    use crate::filter::Mode;
    use crate::geodesy::horizontal_distance_m;

    #[test]
    fn nothing_before_the_first_fix() {
        assert!(Hold::new().estimate(0.0).is_none());
    }

    #[test]
    fn hold_stays_and_its_radius_covers_the_path() {
        let mut h = Hold::new();
        drive_east(&mut h, 90.0);
        let e = h.estimate(60.0).unwrap();
        assert!(horizontal_distance_m(LAT, LON, e.lat_deg, e.lon_deg) < 1e-6);
        // The distance counts from the first speed input (0.1 s after the fix).
        assert!((e.dist_since_fix_m - 599.0).abs() < 1e-6);
        assert!((e.radius95_m - (K95 * 2.0 + 599.0)).abs() < 1e-6);
        assert_eq!(e.mode, Mode::Degraded);
        assert_eq!(e.counters.gnss.accepted, 1);
        assert_eq!(h.push(&heading(61.0, 0.0)), Outcome::Ignored);
    }

    #[test]
    fn hold_without_speed_inputs_allows_for_acceleration() {
        let mut h = Hold::new();
        h.push(&fix(0.0, 10.0, 90.0));
        let e = h.estimate(10.0).unwrap();
        // 2.45·2 m + 10 m/s · 10 s + ½ · 0.5 m/s² · (10 s)².
        assert!((e.radius95_m - (K95 * 2.0 + 100.0 + 25.0)).abs() < 1e-9);
        assert!((e.dist_since_fix_m - 100.0).abs() < 1e-9);
    }
}
