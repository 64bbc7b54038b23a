//! One step of the initialised filter, and the rollback of an input it rejects: the waiting
//! motion samples are fused, the state predicted to the input's time, the input applied and
//! the result checked; a rejected input leaves the [`Core`] as it was (one assignment).

use super::acquisition::INIT_YAW_RATE_SIGMA_RAD_S;
use super::disagreement::ResetReason;
use super::dynamics::AccelTracker;
use super::gnss_only;
use super::motion_batch::{Flush, LoneQueue, MotionBatch};
use super::{Fusion, Outcome, Rejection, Source, sq};
use crate::filter::Input;
use crate::filter::ekf::cross::Cross;
use crate::filter::ekf::predict::{self, ProcessNoise};
use crate::filter::ekf::state::{self, PSI, State, V, W};
use crate::filter::ekf::update::{self, Linearised, UpdateError};
use core::f64::consts::PI;
use nalgebra::SMatrix;

/// Prediction steps of at most `max_predict_step_s` at the start of a gap (at the default
/// 0.2 s, the first 200 s: every ordinary gap is predicted in full steps).
const FINE_STEPS: u32 = 1000;
/// Most steps for the rest of a longer gap (equal steps), so that one prediction costs at most
/// `FINE_STEPS + COARSE_STEPS` steps whatever the gap.
const COARSE_STEPS: u32 = 200;
/// Beyond this heading sigma the heading counts as lost, rad (60°).
const HEADING_LOST_SIGMA_RAD: f64 = PI / 3.0;

/// The parts of the filter a rejected input must leave unchanged: a step works on a copy and
/// keeps it, or keeps the copy it started from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Core {
    /// The EKF's state and covariance.
    pub(super) state: State,
    /// Distance driven since the last fix taken, m.
    pub(super) dist_since_fix_m: f64,
    /// Speed and yaw-rate samples waiting to be fused as means.
    pub(super) batch: MotionBatch,
    /// Single speed and yaw-rate samples waiting to be fused at their own times.
    pub(super) lone: LoneQueue,
    /// Longitudinal acceleration from the fused speeds.
    pub(super) accel: AccelTracker,
    /// Latest zero-rate pseudo-measurement, s.
    pub(super) last_zero_rate_t_s: Option<f64>,
    /// The accelerometer's change of speed since the last prediction, m/s
    /// ([`accel_speed`](super::accel_speed)).
    pub(super) pending_dv_mps: f64,
    /// Latest gyro sample fused (the end of the last yaw-rate batch), s.
    pub(super) last_gyro_fused_t_s: Option<f64>,
    /// What a smoother needs since its last epoch, when one is recording the run
    /// ([`Fusion::track_for_smoothing`]).
    pub(super) cross: Option<Cross>,
}

impl Core {
    /// The filter just started at `state`: nothing driven, nothing waiting.
    /// `track`: a smoother records the run (the chain starts broken: nothing before
    /// this state belongs to it).
    pub(super) fn new(state: State, track: bool) -> Self {
        Self {
            state,
            dist_since_fix_m: 0.0,
            batch: MotionBatch::default(),
            lone: LoneQueue::default(),
            accel: AccelTracker::default(),
            last_zero_rate_t_s: None,
            pending_dv_mps: 0.0,
            last_gyro_fused_t_s: None,
            cross: track.then(|| {
                let mut c = Cross::start(&state);
                c.break_chain();
                c
            }),
        }
    }

    /// A copy of `self`. The same as `*self`, but without a smoother's cross-covariance it
    /// copies only the tag of `cross`, not the 2.8 kB it reserves (a step copies its core).
    #[inline]
    pub(super) fn snapshot(&self) -> Self {
        Self {
            state: self.state,
            dist_since_fix_m: self.dist_since_fix_m,
            batch: self.batch,
            lone: self.lone,
            accel: self.accel,
            last_zero_rate_t_s: self.last_zero_rate_t_s,
            pending_dv_mps: self.pending_dv_mps,
            last_gyro_fused_t_s: self.last_gyro_fused_t_s,
            cross: self.cross.as_ref().copied(),
        }
    }

    /// `*self = *from`, field by field, as [`Self::snapshot`] copies.
    #[inline]
    pub(super) fn assign(&mut self, from: &Self) {
        self.state = from.state;
        self.dist_since_fix_m = from.dist_since_fix_m;
        self.batch = from.batch;
        self.lone = from.lone;
        self.accel = from.accel;
        self.last_zero_rate_t_s = from.last_zero_rate_t_s;
        self.pending_dv_mps = from.pending_dv_mps;
        self.last_gyro_fused_t_s = from.last_gyro_fused_t_s;
        match (&mut self.cross, &from.cross) {
            (None, None) => {}
            (Some(a), Some(b)) => *a = *b,
            (a, b) => *a = *b,
        }
    }

    /// The time update by `dt`, carried to the smoother's cross-covariance.
    #[inline]
    pub(super) fn predict(&mut self, dt: f64, q: &ProcessNoise) {
        if let Some(c) = &mut self.cross {
            c.predict_with(&self.state.x, dt, q.yaw_rate_tau_s);
        }
        predict::predict(&mut self.state, dt, q);
    }

    /// A measurement update ([`update::apply_gated_with`]), carried to the smoother's
    /// cross-covariance when it was applied.
    #[inline]
    pub(super) fn apply_gated<const M: usize>(
        &mut self,
        m: &Linearised<M>,
        r_gate: &SMatrix<f64, M, M>,
        gate: f64,
    ) -> Result<f64, UpdateError> {
        let p_before = self.cross.as_ref().map(|_| self.state.p);
        let result = update::apply_gated_with(&mut self.state, m, r_gate, gate);
        if let (Ok(_), Some(p), Some(c)) = (&result, p_before, &mut self.cross) {
            c.update(&p, m);
        }
        result
    }

    /// A measurement the filter does not apply (it resets to it instead), taken by the
    /// smoother's last epoch before the chain breaks.
    #[inline]
    pub(super) fn absorb<const M: usize>(&mut self, m: &Linearised<M>) {
        if let Some(c) = &mut self.cross {
            c.update(&self.state.p, m);
        }
    }

    /// States `rows` were started afresh, independent of the rest ([`Cross::forget`]).
    #[inline]
    pub(super) fn forget(&mut self, rows: &[usize]) {
        if let Some(c) = &mut self.cross {
            c.forget(rows);
        }
    }

    /// Part of the state was set outright (a reset): the smoother's chain breaks here.
    #[inline]
    pub(super) fn break_chain(&mut self) {
        if let Some(c) = &mut self.cross {
            c.break_chain();
        }
    }
}

impl Fusion {
    /// Predicts `core` to `t_s` in equal steps of at most `max_predict_step_s`; a gap longer
    /// than [`FINE_STEPS`] such steps has its rest split into at most [`COARSE_STEPS`] equal
    /// steps, so the cost is bounded whatever the gap. `dt ≤ 0` does nothing.
    pub(super) fn predict_to(&self, core: &mut Core, t_s: f64) {
        let gap = t_s - core.state.t_s;
        if !gap.is_finite() || gap <= 0.0 {
            return;
        }
        // The accelerometer's change of speed (without a speed sensor), as a control input.
        core.state.x[V] += core.pending_dv_mps;
        core.pending_dv_mps = 0.0;
        for (n, dt) in step_plan(gap, self.settings.max_predict_step_s) {
            for _ in 0..n {
                let q = self.process_noise_at(core.state.t_s);
                core.dist_since_fix_m += core.state.x[V].abs() * dt;
                core.predict(dt, &q);
            }
        }
        core.state.t_s = t_s;
    }

    /// Whether GNSS is the only source at `now`: no gyro, speed or heading sample recently.
    pub(super) fn gnss_alone(&self, now: f64) -> bool {
        !Self::recent(self.last_gyro_t_s, now)
            && !self.speed_sensor_recent(now)
            && !Self::recent(self.last_heading_t_s, now)
    }

    /// The process noise for a step from `now`: with a gyro; without one but with a compass;
    /// with a speed sensor alone; with GNSS alone while fixes arrive; with GNSS alone in an
    /// outage. With a gyro or a compass but no speed sensor, an outage's speed wanders as
    /// with GNSS alone.
    fn process_noise_at(&self, now: f64) -> ProcessNoise {
        let accel_carries = self.accel_carries_speed(now);
        let with = |q: ProcessNoise| {
            if self.speed_sensor_recent(now) || Self::recent(self.last_fix_t_s, now) {
                q
            } else if accel_carries {
                self.accel_speed.in_outage(&q)
            } else {
                gnss_only::without_speed_in_outage(&q, &self.spread)
            }
        };
        if Self::recent(self.last_gyro_t_s, now) {
            with(self.q)
        } else if Self::recent(self.last_heading_t_s, now) {
            with(self.q_free)
        } else if self.speed_sensor_recent(now) {
            gnss_only::process_noise_speed_only(&self.q_free)
        } else {
            let in_outage = !Self::recent(self.last_fix_t_s, now);
            let q = gnss_only::process_noise(&self.q_free, &self.spread, in_outage);
            if in_outage && accel_carries {
                self.accel_speed.in_outage(&q)
            } else {
                q
            }
        }
    }

    /// One step of the initialised filter at `t`: the waiting speed and yaw-rate samples are
    /// fused (the single ones of the [`LoneQueue`](super::motion_batch::LoneQueue) at their
    /// own times, then the batch), the state is predicted to `t`, the input (a fix, a heading,
    /// or the motion sample that closed the batch; `None`: only the waiting samples, the
    /// state left at the last one's time) is applied, and the result is checked. A rejected
    /// fix or heading changes nothing: the state as it was, the samples still waiting.
    ///
    /// A step that fused waiting single samples and fails is taken apart: from the state as
    /// it was, each sample takes a step of its own (its gate, its check), and then the input,
    /// exactly as if they had never waited.
    pub(super) fn step(&mut self, input: Option<&Input>, t: f64, source: Source) -> Outcome {
        // The step works on a copy; `self.core` stays as it was until the step is accepted.
        let Some(mut core) = self.core.as_ref().map(Core::snapshot) else {
            return Outcome::Ignored;
        };
        if core.lone.is_empty() {
            return self.step_core(core, input, t, source);
        }
        let Ok(done) = self.fuse_lone(&mut core) else {
            return self.step_apart(input, t, source);
        };
        if done.heading_lost {
            // As the samples' own steps would have, before the input.
            self.heading_known = false;
        }
        let after_queue = core.snapshot();
        let outcome = self.step_core(core, input, t, source);
        if !matches!(outcome, Outcome::Rejected(_)) {
            // The samples' own steps, taken with the input's (and checked with it).
            let c = &mut self.counters.speed;
            c.accepted = c.accepted.saturating_sub(done.gated);
            c.rejected = c.rejected.saturating_add(done.gated);
        } else if input.is_none() || !state::is_healthy_fast(&after_queue.state) {
            // The waiting samples broke the state: each in a step of its own (an input's
            // rejection stands).
            self.step_apart(None, t, source);
        }
        // Otherwise the input alone was rejected: the state as it was, the samples waiting.
        outcome
    }

    /// [`Self::step`] taken apart: the waiting single samples each in a step of their own from
    /// the state as it was, then the input.
    #[cold]
    #[inline(never)]
    fn step_apart(&mut self, input: Option<&Input>, t: f64, source: Source) -> Outcome {
        let Some(core) = &mut self.core else {
            return Outcome::Ignored;
        };
        let queue = core.lone;
        core.lone.clear();
        for lone in queue.as_slice() {
            if lone.yaw {
                if let Some(core) = &mut self.core {
                    core.batch.yaw.add(lone.t_s, lone.value);
                }
                let input = Input::YawRate {
                    t_s: lone.t_s,
                    rad_s: lone.value,
                };
                self.step(Some(&input), lone.t_s, Source::YawRate);
                continue;
            }
            let nis = self
                .core
                .as_ref()
                .and_then(|c| self.speed_sample_nis(&c.state, lone.t_s, lone.value));
            if !nis.is_some_and(|v| v <= self.gates.one) {
                let c = &mut self.counters.speed;
                c.accepted = c.accepted.saturating_sub(1);
                c.rejected = c.rejected.saturating_add(1);
                continue;
            }
            if let Some(core) = &mut self.core {
                core.batch.speed.add(lone.t_s, lone.value);
            }
            let input = Input::Speed {
                t_s: lone.t_s,
                mps: lone.value,
            };
            self.step(Some(&input), lone.t_s, Source::Speed);
        }
        match input {
            Some(_) => self.step(input, t, source),
            None => Outcome::Ignored,
        }
    }

    /// The step after the waiting single samples (fused into `core` and `self.core`): the
    /// batch, the prediction to `t`, the input, the check.
    fn step_core(
        &mut self,
        mut core: Core,
        input: Option<&Input>,
        t: f64,
        source: Source,
    ) -> Outcome {
        let motion = matches!(input, Some(Input::Speed { .. } | Input::YawRate { .. }));
        let mut flush = self.flush_batch(&mut core);
        if flush == Flush::Rejected {
            // Rejected for good (counted): not to be restored; the step goes on from the
            // state as it was.
            if let Some(saved) = &mut self.core {
                saved.batch.clear();
                core.assign(saved);
            }
        }
        if input.is_some() {
            self.predict_to(&mut core, t);
        }
        if heading_lost(&core.state) {
            // Dead reckoning without a heading sensor has lost the heading: a linearisation
            // about it means nothing any more. Start it afresh from the next course or compass.
            self.heading_known = false;
            forget_heading(&mut core.state);
            // The heading and turn rate start afresh; the chain holds through the rest.
            core.forget(&[PSI, W]);
        }
        let result = if !state::all_finite(&core.state.x) || !state::all_finite(&core.state.p) {
            // Defence in depth: never let a broken state out; fall back to the last good one.
            self.log_reset(t, ResetReason::Numerical, 0.0);
            Err(Rejection::Numerical)
        } else {
            match input {
                None | Some(Input::Speed { .. } | Input::YawRate { .. }) => Ok(Outcome::Accepted),
                Some(Input::Accel(_)) => self.accel_step(&mut core, t).map(|_| Outcome::Accepted),
                Some(Input::Heading(h)) => {
                    let mut h2 = *h;
                    h2.t_s = t;
                    self.push_heading(&mut core, &h2)
                }
                Some(Input::Fix(f)) => {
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
                if let Some(current) = &mut self.core {
                    current.assign(&core);
                }
                o
            }
            Err(r) => {
                // The state as it was (`self.core`), the samples still waiting; unless the
                // batch itself breaks the state (only a numerical failure can say so: then the
                // batch is fused again to find out), or the input was the batch's own last
                // sample: then the samples are rejected. A gated fix or heading costs no
                // second fuse. The check fuses from the gyro time the step's batch left.
                if let Some(saved) = self.core.as_ref().map(Core::snapshot) {
                    let batch_breaks =
                        flush == Flush::Fused && matches!(r, Rejection::Numerical) && {
                            let mut check = Core {
                                last_gyro_fused_t_s: core.last_gyro_fused_t_s,
                                ..saved
                            };
                            self.fuse_batch(&mut check, &saved.batch).is_err()
                                || !state::is_healthy_fast(&check.state)
                        };
                    if flush == Flush::Fused && (motion || batch_breaks) {
                        self.reject_batch(&saved.batch);
                        if let Some(current) = &mut self.core {
                            current.batch.clear();
                        }
                        flush = Flush::Rejected;
                    }
                }
                Outcome::Rejected(r)
            }
        };
        if motion {
            // The sample was counted when it joined the batch and shares the batch's fate.
            return if flush == Flush::Rejected {
                Outcome::Rejected(Rejection::Numerical)
            } else {
                Outcome::Accepted
            };
        }
        if input.is_none() {
            return outcome;
        }
        self.count(source, outcome)
    }
}

/// Whether dead reckoning has lost the heading (its sigma beyond the "lost" level).
#[inline]
pub(super) fn heading_lost(st: &State) -> bool {
    st.p[(PSI, PSI)] > sq(HEADING_LOST_SIGMA_RAD)
}

/// The heading is unknown: its variance capped at the "lost" level and its correlations
/// dropped; the turn rate back to zero with its initial uncertainty.
pub(super) fn forget_heading(st: &mut State) {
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
mod tests {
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
