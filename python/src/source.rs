//! Opening a log, `FILE` or `DIR` (a directory of per-sensor files merged by time), as the
//! command line opens it, with the same messages.

use crate::errors::Failure;
use deadreckon::log::{Merge, ReadError, ReadOptions, Reader, Record, Stats};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// A log's records, streamed. One per call, never in a collection: unboxed.
#[allow(clippy::large_enum_variant)]
pub enum Records {
    /// One file.
    File(Reader<BufReader<File>>),
    /// A directory's files merged by time.
    Dir(Merge),
}

impl Records {
    /// Opens `path`. `dir_prefix`: whether a directory that cannot be read is reported with
    /// its path in front (as `fixes` and `drift` do) or not (as `replay` does).
    pub fn open(path: &str, o: &ReadOptions, dir_prefix: bool) -> Result<Records, Failure> {
        let p = Path::new(path);
        if p.is_dir() {
            return Merge::open_dir(p, o).map(Records::Dir).map_err(|e| {
                if dir_prefix {
                    Failure::Io(format!("{path}: {e}"))
                } else {
                    Failure::Io(e.to_string())
                }
            });
        }
        let f = File::open(p).map_err(|e| Failure::Io(format!("{path}: {e}")))?;
        Ok(Records::File(Reader::new(
            BufReader::with_capacity(1 << 16, f),
            o,
        )))
    }

    /// The reader's counters so far (every file's, summed).
    pub fn stats(&self) -> Stats {
        match self {
            Records::File(r) => r.stats().clone(),
            Records::Dir(m) => m.stats(),
        }
    }

    /// The files of a directory that were skipped, with the reason.
    pub fn skipped(&self) -> Vec<(String, String)> {
        match self {
            Records::File(_) => Vec::new(),
            Records::Dir(m) => m
                .skipped()
                .iter()
                .map(|(p, why)| (p.display().to_string(), why.clone()))
                .collect(),
        }
    }
}

impl Iterator for Records {
    type Item = Result<Record, ReadError>;
    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Records::File(r) => r.next(),
            Records::Dir(m) => m.next(),
        }
    }
}

/// A whole log in memory (the drift benchmark needs every record at once), with the
/// messages of the command line's `read_records`.
pub fn read_all(path: &str, o: &ReadOptions) -> Result<(Vec<Record>, Stats), Failure> {
    let mut src = Records::open(path, o, true)?;
    let mut recs = Vec::new();
    for r in src.by_ref() {
        match r {
            Ok(r) => recs.push(r),
            Err(e) => {
                return Err(match src {
                    Records::File(_) => Failure::Io(format!("{path}: {e}")),
                    Records::Dir(_) => Failure::Io(e.to_string()),
                });
            }
        }
    }
    let stats = src.stats();
    Ok((recs, stats))
}
