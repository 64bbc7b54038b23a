//! Synthetic drives end to end, each ending in a budget or an identity. The generators are
//! `common::drive` and `common::level_cal`, and the crate's own simulator.
//!
//! - `filter`: the fusion filter's scenarios, each with a drift budget and radius95 coverage.
//! - `filter_drift`: drift statistics over many city drives (opt-in, release).
//! - `heading_from_track`: the heading from the track of the fixes, no compass.
//! - `drift_sim`: simulator → pipeline → every method → metrics.
//! - `mounting`: automatic mounting (one case opt-in: `DR_DATA`).
//! - `calibration_level`: calibration from near-level driving.
//! - `own_log_nmea`: the crate's own log with NMEA lines, fixes on time.
//! - `demotion`: a compass turning in the driver's hand, a reversed gyro and a wrong odometer are demoted.
//! - `no_odometer`: the accelerometer carries the speed, with zero-velocity updates at stops.

mod calibration_level;
mod demotion;
mod drift_sim;
mod filter;
mod filter_drift;
mod heading_from_track;
mod mounting;
mod no_odometer;
mod own_log_nmea;
