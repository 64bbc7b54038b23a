//! The fusion navigator: an extended Kalman filter over speed, yaw rate, compass heading and
//! GNSS, with the policies that decide what it fuses. Model and Jacobians: `docs/filter.md`.

use super::ekf::predict::{self, ProcessNoise};
use super::ekf::radius95::radius95_m;
use super::ekf::state::{
    self, A, BG, DB, DC, DD, DE, E, K, Matrix, NO, PSI, SG, State, V, Vector, W,
};
use super::ekf::update::{self, Linearised, UpdateError};
use super::ekf::{update_gnss, update_heading, update_speed, update_yaw};
use super::heading_start::{self, Track, TrackHeading, TrackPoint};
use super::motion_batch::MotionBatch;
use super::policy::{self, AccelTracker, Chain, CircularMean, Gates, StopDetector};
use super::settings::{FusionSettings, SettingsError};
use super::{Counters, Estimate, HeadingObs, Input, Navigator, Outcome, Rejection, SourceCounters};
use crate::angle::{wrap_deg_360, wrap_rad_pi};
use crate::geodesy::{Geodetic, LocalFrame};
use crate::gnss::GnssFix;
use crate::math::{hypot, sqrt};
use core::f64::consts::PI;

/// Prediction steps of at most `max_predict_step_s` at the start of a gap (at the default
/// 0.2 s, the first 200 s: every ordinary gap is predicted in full steps).
const FINE_STEPS: u32 = 1000;
/// Most steps for the rest of a longer gap (equal steps), so that one prediction costs at most
/// `FINE_STEPS + COARSE_STEPS` steps whatever the gap.
const COARSE_STEPS: u32 = 200;
/// Fixes needed in a consistent chain to initialise or to reacquire after an outage.
const CHAIN_FIXES: u32 = 2;
/// Longest gap between gyro samples over which the turn rate's variance grows, s.
const MAX_GYRO_GAP_S: f64 = 2.0;
/// Consecutive course rejections that end in a heading reset.
const COURSE_CONFLICTS_FOR_RESET: u32 = 3;
/// Reset events kept.
const EVENT_LOG: usize = 8;
/// Yaw rate beyond which a reading is invalid, rad/s (about 570 °/s).
const MAX_YAW_RATE_RAD_S: f64 = 10.0;
/// Sigma of the zero-rate pseudo-measurement while stopped, rad/s.
const ZERO_RATE_SIGMA_RAD_S: f64 = 0.003;
/// The zero-rate pseudo-measurement is skipped while the turn-rate estimate exceeds this, rad/s.
const ZERO_RATE_MAX_RAD_S: f64 = 0.03;
/// Interval between zero-rate pseudo-measurements while stopped, s.
const ZERO_RATE_INTERVAL_S: f64 = 0.1;
/// A compass reading is paired with a course for the bias start when this close in time, s.
const PAIR_WINDOW_S: f64 = 0.5;
/// Course/compass pairs for the bias start are taken below this horizontal acceleration, m/s².
const STEADY_ACCEL_MPS2: f64 = 0.5;
/// A source counts as present when it has been heard within this time, s.
const SOURCE_RECENT_S: f64 = 2.0;
/// Initial yaw-rate sigma, rad/s.
const INIT_YAW_RATE_SIGMA_RAD_S: f64 = 0.3;
/// Initial speed sigma when nothing measured it, m/s.
const INIT_SPEED_SIGMA_MPS: f64 = 10.0;
/// Beyond this heading sigma the heading counts as lost, rad (60°).
const HEADING_LOST_SIGMA_RAD: f64 = PI / 3.0;
/// A heading from the track this far from the filter's means the heading was wrong (and what
/// the filter learned through it is suspect), rad (45°).
const WRONG_HEADING_RAD: f64 = PI / 4.0;
/// Longest gap between fixes of a track for the heading, s.
const TRACK_MAX_GAP_S: f64 = 5.0;
/// Heading sigma while the heading is unknown, rad.
const UNKNOWN_HEADING_SIGMA_RAD: f64 = PI;

/// Why the filter reset its position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetReason {
    /// GNSS disagreed with the estimate, consistently, for `reset_after_s`.
    PersistentDisagreement,
    /// GNSS course disagreed with the heading for several fixes in a row; the heading (or the
    /// direction of travel) was taken from the course.
    CourseDisagreement,
    /// The state stopped being finite or positive definite (defence in depth).
    Numerical,
    /// GNSS positions that disagreed persistently (or a heading that was unknown) moved in a
    /// direction the heading contradicted: the heading (and, without a speed sensor, the
    /// direction of travel) was taken from their displacement. `jump_m` is 0 (a position reset
    /// logged beside it carries the jump).
    HeadingFromTrack,
}

/// One logged reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResetEvent {
    /// Time, s.
    pub t_s: f64,
    /// Why.
    pub reason: ResetReason,
    /// How far the position jumped, m.
    pub jump_m: f64,
}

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
    /// Gyro bias, degrees/s.
    pub gyro_bias_dps: f64,
    /// Its sigma, degrees/s.
    pub gyro_bias_sigma_dps: f64,
    /// Gyro scale error (gyro = (1 + error) × true rate + bias).
    pub gyro_scale_error: f64,
    /// Its sigma.
    pub gyro_scale_error_sigma: f64,
}

/// The last compass reading, for pairing with a course.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CompassSample {
    t_s: f64,
    heading_rad: f64,
}

/// The parts of the filter a rejected input must leave unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Core {
    state: State,
    dist_since_fix_m: f64,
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
    /// Latest gyro sample fused (the end of the last yaw-rate batch).
    last_gyro_fused_t_s: Option<f64>,
    /// Speed and yaw-rate samples waiting to be fused.
    batch: MotionBatch,
    last_speed_t_s: Option<f64>,
    last_zero_rate_t_s: Option<f64>,
    last_speed_mps: Option<f64>,
    stop: StopDetector,
    course_conflicts: u32,
    /// Speed at the last accepted fix, m/s (for the latency term of the reported radius).
    speed_at_fix_mps: f64,
    accel: AccelTracker,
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
    events: [Option<ResetEvent>; EVENT_LOG],
    event_count: u64,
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
            gyro_bias: sq(settings.gyro_bias_rw_dps_per_sqrt_s * d2r),
            gyro_scale: sq(settings.gyro_scale_rw_per_sqrt_s),
        };
        Ok(Self {
            gates: Gates::new(settings.gate_probability),
            settings,
            q_free: ProcessNoise {
                yaw_accel: sq(settings.yaw_accel_sigma_no_gyro_rads2),
                yaw_accel_into_heading: true,
                heading: sq(settings.heading_rw_no_gyro_deg_per_sqrt_s * d2r),
                ..q
            },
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
            last_gyro_fused_t_s: None,
            batch: MotionBatch::default(),
            last_speed_t_s: None,
            last_zero_rate_t_s: None,
            last_speed_mps: None,
            stop: StopDetector::default(),
            course_conflicts: 0,
            speed_at_fix_mps: 0.0,
            accel: AccelTracker::default(),
            acquire: Chain::default(),
            acquire_anchor: None,
            disagree: Chain::default(),
            disagree_track: Track::default(),
            track: Track::default(),
            events: [None; EVENT_LOG],
            event_count: 0,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &FusionSettings {
        &self.settings
    }

    /// The filter's state and covariance (`None` before initialisation). Indices:
    /// [`state`].
    pub fn state(&self) -> Option<&State> {
        self.core.as_ref().map(|c| &c.state)
    }

    /// The local frame (`None` before initialisation).
    pub fn frame(&self) -> Option<&LocalFrame> {
        self.frame.as_ref()
    }

    /// The last resets, oldest first, and how many there have been in all.
    pub fn resets(&self) -> (impl Iterator<Item = ResetEvent> + '_, u64) {
        let n = self.event_count;
        let start = n.saturating_sub(EVENT_LOG as u64);
        (
            (start..n).filter_map(move |i| self.events[(i % EVENT_LOG as u64) as usize]),
            n,
        )
    }

    /// What the filter has learned (speed scale, heading bias and deviation, gyro bias and
    /// scale) with sigmas; `None` before initialisation.
    pub fn learned(&self) -> Option<Learned> {
        let st = &self.core.as_ref()?.state;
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
            gyro_bias_dps: st.x[BG] * r2d,
            gyro_bias_sigma_dps: sd(BG) * r2d,
            gyro_scale_error: st.x[SG],
            gyro_scale_error_sigma: sd(SG),
        })
    }

    fn count(&mut self, which: Source, outcome: Outcome) -> Outcome {
        let c: &mut SourceCounters = match which {
            Source::Gnss => &mut self.counters.gnss,
            Source::Heading => &mut self.counters.heading,
            Source::Speed => &mut self.counters.speed,
            Source::YawRate => &mut self.counters.yaw_rate,
        };
        match outcome {
            Outcome::Accepted => c.accepted = c.accepted.saturating_add(1),
            Outcome::Rejected(_) => c.rejected = c.rejected.saturating_add(1),
            Outcome::Ignored => {}
        }
        outcome
    }

    /// Predicts `core` to `t_s` in equal steps of at most `max_predict_step_s`; a gap longer
    /// than [`FINE_STEPS`] such steps has its rest split into at most [`COARSE_STEPS`] equal
    /// steps, so the cost is bounded whatever the gap. `dt ≤ 0` does nothing.
    fn predict_to(&self, core: &mut Core, t_s: f64) {
        let gap = t_s - core.state.t_s;
        if !gap.is_finite() || gap <= 0.0 {
            return;
        }
        let q = if Self::recent(self.last_gyro_t_s, core.state.t_s) {
            &self.q
        } else {
            &self.q_free
        };
        for (n, dt) in step_plan(gap, self.settings.max_predict_step_s) {
            for _ in 0..n {
                core.dist_since_fix_m += core.state.x[V].abs() * dt;
                predict::predict(&mut core.state, dt, q);
            }
        }
        core.state.t_s = t_s;
    }

    /// The time estimates are extrapolated from: the last input's (or the state's, if later).
    fn input_t_s(&self) -> Option<f64> {
        let state_t = self.core.as_ref().map(|c| c.state.t_s);
        match (self.last_t_s, state_t) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }

    fn log_reset(&mut self, t_s: f64, reason: ResetReason, jump_m: f64) {
        let slot = (self.event_count % EVENT_LOG as u64) as usize;
        self.events[slot] = Some(ResetEvent {
            t_s,
            reason,
            jump_m,
        });
        self.event_count = self.event_count.saturating_add(1);
        self.counters.resets = self.counters.resets.saturating_add(1);
    }

    fn recent(t: Option<f64>, now: f64) -> bool {
        t.is_some_and(|t| now - t <= SOURCE_RECENT_S)
    }

    // ---------------------------------------------------------------- per-source handlers

    /// NIS of a speed sample at `t_s` against the state `st` (whose speed may have moved by
    /// the process noise since the state's time); `None` when it cannot be computed.
    fn speed_sample_nis(&self, st: &State, t_s: f64, mps: f64) -> Option<f64> {
        let ahead_s = (t_s - st.t_s).max(0.0) + self.settings.motion_window_s;
        let drift = sq(st.x[K]) * self.q.accel * ahead_s;
        update_speed::sample_nis(st, mps, sq(self.settings.speed_sigma_mps) + drift)
    }

    /// A speed or yaw-rate sample joins the batch (a speed sample after its own gate) and is
    /// counted. Returns its outcome, or `None` when the batch now spans the motion window and
    /// must be fused ([`Self::step`]); `None` too for any other input.
    fn take_motion(&mut self, input: &Input, t_s: f64, source: Source) -> Option<Outcome> {
        let st = &self.core.as_ref()?.state;
        let state_t_s = st.t_s;
        let since = |previous: Option<f64>| previous.map_or(f64::INFINITY, |p| t_s - p);
        match *input {
            Input::Speed { mps, .. } => {
                let interval_s = since(self.last_speed_t_s);
                let nis = self.speed_sample_nis(st, t_s, mps);
                self.last_speed_t_s = Some(t_s);
                self.last_speed_mps = Some(mps);
                self.stop.observe(t_s, mps, self.settings.stop_speed_mps);
                match nis {
                    Some(v) if v <= self.gates.one => self.batch.speed.add(t_s, mps),
                    Some(v) => {
                        let rejected = Outcome::Rejected(Rejection::Gate { nis: v });
                        return Some(self.count(source, rejected));
                    }
                    None => {
                        return Some(self.count(source, Outcome::Rejected(Rejection::Numerical)));
                    }
                }
                self.motion_taken(source, t_s, state_t_s, interval_s)
            }
            Input::YawRate { rad_s, .. } => {
                let interval_s = since(self.last_gyro_t_s);
                self.take_yaw(t_s, rad_s);
                self.motion_taken(source, t_s, state_t_s, interval_s)
            }
            Input::Heading(_) | Input::Fix(_) => None,
        }
    }

    /// A motion sample joined the batch `interval_s` after its stream's previous one: it is
    /// counted now (a batch that later fails moves its samples to rejected), and it waits
    /// unless the batch spans the motion window. A stream with fewer than about three
    /// samples per window gains little from a mean and loses their timing within it: such
    /// samples are fused one by one.
    fn motion_taken(
        &mut self,
        source: Source,
        t_s: f64,
        state_t_s: f64,
        interval_s: f64,
    ) -> Option<Outcome> {
        self.count(source, Outcome::Accepted);
        let window_s = self.settings.motion_window_s;
        let waits = t_s - state_t_s < window_s && interval_s < 0.4 * window_s;
        waits.then_some(Outcome::Accepted)
    }

    /// Before initialisation: only fixes (and the latest speed and compass) matter.
    fn push_uninitialised(&mut self, input: &Input, t: f64, source: Source) -> Outcome {
        let outcome = match input {
            Input::Fix(f) => {
                let mut f2 = f.clone();
                f2.t_s = t;
                self.acquire_initial(&f2)
            }
            Input::Speed { mps, .. } => {
                self.last_speed_mps = Some(*mps);
                self.last_speed_t_s = Some(t);
                Outcome::Ignored
            }
            Input::Heading(h) => {
                self.last_compass = Some(CompassSample {
                    t_s: t,
                    heading_rad: h.heading_deg.to_radians(),
                });
                Outcome::Ignored
            }
            Input::YawRate { .. } => {
                self.last_gyro_t_s = Some(t);
                Outcome::Ignored
            }
        };
        self.count(source, outcome)
    }

    /// One step of the initialised filter at `t`: the waiting speed and yaw-rate samples are
    /// fused, the state is predicted to `t`, the input (a fix, a heading, or the motion
    /// sample that closed the batch) is applied, and the result is checked. A rejected fix
    /// or heading changes nothing: the state as it was, the samples still waiting.
    fn step(&mut self, input: &Input, t: f64, source: Source) -> Outcome {
        let Some(saved) = self.core else {
            return Outcome::Ignored;
        };
        let motion = matches!(input, Input::Speed { .. } | Input::YawRate { .. });
        let mut core = saved;
        let mut waiting = (
            self.batch,
            self.accel,
            self.last_zero_rate_t_s,
            self.last_gyro_fused_t_s,
        );
        let mut batch_fused = self.flush_batch(&mut core, &saved);
        if batch_fused == Some(false) {
            // Rejected for good (counted): not to be restored.
            waiting.0.clear();
        }
        self.predict_to(&mut core, t);
        if core.state.p[(PSI, PSI)] > sq(HEADING_LOST_SIGMA_RAD) {
            // Dead reckoning without a heading sensor has lost the heading: a linearisation
            // about it means nothing any more. Start it afresh from the next course or compass.
            self.heading_known = false;
            forget_heading(&mut core.state);
        }
        let result = if !state::all_finite(&core.state.x) || !state::all_finite(&core.state.p) {
            // Defence in depth: never let a broken state out; fall back to the last good one.
            self.log_reset(t, ResetReason::Numerical, 0.0);
            Err(Rejection::Numerical)
        } else {
            match input {
                Input::Speed { .. } | Input::YawRate { .. } => Ok(Outcome::Accepted),
                Input::Heading(h) => {
                    let mut h2 = *h;
                    h2.t_s = t;
                    self.push_heading(&mut core, &h2)
                }
                Input::Fix(f) => {
                    let mut f2 = f.clone();
                    f2.t_s = t;
                    self.push_fix(&mut core, &f2).map(|_| Outcome::Accepted)
                }
            }
        };
        // One full check per step: finite, positive definite (Cholesky; symmetric by
        // construction).
        let result = match result {
            Ok(_) if !state::is_healthy_fast(&core.state) => Err(Rejection::Numerical),
            other => other,
        };
        let outcome = match result {
            Ok(o) => {
                self.core = Some(core);
                o
            }
            Err(r) => {
                // The state as it was, the samples still waiting; unless the batch itself
                // breaks the state (only a numerical failure can say so: then the batch is
                // fused again to find out), or the input was the batch's own last sample:
                // then the samples are rejected. A gated fix or heading costs no second fuse.
                let batch_breaks =
                    batch_fused == Some(true) && matches!(r, Rejection::Numerical) && {
                        let mut check = saved;
                        self.fuse_batch(&mut check, &waiting.0).is_err()
                            || !state::is_healthy_fast(&check.state)
                    };
                if batch_fused == Some(true) && (motion || batch_breaks) {
                    self.reject_batch(&waiting.0);
                    waiting.0.clear();
                    batch_fused = Some(false);
                }
                self.core = Some(saved);
                (
                    self.batch,
                    self.accel,
                    self.last_zero_rate_t_s,
                    self.last_gyro_fused_t_s,
                ) = waiting;
                Outcome::Rejected(r)
            }
        };
        if motion {
            // The sample was counted when it joined the batch and shares the batch's fate.
            return if batch_fused == Some(false) {
                Outcome::Rejected(Rejection::Numerical)
            } else {
                Outcome::Accepted
            };
        }
        self.count(source, outcome)
    }

    /// Takes a yaw-rate sample into the batch. Not gated: the turn-rate state is a random
    /// walk that a gyro must be free to pull through the steps of real driving (entering a
    /// turn); absurd rates were rejected as invalid already.
    fn take_yaw(&mut self, t_s: f64, rad_s: f64) {
        self.last_gyro_t_s = Some(t_s);
        self.batch.yaw.add(t_s, rad_s);
    }

    /// Fuses the means of `batch` into `core` at [`MotionBatch::fuse_at_s`] (the state's
    /// time for several samples, its own for one), before the prediction across the interval
    /// the samples cover (maths only: the caller does the bookkeeping).
    fn fuse_batch(&self, core: &mut Core, batch: &MotionBatch) -> Result<(), Rejection> {
        self.predict_to(core, batch.fuse_at_s(core.state.t_s));
        if let Some(mps) = batch.speed.mean() {
            let var = sq(self.settings.speed_sigma_mps) / f64::from(batch.speed.n);
            let m = update_speed::speed(&core.state.x, mps, var);
            // Each sample passed its own gate.
            apply(&mut core.state, &m, f64::INFINITY)?;
        }
        if let Some(rad_s) = batch.yaw.mean() {
            // With a gyro the turn rate is held through the prediction (no yaw-acceleration
            // noise there) and may have changed by the next samples: its variance grows here,
            // by the yaw-acceleration noise over the time since the previous samples, just
            // before their mean pulls it. Noise injected during the prediction instead would
            // leak into the heading.
            let since = self.last_gyro_fused_t_s.map_or(MAX_GYRO_GAP_S, |t| {
                (batch.yaw.last_t_s - t).clamp(0.0, MAX_GYRO_GAP_S)
            });
            core.state.p[(W, W)] += sq(self.settings.yaw_accel_sigma_rads2) * since;
            let sigma = self.settings.yaw_rate_sigma_dps * PI / 180.0;
            let var = sigma * sigma / f64::from(batch.yaw.n);
            let m = update_yaw::gyro(&core.state.x, rad_s, var);
            apply(&mut core.state, &m, f64::INFINITY)?;
        }
        Ok(())
    }

    /// Fuses the waiting samples into `core` (in place) and empties the batch, all or
    /// nothing: when an update fails (not finite, a variance not positive), `core` goes back
    /// to `before` and the samples count as rejected. `None` when nothing waited, else whether
    /// the batch was fused. The Cholesky test follows in [`Self::step`].
    fn flush_batch(&mut self, core: &mut Core, before: &Core) -> Option<bool> {
        if self.batch.is_empty() {
            return None;
        }
        let batch = self.batch;
        self.batch.clear();
        if self.fuse_batch(core, &batch).is_err() {
            *core = *before;
            self.reject_batch(&batch);
            return Some(false);
        }
        if batch.speed.n > 0 {
            let t = batch.speed.last_t_s;
            self.accel.observe(t, core.state.x[V]);
            if self.stop.is_stopped(t) {
                self.zero_rate(core, t);
            }
        }
        if batch.yaw.n > 0 {
            self.last_gyro_fused_t_s = Some(batch.yaw.last_t_s);
        }
        Some(true)
    }

    /// A batch that could not be fused: its samples move from accepted to rejected.
    fn reject_batch(&mut self, batch: &MotionBatch) {
        for (c, n) in [
            (&mut self.counters.speed, batch.speed.n),
            (&mut self.counters.yaw_rate, batch.yaw.n),
        ] {
            c.accepted = c.accepted.saturating_sub(u64::from(n));
            c.rejected = c.rejected.saturating_add(u64::from(n));
        }
    }

    /// While stopped, the vehicle does not turn: `ω = 0` (which also calibrates the gyro
    /// bias). Silently skipped when it fails its gate.
    fn zero_rate(&mut self, core: &mut Core, t_s: f64) {
        if self
            .last_zero_rate_t_s
            .is_some_and(|t| t_s - t < ZERO_RATE_INTERVAL_S)
        {
            return;
        }
        if core.state.x[W].abs() > ZERO_RATE_MAX_RAD_S {
            // The gyro says it turns: not stopped after all (creeping below the cut-off).
            return;
        }
        self.last_zero_rate_t_s = Some(t_s);
        let m = update_yaw::zero_rate(&core.state.x, ZERO_RATE_SIGMA_RAD_S * ZERO_RATE_SIGMA_RAD_S);
        let _ = apply(&mut core.state, &m, self.gates.one);
    }

    /// A compass reading is kept for the bias start, and decided on before any state is
    /// touched when it cannot be fused: `Ignored` while the heading bias is unknown,
    /// `Rejected` when its flags rule it out. `None` when it is to be fused.
    fn screen_heading(&mut self, obs: &HeadingObs, t_s: f64) -> Option<Outcome> {
        self.last_compass = Some(CompassSample {
            t_s,
            heading_rad: obs.heading_deg.to_radians(),
        });
        if !self.bias_known {
            // Waiting for course/compass pairs to start the bias.
            return Some(Outcome::Ignored);
        }
        policy::heading_sigma_deg(obs, &self.settings)
            .err()
            .map(Outcome::Rejected)
    }

    /// Fuses a compass reading that passed [`Self::screen_heading`].
    fn push_heading(&mut self, core: &mut Core, obs: &HeadingObs) -> Result<Outcome, Rejection> {
        let z = obs.heading_deg.to_radians();
        let sigma = policy::heading_sigma_deg(obs, &self.settings)?.to_radians();
        let a_h = self.horizontal_accel_mps2(core);
        let sigma = hypot(
            sigma,
            (self.settings.heading_sigma_per_accel_deg_per_mps2 * a_h).to_radians(),
        );
        let dt_prev = self.last_heading_t_s.map(|t| obs.t_s - t);
        let var =
            policy::correlated_var(sigma * sigma, dt_prev, self.settings.heading_correlation_s);
        if !self.heading_known {
            // Start the heading from the compass and the known bias.
            let psi = wrap_rad_pi(z + core.state.x[A]);
            let var_psi = var + core.state.p[(A, A)];
            set_heading(&mut core.state, psi, var_psi);
            self.heading_known = true;
            self.last_heading_t_s = Some(obs.t_s);
            return Ok(Outcome::Accepted);
        }
        let m = update_heading::heading(&core.state.x, z, var);
        let r_gate = nalgebra::SMatrix::<f64, 1, 1>::new(sigma * sigma);
        match update::apply_gated_with(&mut core.state, &m, &r_gate, self.gates.one) {
            Ok(_) => {}
            Err(UpdateError::Gate { nis }) => return Err(Rejection::Gate { nis }),
            Err(UpdateError::Numerical) => return Err(Rejection::Numerical),
        }
        self.last_heading_t_s = Some(obs.t_s);
        Ok(Outcome::Accepted)
    }

    /// Horizontal acceleration, m/s²: longitudinal from the speed estimate, lateral `v·ω`.
    fn horizontal_accel_mps2(&self, core: &Core) -> f64 {
        hypot(self.accel.accel_mps2, core.state.x[V] * core.state.x[W])
    }

    fn fix_sigma_and_en(&self, fix: &GnssFix) -> Option<(f64, f64, f64)> {
        let frame = self.frame.as_ref()?;
        let (e, n) = frame.lat_lon_to_en(fix.lat_deg, fix.lon_deg);
        (e.is_finite() && n.is_finite()).then(|| (e, n, policy::gnss_sigma_m(fix, &self.settings)))
    }

    /// Before initialisation: a chain of mutually consistent fixes starts the filter.
    fn acquire_initial(&mut self, fix: &GnssFix) -> Outcome {
        let sigma = policy::gnss_sigma_m(fix, &self.settings);
        let anchor = *self.acquire_anchor.get_or_insert_with(|| {
            LocalFrame::new(Geodetic {
                lat_deg: fix.lat_deg,
                lon_deg: fix.lon_deg,
                height_m: 0.0,
            })
        });
        let (e, n) = anchor.lat_lon_to_en(fix.lat_deg, fix.lon_deg);
        if !(e.is_finite() && n.is_finite()) {
            return Outcome::Rejected(Rejection::Invalid);
        }
        let v_bound = fix
            .speed_mps
            .filter(|v| v.is_finite())
            .map_or(self.settings.max_speed_mps, |v| v.abs() + 10.0)
            .min(self.settings.max_speed_mps);
        let prev = self.acquire;
        let len = self.acquire.offer(fix.t_s, e, n, sigma, v_bound, 10.0);
        if len == 1 {
            // A fresh chain: re-anchor it here.
            self.acquire_anchor = Some(LocalFrame::new(Geodetic {
                lat_deg: fix.lat_deg,
                lon_deg: fix.lon_deg,
                height_m: 0.0,
            }));
            self.acquire.off_e_m = 0.0;
            self.acquire.off_n_m = 0.0;
            return Outcome::Rejected(Rejection::Holdoff);
        }
        if len < CHAIN_FIXES {
            return Outcome::Rejected(Rejection::Holdoff);
        }
        // Initialise at this fix.
        let frame = LocalFrame::new(Geodetic {
            lat_deg: fix.lat_deg,
            lon_deg: fix.lon_deg,
            height_m: fix
                .alt_m
                .filter(|h| h.is_finite() && h.abs() < 1e4)
                .unwrap_or(0.0),
        });
        let s = &self.settings;
        let mut x = Vector::zeros();
        let mut p = Matrix::zeros();
        let d2r = PI / 180.0;
        x[K] = 1.0;
        p[(E, E)] = sigma * sigma;
        p[(NO, NO)] = sigma * sigma;
        p[(PSI, PSI)] = UNKNOWN_HEADING_SIGMA_RAD * UNKNOWN_HEADING_SIGMA_RAD;
        // Speed: GNSS, else the speed sensor, else unknown.
        let (v, v_sigma) = match (fix.speed_mps.filter(|v| v.is_finite()), self.last_speed_mps) {
            (Some(g), _) => (g.abs(), s.gnss_speed_sigma_mps),
            (None, Some(m)) => (m, s.speed_sigma_mps + m.abs() * s.init_speed_scale_sigma),
            (None, None) => (0.0, INIT_SPEED_SIGMA_MPS),
        };
        x[V] = v;
        p[(V, V)] = v_sigma * v_sigma;
        p[(W, W)] = INIT_YAW_RATE_SIGMA_RAD_S * INIT_YAW_RATE_SIGMA_RAD_S;
        p[(K, K)] = s.init_speed_scale_sigma * s.init_speed_scale_sigma;
        x[A] = s
            .heading_bias_init_deg
            .map_or(0.0, |b| wrap_rad_pi(b * d2r));
        p[(A, A)] = sq(s.init_heading_bias_sigma_deg * d2r);
        p[(BG, BG)] = sq(s.init_gyro_bias_sigma_dps * d2r);
        p[(SG, SG)] = s.init_gyro_scale_sigma * s.init_gyro_scale_sigma;
        for i in [DB, DC, DD, DE] {
            p[(i, i)] = sq(s.init_deviation_sigma_deg * d2r);
        }
        let mut st = State { t_s: fix.t_s, x, p };
        self.heading_known = false;
        // Heading from the course, else from the displacement along the chain.
        let course = fix
            .course_deg
            .filter(|c| c.is_finite())
            .zip(fix.speed_mps)
            .filter(|(_, sp)| sp.abs() >= s.course_min_speed_mps)
            .map(|(c, sp)| (c.to_radians(), s.gnss_speed_sigma_mps / sp.abs()));
        let disp = hypot(e - prev.off_e_m, n - prev.off_n_m);
        // The displacement between the two fixes only when it is long for their sigmas (13 m
        // between 11 m fixes says nothing); else the heading starts unknown and comes from the
        // track of the next fixes (`heading_from_unknown`), a course or a compass.
        let course = course.or_else(|| {
            (fix.t_s - prev.last_t_s <= 2.0)
                .then(|| {
                    heading_start::direction(
                        e - prev.off_e_m,
                        n - prev.off_n_m,
                        sigma,
                        prev.sigma_m,
                    )
                })
                .flatten()
        });
        if let Some((c, sc)) = course {
            let backwards = self.last_speed_mps.is_some_and(|m| m < 0.0);
            let psi = if backwards { wrap_rad_pi(c + PI) } else { c };
            set_heading(&mut st, psi, sq(sc.max(0.5 * d2r)));
            if fix.speed_mps.is_none() && self.last_speed_mps.is_none() {
                // Nothing measured the speed: the displacement's (a measured one is not
                // overridden: its sigma would then gate the speed sensor for good).
                let dt = (fix.t_s - prev.last_t_s).max(1e-3);
                st.x[V] = if backwards { -disp / dt } else { disp / dt };
            }
            self.heading_known = true;
        }
        if !st.is_healthy() {
            return Outcome::Rejected(Rejection::Numerical);
        }
        self.frame = Some(frame);
        self.core = Some(Core {
            state: st,
            dist_since_fix_m: 0.0,
        });
        self.last_fix_t_s = Some(fix.t_s);
        self.last_fix_seen_t_s = Some(fix.t_s);
        self.acquire.clear();
        self.acquire_anchor = None;
        self.track.clear();
        if !self.heading_known {
            self.track.start(TrackPoint {
                t_s: fix.t_s,
                e_m: 0.0,
                n_m: 0.0,
                sigma_m: sigma,
                psi_rad: st.x[PSI],
            });
        }
        Outcome::Accepted
    }

    fn push_fix(&mut self, core: &mut Core, fix: &GnssFix) -> Result<(), Rejection> {
        let Some((e, n, sigma)) = self.fix_sigma_and_en(fix) else {
            return Err(Rejection::Invalid);
        };
        let s = self.settings;
        let dt_prev = self.last_fix_seen_t_s.map(|t| fix.t_s - t);
        self.last_fix_seen_t_s = Some(fix.t_s);
        let var = policy::correlated_var(sigma * sigma, dt_prev, s.gnss_correlation_s);
        let mut m = update_gnss::position(&core.state.x, e, n, var, s.gnss_latency_s);
        // An unknown part of the latency is an along-track error of speed × latency sigma.
        let along = latency_cov(&core.state.x, s.gnss_latency_sigma_s);
        m.r += along;
        let (off_e, off_n) = (m.y[0], m.y[1]);
        let dist = hypot(off_e, off_n);
        let since_fix = self.last_fix_t_s.map_or(f64::INFINITY, |t| fix.t_s - t);
        let p = &core.state.p;
        let pred_sigma = sqrt(p[(E, E)].max(p[(NO, NO)]).max(0.0));
        let comb_sigma = hypot(sigma, pred_sigma);
        let mut verdict = if policy::implausible_motion(dist, since_fix, comb_sigma, &s) {
            Err(Rejection::ImplausibleMotion)
        } else if since_fix > s.gnss_timeout_s {
            // Reacquisition: the fix must agree with the one before it (both measured
            // against the dead-reckoned track) before it pulls the estimate.
            let drift = dr_drift_mps(&core.state);
            let len = self.acquire.offer(fix.t_s, off_e, off_n, sigma, drift, 5.0);
            if len < CHAIN_FIXES {
                Err(Rejection::Holdoff)
            } else {
                Ok(())
            }
        } else {
            Ok(())
        };
        if verdict.is_ok() {
            let r_gate = nalgebra::SMatrix::<f64, 2, 2>::identity() * (sigma * sigma) + along;
            verdict = match update::apply_gated_with(&mut core.state, &m, &r_gate, self.gates.two) {
                Ok(_) => Ok(()),
                Err(UpdateError::Gate { nis }) => Err(Rejection::Gate { nis }),
                Err(UpdateError::Numerical) => Err(Rejection::Numerical),
            };
        }
        match verdict {
            Ok(()) => {
                self.fix_taken(core, fix);
                self.heading_from_unknown(core, fix, (e, n, sigma), None);
                Ok(())
            }
            Err(Rejection::Holdoff) => {
                if self.heading_from_unknown(core, fix, (e, n, sigma), Some(dist)) {
                    return Ok(());
                }
                Err(Rejection::Holdoff)
            }
            Err(r) => {
                if r != Rejection::ImplausibleMotion
                    && self.heading_from_unknown(core, fix, (e, n, sigma), Some(dist))
                {
                    return Ok(());
                }
                // Persistent, self-consistent disagreement ends in a reset.
                let drift = dr_drift_mps(&core.state);
                let len = self
                    .disagree
                    .offer(fix.t_s, off_e, off_n, sigma, drift, 3.0);
                let point = TrackPoint {
                    t_s: fix.t_s,
                    e_m: e,
                    n_m: n,
                    sigma_m: sigma,
                    psi_rad: core.state.x[PSI],
                };
                if len == 1 {
                    self.disagree_track.start(point);
                } else {
                    self.disagree_track.extend(point, f64::INFINITY);
                }
                if self.disagree.duration_s() >= s.reset_after_s {
                    // The fixes that disagreed moved in some direction: when the heading is
                    // unknown, or contradicts it, the heading was wrong, not (only) the
                    // position.
                    if let Some(h) = self.disagree_track.heading() {
                        self.heading_from_track(core, &h, fix.t_s, true);
                    }
                    reset_position(&mut core.state, e, n, sigma * sigma);
                    self.log_reset(fix.t_s, ResetReason::PersistentDisagreement, dist);
                    self.track.clear();
                    self.fix_taken(core, fix);
                    return Ok(());
                }
                Err(r)
            }
        }
    }

    /// While the heading is unknown (no course, no compass), the fixes make a track, whether
    /// the filter accepted them or not (a filter driving the wrong way gates them); once it is
    /// long enough for their sigmas the heading starts from its direction. `rejected`: the
    /// fix was not fused (its distance from the prediction, m); then the position is reset to
    /// it as well, the fix counts as accepted and this returns true.
    fn heading_from_unknown(
        &mut self,
        core: &mut Core,
        fix: &GnssFix,
        (e, n, sigma): (f64, f64, f64),
        rejected: Option<f64>,
    ) -> bool {
        if self.heading_known {
            self.track.clear();
            return false;
        }
        self.track.extend(
            TrackPoint {
                t_s: fix.t_s,
                e_m: e,
                n_m: n,
                sigma_m: sigma,
                psi_rad: core.state.x[PSI],
            },
            TRACK_MAX_GAP_S,
        );
        let Some(h) = self.track.heading() else {
            return false;
        };
        self.track.clear();
        self.heading_from_track(core, &h, fix.t_s, rejected.is_some());
        let Some(dist) = rejected else {
            return false;
        };
        reset_position(&mut core.state, e, n, sigma * sigma);
        self.log_reset(fix.t_s, ResetReason::PersistentDisagreement, dist);
        self.fix_taken(core, fix);
        true
    }

    /// A fix was taken (fused, or the position reset to it): the chains start afresh, the
    /// outage clock restarts, and its course and speed are fused.
    fn fix_taken(&mut self, core: &mut Core, fix: &GnssFix) {
        self.disagree.clear();
        self.disagree_track.clear();
        self.acquire.clear();
        self.last_fix_t_s = Some(fix.t_s);
        self.speed_at_fix_mps = core.state.x[V].abs();
        core.dist_since_fix_m = 0.0;
        self.fuse_motion(core, fix);
    }

    /// Takes the heading from the direction of travel `h` of a track of fixes when the
    /// heading is unknown or contradicts it (beyond 3 sigma of both). Returns whether it did.
    /// Without a speed sensor the vehicle is taken to drive forward, unless a compass holds
    /// the heading and the track runs opposite to it: then it reverses.
    fn heading_from_track(
        &mut self,
        core: &mut Core,
        h: &TrackHeading,
        t_s: f64,
        log: bool,
    ) -> bool {
        let st = &mut core.state;
        let travel = if st.x[V] < 0.0 {
            wrap_rad_pi(st.x[PSI] + PI)
        } else {
            st.x[PSI]
        };
        let diff = wrap_rad_pi(h.travel_rad - travel);
        let sigma_psi = sqrt(st.p[(PSI, PSI)].max(0.0));
        if self.heading_known && diff.abs() <= 3.0 * hypot(h.sigma_rad, sigma_psi) {
            return false;
        }
        let speed_sensor = Self::recent(self.last_speed_t_s, t_s);
        let compass =
            self.heading_known && self.bias_known && Self::recent(self.last_heading_t_s, t_s);
        if compass && !speed_sensor && diff.abs() > 0.75 * PI {
            flip_speed(st);
        } else {
            if !speed_sensor && st.x[V] < 0.0 {
                flip_speed(st);
            }
            let psi = if st.x[V] < 0.0 {
                h.travel_rad + PI
            } else {
                h.travel_rad
            };
            let forward = st.x[V] >= 0.0;
            set_heading(st, psi, sq(h.sigma_rad));
            if !self.heading_known || diff.abs() > WRONG_HEADING_RAD {
                // What the positions taught the filter through a heading that was unknown or
                // wrong (speed, speed scale, gyro bias and scale) is suspect: back to the
                // priors, the speed from the sensor (or the track).
                let (v, v_sigma) = match self.last_speed_mps.filter(|_| speed_sensor) {
                    Some(m) => (
                        m,
                        self.settings.speed_sigma_mps
                            + m.abs() * self.settings.init_speed_scale_sigma,
                    ),
                    None => (
                        if forward { h.speed_mps } else { -h.speed_mps },
                        self.settings.gnss_speed_sigma_mps.max(0.2 * h.speed_mps),
                    ),
                };
                restart_motion(st, v, v_sigma, &self.settings);
            } else if !speed_sensor && st.x[V].abs() < 0.5 * h.speed_mps {
                // Speed unknown (nothing measured it): the track's.
                st.x[V] = if forward { h.speed_mps } else { -h.speed_mps };
            }
        }
        self.heading_known = true;
        self.course_conflicts = 0;
        if log {
            self.log_reset(t_s, ResetReason::HeadingFromTrack, 0.0);
        }
        true
    }

    /// Course and speed over ground from an accepted fix; heading and bias starts.
    fn fuse_motion(&mut self, core: &mut Core, fix: &GnssFix) {
        let s = self.settings;
        let d2r = PI / 180.0;
        let speed = fix.speed_mps.filter(|v| v.is_finite() && *v >= 0.0);
        if let Some(sp) = speed {
            let m = update_gnss::speed(&core.state.x, sp, sq(s.gnss_speed_sigma_mps));
            let _ = apply(&mut core.state, &m, self.gates.one);
            if sp < s.stop_speed_mps && !Self::recent(self.last_speed_t_s, fix.t_s) {
                self.zero_rate(core, fix.t_s);
            }
        }
        let Some((course, sp)) = fix
            .course_deg
            .filter(|c| c.is_finite())
            .zip(speed)
            .filter(|(_, sp)| *sp >= s.course_min_speed_mps)
        else {
            return;
        };
        let c = course * d2r;
        let sc = (s.gnss_speed_sigma_mps / sp).max(0.3 * d2r);
        // In a turn an uncertain latency is a heading error of turn rate × latency sigma.
        let var = sc * sc + sq(core.state.x[W] * s.gnss_latency_sigma_s);
        if !self.heading_known {
            let backwards = core.state.x[V] < 0.0;
            set_heading(
                &mut core.state,
                if backwards { wrap_rad_pi(c + PI) } else { c },
                var,
            );
            self.heading_known = true;
            self.course_conflicts = 0;
        } else {
            let m = update_gnss::course(&core.state.x, c, var, s.gnss_latency_s);
            let opposite = m.y[0].abs() > 0.75 * PI;
            let accepted = !opposite && apply(&mut core.state, &m, self.gates.one).is_ok();
            if accepted {
                self.course_conflicts = 0;
            } else {
                self.course_conflicts = self.course_conflicts.saturating_add(1);
            }
            if self.course_conflicts >= COURSE_CONFLICTS_FOR_RESET {
                // Course has disagreed with the heading for several fixes in a row: never
                // reject forever. Opposite with a heading sensor and no speed sensor: the
                // vehicle reverses. Otherwise the heading is wrong: take it from the course
                // (adjusted for the sign of a measured speed).
                let heading_sensor = Self::recent(self.last_gyro_t_s, fix.t_s)
                    || Self::recent(self.last_heading_t_s, fix.t_s);
                let speed_sensor = Self::recent(self.last_speed_t_s, fix.t_s);
                if opposite && heading_sensor && !speed_sensor {
                    flip_speed(&mut core.state);
                } else {
                    if !speed_sensor && core.state.x[V] < 0.0 {
                        flip_speed(&mut core.state);
                    }
                    let psi = if core.state.x[V] < 0.0 { c + PI } else { c };
                    set_heading(&mut core.state, psi, var);
                }
                self.log_reset(fix.t_s, ResetReason::CourseDisagreement, 0.0);
                self.course_conflicts = 0;
            }
        }
        // Without speed or heading sensors reverse cannot be told from a U-turn: forward.
        if core.state.x[V] < 0.0
            && !Self::recent(self.last_speed_t_s, fix.t_s)
            && !Self::recent(self.last_gyro_t_s, fix.t_s)
            && !Self::recent(self.last_heading_t_s, fix.t_s)
        {
            flip_speed(&mut core.state);
            core.state.x[PSI] = wrap_rad_pi(core.state.x[PSI] + PI);
        }
        // Heading bias start: circular mean of (course − compass).
        if !self.bias_known {
            let steady = self.horizontal_accel_mps2(core) < STEADY_ACCEL_MPS2
                && core.state.x[W].abs() < 0.05;
            if let Some(cs) = self
                .last_compass
                .filter(|cs| steady && (fix.t_s - cs.t_s).abs() <= PAIR_WINDOW_S)
            {
                let along = if core.state.x[V] < 0.0 { c + PI } else { c };
                self.bias_mean.add(wrap_rad_pi(along - cs.heading_rad));
                if self.bias_mean.count >= s.heading_bias_init_pairs {
                    if let Some((mean, _r)) = self.bias_mean.mean() {
                        let st = &mut core.state;
                        for i in 0..state::N {
                            st.p[(A, i)] = 0.0;
                            st.p[(i, A)] = 0.0;
                        }
                        st.x[A] = mean;
                        st.p[(A, A)] = sq(s.init_heading_bias_sigma_deg * d2r);
                        self.bias_known = true;
                    }
                }
            }
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Source {
    Gnss,
    Heading,
    Speed,
    YawRate,
}

/// Applies a linearised measurement with the policy's rejection mapping.
fn apply<const M: usize>(st: &mut State, m: &Linearised<M>, gate: f64) -> Result<(), Rejection> {
    match update::apply(st, m, gate) {
        Ok(_) => Ok(()),
        Err(UpdateError::Gate { nis }) => Err(Rejection::Gate { nis }),
        Err(UpdateError::Numerical) => Err(Rejection::Numerical),
    }
}

/// Sets the heading outright (start from a course or a compass): no correlation with the rest.
fn set_heading(st: &mut State, psi: f64, var: f64) {
    for i in 0..state::N {
        st.p[(PSI, i)] = 0.0;
        st.p[(i, PSI)] = 0.0;
    }
    st.x[PSI] = wrap_rad_pi(psi);
    st.p[(PSI, PSI)] = var;
}

/// Covariance of the along-track position error that an uncertain GNSS latency (sigma
/// `sigma_s`) causes at the current speed and heading, m².
fn latency_cov(x: &Vector, sigma_s: f64) -> nalgebra::SMatrix<f64, 2, 2> {
    let (s, c) = crate::math::sin_cos(x[PSI]);
    let d = x[V] * sigma_s;
    let var = d * d;
    nalgebra::SMatrix::<f64, 2, 2>::new(var * s * s, var * s * c, var * s * c, var * c * c)
}

/// How fast the offset between GNSS and the dead-reckoned track may change, m/s: cross-track
/// from the heading uncertainty, along-track from the speed uncertainty (3 sigma), plus slack.
fn dr_drift_mps(st: &State) -> f64 {
    let v = st.x[V].abs();
    let sigma_psi = sqrt(st.p[(PSI, PSI)].max(0.0)).min(PI);
    let sigma_v = sqrt(st.p[(V, V)].max(0.0));
    0.5 + 0.02 * v + 3.0 * (v * sigma_psi + sigma_v)
}

/// The heading is unknown: its variance capped at the "lost" level and its correlations
/// dropped; the turn rate back to zero with its initial uncertainty.
fn forget_heading(st: &mut State) {
    for i in 0..state::N {
        for r in [PSI, W] {
            st.p[(r, i)] = 0.0;
            st.p[(i, r)] = 0.0;
        }
    }
    st.p[(PSI, PSI)] = sq(HEADING_LOST_SIGMA_RAD);
    st.x[W] = 0.0;
    st.p[(W, W)] = sq(INIT_YAW_RATE_SIGMA_RAD_S);
}

/// The motion states back to their priors after a heading that was wrong: speed `v` with
/// sigma `v_sigma`, turn rate, speed scale, gyro bias and scale, with no correlations.
fn restart_motion(st: &mut State, v: f64, v_sigma: f64, s: &FusionSettings) {
    let d2r = PI / 180.0;
    for r in [V, W, K, BG, SG] {
        for i in 0..state::N {
            st.p[(r, i)] = 0.0;
            st.p[(i, r)] = 0.0;
        }
    }
    st.x[V] = v;
    st.p[(V, V)] = sq(v_sigma);
    st.x[W] = 0.0;
    st.p[(W, W)] = sq(INIT_YAW_RATE_SIGMA_RAD_S);
    st.x[K] = 1.0;
    st.p[(K, K)] = sq(s.init_speed_scale_sigma);
    st.x[BG] = 0.0;
    st.p[(BG, BG)] = sq(s.init_gyro_bias_sigma_dps * d2r);
    st.x[SG] = 0.0;
    st.p[(SG, SG)] = sq(s.init_gyro_scale_sigma);
}

/// Reverses the sign of the speed state (reverse gear detected from course).
fn flip_speed(st: &mut State) {
    st.x[V] = -st.x[V];
    for i in 0..state::N {
        if i != V {
            st.p[(V, i)] = -st.p[(V, i)];
            st.p[(i, V)] = -st.p[(i, V)];
        }
    }
}

/// Moves the position to `(e, n)` with variance `var` per axis, dropping its correlations.
fn reset_position(st: &mut State, e: f64, n: f64, var: f64) {
    for r in [E, NO] {
        for i in 0..state::N {
            st.p[(r, i)] = 0.0;
            st.p[(i, r)] = 0.0;
        }
        st.p[(r, r)] = var;
    }
    st.x[E] = e;
    st.x[NO] = n;
}

fn finite_input(input: &Input) -> bool {
    match input {
        Input::Speed { t_s, mps } => t_s.is_finite() && mps.is_finite(),
        Input::YawRate { t_s, rad_s } => {
            t_s.is_finite() && rad_s.is_finite() && rad_s.abs() <= MAX_YAW_RATE_RAD_S
        }
        Input::Heading(h) => {
            h.t_s.is_finite()
                && h.heading_deg.is_finite()
                && (h.sigma_deg.is_finite() || h.sigma_deg.is_nan())
        }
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
        self.counters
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

        if self.core.is_none() {
            return self.push_uninitialised(input, t, source);
        }
        if let Input::Heading(h) = input {
            if let Some(outcome) = self.screen_heading(h, t) {
                return self.count(source, outcome);
            }
        }
        if let Some(outcome) = self.take_motion(input, t, source) {
            return outcome;
        }
        self.step(input, t, source)
    }

    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        let saved = self.core?;
        let frame = self.frame.as_ref()?;
        if self
            .input_t_s()
            .is_some_and(|t0| t_s - t0 > self.settings.dr_horizon_s)
        {
            // Beyond the horizon nothing is known: no estimate until the next input.
            return None;
        }
        let mut core = saved;
        // The waiting speed and yaw-rate samples count, as they will when fused.
        let mut fused = core;
        if !self.batch.is_empty() && self.fuse_batch(&mut fused, &self.batch).is_ok() {
            core = fused;
        }
        if t_s.is_finite() {
            self.predict_to(&mut core, t_s);
        }
        let st = &core.state;
        if !state::all_finite(&st.x) || !state::all_finite(&st.p) {
            return None;
        }
        let (lat, lon) = frame.en_to_lat_lon(st.x[E], st.x[NO]);
        let p = &st.p;
        // Fixes with an unknown latency place the track behind or ahead of the truth by the
        // speed at the fix × latency sigma: a bias the filter cannot see in its own covariance,
        // added to the reported uncertainty (per axis, as its direction is the fix's).
        let lat_var = sq(self.speed_at_fix_mps * self.settings.gnss_latency_sigma_s);
        let (ee, nn) = (p[(E, E)] + lat_var, p[(NO, NO)] + lat_var);
        let mut r95 = radius95_m(ee, p[(E, NO)], nn);
        if !self.heading_known {
            // Without a heading the vehicle may be anywhere it could have driven to.
            r95 = r95.max(core.dist_since_fix_m);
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
            mode: super::mode::mode(since, r95, &self.settings),
            since_fix_s: since,
            dist_since_fix_m: core.dist_since_fix_m,
            counters: self.counters,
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

/// How a gap of `gap_s` (> 0, finite) is predicted: `(steps, dt)` runs, in order. Up to
/// [`FINE_STEPS`] equal steps of at most `step_s`; a longer gap takes `FINE_STEPS` steps of
/// `step_s` and its rest in at most [`COARSE_STEPS`] equal steps.
fn step_plan(gap_s: f64, step_s: f64) -> [(u32, f64); 2] {
    let steps = libm::ceil(gap_s / step_s).max(1.0);
    if steps <= f64::from(FINE_STEPS) {
        return [(steps as u32, gap_s / steps), (0, 0.0)];
    }
    let rest = gap_s - f64::from(FINE_STEPS) * step_s;
    let n = libm::ceil(rest / step_s).clamp(1.0, f64::from(COARSE_STEPS));
    [(FINE_STEPS, step_s), (n as u32, rest / n)]
}

#[cfg(test)]
mod step_tests {
    use super::*;

    #[test]
    fn ordinary_gaps_keep_their_steps_and_long_ones_cost_a_bounded_number() {
        for gap in [0.01, 0.2, 0.5, 1.0, 59.9, 120.0, 199.9, 200.0] {
            let [(n, dt), (m, _)] = step_plan(gap, 0.2);
            // The steps of the plain subdivision: ceil(gap / 0.2) equal steps.
            assert_eq!(n, libm::ceil(gap / 0.2).max(1.0) as u32, "{gap}");
            assert!((f64::from(n) * dt - gap).abs() < 1e-9 && dt <= 0.2 + 1e-12);
            assert_eq!(m, 0);
        }
        for gap in [200.5, 240.0, 7200.0, 4e6, 1e15] {
            let plan = step_plan(gap, 0.2);
            let total: u32 = plan.iter().map(|p| p.0).sum();
            let covered: f64 = plan.iter().map(|(n, dt)| f64::from(*n) * dt).sum();
            assert!(total <= FINE_STEPS + COARSE_STEPS, "{gap}: {total}");
            assert!((covered - gap).abs() <= 1e-9 * gap, "{gap}: {covered}");
            assert_eq!(plan[0], (FINE_STEPS, 0.2));
        }
        // The rest of a gap a little over the fine part keeps steps of at most 0.2 s.
        let [_, (m, dt)] = step_plan(210.0, 0.2);
        assert_eq!(m, 50);
        assert!(dt <= 0.2 + 1e-12);
    }
}
