//! Live mode (std, Unix): read a receiver and sensors as they arrive, serve navigation apps
//! NMEA (or gpsd-style JSON, or the replay CSV) with dead-reckoning flags.
//!
//! ```text
//! inputs (a thread each)            fusing thread                 outputs (a thread each)
//! tcp / udp / serial / gpsd /  ──►  clock ─► DeadReckoner ─►  ──► stdout / file / udp /
//! file / stdin: Reader per input    epochs on the grid            tcp clients / pty
//!           bounded queue (blocks the reader)   bounded queues (drop, never block)
//! ```
//!
//! - `spec`: the `--in` and `--out` specifications;
//! - `source` and `input`: connections, reconnection, one [`Reader`](crate::log::Reader)
//!   per input, pacing of files;
//! - `clock`: the inputs on one clock, and the stream's now;
//! - `engine`: the fusing thread and when an epoch is written;
//! - `emit`: NMEA and JSON epochs;
//! - `output`: the outputs, each behind a bounded queue;
//! - `serial`, `pty`, `signal`: termios, pseudo-terminals, SIGINT/SIGTERM;
//! - `latency`: input-to-output latency.
//!
//! `docs/live.md` describes the behaviour a user sees.

pub(crate) mod clock;
pub(crate) mod emit;
pub(crate) mod engine;
pub(crate) mod input;
pub(crate) mod latency;
pub(crate) mod output;
pub(crate) mod pty;
pub(crate) mod serial;
pub(crate) mod signal;
pub(crate) mod source;
pub(crate) mod spec;

pub use clock::Align;
pub use emit::{EpochFormat, JsonFormat, NmeaFormat, OutEpoch};
pub use engine::{InputReport, LiveConfig, LiveError, Report, run};
pub use output::OutputReport;
pub use pty::Pty;
pub use signal::install as install_signal_handlers;
pub use spec::{InSpec, OutSpec, SpecError};
