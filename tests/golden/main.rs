//! Outputs compared against committed files.
//!
//! - `outputs`: the golden replays, the logs in this folder through the CLI, byte for byte
//!   against the `.expected` files (`DEADRECKON_BLESS=1` rewrites them).
//! - `figures`: `docs/figures.json` against a fresh run of `tools/figures.sh` (opt-in).

mod figures;
mod outputs;
