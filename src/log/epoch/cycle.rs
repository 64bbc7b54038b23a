//! The receiver's reporting cycle: when an epoch is handed on (at the learned cycle end, by
//! the timeout of a timed stream, at the next epoch), and the late sentences of an epoch
//! already handed on.

use super::EpochAssembler;
use crate::gnss::GnssFix;
use crate::log::sentence::Sentence;
use crate::log::stats::RejectReason;
use chrono::NaiveDate;

/// The epoch sentence kinds that take part in the cycle (GGA, RMC, GNS, GLL, GST, VTG, GSA).
pub(super) const CYCLE_KINDS: usize = 7;

/// A sentence's place in the receiver's reporting cycle: its kind and how many sentences of
/// that kind its epoch had, it included (`GPGGA` then `GNGGA` of one time are GGA 1 and
/// GGA 2; four GSAs are GSA 1 to 4). Talkers are not told apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct CycleKey {
    /// 0 GGA, 1 RMC, 2 GNS, 3 GLL, 4 GST, 5 VTG, 6 GSA.
    pub kind: u8,
    /// 1 for the first of its kind in the epoch.
    pub nth: u8,
}

/// The names of the cycle kinds, in [`CycleKey::kind`] order.
const CYCLE_NAMES: [&str; CYCLE_KINDS] = ["GGA", "RMC", "GNS", "GLL", "GST", "VTG", "GSA"];

/// A sentence's cycle kind ([`CycleKey::kind`]); `None` for sentences outside the cycle.
pub(super) fn cycle_kind(s: &Sentence) -> Option<u8> {
    Some(match s {
        Sentence::Gga(_) => 0,
        Sentence::Rmc(_) => 1,
        Sentence::Gns(_) => 2,
        Sentence::Gll(_) => 3,
        Sentence::Gst(_) => 4,
        Sentence::Vtg(_) => 5,
        Sentence::Gsa(_) => 6,
        Sentence::Zda(_) | Sentence::Heading(_) | Sentence::Other => return None,
    })
}

/// What became of an epoch closed before the next one started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Fate {
    /// No fix (no position): a late sentence reopens it.
    Nothing,
    /// Waiting for a date (the last of the held epochs): a late sentence reopens it.
    Held,
    /// Handed on.
    Out,
}

/// How epochs were closed and what the cycle detector did: diagnostics for one read.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CycleStats {
    /// Epochs closed at the receiver's cycle end.
    pub at_cycle_end: u64,
    /// Epochs closed by the timeout of a timed stream
    /// ([`EpochOptions::cycle_timeout_s`](super::EpochOptions::cycle_timeout_s)).
    pub by_timeout: u64,
    /// Epochs closed by the next epoch's start or a second VTG (the fallback).
    pub by_next_epoch: u64,
    /// Epochs closed at the end of the input or before a fix from another source.
    pub at_finish: u64,
    /// Late sentences: after their epoch was handed on; checked, accepted, values unused.
    pub late_sentences: u64,
    /// Late sentences that would have changed the fix (a value it lacked, or other
    /// decimals): what handing on at the cycle end cost.
    pub late_changed: u64,
    /// Times the cycle end was learned (the first time included).
    pub enders_learned: u64,
}

impl EpochAssembler {
    /// A sentence of an epoch kind was rejected for its values (`out_of_range`): it is
    /// still part of the receiver's cycle, and may end it. `kind` is its type (`GGA`, ...).
    pub(crate) fn rejected_sentence(&mut self, kind: &str, out: &mut impl FnMut(GnssFix)) {
        let Some(k) = CYCLE_NAMES.iter().position(|n| *n == kind) else {
            return;
        };
        let k = k as u8;
        if let Some(p) = self.cur.as_mut() {
            if p.stamp.is_some() {
                let key = p.note(k, false);
                if Some(key) == self.ender {
                    self.close_at_cycle_end(out);
                }
            }
        }
    }

    /// A late sentence of the epoch handed on last: checked against it, its values unused.
    pub(super) fn late(
        &mut self,
        s: &Sentence,
        kind: u8,
        timed: bool,
        date: Option<NaiveDate>,
        corrected: bool,
    ) -> Result<(), RejectReason> {
        let Some((mut cp, fate)) = self.closed.take() else {
            return Ok(());
        };
        let own = cp.own_date;
        let before = cp.clone();
        let r = if self.conflicts(&cp, s) || matches!((own, date), (Some(a), Some(b)) if a != b) {
            Err(RejectReason::EpochConflict)
        } else {
            self.merge(&mut cp, s)
        };
        if r.is_ok() {
            cp.note(kind, timed);
            self.cycle.late_sentences = self.cycle.late_sentences.saturating_add(1);
            if !cp.same_values(&before) {
                self.cycle.late_changed = self.cycle.late_changed.saturating_add(1);
            }
            if corrected {
                self.rollovers_corrected = self.rollovers_corrected.saturating_add(1);
            }
        }
        self.closed = Some((cp, fate));
        r
    }

    /// The epoch that just ended (closed early, or still in progress when the next time of
    /// day came) ended with its last sentence: that is the cycle's end from now on.
    ///
    /// An epoch handed on by the timeout may simply have lost its last sentence (an outage
    /// begins): once a cycle end is known, it takes two such epochs in a row ending with the
    /// same sentence to learn it from them.
    pub(super) fn learn(&mut self) {
        let last = match (&self.closed, &self.cur) {
            (Some((p, _)), _) => p.last_key,
            (None, Some(p)) if p.stamp.is_some() => p.last_key,
            _ => None,
        };
        let timed_out = self.closed.is_some() && self.timed_out;
        self.timed_out = false;
        if last.is_none() || last == self.ender {
            self.timeout_candidate = None;
            return;
        }
        if timed_out && self.ender.is_some() {
            let seen = match self.timeout_candidate {
                Some(c) if Some(c) == last => true,
                _ => {
                    self.timeout_candidate = last;
                    false
                }
            };
            if !seen {
                return;
            }
        }
        self.timeout_candidate = None;
        self.ender = last;
        self.cycle.enders_learned = self.cycle.enders_learned.saturating_add(1);
    }

    /// Hands on the epoch in progress at the cycle end.
    pub(super) fn close_at_cycle_end(&mut self, out: &mut impl FnMut(GnssFix)) {
        self.cycle.at_cycle_end = self.cycle.at_cycle_end.saturating_add(1);
        self.close_early(out);
    }

    /// The next epoch begins: learns the cycle end, hands on the epoch in progress.
    pub(super) fn end_epoch(&mut self, out: &mut impl FnMut(GnssFix)) {
        self.learn();
        self.closed = None;
        if self.cur.as_ref().is_some_and(|p| p.stamp.is_some()) {
            self.cycle.by_next_epoch = self.cycle.by_next_epoch.saturating_add(1);
        }
        self.flush(out);
    }

    /// Closes the epoch in progress before the next one starts, keeping it for late
    /// sentences.
    pub(super) fn close_early(&mut self, out: &mut impl FnMut(GnssFix)) {
        let Some(p) = self.cur.take() else { return };
        let fate = self.hand_on_partial(&p, out);
        self.closed = Some((p, fate));
        self.timed_out = false;
    }

    /// When the epoch in progress must be handed on in a timed stream: its first sentence's
    /// logger time plus
    /// [`EpochOptions::cycle_timeout_s`](super::EpochOptions::cycle_timeout_s); `None` when
    /// nothing waits.
    #[inline]
    pub(crate) fn deadline(&self) -> Option<f64> {
        let p = self.cur.as_ref()?;
        p.stamp?;
        Some(p.t_log? + self.opts.cycle_timeout_s)
    }

    /// The logger's clock reached `t_s` (any line of a timed stream): hands on the epoch in
    /// progress if its cycle end is overdue ([`Self::deadline`]). Call before the line's
    /// own sample is handed on, so the fix comes first.
    pub(crate) fn tick(&mut self, t_s: f64, out: &mut impl FnMut(GnssFix)) {
        if self.deadline().is_some_and(|d| t_s > d) {
            self.cycle.by_timeout = self.cycle.by_timeout.saturating_add(1);
            self.close_early(out);
            self.timed_out = true;
        }
    }
}
