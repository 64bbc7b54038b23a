//! Helpers shared by the integration tests under `tests/` (each test crate imports this
//! library as `common`). Every helper states what it generates or checks; none knows the
//! filter's internals beyond the public API.
//!
//! - [`drive`]: a scripted vehicle motion with exact truth and a car's sensor errors, fed to
//!   any `Navigator` (scenario and hazard tests).
//! - [`records`]: the same drives as the raw `Record`s a logger writes, run through
//!   `Pipeline` and `Fusion` with the invariants checked after every record.
//! - [`nmea`]: NMEA text of a car driving north, read back through `log::Reader`.
//! - [`level_cal`]: calibration drives in a car park, and the heading error a correction
//!   leaves.
//! - [`live`]: the loopback harness of live mode: simulated drives served over TCP, the CLI
//!   as a child process, NMEA checks.
//! - [`real`]: where the real logs are (`DR_DATA`) and the drift benchmark on them.

pub mod drive;
pub mod level_cal;
pub mod live;
pub mod nmea;
pub mod real;
pub mod records;
