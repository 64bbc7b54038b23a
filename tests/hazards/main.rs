//! The hazard catalogue (`docs/hazards.md`) through the public API, reader to filter. The
//! generators are `common::drive`, `common::records` and `common::nmea`.
//!
//! - `reader`: inputs that make `nmea::Nmea` panic, fix flags, week rollover, mounting.
//! - `gnss`: faults on the GNSS fixes.
//! - `sensors`: faults on the sensor streams.
//! - `nmea`: wire-count abuse and a stream cut mid-sentence.
//! - `time`: time hazards in NMEA bytes.
//! - `time_faults`: corrupted stamps, pauses, estimates far past the last input.
//! - `mutation`: a deterministic mutation loop, log bytes to estimates.

mod gnss;
mod mutation;
mod nmea;
mod reader;
mod sensors;
mod time;
mod time_faults;
