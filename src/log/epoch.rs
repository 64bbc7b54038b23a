//! Epoch assembly: the sentences of one time of day become one [`GnssFix`].
//!
//! GGA, RMC, GNS, GLL and GST carry a time of day (times within 10 ms are one epoch); VTG and GSA join the epoch in
//! progress; ZDA only sets the date (it is a clock, often a second ahead of the fix). A sentence with a new time of day closes the epoch in progress; so does a
//! second VTG (it belongs to the next cycle). Talkers merge: a `GP` and a `GN` GGA of the
//! same time are one epoch. A sentence that contradicts the epoch (a position more than
//! [`EpochOptions::conflict_m`] away, a speed more than [`EpochOptions::conflict_mps`]
//! different, another date) is rejected as [`RejectReason::EpochConflict`] and changes
//! nothing.
//!
//! Position: from RMC or GLL (the last of them), else GNS or GGA, as gpsd chooses; speed and
//! course: the last sentence that gives them (receivers repeat one value, so this only
//! matters for re-sent data and for the decimals). Fix kind by
//! priority GGA, GNS, RMC, GLL; altitude from GGA, else GNS; HDOP from GGA/GNS, else GSA. Any receiver
//! dead-reckoning flag (GGA quality 6, FAA mode `E`, RMC status `E`) makes the epoch
//! [`FixKind::Dr`]. The position sigma is GST's `sqrt((σ_lat² + σ_lon²)/2)` when present,
//! else `HDOP × UERE / √2` (HDOP scales the horizontal RMS error, two axes).
//!
//! An epoch is handed on when the next one starts, or at the end of the input; only epochs
//! with a position become fixes.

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
    /// Opt-in time-base reset (hazard C2): after this many consecutive epochs rejected as
    /// `time_backwards` that are themselves in increasing time order (a receiver reset, two
    /// logs concatenated), the new timeline is accepted from that epoch on and
    /// [`EpochAssembler::time_resets`] counts it. The output clock then steps back once.
    /// `None` (the default): time going backwards is always rejected.
    pub time_reset_after: Option<u32>,
}

impl Default for EpochOptions {
    fn default() -> Self {
        Self {
            uere_m: 5.0,
            conflict_m: 20.0,
            conflict_mps: 1.0,
            time: TimeOptions::default(),
            time_reset_after: None,
        }
    }
}

/// Times of day closer than this are one epoch: receivers print the same instant with
/// different decimals in different sentences (GLL `200619.295`, GGA `200619.30`).
pub const SAME_EPOCH_NS: u64 = 10_000_000;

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
        }
    }
}

/// Assembles epochs from validated sentences.
#[derive(Debug, Clone)]
pub struct EpochAssembler {
    opts: EpochOptions,
    clock: Clock,
    cur: Option<Partial>,
    /// Epochs without a receiver date, held until one arrives (at most [`HOLD_EPOCHS`]).
    held: std::collections::VecDeque<(GnssFix, Stamp, bool)>,
    /// The last time handed on (plain NMEA): nothing earlier is handed on after it.
    last_out_t: Option<f64>,
    /// Consecutive backwards epochs on one new timeline, and the last of them.
    back_run: u32,
    back_last: Option<Stamp>,
    /// Week-rollover corrections made.
    pub rollovers_corrected: u64,
    /// Time-base resets made (see [`EpochOptions::time_reset_after`]).
    pub time_resets: u64,
}

/// How many epochs wait for a receiver date (RMC/ZDA) before a header's or a stand-in date
/// is taken as final (a date from the caller is final at once). When the receiver's date arrives within this many
/// epochs, the held epochs are moved onto it, so the output clock never steps back.
pub const HOLD_EPOCHS: usize = 16;

fn distance_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    let m_per_deg = 111_320.0;
    let dn = (a.0 - b.0) * m_per_deg;
    let de = (a.1 - b.1) * m_per_deg * (a.0.to_radians()).cos();
    (dn * dn + de * de).sqrt()
}

impl EpochAssembler {
    /// An assembler.
    pub fn new(opts: EpochOptions) -> Self {
        Self {
            opts,
            clock: Clock::new(opts.time),
            cur: None,
            held: std::collections::VecDeque::new(),
            last_out_t: None,
            back_run: 0,
            back_last: None,
            rollovers_corrected: 0,
            time_resets: 0,
        }
    }

    /// A `# Date:` header's date.
    pub fn set_header_date(&mut self, d: NaiveDate) {
        self.clock.set_header_date(d);
    }

    /// The time of the epoch in progress, else of the last one, on the output clock: for
    /// samples without a time of their own (heading sentences in plain NMEA).
    pub fn current_t_s(&self) -> Option<f64> {
        if let Some(p) = &self.cur {
            if let Some(t) = p.t_log {
                return Some(t);
            }
            if let Some(s) = p.stamp {
                return Some(s.t_s());
            }
        }
        self.clock.last().map(|s| s.t_s())
    }

    /// The latest stamp on the clock (`None` before the first timed sentence): the reader's
    /// time-jump check compares a sentence's time of day with it before the sentence is merged.
    pub fn last_stamp(&self) -> Option<Stamp> {
        self.clock.last()
    }

    /// Whether [`Self::push`] would reject `s` as [`RejectReason::TimeBackwards`] for
    /// starting an epoch before the clock's last time (plain NMEA), changing nothing: the
    /// reader's time-jump check leaves such a sentence to `push` (a time of day ahead with a
    /// date behind is going backwards, not a jump).
    pub fn is_behind(&self, s: &Sentence) -> bool {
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
    /// `None` for plain NMEA. A finished epoch is handed to `out`.
    ///
    /// # Errors
    /// [`RejectReason::TimeBackwards`] or [`RejectReason::EpochConflict`]; the assembler is
    /// unchanged then.
    pub fn push(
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
        if matches!(s, Sentence::Vtg(_)) && self.cur.as_ref().is_some_and(|p| p.has_vtg) {
            self.flush(out);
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
                    .is_some_and(|st| st.tod.0.abs_diff(tod.0) <= SAME_EPOCH_NS);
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
                        self.flush(out);
                        self.release(out);
                        self.clock.reset();
                        self.last_out_t = None;
                        self.time_resets = self.time_resets.saturating_add(1);
                        stamp = self.clock.place(tod, date);
                    }
                    self.back_run = 0;
                    self.back_last = None;
                    let inferred = self.clock.place_inferred(tod);
                    // A partial without a time (VTG/GSA first) is adopted by this epoch.
                    let adopt = self.cur.as_ref().is_some_and(|p| p.stamp.is_none());
                    if !adopt {
                        self.flush(out);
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
        Ok(())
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
        let Some(p) = self.cur.take() else { return };
        let (Some((lat, lon)), Some(stamp)) = (p.pos, p.stamp) else {
            return;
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
        let t_s = p.t_log.unwrap_or_else(|| stamp.t_s());
        let fix = GnssFix {
            t_s,
            utc: stamp.utc(),
            lat_deg: lat,
            lon_deg: lon,
            alt_m: p.alt_m,
            kind,
            sats: p.sats,
            hdop: p.hdop,
            speed_mps: p.speed_mps,
            course_deg: p.course_deg,
            sigma_m,
            mag_var_deg: p.mag_var_deg,
        };
        let from_log = p.t_log.is_some();
        // The caller's date is trusted: no waiting (a live GGA-only stream with `--date`).
        if stamp.source != DateSource::Receiver
            && self.opts.time.date.is_none()
            && self.held.len() < HOLD_EPOCHS
        {
            self.held.push_back((fix, stamp, from_log));
            return;
        }
        self.release(out);
        self.hand_on(fix, from_log, out);
    }

    fn hand_on(&mut self, fix: GnssFix, from_log: bool, out: &mut impl FnMut(GnssFix)) {
        if !from_log {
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
        t_log.is_none() && self.last_out_t.is_some_and(|t| s.t_s() < t)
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
                    f.t_s = st.t_s();
                }
            }
        }
    }

    /// Hands on the epoch in progress and any held epochs now (before a fix from another
    /// source, so that fixes stay in time order), or at the end of the input.
    pub fn finish(&mut self, out: &mut impl FnMut(GnssFix)) {
        self.flush(out);
        self.release(out);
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
    fn time_base_reset_is_opt_in() {
        let mut s = vec![gga("120000", 7.0), gga("120001", 7.0)];
        for t in ["110000", "110001", "110002", "110003"] {
            s.push(gga(t, 7.0));
        }
        let (out, rejected) = run(&mut EpochAssembler::new(EpochOptions::default()), &s);
        assert_eq!((out.len(), rejected), (2, 4));
        let mut a = EpochAssembler::new(EpochOptions {
            time_reset_after: Some(3),
            ..Default::default()
        });
        let (out, rejected) = run(&mut a, &s);
        assert_eq!((out.len(), rejected, a.time_resets), (4, 2, 1));
    }
}
