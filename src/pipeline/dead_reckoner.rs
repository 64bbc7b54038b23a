//! [`DeadReckoner`]: records in, in arrival order; estimates out. The one entry point.
//!
//! # Ordering: a bounded reorder window, fused speculatively
//! Records are fused as soon as they arrive, so the estimate always includes everything
//! received. A record older than one already fused, but no older than the reorder window
//! ([`PipelineConfig::reorder_window_s`], default 1.5 s behind the newest record), is fused at
//! its own time: the whole state (pipeline and navigator) goes back to the last checkpoint
//! before it, and the records since then are fused again in time order. Checkpoints are taken
//! every window/12 of log time, so a late record costs the records of that stretch once more;
//! well-ordered input costs one copy of each record into the ring and a checkpoint now and
//! then. A record older than the window is counted `late` and not used.
//!
//! The fusion order is time, then the stream ([`super::reorder::rank`]), then arrival, so any
//! interleaving of the streams that keeps each stream's own order and delays nothing beyond
//! the window gives the same state and the same estimates as the time-sorted input. Logs
//! whose streams share time stamps (a CSV row, a logger that stamps a bus frame once) are
//! common; while they come, the state before the first record of each time is kept too, so
//! that a record of that time arriving in another stream order costs only the records of its
//! time once more.
//!
//! # Estimates
//! [`DeadReckoner::estimate`] gives the estimate at any time from the latest state, right
//! after the record that made it due. The estimates of a [`Schedule`] (a grid for `replay`,
//! the outage samples for the drift benchmark) are taken as the fusion passes their times and
//! handed to the sink of [`DeadReckoner::push_sampled`] once the window has closed behind
//! them, so that no late record can change them any more; [`DeadReckoner::pending_samples`]
//! shows them before that (a live output writes them at once), and
//! [`DeadReckoner::finish`] closes the window at the end of the input. Across a gap in the
//! records longer than the window, the estimates of the gap are final as soon as the record
//! after it arrives.
//!
//! # Memory
//! Fixed: [`RECORDS`] records, [`CHECKPOINTS`] checkpoints, [`SAMPLES`] waiting estimates,
//! about 230 kB with the fusion filter (allocated once, at construction, with `std`; inline
//! without it, so that an embedded application can place it in a `static`).
//! When more records than [`RECORDS`] arrive within one window, the window shrinks to what
//! the ring holds; when more than [`SAMPLES`] estimates wait (a grid finer than about
//! window/[`SAMPLES`]), the oldest is handed on before its window closes
//! ([`OrderStats::samples_forced`]).

use super::convert::{Dropped, Item, Pipeline, PipelineConfig, PipelineStats};
use super::reorder::{Key, Ring, time_and_rank};
use super::schedule::{Never, Schedule};
use crate::compass::CompassError;
use crate::filter::ekf::cross::SmoothingEpoch;
use crate::filter::{Counters, Estimate, Fusion, Input, Learned, Navigator, Outcome, Rejection};
use crate::sample::Record;
use chrono::{DateTime, Utc};

/// Records the reorder ring holds.
pub(crate) const RECORDS: usize = 768;
/// Checkpoints of the whole state kept within the window.
pub(crate) const CHECKPOINTS: usize = 16;
/// Scheduled estimates that can wait for their window to close.
pub(crate) const SAMPLES: usize = 256;
/// Checkpoints per reorder window.
const CHECKPOINTS_PER_WINDOW: f64 = 12.0;
/// After a record of one time arrives after a later-ranked one of the same time, the state
/// before each new time is kept for this many times.
const TIE_MEMORY: u32 = 512;
/// The longest reorder window, s (the ring holds about two seconds of a 400-record/s log).
pub(crate) const MAX_REORDER_WINDOW_S: f64 = 60.0;

/// A scheduled estimate, with the UTC of its time when the log has given one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The estimate at the scheduled time.
    pub estimate: Estimate,
    /// UTC at that time, from the latest fix that carried UTC.
    pub utc: Option<DateTime<Utc>>,
}

/// Counters of the ordering stage. `records = truths + invalid_time + late + fused`, where
/// `fused` records went on to the pipeline (see [`PipelineStats`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OrderStats {
    /// Records pushed.
    pub records: u64,
    /// Ground-truth records (never fused).
    pub truths: u64,
    /// Records whose time is not a finite number.
    pub invalid_time: u64,
    /// Records older than the reorder window: not used.
    pub late: u64,
    /// Records that arrived after a later one and were fused at their own time.
    pub reordered: u64,
    /// Records fused a second time because an earlier one arrived after them.
    pub refused: u64,
    /// Scheduled estimates handed on before their window closed (more waiting than
    /// `SAMPLES`).
    pub samples_forced: u64,
}

/// Every counter of a [`DeadReckoner`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DeadReckonerStats {
    /// The ordering stage.
    pub order: OrderStats,
    /// The record-to-input conversion.
    pub pipeline: PipelineStats,
    /// The navigator's accepted and rejected inputs per source.
    pub navigator: Counters,
}

/// Why a [`DeadReckoner`] could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DeadReckonerError {
    /// The compass configuration is invalid.
    Compass(CompassError),
    /// The reorder window is negative, not finite, or longer than `MAX_REORDER_WINDOW_S`, s.
    ReorderWindow(f64),
}

impl core::fmt::Display for DeadReckonerError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DeadReckonerError::Compass(e) => write!(f, "compass settings: {e}"),
            DeadReckonerError::ReorderWindow(w) => write!(
                f,
                "reorder window {w} s: want 0 to {MAX_REORDER_WINDOW_S} s"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DeadReckonerError {}

/// What fusing changes: restored as a whole from a checkpoint.
#[derive(Debug, Clone)]
struct Live<N> {
    pipeline: Pipeline,
    nav: N,
    /// The next scheduled time not yet taken.
    due: Option<f64>,
    /// Whether a record has been fused (the schedule starts at the first).
    started: bool,
    /// The last record fused.
    last: Key,
}

/// The state and everything kept to go back in it; fusing touches only this (and reads the
/// record ring beside it).
#[derive(Debug, Clone)]
struct Fuser<N> {
    live: Live<N>,
    /// Each the state just before fusing the record of its key, in key order.
    checkpoints: Ring<(Key, Live<N>), CHECKPOINTS>,
    /// The state before the first record of the latest time, while several streams share
    /// time stamps.
    tie: Option<(Key, Live<N>)>,
    /// New times for which [`Fuser::tie`] is still kept.
    tie_memory: u32,
    /// Scheduled estimates taken and not yet final.
    samples: Ring<Sample, SAMPLES>,
    /// Estimates handed on before they were final (a full `samples`).
    forced: u64,
    /// The oldest checkpoint may have changed (or a record been inserted) since the record
    /// ring was last trimmed to it: only then can records before it be dropped.
    front_moved: bool,
    /// The time of the newest checkpoint (−∞ without one) and of the second oldest (+∞ with
    /// fewer than two), s: read at every record, kept here so that the per-record path does
    /// not look into the ring of 5 kB checkpoints ([`Fuser::checkpoints_changed`]).
    newest_checkpoint_s: f64,
    second_checkpoint_s: f64,
}

/// The pipeline and a navigator behind a bounded reorder window: the one way from records
/// to estimates (no_std, no allocation per record).
///
/// ```
/// use deadreckon::filter::{Fusion, FusionSettings};
/// use deadreckon::gnss::GnssFix;
/// use deadreckon::pipeline::{DeadReckoner, PipelineConfig};
/// use deadreckon::sample::Record;
///
/// let nav = Fusion::new(FusionSettings::default()).expect("the defaults are valid");
/// let mut dr = DeadReckoner::new(PipelineConfig::default(), nav).expect("valid settings");
/// for i in 0..10 {
///     let t = i as f64;
///     let mut fix = GnssFix::new(t + 0.5, 48.137 + 9e-5 * (t + 0.5), 11.575); // 10 m/s north
///     fix.speed_mps = Some(10.0);
///     fix.course_deg = Some(0.0);
///     dr.push(&Record::Spd { t_s: t + 0.6, mps: 10.0 });
///     dr.push(&Record::Fix(fix)); // arrives after the speed sample it precedes: fused first
/// }
/// let est = dr.estimate(10.0).expect("initialised");
/// assert_eq!(est.mode.as_str(), "gnss");
/// assert_eq!(dr.stats().order.reordered, 10);
/// assert_eq!(dr.stats().order.late, 0);
/// ```
#[derive(Debug, Clone)]
pub struct DeadReckoner<N, S = Never> {
    window_s: f64,
    checkpoint_every_s: f64,
    schedule: S,
    records: Ring<(Key, Record), RECORDS>,
    fuser: Fuser<N>,
    /// Samples before this time can no longer change.
    final_before_s: f64,
    /// The end of the input was signalled: every sample taken is final.
    finished: bool,
    newest_t_s: f64,
    seq: u64,
    stats: OrderStats,
}

impl<N: Navigator + Clone> DeadReckoner<N, Never> {
    /// A dead reckoner that takes no scheduled estimates (ask [`DeadReckoner::estimate`]).
    ///
    /// # Errors
    /// As [`DeadReckoner::with_schedule`].
    pub fn new(config: PipelineConfig, navigator: N) -> Result<Self, DeadReckonerError> {
        Self::with_schedule(config, navigator, Never)
    }
}

impl<N: Navigator + Clone, S: Schedule> DeadReckoner<N, S> {
    /// A dead reckoner taking an estimate at each time of `schedule`.
    ///
    /// # Errors
    /// [`DeadReckonerError::Compass`] for an invalid compass configuration,
    /// [`DeadReckonerError::ReorderWindow`] for a window out of range.
    pub fn with_schedule(
        config: PipelineConfig,
        navigator: N,
        schedule: S,
    ) -> Result<Self, DeadReckonerError> {
        let window_s = config.reorder_window_s;
        if !(window_s.is_finite() && (0.0..=MAX_REORDER_WINDOW_S).contains(&window_s)) {
            return Err(DeadReckonerError::ReorderWindow(window_s));
        }
        let pipeline = Pipeline::new(config).map_err(DeadReckonerError::Compass)?;
        let live = Live {
            pipeline,
            nav: navigator,
            due: None,
            started: false,
            last: Key::FIRST,
        };
        let mut checkpoints = Ring::default();
        checkpoints.push_back((Key::FIRST, live.clone()));
        let mut dr = Self {
            window_s,
            checkpoint_every_s: (window_s / CHECKPOINTS_PER_WINDOW).max(0.01),
            schedule,
            records: Ring::default(),
            fuser: Fuser {
                live,
                checkpoints,
                tie: None,
                tie_memory: 0,
                samples: Ring::default(),
                forced: 0,
                front_moved: true,
                newest_checkpoint_s: f64::NEG_INFINITY,
                second_checkpoint_s: f64::INFINITY,
            },
            final_before_s: f64::NEG_INFINITY,
            finished: false,
            newest_t_s: f64::NEG_INFINITY,
            seq: 0,
            stats: OrderStats::default(),
        };
        dr.fuser.checkpoints_changed();
        Ok(dr)
    }

    /// Takes one record, in arrival order.
    ///
    /// Returns what became of it: [`Outcome::Accepted`] when fused (or, for an accelerometer
    /// sample, kept for tilt), [`Outcome::Rejected`] with the navigator's reason, the
    /// conversion's ([`Rejection::Dropped`]) or [`Rejection::Late`], and
    /// [`Outcome::Ignored`] for ground truth and inputs the navigator does not use.
    /// Scheduled estimates that become final are dropped: use
    /// [`push_sampled`](Self::push_sampled) to receive them.
    pub fn push(&mut self, r: &Record) -> Outcome {
        self.push_sampled(r, &mut |_| {})
    }

    /// [`push`](Self::push), handing every scheduled estimate that has become final to
    /// `sink`, in time order.
    pub fn push_sampled(&mut self, r: &Record, sink: &mut dyn FnMut(&Sample)) -> Outcome {
        self.stats.records = self.stats.records.saturating_add(1);
        self.finished = false;
        let Some((t_s, rank)) = time_and_rank(r) else {
            self.stats.truths = self.stats.truths.saturating_add(1);
            return Outcome::Ignored;
        };
        if !t_s.is_finite() {
            self.stats.invalid_time = self.stats.invalid_time.saturating_add(1);
            return Outcome::Rejected(Rejection::Invalid);
        }
        let key = Key {
            t_s,
            rank,
            seq: self.seq,
        };
        self.seq = self.seq.wrapping_add(1);
        let outcome = if key > self.fuser.live.last {
            self.fuse_next(key, r, sink)
        } else {
            if t_s == self.fuser.live.last.t_s {
                // Streams sharing time stamps, in another order than the fusion's.
                self.fuser.tie_memory = TIE_MEMORY;
            }
            self.fuse_late(key, r, sink)
        };
        if t_s > self.newest_t_s {
            self.newest_t_s = t_s;
            self.expire();
        }
        self.hand_on(sink);
        outcome
    }

    /// Hands the final estimates to `sink`.
    fn hand_on(&mut self, sink: &mut dyn FnMut(&Sample)) {
        let samples = &mut self.fuser.samples;
        while let Some(s) = samples.first() {
            if !(self.finished || s.estimate.t_s < self.final_before_s) {
                break;
            }
            sink(s);
            samples.drop_front();
        }
    }

    /// A record after every fused one: fused now.
    #[inline]
    fn fuse_next(&mut self, key: Key, r: &Record, sink: &mut dyn FnMut(&Sample)) -> Outcome {
        let gap_end_s = key.t_s - self.window_s;
        if self.fuser.live.started && gap_end_s > self.fuser.live.last.t_s {
            self.close_gap(gap_end_s, sink);
        }
        self.keep_last(key, r);
        self.fuser.fuse(
            &self.schedule,
            self.checkpoint_every_s,
            self.final_before_s,
            sink,
            key,
            r,
        )
    }

    /// A gap longer than the window ends at `gap_end_s`: no record can arrive inside its first
    /// part any more. Its estimates are taken now and a checkpoint closes it.
    #[cold]
    #[inline(never)]
    fn close_gap(&mut self, gap_end_s: f64, sink: &mut dyn FnMut(&Sample)) {
        let f = &mut self.fuser;
        take_due(
            &mut f.live,
            &self.schedule,
            &mut f.samples,
            &mut f.forced,
            self.final_before_s,
            sink,
            |s| s < gap_end_s,
            gap_end_s,
        );
        let gap_end = Key {
            t_s: gap_end_s,
            rank: 0,
            seq: 0,
        };
        f.checkpoints.push_back((gap_end, f.live.clone()));
        f.front_moved = true;
        f.checkpoints_changed();
    }

    /// A record at or before the last fused one: if the window still holds its time, back to
    /// the state before it, and the records since fused again in order. Out of line: its
    /// copies of the state would make every record's stack frame large.
    #[inline(never)]
    fn fuse_late(&mut self, key: Key, r: &Record, sink: &mut dyn FnMut(&Sample)) -> Outcome {
        let f = &mut self.fuser;
        let from = match &f.tie {
            // Another stream's record of the latest time.
            Some((k, live)) if *k <= key => Some((*k, live.clone())),
            _ => match f.checkpoints.partition_point(|(k, _)| *k <= key) {
                // Older than every checkpoint: older than the window.
                0 => None,
                ci => {
                    f.checkpoints.truncate(ci);
                    f.checkpoints_changed();
                    f.tie = None;
                    f.checkpoints.last().cloned()
                }
            },
        };
        let Some((from, live)) = from else {
            self.stats.late = self.stats.late.saturating_add(1);
            return Outcome::Rejected(Rejection::Late);
        };
        let at = self.records.partition_point(|(k, _)| *k < key);
        self.keep(key, r.clone(), Some(at));
        let f = &mut self.fuser;
        f.front_moved = true;
        f.restore(live);
        self.stats.reordered = self.stats.reordered.saturating_add(1);
        let start = self.records.partition_point(|(k, _)| *k < from);
        let mut outcome = Outcome::Ignored;
        for (k, rec) in self.records.iter().skip(start) {
            let o = f.fuse(
                &self.schedule,
                self.checkpoint_every_s,
                self.final_before_s,
                sink,
                *k,
                rec,
            );
            if *k == key {
                outcome = o;
            } else {
                self.stats.refused = self.stats.refused.saturating_add(1);
            }
        }
        outcome
    }

    /// Stores a record in the ring (at its place `at`, or last). A record that falls out of a
    /// full ring takes the checkpoints that needed it along.
    fn keep(&mut self, key: Key, r: Record, at: Option<usize>) {
        let dropped = match at {
            Some(i) => self.records.insert(i, (key, r)),
            None => self.records.push_back((key, r)),
        };
        if let Some((k, _)) = dropped {
            self.forget(k, key);
        }
    }

    /// [`keep`](Self::keep) of a record after every one held: copied straight into the ring.
    #[inline]
    fn keep_last(&mut self, key: Key, r: &Record) {
        let dropped = match self.records.first() {
            Some((k, _)) if self.records.is_full() => Some(*k),
            _ => None,
        };
        if dropped.is_some() {
            self.records.drop_front();
        }
        self.records.push_back((key, r.clone()));
        if let Some(k) = dropped {
            self.forget(k, key);
        }
    }

    /// The record of key `k` fell out of the full ring as the one of `key` came in: the
    /// checkpoints that needed it go too.
    #[cold]
    #[inline(never)]
    fn forget(&mut self, k: Key, key: Key) {
        {
            let f = &mut self.fuser;
            f.front_moved = true;
            while f.checkpoints.first().is_some_and(|(c, _)| *c <= k) {
                f.checkpoints.drop_front();
            }
            if f.tie.as_ref().is_some_and(|(c, _)| *c <= k) {
                f.tie = None;
            }
            if f.checkpoints.is_empty() {
                // The state now, before the oldest record still held.
                let next = self.records.get(0).map_or(key, |(k0, _)| *k0);
                if next > f.live.last {
                    f.checkpoints.push_back((next, f.live.clone()));
                }
            }
            f.checkpoints_changed();
        }
        self.update_final();
    }

    /// Forgets what the window has left behind: checkpoints but the last one at or before
    /// its start, and the records before that. The oldest checkpoint, and with it
    /// [`final_before_s`](Self::final_before_s), changes only where `front_moved` is set.
    #[inline]
    fn expire(&mut self) {
        let start_s = self.newest_t_s - self.window_s;
        let f = &mut self.fuser;
        while f.second_checkpoint_s <= start_s {
            f.checkpoints.drop_front();
            f.checkpoints_changed();
            f.front_moved = true;
        }
        if f.front_moved {
            self.trim_records();
        }
    }

    /// The records before the oldest checkpoint, at once (the ring is in key order), and the
    /// time before which estimates are final.
    #[cold]
    #[inline(never)]
    fn trim_records(&mut self) {
        let f = &mut self.fuser;
        f.front_moved = false;
        if let Some((k0, _)) = f.checkpoints.first() {
            let k0 = *k0;
            let n = self.records.partition_point(|(k, _)| *k < k0);
            self.records.drop_front_n(n);
        }
        self.update_final();
    }

    #[inline]
    fn update_final(&mut self) {
        self.final_before_s = match self.fuser.checkpoints.first() {
            Some((_, l)) => match (l.due, l.started) {
                (Some(d), _) => d,
                (None, true) => f64::INFINITY,
                (None, false) => f64::NEG_INFINITY,
            },
            // No checkpoint: nothing can be fused again.
            None => f64::INFINITY,
        };
    }

    /// Counts a record that the caller holds to be older than its own reorder window, without
    /// fusing it: as [`push`](Self::push) counts a record older than the window.
    pub fn count_late(&mut self) {
        self.stats.records = self.stats.records.saturating_add(1);
        self.stats.late = self.stats.late.saturating_add(1);
    }

    /// Signals the end of the input: the estimates due up to the last record are taken and
    /// handed to `sink`, all of them final. Records pushed afterwards go on from there.
    pub fn finish(&mut self, sink: &mut dyn FnMut(&Sample)) {
        let f = &mut self.fuser;
        let last_s = f.live.last.t_s;
        self.finished = true;
        if last_s.is_finite() {
            take_due(
                &mut f.live,
                &self.schedule,
                &mut f.samples,
                &mut f.forced,
                f64::INFINITY,
                sink,
                |s| s <= last_s,
                last_s,
            );
        }
        self.hand_on(sink);
    }

    /// The scheduled estimates taken and not yet final, in time order (a live output writes
    /// them as soon as they are taken; a late record may still change them).
    pub fn pending_samples(&self) -> impl Iterator<Item = &Sample> {
        self.fuser.samples.iter()
    }

    /// The estimate at `t_s` from the latest state (everything received so far); `None`
    /// before the navigator is initialised.
    pub fn estimate(&self, t_s: f64) -> Option<Estimate> {
        self.fuser.live.nav.estimate(t_s)
    }

    /// The time of the last record fused, s.
    pub fn last_t_s(&self) -> f64 {
        self.fuser.live.last.t_s
    }

    /// UTC at a time on the common clock, from the latest fix that carried UTC.
    pub fn utc_at(&self, t_s: f64) -> Option<DateTime<Utc>> {
        self.fuser.live.pipeline.utc_at(t_s)
    }

    /// Every counter.
    pub fn stats(&self) -> DeadReckonerStats {
        DeadReckonerStats {
            order: OrderStats {
                samples_forced: self.fuser.forced,
                ..self.stats
            },
            pipeline: *self.fuser.live.pipeline.stats(),
            navigator: self.fuser.live.nav.counters(),
        }
    }

    /// What the navigator has learned.
    pub fn learned(&self) -> Option<Learned> {
        self.fuser.live.nav.learned()
    }

    /// The navigator, as of the latest state.
    pub fn navigator(&self) -> &N {
        &self.fuser.live.nav
    }

    /// The record-to-input conversion, as of the latest state (its health monitor).
    pub fn pipeline(&self) -> &Pipeline {
        &self.fuser.live.pipeline
    }

    /// The reorder window, s.
    pub fn reorder_window_s(&self) -> f64 {
        self.window_s
    }
}

impl<S: Schedule> DeadReckoner<Fusion, S> {
    /// Closes a smoother's epoch at the output time `t_s` ([`Fusion::smoothing_epoch`]),
    /// from the latest state. Exact only when no record is fused again afterwards: feed the
    /// records in fusion order with a zero reorder window, as
    /// [`SmoothedReplay`](crate::smoothing::SmoothedReplay) does.
    pub fn smoothing_epoch(&mut self, t_s: f64) -> Option<SmoothingEpoch> {
        self.fuser.live.nav.smoothing_epoch(t_s)
    }
}

impl<N: Navigator + Clone> Fuser<N> {
    /// After any change to `checkpoints`: the times read at every record.
    #[inline]
    fn checkpoints_changed(&mut self) {
        self.newest_checkpoint_s = self
            .checkpoints
            .last()
            .map_or(f64::NEG_INFINITY, |(k, _)| k.t_s);
        self.second_checkpoint_s = self
            .checkpoints
            .get(1)
            .map_or(f64::INFINITY, |(k, _)| k.t_s);
    }

    /// Back to `live`: the estimates it had not yet taken are taken again.
    fn restore(&mut self, live: Live<N>) {
        self.live = live;
        match self.live.due {
            Some(d) => self
                .samples
                .truncate(self.samples.partition_point(|s| s.estimate.t_s < d)),
            None if !self.live.started => self.samples.truncate(0),
            None => {}
        }
    }

    /// A checkpoint: the state just before fusing the record of `key`. Out of line, like every
    /// copy of the whole state, so that the per-record path keeps a small stack frame.
    #[inline(never)]
    fn checkpoint(&mut self, key: Key) {
        // Into an empty ring, or out of a full one: the oldest checkpoint changes.
        self.front_moved |= self.checkpoints.is_empty() || self.checkpoints.is_full();
        self.checkpoints.push_back((key, self.live.clone()));
        self.checkpoints_changed();
    }

    /// The state before the first record of a new time, while streams share time stamps.
    #[inline(never)]
    fn keep_tie(&mut self, key: Key) {
        self.tie_memory -= 1;
        self.tie = Some((key, self.live.clone()));
    }

    /// Fuses one record: checkpoints first when due, then the scheduled estimates due before
    /// it, then the record through the pipeline and the navigator.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn fuse<S: Schedule>(
        &mut self,
        schedule: &S,
        checkpoint_every_s: f64,
        final_before_s: f64,
        sink: &mut dyn FnMut(&Sample),
        key: Key,
        r: &Record,
    ) -> Outcome {
        if key.t_s > self.live.last.t_s {
            // −∞ without a checkpoint: due.
            if key.t_s - self.newest_checkpoint_s >= checkpoint_every_s {
                self.checkpoint(key);
            }
            if self.tie_memory > 0 {
                self.keep_tie(key);
            } else {
                self.tie = None;
            }
        }
        let live = &mut self.live;
        if live.started {
            // Inline the test, out of line the taking (once per grid step, not per record).
            if live.due.is_some_and(|s| s < key.t_s) {
                take_due(
                    live,
                    schedule,
                    &mut self.samples,
                    &mut self.forced,
                    final_before_s,
                    sink,
                    |s| s < key.t_s,
                    key.t_s,
                );
            }
        } else {
            live.started = true;
            live.due = schedule.at_or_after(key.t_s);
        }
        // By reference: moving the input out of the result would copy it once more.
        let item = live.pipeline.push(r);
        let outcome = match &item {
            Ok(Item::Input(i @ Input::Fix(f))) => {
                let outcome = live.nav.push(i);
                // Demotions change at fixes: the pipeline follows them, once a second.
                if live.pipeline.demotions_due(f.t_s) {
                    let c = live.nav.counters();
                    live.pipeline
                        .set_demoted(c.speed.demoted_now, c.yaw_rate.demoted_now);
                }
                outcome
            }
            Ok(Item::Input(i)) => live.nav.push(i),
            Ok(Item::Truth(_)) => Outcome::Ignored,
            Err(Dropped::Accelerometer) => Outcome::Accepted,
            Err(why) => Outcome::Rejected(Rejection::Dropped(*why)),
        };
        live.last = key;
        outcome
    }
}

/// Takes the scheduled estimates whose time satisfies `due`: final ones (before
/// `final_before_s`) go to `sink`, the others wait in `samples` (when it is full, the oldest
/// goes to `sink` early, counted in `forced`). An estimate the navigator cannot give (before
/// initialisation, past its dead-reckoning horizon) cannot appear before the next record
/// either: the schedule skips to `next_s`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn take_due<N: Navigator, S: Schedule, const P: usize>(
    live: &mut Live<N>,
    schedule: &S,
    samples: &mut Ring<Sample, P>,
    forced: &mut u64,
    final_before_s: f64,
    sink: &mut dyn FnMut(&Sample),
    due: impl Fn(f64) -> bool,
    next_s: f64,
) {
    while let Some(s) = live.due {
        if !due(s) {
            break;
        }
        match live.nav.estimate(s) {
            Some(mut estimate) => {
                estimate.t_s = s;
                let sample = Sample {
                    estimate,
                    utc: live.pipeline.utc_at(s),
                };
                if s < final_before_s && samples.is_empty() {
                    sink(&sample);
                } else if let Some(old) = samples.push_back(sample) {
                    if old.estimate.t_s >= final_before_s {
                        *forced = forced.saturating_add(1);
                    }
                    sink(&old);
                }
                live.due = schedule.after(s);
            }
            None => {
                let next = schedule.at_or_after(next_s);
                // A schedule time equal to `next_s` is due only after that record.
                live.due = match next {
                    Some(n) if n <= s => schedule.after(s),
                    other => other,
                };
            }
        }
    }
}
