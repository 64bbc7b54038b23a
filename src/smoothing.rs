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
//! at a reset of the filter or when it holds `max_epochs` epochs. Inside a
//! sustained run of accepted fixes (none more than [`RUN_GAP_S`] after the one before), once
//! the run has lasted [`SETTLED_S`], and then every [`FLUSH_EVERY_S`], the outputs before
//! the last [`SETTLED_S`] are written: they have had at least that much of the run after
//! them. These times are the forward pass's fixes, not the output grid, so the drift
//! benchmark's sample times (only inside outages) smooth as the replay grid does.

use crate::filter::ekf::cross::SmoothingEpoch;
use crate::filter::smoother::{Smoothed, Smoother};
use crate::filter::{Fusion, Outcome};
use crate::pipeline::dead_reckoner::MAX_REORDER_WINDOW_S;
use crate::pipeline::reorder::{Key, rank};
use crate::pipeline::{
    DeadReckoner, DeadReckonerError, Grid, Never, PipelineConfig, Sample, Schedule,
};
use crate::sample::Record;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// Sustained fixes after which an output is final, s: inputs later than that barely move it
/// (the filter's speed scale, heading bias and gyro states, which carry an outage's end back
/// to its start, go on learning from the fixes for minutes: with 120 s the default drive's
/// tunnel came out at 2.49 m mean error smoothed against 2.14 m smoothed over the whole log;
/// with 300 s at 2.15 m).
pub const SETTLED_S: f64 = 300.0;
/// Within a sustained run, the longest time between two accepted fixes, s.
pub const RUN_GAP_S: f64 = 2.0;
/// Inside a sustained run, how often the final outputs are written, s.
pub const FLUSH_EVERY_S: f64 = 60.0;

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
    /// The first and the latest accepted fix of the current run, s.
    run_start_s: f64,
    last_fix_s: f64,
    /// When the final outputs were last written inside the run, s.
    flushed_s: f64,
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
            run_start_s: f64::NEG_INFINITY,
            last_fix_s: f64::NEG_INFINITY,
            flushed_s: f64::NEG_INFINITY,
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
        let outcome = self.dr.push(r);
        self.last_t_s = self.last_t_s.max(t);
        if matches!(r, Record::Fix(f) if f.kind.is_gnss_position()) && outcome == Outcome::Accepted
        {
            self.fix_taken(t);
        }
    }

    /// An accepted fix at `t`: the run of fixes goes on (or starts); once it has lasted
    /// [`SETTLED_S`], the outputs before its last [`SETTLED_S`] are written, every
    /// [`FLUSH_EVERY_S`].
    fn fix_taken(&mut self, t: f64) {
        if t - self.last_fix_s > RUN_GAP_S {
            self.run_start_s = t;
        }
        self.last_fix_s = t;
        if t - self.run_start_s < SETTLED_S
            || t - self.flushed_s < FLUSH_EVERY_S
            || self.smoother.is_empty()
        {
            return;
        }
        self.flushed_s = t;
        // An epoch at the fix, not written: every input up to here reaches the outputs.
        let anchor = self.dr.smoothing_epoch(t);
        let dr = &self.dr;
        let ready = &mut self.ready;
        let mut out = |s: Smoothed<Option<Sample>>| ready.extend(smoothed_sample(dr, &s));
        if let Some(anchor) = anchor {
            self.smoother.push(anchor, None, &mut out);
        }
        self.smoother.flush_before(t - SETTLED_S, &mut out);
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

    /// Hands an epoch to the smoother.
    fn keep(&mut self, epoch: SmoothingEpoch, sample: Sample) {
        let dr = &self.dr;
        let ready = &mut self.ready;
        let mut out = |s: Smoothed<Option<Sample>>| ready.extend(smoothed_sample(dr, &s));
        self.smoother.push(epoch, Some(sample), &mut out);
    }

    /// Smooths the open segment and hands its outputs on.
    fn close_segment(&mut self) {
        let dr = &self.dr;
        let ready = &mut self.ready;
        self.smoother
            .close(&mut |s: Smoothed<Option<Sample>>| ready.extend(smoothed_sample(dr, &s)));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::FusionSettings;
    use crate::geodesy::{Geodetic, LocalFrame};
    use crate::gnss::GnssFix;
    use crate::pipeline::Times;

    /// 20 minutes north at 15 m/s with fixes at 1 Hz (none inside `outage`), speeds and a
    /// compass 1.5° off at 10 Hz.
    fn drive(outage: (f64, f64)) -> Vec<Record> {
        crate::sim::straight::straight_north(1.5, Some(outage), false)
    }

    fn smoothed<S: Schedule>(records: &[Record], schedule: S) -> (Vec<Sample>, usize) {
        let input = records
            .iter()
            .map(|r| Ok::<_, core::convert::Infallible>(r.clone()));
        let fusion = Fusion::new(FusionSettings::default()).expect("settings");
        let mut sr = SmoothedReplay::new(input, PipelineConfig::default(), fusion, schedule)
            .expect("replay");
        let (mut out, mut most_open) = (Vec::new(), 0);
        while let Some(s) = sr.next() {
            out.push(s.expect("infallible"));
            most_open = most_open.max(sr.open_epochs());
        }
        (out, most_open)
    }

    #[test]
    fn sample_times_inside_an_outage_smooth_as_the_whole_grid_does() {
        let records = drive((600.0, 660.0));
        let (grid, _) = smoothed(&records, Grid::new(1.0).expect("grid"));
        let times: Vec<f64> = (601..=660).map(f64::from).collect();
        let (only, _) = smoothed(&records, Times::new(&times).expect("times"));
        assert_eq!(only.len(), times.len());
        for s in &only {
            let g = grid
                .iter()
                .find(|g| g.estimate.t_s == s.estimate.t_s)
                .expect("on the grid");
            let (a, b) = (&g.estimate, &s.estimate);
            assert!((a.lat_deg - b.lat_deg).abs() < 1e-9, "t {}", a.t_s);
            assert!((a.lon_deg - b.lon_deg).abs() < 1e-9, "t {}", a.t_s);
            assert!((a.radius95_m - b.radius95_m).abs() < 1e-6, "t {}", a.t_s);
        }
    }

    #[test]
    fn a_sustained_run_of_fixes_writes_the_outputs_as_they_settle() {
        let records = drive((600.0, 660.0));
        let (out, most_open) = smoothed(&records, Grid::new(1.0).expect("grid"));
        // Every grid time once, in order.
        assert!(out.len() >= 1199, "{}", out.len());
        assert!(
            out.windows(2)
                .all(|w| w[0].estimate.t_s < w[1].estimate.t_s)
        );
        // After each output: open at most the settling time, a flush interval and the outage.
        let bound = (SETTLED_S + FLUSH_EVERY_S + 60.0) as usize + 5;
        assert!(most_open <= bound, "{most_open} open epochs");
        assert!(most_open > SETTLED_S as usize, "{most_open}");
    }

    /// GNSS alone, 1 Hz fixes with course and speed: north at 15 ± 4 m/s (a 40 s cycle),
    /// braking at 1.5 m/s² from `stop_s` (a multiple of 20 s, at 15 m/s) to a standstill of
    /// two minutes, then north at 15 m/s; no fix inside `outage`. Returns the records, the
    /// truth's east, north and speed at `t`, and the frame they are in.
    fn gnss_only_stop(
        outage: (f64, f64),
        stop_s: f64,
    ) -> (Vec<Record>, impl Fn(f64) -> (f64, f64, f64), LocalFrame) {
        let frame = LocalFrame::new(Geodetic {
            lat_deg: 48.0,
            lon_deg: 11.0,
            height_m: 0.0,
        });
        let w = core::f64::consts::TAU / 40.0;
        let cruise_n = move |t: f64| 15.0 * t - 4.0 / w * (libm::cos(w * t) - 1.0);
        let truth = move |t: f64| {
            let (brake_s, stand_s) = (10.0, 120.0);
            let stopped_n = cruise_n(stop_s) + 0.5 * 15.0 * brake_s;
            if t < stop_s {
                (0.0, cruise_n(t), 15.0 + 4.0 * libm::sin(w * t))
            } else if t < stop_s + brake_s {
                let u = t - stop_s;
                (
                    0.0,
                    cruise_n(stop_s) + 15.0 * u - 0.75 * u * u,
                    15.0 - 1.5 * u,
                )
            } else if t < stop_s + brake_s + stand_s {
                (0.0, stopped_n, 0.0)
            } else {
                (
                    0.0,
                    stopped_n + 15.0 * (t - stop_s - brake_s - stand_s),
                    15.0,
                )
            }
        };
        let mut records = Vec::new();
        for k in 0..=900 {
            let t = f64::from(k);
            if (outage.0..=outage.1).contains(&t) {
                continue;
            }
            let (e, n, v) = truth(t);
            let (lat, lon) = frame.en_to_lat_lon(e, n);
            let mut f = GnssFix::new(t, lat, lon);
            f.sigma_m = Some(3.0);
            f.speed_mps = Some(v);
            f.course_deg = Some(0.0);
            records.push(Record::Fix(f));
        }
        (records, truth, frame)
    }

    #[test]
    fn with_gnss_alone_the_outage_is_pulled_to_the_fix_after_it() {
        use crate::filter::AnyNavigator;
        use crate::{DeadReckoner, Replay};
        // The car stops inside the outage (a queue in a tunnel): the forward pass goes on.
        let (records, truth, frame) = gnss_only_stop((600.0, 660.0), 620.0);
        let grid = Grid::new(1.0).expect("grid");
        let nav = AnyNavigator::Fusion(Fusion::new(FusionSettings::default()).expect("settings"));
        let dr = DeadReckoner::with_schedule(PipelineConfig::default(), nav, grid).expect("dr");
        let input = || {
            records
                .iter()
                .cloned()
                .map(Ok::<_, core::convert::Infallible>)
        };
        let forward: Vec<Sample> = Replay::new(input(), dr).map(|s| s.expect("ok")).collect();
        let (smoothed, _) = smoothed(&records, grid);
        let err = |s: &Sample| {
            let (e, n) = frame.lat_lon_to_en(s.estimate.lat_deg, s.estimate.lon_deg);
            let (te, tn, _) = truth(s.estimate.t_s);
            libm::hypot(e - te, n - tn)
        };
        let inside = |v: &[Sample]| -> Vec<f64> {
            v.iter()
                .filter(|s| (601.0..=659.0).contains(&s.estimate.t_s))
                .map(err)
                .collect()
        };
        let (f, s) = (inside(&forward), inside(&smoothed));
        assert_eq!(f.len(), 59);
        assert_eq!(s.len(), 59);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        // The forward pass ends 422 m off; the smoothed track meets the fix after the outage
        // (1.6 m) and is off by 0.60× as much on average: it spreads the closure over the
        // whole outage, not knowing when the car stopped. (Its radius95 covers 25 of the 59
        // epochs: for the spread learned from this drive a stop is a 2σ event, and the
        // smoothed radius does not widen for it.)
        assert!(f[58] > 300.0, "forward end {}", f[58]);
        assert!(s[58] < 50.0, "smoothed end {}", s[58]);
        assert!(mean(&s) <= 0.7 * mean(&f), "{} vs {}", mean(&s), mean(&f));
    }
}
