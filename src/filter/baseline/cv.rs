//! `cv`: from the last fix, straight on at its GNSS speed and course.

use super::base::{Base, fix_and_speed_baseline};
use super::{BaselineConfig, K95};
use crate::filter::{Counters, Estimate, Input, Navigator, Outcome};
use crate::math::{cos, sin, sqrt};

/// `cv`: constant velocity from the last fix's GNSS speed and course.
#[derive(Debug, Clone, Copy, Default)]
pub struct ConstantVelocity {
    base: Base,
}

fix_and_speed_baseline!(ConstantVelocity, "cv");

impl ConstantVelocity {
    /// The estimate at `t_s` ([`Navigator::estimate`]).
    fn extrapolate(&self, t_s: f64) -> Option<Estimate> {
        let (a, t) = self.base.at(t_s)?;
        let tau = t - a.t_s;
        let c = &self.base.cfg;
        let (v, course) = match a.course_deg {
            Some(cd) => (a.speed_mps, cd),
            None => (0.0, 0.0),
        };
        let cr = course.to_radians();
        let d = v * tau;
        let (e, n) = (d * sin(cr), d * cos(cr));
        let s_a = 0.5 * c.cv_accel_sigma_mps2 * tau * tau;
        let c0 = c.cv_course_sigma_deg.to_radians();
        let psi = sqrt(c0 * c0 + c.cv_course_walk_rad2_per_s * tau);
        let s_c = d * psi;
        let mut r95 = K95 * sqrt(a.sigma_m * a.sigma_m + s_a * s_a + s_c * s_c);
        if self.base.speed.is_some() {
            r95 = r95.min(K95 * a.sigma_m + d + self.base.dist_at(&a, t));
        }
        self.base
            .estimate(&a, t, e, n, course, psi.to_degrees(), v, r95)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_drive::{drive_east, en_of, fix};
    use super::*;
    use crate::filter::Mode;

    #[test]
    fn nothing_before_the_first_fix() {
        assert!(ConstantVelocity::new().estimate(0.0).is_none());
    }

    #[test]
    fn cv_goes_straight_at_the_fix_velocity() {
        let mut c = ConstantVelocity::new();
        drive_east(&mut c, 0.0);
        let e = c.estimate(60.0).unwrap();
        let (x, y) = en_of(&e);
        // 600 m east after 60 s, regardless of what the compass said.
        assert!((x - 600.0).abs() < 0.05 && y.abs() < 0.05, "{x} {y}");
        // Radius: along-track ½·0.4·60² = 720 m beats the path bound 2.45·2 + 600 + 599.
        assert!(
            (e.radius95_m - (K95 * 2.0 + 1199.0)).abs() < 1e-6,
            "{}",
            e.radius95_m
        );
        assert_eq!(e.mode, Mode::Degraded);
        let mut c = ConstantVelocity::new();
        c.push(&fix(0.0, 10.0, 90.0));
        let e = c.estimate(5.0).unwrap();
        assert_eq!(e.mode, Mode::Dr);
        // 5 s: σ_a = 5 m, σ_c = 50 m · √(2°² + 0.003·5) = 6.4 m → r95 = 2.45·√(4 + 25 + 40.6).
        assert!((e.radius95_m - 20.41).abs() < 0.05, "{}", e.radius95_m);
    }
}
