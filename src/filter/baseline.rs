//! The baselines the fusion filter is measured against, taking the same [`Input`]s:
//!
//! - [`Hold`] (`hold`): the last accepted fix, as if the vehicle had stopped.
//! - [`ConstantVelocity`] (`cv`): from the last fix, straight on at its GNSS speed and course.
//! - [`PaperDr`] (`paper`): AN-203's plain dead reckoning — from the last fix,
//!   `position += speed × (sin ψ, cos ψ) × dt` with the compass heading ψ and the odometer
//!   speed as they come, nothing learned (no speed scale, no heading bias, no gating).
//!
//! None of them gates a fix: every valid GNSS position is taken as it is. Each reports an
//! [`Estimate`] whose `radius95_m` grows with what the method cannot know:
//!
//! - `hold`: `r95 = 2.45·σ_fix + S`, with `S` the distance driven since the fix from the
//!   speed inputs: the vehicle cannot be farther than the path it drove, so this bounds the
//!   error. Without speed inputs `S` is extrapolated from the fix's speed, plus `½·a·τ²`
//!   for an acceleration up to `hold_accel_mps2` since then.
//! - `cv`: `r95 = 2.45·√(σ_fix² + σ_a² + σ_c²)` with along-track `σ_a = ½·a_σ·τ²` (unknown
//!   acceleration `a_σ`) and cross-track `σ_c = v·τ·√(σ_ψ0² + q_ψ·τ)` (the course wanders as a
//!   random walk of density `q_ψ` once the road bends); capped by the path bound
//!   `2.45·σ_fix + v·τ + S` when the distance `S` is known.
//! - `paper`: `r95 = 2.45·√(σ_fix² + S²·(σ_ψ² + σ_k²))`: a residual compass error `σ_ψ`
//!   (deviation left after calibration, tilt under acceleration) and an odometer scale error
//!   `σ_k`, both systematic, so the error grows in proportion to the distance `S`.
//!
//! `2.45 = √χ²₂(0.95)`. The constants are in [`BaselineConfig`]. The baselines never allocate
//! and build without `std`.

use super::{Counters, Estimate, Input, Mode, Navigator, Outcome, Rejection};
use crate::angle::wrap_deg_360;
use crate::geodesy::{Geodetic, LocalFrame};
use crate::gnss::GnssFix;
use crate::math::{cos, sin, sqrt};

/// `√χ²₂(0.95)`: the 95 % radius of a circular Gaussian in units of its per-axis sigma.
pub const K95: f64 = 2.447_746_830_680_816;

/// The assumptions behind the baselines' uncertainty, and their mode thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineConfig {
    /// Per-axis sigma assumed for a fix that reports none, m.
    pub default_fix_sigma_m: f64,
    /// Mode turns from `gnss` to `dr` this long after the last accepted fix, s.
    pub dr_after_s: f64,
    /// Mode turns `degraded` once `radius95_m` exceeds this, m.
    pub degraded_radius95_m: f64,
    /// Longest time a speed or heading is held when inputs stop coming, s.
    pub max_hold_s: f64,
    /// `hold` without speed inputs: the largest sustained acceleration allowed for, m/s².
    pub hold_accel_mps2: f64,
    /// `cv`: sigma of the unknown sustained acceleration, m/s².
    pub cv_accel_sigma_mps2: f64,
    /// `cv`: course random-walk density, rad²/s (how fast roads bend away from a line).
    pub cv_course_walk_rad2_per_s: f64,
    /// `cv`: course sigma at the fix, degrees.
    pub cv_course_sigma_deg: f64,
    /// `paper`: residual systematic compass error, degrees.
    pub paper_heading_sigma_deg: f64,
    /// `paper`: odometer scale error, as a fraction.
    pub paper_speed_scale_sigma: f64,
    /// Dead-reckoning horizon: `estimate(t)` returns `None` when `t` is more than this past
    /// the last input, s (as [`FusionSettings::dr_horizon_s`](super::FusionSettings)).
    pub dr_horizon_s: f64,
}

impl Default for BaselineConfig {
    fn default() -> Self {
        Self {
            default_fix_sigma_m: 5.0,
            dr_after_s: 2.5,
            degraded_radius95_m: 150.0,
            max_hold_s: 2.0,
            hold_accel_mps2: 0.5,
            cv_accel_sigma_mps2: 0.4,
            cv_course_walk_rad2_per_s: 0.003,
            cv_course_sigma_deg: 2.0,
            paper_heading_sigma_deg: 3.0,
            paper_speed_scale_sigma: 0.03,
            dr_horizon_s: 600.0,
        }
    }
}

/// The last accepted fix.
#[derive(Debug, Clone, Copy)]
struct Anchor {
    frame: LocalFrame,
    t_s: f64,
    sigma_m: f64,
    speed_mps: f64,
    course_deg: Option<f64>,
    mag_var_deg: Option<f64>,
}

/// What every baseline keeps: time, the anchor, distance since it, counters.
#[derive(Debug, Clone, Copy)]
struct Base {
    cfg: BaselineConfig,
    t_s: f64,
    anchor: Option<Anchor>,
    dist_m: f64,
    speed: Option<(f64, f64)>, // (t_s, m/s) of the last speed input
    /// The latest time of any input with a finite time, used or not (for the horizon).
    heard_t_s: f64,
    counters: Counters,
}

fn sat_inc(x: &mut u64) {
    *x = x.saturating_add(1);
}

fn valid_fix(f: &GnssFix) -> bool {
    f.t_s.is_finite()
        && f.lat_deg.is_finite()
        && f.lon_deg.is_finite()
        && f.lat_deg.abs() <= 90.0
        && f.lon_deg.abs() <= 180.0
        && f.sigma_m.is_none_or(|s| s.is_finite() && s > 0.0)
        && f.speed_mps.is_none_or(|s| s.is_finite() && s >= 0.0)
        && f.course_deg.is_none_or(|c| c.is_finite())
}

impl Base {
    fn new(cfg: BaselineConfig) -> Self {
        Self {
            cfg,
            t_s: f64::NEG_INFINITY,
            anchor: None,
            dist_m: 0.0,
            speed: None,
            heard_t_s: f64::NEG_INFINITY,
            counters: Counters::default(),
        }
    }

    /// Notes an input's time (any input: the log is still running).
    fn hear(&mut self, input: &Input) {
        let t = input.t_s();
        if t.is_finite() && t > self.heard_t_s {
            self.heard_t_s = t;
        }
    }

    /// Whether `t_s` is beyond the horizon: more than `dr_horizon_s` after the last input.
    fn beyond_horizon(&self, t_s: f64) -> bool {
        t_s - self.heard_t_s.max(self.t_s) > self.cfg.dr_horizon_s
    }

    /// Time check shared by every input: finite and not older than the state.
    fn admit(&mut self, t_s: f64) -> Result<(), Rejection> {
        if !t_s.is_finite() {
            return Err(Rejection::Invalid);
        }
        if t_s < self.t_s {
            return Err(Rejection::Stale);
        }
        Ok(())
    }

    /// Distance driven from the last speed input to `t_s` at the held speed.
    fn held_dist(&self, t_s: f64) -> f64 {
        match self.speed {
            Some((ts, v)) => v.abs() * (t_s - ts).clamp(0.0, self.cfg.max_hold_s),
            None => 0.0,
        }
    }

    /// What `hold` and `cv` do with an input: fixes move the anchor; speed only measures
    /// the distance for the radius bound; yaw rate and heading are not used.
    fn take_fix_or_speed(&mut self, input: &Input) -> Outcome {
        match input {
            Input::Fix(f) => match self.take_fix(f) {
                Ok(()) => Outcome::Accepted,
                Err(r) => Outcome::Rejected(r),
            },
            Input::Speed { t_s, mps } => self.take_speed(*t_s, *mps),
            Input::YawRate { .. } | Input::Heading(_) => Outcome::Ignored,
        }
    }

    fn take_speed(&mut self, t_s: f64, mps: f64) -> Outcome {
        if let Err(r) = self.admit(t_s) {
            sat_inc(&mut self.counters.speed.rejected);
            return Outcome::Rejected(r);
        }
        if !mps.is_finite() || mps.abs() > 100.0 {
            sat_inc(&mut self.counters.speed.rejected);
            return Outcome::Rejected(Rejection::Invalid);
        }
        self.dist_m += self.held_dist(t_s);
        self.speed = Some((t_s, mps));
        self.t_s = t_s;
        sat_inc(&mut self.counters.speed.accepted);
        Outcome::Accepted
    }

    fn take_fix(&mut self, f: &GnssFix) -> Result<(), Rejection> {
        if let Err(r) = self.admit(f.t_s) {
            sat_inc(&mut self.counters.gnss.rejected);
            return Err(r);
        }
        if !valid_fix(f) {
            sat_inc(&mut self.counters.gnss.rejected);
            return Err(Rejection::Invalid);
        }
        if !f.kind.is_gnss_position() {
            sat_inc(&mut self.counters.gnss.rejected);
            return Err(Rejection::NotGnss);
        }
        if let Some((_, v)) = self.speed {
            // Distance since the fix: the held speed counts from the fix on.
            self.speed = Some((f.t_s, v));
        }
        self.anchor = Some(Anchor {
            frame: LocalFrame::new(Geodetic {
                lat_deg: f.lat_deg,
                lon_deg: f.lon_deg,
                height_m: 0.0,
            }),
            t_s: f.t_s,
            sigma_m: f.sigma_m.unwrap_or(self.cfg.default_fix_sigma_m),
            speed_mps: f.speed_mps.unwrap_or(0.0),
            course_deg: f.course_deg.map(wrap_deg_360),
            mag_var_deg: f.mag_var_deg.filter(|m| m.is_finite()),
        });
        self.dist_m = 0.0;
        self.t_s = f.t_s;
        sat_inc(&mut self.counters.gnss.accepted);
        Ok(())
    }

    /// Distance since the fix at `t_s`: from speed inputs, else at the fix's speed.
    fn dist_at(&self, a: &Anchor, t_s: f64) -> f64 {
        if self.speed.is_some() {
            self.dist_m + self.held_dist(t_s)
        } else {
            a.speed_mps * (t_s - a.t_s).max(0.0)
        }
    }

    fn mode(&self, since_s: f64, r95: f64) -> Mode {
        if since_s <= self.cfg.dr_after_s {
            Mode::Gnss
        } else if r95 > self.cfg.degraded_radius95_m {
            Mode::Degraded
        } else {
            Mode::Dr
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn estimate(
        &self,
        a: &Anchor,
        t_s: f64,
        east_m: f64,
        north_m: f64,
        heading_deg: f64,
        heading_sigma_deg: f64,
        speed_mps: f64,
        r95: f64,
    ) -> Option<Estimate> {
        let (lat, lon) = a.frame.en_to_lat_lon(east_m, north_m);
        let since = (t_s - a.t_s).max(0.0);
        let out = Estimate {
            t_s,
            lat_deg: lat,
            lon_deg: lon,
            heading_deg: wrap_deg_360(heading_deg),
            heading_sigma_deg,
            speed_mps,
            sigma_e_m: r95 / K95,
            sigma_n_m: r95 / K95,
            radius95_m: r95,
            mode: self.mode(since, r95),
            since_fix_s: since,
            dist_since_fix_m: self.dist_at(a, t_s),
            counters: self.counters,
        };
        let finite = out.lat_deg.is_finite()
            && out.lon_deg.is_finite()
            && out.heading_deg.is_finite()
            && out.radius95_m.is_finite()
            && out.speed_mps.is_finite()
            && out.dist_since_fix_m.is_finite();
        finite.then_some(out)
    }
}

/// `hold`: the last accepted fix.
#[derive(Debug, Clone, Copy)]
pub struct Hold {
    base: Base,
}

impl Hold {
    /// A hold-last-fix baseline with the default assumptions.
    pub fn new() -> Self {
        Self::with_config(BaselineConfig::default())
    }
    /// With explicit assumptions.
    pub fn with_config(cfg: BaselineConfig) -> Self {
        Self {
            base: Base::new(cfg),
        }
    }
}

impl Default for Hold {
    fn default() -> Self {
        Self::new()
    }
}

impl Navigator for Hold {
    fn name(&self) -> &'static str {
        "hold"
    }

    fn counters(&self) -> Counters {
        self.base.counters
    }

    fn push(&mut self, input: &Input) -> Outcome {
        self.base.hear(input);
        self.base.take_fix_or_speed(input)
    }

    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        let a = self.base.anchor?;
        if !t_s.is_finite() || self.base.beyond_horizon(t_s) {
            return None;
        }
        let t = t_s.max(self.base.t_s);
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
            103.9,
            0.0,
            r95,
        )
    }
}

/// `cv`: constant velocity from the last fix's GNSS speed and course.
#[derive(Debug, Clone, Copy)]
pub struct ConstantVelocity {
    base: Base,
}

impl ConstantVelocity {
    /// A constant-velocity baseline with the default assumptions.
    pub fn new() -> Self {
        Self::with_config(BaselineConfig::default())
    }
    /// With explicit assumptions.
    pub fn with_config(cfg: BaselineConfig) -> Self {
        Self {
            base: Base::new(cfg),
        }
    }
}

impl Default for ConstantVelocity {
    fn default() -> Self {
        Self::new()
    }
}

impl Navigator for ConstantVelocity {
    fn name(&self) -> &'static str {
        "cv"
    }

    fn counters(&self) -> Counters {
        self.base.counters
    }

    fn push(&mut self, input: &Input) -> Outcome {
        self.base.hear(input);
        self.base.take_fix_or_speed(input)
    }

    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        let a = self.base.anchor?;
        if !t_s.is_finite() || self.base.beyond_horizon(t_s) {
            return None;
        }
        let t = t_s.max(self.base.t_s);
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

/// `paper`: AN-203's plain dead reckoning from the last fix with odometer speed and compass
/// heading as they come. A magnetic heading is made true with the last fix's magnetic
/// variation when the receiver gives one; otherwise it is used as it is (nothing learned).
/// Before any heading arrives it steers by the fix's course; without speed inputs it uses the
/// fix's speed.
#[derive(Debug, Clone, Copy)]
pub struct PaperDr {
    base: Base,
    east_m: f64,
    north_m: f64,
    t_pos_s: f64,
    heading: Option<(f64, f64)>, // (t_s, true heading degrees)
}

impl PaperDr {
    /// The paper's dead reckoning with the default uncertainty assumptions.
    pub fn new() -> Self {
        Self::with_config(BaselineConfig::default())
    }
    /// With explicit assumptions.
    pub fn with_config(cfg: BaselineConfig) -> Self {
        Self {
            base: Base::new(cfg),
            east_m: 0.0,
            north_m: 0.0,
            t_pos_s: 0.0,
            heading: None,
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

impl Default for PaperDr {
    fn default() -> Self {
        Self::new()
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
                if self.base.admit(*t_s).is_ok() && mps.is_finite() && mps.abs() <= 100.0 {
                    self.advance(*t_s);
                }
                self.base.take_speed(*t_s, *mps)
            }
            Input::Heading(h) => {
                if let Err(r) = self.base.admit(h.t_s) {
                    sat_inc(&mut self.base.counters.heading.rejected);
                    return Outcome::Rejected(r);
                }
                if !h.heading_deg.is_finite() || h.flags.heading_undefined {
                    sat_inc(&mut self.base.counters.heading.rejected);
                    return Outcome::Rejected(Rejection::Invalid);
                }
                self.advance(h.t_s);
                let var = if h.is_true {
                    0.0
                } else {
                    self.base.anchor.and_then(|a| a.mag_var_deg).unwrap_or(0.0)
                };
                self.heading = Some((h.t_s, wrap_deg_360(h.heading_deg + var)));
                self.base.t_s = h.t_s;
                sat_inc(&mut self.base.counters.heading.accepted);
                Outcome::Accepted
            }
            Input::YawRate { .. } => Outcome::Ignored,
        }
    }

    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        let a = self.base.anchor?;
        if !t_s.is_finite() || self.base.beyond_horizon(t_s) {
            return None;
        }
        let t = t_s.max(self.base.t_s);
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
    use super::*;
    use crate::compass::CompassFlags;
    use crate::filter::HeadingObs;
    use crate::geodesy::horizontal_distance_m;

    const LAT: f64 = 48.0;
    const LON: f64 = 11.0;

    fn fix(t: f64, speed: f64, course: f64) -> Input {
        let mut f = GnssFix::new(t, LAT, LON);
        f.sigma_m = Some(2.0);
        f.speed_mps = Some(speed);
        f.course_deg = Some(course);
        Input::Fix(f)
    }

    fn heading(t: f64, deg: f64) -> Input {
        Input::Heading(HeadingObs {
            t_s: t,
            heading_deg: deg,
            is_true: true,
            sigma_deg: 1.0,
            flags: CompassFlags::default(),
        })
    }

    fn en_of(e: &Estimate) -> (f64, f64) {
        LocalFrame::new(Geodetic {
            lat_deg: LAT,
            lon_deg: LON,
            height_m: 0.0,
        })
        .lat_lon_to_en(e.lat_deg, e.lon_deg)
    }

    /// Drive east at 10 m/s for 60 s with speed and heading at 10 Hz.
    fn drive_east(nav: &mut dyn Navigator, heading_deg: f64) {
        assert_eq!(nav.push(&fix(0.0, 10.0, 90.0)), Outcome::Accepted);
        for k in 1..=600 {
            let t = k as f64 * 0.1;
            nav.push(&Input::Speed { t_s: t, mps: 10.0 });
            nav.push(&heading(t, heading_deg));
        }
    }

    #[test]
    fn nothing_before_the_first_fix() {
        assert!(Hold::new().estimate(0.0).is_none());
        assert!(ConstantVelocity::new().estimate(0.0).is_none());
        assert!(PaperDr::new().estimate(0.0).is_none());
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
            heading_deg: 86.0,
            is_true: false,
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
