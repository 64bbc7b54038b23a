//! Live mode (`deadreckon live`) and its NMEA writer. The loopback harness (drives served
//! over TCP, the CLI as a child process, NMEA checks) is `common::live`.
//!
//! - `loopback`: sources, sinks, outages and signals on loopback; fast, runs every time.
//! - `nmea_out`: the NMEA writer read back by the crate's own reader.
//! - `gpsd`: against gpsd, gpsfake and pynmea2 (opt-in: `LIVE_GPSD=1`).
//! - `figures`: the figures of live mode (opt-in: `LIVE_FIGURES=1`).

mod figures;
mod gpsd;
mod loopback;
mod nmea_out;

/// `deadreckon live ARGS` with stdout and stderr piped.
fn live(args: &[&str]) -> std::process::Child {
    common::live::spawn_live(env!("CARGO_BIN_EXE_deadreckon"), args)
}
