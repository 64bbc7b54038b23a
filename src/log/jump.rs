//! Confirming forward time jumps (hazard F7): a line stamped far ahead of its stream's clock
//! is held until the lines after it tell a real pause from a corrupted stamp.
//!
//! A stamp can only be judged by its neighbours. A logger that stopped for two hours and a
//! flipped digit (`399.990` read as `3999999.990`) both put one line far ahead of the last;
//! after a pause the following lines go on from the new time, after a corruption they go on
//! from the old one. Accepting the corrupted stamp would make every later line of the stream
//! `time_backwards` (the rest of the log lost) and leave a gap of millions of seconds for a
//! replay to fill; taking every line after a real pause for a jump would lose the rest of
//! the log the same way.
//!
//! The rule, with `J` the threshold ([`ReadOptions::time_jump_s`](super::ReadOptions)),
//! `c` the stream's clock (the last accepted time) and `h` the suspect line's time:
//!
//! - A line more than `J` ahead of `c` is the *suspect*: held, its samples not yet handed on.
//!   So is the first timed line of a stream, which has no clock to be compared with.
//! - Every following timed line votes. With a clock, it *confirms* when it is at least
//!   `max((h − c)/2, h − c − J)` ahead of `c` (near `h` or after it, not near `c`) and
//!   *contradicts* otherwise. Without one (the first line), it confirms unless it is more than
//!   `J` before `h`.
//! - [`CONFIRM_LINES`] agreeing votes decide. A confirmed suspect is accepted and handed on
//!   first, in its place; a contradicted one is rejected as `time_jump` and the clock stays.
//!   Either way the lines held behind it then go through the same check in order (one of them
//!   may be the next suspect).
//! - At most [`HOLD_LINES`] lines wait behind a suspect (memory stays bounded and a live
//!   stream is held back by a few lines only); then, and at the end of the input, it is
//!   decided on the votes so far: a suspect with a clock needs more confirmations than
//!   contradictions, a first line no more contradictions than confirmations.
//!
//! Lines whose fate does not depend on the clock (rejected while parsing, comments) do not
//! wait: they are counted at once, so their rejections may be reported before the held line's
//! outcome. No sample is lost or reordered.
//!
//! Maths and bookkeeping only; the reader decides what a line's time and a stream's clock are.

use super::sentence::Tod;
use super::time::tod_ahead_s;
use std::collections::VecDeque;

/// Most lines waiting behind a suspect; then it is decided on the votes so far.
pub(crate) const HOLD_LINES: usize = 8;

/// Agreeing votes that decide at once.
pub(crate) const CONFIRM_LINES: u32 = 2;

/// A line's time, as its format's clock counts it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LineTime {
    /// Seconds on the log's own clock (the crate's `T`, GnssLogger and CSV timestamps).
    Log(f64),
    /// A receiver's time of day (plain NMEA).
    Receiver(Tod),
}

impl LineTime {
    /// How far `later` is ahead of `self`, s (negative when behind). Times of day compare as
    /// [`tod_ahead_s`] does; the two kinds never meet in one stream (0 if they do).
    pub(crate) fn ahead_s(&self, later: &LineTime) -> f64 {
        match (self, later) {
            (LineTime::Log(a), LineTime::Log(b)) => b - a,
            (LineTime::Receiver(a), LineTime::Receiver(b)) => tod_ahead_s(*a, *b),
            _ => 0.0,
        }
    }
}

/// What became of a suspect.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// The lines after it confirm it: a real pause; accept it.
    Confirmed,
    /// They go on from the old clock: reject it as `time_jump`.
    Rejected,
}

/// A decided suspect and the lines that waited behind it, in input order.
#[derive(Debug)]
pub(crate) struct Decision<T> {
    /// The verdict.
    pub verdict: Verdict,
    /// The suspect line.
    pub suspect: T,
    /// The lines held behind it, to be checked again in order.
    pub followers: VecDeque<T>,
}

#[derive(Debug)]
struct Held<T> {
    suspect: T,
    t: LineTime,
    clock: Option<LineTime>,
    followers: VecDeque<T>,
    confirm: u32,
    contradict: u32,
}

/// The check: at most one suspect and [`HOLD_LINES`] followers at a time.
#[derive(Debug)]
pub(crate) struct JumpGate<T> {
    jump_s: f64,
    held: Option<Held<T>>,
}

impl<T> JumpGate<T> {
    /// A check with threshold `jump_s` (s); NaN, infinite or ≤ 0 turns it off.
    pub(crate) fn new(jump_s: f64) -> Self {
        Self {
            jump_s: if jump_s.is_finite() && jump_s > 0.0 {
                jump_s
            } else {
                f64::INFINITY
            },
            held: None,
        }
    }

    /// Whether a suspect is waiting.
    pub(crate) fn is_holding(&self) -> bool {
        self.held.is_some()
    }

    /// Whether a line at `t` must wait, the stream's clock being `clock`: more than the
    /// threshold ahead of it, or the stream's first timed line.
    pub(crate) fn is_suspect(&self, clock: Option<&LineTime>, t: &LineTime) -> bool {
        if !self.jump_s.is_finite() {
            return false;
        }
        match clock {
            Some(c) => c.ahead_s(t) > self.jump_s,
            None => true,
        }
    }

    /// Holds `item`, a suspect at `t` (the caller checked [`Self::is_suspect`] and that
    /// nothing is held); `Err(item)` when a suspect is already waiting.
    ///
    /// # Errors
    /// The item back, when a suspect is already held.
    pub(crate) fn hold(&mut self, item: T, t: LineTime, clock: Option<LineTime>) -> Result<(), T> {
        if self.held.is_some() {
            return Err(item);
        }
        self.held = Some(Held {
            suspect: item,
            t,
            clock,
            followers: VecDeque::with_capacity(HOLD_LINES),
            confirm: 0,
            contradict: 0,
        });
        Ok(())
    }

    /// Whether a follower at `y` confirms the held suspect.
    fn confirms(&self, h: &Held<T>, y: &LineTime) -> bool {
        match &h.clock {
            Some(c) => {
                let gap = c.ahead_s(&h.t);
                c.ahead_s(y) >= (0.5 * gap).max(gap - self.jump_s)
            }
            None => h.t.ahead_s(y) >= -self.jump_s,
        }
    }

    /// A line after the suspect, `t` its time if it has one; the decision when this line
    /// settles it.
    ///
    /// # Errors
    /// The item back, when no suspect is held.
    pub(crate) fn follow(
        &mut self,
        item: T,
        t: Option<&LineTime>,
    ) -> Result<Option<Decision<T>>, T> {
        let Some(mut h) = self.held.take() else {
            return Err(item);
        };
        if let Some(y) = t {
            if self.confirms(&h, y) {
                h.confirm += 1;
            } else {
                h.contradict += 1;
            }
        }
        h.followers.push_back(item);
        let verdict = if h.confirm >= CONFIRM_LINES {
            Some(Verdict::Confirmed)
        } else if h.contradict >= CONFIRM_LINES {
            Some(Verdict::Rejected)
        } else if h.followers.len() >= HOLD_LINES {
            Some(Self::on_votes(&h))
        } else {
            None
        };
        Ok(match verdict {
            Some(v) => Some(Self::decided(h, v)),
            None => {
                self.held = Some(h);
                None
            }
        })
    }

    /// Decides the waiting suspect on the votes so far (the end of the input); `None` when
    /// nothing is held.
    pub(crate) fn force(&mut self) -> Option<Decision<T>> {
        let h = self.held.take()?;
        let v = Self::on_votes(&h);
        Some(Self::decided(h, v))
    }

    fn on_votes(h: &Held<T>) -> Verdict {
        let confirmed = if h.clock.is_some() {
            h.confirm > h.contradict
        } else {
            h.contradict <= h.confirm
        };
        if confirmed {
            Verdict::Confirmed
        } else {
            Verdict::Rejected
        }
    }

    fn decided(h: Held<T>, verdict: Verdict) -> Decision<T> {
        Decision {
            verdict,
            suspect: h.suspect,
            followers: h.followers,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(t: f64) -> LineTime {
        LineTime::Log(t)
    }

    #[test]
    fn a_lone_stamp_far_ahead_is_contradicted() {
        let mut g = JumpGate::new(5.0);
        let c = log(200.0);
        assert!(!g.is_suspect(Some(&c), &log(204.0)));
        assert!(g.is_suspect(Some(&c), &log(3_999_999.99)));
        g.hold(0, log(3_999_999.99), Some(c)).unwrap();
        assert!(g.follow(1, Some(&log(200.01))).unwrap().is_none());
        let d = g.follow(2, Some(&log(200.02))).unwrap().unwrap();
        assert_eq!(d.verdict, Verdict::Rejected);
        assert_eq!((d.suspect, Vec::from(d.followers)), (0, vec![1, 2]));
        assert!(!g.is_holding());
    }

    #[test]
    fn a_pause_is_confirmed_by_the_lines_after_it() {
        let mut g = JumpGate::new(5.0);
        let c = log(200.0);
        g.hold(0, log(7400.0), Some(c)).unwrap();
        // Untimed lines wait without voting.
        assert!(g.follow(1, None).unwrap().is_none());
        assert!(g.follow(2, Some(&log(7399.5))).unwrap().is_none());
        let d = g.follow(3, Some(&log(7400.1))).unwrap().unwrap();
        assert_eq!(d.verdict, Verdict::Confirmed);
        assert_eq!(Vec::from(d.followers), vec![1, 2, 3]);
    }

    #[test]
    fn small_jumps_are_judged_by_the_midpoint() {
        // 6 s ahead with a 5 s threshold: a line 1.5 s after the clock continues the old
        // timeline even though it is within 5 s of the suspect.
        let g: JumpGate<u8> = JumpGate::new(5.0);
        let h = Held {
            suspect: 0,
            t: log(106.0),
            clock: Some(log(100.0)),
            followers: VecDeque::new(),
            confirm: 0,
            contradict: 0,
        };
        assert!(!g.confirms(&h, &log(101.5)));
        assert!(g.confirms(&h, &log(103.0)));
        assert!(g.confirms(&h, &log(1e9)));
    }

    #[test]
    fn the_first_line_needs_no_confirmation_only_no_contradiction() {
        let mut g = JumpGate::new(5.0);
        assert!(g.is_suspect(None, &log(0.0)));
        g.hold(0, log(0.0), None).unwrap();
        let d = g.force().unwrap();
        assert_eq!(d.verdict, Verdict::Confirmed);
        // A first line far ahead of the ones after it.
        g.hold(0, log(3_999_999.99), None).unwrap();
        g.follow(1, Some(&log(0.01))).unwrap();
        let d = g.follow(2, Some(&log(0.02))).unwrap().unwrap();
        assert_eq!(d.verdict, Verdict::Rejected);
    }

    #[test]
    fn the_hold_is_bounded_and_unconfirmed_suspects_are_rejected() {
        let mut g = JumpGate::new(5.0);
        g.hold(0usize, log(1e6), Some(log(0.0))).unwrap();
        for k in 1..HOLD_LINES {
            assert!(g.follow(k, None).unwrap().is_none());
        }
        let d = g.follow(HOLD_LINES, None).unwrap().unwrap();
        assert_eq!(d.verdict, Verdict::Rejected);
        assert_eq!(d.followers.len(), HOLD_LINES);
        // At the end of the input with one confirmation: accepted.
        g.hold(0, log(1e6), Some(log(0.0))).unwrap();
        g.follow(1, Some(&log(1e6 + 1.0))).unwrap();
        assert_eq!(g.force().unwrap().verdict, Verdict::Confirmed);
        assert!(g.force().is_none());
    }

    #[test]
    fn off_when_the_threshold_is_not_a_positive_number() {
        for j in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
            let g: JumpGate<u8> = JumpGate::new(j);
            assert!(!g.is_suspect(None, &log(0.0)));
            assert!(!g.is_suspect(Some(&log(0.0)), &log(1e12)));
        }
    }

    #[test]
    fn misuse_hands_the_item_back() {
        let mut g = JumpGate::new(5.0);
        assert_eq!(g.follow(7, None).unwrap_err(), 7);
        g.hold(1, log(10.0), None).unwrap();
        assert_eq!(g.hold(2, log(11.0), None).unwrap_err(), 2);
    }
}
