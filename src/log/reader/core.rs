//! The line pipeline behind the [`Reader`](super::Reader): a framed line is parsed
//! (`Core::parse`, everything that does not depend on the clock), passes the time-jump gate,
//! and is applied (`Core::apply`: time order, epochs, samples out).

use super::detect::header_date;
use super::{Event, Format, ReadOptions};
use crate::gnss::GnssFix;
use crate::log::csv::CsvState;
use crate::log::epoch::EpochAssembler;
use crate::log::framing::{DEFAULT_MAX_LINE, Frame, FrameError};
use crate::log::gnsslogger::{GlLine, GnssLoggerState};
use crate::log::jump::{Decision, JumpGate, LineTime, Verdict};
use crate::log::mount::Mount;
use crate::log::own::{self, OwnLine};
use crate::log::sentence::{Sentence, parse_sentence_with};
use crate::log::stats::{RejectReason, RejectedLine, Stats};
use crate::sample::Record;
use std::collections::VecDeque;

/// The line as text, `None` when it is not UTF-8. The framer lets only ASCII through except
/// in CSV, and for short lines `is_ascii` (a word at a time) is much cheaper than
/// `str::from_utf8` (byte by byte up to an aligned address and after the last whole block).
fn text(bytes: &[u8]) -> Option<&str> {
    if bytes.is_ascii() {
        // SAFETY: every ASCII byte sequence is valid UTF-8.
        Some(unsafe { std::str::from_utf8_unchecked(bytes) })
    } else {
        std::str::from_utf8(bytes).ok()
    }
}

/// A parsed line whose effects (on the clocks, the epochs and the output) are still to come:
/// what the time-jump check holds back.
#[derive(Debug)]
enum Parsed {
    /// Understood, nothing to hand on (comments, headers, an empty CSV row).
    Nothing,
    /// A line of the crate's own log at logger time `t_s`.
    Own { t_s: f64, body: OwnBody },
    /// A GnssLogger sample, checked against its stream's clock.
    Sample(Record),
    /// A CSV row's samples (one time).
    Row(Vec<Record>),
    /// An NMEA sentence: plain NMEA (`t_s` None: its time is the receiver's) or GnssLogger's
    /// (`t_s` its record's timestamp).
    Nmea { s: Sentence, t_s: Option<f64> },
}

#[derive(Debug)]
enum OwnBody {
    Nmea(Sentence),
    Record(Record),
}

/// A line waiting behind a time-jump suspect (or the suspect itself).
#[derive(Debug)]
struct Pending {
    /// Its line number.
    no: u64,
    /// The start of the line, for a rejection's excerpt.
    excerpt: Vec<u8>,
    parsed: Parsed,
}

impl Pending {
    fn new(no: u64, bytes: &[u8], parsed: Parsed) -> Self {
        Self {
            no,
            excerpt: bytes[..bytes.len().min(RejectedLine::EXCERPT_LEN)].to_vec(),
            parsed,
        }
    }
}

pub(super) struct Core {
    pub(super) format: Format,
    mount: Mount,
    pub(super) epochs: EpochAssembler,
    pub(super) stats: Stats,
    pub(super) queue: VecDeque<Event>,
    last_stream_t: [Option<f64>; 7],
    /// The log's clock: the latest accepted time on the log's own clock (own log: `T`, which
    /// must never decrease; GnssLogger and CSV: the latest of their streams).
    log_clock_s: Option<f64>,
    /// Lines numbered so far (counted in `stats` once decided).
    seen: u64,
    jumps: JumpGate<Pending>,
    /// Lines decided behind a suspect, to be checked again in order.
    redo: VecDeque<Pending>,
    gl: GnssLoggerState,
    pub(super) csv: CsvState,
    pub(super) fatal: Option<String>,
    accept_no_checksum: bool,
    /// A sentence with a valid checksum has been read: from now on one is required.
    checksum_seen: bool,
}

impl Core {
    /// The line pipeline for `opts`, before the format is known when it is `Auto`.
    pub(super) fn new(opts: &ReadOptions) -> Self {
        let mut epochs = EpochAssembler::new(opts.epoch);
        if let Some(d) = opts.epoch.time.date {
            epochs.set_header_date(d);
        }
        Self {
            format: opts.format,
            mount: opts.mount,
            epochs,
            stats: Stats::default(),
            queue: VecDeque::new(),
            last_stream_t: [None; 7],
            log_clock_s: None,
            seen: 0,
            jumps: JumpGate::new(opts.time_jump_s),
            redo: VecDeque::new(),
            gl: GnssLoggerState::default(),
            csv: CsvState::new(opts.csv.clone()),
            fatal: None,
            accept_no_checksum: opts.accept_no_checksum,
            checksum_seen: false,
        }
    }

    fn next_line(&mut self) -> u64 {
        self.seen = self.seen.saturating_add(1);
        self.seen
    }

    fn reject(&mut self, no: u64, reason: RejectReason, bytes: &[u8]) {
        let r = RejectedLine::new(no, reason, bytes);
        self.stats.reject(&r);
        self.queue.push_back(Event::Rejected(r));
    }

    /// Inlined, so that a line reaches [`Core::frame_line`] in registers.
    #[inline]
    pub(super) fn frame(&mut self, f: Frame<'_>) {
        match f {
            Frame::Rejected(e) => {
                let reason = match e {
                    FrameError::Overlong => RejectReason::Overlong,
                    FrameError::Binary => RejectReason::Binary,
                    FrameError::Truncated => RejectReason::Truncated,
                };
                let no = self.next_line();
                self.reject(no, reason, b"");
            }
            Frame::Line(bytes) => self.frame_line(bytes),
        }
    }

    fn frame_line(&mut self, bytes: &[u8]) {
        let no = self.next_line();
        if bytes.len() > DEFAULT_MAX_LINE && self.format != Format::Csv {
            self.reject(no, RejectReason::Overlong, b"");
            return;
        }
        let r = match text(bytes) {
            Some(text) => self.parse(text),
            None => Err(RejectReason::Binary),
        };
        match r {
            // Nothing the clock decides: counted at once, even behind a suspect.
            Ok(Parsed::Nothing) => self.stats.accept(),
            Ok(p) => self.gate(no, bytes, p),
            Err(reason) => self.reject(no, reason, bytes),
        }
        if self.fatal.is_some() {
            self.release_all();
        }
    }

    /// The time-jump check ([`jump`](crate::log::jump)), then the line's effects.
    #[inline(always)]
    fn gate(&mut self, no: u64, bytes: &[u8], p: Parsed) {
        if self.jumps.is_holding() {
            self.redo.push_back(Pending::new(no, bytes, p));
            self.drain();
            return;
        }
        if let Some(t) = self.line_time(&p) {
            let clock = self.clock();
            if self.is_suspect(&p, clock.as_ref(), &t) {
                // Nothing is held (checked above), so the hold takes it.
                let _ = self.jumps.hold(Pending::new(no, bytes, p), t, clock);
                return;
            }
        }
        self.settle(no, bytes, p);
    }

    /// Whether a line at `t` must wait ([`JumpGate::is_suspect`]); not a sentence that the
    /// epochs reject as going backwards anyway (a time of day ahead, a date behind).
    fn is_suspect(&self, p: &Parsed, clock: Option<&LineTime>, t: &LineTime) -> bool {
        self.jumps.is_suspect(clock, t)
            && !matches!(p, Parsed::Nmea { s, t_s: None } if self.epochs.is_behind(s))
    }

    /// Checks the lines in `redo` in order.
    fn drain(&mut self) {
        while let Some(p) = self.redo.pop_front() {
            let t = self.line_time(&p.parsed);
            let p = match self.jumps.follow(p, t.as_ref()) {
                Ok(Some(d)) => {
                    self.decide(d);
                    continue;
                }
                Ok(None) => continue,
                Err(p) => p,
            };
            // Nothing held.
            if let Some(t) = t {
                let clock = self.clock();
                if self.is_suspect(&p.parsed, clock.as_ref(), &t) {
                    let _ = self.jumps.hold(p, t, clock);
                    continue;
                }
            }
            self.settle(p.no, &p.excerpt, p.parsed);
        }
    }

    fn decide(&mut self, d: Decision<Pending>) {
        let s = d.suspect;
        match d.verdict {
            Verdict::Confirmed => self.settle(s.no, &s.excerpt, s.parsed),
            Verdict::Rejected => self.reject(s.no, RejectReason::TimeJump, &s.excerpt),
        }
        // The lines held behind it come before anything still waiting.
        for f in d.followers.into_iter().rev() {
            self.redo.push_front(f);
        }
    }

    /// Decides every waiting suspect on the votes so far (end of input, fatal error).
    fn release_all(&mut self) {
        while let Some(d) = self.jumps.force() {
            self.decide(d);
            self.drain();
        }
    }

    #[inline(always)]
    fn settle(&mut self, no: u64, bytes: &[u8], p: Parsed) {
        match self.apply(p) {
            Ok(()) => self.stats.accept(),
            Err(reason) => self.reject(no, reason, bytes),
        }
    }

    /// The stream's clock for the time-jump check.
    #[inline]
    fn clock(&self) -> Option<LineTime> {
        match self.format {
            Format::Nmea | Format::Auto => {
                self.epochs.last_stamp().map(|s| LineTime::Receiver(s.tod))
            }
            _ => self.log_clock_s.map(LineTime::Log),
        }
    }

    /// A line's time for the time-jump check; `None` for lines without one of their own
    /// (VTG, GSA, heading sentences of plain NMEA).
    #[inline]
    fn line_time(&self, p: &Parsed) -> Option<LineTime> {
        match p {
            Parsed::Nothing => None,
            Parsed::Own { t_s, .. } => Some(LineTime::Log(*t_s)),
            Parsed::Sample(r) => Some(LineTime::Log(r.t_s())),
            Parsed::Row(recs) => recs.first().map(|r| LineTime::Log(r.t_s())),
            Parsed::Nmea { t_s: Some(t), .. } => Some(LineTime::Log(*t)),
            Parsed::Nmea { s, t_s: None } => s.epoch_tod().map(LineTime::Receiver),
        }
    }

    fn advance_log_clock(&mut self, t_s: f64) {
        if self.log_clock_s.is_none_or(|c| t_s > c) {
            self.log_clock_s = Some(t_s);
        }
    }

    /// Parses a line. Rejections that do not depend on the clock's later moves are made
    /// here; what does (time order, epochs) waits for [`Core::apply`].
    #[inline]
    fn parse(&mut self, text: &str) -> Result<Parsed, RejectReason> {
        match self.format {
            Format::Nmea | Format::Auto => {
                if text.starts_with('#') {
                    if let Some(d) = header_date(text) {
                        self.epochs.set_header_date(d);
                    }
                    return Ok(Parsed::Nothing);
                }
                let s = self.parse_nmea(text)?;
                Ok(Parsed::Nmea { s, t_s: None })
            }
            Format::Log => {
                if text.starts_with('#') {
                    return Ok(Parsed::Nothing);
                }
                let parsed = own::parse_line(text)?;
                let t_s = match &parsed {
                    OwnLine::Nmea { t_s, .. } => *t_s,
                    OwnLine::Record(r) => r.t_s(),
                };
                // Before the sentence's own checks, as a line's first fault wins. The clock
                // only moves forward, so a line behind it now stays behind it.
                if self.log_clock_s.is_some_and(|l| t_s < l) {
                    return Err(RejectReason::TimeBackwards);
                }
                let body = match parsed {
                    OwnLine::Nmea { sentence, .. } => OwnBody::Nmea(self.parse_nmea(sentence)?),
                    OwnLine::Record(r) => OwnBody::Record(r),
                };
                Ok(Parsed::Own { t_s, body })
            }
            Format::GnssLogger => match self.gl.parse_line(text)? {
                GlLine::Comment => Ok(Parsed::Nothing),
                GlLine::Nmea {
                    sentence,
                    utc_date,
                    t_s,
                } => {
                    if let Some(d) = utc_date {
                        self.epochs.set_header_date(d);
                    }
                    let s = self.parse_nmea(sentence)?;
                    Ok(Parsed::Nmea { s, t_s: Some(t_s) })
                }
                GlLine::Record(r) => Ok(Parsed::Sample(r)),
            },
            Format::Csv => {
                let recs = match self.csv.parse_line(text) {
                    Ok(r) => r,
                    Err(crate::log::csv::CsvLineError::Reject(r)) => return Err(r),
                    Err(crate::log::csv::CsvLineError::Fatal(m)) => {
                        self.fatal = Some(m);
                        return Err(RejectReason::Malformed);
                    }
                };
                if recs.is_empty() {
                    return Ok(Parsed::Nothing);
                }
                self.row_in_order(&recs)?;
                Ok(Parsed::Row(recs))
            }
        }
    }

    /// A CSV row's samples share its time: each must be in order on its stream.
    fn row_in_order(&self, recs: &[Record]) -> Result<(), RejectReason> {
        for r in recs {
            let s = r.stream() as usize;
            if self.last_stream_t[s].is_some_and(|l| r.t_s() < l) {
                return Err(RejectReason::TimeBackwards);
            }
        }
        Ok(())
    }

    /// A line's effects: time order, epochs, samples handed on.
    #[inline(always)]
    fn apply(&mut self, p: Parsed) -> Result<(), RejectReason> {
        match p {
            Parsed::Nothing => Ok(()),
            Parsed::Own { t_s, body } => {
                if self.log_clock_s.is_some_and(|l| t_s < l) {
                    return Err(RejectReason::TimeBackwards);
                }
                // An NMEA epoch whose cycle end is overdue goes first.
                self.tick(t_s);
                match body {
                    OwnBody::Nmea(s) => self.nmea(s, Some(t_s))?,
                    OwnBody::Record(r) => {
                        if matches!(r, Record::Fix(_)) {
                            // Keep the fix stream in time order: close the NMEA epoch first.
                            self.finish();
                        }
                        self.emit(r)
                    }
                }
                self.log_clock_s = Some(t_s);
                Ok(())
            }
            Parsed::Sample(r) => {
                let t = r.t_s();
                self.checked_emit(r)?;
                self.advance_log_clock(t);
                Ok(())
            }
            Parsed::Row(recs) => {
                self.row_in_order(&recs)?;
                let t = recs.first().map(Record::t_s);
                for r in recs {
                    self.checked_emit(r)?;
                }
                if let Some(t) = t {
                    self.advance_log_clock(t);
                }
                Ok(())
            }
            Parsed::Nmea { s, t_s } => {
                self.nmea(s, None)?;
                if let Some(t) = t_s {
                    self.advance_log_clock(t);
                }
                Ok(())
            }
        }
    }

    fn checked_emit(&mut self, r: Record) -> Result<(), RejectReason> {
        let s = r.stream() as usize;
        let t = r.t_s();
        if self.last_stream_t[s].is_some_and(|l| t < l) {
            return Err(RejectReason::TimeBackwards);
        }
        self.last_stream_t[s] = Some(t);
        self.emit(r);
        Ok(())
    }

    fn emit(&mut self, mut r: Record) {
        if !self.mount.is_identity() {
            match &mut r {
                Record::Mag { ut: v, .. } => *v = self.mount.apply_mag(*v),
                Record::Acc { mps2: v, .. } => *v = self.mount.apply_acc(*v),
                Record::Gyr { rad_s: v, .. } => *v = self.mount.apply_gyr(*v),
                _ => {}
            }
        }
        self.queue.push_back(Event::Record(r));
    }

    fn nmea(&mut self, s: Sentence, t_log: Option<f64>) -> Result<(), RejectReason> {
        if let Sentence::Heading(h) = s {
            let t = t_log
                .or_else(|| self.epochs.current_t_s())
                .ok_or(RejectReason::NoTime)?;
            if let Some(h) = h {
                let r = Record::Heading {
                    t_s: t,
                    heading_deg: h.heading_deg,
                    is_true: h.is_true,
                };
                if t_log.is_some() {
                    self.emit(r);
                } else {
                    self.checked_emit(r)?;
                }
            }
            return Ok(());
        }
        let queue = &mut self.queue;
        let epochs_out = &mut self.stats.epochs;
        self.epochs.push(&s, t_log, &mut |f| {
            *epochs_out = epochs_out.saturating_add(1);
            queue.push_back(Event::Record(Record::Fix(f)));
        })?;
        self.stats.week_rollover_corrected = self.epochs.rollovers_corrected;
        self.stats.time_resets = self.epochs.time_resets;
        Ok(())
    }

    /// The end of the input: waiting suspects decided, the last epoch handed on.
    pub(super) fn end(&mut self) {
        self.release_all();
        self.finish();
    }

    /// Parses a sentence under the checksum policy ([`ReadOptions::accept_no_checksum`]). A
    /// sentence of the receiver's cycle with a bad value still counts for the cycle (it may be
    /// the one that ends it).
    fn parse_nmea(&mut self, text: &str) -> Result<Sentence, RejectReason> {
        let parsed = parse_sentence_with(text, self.accept_no_checksum || !self.checksum_seen);
        if !self.checksum_seen
            && text.contains('*')
            && matches!(
                parsed,
                Ok(_) | Err(RejectReason::Unsupported | RejectReason::OutOfRange)
            )
        {
            // The envelope's checksum was verified (these come after it).
            self.checksum_seen = true;
        }
        if let Err(RejectReason::OutOfRange) = parsed {
            if let Some(kind) = text.get(3..6) {
                self.with_epochs(|e, mut out| e.rejected_sentence(kind, &mut out));
            }
        }
        parsed
    }

    /// Runs `f` on the epoch assembler, queueing the fixes it hands on.
    fn with_epochs(&mut self, f: impl FnOnce(&mut EpochAssembler, &mut dyn FnMut(GnssFix))) {
        let queue = &mut self.queue;
        let epochs_out = &mut self.stats.epochs;
        f(&mut self.epochs, &mut |fix| {
            *epochs_out = epochs_out.saturating_add(1);
            queue.push_back(Event::Record(Record::Fix(fix)));
        });
    }

    /// The logger's clock reached `t` (the crate's own log): the epoch assembler's timeout.
    #[inline]
    fn tick(&mut self, t: f64) {
        if self.epochs.deadline().is_some_and(|d| t > d) {
            self.with_epochs(|e, mut out| e.tick(t, &mut out));
        }
    }

    fn finish(&mut self) {
        self.with_epochs(|e, mut out| e.finish(&mut out));
    }
}
