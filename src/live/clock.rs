//! One clock for merged inputs, and the stream's "now" for epochs that no input makes due.
//!
//! # Clocks of the inputs
//! Plain NMEA, gpsd, GnssLogger and CSV records are stamped with UTC (seconds since the Unix
//! epoch); the crate's own log with its logger's `T`, which may be Unix time (a logger on
//! an NTP-synced clock) or time since the logger started. Inputs are taken to share one
//! clock, except a log-format input whose `T` is more than [`SAME_CLOCK_S`] from the UTC
//! inputs' clock when it first arrives (a logger counting from its start): with
//! [`Align::Auto`] its records are moved onto the UTC clock by arrival, by the offset
//! `min (UTC now at arrival − T)` over the last [`WINDOW_S`] of arrivals (the least-delayed
//! arrivals tell the offset; the window follows the drift between the two clocks). Until a
//! UTC input has given a clock, such records cannot be placed and are counted `unaligned`.
//! The offset carries the UTC inputs' delivery delay: the less they lag (an epoch assembler
//! that closes at the end of the receiver's cycle), the closer the alignment.
//!
//! # Now
//! Each input with a clock rate ρ (1 for live sources, the pace for paced files, none for
//! files read as fast as possible) relates host time `h` to its records' times `t` by
//! `t ≈ ρ·h − lag`, where `lag = min (ρ·h − t)` over the last [`WINDOW_S`] of arrivals: the
//! UTC inputs' [`StreamClock::now`] (the time of a record that would arrive now with the
//! least delay seen) is what the alignment above measures against.
//!
//! Epochs that no input makes due are written by [`StreamClock::silent_now`]: the newest
//! record's time plus ρ × the host time since it arrived. It passes an epoch only when no
//! newer record has come for as long as the stream takes to get there, so it writes epochs
//! through a silence of every input (the position goes on), and never runs ahead of inputs
//! that are flowing: a stall of this process, or a burst after a reconnection, moves it by
//! no more than the stall.

use std::collections::VecDeque;
use std::time::Instant;

/// A log-format input within this of the UTC inputs' clock is on that clock, s.
pub(crate) const SAME_CLOCK_S: f64 = 60.0;
/// The window of the running minima, s of host time.
pub(crate) const WINDOW_S: f64 = 30.0;

/// What an input's record times are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ClockKind {
    /// UTC, seconds since the Unix epoch (NMEA, gpsd, GnssLogger, CSV).
    Utc,
    /// The crate's own log: the logger's `T`.
    Logger,
}

/// How inputs of different clocks are merged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Align {
    /// As described in the module documentation.
    #[default]
    Auto,
    /// Every input's times as they are.
    None,
}

/// The minimum of the values pushed within the last [`WINDOW_S`] (a monotonic queue).
#[derive(Debug, Clone, Default)]
pub(crate) struct WindowMin {
    q: VecDeque<(f64, f64)>,
}

impl WindowMin {
    /// Adds `v` at host time `h_s`.
    pub(crate) fn push(&mut self, h_s: f64, v: f64) {
        if !v.is_finite() {
            return;
        }
        while self.q.back().is_some_and(|(_, b)| *b >= v) {
            self.q.pop_back();
        }
        self.q.push_back((h_s, v));
        while self.q.front().is_some_and(|(h, _)| *h < h_s - WINDOW_S) && self.q.len() > 1 {
            self.q.pop_front();
        }
    }

    /// The minimum, if anything was pushed.
    pub(crate) fn min(&self) -> Option<f64> {
        self.q.front().map(|(_, v)| *v)
    }
}

#[derive(Debug, Clone)]
enum Offset {
    /// On the common clock.
    Same,
    /// Moved by arrival.
    Arrival(WindowMin),
}

#[derive(Debug, Clone)]
struct Input {
    kind: Option<ClockKind>,
    rate: f64,
    lag: WindowMin,
    offset: Option<Offset>,
}

/// The clocks of the inputs.
#[derive(Debug, Clone)]
pub(crate) struct StreamClock {
    inputs: Vec<Input>,
    start: Instant,
    align: Align,
    /// The newest record's time on the common clock, its arrival and its input's rate.
    newest: Option<(f64, Instant, f64)>,
    /// Records that could not be placed on the common clock.
    pub unaligned: u64,
}

impl StreamClock {
    /// Clocks for inputs of these rates (0: no relation to host time).
    pub(crate) fn new(rates: &[f64], align: Align) -> Self {
        Self {
            inputs: rates
                .iter()
                .map(|r| Input {
                    kind: None,
                    rate: if r.is_finite() && *r > 0.0 { *r } else { 0.0 },
                    lag: WindowMin::default(),
                    offset: None,
                })
                .collect(),
            start: Instant::now(),
            align,
            newest: None,
            unaligned: 0,
        }
    }

    fn host_s(&self, at: Instant) -> f64 {
        at.saturating_duration_since(self.start).as_secs_f64()
    }

    /// Sets what an input's times are (once its format is known).
    pub(crate) fn set_kind(&mut self, input: usize, kind: ClockKind) {
        if let Some(i) = self.inputs.get_mut(input) {
            i.kind = Some(kind);
        }
    }

    /// The common clock's now at `at` from the inputs of `kind` (any with `None`).
    fn now_of(&self, at: Instant, kind: Option<ClockKind>) -> Option<f64> {
        let h = self.host_s(at);
        self.inputs
            .iter()
            .filter(|i| i.rate > 0.0 && kind.is_none_or(|k| i.kind == Some(k)))
            .filter_map(|i| i.lag.min().map(|lag| i.rate * h - lag))
            .reduce(f64::max)
    }

    #[cfg(test)]
    /// The stream's now at `at`, once an input with a clock rate has delivered.
    pub(crate) fn now(&self, at: Instant) -> Option<f64> {
        self.now_of(at, None)
    }

    /// The newest record's time plus its input's rate × the host time since it arrived;
    /// `None` before a record from an input with a clock rate.
    pub(crate) fn silent_now(&self, at: Instant) -> Option<f64> {
        let (t, h, rate) = self.newest?;
        (rate > 0.0).then(|| t + rate * at.saturating_duration_since(h).as_secs_f64())
    }

    /// How fast [`StreamClock::silent_now`] moves per host second.
    pub(crate) fn rate(&self) -> f64 {
        self.newest.map_or(0.0, |n| n.2)
    }

    /// A record time of `input`, arrived at `at`, on the common clock; `None` when it
    /// cannot be placed yet (counted in [`StreamClock::unaligned`]).
    pub(crate) fn map(&mut self, input: usize, t_s: f64, at: Instant) -> Option<f64> {
        let h = self.host_s(at);
        let utc_now = self.now_of(at, Some(ClockKind::Utc));
        let align = self.align;
        let i = self.inputs.get_mut(input)?;
        let t = if align == Align::Auto && i.kind == Some(ClockKind::Logger) {
            match (&mut i.offset, utc_now) {
                (Some(Offset::Same), _) => t_s,
                (Some(Offset::Arrival(w)), Some(now)) => {
                    w.push(h, now - t_s);
                    t_s + w.min().unwrap_or(0.0)
                }
                (Some(Offset::Arrival(w)), None) => match w.min() {
                    Some(o) => t_s + o,
                    None => {
                        self.unaligned = self.unaligned.saturating_add(1);
                        return None;
                    }
                },
                (None, Some(now)) if (now - t_s).abs() <= SAME_CLOCK_S => {
                    i.offset = Some(Offset::Same);
                    t_s
                }
                (None, Some(now)) => {
                    let mut w = WindowMin::default();
                    w.push(h, now - t_s);
                    i.offset = Some(Offset::Arrival(w));
                    now
                }
                // No UTC clock yet: the logger's own times (the only clock there is).
                (None, None) => t_s,
            }
        } else {
            t_s
        };
        if i.rate > 0.0 {
            i.lag.push(h, i.rate * h - t);
        }
        let rate = i.rate;
        if self.newest.is_none_or(|n| t > n.0) && t.is_finite() {
            self.newest = Some((t, at, rate));
        }
        Some(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn window_min_follows_the_least_and_forgets() {
        let mut w = WindowMin::default();
        w.push(0.0, 5.0);
        w.push(1.0, 3.0);
        w.push(2.0, 4.0);
        assert_eq!(w.min(), Some(3.0));
        w.push(40.0, 9.0);
        assert_eq!(w.min(), Some(9.0));
    }

    #[test]
    fn a_logger_clock_moves_onto_utc_by_arrival() {
        let mut c = StreamClock::new(&[1.0, 1.0], Align::Auto);
        c.set_kind(0, ClockKind::Utc);
        c.set_kind(1, ClockKind::Logger);
        let t0 = c.start;
        let at = |s: f64| t0 + Duration::from_secs_f64(s);
        // The receiver: UTC 1.78e9 + h, arriving 0.2 s late.
        assert_eq!(c.map(0, 1.78e9, at(0.2)), Some(1.78e9));
        // The logger: T = h + 100, arriving 0.01 s after stamping.
        let t = c.map(1, 100.5, at(0.51)).unwrap();
        assert!((t - (1.78e9 + 0.31)).abs() < 1e-6, "{t}");
        // Now from the least-delayed arrivals.
        let now = c.now(at(1.0)).unwrap();
        assert!((now - (1.78e9 + 0.8)).abs() < 1e-3, "{now}");
        // The silence clock: from the newest record (the logger's, at 0.51 s).
        let quiet = c.silent_now(at(2.51)).unwrap();
        assert!((quiet - (1.78e9 + 2.31)).abs() < 1e-6, "{quiet}");
    }

    #[test]
    fn a_logger_on_unix_time_stays() {
        let mut c = StreamClock::new(&[1.0, 1.0], Align::Auto);
        c.set_kind(0, ClockKind::Utc);
        c.set_kind(1, ClockKind::Logger);
        let at = c.start + Duration::from_millis(100);
        c.map(0, 1.78e9, at);
        assert_eq!(c.map(1, 1.78e9 + 0.05, at), Some(1.78e9 + 0.05));
    }
}
