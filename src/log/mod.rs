//! Reading logs and streams (std): NMEA 0183, the crate's own log format, Android GnssLogger,
//! CSV. Every line ends accepted or rejected under a typed reason.
//!
//! Layers, each in its own file: `framing` (bytes to lines, `core` only, bounded memory),
//! `sentence` (NMEA validation), `epoch` and `time` (sentences to [`GnssFix`]es on one
//! clock), [`own`], `gnsslogger` and `csv` (the other formats; `fields` splits own-log lines), `mount` (sensor to
//! vehicle frame), `jump` (confirming forward time jumps), `stats` (accounting) and `reader` (the streaming [`Reader`]).
//!
//! [`GnssFix`]: crate::gnss::GnssFix

pub(crate) mod csv;
pub(crate) mod decimal;
pub(crate) mod epoch;
pub(crate) mod fields;
pub(crate) mod framing;
pub(crate) mod gnsslogger;
pub(crate) mod jump;
pub(crate) mod merge;
pub(crate) mod mount;
pub mod own;
pub(crate) mod reader;
pub(crate) mod sentence;
pub(crate) mod stats;
pub(crate) mod time;

pub use crate::sample::{Record, Truth};
pub use csv::CsvMapping;
pub use epoch::CycleStats;
pub use epoch::EpochOptions;
pub use framing::{Frame, Framer};
pub use merge::Merge;
pub use mount::Mount;
pub use own::{write_nmea, write_record};
pub use reader::{Event, Format, ReadError, ReadOptions, Reader, detect_format, read_all};
pub use sentence::{checksum, parse_sentence};
pub use stats::{RejectReason, RejectedLine, Stats};
pub use time::TimeOptions;
