//! Reading logs and streams (std): NMEA 0183, the crate's own log format, Android GnssLogger,
//! CSV. Every line ends accepted or rejected under a typed reason.
//!
//! Layers, each in its own file: [`framing`] (bytes to lines, `core` only, bounded memory),
//! [`sentence`] (NMEA validation), [`epoch`] and [`time`] (sentences to [`GnssFix`]es on one
//! clock), [`own`], [`gnsslogger`] and [`csv`] (the other formats; [`fields`] splits own-log lines), [`mount`] (sensor to
//! vehicle frame), [`jump`] (confirming forward time jumps), [`stats`] (accounting) and [`reader`] (the streaming [`Reader`]).
//!
//! [`GnssFix`]: crate::gnss::GnssFix

pub mod csv;
pub mod decimal;
pub mod epoch;
pub mod fields;
pub mod framing;
pub mod gnsslogger;
pub mod jump;
pub mod merge;
pub mod mount;
pub mod own;
pub mod reader;
pub mod sentence;
pub mod stats;
pub mod time;

pub use crate::sample::{Record, Truth};
pub use csv::CsvMapping;
pub use epoch::EpochOptions;
pub use merge::Merge;
pub use mount::Mount;
pub use reader::{Event, Format, ReadError, ReadOptions, Reader, detect_format, read_all};
pub use stats::{RejectReason, Rejection, Stats};
pub use time::TimeOptions;
