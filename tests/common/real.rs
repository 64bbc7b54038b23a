//! Shared by the opt-in tests on the real logs of `../shared/data` (folder from `DR_DATA`):
//! where the data is, and the drift benchmark at 30 s and 60 s against the withheld fixes.

use std::path::PathBuf;

use deadreckon::drift::{self, DriftConfig, DriftResult, ReferenceKind, report};
use deadreckon::filter::Method;
use deadreckon::log::Record;
use deadreckon::pipeline::PipelineConfig;

/// The shared data folder: `DR_DATA`, else `../shared/data`.
pub fn data() -> PathBuf {
    PathBuf::from(std::env::var("DR_DATA").unwrap_or_else(|_| "../shared/data".into()))
}

/// The drift benchmark with every method and outages of 30 s and 60 s on `records` through
/// `pipeline`, scored against the withheld fixes; its table goes to stderr.
pub fn drift_30_60(records: &[Record], pipeline: &PipelineConfig) -> DriftResult {
    let cfg = DriftConfig {
        outages_s: vec![30.0, 60.0],
        pipeline: pipeline.clone(),
        ..DriftConfig::default()
    };
    let r = drift::run(records, &Method::ALL, &cfg, &mut |_, _| {}).unwrap();
    assert_eq!(r.reference, ReferenceKind::WithheldFixes);
    let mut table = Vec::new();
    report::write_table(&mut table, &r).unwrap();
    eprintln!("{}", String::from_utf8_lossy(&table));
    r
}
