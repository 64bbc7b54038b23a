//! The speed from the accelerometer when no speed sensor measures it (policy only): the
//! forward specific force, less a bias learned while GNSS measures the speed and at stops,
//! changes the speed state between its other updates; a stop the accelerometer and gyro see
//! (zero-velocity update) sets the speed to zero.
//!
//! - **The bias** is everything in the forward axis's specific force that is not the
//!   vehicle's acceleration: gravity's share on a slope or through a pitched mounting, and
//!   the sensor's own bias. While fixes come it is the mean of `f − dv/dt` over the last
//!   [`BIAS_WINDOW_S`] (the specific force's integral against the change of the GNSS speed);
//!   at a stop it is the mean specific force itself, which also follows the slope the vehicle
//!   stands on.
//! - **The dead band.** A driver changes speed deliberately (braking for a stop, pulling
//!   away) or cruises. Once `f − bias`, low-passed over a second, is within
//!   [`DEAD_BAND_MPS2`] of zero, what the accelerometer says is mostly the error of a bias
//!   learned on another slope, and the speed is held instead.
//! - **The radius.** How far the speed then errs is measured on the drive itself while fixes
//!   come: rehearsals of an outage ([`Rehearsal`]), each from a fix, with the bias of that
//!   fix, the dead band and the stops, run for [`HORIZON_S`] against the distance the GNSS
//!   speeds drove. Holding the speed is rehearsed beside it. Their mean squares `A`, `H` and
//!   mean product `C` (over [`ERROR_WINDOW_S`]) weigh the two: the accelerometer's change of
//!   speed counts with `w = (H − C) / (H + A − 2C)` (within 0..1), and the speed's random
//!   walk `q` in an outage gives the blend's distance error at the horizon (`q T³/3`). A city
//!   drive with stops trusts the accelerometer; a hill road whose slopes move the bias holds
//!   the speed more (`docs/filter.md`).

use super::step::Core;
use super::{Fusion, Outcome, Rejection, gates::apply};
use crate::filter::AccelObs;
use crate::filter::ekf::predict::ProcessNoise;
use crate::filter::ekf::state::V;
use crate::filter::ekf::update_speed;

/// The bias is learned over about this much of the last fixes, s.
const BIAS_WINDOW_S: f64 = 20.0;
/// A shorter span than this between the marks gives no bias, s.
const BIAS_MIN_SPAN_S: f64 = 8.0;
/// Marks kept, at least a second apart (more than [`BIAS_WINDOW_S`] of them).
const MARKS: usize = 24;
/// Accelerometer samples further apart than this are not integrated across, s.
const MAX_GAP_S: f64 = 0.5;
/// The accelerometer must say "still" this long before a stop counts, s.
const STILL_HOLD_S: f64 = 0.5;
/// Low-pass time constant of the specific force at a stop (its bias), s.
const STILL_BIAS_TAU_S: f64 = 1.0;
/// The dead band of the accelerometer's change of speed, m/s² (module docs): a gentle
/// acceleration is 0.5–1 m/s², a 4 % slope 0.4.
const DEAD_BAND_MPS2: f64 = 0.4;
/// Low-pass time constant of `f − bias` for the dead band, s.
const DEAD_BAND_TAU_S: f64 = 1.0;
/// A stop is believed only while the speed estimate is below this, m/s: a vehicle does not
/// come to rest from a higher speed unseen (the accelerometer sees it brake).
const ZUPT_MAX_SPEED_MPS: f64 = 3.0;
/// An accelerometer sample takes a step of its own when the state is this old, s (the
/// speed it changes then moves the position in time).
const STEP_S: f64 = 0.1;
/// Below minus this the speed state counts as driving backwards, m/s.
const REVERSE_MPS: f64 = 1.0;
/// Sigma of the zero-velocity pseudo-measurement, m/s.
const ZUPT_SIGMA_MPS: f64 = 0.05;
/// Interval between zero-velocity updates while stopped, s.
const ZUPT_INTERVAL_S: f64 = 0.1;
/// The horizon of a rehearsal, s.
const HORIZON_S: f64 = 30.0;
/// A rehearsal starts this long after the last, s.
const REHEARSAL_EVERY_S: f64 = 10.0;
/// Rehearsals under way at once (`HORIZON_S / REHEARSAL_EVERY_S`).
const REHEARSALS: usize = 3;
/// Window of the rehearsals' mean squares, s.
const ERROR_WINDOW_S: f64 = 600.0;
/// The rehearsals' distance errors before any has ended, m² (one sample's weight): the
/// accelerometer's from a bias 0.05 m/s² off (`(b T²/2)²`), the held speed's from the city
/// drive's acceleration spread (1 m/s² with a 2 s time constant: `2 σ² τ T³/3`).
const ACCEL_ERR_PRIOR_M2: f64 = 500.0;
const HOLD_ERR_PRIOR_M2: f64 = 36_000.0;

/// The state of the integral at a fix.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Mark {
    t_s: f64,
    integral_mps: f64,
    integrated_s: f64,
    v_mps: f64,
}

/// The dead band: the change of speed `x dt` of `x = f − bias` (m/s²) over `dt`, or none
/// while `x` low-passed in `smoothed` is within the band.
fn banded(smoothed: &mut f64, x: f64, dt: f64) -> f64 {
    let k = (dt / DEAD_BAND_TAU_S).min(1.0);
    *smoothed += k * (x - *smoothed);
    if smoothed.abs() > DEAD_BAND_MPS2 {
        x * dt
    } else {
        0.0
    }
}

/// An outage rehearsed while fixes come: from a fix's speed, with that fix's bias, the dead
/// band and the stops, as the filter would carry the speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Rehearsal {
    start_t_s: f64,
    v0_mps: f64,
    bias_mps2: f64,
    smoothed_mps2: f64,
    /// The change of speed so far, m/s, and the distance it adds to the held speed's, m.
    dv_mps: f64,
    extra_m: f64,
    /// The distance the GNSS speeds had driven at the start, m.
    gnss_dist0_m: f64,
}

impl Rehearsal {
    fn sample(&mut self, forward_mps2: f64, dt: f64, stopped: bool) {
        let before = self.dv_mps;
        if stopped {
            self.dv_mps = -self.v0_mps;
            self.smoothed_mps2 = 0.0;
        } else {
            self.dv_mps += banded(&mut self.smoothed_mps2, forward_mps2 - self.bias_mps2, dt);
        }
        self.extra_m += 0.5 * (before + self.dv_mps) * dt;
    }
}

/// The accelerometer's bias learner, stop detector and rehearsals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct AccelSpeed {
    last_t_s: Option<f64>,
    /// `∫ f dt` since the first sample, m/s.
    integral_mps: f64,
    /// The time that integral covers, s.
    integrated_s: f64,
    marks: [Mark; MARKS],
    marks_len: usize,
    marks_head: usize,
    /// The bias, m/s², once learned.
    bias_mps2: Option<f64>,
    /// `f − bias` low-passed, for the dead band, m/s².
    smoothed_mps2: f64,
    /// The distance the GNSS speeds drove, m, and the last fix's time and speed.
    gnss_dist_m: f64,
    last_fix: Option<(f64, f64)>,
    rehearsals: [Option<Rehearsal>; REHEARSALS],
    last_rehearsal_t_s: Option<f64>,
    /// The rehearsals' mean square distance errors of the accelerometer and of the held
    /// speed, and their mean product, m²; when last updated, and how many so far.
    accel_err_m2: f64,
    hold_err_m2: f64,
    cross_err_m2: f64,
    err_t_s: Option<f64>,
    err_n: u32,
    still_since_s: Option<f64>,
    last_zupt_t_s: Option<f64>,
    /// Time of the last sample integrated, s (whether the accelerometer carries the speed).
    pub(super) heard_t_s: Option<f64>,
    /// Whether the sample being stepped makes a zero-velocity update.
    zupt_due: bool,
}

impl Default for AccelSpeed {
    fn default() -> Self {
        Self {
            last_t_s: None,
            integral_mps: 0.0,
            integrated_s: 0.0,
            marks: [Mark::default(); MARKS],
            marks_len: 0,
            marks_head: 0,
            bias_mps2: None,
            smoothed_mps2: 0.0,
            gnss_dist_m: 0.0,
            last_fix: None,
            rehearsals: [None; REHEARSALS],
            last_rehearsal_t_s: None,
            accel_err_m2: ACCEL_ERR_PRIOR_M2,
            hold_err_m2: HOLD_ERR_PRIOR_M2,
            cross_err_m2: 0.0,
            err_t_s: None,
            err_n: 0,
            still_since_s: None,
            last_zupt_t_s: None,
            heard_t_s: None,
            zupt_due: false,
        }
    }
}

impl AccelSpeed {
    /// Takes a sample; returns its change of speed, m/s (after the dead band; 0 until the
    /// bias is known, and across a gap).
    pub(super) fn sample(&mut self, a: &AccelObs) -> f64 {
        let dt = self.last_t_s.map_or(0.0, |t| a.t_s - t);
        self.last_t_s = Some(a.t_s);
        let dense = dt > 0.0 && dt <= MAX_GAP_S;
        if a.still {
            let t0 = *self.still_since_s.get_or_insert(a.t_s);
            if a.t_s - t0 >= STILL_HOLD_S && dense {
                let k = (dt / STILL_BIAS_TAU_S).min(1.0);
                let b = self.bias_mps2.get_or_insert(a.forward_mps2);
                *b += k * (a.forward_mps2 - *b);
            }
        } else {
            self.still_since_s = None;
        }
        if !dense {
            // The rehearsals cannot cover a gap.
            self.rehearsals = [None; REHEARSALS];
            return 0.0;
        }
        // Only samples dense enough to integrate carry the speed (not a 1 Hz log's).
        self.heard_t_s = Some(a.t_s);
        self.integral_mps += a.forward_mps2 * dt;
        self.integrated_s += dt;
        let stopped = self.stopped(a.t_s);
        for r in self.rehearsals.iter_mut().flatten() {
            r.sample(a.forward_mps2, dt, stopped);
        }
        match self.bias_mps2 {
            Some(b) => banded(&mut self.smoothed_mps2, a.forward_mps2 - b, dt),
            None => 0.0,
        }
    }

    /// Whether the vehicle has stood still long enough at `t_s` for a stop.
    pub(super) fn stopped(&self, t_s: f64) -> bool {
        self.still_since_s
            .is_some_and(|t0| t_s - t0 >= STILL_HOLD_S)
    }

    /// The mark `back` from the newest (0: the newest).
    fn mark(&self, back: usize) -> Mark {
        self.marks[(self.marks_head + MARKS - 1 - back) % MARKS]
    }

    /// Takes the GNSS speed `v_mps` of a fix taken at `t_s`: the bias from the specific
    /// force's integral against the speed's change since the mark about [`BIAS_WINDOW_S`]
    /// back; the rehearsals that end here are scored and a new one may start.
    pub(super) fn at_fix(&mut self, t_s: f64, v_mps: f64) {
        if self.last_t_s.is_none() || !v_mps.is_finite() {
            return;
        }
        match self.last_fix {
            Some((t0, v0)) if t_s - t0 <= 5.0 => {
                self.gnss_dist_m += 0.5 * (v0 + v_mps) * (t_s - t0).max(0.0);
            }
            _ => {
                // A gap in the fixes: the speed's change and the distance across it are
                // not known well.
                self.marks_len = 0;
                self.rehearsals = [None; REHEARSALS];
            }
        }
        self.last_fix = Some((t_s, v_mps));
        if self.marks_len > 0 && t_s - self.mark(0).t_s < 1.0 {
            return;
        }
        // The oldest mark within the window.
        let old = (0..self.marks_len)
            .rev()
            .map(|back| self.mark(back))
            .find(|m| t_s - m.t_s <= BIAS_WINDOW_S);
        if let Some(m) = old {
            let span = t_s - m.t_s;
            // The samples must cover the span (no gap in them).
            let covered = self.integrated_s - m.integrated_s >= 0.9 * span;
            if span >= BIAS_MIN_SPAN_S && covered {
                let b = ((self.integral_mps - m.integral_mps) - (v_mps - m.v_mps)) / span;
                if b.is_finite() {
                    self.bias_mps2 = Some(b);
                }
            }
        }
        self.marks[self.marks_head] = Mark {
            t_s,
            integral_mps: self.integral_mps,
            integrated_s: self.integrated_s,
            v_mps,
        };
        self.marks_head = (self.marks_head + 1) % MARKS;
        self.marks_len = (self.marks_len + 1).min(MARKS);
        self.rehearse(t_s, v_mps);
    }

    /// Scores the rehearsals [`HORIZON_S`] old and starts one every [`REHEARSAL_EVERY_S`].
    fn rehearse(&mut self, t_s: f64, v_mps: f64) {
        for slot in 0..REHEARSALS {
            let Some(r) = self.rehearsals[slot] else {
                continue;
            };
            let span = t_s - r.start_t_s;
            if span < HORIZON_S {
                continue;
            }
            self.rehearsals[slot] = None;
            let hold = r.v0_mps * span - (self.gnss_dist_m - r.gnss_dist0_m);
            self.score(t_s, r.extra_m + hold, hold);
        }
        let due = self
            .last_rehearsal_t_s
            .is_none_or(|t0| t_s - t0 >= REHEARSAL_EVERY_S);
        let (Some(b), true) = (self.bias_mps2, due) else {
            return;
        };
        if let Some(slot) = self.rehearsals.iter_mut().find(|r| r.is_none()) {
            *slot = Some(Rehearsal {
                start_t_s: t_s,
                v0_mps: v_mps,
                bias_mps2: b,
                gnss_dist0_m: self.gnss_dist_m,
                ..Rehearsal::default()
            });
            self.last_rehearsal_t_s = Some(t_s);
        }
    }

    /// One rehearsal's distance errors (m) of the accelerometer and of the held speed.
    fn score(&mut self, t_s: f64, accel_m: f64, hold_m: f64) {
        let since = self.err_t_s.map_or(REHEARSAL_EVERY_S, |t| t_s - t);
        self.err_t_s = Some(t_s);
        // A running mean (the prior one sample among them) until the window is full.
        self.err_n = self.err_n.saturating_add(1);
        let g = (since / ERROR_WINDOW_S)
            .max(1.0 / f64::from(self.err_n + 1))
            .clamp(0.0, 1.0);
        self.accel_err_m2 += g * (accel_m * accel_m - self.accel_err_m2);
        self.hold_err_m2 += g * (hold_m * hold_m - self.hold_err_m2);
        self.cross_err_m2 += g * (accel_m * hold_m - self.cross_err_m2);
    }

    /// The bias is not to be trusted (the speed it carried disagreed with the receiver's):
    /// it is learned afresh, and the rehearsals under way are dropped.
    pub(super) fn forget_bias(&mut self) {
        self.bias_mps2 = None;
        self.marks_len = 0;
        self.rehearsals = [None; REHEARSALS];
        self.smoothed_mps2 = 0.0;
    }

    /// Whether the bias is known (the accelerometer then carries the speed).
    pub(super) fn bias_known(&self) -> bool {
        self.bias_mps2.is_some()
    }

    /// The accelerometer's weight against the held speed, and the speed's random walk in an
    /// outage, (m/s)²/s (module docs).
    pub(super) fn blend(&self) -> (f64, f64) {
        let (a, h, c) = (self.accel_err_m2, self.hold_err_m2, self.cross_err_m2);
        let den = h + a - 2.0 * c;
        let w = if den > 0.0 {
            ((h - c) / den).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let var = (1.0 - w) * (1.0 - w) * h + w * w * a + 2.0 * w * (1.0 - w) * c;
        let t = HORIZON_S;
        (w, 3.0 * var.max(0.0) / (t * t * t))
    }

    /// `q` in an outage while the accelerometer carries the speed: the speed's random walk
    /// of [`Self::blend`].
    pub(super) fn in_outage(&self, q: &ProcessNoise) -> ProcessNoise {
        ProcessNoise {
            accel: self.blend().1,
            ..*q
        }
    }
}

impl Fusion {
    /// An accelerometer sample: ignored while a speed sensor is heard; else its change of
    /// speed (weighed against the held speed, [`AccelSpeed::blend`]) waits for the next
    /// prediction. Returns `Accepted` when the sample takes a step of its own (the caller
    /// takes it): when the state is [`STEP_S`] old (nothing else moves it, as with GNSS
    /// alone in an outage), or for a stop's zero-velocity update.
    pub(super) fn push_accel(&mut self, a: &AccelObs, t: f64) -> Outcome {
        if self.speed_sensor_recent(t) {
            return Outcome::Ignored;
        }
        let dv = self.accel_speed.sample(a);
        let (w, _) = self.accel_speed.blend();
        let Some(core) = &mut self.core else {
            return Outcome::Ignored;
        };
        // Along the direction of travel: the bias was learned against the receiver's speed,
        // which has no sign (a filter driving backwards, its heading turned round, must not
        // speed up when the vehicle brakes). From rest the vehicle pulls away forward: a
        // speed a hair below zero after a stop is no reverse.
        let along = if core.state.x[V] < -REVERSE_MPS {
            -1.0
        } else {
            1.0
        };
        core.pending_dv_mps += along * w * dv;
        let zupt = self.accel_speed.stopped(t)
            && core.state.x[V].abs() < ZUPT_MAX_SPEED_MPS
            && self
                .accel_speed
                .last_zupt_t_s
                .is_none_or(|t0| t - t0 >= ZUPT_INTERVAL_S);
        self.accel_speed.zupt_due = zupt;
        if zupt {
            self.accel_speed.last_zupt_t_s = Some(t);
        }
        if zupt || t - core.state.t_s >= STEP_S {
            Outcome::Accepted
        } else {
            Outcome::Ignored
        }
    }

    /// The step of an accelerometer sample, predicted to its time: the zero-velocity update
    /// of a stop the accelerometer saw (and no turning either), if one is due.
    pub(super) fn accel_step(&self, core: &mut Core, t_s: f64) -> Result<(), Rejection> {
        if !self.accel_speed.zupt_due {
            return Ok(());
        }
        let m = update_speed::zero_speed(&core.state.x, ZUPT_SIGMA_MPS * ZUPT_SIGMA_MPS);
        apply(core, &m, self.gates.one)?;
        self.zero_rate(core, t_s);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(t_s: f64, forward_mps2: f64, still: bool) -> AccelObs {
        AccelObs {
            t_s,
            forward_mps2,
            still,
        }
    }

    #[test]
    fn the_bias_is_what_the_gnss_speed_does_not_explain() {
        // 0.5 m/s² of acceleration, read with 0.2 m/s² of bias, for 30 s at 20 Hz.
        let mut s = AccelSpeed::default();
        for i in 0..=600 {
            let t = i as f64 * 0.05;
            s.sample(&obs(t, 0.7, false));
            if i % 20 == 0 {
                s.at_fix(t, 0.5 * t);
            }
        }
        let b = s.bias_mps2.expect("learned");
        assert!((b - 0.2).abs() < 1e-6, "bias {b}");
        // Now each sample's change of speed is its acceleration.
        let dv = s.sample(&obs(30.05, 0.7, false));
        assert!((dv - 0.5 * 0.05).abs() < 1e-9, "dv {dv}");
    }

    #[test]
    fn a_stop_takes_the_slope_it_stands_on() {
        let mut s = AccelSpeed::default();
        assert!(!s.bias_known());
        for i in 0..=100 {
            s.sample(&obs(i as f64 * 0.05, -0.3, true));
        }
        assert!(s.stopped(5.0));
        assert!((s.bias_mps2.expect("learned") + 0.3).abs() < 1e-9);
        s.sample(&obs(5.05, 1.0, false));
        assert!(!s.stopped(5.05));
    }

    #[test]
    fn a_gap_is_not_integrated_across() {
        let mut s = AccelSpeed {
            bias_mps2: Some(0.0),
            ..AccelSpeed::default()
        };
        s.sample(&obs(0.0, 5.0, false));
        assert_eq!(s.sample(&obs(10.0, 5.0, false)), 0.0);
        assert_eq!(s.heard_t_s, None);
        assert!((s.sample(&obs(10.1, 5.0, false)) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn cruising_is_inside_the_dead_band() {
        let mut s = AccelSpeed {
            bias_mps2: Some(0.0),
            ..AccelSpeed::default()
        };
        let mut dv = 0.0;
        for i in 0..200 {
            dv += s.sample(&obs(f64::from(i) * 0.05, 0.3, false));
        }
        assert_eq!(dv, 0.0);
        // Braking at 2 m/s² for 2 s: all of it once the low-pass has shown it (0.35 s).
        let mut dv = 0.0;
        for i in 200..240 {
            dv += s.sample(&obs(f64::from(i) * 0.05, -2.0, false));
        }
        assert!((-4.0..=-3.2).contains(&dv), "{dv}");
    }

    /// A drive at 20 Hz with fixes at 1 Hz: speed `v(t)`, and the forward specific force
    /// `f(t)` the accelerometer reads.
    fn drive(s: &mut AccelSpeed, t_end_s: f64, v: impl Fn(f64) -> f64, f: impl Fn(f64) -> f64) {
        let n = (t_end_s / 0.05).round() as u32;
        for i in 0..=n {
            let t = f64::from(i) * 0.05;
            s.sample(&obs(t, f(t), v(t) < 0.01));
            if i % 20 == 0 {
                s.at_fix(t, v(t));
            }
        }
    }

    #[test]
    fn stops_and_starts_trust_the_accelerometer_and_a_cruise_on_changing_slopes_does_not() {
        // A minute's cycle: 20 s pulling away at 1 m/s² to 20 m/s, 20 s braking to rest,
        // 20 s stopped; the accelerometer reads the acceleration and 0.1 m/s² of bias.
        let cycle = |t: f64| t.rem_euclid(60.0);
        let v = |t: f64| match cycle(t) {
            c if c < 20.0 => c,
            c if c < 40.0 => 40.0 - c,
            _ => 0.0,
        } * 1.0;
        let a = |t: f64| match cycle(t) {
            c if c < 20.0 => 1.0,
            c if c < 40.0 => -1.0,
            _ => 0.0,
        };
        let mut city = AccelSpeed::default();
        drive(&mut city, 900.0, v, |t| a(t) + 0.1);
        let (w, q) = city.blend();
        assert!(w > 0.9 && q.is_finite(), "city: w {w}, q {q}");
        // 25 m/s on a road whose slope changes by ±3 % every 15 s: the bias the accelerometer
        // learned is always a slope behind.
        let slope = |t: f64| {
            if (t / 15.0).floor() as i64 % 2 == 0 {
                0.3
            } else {
                -0.3
            }
        };
        let mut hills = AccelSpeed::default();
        drive(&mut hills, 900.0, |_| 25.0, slope);
        let (w, q) = hills.blend();
        assert!(w < 0.2 && q > 0.0, "hills: w {w}, q {q}");
    }
}
