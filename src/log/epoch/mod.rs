//! Epoch assembly: the sentences of one time of day become one [`GnssFix`].
//!
//! GGA, RMC, GNS, GLL and GST carry a time of day (times less than 10 ms apart are one
//! epoch); VTG and GSA join the epoch in progress; ZDA only sets the date (it is a clock,
//! often a second ahead of the fix). A sentence with a new time of day closes the epoch in
//! progress; so does a second VTG (it belongs to the next cycle), unless it follows one of
//! the epoch's own timed sentences (a plotter re-sending the RMC and VTG of one time).
//! Talkers merge: a `GP` and a `GN` GGA of the same time are one epoch. A sentence that
//! contradicts the epoch (a position more than [`EpochOptions::conflict_m`] away, a speed
//! more than [`EpochOptions::conflict_mps`] different, another date) is rejected as
//! [`RejectReason::EpochConflict`] and changes nothing.
//!
//! Position: from RMC or GLL (the last of them), else GNS or GGA, as gpsd chooses; speed and
//! course: the last sentence that gives them (receivers repeat one value, so this only
//! matters for re-sent data and for the decimals). Fix kind by priority GGA, GNS, RMC, GLL;
//! altitude from GGA, else GNS; HDOP from GGA/GNS, else GSA. Any receiver dead-reckoning flag
//! (GGA quality 6, FAA mode `E`, RMC status `E`) makes the epoch
//! [`FixKind::Dr`](crate::gnss::FixKind::Dr). The position sigma is GST's
//! `sqrt((σ_lat² + σ_lon²)/2)` when present, else `HDOP × UERE / √2` (HDOP scales the
//! horizontal RMS error, two axes).
//!
//! # When an epoch is handed on
//!
//! A receiver reports each fix as a burst of sentences in a fixed order (its reporting
//! cycle). The assembler learns that order as gpsd does: the last epoch sentence before a
//! new time of day begins is the cycle's end ([`CycleKey`]: its kind and how many of that
//! kind the epoch had, so that the fourth of four GSAs, not the first, ends a cycle; a
//! sentence rejected for its values, `out_of_range`, still counts). From then on an epoch
//! is handed on as soon as that sentence has come, not when the next epoch starts. When an
//! epoch ends with another sentence (the order changed, or a sentence is sent only every
//! few cycles), the cycle end is learned again from it. The fallbacks: in a timed stream
//! (the crate's own log, where every line has the logger's time `T`) an epoch whose cycle
//! end has not come [`EpochOptions::cycle_timeout_s`] after its first sentence is handed on
//! at the first line past that ([`EpochAssembler::tick`]); such an epoch may just have lost
//! its last sentence (an outage begins), so once a cycle end is known it takes two of them
//! in a row, ending alike, to learn another. In plain NMEA (no logger time) the fallbacks are
//! the next epoch's start, a second VTG, or the end of the input.
//!
//! A sentence that arrives after its epoch was handed on (the same time of day, or VTG/GSA
//! before the next time of day) is a late sentence: it is checked against the epoch
//! (a contradiction is still `epoch_conflict`), accepted, its values are not used (the fix
//! is gone: [`CycleStats::late_changed`] counts those that would have changed it), and the
//! cycle end is learned again from it. An epoch that was closed but not handed on (no
//! position yet, or waiting for a date) takes it in instead.
//!
//! Only epochs with a position become fixes.

use super::sentence::Sentence;
use super::stats::RejectReason;
use super::time::{Clock, DateSource, Stamp, TimeOptions};
use crate::gnss::GnssFix;
use chrono::NaiveDate;

mod cycle;
mod output;
mod partial;
#[cfg(test)]
mod tests;

pub(crate) use cycle::CycleKey;
pub use cycle::CycleStats;
use cycle::{Fate, cycle_kind};
use partial::Partial;

/// Epoch assembly settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpochOptions {
    /// User-equivalent range error, m (1σ), for `sigma_m` from HDOP. Default 5 m.
    pub uere_m: f64,
    /// Two positions of one epoch further apart than this conflict, m. Default 20 m.
    pub conflict_m: f64,
    /// Two speeds of one epoch further apart than this conflict, m/s. Default 1 m/s.
    pub conflict_mps: f64,
    /// Time reconstruction.
    pub time: TimeOptions,
    /// Time-base reset (hazard C2): after this many consecutive epochs rejected as
    /// `time_backwards` that are themselves in increasing time order (a receiver whose clock
    /// steps back, a receiver reset, two logs concatenated), the new timeline is accepted
    /// from that epoch on and `EpochAssembler::time_resets` counts it. The fixes' `utc`
    /// follows the receiver; their `t_s` on the common clock does not step back: in plain
    /// NMEA it goes on one receiver cycle after the last epoch before the reset (the
    /// receiver's clock stepped, not the vehicle), so a navigator downstream keeps fusing.
    /// Default 2: gpsd follows such a receiver at once; a second consistent epoch keeps a
    /// single reordered or re-sent epoch from being taken for a new timeline, and costs the
    /// first epoch of one. `None`: time going backwards is always rejected.
    pub time_reset_after: Option<u32>,
    /// In a timed stream, an epoch whose cycle end has not come this long after its first
    /// sentence (on the logger's clock) is handed on, s. Default 1 s: a receiver sends the
    /// whole cycle within its reporting period (1 s at 1 Hz, whose longest bursts, a full
    /// sentence set at 4800 baud, take about that long).
    pub cycle_timeout_s: f64,
}

impl Default for EpochOptions {
    fn default() -> Self {
        Self {
            uere_m: 5.0,
            conflict_m: 20.0,
            conflict_mps: 1.0,
            time: TimeOptions::default(),
            time_reset_after: Some(2),
            cycle_timeout_s: 1.0,
        }
    }
}

/// Times of day closer than this are one epoch: receivers print the same instant with
/// different decimals in different sentences (GLL `200619.295`, GGA `200619.30`). Times
/// this far apart are two (`102143.990` and `102144.000` are two fixes of an SL869).
pub(crate) const SAME_EPOCH_NS: u64 = 10_000_000;

/// Assembles epochs from validated sentences.
#[derive(Debug, Clone)]
pub(crate) struct EpochAssembler {
    opts: EpochOptions,
    clock: Clock,
    cur: Option<Partial>,
    /// Epochs without a receiver date, held until one arrives (at most [`HOLD_EPOCHS`]).
    held: std::collections::VecDeque<(GnssFix, Stamp, bool)>,
    /// The last time handed on (plain NMEA): nothing earlier is handed on after it.
    last_out_t: Option<f64>,
    /// The spacing of the last two epochs handed on (plain NMEA), s.
    last_step_s: Option<f64>,
    /// Added to the receiver's time for a plain-NMEA epoch's `t_s`: after a time-base reset
    /// the output clock goes on from where it was (the receiver's clock stepped, the vehicle
    /// did not), s. `utc` stays the receiver's time.
    offset_s: f64,
    /// Consecutive backwards epochs on one new timeline, and the last of them.
    back_run: u32,
    back_last: Option<Stamp>,
    /// The learned end of the receiver's cycle: the last sentence of the epoch before.
    ender: Option<CycleKey>,
    /// The epoch in `closed` was handed on by the timeout; the last sentence of the one
    /// before, if that was handed on by the timeout too.
    timed_out: bool,
    timeout_candidate: Option<CycleKey>,
    /// The epoch closed before the next one started (at its cycle end or by the timeout),
    /// kept until the next time of day for late sentences.
    closed: Option<(Partial, Fate)>,
    /// How epochs were closed.
    pub cycle: CycleStats,
    /// Week-rollover corrections made.
    pub rollovers_corrected: u64,
    /// Time-base resets made (see [`EpochOptions::time_reset_after`]).
    pub time_resets: u64,
}

/// How many epochs wait for a receiver date (RMC/ZDA) before a header's or a stand-in date
/// is taken as final (a date from the caller is final at once). When the receiver's date arrives within this many
/// epochs, the held epochs are moved onto it, so the output clock never steps back.
pub(crate) const HOLD_EPOCHS: usize = 16;

impl EpochAssembler {
    /// An assembler.
    pub(crate) fn new(opts: EpochOptions) -> Self {
        Self {
            opts,
            clock: Clock::new(opts.time),
            cur: None,
            held: std::collections::VecDeque::new(),
            last_out_t: None,
            last_step_s: None,
            offset_s: 0.0,
            back_run: 0,
            back_last: None,
            ender: None,
            timed_out: false,
            timeout_candidate: None,
            closed: None,
            cycle: CycleStats::default(),
            rollovers_corrected: 0,
            time_resets: 0,
        }
    }

    /// A `# Date:` header's date.
    pub(crate) fn set_header_date(&mut self, d: NaiveDate) {
        self.clock.set_header_date(d);
    }

    /// The time of the epoch in progress, else of the last one, on the output clock: for
    /// samples without a time of their own (heading sentences in plain NMEA).
    pub(crate) fn current_t_s(&self) -> Option<f64> {
        if let Some(p) = &self.cur {
            if let Some(t) = p.t_log {
                return Some(t);
            }
            if let Some(s) = p.stamp {
                return Some(s.t_s() + self.offset_s);
            }
        }
        self.clock.last().map(|s| s.t_s() + self.offset_s)
    }

    /// The latest stamp on the clock (`None` before the first timed sentence): the reader's
    /// time-jump check compares a sentence's time of day with it before the sentence is merged.
    pub(crate) fn last_stamp(&self) -> Option<Stamp> {
        self.clock.last()
    }

    /// Whether [`Self::push`] would reject `s` as [`RejectReason::TimeBackwards`] for
    /// starting an epoch before the clock's last time (plain NMEA), changing nothing: the
    /// reader's time-jump check leaves such a sentence to `push` (a time of day ahead with a
    /// date behind is going backwards, not a jump).
    pub(crate) fn is_behind(&self, s: &Sentence) -> bool {
        let date = match s {
            Sentence::Rmc(r) => r.date,
            _ => None,
        };
        let Some(tod) = s.epoch_tod() else {
            return false;
        };
        let same = self
            .cur
            .as_ref()
            .and_then(|p| p.stamp)
            .is_some_and(|st| st.tod.0.abs_diff(tod.0) <= SAME_EPOCH_NS);
        if same {
            return false;
        }
        let mut date = date.map(|d| self.clock.correct_rollover(d).0);
        if date.is_some() {
            if let Some(z) = self.clock.zda_date_near(tod) {
                date = Some(z);
            }
        }
        let stamp = self.clock.place(tod, date);
        self.clock.is_backwards(&stamp) || self.before_output(&stamp, None)
    }

    /// Merges one sentence. `t_log` is the logger's time for the line (the crate's own log),
    /// `None` for plain NMEA. A finished epoch is handed to `out`: at its cycle end, else
    /// when the next epoch starts.
    ///
    /// # Errors
    /// [`RejectReason::TimeBackwards`] or [`RejectReason::EpochConflict`]; no epoch's values
    /// change then.
    pub(crate) fn push(
        &mut self,
        s: &Sentence,
        t_log: Option<f64>,
        out: &mut impl FnMut(GnssFix),
    ) -> Result<(), RejectReason> {
        let (tod, date) = match s {
            Sentence::Rmc(r) => (r.tod, r.date),
            Sentence::Gga(_) | Sentence::Gns(_) | Sentence::Gll(_) | Sentence::Gst(_) => {
                (s.epoch_tod(), None)
            }
            Sentence::Zda(z) => {
                // ZDA is a clock, not part of an epoch (receivers send it ahead of or after
                // the fix it goes with): it only gives the date.
                if let (Some(t), Some(d)) = (z.tod, z.date) {
                    let (d, c) = self.clock.correct_rollover(d);
                    self.clock.set_receiver_date(d, t);
                    if c {
                        self.rollovers_corrected = self.rollovers_corrected.saturating_add(1);
                    }
                }
                return Ok(());
            }
            Sentence::Vtg(_) | Sentence::Gsa(_) => (None, None),
            Sentence::Heading(_) | Sentence::Other => return Ok(()),
        };
        let Some(kind) = cycle_kind(s) else {
            return Ok(());
        };
        let (mut date, corrected) = match date {
            Some(d) => {
                let (d, c) = self.clock.correct_rollover(d);
                (Some(d), c)
            }
            None => (None, false),
        };
        // A ZDA (four-digit year) of the same moment takes precedence over RMC's date.
        if let (Some(_), Some(t)) = (date, tod) {
            if let Some(z) = self.clock.zda_date_near(t) {
                date = Some(z);
            }
        }
        let is_vtg = matches!(s, Sentence::Vtg(_));
        if let (None, Some((cp, fate))) = (&self.cur, &self.closed) {
            // After an epoch closed early: is this one of its sentences, come late?
            let late = match tod {
                None => !(is_vtg && cp.vtg_starts_next()),
                Some(t) => cp
                    .stamp
                    .is_some_and(|st| st.tod.0.abs_diff(t.0) < SAME_EPOCH_NS),
            };
            if late {
                if *fate == Fate::Out {
                    return self.late(s, kind, tod.is_some(), date, corrected);
                }
                // Not handed on yet: the epoch takes the sentence in after all.
                if *fate == Fate::Held {
                    self.held.pop_back();
                }
                self.cur = self.closed.take().map(|(p, _)| p);
            }
        }
        if is_vtg && self.cur.as_ref().is_some_and(Partial::vtg_starts_next) {
            self.end_epoch(out);
        }
        match tod {
            None => {
                // VTG, GSA, or a timed sentence with an empty time: joins the epoch in
                // progress.
                let mut p = self.cur.take().unwrap_or_default();
                if p.t_log.is_none() {
                    p.t_log = t_log;
                }
                let r = self.merge(&mut p, s);
                self.cur = Some(p);
                r?;
            }
            Some(tod) => {
                let same = self
                    .cur
                    .as_ref()
                    .and_then(|p| p.stamp)
                    .is_some_and(|st| st.tod.0.abs_diff(tod.0) < SAME_EPOCH_NS);
                if same {
                    let mut p = self.cur.take().unwrap_or_default();
                    let r = self.merge_dated(&mut p, s, date);
                    if r.is_ok() {
                        // The epoch takes the time as the last sentence prints it (gpsd's
                        // choice: GLL `.295` then GGA and RMC `.30` is `.300`).
                        if let Some(st) = p.stamp.as_mut() {
                            if st.tod != tod {
                                st.tod = tod;
                                let st = *st;
                                self.clock.commit(st);
                            }
                        }
                    }
                    self.cur = Some(p);
                    r?;
                } else {
                    let mut stamp = self.clock.place(tod, date);
                    if self.clock.is_backwards(&stamp) || self.before_output(&stamp, t_log) {
                        if !self.reset_due(stamp) {
                            return Err(RejectReason::TimeBackwards);
                        }
                        // A new timeline: hand on what is pending and start again.
                        self.end_epoch(out);
                        self.closed = None;
                        self.release(out);
                        self.clock.reset();
                        self.time_resets = self.time_resets.saturating_add(1);
                        stamp = self.clock.place(tod, date);
                        if t_log.is_none() {
                            // The output clock goes on one receiver cycle after its last
                            // epoch, so that nothing downstream sees time go back.
                            if let Some(last) = self.last_out_t {
                                let step = self.last_step_s.unwrap_or(1.0);
                                self.offset_s = last + step - stamp.t_s();
                            }
                        }
                        self.last_out_t = None;
                    }
                    self.back_run = 0;
                    self.back_last = None;
                    let inferred = self.clock.place_inferred(tod);
                    // A partial without a time (VTG/GSA first) is adopted by this epoch.
                    let adopt = self.cur.as_ref().is_some_and(|p| p.stamp.is_none());
                    if adopt {
                        self.learn();
                        self.closed = None;
                    } else {
                        self.end_epoch(out);
                    }
                    if stamp.source == DateSource::Receiver {
                        self.redate_held(stamp.date, inferred);
                    }
                    let mut p = self.cur.take().unwrap_or_default();
                    if self.conflicts(&p, s) {
                        self.cur = adopt.then_some(p);
                        return Err(RejectReason::EpochConflict);
                    }
                    p.before = self.clock.last();
                    p.stamp = Some(stamp);
                    p.own_date = date;
                    if p.t_log.is_none() {
                        p.t_log = t_log;
                    }
                    let r = self.merge(&mut p, s);
                    self.clock.commit(stamp);
                    self.cur = Some(p);
                    r?;
                }
            }
        }
        if corrected {
            self.rollovers_corrected = self.rollovers_corrected.saturating_add(1);
        }
        // Merged: its place in the cycle; the epoch is handed on at the cycle's end.
        if let Some(p) = self.cur.as_mut() {
            let key = p.note(kind, tod.is_some());
            if p.stamp.is_some() && Some(key) == self.ender {
                self.close_at_cycle_end(out);
            }
        }
        Ok(())
    }
}
