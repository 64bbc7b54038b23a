//! One thread per input: its connections ([`super::source`]) through a
//! [`crate::log::Reader`] (format detected from the first bytes, as for files),
//! each record stamped with its arrival and sent to the fusing thread over a bounded
//! queue. A file is replayed at `pace` × its own clock (0: as fast as it can be read, in
//! batches).

use super::source::{Reconnecting, SourceCounters, connector};
use super::spec::InSpec;
use crate::log::{Event, Format, ReadError, ReadOptions, Reader, Stats};
use crate::sample::Record;
use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::SyncSender;
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

/// Records sent at once by a file read as fast as it can be.
const BATCH: usize = 256;

/// What an input thread tells the fusing thread.
#[derive(Debug)]
pub(crate) enum Msg {
    /// Records, in the input's order, with the arrival of the last.
    Records {
        /// Which input.
        input: usize,
        /// The records.
        recs: Vec<Record>,
        /// When they arrived.
        at: Instant,
    },
    /// The input's format, once detected.
    Format {
        /// Which input.
        input: usize,
        /// The format.
        format: Format,
    },
    /// The input has ended (a file's end, or a stop), with the error that ended it.
    Ended {
        /// Which input.
        input: usize,
        /// The error, if one ended it.
        error: Option<String>,
    },
}

/// What an input's thread shares: its reader's counters and its connections'.
#[derive(Debug, Default)]
pub(crate) struct InputShared {
    /// The reader's line accounting, as of the latest line.
    pub stats: Mutex<Stats>,
    /// Connections.
    pub source: Arc<SourceCounters>,
}

/// Starts the thread of input `index`.
///
/// # Errors
/// A file that cannot be opened, an address that cannot be bound.
pub(crate) fn spawn(
    index: usize,
    spec: &InSpec,
    opts: &ReadOptions,
    pace: f64,
    tx: SyncSender<Msg>,
    stop: Arc<AtomicBool>,
) -> io::Result<Arc<InputShared>> {
    let shared = Arc::new(InputShared::default());
    let conn = connector(spec, &shared.source)?;
    let mut opts = opts.clone();
    if matches!(spec, InSpec::Gpsd(_)) {
        opts.format = Format::Nmea;
    }
    let is_file = spec.is_file();
    let pace = if is_file { pace } else { 0.0 };
    let batch = if is_file && pace <= 0.0 { BATCH } else { 1 };
    let sh = shared.clone();
    let src = Reconnecting::new(conn, shared.source.clone(), stop.clone());
    thread::Builder::new()
        .name(format!("in {spec}"))
        .spawn(move || {
            let error = read_loop(index, Reader::new(src, &opts), &sh, &tx, pace, batch, &stop);
            let _ = tx.send(Msg::Ended {
                input: index,
                error,
            });
        })?;
    Ok(shared)
}

fn read_loop<R: io::Read>(
    index: usize,
    mut reader: Reader<R>,
    sh: &InputShared,
    tx: &SyncSender<Msg>,
    pace: f64,
    batch: usize,
    stop: &AtomicBool,
) -> Option<String> {
    let mut told_format = false;
    let mut recs: Vec<Record> = Vec::with_capacity(batch);
    let mut clock0: Option<(f64, Instant)> = None;
    loop {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let ev = reader.next_event();
        if !told_format && reader.format() != Format::Auto {
            told_format = true;
            let format = reader.format();
            if tx
                .send(Msg::Format {
                    input: index,
                    format,
                })
                .is_err()
            {
                return None;
            }
        }
        let ev = match ev {
            Ok(e) => e,
            Err(e) => {
                publish(sh, &reader, true);
                let _ = flush(index, &mut recs, tx);
                return Some(match e {
                    ReadError::Io(e) => format!("read error: {e}"),
                    ReadError::Format(m) => m,
                });
            }
        };
        match ev {
            Some(Event::Record(r)) => {
                publish(sh, &reader, false);
                if pace > 0.0 {
                    let t = r.t_s();
                    if t.is_finite() {
                        let (t0, h0) = *clock0.get_or_insert((t, Instant::now()));
                        let due = (t - t0) / pace;
                        if due.is_finite() && due > 0.0 {
                            let wait = (h0 + Duration::from_secs_f64(due))
                                .saturating_duration_since(Instant::now());
                            if !wait.is_zero() {
                                thread::sleep(wait);
                            }
                        }
                    }
                }
                recs.push(r);
                if recs.len() >= batch && !flush(index, &mut recs, tx) {
                    return None;
                }
            }
            Some(Event::Rejected(_)) => publish(sh, &reader, true),
            None => {
                publish(sh, &reader, true);
                let _ = flush(index, &mut recs, tx);
                return None;
            }
        }
    }
}

/// Sends the records held; false when the fusing thread is gone.
fn flush(index: usize, recs: &mut Vec<Record>, tx: &SyncSender<Msg>) -> bool {
    if recs.is_empty() {
        return true;
    }
    let cap = recs.capacity();
    let out = std::mem::replace(recs, Vec::with_capacity(cap));
    tx.send(Msg::Records {
        input: index,
        recs: out,
        at: Instant::now(),
    })
    .is_ok()
}

/// Shares the reader's counters: the line totals always, everything after a rejection.
fn publish<R: io::Read>(sh: &InputShared, reader: &Reader<R>, all: bool) {
    if let Ok(mut s) = sh.stats.lock() {
        let r = reader.stats();
        if all {
            *s = r.clone();
        } else {
            s.lines = r.lines;
            s.accepted = r.accepted;
            s.epochs = r.epochs;
            s.week_rollover_corrected = r.week_rollover_corrected;
            s.time_resets = r.time_resets;
        }
    }
}
