//! The drift benchmark (std): withhold GNSS in outage windows, run every navigator on the same
//! inputs, and measure how far each drifts.
//!
//! `outage` places the windows, `run` runs the methods and scores them against
//! the reference (`reference`: the log's truth, else the withheld fixes),
//! `metrics` holds the figures, [`report`] prints the table and writes the JSON, and
//! `plot` (feature `cli`) draws the SVGs.

pub(crate) mod metrics;
pub(crate) mod outage;
#[cfg(feature = "cli")]
pub mod plot;
mod reference;
pub mod report;
pub(crate) mod run;

pub use metrics::{ERR_AT_S, Epoch, ErrAt, OutageScore, Summary, median};
pub use outage::{OutageConfig, Window};
pub use run::{
    DriftConfig, DriftError, DriftResult, LengthResult, MethodResult, OutageWindows, ReferenceKind,
    ReferencePoint, err_at_tolerance, pool, run,
};
