//! The streaming reader: any [`std::io::Read`] in, [`Record`]s and rejections out.
//!
//! Bytes go through the fixed-capacity [`Framer`] (memory stays bounded whatever the
//! input), each line through its format's parser, NMEA sentences through
//! [`parse_sentence_with`] and the [`EpochAssembler`]. Every line ends accepted or rejected
//! ([`Stats`]); each rejection is also handed to the caller as an [`Event::Rejected`].
//!
//! Times: plain NMEA gives seconds since the Unix epoch (UTC) from the receiver's own time;
//! the crate's own log gives the logger's `T`, which must never decrease; GnssLogger and
//! CSV give their own timestamps (Unix seconds). In GnssLogger and CSV input, where sensors
//! interleave, time must not decrease within each stream (fixes, magnetometer,
//! accelerometer, gyroscope, speed, heading, truth); a decrease is `time_backwards`.
//!
//! Forward jumps ([`super::jump`]): a line more than [`ReadOptions::time_jump_s`] ahead of
//! the clock (own log: `T`; GnssLogger and CSV: the latest time of any of their streams; plain
//! NMEA: the receiver's time of day) waits until the lines after it confirm it (a real pause:
//! accepted in its place) or go on from the old clock (rejected as `time_jump`). Lines are
//! therefore parsed first (`Core::parse`: everything that does not depend on the clock)
//! and applied later (`Core::apply`: time order, epochs, samples out); without a suspect
//! the second step follows the first at once.

use super::csv::{CsvMapping, CsvState};
use super::epoch::{EpochAssembler, EpochOptions};
use super::framing::{DEFAULT_MAX_LINE, Frame, FrameError, Framer};

/// The framer's capacity, bytes: room for wide CSV rows (SensorLog writes ~2.5 KB).
/// Lines of the other formats longer than [`DEFAULT_MAX_LINE`] are rejected as overlong.
pub(crate) const MAX_LINE: usize = 8 * 1024;
use super::gnsslogger::{GlLine, GnssLoggerState};
use super::jump::{Decision, JumpGate, LineTime, Verdict};
use super::mount::Mount;
use super::own::{self, OwnLine};
use super::sentence::{Sentence, Tod, parse_sentence_with};
use super::stats::{RejectReason, RejectedLine, Stats};
use crate::gnss::GnssFix;
use crate::sample::Record;
use chrono::NaiveDate;
use std::collections::VecDeque;
use std::fmt;
use std::io::{self, Read};
use std::str::FromStr;

/// Input formats. Names (for `--format`): `auto nmea log gnsslogger csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Format {
    /// Decide from the first bytes.
    #[default]
    Auto,
    /// NMEA 0183 text (binary runs are skipped and counted).
    Nmea,
    /// The crate's own log (`docs/log-format.md`).
    Log,
    /// Android GnssLogger text.
    GnssLogger,
    /// CSV with a column mapping (or a recognised app's header).
    Csv,
}

impl Format {
    /// The `--format` name.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Auto => "auto",
            Format::Nmea => "nmea",
            Format::Log => "log",
            Format::GnssLogger => "gnsslogger",
            Format::Csv => "csv",
        }
    }
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "auto" => Format::Auto,
            "nmea" => Format::Nmea,
            "log" => Format::Log,
            "gnsslogger" => Format::GnssLogger,
            "csv" => Format::Csv,
            _ => {
                return Err(format!(
                    "unknown format `{s}` (want auto, nmea, log, gnsslogger or csv)"
                ));
            }
        })
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Reader settings.
#[derive(Debug, Clone)]
pub struct ReadOptions {
    /// Input format; [`Format::Auto`] by default.
    pub format: Format,
    /// Epoch assembly and time reconstruction (caller's date, week-rollover floor, UERE).
    pub epoch: EpochOptions,
    /// Sensor-to-body mounting applied to MAG, ACC and GYR samples.
    pub mount: Mount,
    /// CSV column mapping; `None` recognises Sensor Logger and SensorLog headers.
    pub csv: Option<CsvMapping>,
    /// Accept NMEA sentences without a `*hh` checksum. By default they are accepted only
    /// until the stream has shown a valid checksum (a receiver that never sends one, as NMEA
    /// 0183 before 2.0 allowed), and rejected as `no_checksum` after that: in a stream with
    /// checksums, a sentence without one is truncated or glued.
    pub accept_no_checksum: bool,
    /// A line more than this far ahead of its stream's clock is held until the lines after
    /// it confirm the new time (a real pause) or go on from the old one (a corrupted stamp,
    /// rejected as `time_jump`), s; see `super::jump`. Default 5 s: well above the spacing
    /// of a running logger's lines (at most 1 s for a 1 Hz receiver, 0.01–0.1 s for sensors)
    /// and the offset between a phone's sensor and GNSS clocks (up to about a second), so an
    /// ordinary log is never held back; and small, because a corrupted stamp less than this
    /// ahead is accepted and costs the lines of its stream up to that far after it
    /// (`time_backwards`). A hold costs a real pause only a few lines of delay.
    /// `f64::INFINITY` (or NaN, or a value ≤ 0) turns the check off.
    pub time_jump_s: f64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            format: Format::default(),
            epoch: EpochOptions::default(),
            mount: Mount::default(),
            csv: None,
            accept_no_checksum: false,
            time_jump_s: DEFAULT_TIME_JUMP_S,
        }
    }
}

/// The default [`ReadOptions::time_jump_s`], s.
pub(crate) const DEFAULT_TIME_JUMP_S: f64 = 5.0;

impl ReadOptions {
    /// Options with a date for inputs that carry none.
    pub fn with_date(mut self, d: NaiveDate) -> Self {
        self.epoch.time.date = Some(d);
        self
    }
}

/// What the reader hands on.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A sample.
    Record(Record),
    /// A rejected line.
    Rejected(RejectedLine),
}

/// Errors that stop a read. Bad lines never do; they are counted.
#[derive(Debug)]
pub enum ReadError {
    /// The source failed.
    Io(io::Error),
    /// The input cannot be read in the requested format (a CSV header without the mapped
    /// columns).
    Format(String),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "read error: {e}"),
            ReadError::Format(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for ReadError {}

impl From<io::Error> for ReadError {
    fn from(e: io::Error) -> Self {
        ReadError::Io(e)
    }
}

const READ_CHUNK: usize = 64 * 1024;

/// Decides the format from the first bytes (the reader looks at up to 4 KiB, deciding on
/// the first complete line that tells): GnssLogger headers or record names, the
/// crate's `T,KIND,` lines, `$`/`!` sentences, or a CSV header (a recognised app's, or any
/// header when the caller has a mapping, `has_mapping`); NMEA otherwise (binary captures).
pub fn detect_format(head: &[u8], has_mapping: bool) -> Format {
    classify(head, has_mapping, false).unwrap_or(Format::Nmea)
}

/// The format the lines of `head` decide, if one does. With `complete_only`, a last line
/// without its line end is not looked at (more bytes may change it).
fn classify(head: &[u8], has_mapping: bool, complete_only: bool) -> Option<Format> {
    let text = String::from_utf8_lossy(head);
    let mut lines: Vec<&str> = text.split(['\n', '\r']).collect();
    if complete_only && !text.ends_with(['\n', '\r']) {
        lines.pop();
    }
    for raw in lines.into_iter().take(200) {
        let line = raw.trim_start();
        if line.is_empty() {
            continue;
        }
        if line.starts_with("# Version: v") || line.starts_with("# Header Description") {
            return Some(Format::GnssLogger);
        }
        if line.starts_with('#') {
            continue;
        }
        if line.starts_with('$') || line.starts_with('!') {
            return Some(Format::Nmea);
        }
        let mut parts = line.splitn(3, ',');
        let first = parts.next().unwrap_or("");
        let second = parts.next();
        if super::gnsslogger::is_record_name(first) && second.is_some() {
            return Some(Format::GnssLogger);
        }
        if let Some(k) = second {
            if first.parse::<f64>().is_ok()
                && matches!(k, "NMEA" | "FIX" | "MAG" | "ACC" | "GYR" | "SPD" | "TRUTH")
            {
                return Some(Format::Log);
            }
        }
        if line.contains([',', ';'])
            && line.bytes().any(|b| b.is_ascii_alphabetic())
            && (has_mapping || CsvMapping::preset_for(line).is_some())
        {
            return Some(Format::Csv);
        }
        // Something else: keep looking a little, then fall back to NMEA.
    }
    None
}

/// Parses a `# Date: yyyy-mm-dd` header (gpsd also writes `2019-3-14`).
pub(crate) fn header_date(line: &str) -> Option<NaiveDate> {
    let rest = line
        .strip_prefix('#')?
        .trim_start()
        .strip_prefix("Date:")?
        .trim();
    let mut it = rest.split('-');
    let y = it.next()?.trim().parse::<i32>().ok()?;
    let m = it.next()?.trim().parse::<u32>().ok()?;
    let d = it.next()?.split_whitespace().next()?.parse::<u32>().ok()?;
    if it.next().is_some() {
        return None;
    }
    NaiveDate::from_ymd_opt(y, m, d)
}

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

/// The time of day of a sentence that starts or joins an epoch by its time (GGA, RMC, GNS,
/// GLL, GST).
fn sentence_tod(s: &Sentence) -> Option<Tod> {
    match s {
        Sentence::Gga(g) => g.tod,
        Sentence::Rmc(r) => r.tod,
        Sentence::Gns(g) => g.tod,
        Sentence::Gll(g) => g.tod,
        Sentence::Gst(g) => g.tod,
        _ => None,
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

struct Core {
    format: Format,
    mount: Mount,
    epochs: EpochAssembler,
    stats: Stats,
    queue: VecDeque<Event>,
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
    csv: CsvState,
    fatal: Option<String>,
    accept_no_checksum: bool,
    /// A sentence with a valid checksum has been read: from now on one is required.
    checksum_seen: bool,
}

impl Core {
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
    fn frame(&mut self, f: Frame<'_>) {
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

    /// The time-jump check ([`super::jump`]), then the line's effects.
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
            Parsed::Nmea { s, t_s: None } => sentence_tod(s).map(LineTime::Receiver),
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
                    Err(super::csv::CsvLineError::Reject(r)) => return Err(r),
                    Err(super::csv::CsvLineError::Fatal(m)) => {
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
    fn end(&mut self) {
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

/// A streaming reader over any [`Read`]. Memory is bounded: a 64 KiB read buffer, an
/// 8 KiB line buffer (`MAX_LINE`; 1 KiB lines except in CSV), one epoch in progress, the
/// last one handed on, at most `HOLD_EPOCHS` epochs waiting for
/// a date, and at most
/// one time-jump suspect with `HOLD_LINES` parsed lines behind it.
pub struct Reader<R: Read> {
    src: R,
    buf: Vec<u8>,
    pos: usize,
    filled: usize,
    eof: bool,
    detected: bool,
    done: bool,
    framer: Box<Framer<MAX_LINE>>,
    core: Core,
}

impl<R: Read> Reader<R> {
    /// A reader with these options.
    pub fn new(src: R, opts: &ReadOptions) -> Self {
        let mut epochs = EpochAssembler::new(opts.epoch);
        if let Some(d) = opts.epoch.time.date {
            epochs.set_header_date(d);
        }
        Self {
            src,
            buf: vec![0; READ_CHUNK],
            pos: 0,
            filled: 0,
            eof: false,
            detected: opts.format != Format::Auto,
            done: false,
            framer: Box::new(Framer::new(opts.format == Format::Csv)),
            core: Core {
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
            },
        }
    }

    /// The format being read (after detection; [`Format::Auto`] before the first read).
    pub fn format(&self) -> Format {
        self.core.format
    }

    /// The counters so far.
    pub fn stats(&self) -> &Stats {
        &self.core.stats
    }

    /// How NMEA epochs were closed (at the receiver's cycle end, by the timeout, by the next
    /// epoch) and how many sentences came after their epoch was handed on.
    pub fn cycle_stats(&self) -> &super::epoch::CycleStats {
        &self.core.epochs.cycle
    }

    fn fill(&mut self) -> Result<(), ReadError> {
        if self.pos == self.filled {
            self.pos = 0;
            self.filled = 0;
        }
        loop {
            match self.src.read(&mut self.buf[self.filled..]) {
                Ok(0) => {
                    self.eof = true;
                    return Ok(());
                }
                Ok(n) => {
                    self.filled += n;
                    return Ok(());
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(ReadError::Io(e)),
            }
        }
    }

    fn detect(&mut self) -> Result<(), ReadError> {
        // Decide on the first line that tells; read up to 4 KiB (or the end) otherwise, so
        // a live stream is not held back longer than its first telling line.
        let has_mapping = self.core.csv.has_mapping();
        let f = loop {
            if let Some(f) = classify(&self.buf[..self.filled], has_mapping, true) {
                break f;
            }
            if self.eof || self.filled >= 4096 {
                break detect_format(&self.buf[..self.filled], has_mapping);
            }
            self.fill()?;
        };
        self.core.format = f;
        *self.framer = Framer::new(f == Format::Csv);
        self.detected = true;
        Ok(())
    }

    /// The next sample or rejection; `Ok(None)` at the end of the input.
    ///
    /// # Errors
    /// [`ReadError::Io`] when the source fails, [`ReadError::Format`] when a CSV header lacks
    /// the mapped columns.
    pub fn next_event(&mut self) -> Result<Option<Event>, ReadError> {
        loop {
            // Events queued before a fatal error are handed on first.
            if let Some(e) = self.core.queue.pop_front() {
                return Ok(Some(e));
            }
            if let Some(m) = self.core.fatal.take() {
                self.done = true;
                return Err(ReadError::Format(m));
            }
            if self.done {
                return Ok(None);
            }
            if !self.detected {
                self.detect()?;
            }
            if self.pos == self.filled {
                if self.eof {
                    if let Some(f) = self.framer.finish() {
                        self.core.frame(f);
                    }
                    self.core.end();
                    self.done = true;
                    continue;
                }
                self.fill()?;
                continue;
            }
            if self.core.fatal.is_some() {
                continue;
            }
            let (n, frame) = self.framer.push(&self.buf[self.pos..self.filled]);
            self.pos += n;
            if let Some(f) = frame {
                self.core.frame(f);
            }
        }
    }

    /// The next sample, skipping rejections (they are still counted in [`Reader::stats`]).
    ///
    /// # Errors
    /// As [`Reader::next_event`].
    pub fn next_record(&mut self) -> Result<Option<Record>, ReadError> {
        loop {
            match self.next_event()? {
                Some(Event::Record(r)) => return Ok(Some(r)),
                Some(Event::Rejected(_)) => continue,
                None => return Ok(None),
            }
        }
    }

    /// Consumes the reader, returning its counters.
    pub fn into_stats(self) -> Stats {
        self.core.stats
    }
}

impl<R: Read> Iterator for Reader<R> {
    type Item = Result<Record, ReadError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_record().transpose()
    }
}

/// Reads a whole log into memory.
///
/// # Errors
/// As [`Reader::next_event`].
pub fn read_all(reader: impl Read, opts: &ReadOptions) -> Result<(Vec<Record>, Stats), ReadError> {
    let mut r = Reader::new(reader, opts);
    let mut out = Vec::new();
    while let Some(rec) = r.next_record()? {
        out.push(rec);
    }
    Ok((out, r.into_stats()))
}
