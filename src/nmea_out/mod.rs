//! Writing NMEA 0183 from an estimate (no_std, no allocation): GGA, RMC, VTG, GSA and HDT
//! with the dead-reckoning flags that u-blox ADR receivers use and gpsd understands.
//!
//! - `status`: the policy that turns an estimate into a [`Solution`] (GNSS, dead
//!   reckoning, degraded, no fix) and the flags each sentence carries for it;
//! - `fields`: the field formats (`ddmm.mmmmmm`, `hhmmss.ss`, `ddmmyy`, knots);
//! - `line`: one sentence in a fixed buffer, closed with its `*hh` checksum and CR LF;
//! - `epoch`: one output epoch as its sentences.
//!
//! The reader of this crate reads what this module writes back into the same position,
//! speed, course and flags (`tests/live/nmea_out.rs`).

pub(crate) mod epoch;
pub(crate) mod fields;
pub(crate) mod line;
pub(crate) mod status;

pub use epoch::{NmeaEpoch, write_epoch};
pub use line::{Line, MAX_SENTENCE_LEN};
pub use status::{Flags, Solution};

/// The talker of the sentences written: `GN` (any constellation, the default) or `GP`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Talker {
    /// Combined GNSS.
    #[default]
    Gn,
    /// GPS.
    Gp,
}

impl Talker {
    /// `GN` or `GP`.
    pub fn as_str(self) -> &'static str {
        match self {
            Talker::Gn => "GN",
            Talker::Gp => "GP",
        }
    }
}

/// The NMEA checksum of a sentence body (the bytes between `$` and `*`): their XOR.
#[inline]
pub fn checksum(body: &[u8]) -> u8 {
    body.iter().fold(0u8, |a, c| a ^ c)
}
