//! A sensor that is wrong gets demoted, not trusted (policy only; the window statistics
//! are [`agreement`](crate::filter::agreement)'s).
//!
//! Every aiding stream is tested against GNSS while GNSS is good, over a window of the last
//! 16 pairs rather than sample by sample (each sample's own gate sees only its innovation,
//! against a state the stream itself has pulled):
//!
//! - **compass against course:** the circular spread of `compass − course` about its mean,
//!   at fixes at least 1 s apart while driving straight at 5 m/s or more. A heading bias
//!   (mounting, declination) is a constant difference and does not count; a device turning
//!   in the driver's hand does.
//! - **wheel speed against GNSS speed:** the RMS difference after the best scale, relative to
//!   the speed, at fixes at least 1 s apart at 3 m/s or more; a scale outside 0.5–2 counts
//!   as disagreement too. Each fix is paired with the median of the last wheel readings, so
//!   that a lone spike (the gate's business) does not count.
//! - **gyro against course rate:** the mean gyro rate between two fixes 1–3 s apart (at
//!   5 m/s or more) against the course rate over the same interval, after the best bias and
//!   scale; a scale outside 0.5–1.5 (a reversed sign: −1) counts as disagreement once the
//!   window holds turns, and only a window with turns can reinstate a demoted gyro.
//!
//! A stream beyond its limit (`FusionSettings::demote_*`) is demoted: its samples are
//! rejected as [`Rejection::Demoted`](crate::filter::Rejection::Demoted), counted, and the
//! filter runs as without that sensor. The test goes on with the demoted stream's readings,
//! and the stream is reinstated once it has stayed within half its limit for a whole
//! window of fresh pairs. Without GNSS (a tunnel) nothing changes. A demoted stream never
//! touches the filter, so it cannot make it reject good fixes; and a compass is fused only
//! once its first window has agreed, so that a loose one never steers the filter at all.

use crate::angle::wrap_rad_pi;
use crate::filter::agreement::{PairWindow, WINDOW};
use crate::filter::settings::FusionSettings;
use crate::filter::{Counters, Input, SourceCounters};
use crate::gnss::GnssFix;

/// A reading is paired with a fix at most this far away in time, s.
const MAX_PAIR_AGE_S: f64 = 0.5;
/// Pairs of one stream are at least this far apart, s (so that 10 Hz fixes do not fill a
/// window in two seconds of correlated readings).
const MIN_PAIR_SPACING_S: f64 = 1.0;
/// The compass is compared with the course from this GNSS speed on, m/s.
const COMPASS_MIN_SPEED_MPS: f64 = 5.0;
/// ... and while the course turns slower than this, rad/s (the compass and the course
/// disagree in turns by their lags).
const COMPASS_MAX_COURSE_RATE_RAD_S: f64 = 0.05;
/// Consecutive fixes further apart than this do not give a course rate for that test, s.
const MAX_COURSE_RATE_GAP_S: f64 = 2.0;
/// The wheel speed is compared with the GNSS speed from this speed on, m/s.
const SPEED_MIN_MPS: f64 = 3.0;
/// Wheel speed scales outside this range disagree whatever the residual.
const SPEED_SCALE_RANGE: (f64, f64) = (0.5, 2.0);
/// The gyro is compared with the course rate from this GNSS speed on, m/s.
const GYRO_MIN_SPEED_MPS: f64 = 5.0;
/// The course rate is taken over intervals this long, s.
const GYRO_INTERVAL_S: (f64, f64) = (1.0, 3.0);
/// Gyro scales outside this range disagree, once the window's course rates spread by at
/// least [`GYRO_MIN_TURN_SPREAD_RAD_S`].
const GYRO_SCALE_RANGE: (f64, f64) = (0.5, 1.5);
/// Spread of the course rates that determines the gyro's scale, rad/s.
const GYRO_MIN_TURN_SPREAD_RAD_S: f64 = 0.05;

/// Wheel readings the median at a fix is taken over.
const RECENT: usize = 9;

/// One stream's standing: demoted or not, and how often it was.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Standing {
    demoted: bool,
    demotions: u64,
    /// Readings ignored while demoted.
    ignored: u64,
    /// Consecutive judgements within half the limit while demoted.
    good_run: u32,
    /// Whether a full window has been judged.
    judged: bool,
}

/// A demoted stream is reinstated after this many consecutive judgements within half its
/// limit: a window full of fresh pairs that all agree, not a quiet moment of a device
/// that wanders.
const REINSTATE_AFTER: u32 = WINDOW as u32;

impl Standing {
    /// Demotes on `bad`; reinstates after [`REINSTATE_AFTER`] `good`s in a row (within half
    /// the limit).
    fn judge(&mut self, bad: bool, good: bool) {
        self.judged = true;
        if !self.demoted {
            if bad {
                self.demoted = true;
                self.demotions = self.demotions.saturating_add(1);
                self.good_run = 0;
            }
            return;
        }
        self.good_run = if good { self.good_run + 1 } else { 0 };
        if self.good_run >= REINSTATE_AFTER {
            self.demoted = false;
            self.good_run = 0;
        }
    }

    /// Whether a reading now is ignored (and counts it if so).
    fn ignore(&mut self) -> bool {
        if self.demoted {
            self.ignored = self.ignored.saturating_add(1);
        }
        self.demoted
    }

    fn annotate(&self, c: &mut SourceCounters) {
        c.demoted = self.ignored;
        c.demotions = self.demotions;
        c.demoted_now = self.demoted;
    }
}

/// The agreement of each aiding stream with GNSS, and which are demoted.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Demotion {
    compass: Standing,
    compass_pairs: PairWindow,
    compass_reading: Option<(f64, f64)>,
    compass_pair_t_s: Option<f64>,
    speed: Standing,
    speed_pairs: PairWindow,
    /// The latest wheel readings: time, |speed|.
    wheel_readings: PairWindow<RECENT>,
    speed_pair_t_s: Option<f64>,
    gyro: Standing,
    gyro_pairs: PairWindow,
    /// The fix the current course-rate interval starts at: time, course (rad).
    gyro_anchor: Option<(f64, f64)>,
    gyro_sum_rad_s: f64,
    gyro_n: u32,
    /// The previous fix with a course: time, course (rad).
    last_course: Option<(f64, f64)>,
}

/// What becomes of an input, by its stream's standing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Verdict {
    /// Fuse it.
    Use,
    /// A compass reading before the compass's first window has been judged: kept for the
    /// heading bias's start, not fused (a compass earns trust before it steers the filter,
    /// unless `heading_bias_init_deg` vouches for it).
    Wait,
    /// From a demoted stream: rejected as `Demoted`.
    Ignore,
}

impl Verdict {
    fn of(ignored: bool) -> Self {
        if ignored {
            Verdict::Ignore
        } else {
            Verdict::Use
        }
    }
}

impl Demotion {
    /// Takes in one input (finite, in time order) and says what becomes of it.
    pub(super) fn observe(&mut self, input: &Input, s: &FusionSettings) -> Verdict {
        match input {
            Input::Heading(h) => {
                if !h.flags.heading_undefined {
                    self.compass_reading = Some((h.t_s, h.heading.deg().to_radians()));
                }
                let waits = !self.compass.judged
                    && s.heading_bias_init_deg.is_none()
                    && s.demote_heading_spread_deg.is_finite();
                match Verdict::of(self.compass.ignore()) {
                    Verdict::Use if waits => Verdict::Wait,
                    v => v,
                }
            }
            Input::Speed { t_s, mps } => {
                self.wheel_readings.push(*t_s, mps.abs());
                Verdict::of(self.speed.ignore())
            }
            Input::YawRate { rad_s, .. } => {
                if self.gyro_anchor.is_some() {
                    self.gyro_sum_rad_s += rad_s;
                    self.gyro_n = self.gyro_n.saturating_add(1);
                }
                Verdict::of(self.gyro.ignore())
            }
            Input::Fix(f) => {
                self.fix(f, s);
                Verdict::Use
            }
            Input::Accel(_) => Verdict::Use,
        }
    }

    /// Writes each stream's standing into `c`.
    pub(super) fn annotate(&self, c: &mut Counters) {
        self.compass.annotate(&mut c.heading);
        self.speed.annotate(&mut c.speed);
        self.gyro.annotate(&mut c.yaw_rate);
    }

    fn fix(&mut self, f: &GnssFix, s: &FusionSettings) {
        let moving = f.speed_mps.filter(|v| v.is_finite() && *v >= 0.0);
        let course = f.course_deg.filter(|c| c.is_finite()).map(f64::to_radians);
        if let Some(g) = moving {
            self.speed_against(f.t_s, g, s);
        }
        match (moving, course) {
            (Some(g), Some(c)) => {
                let rate = self.last_course.and_then(|(t0, c0)| {
                    let dt = f.t_s - t0;
                    (dt > 0.0 && dt <= MAX_COURSE_RATE_GAP_S).then(|| wrap_rad_pi(c - c0) / dt)
                });
                self.compass_against(f.t_s, g, c, rate, s);
                self.gyro_against(f.t_s, g, c, s);
                self.last_course = Some((f.t_s, c));
            }
            _ => {
                self.last_course = None;
                self.gyro_anchor = None;
            }
        }
    }

    fn spaced(last: Option<f64>, t_s: f64) -> bool {
        last.is_none_or(|p| t_s - p >= MIN_PAIR_SPACING_S)
    }

    fn fresh(reading: Option<(f64, f64)>, t_s: f64) -> Option<f64> {
        reading
            .filter(|(t, _)| (t_s - t).abs() <= MAX_PAIR_AGE_S)
            .map(|(_, v)| v)
    }

    fn compass_against(
        &mut self,
        t_s: f64,
        speed_mps: f64,
        course_rad: f64,
        course_rate_rad_s: Option<f64>,
        s: &FusionSettings,
    ) {
        let straight = course_rate_rad_s.is_some_and(|r| r.abs() <= COMPASS_MAX_COURSE_RATE_RAD_S);
        let Some(compass) = Self::fresh(self.compass_reading, t_s) else {
            return;
        };
        if speed_mps < COMPASS_MIN_SPEED_MPS
            || !straight
            || !Self::spaced(self.compass_pair_t_s, t_s)
        {
            return;
        }
        self.compass_pair_t_s = Some(t_s);
        self.compass_pairs.push(course_rad, compass);
        if !self.compass_pairs.is_full() {
            return;
        }
        let Some(spread) = self.compass_pairs.circular_spread_rad() else {
            return;
        };
        let limit = s.demote_heading_spread_deg.to_radians();
        self.compass.judge(spread > limit, spread < 0.5 * limit);
    }

    fn speed_against(&mut self, t_s: f64, gnss_mps: f64, s: &FusionSettings) {
        let Some(wheel) = self.wheel_readings.median_y_near(t_s, MAX_PAIR_AGE_S) else {
            return;
        };
        if gnss_mps < SPEED_MIN_MPS || !Self::spaced(self.speed_pair_t_s, t_s) {
            return;
        }
        self.speed_pair_t_s = Some(t_s);
        self.speed_pairs.push(gnss_mps, wheel);
        if !self.speed_pairs.is_full() {
            return;
        }
        let Some((k, rel)) = self.speed_pairs.scale_fit() else {
            return;
        };
        let limit = s.demote_speed_rel_rms;
        let scale_ok = (SPEED_SCALE_RANGE.0..=SPEED_SCALE_RANGE.1).contains(&k);
        self.speed
            .judge(!scale_ok || rel > limit, scale_ok && rel < 0.5 * limit);
    }

    fn gyro_against(&mut self, t_s: f64, speed_mps: f64, course_rad: f64, s: &FusionSettings) {
        if speed_mps < GYRO_MIN_SPEED_MPS {
            self.gyro_anchor = None;
            return;
        }
        let Some((t0, c0)) = self.gyro_anchor else {
            self.anchor_gyro(t_s, course_rad);
            return;
        };
        let dt = t_s - t0;
        if dt < GYRO_INTERVAL_S.0 {
            return;
        }
        if dt <= GYRO_INTERVAL_S.1 && self.gyro_n >= 2 {
            let course_rate = wrap_rad_pi(course_rad - c0) / dt;
            let gyro = self.gyro_sum_rad_s / f64::from(self.gyro_n);
            self.gyro_pairs.push(course_rate, gyro);
            if self.gyro_pairs.is_full() {
                if let Some(fit) = self.gyro_pairs.line_fit() {
                    let limit = s.demote_yaw_rate_rms_rad_s;
                    let turns = fit.x_spread >= GYRO_MIN_TURN_SPREAD_RAD_S;
                    let scale_ok = (GYRO_SCALE_RANGE.0..=GYRO_SCALE_RANGE.1).contains(&fit.slope);
                    if turns || fit.rms > limit {
                        self.gyro.judge(
                            (turns && !scale_ok) || fit.rms > limit,
                            turns && scale_ok && fit.rms < 0.5 * limit,
                        );
                    }
                    // Straight driving says nothing of the scale (nor of a sign): no verdict.
                }
            }
        }
        self.anchor_gyro(t_s, course_rad);
    }

    fn anchor_gyro(&mut self, t_s: f64, course_rad: f64) {
        self.gyro_anchor = Some((t_s, course_rad));
        self.gyro_sum_rad_s = 0.0;
        self.gyro_n = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compass::{Heading, MagneticHeading};
    use crate::filter::HeadingObs;

    /// A straight drive east at 15 m/s with a fix a second, and the readings `reading(i)`
    /// put in 0.1 s before each fix. Returns the demotion after `n` fixes.
    fn drive(n: usize, mut reading: impl FnMut(usize, f64) -> Vec<Input>) -> Demotion {
        let s = FusionSettings::default();
        let mut d = Demotion::default();
        for i in 0..n {
            let t = i as f64;
            for input in reading(i, t - 0.1) {
                d.observe(&input, &s);
            }
            let mut fix = GnssFix::new(t, 48.0, 11.0 + 2e-4 * t);
            fix.speed_mps = Some(15.0);
            fix.course_deg = Some(90.0);
            d.observe(&Input::Fix(fix), &s);
        }
        d
    }

    fn heading(t_s: f64, deg: f64) -> Input {
        Input::Heading(HeadingObs {
            t_s,
            heading: Heading::Magnetic(MagneticHeading::from_deg(deg)),
            sigma_deg: f64::NAN,
            flags: Default::default(),
        })
    }

    #[test]
    fn a_compass_with_a_constant_bias_is_trusted() {
        let mut d = drive(60, |i, t| {
            vec![heading(t, 70.0 + if i % 2 == 0 { 2.0 } else { -2.0 })]
        });
        assert!(!d.compass.demoted);
        assert_eq!(
            d.observe(&heading(60.0, 70.0), &FusionSettings::default()),
            Verdict::Use
        );
    }

    #[test]
    fn a_compass_that_turns_in_the_hand_is_demoted_and_reinstated() {
        // Offsets spread over ±100° for 40 s, then a fixed compass again.
        let d = drive(100, |i, t| {
            let off = if i < 40 {
                ((i * 7919) % 200) as f64 - 100.0
            } else {
                3.0
            };
            vec![heading(t, 90.0 + off)]
        });
        assert_eq!(d.compass.demotions, 1);
        assert!(!d.compass.demoted, "agrees again after the hand let go");
        let mut c = Counters::default();
        d.annotate(&mut c);
        assert_eq!(c.heading.demotions, 1);
        let mut d = drive(40, |i, t| vec![heading(t, ((i * 137) % 360) as f64)]);
        assert!(d.compass.demoted);
        let ignored = d.compass.ignored;
        assert!(ignored > 0, "the readings after the demotion were ignored");
        assert_eq!(
            d.observe(&heading(40.0, 0.0), &FusionSettings::default()),
            Verdict::Ignore
        );
        assert_eq!(d.compass.ignored, ignored + 1);
    }

    #[test]
    fn a_scaled_odometer_is_trusted_and_a_random_one_is_not() {
        let d = drive(40, |_, t| {
            vec![Input::Speed {
                t_s: t,
                mps: 1.08 * 15.0,
            }]
        });
        assert!(!d.speed.demoted);
        let d = drive(40, |i, t| {
            vec![Input::Speed {
                t_s: t,
                mps: if i % 2 == 0 { 5.0 } else { 25.0 },
            }]
        });
        assert!(d.speed.demoted);
        let d = drive(40, |_, t| {
            vec![Input::Speed {
                t_s: t,
                mps: 15.0 / 3.0,
            }]
        });
        assert!(d.speed.demoted, "a scale of 1/3 is not an odometer's error");
    }

    #[test]
    fn a_spike_at_every_fix_is_left_to_the_gate() {
        // Five readings before each fix, the last (nearest the fix) 50 % high.
        let d = drive(40, |_, t| {
            (0..5)
                .map(|k| Input::Speed {
                    t_s: t - 0.08 + 0.02 * f64::from(k),
                    mps: if k == 4 { 22.5 } else { 15.0 },
                })
                .collect()
        });
        assert!(!d.speed.demoted);
    }

    #[test]
    fn a_gyro_with_a_bias_is_trusted_and_a_noisy_one_is_not() {
        let gyro = |rad_s: f64, t: f64| {
            (0..10)
                .map(|k| Input::YawRate {
                    t_s: t - 0.9 + 0.1 * f64::from(k),
                    rad_s,
                })
                .collect::<Vec<_>>()
        };
        // Straight at a constant course: a gyro bias of 0.01 rad/s.
        let d = drive(100, |_, t| gyro(0.01, t));
        assert!(!d.gyro.demoted);
        let d = drive(100, |i, t| gyro(((i * 37) % 11) as f64 * 0.08 - 0.4, t));
        assert!(d.gyro.demoted);
    }

    #[test]
    fn without_gnss_nothing_changes() {
        let s = FusionSettings::default();
        let mut d = Demotion::default();
        for i in 0..100 {
            d.observe(&heading(f64::from(i), f64::from(i * 37 % 360)), &s);
        }
        let only_the_reading = Demotion {
            compass_reading: d.compass_reading,
            ..Demotion::default()
        };
        assert_eq!(d, only_the_reading);
    }
}
