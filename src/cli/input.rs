//! Opening a command's input, `FILE|-|DIR`, and reading it whole.

use super::error::CliError;
use deadreckon::log::{ReadOptions, Record, Stats, read_all};
use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};

/// A log source: one file, stdin, or a directory of per-sensor files.
pub enum Source {
    /// Standard input.
    Stdin,
    /// One file, with its size in bytes.
    File(File, u64),
    /// A directory: its files merged by time ([`deadreckon::log::Merge`]).
    Dir(PathBuf),
}

impl Source {
    /// Opens `FILE`, `-` or a directory.
    pub fn open(input: &str) -> Result<Source, CliError> {
        if input == "-" {
            return Ok(Source::Stdin);
        }
        let p = Path::new(input);
        if p.is_dir() {
            return Ok(Source::Dir(p.to_path_buf()));
        }
        let f = File::open(p).map_err(|e| CliError::Io(format!("{input}: {e}")))?;
        let len = f.metadata().map(|m| m.len()).unwrap_or(0);
        Ok(Source::File(f, len))
    }
}

/// Reads a whole log (file, `-` or directory) into memory, for the commands that need every
/// record at once (the drift benchmark, calibration). Files of a directory are merged by
/// time.
pub fn read_records(input: &str, o: &ReadOptions) -> Result<(Vec<Record>, Stats), CliError> {
    match Source::open(input)? {
        Source::Dir(dir) => {
            let mut merged = deadreckon::log::Merge::open_dir(&dir, o)
                .map_err(|e| CliError::Io(format!("{input}: {e}")))?;
            for (p, why) in merged.skipped() {
                eprintln!("deadreckon: {}: skipped: {why}", p.display());
            }
            let recs = merged
                .by_ref()
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| CliError::Io(e.to_string()))?;
            Ok((recs, merged.stats()))
        }
        Source::File(f, _) => read_all(io::BufReader::with_capacity(1 << 16, f), o)
            .map_err(|e| CliError::Io(format!("{input}: {e}"))),
        Source::Stdin => {
            read_all(io::stdin().lock(), o).map_err(|e| CliError::Io(format!("stdin: {e}")))
        }
    }
}
