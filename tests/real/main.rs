//! Real data, all opt-in (`cargo test --release --test real -- --ignored`): the logs of
//! `DR_DATA` (default `../shared/data`), gpsd's regression captures (`GPSD_LOGS`) and the
//! held-out drives (`HELDOUT_DIR`). Where they are: `common::real`.
//!
//! - `logs`: every real log read with sensible counts.
//! - `replay`: the real logs end to end, with drift budgets (GENIVI and cloudpose through
//!   the converters of `deadreckon-tools`).
//! - `drift`: the drift benchmark on a real log with injected outages.
//! - `health`: the health checks stay quiet on working sensors.
//! - `calibration`: course-aided deviation on real driving.
//! - `gpsd`: the reader against gpsd's own output.
//! - `replay_everything`: every real input through `deadreckon replay`.
//! - `heldout`: the held-out independent drives.

mod calibration;
mod drift;
mod gpsd;
mod health;
mod heldout;
mod logs;
mod replay;
mod replay_everything;
