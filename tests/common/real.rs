//! Shared by the opt-in tests on the real logs of `../shared/data` (folder from `DR_DATA`):
//! where the data is, records through the pipeline, and the drift benchmark at 30 s and 60 s
//! against the withheld fixes.

use std::path::PathBuf;

use deadreckon::drift::{self, DriftConfig, DriftResult, Method, ReferenceKind, report};
use deadreckon::filter::methods::METHODS;
use deadreckon::filter::{FusionSettings, Input};
use deadreckon::log::Record;
use deadreckon::pipeline::{Item, Pipeline, PipelineConfig};

/// The shared data folder: `DR_DATA`, else `../shared/data`.
pub fn data() -> PathBuf {
    PathBuf::from(std::env::var("DR_DATA").unwrap_or_else(|_| "../shared/data".into()))
}

/// The navigator inputs the pipeline makes of `records`.
pub fn inputs(records: &[Record], cfg: &PipelineConfig) -> Vec<Input> {
    let mut pipe = Pipeline::new(cfg.clone()).unwrap();
    records
        .iter()
        .filter_map(|r| match pipe.push(r) {
            Some(Item::Input(i)) => Some(i),
            _ => None,
        })
        .collect()
}

/// The drift benchmark with every method and outages of 30 s and 60 s, scored against the
/// withheld fixes; its table goes to stderr.
pub fn drift_30_60(inputs: &[Input]) -> DriftResult {
    let methods: Vec<Method> = METHODS
        .iter()
        .map(|&m| Method::named(m, FusionSettings::default()).expect("a known method"))
        .collect();
    let cfg = DriftConfig {
        outages_s: vec![30.0, 60.0],
        ..DriftConfig::default()
    };
    let r = drift::run(inputs, &[], &methods, &cfg, &mut |_, _| {}).unwrap();
    assert_eq!(r.reference, ReferenceKind::WithheldFixes);
    let mut table = Vec::new();
    report::write_table(&mut table, &r).unwrap();
    eprintln!("{}", String::from_utf8_lossy(&table));
    r
}
