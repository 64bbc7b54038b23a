//! Accounting: every line a reader sees ends accepted, or rejected under one typed reason.
//!
//! Invariant: `lines == accepted + Σ rejected[reason]`, always (property-tested).

use std::fmt;

/// Why a line was rejected. [`RejectReason::as_str`] gives the snake_case name the CLI
/// prints in its `summary:` line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RejectReason {
    /// The NMEA checksum does not match the sentence.
    Checksum,
    /// An NMEA sentence without a `*hh` checksum (policy: rejected).
    NoChecksum,
    /// Bytes after the `*hh` checksum.
    TrailingBytes,
    /// A field or the record structure cannot be parsed (bad syntax, NaN, `inf`, exponent,
    /// `+` sign, wrong field count, bad talker, ...).
    Malformed,
    /// A field parses but is outside its physical range (latitude > 90°, minutes ≥ 60,
    /// negative speed, course ≥ 360°, HDOP ≤ 0, non-finite sensor value, ...).
    OutOfRange,
    /// A well-formed record of a type this reader does not use (proprietary sentences,
    /// AIS, GnssLogger `Raw`, ...).
    Unsupported,
    /// A time earlier than the last accepted time of the same stream.
    TimeBackwards,
    /// A time implausibly far ahead of the stream's clock (more than
    /// [`ReadOptions::time_jump_s`](super::ReadOptions::time_jump_s)) that the lines after it
    /// do not confirm: they go on from the old clock (a corrupted stamp, a logger glitch).
    TimeJump,
    /// A sentence of an epoch that contradicts what the epoch already holds (two positions
    /// more than the configured distance apart, different speeds, ...).
    EpochConflict,
    /// A line longer than the framer's capacity (its bytes are discarded up to the next
    /// line end or `$`/`!`).
    Overlong,
    /// A run of binary or non-ASCII bytes (skipped to the next line end or `$`/`!`).
    Binary,
    /// A sentence cut short: interrupted by a new `$`/`!`, or by the end of the input.
    Truncated,
    /// A GnssLogger `Fix` from a non-GNSS provider (`FLP` fused, `NLP` network).
    NotGnss,
    /// A sample that duplicates another stream of the same sensor (GnssLogger `Mag` when
    /// `UncalMag` is read, and so on).
    Duplicate,
    /// A sample that cannot be placed on the clock (a heading sentence before any time is
    /// known in a plain NMEA stream).
    NoTime,
}

impl RejectReason {
    /// Every reason, in the order the summary prints them.
    pub const ALL: [RejectReason; 15] = [
        RejectReason::Checksum,
        RejectReason::NoChecksum,
        RejectReason::TrailingBytes,
        RejectReason::Malformed,
        RejectReason::OutOfRange,
        RejectReason::Unsupported,
        RejectReason::TimeBackwards,
        RejectReason::TimeJump,
        RejectReason::EpochConflict,
        RejectReason::Overlong,
        RejectReason::Binary,
        RejectReason::Truncated,
        RejectReason::NotGnss,
        RejectReason::Duplicate,
        RejectReason::NoTime,
    ];

    /// The snake_case name used in summaries and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            RejectReason::Checksum => "checksum",
            RejectReason::NoChecksum => "no_checksum",
            RejectReason::TrailingBytes => "trailing_bytes",
            RejectReason::Malformed => "malformed",
            RejectReason::OutOfRange => "out_of_range",
            RejectReason::Unsupported => "unsupported",
            RejectReason::TimeBackwards => "time_backwards",
            RejectReason::TimeJump => "time_jump",
            RejectReason::EpochConflict => "epoch_conflict",
            RejectReason::Overlong => "overlong",
            RejectReason::Binary => "binary",
            RejectReason::Truncated => "truncated",
            RejectReason::NotGnss => "not_gnss",
            RejectReason::Duplicate => "duplicate",
            RejectReason::NoTime => "no_time",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for RejectReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One rejected line, handed to the caller.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RejectedLine {
    /// 1-based number of the line among the lines the reader counted.
    pub line: u64,
    /// Why it was rejected.
    pub reason: RejectReason,
    /// The start of the line (at most [`RejectedLine::EXCERPT_LEN`] bytes, non-printable
    /// bytes shown as `\xNN`); empty for binary runs and overlong lines.
    pub excerpt: String,
}

impl RejectedLine {
    /// Maximum excerpt length, bytes of input.
    pub const EXCERPT_LEN: usize = 80;

    /// Builds a rejection with an excerpt of `bytes`.
    pub fn new(line: u64, reason: RejectReason, bytes: &[u8]) -> Self {
        let mut excerpt = String::new();
        for &b in bytes.iter().take(Self::EXCERPT_LEN) {
            if (0x20..0x7f).contains(&b) {
                excerpt.push(b as char);
            } else {
                excerpt.push_str(&format!("\\x{b:02X}"));
            }
        }
        Self {
            line,
            reason,
            excerpt,
        }
    }
}

/// Counters for one read. Counters saturate; they never wrap.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Stats {
    /// Lines seen (non-empty lines, plus binary runs and overlong lines, each counted once).
    pub lines: u64,
    /// Lines accepted: parsed, validated and used (or, for comments and headers, understood).
    pub accepted: u64,
    rejected: [u64; RejectReason::ALL.len()],
    /// Receiver dates below the week-rollover floor that were corrected by +1024 weeks
    /// (the lines are still accepted).
    pub week_rollover_corrected: u64,
    /// GNSS epochs emitted.
    pub epochs: u64,
    /// Time-base resets (opt-in, `EpochOptions::time_reset_after`).
    pub time_resets: u64,
    /// The first few rejections, for reports.
    pub examples: Vec<RejectedLine>,
}

impl Stats {
    /// How many rejection examples are kept.
    pub const MAX_EXAMPLES: usize = 10;

    /// Counts an accepted line.
    pub fn accept(&mut self) {
        self.lines = self.lines.saturating_add(1);
        self.accepted = self.accepted.saturating_add(1);
    }

    /// Counts a rejected line and keeps it as an example while there is room.
    pub fn reject(&mut self, r: &RejectedLine) {
        self.lines = self.lines.saturating_add(1);
        let i = r.reason.index();
        self.rejected[i] = self.rejected[i].saturating_add(1);
        if self.examples.len() < Self::MAX_EXAMPLES {
            self.examples.push(r.clone());
        }
    }

    /// Lines rejected for `reason`.
    pub fn rejected(&self, reason: RejectReason) -> u64 {
        self.rejected[reason.index()]
    }

    /// Lines rejected for any reason.
    pub fn rejected_total(&self) -> u64 {
        self.rejected.iter().fold(0u64, |a, b| a.saturating_add(*b))
    }

    /// `(reason, count)` for every reason with a non-zero count, in [`RejectReason::ALL`]
    /// order.
    pub fn rejected_by_reason(&self) -> impl Iterator<Item = (RejectReason, u64)> + '_ {
        RejectReason::ALL
            .iter()
            .map(|r| (*r, self.rejected(*r)))
            .filter(|(_, n)| *n > 0)
    }

    /// Adds another read's counters (several files of one recording).
    pub fn merge(&mut self, o: &Stats) {
        self.lines = self.lines.saturating_add(o.lines);
        self.accepted = self.accepted.saturating_add(o.accepted);
        for (a, b) in self.rejected.iter_mut().zip(o.rejected.iter()) {
            *a = a.saturating_add(*b);
        }
        self.week_rollover_corrected = self
            .week_rollover_corrected
            .saturating_add(o.week_rollover_corrected);
        self.epochs = self.epochs.saturating_add(o.epochs);
        self.time_resets = self.time_resets.saturating_add(o.time_resets);
        for e in &o.examples {
            if self.examples.len() < Self::MAX_EXAMPLES {
                self.examples.push(e.clone());
            }
        }
    }

    /// Whether `lines == accepted + Σ rejected` (true unless a counter saturated).
    pub fn balanced(&self) -> bool {
        self.lines == self.accepted.saturating_add(self.rejected_total())
    }

    /// The CLI's summary line: `summary: lines=N accepted=A rejected=R` then
    /// ` reason=count` for each reason seen.
    pub fn summary_line(&self) -> String {
        let mut s = format!(
            "summary: lines={} accepted={} rejected={}",
            self.lines,
            self.accepted,
            self.rejected_total()
        );
        for (r, n) in self.rejected_by_reason() {
            s.push_str(&format!(" {}={n}", r.as_str()));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_snake_case() {
        let mut names: Vec<&str> = RejectReason::ALL.iter().map(|r| r.as_str()).collect();
        assert!(
            names
                .iter()
                .all(|n| n.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
        );
        names.sort();
        names.dedup();
        assert_eq!(names.len(), RejectReason::ALL.len());
        for (i, r) in RejectReason::ALL.iter().enumerate() {
            assert_eq!(r.index(), i);
        }
    }

    #[test]
    fn summary_and_balance() {
        let mut s = Stats::default();
        s.accept();
        s.reject(&RejectedLine::new(2, RejectReason::Checksum, b"$GPGGA\x01"));
        s.reject(&RejectedLine::new(3, RejectReason::Checksum, b""));
        assert!(s.balanced());
        assert_eq!(
            s.summary_line(),
            "summary: lines=3 accepted=1 rejected=2 checksum=2"
        );
        assert_eq!(s.examples[0].excerpt, "$GPGGA\\x01");
    }
}
