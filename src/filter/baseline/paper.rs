//! `paper`: AN-203's plain dead reckoning — from the last fix,
//! `position += speed × (sin ψ, cos ψ) × dt` with the compass heading ψ and the odometer speed
//! as they come, nothing learned (no speed scale, no heading bias, no gating).

use super::base::{Anchor, Base, reject, sat_inc, valid_speed};
use super::{BaselineConfig, K95};
use crate::angle::wrap_deg_360;
use crate::filter::{Counters, Estimate, Input, Navigator, Outcome, Rejection};
use crate::math::{cos, sin, sqrt};

/// `paper`: AN-203's plain dead reckoning from the last fix with odometer speed and compass
/// heading as they come. A magnetic heading is made true with the last fix's magnetic
/// variation when the receiver gives one; otherwise it is used as it is (nothing learned).
/// Before any heading arrives it steers by the fix's course; without speed inputs it uses the
/// fix's speed.
#[derive(Debug, Clone, Copy, Default)]
pub struct PaperDr {
    base: Base,
    east_m: f64,
    north_m: f64,
    t_pos_s: f64,
    /// `(t_s, true heading degrees)` of the last heading input.
    heading: Option<(f64, f64)>,
}

impl PaperDr {
    /// The paper's dead reckoning with the default uncertainty assumptions.
    pub fn new() -> Self {
        Self::default()
    }
    /// With explicit assumptions.
    pub fn with_config(cfg: BaselineConfig) -> Self {
        Self {
            base: Base::new(cfg),
            ..Self::default()
        }
    }

    fn speed_heading(&self, a: &Anchor) -> (f64, f64) {
        let v = match self.base.speed {
            Some((_, v)) => v,
            None => a.speed_mps,
        };
        let h = match self.heading {
            Some((_, h)) => h,
            None => a.course_deg.unwrap_or(0.0),
        };
        (v, h)
    }

    /// Position at `t_s`, advanced from the last integration at the held speed and heading.
    fn position_at(&self, a: &Anchor, t_s: f64) -> (f64, f64) {
        let dt = (t_s - self.t_pos_s).clamp(0.0, self.base.cfg.max_hold_s);
        let (v, h) = self.speed_heading(a);
        let hr = h.to_radians();
        (
            self.east_m + v * dt * sin(hr),
            self.north_m + v * dt * cos(hr),
        )
    }

    fn advance(&mut self, t_s: f64) {
        if let Some(a) = self.base.anchor {
            let (e, n) = self.position_at(&a, t_s);
            self.east_m = e;
            self.north_m = n;
            self.t_pos_s = t_s;
        }
    }
}

impl Navigator for PaperDr {
    fn name(&self) -> &'static str {
        "paper"
    }

    fn counters(&self) -> Counters {
        self.base.counters
    }

    fn push(&mut self, input: &Input) -> Outcome {
        self.base.hear(input);
        match input {
            Input::Fix(f) => match self.base.take_fix(f) {
                Ok(()) => {
                    self.east_m = 0.0;
                    self.north_m = 0.0;
                    self.t_pos_s = f.t_s;
                    Outcome::Accepted
                }
                Err(r) => Outcome::Rejected(r),
            },
            Input::Speed { t_s, mps } => {
                if self.base.admit(*t_s).is_ok() && valid_speed(*mps) {
                    self.advance(*t_s);
                }
                self.base.take_speed(*t_s, *mps)
            }
            Input::Heading(h) => {
                if let Err(r) = self.base.admit(h.t_s) {
                    return reject(&mut self.base.counters.heading, r);
                }
                if !h.heading.deg().is_finite() || h.flags.heading_undefined {
                    return reject(&mut self.base.counters.heading, Rejection::Invalid);
                }
                self.advance(h.t_s);
                let var = if h.heading.is_true() {
                    0.0
                } else {
                    self.base.anchor.and_then(|a| a.mag_var_deg).unwrap_or(0.0)
                };
                self.heading = Some((h.t_s, wrap_deg_360(h.heading.deg() + var)));
                self.base.t_s = h.t_s;
                sat_inc(&mut self.base.counters.heading.accepted);
                Outcome::Accepted
            }
            Input::YawRate { .. } | Input::Accel(_) => Outcome::Ignored,
        }
    }

    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        let (a, t) = self.base.at(t_s)?;
        let (e, n) = self.position_at(&a, t);
        let (v, h) = self.speed_heading(&a);
        let c = &self.base.cfg;
        let s = self.base.dist_at(&a, t);
        let hs = c.paper_heading_sigma_deg.to_radians();
        let k2 = hs * hs + c.paper_speed_scale_sigma * c.paper_speed_scale_sigma;
        let r95 = K95 * sqrt(a.sigma_m * a.sigma_m + s * s * k2);
        self.base
            .estimate(&a, t, e, n, h, c.paper_heading_sigma_deg, v, r95)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_drive::{LAT, LON, drive_east, en_of, fix, heading};
    use super::*;
    use crate::compass::{CompassFlags, Heading, MagneticHeading};
    use crate::filter::{HeadingObs, Mode};
    use crate::geodesy::horizontal_distance_m;
    use crate::gnss::GnssFix;

    #[test]
    fn nothing_before_the_first_fix() {
        assert!(PaperDr::new().estimate(0.0).is_none());
    }

    #[test]
    fn paper_follows_speed_and_compass_with_a_known_drift() {
        // A 2° compass error over 600 m: cross-track error 600·sin 2° = 20.9 m, d/S = 3.49 %.
        let mut p = PaperDr::new();
        drive_east(&mut p, 92.0);
        let e = p.estimate(60.0).unwrap();
        let (x, y) = en_of(&e);
        assert!((x - 600.0 * 2f64.to_radians().cos()).abs() < 0.2, "{x}");
        assert!((y + 600.0 * 2f64.to_radians().sin()).abs() < 0.2, "{y}");
        let r_expect =
            K95 * (4.0 + 600f64.powi(2) * (3f64.to_radians().powi(2) + 0.03f64.powi(2))).sqrt();
        assert!((e.radius95_m - r_expect).abs() < 0.5);
        assert!(e.radius95_m > y.abs());
        // A fix puts it back.
        p.push(&fix(60.05, 10.0, 90.0));
        let e = p.estimate(60.05).unwrap();
        assert!(horizontal_distance_m(LAT, LON, e.lat_deg, e.lon_deg) < 1e-6);
        assert_eq!(e.mode, Mode::Gnss);
    }

    #[test]
    fn paper_makes_magnetic_headings_true_with_the_fix_variation() {
        let mut p = PaperDr::new();
        let mut f = GnssFix::new(0.0, LAT, LON);
        f.mag_var_deg = Some(4.0);
        p.push(&Input::Fix(f));
        p.push(&Input::Heading(HeadingObs {
            t_s: 0.0,
            heading: Heading::Magnetic(MagneticHeading::from_deg(86.0)),
            sigma_deg: 1.0,
            flags: CompassFlags::default(),
        }));
        p.push(&Input::Speed {
            t_s: 0.0,
            mps: 10.0,
        });
        p.push(&Input::Speed {
            t_s: 1.0,
            mps: 10.0,
        });
        let (x, y) = en_of(&p.estimate(1.0).unwrap());
        assert!((x - 10.0).abs() < 1e-3 && y.abs() < 1e-3, "{x} {y}");
    }

    #[test]
    fn bad_inputs_are_rejected_and_change_nothing() {
        let mut p = PaperDr::new();
        drive_east(&mut p, 90.0);
        let before = p.estimate(60.0).unwrap();
        let mut bad = GnssFix::new(60.0, f64::NAN, LON);
        bad.sigma_m = Some(1.0);
        assert_eq!(
            p.push(&Input::Fix(bad)),
            Outcome::Rejected(Rejection::Invalid)
        );
        assert_eq!(
            p.push(&Input::Speed {
                t_s: 60.0,
                mps: f64::INFINITY
            }),
            Outcome::Rejected(Rejection::Invalid)
        );
        assert_eq!(
            p.push(&heading(10.0, 0.0)),
            Outcome::Rejected(Rejection::Stale)
        );
        let mut dr = GnssFix::new(60.0, LAT, LON);
        dr.kind = crate::gnss::FixKind::Dr;
        assert_eq!(
            p.push(&Input::Fix(dr)),
            Outcome::Rejected(Rejection::NotGnss)
        );
        let after = p.estimate(60.0).unwrap();
        assert_eq!(before.lat_deg, after.lat_deg);
        assert_eq!(before.lon_deg, after.lon_deg);
        assert!(p.estimate(f64::NAN).is_none());
    }

    #[test]
    fn inputs_stopping_hold_for_a_bounded_time() {
        let mut p = PaperDr::new();
        drive_east(&mut p, 90.0);
        let a = en_of(&p.estimate(60.0).unwrap());
        let b = en_of(&p.estimate(600.0).unwrap());
        // Held speed and heading for at most max_hold_s = 2 s: 20 m more, not 5 km.
        assert!((b.0 - a.0 - 20.0).abs() < 0.01, "{a:?} {b:?}");
    }
}
