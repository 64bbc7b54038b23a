//! Property tests (proptest; the seeds of past failures in `tests/proptest-regressions/MODULE.txt`, where proptest reads them, re-run first).
//!
//! - `filter`: the fusion filter's state stays finite and its covariance SPD.
//! - `reader`: no panic on any bytes, balanced accounting, split invariance.
//! - `reorder`: the reorder window gives the estimates of the time-sorted records.

mod filter;
mod reader;
mod reorder;
