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
//! matters for re-sent data and for the decimals). Fix kind by
//! priority GGA, GNS, RMC, GLL; altitude from GGA, else GNS; HDOP from GGA/GNS, else GSA. Any receiver
//! dead-reckoning flag (GGA quality 6, FAA mode `E`, RMC status `E`) makes the epoch
//! [`FixKind::Dr`]. The position sigma is GST's `sqrt((σ_lat² + σ_lon²)/2)` when present,
//! else `HDOP × UERE / √2` (HDOP scales the horizontal RMS error, two axes).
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
use crate::gnss::{FixKind, GnssFix};
use chrono::NaiveDate;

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

/// Source priority, lower wins.
const P_GGA: u8 = 0;
const P_GNS: u8 = 1;
const P_RMC: u8 = 2;
const P_GLL: u8 = 3;
const P_NONE: u8 = u8::MAX;

#[derive(Debug, Clone)]
struct Partial {
    stamp: Option<Stamp>,
    /// The clock's last stamp before this epoch began (to check a late date).
    before: Option<Stamp>,
    own_date: Option<NaiveDate>,
    t_log: Option<f64>,
    pos: Option<(f64, f64)>,
    pos_p: u8,
    alt_m: Option<f64>,
    /// The geoid separation of the sentence `alt_m` came from.
    geoid_sep_m: Option<f64>,
    kind: Option<FixKind>,
    kind_p: u8,
    dr: bool,
    sats: Option<u8>,
    hdop: Option<f64>,
    hdop_from_gsa: bool,
    speed_mps: Option<f64>,
    speed_from_rmc: bool,
    course_deg: Option<f64>,
    course_from_rmc: bool,
    sigma_gst: Option<f64>,
    mag_var_deg: Option<f64>,
    has_vtg: bool,
    /// Sentences of each cycle kind merged so far ([`CycleKey::kind`]).
    counts: [u8; CYCLE_KINDS],
    /// The last sentence merged, and whether it carried this epoch's time of day.
    last_key: Option<CycleKey>,
    last_timed: bool,
}

impl Default for Partial {
    fn default() -> Self {
        Self {
            stamp: None,
            before: None,
            own_date: None,
            t_log: None,
            pos: None,
            pos_p: P_NONE,
            alt_m: None,
            geoid_sep_m: None,
            kind: None,
            kind_p: P_NONE,
            dr: false,
            sats: None,
            hdop: None,
            hdop_from_gsa: false,
            speed_mps: None,
            speed_from_rmc: false,
            course_deg: None,
            course_from_rmc: false,
            sigma_gst: None,
            mag_var_deg: None,
            has_vtg: false,
            counts: [0; CYCLE_KINDS],
            last_key: None,
            last_timed: false,
        }
    }
}

impl Partial {
    /// Counts a merged sentence of `kind`: its place in the cycle.
    fn note(&mut self, kind: u8, timed: bool) -> CycleKey {
        let n = &mut self.counts[usize::from(kind)];
        *n = n.saturating_add(1);
        let k = CycleKey { kind, nth: *n };
        self.last_key = Some(k);
        self.last_timed = timed;
        k
    }

    /// Whether `o` would make the same fix.
    fn same_values(&self, o: &Partial) -> bool {
        self.pos == o.pos
            && self.alt_m == o.alt_m
            && self.geoid_sep_m == o.geoid_sep_m
            && self.kind == o.kind
            && self.dr == o.dr
            && self.sats == o.sats
            && self.hdop == o.hdop
            && self.speed_mps == o.speed_mps
            && self.course_deg == o.course_deg
            && self.sigma_gst == o.sigma_gst
            && self.mag_var_deg == o.mag_var_deg
    }

    /// Whether a VTG now belongs to the next cycle: the epoch has one already, and the
    /// sentence before is not one of its own timed sentences (a plotter re-sending the
    /// epoch's RMC and VTG pair sends RMC, VTG, RMC, VTG: one epoch).
    fn vtg_starts_next(&self) -> bool {
        self.has_vtg && !(self.last_timed && self.stamp.is_some())
    }
}

/// The epoch sentence kinds that take part in the cycle (GGA, RMC, GNS, GLL, GST, VTG, GSA).
const CYCLE_KINDS: usize = 7;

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

fn cycle_kind(s: &Sentence) -> Option<u8> {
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
enum Fate {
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
    /// Epochs closed by the timeout of a timed stream ([`EpochOptions::cycle_timeout_s`]).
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

fn distance_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    let m_per_deg = 111_320.0;
    let dn = (a.0 - b.0) * m_per_deg;
    let de = (a.1 - b.1) * m_per_deg * (a.0.to_radians()).cos();
    (dn * dn + de * de).sqrt()
}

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
        let (tod, date) = match s {
            Sentence::Gga(g) => (g.tod, None),
            Sentence::Rmc(r) => (r.tod, r.date),
            Sentence::Gns(g) => (g.tod, None),
            Sentence::Gll(g) => (g.tod, None),
            Sentence::Gst(g) => (g.tod, None),
            _ => return false,
        };
        let Some(tod) = tod else {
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
            Sentence::Gga(g) => (g.tod, None),
            Sentence::Rmc(r) => (r.tod, r.date),
            Sentence::Gns(g) => (g.tod, None),
            Sentence::Gll(g) => (g.tod, None),
            Sentence::Gst(g) => (g.tod, None),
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

    /// A sentence of an epoch kind was rejected for its values (`out_of_range`): it is
    /// still part of the receiver's cycle, and may end it. `kind` is its type (`GGA`, ...).
    pub(crate) fn rejected_sentence(&mut self, kind: &str, out: &mut impl FnMut(GnssFix)) {
        let k = match kind {
            "GGA" => 0,
            "RMC" => 1,
            "GNS" => 2,
            "GLL" => 3,
            "GST" => 4,
            "VTG" => 5,
            "GSA" => 6,
            _ => return,
        };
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
    fn late(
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
    fn learn(&mut self) {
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
    fn close_at_cycle_end(&mut self, out: &mut impl FnMut(GnssFix)) {
        self.cycle.at_cycle_end = self.cycle.at_cycle_end.saturating_add(1);
        self.close_early(out);
    }

    /// The next epoch begins: learns the cycle end, hands on the epoch in progress.
    fn end_epoch(&mut self, out: &mut impl FnMut(GnssFix)) {
        self.learn();
        self.closed = None;
        if self.cur.as_ref().is_some_and(|p| p.stamp.is_some()) {
            self.cycle.by_next_epoch = self.cycle.by_next_epoch.saturating_add(1);
        }
        self.flush(out);
    }

    /// Closes the epoch in progress before the next one starts, keeping it for late
    /// sentences.
    fn close_early(&mut self, out: &mut impl FnMut(GnssFix)) {
        let Some(p) = self.cur.take() else { return };
        let fate = self.hand_on_partial(&p, out);
        self.closed = Some((p, fate));
        self.timed_out = false;
    }

    /// When the epoch in progress must be handed on in a timed stream: its first sentence's
    /// logger time plus [`EpochOptions::cycle_timeout_s`]; `None` when nothing waits.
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

    /// A sentence with a date joining an epoch already stamped.
    fn merge_dated(
        &mut self,
        p: &mut Partial,
        s: &Sentence,
        date: Option<NaiveDate>,
    ) -> Result<(), RejectReason> {
        if self.conflicts(p, s) {
            return Err(RejectReason::EpochConflict);
        }
        if let (Some(d), Some(st)) = (date, p.stamp) {
            if let Some(own) = p.own_date {
                if own != d {
                    return Err(RejectReason::EpochConflict);
                }
            } else if st.date != d || st.source != DateSource::Receiver {
                let new = Stamp {
                    date: d,
                    tod: st.tod,
                    source: DateSource::Receiver,
                };
                let back = match p.before {
                    Some(b) if b.source == DateSource::Receiver => {
                        (new.date, new.tod) < (b.date, b.tod)
                    }
                    _ => false,
                };
                if back || self.before_output(&new, p.t_log) {
                    return Err(RejectReason::TimeBackwards);
                }
                self.redate_held(d, st);
                self.merge(p, s)?;
                p.stamp = Some(new);
                p.own_date = Some(d);
                self.clock.commit(new);
                return Ok(());
            }
        }
        self.merge(p, s)?;
        if date.is_some() {
            p.own_date = date;
        }
        Ok(())
    }

    /// Whether `s` contradicts the epoch `p` (the checks [`Self::merge`] makes, without
    /// changing anything).
    fn conflicts(&self, p: &Partial, s: &Sentence) -> bool {
        let pos = |q: Option<(f64, f64)>| matches!((p.pos, q), (Some(a), Some(b)) if distance_m(a, b) > self.opts.conflict_m);
        let speed = |v: Option<f64>| matches!((p.speed_mps, v), (Some(a), Some(b)) if (a - b).abs() > self.opts.conflict_mps);
        match s {
            Sentence::Gga(g) => pos(g.pos),
            Sentence::Gns(g) => pos(g.pos),
            Sentence::Gll(g) => pos(g.pos),
            Sentence::Rmc(r) => pos(r.pos) || (r.kind != FixKind::None && speed(r.speed_mps)),
            Sentence::Vtg(v) => !v.invalid && speed(v.speed_mps),
            _ => false,
        }
    }

    /// Merges the values of `s` into `p`, or explains the conflict (then `p` may be
    /// partly changed: callers check [`Self::conflicts`] first).
    fn merge(&self, p: &mut Partial, s: &Sentence) -> Result<(), RejectReason> {
        let pos_kind = |p: &mut Partial,
                        pr: u8,
                        pos: Option<(f64, f64)>,
                        kind: FixKind|
         -> Result<(), RejectReason> {
            if let Some(q) = pos {
                if let Some(old) = p.pos {
                    if distance_m(old, q) > self.opts.conflict_m {
                        return Err(RejectReason::EpochConflict);
                    }
                }
                // RMC and GLL positions win over GNS and GGA, the last of equal rank wins:
                // gpsd's choice (receivers repeat one position, sometimes with fewer decimals
                // in RMC; a plotter re-sending several sources may not).
                let rank = if pr == P_RMC || pr == P_GLL { 0 } else { 1 };
                let old_rank = if p.pos_p == P_RMC || p.pos_p == P_GLL {
                    0
                } else {
                    1
                };
                if p.pos.is_none() || rank <= old_rank {
                    p.pos = Some(q);
                    p.pos_p = pr;
                }
            }
            if kind == FixKind::Dr {
                p.dr = true;
            }
            if pr < p.kind_p {
                p.kind = Some(kind);
                p.kind_p = pr;
            }
            Ok(())
        };
        let speed = |p: &mut Partial, v: Option<f64>, rmc: bool| -> Result<(), RejectReason> {
            if let Some(v) = v {
                if let Some(old) = p.speed_mps {
                    if (old - v).abs() > self.opts.conflict_mps {
                        return Err(RejectReason::EpochConflict);
                    }
                }
                p.speed_mps = Some(v);
                p.speed_from_rmc = rmc;
            }
            Ok(())
        };
        let hdop = |p: &mut Partial, h: Option<f64>, gsa: bool| {
            if let Some(h) = h {
                if p.hdop.is_none() || (!gsa && p.hdop_from_gsa) {
                    p.hdop = Some(h);
                    p.hdop_from_gsa = gsa;
                }
            }
        };
        match s {
            Sentence::Gga(g) => {
                pos_kind(p, P_GGA, g.pos, g.kind)?;
                if g.alt_m.is_some() {
                    p.alt_m = g.alt_m;
                    p.geoid_sep_m = g.geoid_sep_m;
                }
                if g.sats.is_some() {
                    p.sats = g.sats;
                }
                hdop(p, g.hdop, false);
            }
            Sentence::Gns(g) => {
                pos_kind(p, P_GNS, g.pos, g.kind)?;
                if p.alt_m.is_none() {
                    p.alt_m = g.alt_m;
                    p.geoid_sep_m = g.geoid_sep_m;
                }
                if p.sats.is_none() {
                    p.sats = g.sats;
                }
                hdop(p, g.hdop, false);
            }
            Sentence::Rmc(r) => {
                pos_kind(p, P_RMC, r.pos, r.kind)?;
                if r.kind != FixKind::None {
                    speed(p, r.speed_mps, true)?;
                    if let Some(c) = r.course_deg {
                        p.course_deg = Some(c);
                        p.course_from_rmc = true;
                    }
                }
                if r.mag_var_deg.is_some() {
                    p.mag_var_deg = r.mag_var_deg;
                }
            }
            Sentence::Gll(g) => pos_kind(p, P_GLL, g.pos, g.kind)?,
            Sentence::Vtg(v) => {
                p.has_vtg = true;
                if v.dr {
                    p.dr = true;
                }
                if !v.invalid {
                    speed(p, v.speed_mps, false)?;
                    if v.course_deg.is_some() {
                        p.course_deg = v.course_deg;
                    }
                }
            }
            Sentence::Gsa(g) => hdop(p, g.hdop, true),
            Sentence::Gst(g) => {
                if g.sigma_m.is_some() {
                    p.sigma_gst = g.sigma_m;
                }
            }
            Sentence::Zda(_) | Sentence::Heading(_) | Sentence::Other => {}
        }
        Ok(())
    }

    fn flush(&mut self, out: &mut impl FnMut(GnssFix)) {
        if let Some(p) = self.cur.take() {
            self.hand_on_partial(&p, out);
        }
    }

    /// Hands on (or holds for a date) the fix of epoch `p`, if it has one.
    fn hand_on_partial(&mut self, p: &Partial, out: &mut impl FnMut(GnssFix)) -> Fate {
        let (Some((lat, lon)), Some(stamp)) = (p.pos, p.stamp) else {
            return Fate::Nothing;
        };
        let kind = if p.dr {
            FixKind::Dr
        } else {
            p.kind.unwrap_or(FixKind::Gps)
        };
        let sigma_m = p.sigma_gst.or_else(|| {
            p.hdop
                .map(|h| h * self.opts.uere_m / core::f64::consts::SQRT_2)
        });
        let t_s = p.t_log.unwrap_or_else(|| stamp.t_s() + self.offset_s);
        let fix = GnssFix {
            t_s,
            utc: stamp.utc(),
            lat_deg: lat,
            lon_deg: lon,
            alt_m: p.alt_m,
            geoid_sep_m: p.geoid_sep_m,
            kind,
            sats: p.sats,
            hdop: p.hdop,
            speed_mps: p.speed_mps,
            course_deg: p.course_deg,
            sigma_m,
            mag_var_deg: p.mag_var_deg,
        };
        let from_log = p.t_log.is_some();
        // Plain NMEA waits for the receiver's date (its time is the output clock); a timed
        // stream's time is the logger's, so it never waits. The caller's date is trusted:
        // no waiting (a live GGA-only stream with `--date`).
        if !from_log
            && stamp.source != DateSource::Receiver
            && self.opts.time.date.is_none()
            && self.held.len() < HOLD_EPOCHS
        {
            self.held.push_back((fix, stamp, from_log));
            return Fate::Held;
        }
        self.release(out);
        self.hand_on(fix, from_log, out);
        Fate::Out
    }

    fn hand_on(&mut self, fix: GnssFix, from_log: bool, out: &mut impl FnMut(GnssFix)) {
        if !from_log {
            if let Some(last) = self.last_out_t {
                let step = fix.t_s - last;
                if step > 0.0 && step <= 10.0 {
                    self.last_step_s = Some(step);
                }
            }
            self.last_out_t = Some(fix.t_s);
        }
        out(fix);
    }

    /// Hands on the held epochs as they are.
    fn release(&mut self, out: &mut impl FnMut(GnssFix)) {
        while let Some((f, _, from_log)) = self.held.pop_front() {
            self.hand_on(f, from_log, out);
        }
    }

    /// Counts a backwards epoch start; whether the time base should now be reset.
    fn reset_due(&mut self, s: Stamp) -> bool {
        let Some(n) = self.opts.time_reset_after else {
            return false;
        };
        match self.back_last {
            // Another sentence of the same rejected epoch.
            Some(b) if b.tod == s.tod => return false,
            Some(b) if (s.date, s.tod) > (b.date, b.tod) => self.back_run += 1,
            _ => self.back_run = 1,
        }
        self.back_last = Some(s);
        self.back_run >= n.max(1)
    }

    /// Whether a stamp would put a plain-NMEA epoch before one already handed on.
    fn before_output(&self, s: &Stamp, t_log: Option<f64>) -> bool {
        t_log.is_none() && self.last_out_t.is_some_and(|t| s.t_s() + self.offset_s < t)
    }

    /// The receiver's date `d` replaces the date `inferred.date` this epoch would have had:
    /// move the held epochs by the same number of days.
    fn redate_held(&mut self, d: NaiveDate, inferred: Stamp) {
        if inferred.source == DateSource::Receiver {
            return;
        }
        let shift = d.signed_duration_since(inferred.date).num_days();
        for (f, st, from_log) in self.held.iter_mut() {
            let date = if shift >= 0 {
                st.date.checked_add_days(chrono::Days::new(shift as u64))
            } else {
                st.date
                    .checked_sub_days(chrono::Days::new(shift.unsigned_abs()))
            };
            if let Some(date) = date {
                st.date = date;
                st.source = DateSource::Receiver;
                f.utc = st.utc();
                if !*from_log {
                    f.t_s = st.t_s() + self.offset_s;
                }
            }
        }
    }

    /// Hands on the epoch in progress and any held epochs now (before a fix from another
    /// source, so that fixes stay in time order), or at the end of the input.
    pub(crate) fn finish(&mut self, out: &mut impl FnMut(GnssFix)) {
        if self.cur.as_ref().is_some_and(|p| p.stamp.is_some()) {
            self.cycle.at_finish = self.cycle.at_finish.saturating_add(1);
        }
        if let Some(p) = self.cur.take() {
            let fate = self.hand_on_partial(&p, out);
            self.closed = Some((p, fate));
        }
        self.release(out);
        if let Some((_, fate)) = self.closed.as_mut() {
            if *fate == Fate::Held {
                *fate = Fate::Out;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::sentence::parse_sentence;

    fn gga(hms: &str, lat_min: f64) -> Sentence {
        let body = format!("GPGGA,{hms},48{lat_min:07.4},N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
        let x = crate::log::sentence::checksum(&body);
        parse_sentence(&format!("${body}*{x:02X}")).unwrap()
    }

    fn sentence(body: &str) -> Sentence {
        let x = crate::log::sentence::checksum(body);
        parse_sentence(&format!("${body}*{x:02X}")).unwrap()
    }

    fn rmc(hms: &str, lat_min: f64, kn: f64) -> Sentence {
        sentence(&format!(
            "GPRMC,{hms},A,48{lat_min:07.4},N,01131.000,E,{kn:.1},90.0,150626,,,A"
        ))
    }

    fn vtg(kn: f64) -> Sentence {
        sentence(&format!("GPVTG,91.0,T,,M,{kn:.1},N,{:.1},K,A", kn * 1.852))
    }

    fn gsa() -> Sentence {
        sentence("GPGSA,A,3,04,05,09,12,24,,,,,,,,1.8,1.0,1.5")
    }

    fn gst(hms: &str) -> Sentence {
        sentence(&format!("GPGST,{hms},1.0,2.0,1.0,0.0,2.0,2.0,3.0"))
    }

    /// Pushes the sentences one by one (`t_log` from `t`); for each, the fixes it handed on.
    fn feed(
        a: &mut EpochAssembler,
        s: &[Sentence],
        t: impl Fn(usize) -> Option<f64>,
    ) -> Vec<Vec<GnssFix>> {
        s.iter()
            .enumerate()
            .map(|(i, x)| {
                let mut out = Vec::new();
                let _ = a.push(x, t(i), &mut |f| out.push(f));
                out
            })
            .collect()
    }

    fn run(a: &mut EpochAssembler, s: &[Sentence]) -> (Vec<GnssFix>, usize) {
        let mut out = Vec::new();
        let mut rejected = 0;
        for x in s {
            if a.push(x, None, &mut |f| out.push(f)).is_err() {
                rejected += 1;
            }
        }
        a.finish(&mut |f| out.push(f));
        (out, rejected)
    }

    #[test]
    fn conflicting_duplicate_is_rejected_and_talkers_merge() {
        let mut a = EpochAssembler::new(EpochOptions::default());
        let s = [
            gga("120000", 7.0),
            gga("120000", 7.0),
            gga("120000", 8.0),
            gga("120001", 7.1),
        ];
        let (out, rejected) = run(&mut a, &s);
        assert_eq!((out.len(), rejected), (2, 1));
    }

    #[test]
    fn time_base_reset_after_two_epochs_by_default() {
        let mut s = vec![gga("120000", 7.0), gga("120001", 7.0)];
        for t in ["110000", "110001", "110002", "110003"] {
            s.push(gga(t, 7.0));
        }
        let mut a = EpochAssembler::new(EpochOptions::default());
        let (out, rejected) = run(&mut a, &s);
        assert_eq!((out.len(), rejected, a.time_resets), (5, 1, 1));
        let mut a = EpochAssembler::new(EpochOptions {
            time_reset_after: None,
            ..Default::default()
        });
        let (out, rejected) = run(&mut a, &s);
        assert_eq!((out.len(), rejected, a.time_resets), (2, 4, 0));
        let mut a = EpochAssembler::new(EpochOptions {
            time_reset_after: Some(3),
            ..Default::default()
        });
        let (out, rejected) = run(&mut a, &s);
        assert_eq!((out.len(), rejected, a.time_resets), (4, 2, 1));
    }

    #[test]
    fn epoch_is_handed_on_at_the_learned_cycle_end() {
        // RMC, VTG, GGA, two GSAs: the second GSA ends the cycle, not the first.
        let mut s = Vec::new();
        for k in 0..4 {
            let hms = format!("1200{k:02}.00");
            s.extend([
                rmc(&hms, 7.0 + 0.01 * k as f64, 10.0),
                vtg(10.0),
                gga(&hms, 7.0 + 0.01 * k as f64),
                gsa(),
                gsa(),
            ]);
        }
        let mut a = EpochAssembler::new(EpochOptions::default());
        let out = feed(&mut a, &s, |_| None);
        // The first epoch is handed on when the second starts (its RMC, sentence 5); from
        // then on at the cycle's last sentence: 9, 14, 19.
        let at: Vec<usize> = (0..out.len()).filter(|&i| !out[i].is_empty()).collect();
        assert_eq!(at, [5, 9, 14, 19]);
        assert!(out.iter().all(|o| o.len() <= 1));
        assert_eq!(a.cycle.at_cycle_end, 3);
        assert_eq!(a.cycle.by_next_epoch, 1);
        assert_eq!(a.cycle.late_sentences, 0);
        let f = &out[9][0];
        assert_eq!(f.sats, Some(8));
        assert!((f.speed_mps.unwrap() - 10.0 * 0.514_444).abs() < 1e-3);
    }

    #[test]
    fn late_sentence_is_checked_and_counted_and_the_cycle_relearned() {
        let mut s = Vec::new();
        for k in 0..3 {
            let hms = format!("1200{k:02}.00");
            s.extend([gga(&hms, 7.0), rmc(&hms, 7.0, 10.0)]);
        }
        // This epoch has a VTG after its RMC (the cycle end): late, consistent.
        s.extend([
            gga("120003.00", 7.0),
            rmc("120003.00", 7.0, 10.0),
            vtg(10.2),
        ]);
        // A late GGA of the same time 1 km away: still a contradiction.
        s.push(gga("120003.00", 7.54));
        // The cycle now ends with the VTG.
        s.extend([
            gga("120004.00", 7.0),
            rmc("120004.00", 7.0, 10.0),
            vtg(10.0),
        ]);
        let mut a = EpochAssembler::new(EpochOptions::default());
        let mut out = Vec::new();
        let mut rejected = Vec::new();
        for x in &s {
            if let Err(e) = a.push(x, None, &mut |f| out.push(f)) {
                rejected.push(e);
            }
        }
        assert_eq!(rejected, [RejectReason::EpochConflict]);
        assert_eq!(a.cycle.late_sentences, 1);
        assert_eq!(a.cycle.late_changed, 1, "the VTG's decimals of speed");
        // Epochs 1 to 3 at the RMC; epoch 4 at its VTG, already out before the end.
        assert_eq!(out.len(), 5);
        assert_eq!(a.cycle.at_cycle_end, 4);
        a.finish(&mut |f| out.push(f));
        assert_eq!(out.len(), 5);
        assert!((out[3].speed_mps.unwrap() - 10.0 * 0.514_444).abs() < 1e-3);
    }

    #[test]
    fn timed_stream_hands_on_by_the_timeout() {
        let mut a = EpochAssembler::new(EpochOptions::default());
        let mut out = Vec::new();
        let push = |a: &mut EpochAssembler, s: Sentence, t: f64, out: &mut Vec<GnssFix>| {
            a.tick(t, &mut |f| out.push(f));
            a.push(&s, Some(t), &mut |f| out.push(f)).unwrap();
        };
        push(&mut a, gga("120000.00", 7.0), 10.0, &mut out);
        push(&mut a, gst("120000.00"), 10.1, &mut out);
        push(&mut a, gga("120001.00", 7.0), 11.0, &mut out);
        assert_eq!(out.len(), 1, "the first epoch by the next one's start");
        push(&mut a, gst("120001.00"), 11.1, &mut out);
        assert_eq!(out.len(), 2, "at the cycle end, the GST");
        assert_eq!(out[1].t_s, 11.0, "the logger time of the first sentence");
        // The GST of this epoch never comes (an outage begins).
        push(&mut a, gga("120002.00", 7.0), 12.0, &mut out);
        assert_eq!(a.deadline(), Some(13.0));
        a.tick(12.9, &mut |f| out.push(f));
        a.tick(13.0, &mut |f| out.push(f));
        assert_eq!(out.len(), 2);
        a.tick(13.02, &mut |f| out.push(f));
        assert_eq!(out.len(), 3);
        assert_eq!(out[2].t_s, 12.0);
        assert_eq!(a.cycle.by_timeout, 1);
        // After the outage the cycle is still known to end with the GST.
        push(&mut a, gga("120009.00", 7.0), 19.0, &mut out);
        push(&mut a, gst("120009.00"), 19.1, &mut out);
        assert_eq!(out.len(), 4);
        assert_eq!(a.cycle.at_cycle_end, 2);
    }

    #[test]
    fn epoch_waiting_for_a_date_takes_a_late_sentence() {
        // GGA-only cycles without a date: held. Then an epoch with an RMC after its GGA
        // (the learned cycle end): not handed on yet, so the RMC joins it and dates it.
        let mut s = Vec::new();
        for k in 0..3 {
            s.push(gga(&format!("1200{k:02}.00"), 7.0));
        }
        s.extend([gga("120003.00", 7.0), rmc("120003.00", 7.0, 10.0)]);
        let mut a = EpochAssembler::new(EpochOptions::default());
        let (out, rejected) = run(&mut a, &s);
        assert_eq!((out.len(), rejected), (4, 0));
        assert_eq!(a.cycle.late_sentences, 0);
        assert!(out.iter().all(|f| f.utc.is_some()), "all dated by the RMC");
        assert!(out[3].speed_mps.is_some());
    }

    #[test]
    fn resent_rmc_vtg_pair_is_one_epoch() {
        // A plotter re-sends RMC and VTG of one time: one epoch, speed from the last VTG.
        let s = [
            rmc("120000.00", 7.0, 10.0),
            vtg(10.0),
            rmc("120000.00", 7.0, 10.0),
            vtg(10.3),
            rmc("120001.00", 7.0, 10.0),
        ];
        let mut a = EpochAssembler::new(EpochOptions::default());
        let (out, _) = run(&mut a, &s);
        assert_eq!(out.len(), 2);
        assert!((out[0].speed_mps.unwrap() - 10.3 * 0.514_444).abs() < 1e-3);
        // Time-less GGAs with a VTG each: every second VTG begins the next cycle.
        let empty = sentence("GPGGA,,,,,,0,00,,,M,,M,,");
        let s = [gga("120000.00", 7.0), vtg(10.0), empty, vtg(20.0)];
        let mut a = EpochAssembler::new(EpochOptions::default());
        let (out, rejected) = run(&mut a, &s);
        assert_eq!((out.len(), rejected), (1, 0));
        assert!((out[0].speed_mps.unwrap() - 10.0 * 0.514_444).abs() < 1e-3);
    }

    #[test]
    fn times_closer_than_ten_milliseconds_are_one_epoch() {
        let s = [
            sentence("GPGLL,4807.0000,N,01131.0000,E,120000.295,A,A"),
            gga("120000.30", 7.0),
            gga("120000.99", 7.0),
            gga("120001.00", 7.0),
        ];
        let mut a = EpochAssembler::new(EpochOptions::default());
        let (out, _) = run(&mut a, &s);
        assert_eq!(out.len(), 3);
    }
}
