//! The streaming reader: any [`std::io::Read`] in, [`Record`]s and rejections out.
//!
//! Bytes go through the fixed-capacity [`Framer`] (memory stays bounded whatever the
//! input), each line through its format's parser, NMEA sentences through
//! [`parse_sentence_with`](super::sentence::parse_sentence_with) and the
//! [`EpochAssembler`](super::epoch::EpochAssembler). Every line ends accepted or rejected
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

use super::framing::Framer;
use super::stats::{RejectedLine, Stats};
use crate::sample::Record;
use std::fmt;
use std::io::{self, Read};

mod core;
mod detect;
mod options;

use self::core::Core;
use detect::classify;
pub use detect::detect_format;
pub use options::{Format, ReadOptions};

/// The framer's capacity, bytes: room for wide CSV rows (SensorLog writes ~2.5 KB).
/// Lines of the other formats longer than
/// [`DEFAULT_MAX_LINE`](super::framing::DEFAULT_MAX_LINE) are rejected as overlong.
pub(crate) const MAX_LINE: usize = 8 * 1024;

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
        Self {
            src,
            buf: vec![0; READ_CHUNK],
            pos: 0,
            filled: 0,
            eof: false,
            detected: opts.format != Format::Auto,
            done: false,
            framer: Box::new(Framer::new(opts.format == Format::Csv)),
            core: Core::new(opts),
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
