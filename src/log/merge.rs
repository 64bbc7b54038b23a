//! A directory of per-sensor files (Sensor Logger writes one CSV per sensor) read as one
//! stream: each file through its own [`Reader`], the next record always the earliest of the
//! files' next records (ties in file order). Memory: one reader and one record per file.

use super::reader::{Format, ReadError, ReadOptions, Reader};
use super::stats::Stats;
use crate::sample::Record;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

struct Head {
    reader: Reader<BufReader<File>>,
    next: Option<Record>,
    path: PathBuf,
}

/// The files of a directory merged by time.
pub struct Merge {
    heads: Vec<Head>,
    skipped: Vec<(PathBuf, String)>,
    stats_done: Stats,
    failed: Option<ReadError>,
}

/// The files of a directory, sorted by name.
///
/// # Errors
/// When the directory cannot be listed.
pub(crate) fn dir_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    Ok(v)
}

impl Merge {
    /// Opens every file of `dir`. A `.csv` file is read as CSV when the format is `auto`; a
    /// file the reader cannot take (Sensor Logger's barometer.csv: no mapped columns) is
    /// skipped and listed in [`Merge::skipped`].
    ///
    /// # Errors
    /// When the directory cannot be listed or a file cannot be opened or read.
    pub fn open_dir(dir: &Path, opts: &ReadOptions) -> Result<Self, ReadError> {
        let mut m = Merge {
            heads: Vec::new(),
            skipped: Vec::new(),
            stats_done: Stats::default(),
            failed: None,
        };
        for path in dir_files(dir)? {
            let f = File::open(&path)?;
            let mut o = opts.clone();
            if o.format == Format::Auto && path.extension().is_some_and(|e| e == "csv") {
                o.format = Format::Csv;
            }
            let mut reader = Reader::new(BufReader::new(f), &o);
            match reader.next_record() {
                Ok(next) => m.heads.push(Head { reader, next, path }),
                Err(ReadError::Format(why)) => {
                    m.stats_done.merge(reader.stats());
                    m.skipped.push((path, why));
                }
                Err(e) => return Err(e),
            }
        }
        Ok(m)
    }

    /// The files skipped, with the reason.
    pub fn skipped(&self) -> &[(PathBuf, String)] {
        &self.skipped
    }

    /// The counters of every file, summed.
    pub fn stats(&self) -> Stats {
        let mut s = self.stats_done.clone();
        for h in &self.heads {
            s.merge(h.reader.stats());
        }
        s
    }
}

impl Iterator for Merge {
    type Item = Result<Record, ReadError>;

    fn next(&mut self) -> Option<Self::Item> {
        if let Some(e) = self.failed.take() {
            return Some(Err(e));
        }
        let (i, _) = self
            .heads
            .iter()
            .enumerate()
            .filter_map(|(i, h)| h.next.as_ref().map(|r| (i, r.t_s())))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))?;
        let head = &mut self.heads[i];
        let out = head.next.take();
        match head.reader.next_record() {
            Ok(n) => head.next = n,
            Err(e) => {
                // The record taken is handed on; the error comes next.
                let name = head.path.display().to_string();
                self.failed = Some(match e {
                    ReadError::Io(io) => {
                        ReadError::Io(std::io::Error::new(io.kind(), format!("{name}: {io}")))
                    }
                    ReadError::Format(m) => ReadError::Format(format!("{name}: {m}")),
                });
            }
        }
        out.map(Ok)
    }
}
