//! What every baseline shares: the last accepted fix, the time, the distance driven since
//! the fix, the counters, and the checks every input passes.

use super::{BaselineConfig, K95};
use crate::angle::wrap_deg_360;
use crate::filter::{Counters, Estimate, Input, Mode, Outcome, Rejection, SourceCounters};
use crate::geodesy::{Geodetic, LocalFrame};
use crate::gnss::GnssFix;

/// Fastest speed input the baselines take, m/s; beyond it a reading is invalid.
const MAX_SPEED_MPS: f64 = 100.0;

/// A baseline that only takes fixes and speeds (`hold`, `cv`): its constructors and its
/// [`Navigator`](crate::filter::Navigator) around the [`Base`] in its field `base`; the type
/// gives the rest as `fn extrapolate(&self, t_s: f64) -> Option<Estimate>`.
macro_rules! fix_and_speed_baseline {
    ($ty:ident, $name:literal) => {
        impl $ty {
            #[doc = concat!("`", $name, "` with the default assumptions.")]
            pub fn new() -> Self {
                Self::default()
            }
            /// With explicit assumptions.
            pub fn with_config(cfg: BaselineConfig) -> Self {
                Self {
                    base: Base::new(cfg),
                }
            }
        }

        impl Navigator for $ty {
            fn name(&self) -> &'static str {
                $name
            }

            fn counters(&self) -> Counters {
                self.base.counters
            }

            fn push(&mut self, input: &Input) -> Outcome {
                self.base.hear(input);
                self.base.take_fix_or_speed(input)
            }

            fn estimate(&self, t_s: f64) -> Option<Estimate> {
                self.extrapolate(t_s)
            }
        }
    };
}
pub(super) use fix_and_speed_baseline;

/// The last accepted fix.
#[derive(Debug, Clone, Copy)]
pub(super) struct Anchor {
    pub(super) frame: LocalFrame,
    pub(super) t_s: f64,
    pub(super) sigma_m: f64,
    pub(super) speed_mps: f64,
    pub(super) course_deg: Option<f64>,
    pub(super) mag_var_deg: Option<f64>,
}

/// What every baseline keeps: time, the anchor, distance since it, counters.
#[derive(Debug, Clone, Copy)]
pub(super) struct Base {
    pub(super) cfg: BaselineConfig,
    pub(super) t_s: f64,
    pub(super) anchor: Option<Anchor>,
    dist_m: f64,
    /// `(t_s, m/s)` of the last speed input.
    pub(super) speed: Option<(f64, f64)>,
    /// The latest time of any input with a finite time, used or not (for the horizon).
    heard_t_s: f64,
    pub(super) counters: Counters,
}

impl Default for Base {
    fn default() -> Self {
        Self::new(BaselineConfig::default())
    }
}

/// Counts one more, saturating.
pub(super) fn sat_inc(x: &mut u64) {
    *x = x.saturating_add(1);
}

/// Counts a rejection of a source and returns it.
pub(super) fn reject(c: &mut SourceCounters, r: Rejection) -> Outcome {
    sat_inc(&mut c.rejected);
    Outcome::Rejected(r)
}

/// Whether a speed input is usable: finite and at most [`MAX_SPEED_MPS`] either way.
pub(super) fn valid_speed(mps: f64) -> bool {
    mps.is_finite() && mps.abs() <= MAX_SPEED_MPS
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
    pub(super) fn new(cfg: BaselineConfig) -> Self {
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
    pub(super) fn hear(&mut self, input: &Input) {
        let t = input.t_s();
        if t.is_finite() && t > self.heard_t_s {
            self.heard_t_s = t;
        }
    }

    /// What every `estimate(t_s)` starts from: the anchor and the time to estimate at (not
    /// before the latest input taken); `None` before the first fix, for a time that is not
    /// finite, and beyond the horizon (more than `dr_horizon_s` after the last input).
    pub(super) fn at(&self, t_s: f64) -> Option<(Anchor, f64)> {
        let a = self.anchor?;
        if !t_s.is_finite() || t_s - self.heard_t_s.max(self.t_s) > self.cfg.dr_horizon_s {
            return None;
        }
        Some((a, t_s.max(self.t_s)))
    }

    /// Time check shared by every input: finite and not older than the state.
    pub(super) fn admit(&mut self, t_s: f64) -> Result<(), Rejection> {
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
    pub(super) fn take_fix_or_speed(&mut self, input: &Input) -> Outcome {
        match input {
            Input::Fix(f) => match self.take_fix(f) {
                Ok(()) => Outcome::Accepted,
                Err(r) => Outcome::Rejected(r),
            },
            Input::Speed { t_s, mps } => self.take_speed(*t_s, *mps),
            Input::YawRate { .. } | Input::Heading(_) | Input::Accel(_) => Outcome::Ignored,
        }
    }

    pub(super) fn take_speed(&mut self, t_s: f64, mps: f64) -> Outcome {
        if let Err(r) = self.admit(t_s) {
            return reject(&mut self.counters.speed, r);
        }
        if !valid_speed(mps) {
            return reject(&mut self.counters.speed, Rejection::Invalid);
        }
        self.dist_m += self.held_dist(t_s);
        self.speed = Some((t_s, mps));
        self.t_s = t_s;
        sat_inc(&mut self.counters.speed.accepted);
        Outcome::Accepted
    }

    pub(super) fn take_fix(&mut self, f: &GnssFix) -> Result<(), Rejection> {
        let verdict = if let Err(r) = self.admit(f.t_s) {
            Err(r)
        } else if !valid_fix(f) {
            Err(Rejection::Invalid)
        } else if !f.kind.is_gnss_position() {
            Err(Rejection::NotGnss)
        } else {
            Ok(())
        };
        if let Err(r) = verdict {
            sat_inc(&mut self.counters.gnss.rejected);
            return Err(r);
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
    pub(super) fn dist_at(&self, a: &Anchor, t_s: f64) -> f64 {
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

    /// The estimate at `t_s` from a position `(east_m, north_m)` off the anchor, with its
    /// heading, speed and 95 % radius; `None` unless every reported quantity is finite.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn estimate(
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
