//! The tools around deadreckon that are not part of its library: converters of public
//! driving datasets into the crate's own log, and the generators and drivers of the
//! benchmarks. Each has a binary in `src/bin/` (`cargo run --release -p deadreckon-tools
//! --bin NAME -- ARGS`); the modules here hold what tests and benchmarks share with them.
//!
//! - [`genivi`] (`genivi_to_log`): a GENIVI positioning log to the crate's log.
//! - [`cloudpose`] (`cloudpose_to_log`): the cloudpose smartphone dataset (phone and car CAN
//!   logs) merged into one log.
//! - [`nmea_gen`] (`gen_nmea`): the realistic NMEA stream of `benches/reader.rs`.
//! - [`push_cases`] (`push_cost`): the push cases of `benches/filter.rs`, for callgrind.
//!
//! Binaries without a module: `make_bench_log` (the replay benchmark's one-hour log) and
//! `counts` (what a log holds, by record kind and rejection reason).

pub mod cloudpose;
pub mod genivi;
pub mod nmea_gen;
pub mod push_cases;
