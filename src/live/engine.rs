//! The fusing thread: records from every input into one [`DeadReckoner`], epochs out.
//!
//! An epoch is due at every grid time `k / rate` of the stream's clock. It is written
//! - as soon as an input reaches its time: the dead reckoner takes a grid estimate just
//!   before fusing the first record after it ([`DeadReckoner::pending_samples`]), and a
//!   record exactly at a grid time makes that epoch due at once;
//! - when no input reaches it, once the stream's clock since the newest record
//!   ([`StreamClock::silent_now`]) has passed it by [`margin_s`]: the estimate is predicted
//!   there, so the position goes on through a silence of every input (a receiver that sends
//!   nothing in a tunnel, a dropped link);
//! - never twice: an epoch written is never written again (a late record may still change
//!   the state, not what was sent).
//!
//! Before the navigator has a position (and past its dead-reckoning horizon) an epoch is a
//! "no fix" epoch, as a receiver's; at most one is written per record, so a long gap read
//! at full speed costs nothing.

use super::clock::{Align, ClockKind, StreamClock};
use super::emit::{EpochFormat, OutEpoch};
use super::input::{InputShared, Msg};
use super::latency::{Latency, LatencySummary};
use super::output::{Output, OutputReport, Packet};
use super::spec::{InSpec, OutSpec};
use crate::filter::{Counters, Estimate, Navigator};
use crate::gnss::{FixKind, GnssFix};
use crate::log::{Format, ReadOptions, Stats};
use crate::nmea_out::Solution;
use crate::pipeline::{DeadReckoner, DeadReckonerStats, Grid, Sample, Schedule};
use crate::sample::Record;
use std::collections::VecDeque;
use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, sync_channel};
use std::time::{Duration, Instant};

/// Records (or batches) waiting between the input threads and the fusing thread.
pub(crate) const INPUT_QUEUE: usize = 1024;
/// Epochs waiting per output (TCP clients: [`super::output::CLIENT_QUEUE`]).
pub(crate) const OUTPUT_QUEUE: usize = 4096;
/// How long closing may wait for the outputs to write what they hold.
pub(crate) const CLOSE_WAIT: Duration = Duration::from_millis(400);

/// What `live` does.
#[derive(Debug, Clone)]
pub struct LiveConfig {
    /// Inputs, merged.
    pub inputs: Vec<InSpec>,
    /// Outputs, each written every epoch.
    pub outputs: Vec<OutSpec>,
    /// How every input is read.
    pub read: ReadOptions,
    /// Files are replayed at this many times their own clock; 0: as fast as they can be read.
    pub pace: f64,
    /// How inputs of different clocks are merged.
    pub align: Align,
    /// A report this often (`--stats`), besides the one at the end.
    pub stats_every: Option<Duration>,
}

/// Why `live` could not start.
#[derive(Debug)]
pub enum LiveError {
    /// An input could not be opened or bound.
    Input(String, std::io::Error),
    /// An output could not be opened or bound.
    Output(String, std::io::Error),
}

impl fmt::Display for LiveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LiveError::Input(s, e) => write!(f, "--in {s}: {e}"),
            LiveError::Output(s, e) => write!(f, "--out {s}: {e}"),
        }
    }
}

impl std::error::Error for LiveError {}

/// One input's counters.
#[derive(Debug, Clone, Default)]
pub struct InputReport {
    /// The input.
    pub spec: String,
    /// Its format, once detected.
    pub format: Option<Format>,
    /// The reader's line accounting.
    pub stats: Stats,
    /// Records received.
    pub records: u64,
    /// Connections made.
    pub connects: u64,
    /// Connections lost.
    pub drops: u64,
    /// gpsd JSON lines skipped.
    pub gpsd_json: u64,
    /// The error that ended it, if any.
    pub error: Option<String>,
}

/// Every counter of a run.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Per input.
    pub inputs: Vec<InputReport>,
    /// Per output.
    pub outputs: Vec<OutputReport>,
    /// The dead reckoner's.
    pub dr: DeadReckonerStats,
    /// Epochs written (each once, to every output).
    pub epochs: u64,
    /// Of which without a position.
    pub no_fix_epochs: u64,
    /// Of which made due by the stream's clock rather than by an input.
    pub clock_epochs: u64,
    /// Records that could not be placed on the common clock.
    pub unaligned: u64,
    /// Latency from input to output.
    pub latency: LatencySummary,
    /// Seconds since the start.
    pub uptime_s: f64,
}

/// How far past an epoch the stream's now must be before the clock writes it, s of stream
/// time: half an epoch, within 0.1–1 s.
pub(crate) fn margin_s(every_s: f64) -> f64 {
    (0.5 * every_s).clamp(0.1, 1.0)
}

/// What the output needs from the newest fixes.
#[derive(Debug, Default)]
struct FixInfo {
    last_t_s: Option<f64>,
    spacing_s: VecDeque<f64>,
    alt_m: Option<f64>,
    sats: Option<u8>,
    differential: bool,
}

impl FixInfo {
    fn observe(&mut self, f: &GnssFix) {
        if let Some(l) = self.last_t_s {
            let d = f.t_s - l;
            if d > 1e-3 && d.is_finite() {
                if self.spacing_s.len() == 9 {
                    self.spacing_s.pop_front();
                }
                self.spacing_s.push_back(d);
            }
        }
        if self.last_t_s.is_none_or(|l| f.t_s > l) {
            self.last_t_s = Some(f.t_s);
            self.alt_m = f.alt_m.or(self.alt_m);
            self.sats = f.sats;
            self.differential = matches!(f.kind, FixKind::Dgps | FixKind::Rtk | FixKind::RtkFloat);
        }
    }

    /// The receiver's fix interval: the median spacing of the last fixes (1 s before two).
    fn interval_s(&self) -> f64 {
        if self.spacing_s.is_empty() {
            return 1.0;
        }
        let mut v: Vec<f64> = self.spacing_s.iter().copied().collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2].clamp(0.05, 2.0)
    }

    /// The oldest fused fix that still makes an epoch a GNSS fix: 1.5 intervals.
    fn max_age_s(&self) -> f64 {
        1.5 * self.interval_s()
    }
}

/// The record with its time moved to `t_s`.
fn retimed(mut r: Record, t_s: f64) -> Record {
    match &mut r {
        Record::Fix(f) => f.t_s = t_s,
        Record::Mag { t_s: t, .. }
        | Record::Acc { t_s: t, .. }
        | Record::Gyr { t_s: t, .. }
        | Record::Spd { t_s: t, .. }
        | Record::Heading { t_s: t, .. } => *t = t_s,
        Record::Truth(x) => x.t_s = t_s,
    }
    r
}

fn sensors_fused(now: &Counters, before: &Counters) -> bool {
    now.speed.accepted > before.speed.accepted
        || now.yaw_rate.accepted > before.yaw_rate.accepted
        || now.heading.accepted > before.heading.accepted
}

struct Engine<N> {
    dr: DeadReckoner<N, Grid>,
    grid: Grid,
    clock: StreamClock,
    format: Box<dyn EpochFormat>,
    outputs: Vec<Output>,
    fixes: FixInfo,
    last_written_s: f64,
    last_counters: Counters,
    finals: Vec<Sample>,
    pending: Vec<Sample>,
    buf: Vec<u8>,
    report: Report,
    /// Every input is a file read as fast as it can be: outputs may hold the filter back.
    batch: bool,
}

impl<N: Navigator + Clone> Engine<N> {
    fn write(
        &mut self,
        t_s: f64,
        est: Option<Estimate>,
        utc: Option<chrono::DateTime<chrono::Utc>>,
        at: Option<Instant>,
    ) {
        if t_s <= self.last_written_s {
            return;
        }
        self.last_written_s = t_s;
        let solution = Solution::of(
            est.as_ref(),
            self.fixes.max_age_s(),
            self.fixes.differential,
        );
        let sensors = est.is_some_and(|e| sensors_fused(&e.counters, &self.last_counters));
        if let Some(e) = &est {
            self.last_counters = e.counters;
        }
        let e = OutEpoch {
            t_s,
            utc,
            estimate: est,
            solution,
            alt_m: self.fixes.alt_m,
            sats: self.fixes.sats,
            sensors,
        };
        self.buf.clear();
        self.format.epoch(&e, &mut self.buf);
        let p = Packet {
            bytes: Arc::from(&self.buf[..]),
            arrived: at,
        };
        for o in &self.outputs {
            o.send(&p, self.batch);
        }
        self.report.epochs += 1;
        if !solution.has_position() {
            self.report.no_fix_epochs += 1;
        }
    }

    fn write_sample(&mut self, s: &Sample, at: Option<Instant>) {
        self.write(s.estimate.t_s, Some(s.estimate), s.utc, at);
    }

    fn record(&mut self, input: usize, r: Record, at: Instant) {
        let Some(t) = self.clock.map(input, r.t_s(), at) else {
            return;
        };
        let r = if t == r.t_s() { r } else { retimed(r, t) };
        if let Record::Fix(f) = &r {
            if f.kind.is_gnss_position() {
                self.fixes.observe(f);
            }
        }
        let mut finals = std::mem::take(&mut self.finals);
        finals.clear();
        self.dr.push_sampled(&r, &mut |s| finals.push(*s));
        for s in &finals {
            self.write_sample(s, Some(at));
        }
        self.finals = finals;
        let mut pending = std::mem::take(&mut self.pending);
        pending.clear();
        pending.extend(
            self.dr
                .pending_samples()
                .filter(|s| s.estimate.t_s > self.last_written_s)
                .copied(),
        );
        for s in &pending {
            self.write_sample(s, Some(at));
        }
        self.pending = pending;
        if matches!(r, Record::Truth(_)) || !t.is_finite() {
            return;
        }
        // The latest grid time this record reaches.
        let Some(g) = self
            .grid
            .at_or_after(t)
            .map(|g| if g > t { self.grid_before(g) } else { g })
        else {
            return;
        };
        if g > self.last_written_s && g.is_finite() {
            let est = if g == t { self.dr.estimate(g) } else { None };
            let utc = self.dr.utc_at(g);
            self.write(g, est, utc, Some(at));
        }
    }

    /// The grid time before `g` (a grid time).
    fn grid_before(&self, g: f64) -> f64 {
        self.grid
            .at_or_after(g - 1.5 * self.grid.every_s())
            .unwrap_or(f64::NAN)
    }

    /// Epochs the stream's clock has passed without an input reaching them.
    fn tick(&mut self, now: Instant) {
        let Some(now_s) = self.clock.silent_now(now) else {
            return;
        };
        if !self.last_written_s.is_finite() {
            return;
        }
        let margin = margin_s(self.grid.every_s());
        for _ in 0..100 {
            let Some(g) = self.grid.after(self.last_written_s) else {
                return;
            };
            if g + margin > now_s || g < self.dr.last_t_s() {
                return;
            }
            let est = self.dr.estimate(g);
            let utc = self.dr.utc_at(g);
            self.write(g, est, utc, None);
            self.report.clock_epochs += 1;
        }
    }

    /// How long until the clock makes the next epoch due (at most 100 ms).
    fn wait(&self, now: Instant) -> Duration {
        let cap = Duration::from_millis(100);
        let (Some(now_s), Some(g)) = (
            self.clock.silent_now(now),
            self.grid.after(self.last_written_s),
        ) else {
            return cap;
        };
        let rate = self.clock.rate();
        if rate <= 0.0 {
            return cap;
        }
        let left = (g + margin_s(self.grid.every_s()) - now_s) / rate;
        if !left.is_finite() || left <= 0.0 {
            return Duration::from_millis(1);
        }
        Duration::from_secs_f64(left).clamp(Duration::from_millis(1), cap)
    }
}

/// Runs `live` until every input has ended or `stop` is set, then flushes: the epochs still
/// due are written, the outputs given `CLOSE_WAIT` to write what they hold. `report` is
/// called every `stats_every` with the counters so far.
///
/// # Errors
/// [`LiveError`] when an input or output cannot be opened at the start; nothing later ends
/// the run (sources reconnect, outputs count their failures).
pub fn run<N: Navigator + Clone>(
    cfg: &LiveConfig,
    dr: DeadReckoner<N, Grid>,
    grid: Grid,
    format: Box<dyn EpochFormat>,
    stop: &AtomicBool,
    report: &mut dyn FnMut(&Report),
) -> Result<Report, LiveError> {
    let started = Instant::now();
    let latency = Arc::new(Latency::default());
    let header: Option<Arc<[u8]>> = format.header().map(Arc::from);
    let mut outputs = Vec::new();
    for o in &cfg.outputs {
        let out = Output::open(o, header.clone(), latency.clone(), OUTPUT_QUEUE)
            .map_err(|e| LiveError::Output(o.to_string(), e))?;
        outputs.push(out);
    }
    let (tx, rx) = sync_channel::<Msg>(INPUT_QUEUE);
    let input_stop = Arc::new(AtomicBool::new(false));
    let mut shared: Vec<Arc<InputShared>> = Vec::new();
    for (i, spec) in cfg.inputs.iter().enumerate() {
        let sh = super::input::spawn(i, spec, &cfg.read, cfg.pace, tx.clone(), input_stop.clone())
            .map_err(|e| LiveError::Input(spec.to_string(), e))?;
        shared.push(sh);
    }
    drop(tx);
    let rates: Vec<f64> = cfg
        .inputs
        .iter()
        .map(|s| if s.is_file() { cfg.pace } else { 1.0 })
        .collect();
    let mut inputs: Vec<InputReport> = cfg
        .inputs
        .iter()
        .map(|s| InputReport {
            spec: s.to_string(),
            ..InputReport::default()
        })
        .collect();
    let mut eng = Engine {
        dr,
        grid,
        clock: StreamClock::new(&rates, cfg.align),
        format,
        outputs,
        fixes: FixInfo::default(),
        last_written_s: f64::NEG_INFINITY,
        last_counters: Counters::default(),
        finals: Vec::new(),
        pending: Vec::new(),
        buf: Vec::with_capacity(1024),
        report: Report::default(),
        batch: cfg.pace <= 0.0 && cfg.inputs.iter().all(InSpec::is_file),
    };
    let snapshot = |eng: &Engine<N>, inputs: &[InputReport]| -> Report {
        let mut r = eng.report.clone();
        r.inputs = inputs
            .iter()
            .zip(&shared)
            .map(|(i, sh)| {
                let mut i = i.clone();
                if let Ok(s) = sh.stats.lock() {
                    i.stats = s.clone();
                }
                i.connects = sh.source.connects.load(Ordering::Relaxed);
                i.drops = sh.source.drops.load(Ordering::Relaxed);
                i.gpsd_json = sh.source.gpsd_json.load(Ordering::Relaxed);
                i
            })
            .collect();
        r.outputs = eng.outputs.iter().map(Output::report).collect();
        r.dr = eng.dr.stats();
        r.unaligned = eng.clock.unaligned;
        r.latency = latency.summary();
        r.uptime_s = started.elapsed().as_secs_f64();
        r
    };
    let mut next_stats = cfg.stats_every.map(|d| started + d);
    loop {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        let now = Instant::now();
        let mut wait = eng.wait(now);
        if let Some(t) = next_stats {
            wait = wait.min(t.saturating_duration_since(now));
        }
        match rx.recv_timeout(wait) {
            Ok(Msg::Records { input, recs, at }) => {
                if let Some(i) = inputs.get_mut(input) {
                    i.records = i.records.saturating_add(recs.len() as u64);
                }
                for r in recs {
                    eng.record(input, r, at);
                }
            }
            Ok(Msg::Format { input, format }) => {
                let kind = if format == Format::Log {
                    ClockKind::Logger
                } else {
                    ClockKind::Utc
                };
                eng.clock.set_kind(input, kind);
                if let Some(i) = inputs.get_mut(input) {
                    i.format = Some(format);
                }
            }
            Ok(Msg::Ended { input, error }) => {
                if let Some(i) = inputs.get_mut(input) {
                    i.error = error;
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        let now = Instant::now();
        eng.tick(now);
        if let (Some(t), Some(every)) = (next_stats, cfg.stats_every) {
            if now >= t {
                report(&snapshot(&eng, &inputs));
                next_stats = Some(t + every);
            }
        }
    }
    input_stop.store(true, Ordering::SeqCst);
    // Every estimate due up to the last record, then the outputs closed.
    let mut finals = Vec::new();
    eng.dr.finish(&mut |s| finals.push(*s));
    for s in &finals {
        eng.write_sample(s, None);
    }
    let mut r = snapshot(&eng, &inputs);
    let deadline = Instant::now() + CLOSE_WAIT;
    r.outputs = std::mem::take(&mut eng.outputs)
        .into_iter()
        .map(|o| o.close(deadline))
        .collect();
    r.latency = latency.summary();
    Ok(r)
}
