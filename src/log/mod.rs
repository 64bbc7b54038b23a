//! Reading logs and streams (std): NMEA 0183, the crate's own log format, Android GnssLogger,
//! CSV. Every line ends accepted or rejected under a typed reason.

pub mod own;
pub mod record;

pub use record::{Record, Truth};
