//! The fusion navigator: an extended Kalman filter ([`ekf`](super::ekf)) over speed, yaw rate,
//! compass heading and GNSS, with the policies that decide what it fuses, one concern a file
//! (as PX4's EKF splits its `*_control` files):
//!
//! - `acquisition.rs`: the chain of fixes that starts the filter, and reacquisition after an
//!   outage;
//! - `gnss.rs`: a fix's position, speed and course, once the filter runs;
//! - `disagreement.rs`: GNSS that disagrees persistently, a course that contradicts the
//!   heading, and the resets they end in;
//! - `heading_bootstrap.rs`: where the heading and its bias come from when nothing holds them
//!   (a course, the track of the fixes, course/compass pairs);
//! - `motion_batch.rs`: speed and yaw-rate samples fused as one mean per window;
//! - `compass_screen.rs`: which compass readings are fused, and with what sigma;
//! - `demotion.rs`: aiding streams that disagree with GNSS over a window, ignored until they
//!   agree again;
//! - `dynamics.rs`: stops (the zero-rate pseudo-measurement) and acceleration;
//! - `accel_speed.rs`: without a speed sensor, the accelerometer's change of speed and its
//!   stops (zero-velocity updates);
//! - `step.rs`: one step of the initialised filter, and the rollback of a rejected input;
//! - `gates.rs`, `chain.rs`, `track.rs`, `mode.rs`: the policy's building blocks.
//!
//! Model and Jacobians: `docs/filter.md`.

mod accel_speed;
mod acquisition;
pub(crate) mod chain;
mod compass_screen;
mod demotion;
mod disagreement;
pub(crate) mod dynamics;
pub(crate) mod gates;
mod gnss;
mod gnss_only;
mod heading_bootstrap;
pub(crate) mod mode;
pub(crate) mod motion_batch;
mod smoothing;
mod step;
pub(crate) mod track;

pub use disagreement::{ResetEvent, ResetReason};

use super::ekf::predict::ProcessNoise;
use super::ekf::radius95::radius95_m;
use super::ekf::state::{self, A, BG, DB, DC, DD, DE, E, K, NO, PSI, SG, State, V};
use super::settings::{FusionSettings, SettingsError};
use super::{Counters, Estimate, Input, Navigator, Outcome, Rejection, SourceCounters};
use crate::angle::{wrap_deg_360, wrap_rad_pi};
use crate::geodesy::LocalFrame;
use crate::math::sqrt;
use chain::Chain;
use core::f64::consts::PI;
use disagreement::ResetLog;
use dynamics::StopDetector;
use gates::Gates;
use heading_bootstrap::{CircularMean, CompassSample};
use step::Core;
use track::Track;

/// Yaw rate beyond which a reading is invalid, rad/s (about 570 °/s).
const MAX_YAW_RATE_RAD_S: f64 = 10.0;
/// A source counts as present when it has been heard within this time, s.
const SOURCE_RECENT_S: f64 = 2.0;

/// What the filter has learned about its sensors, each with its sigma.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Learned {
    /// Speed scale factor: measured speed = scale × true speed.
    pub speed_scale: f64,
    /// Its sigma.
    pub speed_scale_sigma: f64,
    /// Heading bias, degrees: true heading = compass heading + bias + deviation (mounting yaw,
    /// plus declination for a magnetic compass). `(-180, 180]`.
    pub heading_bias_deg: f64,
    /// Its sigma, degrees.
    pub heading_bias_sigma_deg: f64,
    /// Whether the heading bias has been started (from course pairs or the settings).
    pub heading_bias_known: bool,
    /// Compass deviation, degrees: Smith's B, C, D, E (deviation = B sin ψ + C cos ψ +
    /// D sin 2ψ + E cos 2ψ).
    pub deviation_deg: [f64; 4],
    /// Gyro bias, rad/s.
    pub gyro_bias_rad_s: f64,
    /// Its sigma, rad/s.
    pub gyro_bias_sigma_rad_s: f64,
    /// Gyro scale error (gyro = (1 + error) × true rate + bias).
    pub gyro_scale_error: f64,
    /// Its sigma.
    pub gyro_scale_error_sigma: f64,
}

/// The fusion navigator (`--method fusion`).
///
/// ```
/// use deadreckon::filter::{Fusion, FusionSettings, Input, Navigator};
/// use deadreckon::gnss::GnssFix;
/// let mut nav = Fusion::new(FusionSettings::default()).expect("the defaults are valid");
/// for i in 0..10 {
///     let t = i as f64;
///     nav.push(&Input::Speed { t_s: t, mps: 10.0 });
///     let mut fix = GnssFix::new(t, 48.137 + 9e-5 * t, 11.575); // 10 m/s north
///     fix.speed_mps = Some(10.0);
///     fix.course_deg = Some(0.0);
///     nav.push(&Input::Fix(fix)); // Accepted, Rejected(why) or Ignored
/// }
/// // lat, lon, heading, speed, sigmas, radius95_m, mode, since_fix_s, dist_since_fix_m, counters
/// let est = nav.estimate(10.0).expect("initialised");
/// assert_eq!(est.mode.as_str(), "gnss");
/// let learned = nav.learned().expect("initialised"); // speed scale, heading bias, gyro bias
/// assert!((learned.speed_scale - 1.0).abs() < 0.05);
/// ```
#[derive(Debug, Clone)]
pub struct Fusion {
    settings: FusionSettings,
    /// Process noise with a yaw-rate gyro present.
    q: ProcessNoise,
    /// Process noise without one (a steadier turn rate).
    q_free: ProcessNoise,
    /// How the vehicle turns and accelerates, from the fixes ([`gnss_only`]).
    spread: gnss_only::DrivingSpread,
    gates: Gates,
    frame: Option<LocalFrame>,
    core: Option<Core>,
    heading_known: bool,
    bias_known: bool,
    bias_mean: CircularMean,
    counters: Counters,
    /// Latest time seen (for staleness before initialisation).
    last_t_s: Option<f64>,
    last_fix_t_s: Option<f64>,
    last_fix_seen_t_s: Option<f64>,
    last_heading_t_s: Option<f64>,
    last_compass: Option<CompassSample>,
    last_gyro_t_s: Option<f64>,
    last_speed_t_s: Option<f64>,
    last_speed_mps: Option<f64>,
    stop: StopDetector,
    course_conflicts: u32,
    /// Speed at the last accepted fix, m/s (for the latency term of the reported radius).
    speed_at_fix_mps: f64,
    /// Chain of fixes towards initialisation or reacquisition.
    acquire: Chain,
    /// Geodetic anchor of the acquisition chain before initialisation.
    acquire_anchor: Option<LocalFrame>,
    /// Chain of rejected fixes (persistent disagreement).
    disagree: Chain,
    /// First and last fixes of `disagree`, for the heading from their displacement.
    disagree_track: Track,
    /// Fixes (fused or gated) while the heading is unknown, for a heading from their track.
    track: Track,
    /// The last resets.
    reset_log: ResetLog,
    /// Whether a smoother records the run ([`Fusion::track_for_smoothing`]).
    smoothing: bool,
    /// Which aiding streams disagree with GNSS and are ignored.
    demotion: demotion::Demotion,
    /// The accelerometer's bias and stops, for the speed without a speed sensor.
    accel_speed: accel_speed::AccelSpeed,
}

impl Fusion {
    /// A filter with `settings`.
    ///
    /// # Errors
    /// The first setting out of range.
    pub fn new(settings: FusionSettings) -> Result<Self, SettingsError> {
        settings.validate()?;
        let d2r = PI / 180.0;

        let q = ProcessNoise {
            accel: sq(settings.accel_sigma_mps2),
            // With a gyro, yaw-acceleration noise enters at each gyro sample (`push_yaw`).
            yaw_accel: 0.0,
            yaw_accel_into_heading: false,
            heading: 0.0,
            position: sq(settings.position_rw_m_per_sqrt_s),
            speed_scale: sq(settings.speed_scale_rw_per_sqrt_s),
            heading_bias: sq(settings.heading_bias_rw_deg_per_sqrt_s * d2r),
            deviation: sq(settings.deviation_rw_deg_per_sqrt_s * d2r),
            gyro_bias: sq(settings.gyro_bias_rw_rad_s_per_sqrt_s),
            gyro_scale: sq(settings.gyro_scale_rw_per_sqrt_s),
            yaw_rate_tau_s: f64::INFINITY,
        };
        let q_free = ProcessNoise {
            yaw_accel: sq(settings.yaw_accel_sigma_no_gyro_rad_s2),
            yaw_accel_into_heading: true,
            heading: sq(settings.heading_rw_no_gyro_deg_per_sqrt_s * d2r),
            ..q
        };
        Ok(Self {
            gates: Gates::new(settings.gate_probability),
            settings,
            q_free,
            spread: gnss_only::DrivingSpread::default(),
            q,
            frame: None,
            core: None,
            heading_known: false,
            bias_known: settings.heading_bias_init_deg.is_some(),
            bias_mean: CircularMean::default(),
            counters: Counters::default(),
            last_t_s: None,
            last_fix_t_s: None,
            last_fix_seen_t_s: None,
            last_heading_t_s: None,
            last_compass: None,
            last_gyro_t_s: None,
            last_speed_t_s: None,
            last_speed_mps: None,
            stop: StopDetector::default(),
            course_conflicts: 0,
            speed_at_fix_mps: 0.0,
            acquire: Chain::default(),
            acquire_anchor: None,
            disagree: Chain::default(),
            disagree_track: Track::default(),
            track: Track::default(),
            reset_log: ResetLog::default(),
            smoothing: false,
            demotion: demotion::Demotion::default(),
            accel_speed: accel_speed::AccelSpeed::default(),
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &FusionSettings {
        &self.settings
    }

    /// The filter's state and covariance (`None` before initialisation). Indices:
    /// `state`.
    pub fn state(&self) -> Option<&State> {
        self.core.as_ref().map(|c| &c.state)
    }

    /// The local frame (`None` before initialisation).
    pub fn frame(&self) -> Option<&LocalFrame> {
        self.frame.as_ref()
    }

    /// The last resets, oldest first, and how many there have been in all.
    pub fn resets(&self) -> (impl Iterator<Item = ResetEvent> + '_, u64) {
        self.reset_log.iter()
    }

    /// What the filter has learned (speed scale, heading bias and deviation, gyro bias and
    /// scale) with sigmas; `None` before initialisation.
    pub fn learned(&self) -> Option<Learned> {
        let core = self.core.as_ref()?;
        // The single samples still waiting count, as their steps would have.
        let fused = (!core.lone.is_empty())
            .then(|| {
                let mut c = *core;
                self.fuse_lone(&mut c).ok().map(|_| c)
            })
            .flatten();
        let st = &fused.as_ref().unwrap_or(core).state;
        let sd = |i: usize| sqrt(st.p[(i, i)].max(0.0));
        let r2d = 180.0 / PI;
        Some(Learned {
            speed_scale: st.x[K],
            speed_scale_sigma: sd(K),
            heading_bias_deg: wrap_rad_pi(st.x[A]) * r2d,
            heading_bias_sigma_deg: sd(A) * r2d,
            heading_bias_known: self.bias_known,
            deviation_deg: [
                st.x[DB] * r2d,
                st.x[DC] * r2d,
                st.x[DD] * r2d,
                st.x[DE] * r2d,
            ],
            gyro_bias_rad_s: st.x[BG],
            gyro_bias_sigma_rad_s: sd(BG),
            gyro_scale_error: st.x[SG],
            gyro_scale_error_sigma: sd(SG),
        })
    }

    /// Counts `outcome` under its source and returns it.
    fn count(&mut self, which: Source, outcome: Outcome) -> Outcome {
        let c: &mut SourceCounters = match which {
            Source::Gnss => &mut self.counters.gnss,
            Source::Heading => &mut self.counters.heading,
            Source::Speed => &mut self.counters.speed,
            Source::YawRate => &mut self.counters.yaw_rate,
            Source::Accel => &mut self.counters.accel,
        };
        match outcome {
            Outcome::Accepted => c.accepted = c.accepted.saturating_add(1),
            Outcome::Rejected(_) => c.rejected = c.rejected.saturating_add(1),
            Outcome::Ignored => {}
        }
        outcome
    }

    /// The counters with each stream's demotion.
    fn counters_now(&self) -> Counters {
        let mut c = self.counters;
        self.demotion.annotate(&mut c);
        c
    }

    /// The time estimates are extrapolated from: the last input's (or the state's, if later).
    fn input_t_s(&self) -> Option<f64> {
        let state_t = self.core.as_ref().map(|c| c.state.t_s);
        match (self.last_t_s, state_t) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }

    /// Whether a speed sensor (the only one that observes the sign of the speed) counts as
    /// present at `now`.
    fn speed_sensor_recent(&self, now: f64) -> bool {
        Self::recent(self.last_speed_t_s, now)
    }

    /// Whether the accelerometer carries the speed at `now` (no speed sensor, and it is
    /// heard with its bias known: `accel_speed`).
    fn accel_carries_speed(&self, now: f64) -> bool {
        !self.speed_sensor_recent(now)
            && Self::recent(self.accel_speed.heard_t_s, now)
            && self.accel_speed.bias_known()
    }

    /// Whether a source last heard at `t` counts as present at `now`.
    fn recent(t: Option<f64>, now: f64) -> bool {
        t.is_some_and(|t| now - t <= SOURCE_RECENT_S)
    }
}

/// Where an input came from, for its counters.
#[derive(Debug, Clone, Copy)]
enum Source {
    Gnss,
    Heading,
    Speed,
    YawRate,
    Accel,
}

/// Whether an input's values are finite and in range (a sigma may be NaN: unknown).
fn finite_input(input: &Input) -> bool {
    match input {
        Input::Speed { t_s, mps } => t_s.is_finite() && mps.is_finite(),
        Input::YawRate { t_s, rad_s } => {
            t_s.is_finite() && rad_s.is_finite() && rad_s.abs() <= MAX_YAW_RATE_RAD_S
        }
        Input::Heading(h) => {
            h.t_s.is_finite()
                && h.heading.deg().is_finite()
                && (h.sigma_deg.is_finite() || h.sigma_deg.is_nan())
        }
        Input::Accel(a) => a.t_s.is_finite() && a.forward_mps2.is_finite(),
        Input::Fix(f) => {
            f.t_s.is_finite()
                && f.lat_deg.is_finite()
                && f.lon_deg.is_finite()
                && f.lat_deg.abs() <= 90.0
                && f.lon_deg.abs() <= 180.0
        }
    }
}

impl Navigator for Fusion {
    fn name(&self) -> &'static str {
        "fusion"
    }

    fn counters(&self) -> Counters {
        self.counters_now()
    }

    fn learned(&self) -> Option<Learned> {
        Fusion::learned(self)
    }

    fn push(&mut self, input: &Input) -> Outcome {
        let source = match input {
            Input::Speed { .. } => Source::Speed,
            Input::YawRate { .. } => Source::YawRate,
            Input::Heading(_) => Source::Heading,
            Input::Fix(_) => Source::Gnss,
            Input::Accel(_) => Source::Accel,
        };
        if !finite_input(input) {
            return self.count(source, Outcome::Rejected(Rejection::Invalid));
        }
        if let Input::Speed { mps, .. } = input {
            if mps.abs() > self.settings.max_speed_mps {
                return self.count(source, Outcome::Rejected(Rejection::Invalid));
            }
        }
        if let Input::Fix(f) = input {
            if !f.kind.is_gnss_position() {
                return self.count(source, Outcome::Rejected(Rejection::NotGnss));
            }
        }
        let t_in = input.t_s();
        let now = match (&self.core, self.last_t_s) {
            (Some(c), _) => c.state.t_s,
            (None, Some(t)) => t,
            (None, None) => t_in,
        };
        if t_in < now - self.settings.reorder_tolerance_s {
            return self.count(source, Outcome::Rejected(Rejection::Stale));
        }
        let t = t_in.max(now);
        self.last_t_s = Some(t);
        match self.demotion.observe(input, &self.settings) {
            demotion::Verdict::Use => {}
            demotion::Verdict::Ignore => {
                return self.count(source, Outcome::Rejected(Rejection::Demoted));
            }
            demotion::Verdict::Wait => {
                if let Input::Heading(h) = input {
                    // Kept for the heading bias's start, as a reading before it is known.
                    self.remember_compass(h, t);
                }
                return self.count(source, Outcome::Ignored);
            }
        }

        if self.core.is_none() {
            return self.push_uninitialised(input, t, source);
        }
        if let Input::Accel(a) = input {
            if self.push_accel(a, t) != Outcome::Accepted {
                return self.count(source, Outcome::Ignored);
            }
            // Its own step: a stop's zero-velocity update, or the state brought up to it.
        }
        if let Input::Heading(h) = input {
            if let Some(outcome) = self.screen_heading(h, t) {
                return self.count(source, outcome);
            }
        }
        if let Some(outcome) = self.take_motion(input, t, source) {
            return outcome;
        }
        self.step(Some(input), t, source)
    }

    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        let core = self.core_at(t_s)?;
        let latency_var = sq(self.speed_at_fix_mps * self.settings.gnss_latency_sigma_s);
        self.describe(
            &core.state,
            latency_var,
            self.heading_known,
            core.dist_since_fix_m,
        )
    }
}

impl Fusion {
    /// The filter's state predicted to `t_s` (the waiting motion samples fused), as the
    /// estimate at `t_s` sees it; `None` before initialisation or past the horizon.
    fn core_at(&self, t_s: f64) -> Option<Core> {
        let saved = self.core?;
        if self
            .input_t_s()
            .is_some_and(|t0| t_s - t0 > self.settings.dr_horizon_s)
        {
            // Beyond the horizon nothing is known: no estimate until the next input.
            return None;
        }
        let mut core = saved;
        // The waiting speed and yaw-rate samples count, as they will when fused.
        if !core.lone.is_empty() {
            let mut fused = core;
            if self.fuse_lone(&mut fused).is_ok() {
                core = fused;
            }
        }
        let mut fused = core;
        if !core.batch.is_empty() && self.fuse_batch(&mut fused, &core.batch).is_ok() {
            core = fused;
        }
        if t_s.is_finite() {
            self.predict_to(&mut core, t_s);
        }
        Some(core)
    }

    /// The estimate a state `st` gives: `latency_var` (m², per axis) the fixes' unknown
    /// latency adds to the position's variance, `heading_known` whether the heading is,
    /// `dist_since_fix_m` driven since the last fix.
    fn describe(
        &self,
        st: &State,
        latency_var: f64,
        heading_known: bool,
        dist_since_fix_m: f64,
    ) -> Option<Estimate> {
        let frame = self.frame.as_ref()?;
        if !state::all_finite(&st.x) || !state::all_finite(&st.p) {
            return None;
        }
        let (lat, lon) = frame.en_to_lat_lon(st.x[E], st.x[NO]);
        let p = &st.p;
        // Fixes with an unknown latency place the track behind or ahead of the truth by the
        // speed at the fix × latency sigma: a bias the filter cannot see in its own covariance,
        // added to the reported uncertainty (per axis, as its direction is the fix's).
        let (ee, nn) = (p[(E, E)] + latency_var, p[(NO, NO)] + latency_var);
        let mut r95 = radius95_m(ee, p[(E, NO)], nn);
        if !heading_known {
            // Without a heading the vehicle may be anywhere it could have driven to.
            r95 = r95.max(dist_since_fix_m);
        }
        let since = self.last_fix_t_s.map_or(0.0, |t| (st.t_s - t).max(0.0));
        let est = Estimate {
            t_s: st.t_s,
            lat_deg: lat,
            lon_deg: lon,
            heading_deg: wrap_deg_360(st.x[PSI].to_degrees()),
            heading_sigma_deg: sqrt(p[(PSI, PSI)].max(0.0)).to_degrees(),
            speed_mps: st.x[V],
            sigma_e_m: sqrt(ee.max(0.0)),
            sigma_n_m: sqrt(nn.max(0.0)),
            radius95_m: r95,
            mode: mode::mode(since, r95, &self.settings),
            since_fix_s: since,
            dist_since_fix_m,
            counters: self.counters_now(),
        };
        let finite = [
            est.lat_deg,
            est.lon_deg,
            est.heading_deg,
            est.heading_sigma_deg,
            est.speed_mps,
            est.sigma_e_m,
            est.sigma_n_m,
            est.radius95_m,
            est.since_fix_s,
            est.dist_since_fix_m,
        ]
        .iter()
        .all(|v| v.is_finite());
        finite.then_some(est)
    }
}

#[inline]
fn sq(x: f64) -> f64 {
    x * x
}
