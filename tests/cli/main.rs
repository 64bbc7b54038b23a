//! The command-line tool run as a user runs it, one module per command family.
//!
//! - `calibrate`: `calibrate` and `heading --cal` (one case opt-in: `DR_DATA`).
//! - `compass`: `heading` and `declination`.
//! - `drift`: `simulate` and `drift`.
//! - `fixes`: `fixes`, on the fixtures in `tests/data/`.
//! - `replay`: `replay`.

mod calibrate;
mod compass;
mod drift;
mod fixes;
mod replay;
