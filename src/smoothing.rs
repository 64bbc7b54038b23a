//! Smoothed replay: the fixed-interval smoother (`Smoother`) over the fusion filter's
//! forward pass, on the same grid as [`Replay`](crate::replay::Replay).
//!
//! Records are put in fusion order by a bounded window (the reorder window's length) before
//! the dead reckoner sees them, so the forward pass never goes back to a checkpoint: the
//! smoother's cross-covariances follow the one forward run that happened. A record older
//! than the window is counted late by the dead reckoner, as in a forward replay.
//!
//! The forward estimate at each grid time is the one `replay` gives; its mode, time and
//! distance since the last fix stay as the forward pass saw them, and the position, heading,
//! speed, sigmas and radius are the smoothed ones. A segment closes (its outputs are written)
//! at a reset of the filter, once [`SETTLED_EPOCHS`] grid times in a row have had a fresh
//! fix, or when it holds `Smoother::max_epochs` epochs.

use crate::filter::ekf::cross::SmoothingEpoch;
use crate::filter::smoother::{Smoothed, Smoother};
use crate::filter::{Fusion, Mode};
use crate::pipeline::dead_reckoner::MAX_REORDER_WINDOW_S;
use crate::pipeline::reorder::{Key, rank};
use crate::pipeline::{
    DeadReckoner, DeadReckonerError, Grid, Never, PipelineConfig, Sample, Schedule,
};
use crate::sample::Record;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// Output times in a row with a fresh fix after which the open segment closes.
pub const SETTLED_EPOCHS: usize = 10;
/// A fix at most this old is fresh, s.
pub const SETTLED_FIX_AGE_S: f64 = 2.0;

/// A record waiting in the sorting window.
struct Waiting {
    key: Key,
    record: Record,
}

impl PartialEq for Waiting {
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
    }
}
impl Eq for Waiting {}
impl PartialOrd for Waiting {
    fn partial_cmp(&self, other: &Self) -> Option<core::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Waiting {
    fn cmp(&self, other: &Self) -> core::cmp::Ordering {
        self.key.cmp(&other.key)
    }
}

/// Smoothed estimates on a grid from a stream of records (see the module docs).
pub struct SmoothedReplay<I, S = Grid> {
    records: I,
    dr: DeadReckoner<Fusion, Never>,
    schedule: S,
    window_s: f64,
    waiting: BinaryHeap<Reverse<Waiting>>,
    newest_t_s: f64,
    seq: u64,
    started: bool,
    due: Option<f64>,
    last_t_s: f64,
    /// Epochs with the forward sample to write, or none (the closing anchor).
    smoother: Smoother<Option<Sample>>,
    settled: usize,
    ready: VecDeque<Sample>,
    done: bool,
}

impl<I, S: Schedule> SmoothedReplay<I, S> {
    /// A smoothed replay of `records` through the fusion filter `fusion`, with the pipeline
    /// `config` (its reorder window sorts the records here) and estimates at the times of
    /// `schedule` (a [`Grid`] for `replay --smooth`).
    ///
    /// # Errors
    /// As [`DeadReckoner::new`].
    pub fn new(
        records: I,
        config: PipelineConfig,
        mut fusion: Fusion,
        schedule: S,
    ) -> Result<Self, DeadReckonerError> {
        let window_s = config.reorder_window_s;
        if !(window_s.is_finite() && (0.0..=MAX_REORDER_WINDOW_S).contains(&window_s)) {
            return Err(DeadReckonerError::ReorderWindow(window_s));
        }
        fusion.track_for_smoothing();
        Ok(Self {
            records,
            // Records reach it in fusion order, so it never goes back to a checkpoint.
            dr: DeadReckoner::new(config, fusion)?,
            schedule,
            window_s,
            waiting: BinaryHeap::new(),
            newest_t_s: f64::NEG_INFINITY,
            seq: 0,
            started: false,
            due: None,
            last_t_s: f64::NEG_INFINITY,
            smoother: Smoother::default(),
            settled: 0,
            ready: VecDeque::new(),
            done: false,
        })
    }

    /// The dead reckoner of the forward pass (its counters, what it learned).
    pub fn dead_reckoner(&self) -> &DeadReckoner<Fusion, Never> {
        &self.dr
    }

    /// The record source (a reader's counters).
    pub fn records(&self) -> &I {
        &self.records
    }

    /// The source and the forward pass's dead reckoner.
    pub fn into_parts(self) -> (I, DeadReckoner<Fusion, Never>) {
        (self.records, self.dr)
    }

    /// Epochs waiting in the open segment.
    pub fn open_epochs(&self) -> usize {
        self.smoother.len()
    }

    /// Sorts `r` in; fuses what has left the window.
    fn take(&mut self, r: Record) {
        let t = r.t_s();
        if !t.is_finite() || matches!(r, Record::Truth(_)) {
            // Counted (invalid time, truth) by the dead reckoner; no grid time moves.
            self.dr.push(&r);
            return;
        }
        if t < self.newest_t_s - self.window_s || t < self.last_t_s {
            // Older than the window: late, as in a forward replay.
            self.dr.count_late();
            return;
        }
        let key = Key {
            t_s: t,
            rank: rank(&r),
            seq: self.seq,
        };
        self.seq += 1;
        self.newest_t_s = self.newest_t_s.max(t);
        self.waiting.push(Reverse(Waiting { key, record: r }));
        while self
            .waiting
            .peek()
            .is_some_and(|w| w.0.key.t_s < self.newest_t_s - self.window_s)
        {
            if let Some(Reverse(w)) = self.waiting.pop() {
                self.fuse(&w.record);
            }
        }
    }

    /// The grid times before `r`, then `r` itself.
    fn fuse(&mut self, r: &Record) {
        let t = r.t_s();
        if self.started {
            self.take_due(|s| s < t, t);
        } else {
            self.started = true;
            self.due = self.schedule.at_or_after(t);
        }
        self.dr.push(r);
        self.last_t_s = self.last_t_s.max(t);
    }

    /// The forward estimate and the smoothing epoch at every due grid time (as
    /// [`DeadReckoner`]'s own schedule takes them).
    fn take_due(&mut self, due: impl Fn(f64) -> bool, next_s: f64) {
        while let Some(s) = self.due {
            if !due(s) {
                break;
            }
            match self.dr.estimate(s) {
                Some(mut estimate) => {
                    estimate.t_s = s;
                    let sample = Sample {
                        estimate,
                        utc: self.dr.utc_at(s),
                    };
                    match self.dr.smoothing_epoch(s) {
                        Some(epoch) => self.keep(epoch, sample),
                        None => {
                            // Not smoothable (cannot happen with an estimate): the forward
                            // estimate, after everything before it.
                            self.close_segment();
                            self.ready.push_back(sample);
                        }
                    }
                    self.due = self.schedule.after(s);
                }
                None => {
                    let next = self.schedule.at_or_after(next_s);
                    self.due = match next {
                        Some(n) if n <= s => self.schedule.after(s),
                        other => other,
                    };
                }
            }
        }
    }

    /// Hands an epoch to the smoother; closes the segment once the fixes have settled it.
    fn keep(&mut self, epoch: SmoothingEpoch, sample: Sample) {
        let fresh =
            sample.estimate.mode == Mode::Gnss && sample.estimate.since_fix_s <= SETTLED_FIX_AGE_S;
        let dr = &self.dr;
        let ready = &mut self.ready;
        let mut out = |s: Smoothed<Option<Sample>>| ready.extend(smoothed_sample(dr, &s));
        self.smoother.push(epoch, Some(sample), &mut out);
        self.settled = if fresh { self.settled + 1 } else { 0 };
        if self.settled >= SETTLED_EPOCHS {
            self.smoother.close(&mut out);
            self.settled = 0;
        }
    }

    /// Smooths the open segment and hands its outputs on.
    fn close_segment(&mut self) {
        let dr = &self.dr;
        let ready = &mut self.ready;
        self.smoother
            .close(&mut |s: Smoothed<Option<Sample>>| ready.extend(smoothed_sample(dr, &s)));
        self.settled = 0;
    }

    /// The end of the input: the rest of the window fused, the grid up to the last record,
    /// the open segment smoothed.
    fn finish(&mut self) {
        while let Some(Reverse(w)) = self.waiting.pop() {
            self.fuse(&w.record);
        }
        let last = self.last_t_s;
        if last.is_finite() {
            self.take_due(|s| s <= last, last);
        }
        if !self.smoother.is_empty() {
            // An epoch at the last record, not written: the inputs after the last output
            // time reach the open segment through it.
            if let Some(anchor) = self.dr.smoothing_epoch(last) {
                let dr = &self.dr;
                let ready = &mut self.ready;
                let mut out = |s: Smoothed<Option<Sample>>| ready.extend(smoothed_sample(dr, &s));
                self.smoother.push(anchor, None, &mut out);
            }
        }
        self.close_segment();
    }
}

/// The forward sample with the smoothed state's position, heading, speed and uncertainty;
/// `None` for the closing anchor.
fn smoothed_sample(
    dr: &DeadReckoner<Fusion, Never>,
    s: &Smoothed<Option<Sample>>,
) -> Option<Sample> {
    let mut out = s.payload?;
    if let Some(e) = dr
        .navigator()
        .estimate_from_state(&s.state, &s.forward, &out.estimate)
    {
        out.estimate = e;
    }
    Some(out)
}

impl<I, S: Schedule, E> Iterator for SmoothedReplay<I, S>
where
    I: Iterator<Item = Result<Record, E>>,
{
    type Item = Result<Sample, E>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(s) = self.ready.pop_front() {
                return Some(Ok(s));
            }
            if self.done {
                return None;
            }
            match self.records.next() {
                Some(Ok(r)) => self.take(r),
                Some(Err(e)) => {
                    self.done = true;
                    return Some(Err(e));
                }
                None => {
                    self.done = true;
                    self.finish();
                }
            }
        }
    }
}
