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

use super::csv::{CsvMapping, CsvState};
use super::epoch::{EpochAssembler, EpochOptions};
use super::framing::{DEFAULT_MAX_LINE, Frame, FrameError, Framer};
use crate::gnss::GnssFix;

/// The framer's capacity, bytes: room for wide CSV rows (SensorLog writes ~2.5 KB).
/// Lines of the other formats longer than [`DEFAULT_MAX_LINE`] are rejected as overlong.
pub const MAX_LINE: usize = 8 * 1024;
use super::gnsslogger::{GlLine, GnssLoggerState};
use super::mount::Mount;
use super::own::{self, OwnLine};
use super::record::Record;
use super::sentence::{Sentence, parse_sentence_with};
use super::stats::{RejectReason, Rejection, Stats};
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
#[derive(Debug, Clone, Default)]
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
}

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
    Rejected(Rejection),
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

/// Per-stream monotonic time check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stream {
    Fix = 0,
    Mag,
    Acc,
    Gyr,
    Spd,
    Heading,
    Truth,
}

fn stream_of(r: &Record) -> Stream {
    match r {
        Record::Fix(_) => Stream::Fix,
        Record::Mag { .. } => Stream::Mag,
        Record::Acc { .. } => Stream::Acc,
        Record::Gyr { .. } => Stream::Gyr,
        Record::Spd { .. } => Stream::Spd,
        Record::Heading { .. } => Stream::Heading,
        Record::Truth(_) => Stream::Truth,
    }
}

/// Parses a `# Date: yyyy-mm-dd` header (gpsd also writes `2019-3-14`).
pub fn header_date(line: &str) -> Option<NaiveDate> {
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

struct Core {
    format: Format,
    mount: Mount,
    epochs: EpochAssembler,
    stats: Stats,
    queue: VecDeque<Event>,
    last_stream_t: [Option<f64>; 7],
    last_log_t: Option<f64>,
    gl: GnssLoggerState,
    csv: CsvState,
    fatal: Option<String>,
    accept_no_checksum: bool,
    /// A sentence with a valid checksum has been read: from now on one is required.
    checksum_seen: bool,
}

impl Core {
    fn reject(&mut self, reason: RejectReason, bytes: &[u8]) {
        let r = Rejection::new(self.stats.lines.saturating_add(1), reason, bytes);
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
                self.reject(reason, b"");
            }
            Frame::Line(bytes) => self.frame_line(bytes),
        }
    }

    fn frame_line(&mut self, bytes: &[u8]) {
        if bytes.len() > DEFAULT_MAX_LINE && self.format != Format::Csv {
            self.reject(RejectReason::Overlong, b"");
            return;
        }
        let r = match text(bytes) {
            Some(text) => self.line(text),
            None => Err(RejectReason::Binary),
        };
        match r {
            Ok(()) => self.stats.accept(),
            Err(reason) => self.reject(reason, bytes),
        }
    }

    fn line(&mut self, text: &str) -> Result<(), RejectReason> {
        match self.format {
            Format::Nmea | Format::Auto => {
                if text.starts_with('#') {
                    if let Some(d) = header_date(text) {
                        self.epochs.set_header_date(d);
                    }
                    return Ok(());
                }
                self.nmea(text, None)
            }
            Format::Log => {
                if text.starts_with('#') {
                    return Ok(());
                }
                let parsed = own::parse_line(text)?;
                let t = match &parsed {
                    OwnLine::Nmea { t_s, .. } => *t_s,
                    OwnLine::Record(r) => r.t_s(),
                };
                if self.last_log_t.is_some_and(|l| t < l) {
                    return Err(RejectReason::TimeBackwards);
                }
                match parsed {
                    OwnLine::Nmea { t_s, sentence } => self.nmea(sentence, Some(t_s))?,
                    OwnLine::Record(r) => {
                        if matches!(r, Record::Fix(_)) {
                            // Keep the fix stream in time order: close the NMEA epoch first.
                            self.finish();
                        }
                        // An NMEA epoch whose cycle end is overdue goes first.
                        self.tick(r.t_s());
                        self.emit(r)
                    }
                }
                self.last_log_t = Some(t);
                Ok(())
            }
            Format::GnssLogger => match self.gl.parse_line(text)? {
                GlLine::Comment => Ok(()),
                GlLine::Nmea { sentence, utc_date } => {
                    if let Some(d) = utc_date {
                        self.epochs.set_header_date(d);
                    }
                    self.nmea(sentence, None)
                }
                GlLine::Record(r) => self.checked_emit(r),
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
                // All samples of a row share its time: check once, on the first stream.
                for r in &recs {
                    let s = stream_of(r) as usize;
                    if self.last_stream_t[s].is_some_and(|l| r.t_s() < l) {
                        return Err(RejectReason::TimeBackwards);
                    }
                }
                for r in recs {
                    self.checked_emit(r)?;
                }
                Ok(())
            }
        }
    }

    fn checked_emit(&mut self, r: Record) -> Result<(), RejectReason> {
        let s = stream_of(&r) as usize;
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
                Record::Mag { ut: v, .. }
                | Record::Acc { mps2: v, .. }
                | Record::Gyr { rad_s: v, .. } => *v = self.mount.apply(*v),
                _ => {}
            }
        }
        self.queue.push_back(Event::Record(r));
    }

    /// Parses a sentence under the checksum policy ([`ReadOptions::accept_no_checksum`]).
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
        parsed
    }

    fn nmea(&mut self, text: &str, t_log: Option<f64>) -> Result<(), RejectReason> {
        let s = match self.parse_nmea(text) {
            Ok(s) => s,
            Err(RejectReason::OutOfRange) => {
                // A sentence of the receiver's cycle with a bad value: the cycle still
                // counts it (it may be the one that ends it).
                if let Some(kind) = text.get(3..6) {
                    self.with_epochs(|e, mut out| e.rejected_sentence(kind, &mut out));
                }
                return Err(RejectReason::OutOfRange);
            }
            Err(e) => return Err(e),
        };
        if let Some(t) = t_log {
            // An NMEA epoch whose cycle end is overdue goes first.
            self.tick(t);
        }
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
/// 8 KiB line buffer ([`MAX_LINE`]; 1 KiB lines except in CSV), one epoch in progress, the
/// last one handed on, and at most [`HOLD_EPOCHS`](super::epoch::HOLD_EPOCHS) epochs
/// waiting for a date.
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
                last_log_t: None,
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
                    self.core.finish();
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

    /// How NMEA epochs were closed (at the receiver's cycle end, by the timeout, by the next
    /// epoch) and how many sentences came after their epoch was handed on.
    pub fn cycle_stats(&self) -> &super::epoch::CycleStats {
        &self.core.epochs.cycle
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
