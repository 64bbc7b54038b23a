//! Speed and yaw-rate samples held back to be fused as one mean (policy only, no filter maths).
//!
//! A CAN bus or an IMU delivers speed and yaw rate at 50–200 Hz; one EKF update per sample
//! is most of the cost of a replay, and buys nothing the mean of the samples does not carry:
//! with white noise of σ per sample, the mean of `n` samples has σ/√n, the same information.
//! So the navigator collects the samples of each stream since its last update
//! ([`FusionSettings::motion_window_s`](crate::filter::FusionSettings::motion_window_s)) and fuses
//! their mean at the state's own time, *before* predicting across the interval they cover:
//! the prediction then integrates the mean speed and turn rate over exactly that interval,
//! with no lag. Each speed sample is still gated on its own when it arrives (a glitch does
//! not hide in a mean), and every sample is counted accepted or rejected there.

use super::step::Core;
use super::{Fusion, Outcome, Rejection, Source, gates::apply, sq};
use crate::filter::Input;
use crate::filter::ekf::state::{self, K, State, V, W};
use crate::filter::ekf::{update_speed, update_yaw};

/// Longest gap between gyro samples over which the turn rate's variance grows, s.
const MAX_GYRO_GAP_S: f64 = 2.0;
/// A stream whose samples come at least this fraction of the motion window apart is fused
/// sample by sample (fewer than about three per window: a mean gains little and loses their
/// timing within it).
const LONE_FRACTION: f64 = 0.4;

/// The running mean of one stream's samples since the last update.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Mean {
    sum: f64,
    /// Samples taken.
    pub n: u32,
    /// Time of the first sample, s.
    pub first_t_s: f64,
    /// Time of the latest sample, s.
    pub last_t_s: f64,
}

impl Mean {
    /// Adds a sample taken at `t_s`.
    #[inline]
    pub(crate) fn add(&mut self, t_s: f64, v: f64) {
        if self.n == 0 {
            self.first_t_s = t_s;
        }
        self.sum += v;
        self.n = self.n.saturating_add(1);
        self.last_t_s = t_s;
    }

    /// The mean, `None` without samples.
    #[inline]
    pub(crate) fn mean(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / f64::from(self.n))
    }
}

/// The samples waiting for the next update.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct MotionBatch {
    /// Vehicle speed, m/s.
    pub speed: Mean,
    /// Yaw rate, rad/s.
    pub yaw: Mean,
}

impl MotionBatch {
    /// Whether no sample waits.
    #[inline]
    pub(crate) fn is_empty(&self) -> bool {
        self.speed.n == 0 && self.yaw.n == 0
    }

    /// When to fuse the batch, s. A batch of several samples covers the interval since the
    /// state's time densely: it is fused there and the prediction carries its mean across.
    /// A single sample (a stream fused sample by sample) is fused at its own time and held
    /// until the next, as a filter fusing every sample would. Never before the state's time.
    pub(crate) fn fuse_at_s(&self, state_t_s: f64) -> f64 {
        match (self.speed.n, self.yaw.n) {
            (1, 0) => self.speed.first_t_s.max(state_t_s),
            (0, 1) => self.yaw.first_t_s.max(state_t_s),
            _ => state_t_s,
        }
    }

    /// Empties the batch.
    #[inline]
    pub(crate) fn clear(&mut self) {
        *self = Self::default();
    }
}

/// Most single samples ([`LoneQueue`]) that wait for the next step.
pub(crate) const LONE_SAMPLES: usize = 8;

/// A sample of a stream fused sample by sample (fewer than about three per motion window),
/// waiting to be fused at its own time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Lone {
    /// Time of the sample, s.
    pub t_s: f64,
    /// Speed, m/s, or yaw rate, rad/s.
    pub value: f64,
    /// Whether it is a yaw-rate sample (else a speed sample).
    pub yaw: bool,
    /// A speed sample: whether the vehicle counted as stopped when it came.
    pub stopped: bool,
}

/// Single samples waiting, in time order. A stream fused sample by sample costs one step
/// per sample if each is fused when it comes; they wait instead, and the next step (the next
/// fix or heading, a full queue, or a sample of a batched stream) fuses each at its own time
/// before its own input: the same predictions and updates as steps of their own, one health
/// check for all. A speed sample's gate is then taken against the state at its turn, as it
/// would have been when it came. A step that fails is taken apart into the steps of its own
/// ([`Fusion::step`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct LoneQueue {
    items: [Lone; LONE_SAMPLES],
    len: usize,
}

impl LoneQueue {
    /// The samples waiting, oldest first.
    #[inline]
    pub(crate) fn as_slice(&self) -> &[Lone] {
        &self.items[..self.len]
    }

    /// Whether none waits.
    #[inline]
    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether no more can wait.
    #[inline]
    pub(crate) fn is_full(&self) -> bool {
        self.len == LONE_SAMPLES
    }

    /// Adds a sample (the caller makes room first).
    #[inline]
    fn push(&mut self, lone: Lone) {
        if let Some(slot) = self.items.get_mut(self.len) {
            *slot = lone;
            self.len += 1;
        }
    }

    /// Empties the queue.
    #[inline]
    pub(crate) fn clear(&mut self) {
        self.len = 0;
    }

    /// The time of the newest sample waiting, s.
    #[inline]
    fn last_t_s(&self) -> Option<f64> {
        self.as_slice().last().map(|l| l.t_s)
    }
}

/// What fusing the [`LoneQueue`] changed beyond the core.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct LoneFused {
    /// Speed samples that failed their gate: counted accepted when they came, rejected now.
    pub(super) gated: u64,
    /// The heading was lost on the way ([`super::step`]'s `forget_heading`).
    pub(super) heading_lost: bool,
}

/// What [`Fusion::flush_batch`] did with the waiting samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Flush {
    /// No sample waited.
    NothingWaited,
    /// The batch was fused into the state.
    Fused,
    /// The batch could not be fused: its samples are rejected (counted) and gone.
    Rejected,
}

impl Fusion {
    /// NIS of a speed sample at `t_s` against the state `st` (whose speed may have moved by
    /// the process noise since the state's time); `None` when it cannot be computed.
    pub(super) fn speed_sample_nis(&self, st: &State, t_s: f64, mps: f64) -> Option<f64> {
        let ahead_s = (t_s - st.t_s).max(0.0) + self.settings.motion_window_s;
        let drift = sq(st.x[K]) * self.q.accel * ahead_s;
        update_speed::sample_nis(st, mps, sq(self.settings.speed_sigma_mps) + drift)
    }

    /// A speed or yaw-rate sample joins the batch (a speed sample after its own gate) and is
    /// counted. Returns its outcome, or `None` when the batch now spans the motion window and
    /// must be fused ([`Self::step`]); `None` too for any other input.
    pub(super) fn take_motion(
        &mut self,
        input: &Input,
        t_s: f64,
        source: Source,
    ) -> Option<Outcome> {
        let core = self.core.as_ref()?;
        let since = |previous: Option<f64>| previous.map_or(f64::INFINITY, |p| t_s - p);
        let (interval_s, previous_t_s) = match *input {
            Input::Speed { .. } => (since(self.last_speed_t_s), self.last_speed_t_s),
            Input::YawRate { .. } => (since(self.last_gyro_t_s), self.last_gyro_t_s),
            Input::Heading(_) | Input::Fix(_) | Input::Accel(_) => return None,
        };
        // A sample fused on its own waits in the queue while nothing else does; it would set
        // the stream's last time ahead of the samples waiting, which is safe while that time
        // is recent for them anyway (the process noise asks whether a source is).
        let lone = interval_s >= LONE_FRACTION * self.settings.motion_window_s;
        let (queue_empty, queue_full) = (core.lone.is_empty(), core.lone.is_full());
        if lone && core.batch.is_empty() {
            let recent_for_queue = core.lone.last_t_s().is_none_or(|last| {
                previous_t_s.is_some_and(|p| last - p <= super::SOURCE_RECENT_S)
            });
            if queue_full || !recent_for_queue {
                self.step(None, t_s, source);
            }
            let yaw = matches!(input, Input::YawRate { .. });
            let (value, stopped) = match *input {
                Input::Speed { mps, .. } => {
                    self.last_speed_t_s = Some(t_s);
                    self.last_speed_mps = Some(mps);
                    let stopped = self.stop.observe(t_s, mps, self.settings.stop_speed_mps);
                    (mps, stopped)
                }
                Input::YawRate { rad_s, .. } => {
                    self.last_gyro_t_s = Some(t_s);
                    (rad_s, false)
                }
                Input::Heading(_) | Input::Fix(_) | Input::Accel(_) => return None,
            };
            if let Some(core) = &mut self.core {
                core.lone.push(Lone {
                    t_s,
                    value,
                    yaw,
                    stopped,
                });
            }
            return Some(self.count(source, Outcome::Accepted));
        }
        if !queue_empty {
            // The state up to date first: a batched sample is gated against it. A speed
            // sample the gate rejects leaves everything as it was, the single samples waiting.
            if let Input::Speed { mps, .. } = *input {
                let mut preview = *core;
                let nis = self
                    .fuse_lone(&mut preview)
                    .ok()
                    .and_then(|_| self.speed_sample_nis(&preview.state, t_s, mps));
                if !nis.is_some_and(|v| v <= self.gates.one) {
                    self.last_speed_t_s = Some(t_s);
                    self.last_speed_mps = Some(mps);
                    self.stop.observe(t_s, mps, self.settings.stop_speed_mps);
                    let why = nis.map_or(Rejection::Numerical, |v| Rejection::Gate { nis: v });
                    return Some(self.count(source, Outcome::Rejected(why)));
                }
            }
            self.step(None, t_s, source);
        }
        self.take_batched(input, t_s, source, interval_s)
    }

    /// [`Self::take_motion`] for a sample of a batched stream, the single samples fused.
    fn take_batched(
        &mut self,
        input: &Input,
        t_s: f64,
        source: Source,
        interval_s: f64,
    ) -> Option<Outcome> {
        let st = &self.core.as_ref()?.state;
        let state_t_s = st.t_s;
        match *input {
            Input::Speed { mps, .. } => {
                let nis = self.speed_sample_nis(st, t_s, mps);
                self.last_speed_t_s = Some(t_s);
                self.last_speed_mps = Some(mps);
                self.stop.observe(t_s, mps, self.settings.stop_speed_mps);
                match nis {
                    Some(v) if v <= self.gates.one => {
                        if let Some(core) = &mut self.core {
                            core.batch.speed.add(t_s, mps);
                        }
                    }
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
                self.take_yaw(t_s, rad_s);
                self.motion_taken(source, t_s, state_t_s, interval_s)
            }
            Input::Heading(_) | Input::Fix(_) | Input::Accel(_) => None,
        }
    }

    /// Fuses the waiting single samples into `core`, each at its own time and in order, as
    /// the steps of their own would have (a speed sample gated first, the heading checked
    /// after each), and empties the queue. `Err` when one cannot be fused: the caller takes
    /// the step apart ([`Self::step`]).
    pub(super) fn fuse_lone(&self, core: &mut Core) -> Result<LoneFused, Rejection> {
        let queue = core.lone;
        core.lone.clear();
        let mut done = LoneFused::default();
        for lone in queue.as_slice() {
            let mut batch = MotionBatch::default();
            if lone.yaw {
                batch.yaw.add(lone.t_s, lone.value);
            } else {
                match self.speed_sample_nis(&core.state, lone.t_s, lone.value) {
                    Some(v) if v <= self.gates.one => batch.speed.add(lone.t_s, lone.value),
                    _ => {
                        done.gated += 1;
                        continue;
                    }
                }
            }
            self.fuse_batch(core, &batch)?;
            if lone.yaw {
                core.last_gyro_fused_t_s = Some(lone.t_s);
            } else {
                core.accel.observe(lone.t_s, core.state.x[V]);
                if lone.stopped {
                    self.zero_rate(core, lone.t_s);
                }
            }
            if super::step::heading_lost(&core.state) {
                super::step::forget_heading(&mut core.state);
                core.break_chain();
                done.heading_lost = true;
            }
            if !state::all_finite(&core.state.x) || !state::all_finite(&core.state.p) {
                return Err(Rejection::Numerical);
            }
        }
        Ok(done)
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
        let waits = t_s - state_t_s < window_s && interval_s < LONE_FRACTION * window_s;
        waits.then_some(Outcome::Accepted)
    }

    /// Takes a yaw-rate sample into the batch. Not gated: the turn-rate state is a random
    /// walk that a gyro must be free to pull through the steps of real driving (entering a
    /// turn); absurd rates were rejected as invalid already.
    fn take_yaw(&mut self, t_s: f64, rad_s: f64) {
        self.last_gyro_t_s = Some(t_s);
        if let Some(core) = &mut self.core {
            core.batch.yaw.add(t_s, rad_s);
        }
    }

    /// Fuses the means of `batch` into `core` at [`MotionBatch::fuse_at_s`] (the state's
    /// time for several samples, its own for one), before the prediction across the interval
    /// the samples cover (maths only: the caller does the bookkeeping).
    pub(super) fn fuse_batch(&self, core: &mut Core, batch: &MotionBatch) -> Result<(), Rejection> {
        self.predict_to(core, batch.fuse_at_s(core.state.t_s));
        if let Some(mps) = batch.speed.mean() {
            let var = sq(self.settings.speed_sigma_mps) / f64::from(batch.speed.n);
            let m = update_speed::speed(&core.state.x, mps, var);
            // Each sample passed its own gate.
            apply(core, &m, f64::INFINITY)?;
        }
        if let Some(rad_s) = batch.yaw.mean() {
            // With a gyro the turn rate is held through the prediction (no yaw-acceleration
            // noise there) and may have changed by the next samples: its variance grows here,
            // by the yaw-acceleration noise over the time since the previous samples, just
            // before their mean pulls it. Noise injected during the prediction instead would
            // leak into the heading.
            let since = core.last_gyro_fused_t_s.map_or(MAX_GYRO_GAP_S, |t| {
                (batch.yaw.last_t_s - t).clamp(0.0, MAX_GYRO_GAP_S)
            });
            core.state.p[(W, W)] += sq(self.settings.yaw_accel_sigma_rad_s2) * since;
            let sigma = self.settings.yaw_rate_sigma_rad_s;
            let var = sigma * sigma / f64::from(batch.yaw.n);
            let m = update_yaw::gyro(&core.state.x, rad_s, var);
            apply(core, &m, f64::INFINITY)?;
        }
        Ok(())
    }

    /// Fuses the waiting samples into `core` (in place) and empties its batch, all or
    /// nothing: when an update fails (not finite, a variance not positive), the samples count
    /// as rejected and `core` is left part-fused: the caller ([`Self::step`], which keeps the
    /// core it copied) restores it with an empty batch. The Cholesky test follows there.
    pub(super) fn flush_batch(&mut self, core: &mut Core) -> Flush {
        if core.batch.is_empty() {
            return Flush::NothingWaited;
        }
        let batch = core.batch;
        core.batch.clear();
        if self.fuse_batch(core, &batch).is_err() {
            self.reject_batch(&batch);
            return Flush::Rejected;
        }
        if batch.speed.n > 0 {
            let t = batch.speed.last_t_s;
            core.accel.observe(t, core.state.x[V]);
            if self.stop.is_stopped(t) {
                self.zero_rate(core, t);
            }
        }
        if batch.yaw.n > 0 {
            core.last_gyro_fused_t_s = Some(batch.yaw.last_t_s);
        }
        Flush::Fused
    }

    /// A batch that could not be fused: its samples move from accepted to rejected.
    pub(super) fn reject_batch(&mut self, batch: &MotionBatch) {
        for (c, n) in [
            (&mut self.counters.speed, batch.speed.n),
            (&mut self.counters.yaw_rate, batch.yaw.n),
        ] {
            c.accepted = c.accepted.saturating_sub(u64::from(n));
            c.rejected = c.rejected.saturating_add(u64::from(n));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_of_samples() {
        let mut b = MotionBatch::default();
        assert!(b.is_empty() && b.speed.mean().is_none());
        b.speed.add(0.01, 10.0);
        b.speed.add(0.02, 12.0);
        b.yaw.add(0.015, -0.1);
        assert_eq!(b.speed.mean(), Some(11.0));
        assert_eq!((b.speed.n, b.speed.last_t_s), (2, 0.02));
        assert_eq!(b.yaw.mean(), Some(-0.1));
        assert_eq!((b.speed.first_t_s, b.yaw.first_t_s), (0.01, 0.015));
        assert_eq!(b.fuse_at_s(0.0), 0.0);
        let mut one = MotionBatch::default();
        one.yaw.add(1.0, 0.2);
        assert_eq!(one.fuse_at_s(0.5), 1.0);
        assert_eq!(one.fuse_at_s(1.2), 1.2);
        b.clear();
        assert!(b.is_empty());
    }
}
