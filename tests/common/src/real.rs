//! Shared by the opt-in tests on real data: where the real logs are (`DR_DATA`, default
//! `../shared/data` beside the crate), where gpsd's regression captures are (`GPSD_LOGS`),
//! and the drift benchmark at 30 s and 60 s against the withheld fixes.

use std::path::{Path, PathBuf};

use deadreckon::drift::{self, DriftConfig, DriftResult, ReferenceKind, report};
use deadreckon::filter::Method;
use deadreckon::log::{ReadOptions, Record, read_all};
use deadreckon::pipeline::PipelineConfig;

/// The shared data folder: `DR_DATA`, else `../shared/data` beside the crate's root.
pub fn data() -> PathBuf {
    std::env::var_os("DR_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"))
}

/// gpsd's `test/daemon` folder under `GPSD_LOGS` (`sh ../shared/tools/get-gpsd-logs.sh
/// DEST` downloads it): `GPSD_LOGS` may name `DEST`, `DEST/gpsd-*` or the folder itself.
/// `None` when `GPSD_LOGS` is not set.
pub fn gpsd_daemon_dir() -> Option<PathBuf> {
    let root = PathBuf::from(std::env::var_os("GPSD_LOGS")?);
    let direct = root.join("test").join("daemon");
    if direct.is_dir() {
        return Some(direct);
    }
    let nested = std::fs::read_dir(&root).ok().and_then(|entries| {
        entries
            .flatten()
            .map(|e| e.path().join("test").join("daemon"))
            .find(|p| p.is_dir())
    });
    Some(nested.unwrap_or(root))
}

/// Every record of the log at `path` read with `opts`, in the order the reader gives them.
pub fn read_records(path: &Path, opts: &ReadOptions) -> Vec<Record> {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    read_all(std::io::BufReader::new(file), opts)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .0
}

/// The records of several per-sensor files read with `opts`, merged in time order (a stable
/// sort, so records of one time keep the files' order).
pub fn merged_records(paths: &[PathBuf], opts: &ReadOptions) -> Vec<Record> {
    let mut out: Vec<Record> = paths.iter().flat_map(|p| read_records(p, opts)).collect();
    out.sort_by(|a, b| a.t_s().total_cmp(&b.t_s()));
    out
}

/// The drift benchmark with every method and outages of 30 s and 60 s on `records` through
/// `pipeline`, scored against the withheld fixes; its table goes to stderr.
pub fn drift_30_60(records: &[Record], pipeline: &PipelineConfig) -> DriftResult {
    drift_30_60_with(records, pipeline, &Method::ALL, false)
}

/// [`drift_30_60`] with the methods `methods`, and the smoothed one when `smoothed`.
pub fn drift_30_60_with(
    records: &[Record],
    pipeline: &PipelineConfig,
    methods: &[Method],
    smoothed: bool,
) -> DriftResult {
    let cfg = DriftConfig {
        outages_s: vec![30.0, 60.0],
        pipeline: pipeline.clone(),
        smoothed,
        ..DriftConfig::default()
    };
    let r = drift::run(records, methods, &cfg, &mut |_, _| {}).unwrap();
    assert_eq!(r.reference, ReferenceKind::WithheldFixes);
    let mut table = Vec::new();
    report::write_table(&mut table, &r).unwrap();
    eprintln!("{}", String::from_utf8_lossy(&table));
    r
}
