//! Replaying a log: records in, estimates on a time grid out: an iterator adapter over
//! [`DeadReckoner`], nothing more.
//!
//! An estimate is taken every `every_s` seconds of log time, during outages too, from the
//! state once every record up to that time has been fused (the reorder window included), and
//! nothing later. Past the navigator's dead-reckoning horizon no estimate is given, so a gap
//! of any length costs nothing.
//!
//! Records are read [`READ_AHEAD`] at a time and then fused: alternating between the reader
//! and the dead reckoner at every record keeps neither's code in the instruction cache (a
//! replay misses it about 25 times as often as reading alone), and the batches make a
//! one-hour replay about 8 % faster. The estimates are the same, in the same order; only the
//! source runs ahead of them. A live source that must not be waited on takes
//! [`Replay::with_read_ahead`] and 1.
//!
//! [`ReplayPlan`] picks what a replay runs, as `deadreckon replay` and the Python binding do:
//! a navigator's forward pass ([`Replay`]) or the smoother over the fusion filter's run
//! ([`SmoothedReplay`]), both [`Estimates`] on one grid.

use crate::filter::{AnyNavigator, Fusion, FusionSettings, Method, Navigator, SettingsError};
use crate::pipeline::{
    DeadReckoner, DeadReckonerError, DeadReckonerStats, Grid, Pipeline, PipelineConfig, Sample,
};
use crate::sample::Record;
use crate::smoothing::SmoothedReplay;
use std::collections::VecDeque;

/// Estimates on a grid from a stream of records.
///
/// ```
/// use deadreckon::filter::{AnyNavigator, FusionSettings, Method};
/// use deadreckon::pipeline::{DeadReckoner, Grid, PipelineConfig};
/// use deadreckon::replay::Replay;
/// use deadreckon::gnss::GnssFix;
/// use deadreckon::sample::Record;
///
/// let nav: AnyNavigator = Method::Fusion.navigator(&FusionSettings::default())?;
/// let grid = Grid::new(1.0)?;
/// let dr = DeadReckoner::with_schedule(PipelineConfig::default(), nav, grid)?;
/// let records = (0..20).map(|i| {
///     let t = f64::from(i);
///     Ok::<_, std::convert::Infallible>(Record::Fix(GnssFix::new(t, 48.137 + 9e-5 * t, 11.575)))
/// });
/// let samples: Vec<_> = Replay::new(records, dr).collect::<Result<_, _>>()?;
/// assert!(samples.len() >= 17);
/// assert!(samples.windows(2).all(|w| w[1].estimate.t_s - w[0].estimate.t_s == 1.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Replay<I: Iterator, N> {
    records: I,
    dr: DeadReckoner<N, Grid>,
    ready: VecDeque<Sample>,
    /// Records read and not yet fused (empty between calls of `next`).
    ahead: Vec<Record>,
    read_ahead: usize,
    /// The source's error, handed on after the estimates of the records before it.
    failed: Option<I::Item>,
    done: bool,
}

/// Records read before they are fused, by default (about 35 kB of records).
pub const READ_AHEAD: usize = 256;

impl<I: Iterator, N> Replay<I, N> {
    /// A replay of `records` through `dr`, reading [`READ_AHEAD`] records at a time.
    pub fn new(records: I, dr: DeadReckoner<N, Grid>) -> Self {
        Self::with_read_ahead(records, dr, READ_AHEAD)
    }

    /// A replay that reads `read_ahead` records (at least 1) before fusing them: 1 for a live
    /// source, whose next record may take a while.
    pub fn with_read_ahead(records: I, dr: DeadReckoner<N, Grid>, read_ahead: usize) -> Self {
        let read_ahead = read_ahead.max(1);
        Self {
            records,
            dr,
            ready: VecDeque::new(),
            ahead: Vec::with_capacity(read_ahead),
            read_ahead,
            failed: None,
            done: false,
        }
    }

    /// The dead reckoner (its counters, what it learned, its navigator).
    pub fn dead_reckoner(&self) -> &DeadReckoner<N, Grid> {
        &self.dr
    }

    /// The record source (a reader's counters; between calls of `next`, every record it has
    /// given has been fused).
    pub fn records(&self) -> &I {
        &self.records
    }

    /// The source and the dead reckoner.
    pub fn into_parts(self) -> (I, DeadReckoner<N, Grid>) {
        (self.records, self.dr)
    }
}

impl<I, N, E> Iterator for Replay<I, N>
where
    I: Iterator<Item = Result<Record, E>>,
    N: Navigator + Clone,
{
    type Item = Result<Sample, E>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(s) = self.ready.pop_front() {
                return Some(Ok(s));
            }
            if let Some(Err(e)) = self.failed.take() {
                return Some(Err(e));
            }
            if self.done {
                return None;
            }
            while self.ahead.len() < self.read_ahead {
                match self.records.next() {
                    Some(Ok(r)) => self.ahead.push(r),
                    Some(Err(e)) => {
                        self.failed = Some(Err(e));
                        self.done = true;
                        break;
                    }
                    None => {
                        self.done = true;
                        break;
                    }
                }
            }
            let ready = &mut self.ready;
            for r in &self.ahead {
                self.dr.push_sampled(r, &mut |s| ready.push_back(*s));
            }
            self.ahead.clear();
            if self.done && self.failed.is_none() {
                self.dr.finish(&mut |s| ready.push_back(*s));
            }
        }
    }
}

/// What a replay runs: the navigator of `method` over the records, or (`smooth`) the smoother
/// over the fusion filter's run, with estimates on `grid`.
#[derive(Debug, Clone)]
pub struct ReplayPlan {
    config: PipelineConfig,
    settings: FusionSettings,
    method: Method,
    grid: Grid,
    smooth: bool,
}

/// Why a [`ReplayPlan`] cannot be made or started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanError {
    /// Smoothing asked of a method other than [`Method::Fusion`] (the smoother runs over the
    /// fusion filter).
    SmoothNeedsFusion(Method),
    /// The fusion settings are invalid.
    Settings(SettingsError),
    /// The dead reckoner could not be built (the pipeline configuration).
    DeadReckoner(DeadReckonerError),
}

impl core::fmt::Display for PlanError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PlanError::SmoothNeedsFusion(m) => {
                write!(f, "smoothing needs the fusion filter's run, not {m}")
            }
            PlanError::Settings(e) => write!(f, "{e}"),
            PlanError::DeadReckoner(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PlanError {}

impl ReplayPlan {
    /// A plan.
    ///
    /// # Errors
    /// [`PlanError::SmoothNeedsFusion`] for `smooth` with a method other than fusion.
    pub fn new(
        config: PipelineConfig,
        settings: FusionSettings,
        method: Method,
        grid: Grid,
        smooth: bool,
    ) -> Result<Self, PlanError> {
        if smooth && method != Method::Fusion {
            return Err(PlanError::SmoothNeedsFusion(method));
        }
        Ok(Self {
            config,
            settings,
            method,
            grid,
            smooth,
        })
    }

    /// The fusion settings.
    pub fn settings(&self) -> &FusionSettings {
        &self.settings
    }

    /// Starts the replay of `records`; `read_ahead`: records read before they are fused
    /// (the forward replay, see [`Replay::with_read_ahead`]).
    ///
    /// # Errors
    /// [`PlanError::Settings`] and [`PlanError::DeadReckoner`].
    pub fn start<I: Iterator>(
        self,
        records: I,
        read_ahead: usize,
    ) -> Result<Estimates<I>, PlanError> {
        if self.smooth {
            let fusion = Fusion::new(self.settings).map_err(PlanError::Settings)?;
            let r = SmoothedReplay::new(records, self.config, fusion, self.grid)
                .map_err(PlanError::DeadReckoner)?;
            return Ok(Estimates::Smoothed(r));
        }
        let nav = self
            .method
            .navigator(&self.settings)
            .map_err(PlanError::Settings)?;
        let dr = DeadReckoner::with_schedule(self.config, nav, self.grid)
            .map_err(PlanError::DeadReckoner)?;
        Ok(Estimates::Forward(Replay::with_read_ahead(
            records, dr, read_ahead,
        )))
    }
}

/// The estimates of a [`ReplayPlan`]: the forward replay or the smoothed one.
pub enum Estimates<I: Iterator> {
    /// A navigator's forward pass.
    Forward(Replay<I, AnyNavigator>),
    /// The smoother over the fusion filter's run.
    Smoothed(SmoothedReplay<I>),
}

impl<I: Iterator> Estimates<I> {
    /// The record source (a reader's counters).
    pub fn records(&self) -> &I {
        match self {
            Estimates::Forward(r) => r.records(),
            Estimates::Smoothed(r) => r.records(),
        }
    }

    /// The source, the dead reckoner's counters and the pipeline (its mounting) at the end.
    pub fn into_parts(self) -> (I, DeadReckonerStats, Pipeline) {
        match self {
            Estimates::Forward(r) => {
                let (i, dr) = r.into_parts();
                (i, dr.stats(), dr.pipeline().clone())
            }
            Estimates::Smoothed(r) => {
                let (i, dr) = r.into_parts();
                (i, dr.stats(), dr.pipeline().clone())
            }
        }
    }
}

impl<I, E> Iterator for Estimates<I>
where
    I: Iterator<Item = Result<Record, E>>,
{
    type Item = Result<Sample, E>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Estimates::Forward(r) => r.next(),
            Estimates::Smoothed(r) => r.next(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{AnyNavigator, FusionSettings, Method};
    use crate::gnss::GnssFix;
    use crate::pipeline::PipelineConfig;

    fn dead_reckoner() -> DeadReckoner<AnyNavigator, Grid> {
        let nav = Method::Fusion
            .navigator(&FusionSettings::default())
            .expect("defaults");
        let grid = Grid::new(0.5).expect("grid");
        DeadReckoner::with_schedule(PipelineConfig::default(), nav, grid).expect("defaults")
    }

    /// 60 s northwards: a fix at 5 Hz and a speed sample at 20 Hz, the fix arriving after the
    /// speed sample stamped 0.05 s after it (so some records are fused late); the source
    /// fails at record `fail_at`, if given.
    fn source(fail_at: Option<usize>) -> Vec<Result<Record, &'static str>> {
        let mut out = Vec::new();
        for i in 0..1200u32 {
            let t = f64::from(i) * 0.05;
            out.push(Ok(Record::Spd { t_s: t, mps: 10.0 }));
            if i % 4 == 3 {
                let tf = t - 0.05;
                let mut fix = GnssFix::new(tf, 48.137 + 9e-5 * tf, 11.575);
                fix.speed_mps = Some(10.0);
                fix.course_deg = Some(0.0);
                out.push(Ok(Record::Fix(fix)));
            }
        }
        if let Some(k) = fail_at {
            out.insert(k, Err("the source failed"));
        }
        out
    }

    #[test]
    fn reading_ahead_changes_nothing_but_when_the_source_is_read() {
        for fail_at in [None, Some(0), Some(7), Some(300), Some(1480)] {
            let run = |ahead: usize| {
                Replay::with_read_ahead(source(fail_at).into_iter(), dead_reckoner(), ahead)
                    .collect::<Vec<_>>()
            };
            let one = run(1);
            let errors = one.iter().filter(|s| s.is_err()).count();
            assert_eq!(errors, usize::from(fail_at.is_some()), "{fail_at:?}");
            if fail_at.is_some() {
                // The error comes last, after the estimates of every record before it.
                assert!(one.last().is_some_and(|s| s.is_err()), "{fail_at:?}");
            } else {
                assert!(one.len() >= 110, "{} estimates", one.len());
            }
            if fail_at.is_some_and(|k| k > 300) {
                assert!(one.len() > 20, "{fail_at:?}: {} items", one.len());
            }
            for ahead in [2, 7, READ_AHEAD, 5000] {
                assert_eq!(
                    run(ahead),
                    one,
                    "read ahead {ahead}, failing at {fail_at:?}"
                );
            }
        }
        // Some records were fused late, so the reorder path ran inside the batches too.
        let mut r = Replay::new(source(None).into_iter(), dead_reckoner());
        assert!(r.by_ref().all(|s| s.is_ok()));
        assert!(r.dead_reckoner().stats().order.reordered > 0);
    }

    #[test]
    fn a_plan_smooths_only_the_fusion_filter_and_runs_either_pass() {
        let grid = Grid::new(0.5).expect("grid");
        let plan = |method, smooth| {
            ReplayPlan::new(
                PipelineConfig::default(),
                FusionSettings::default(),
                method,
                grid,
                smooth,
            )
        };
        assert_eq!(
            plan(Method::Hold, true).err(),
            Some(PlanError::SmoothNeedsFusion(Method::Hold))
        );
        let forward: Vec<_> = plan(Method::Fusion, false)
            .expect("plan")
            .start(source(None).into_iter(), READ_AHEAD)
            .expect("start")
            .collect();
        let direct: Vec<_> = Replay::new(source(None).into_iter(), dead_reckoner()).collect();
        assert_eq!(forward, direct);
        let smoothed = plan(Method::Fusion, true)
            .expect("plan")
            .start(source(None).into_iter(), READ_AHEAD)
            .expect("start");
        assert!(matches!(smoothed, Estimates::Smoothed(_)));
        let smoothed: Vec<_> = smoothed.collect::<Result<_, _>>().expect("no source error");
        assert!(smoothed.len() >= 110, "{} estimates", smoothed.len());
        assert!(
            smoothed
                .iter()
                .all(|s| (s.estimate.t_s * 2.0).fract() == 0.0)
        );
        let bad = FusionSettings {
            gnss_latency_s: -1.0,
            ..FusionSettings::default()
        };
        let e = ReplayPlan::new(PipelineConfig::default(), bad, Method::Fusion, grid, false)
            .expect("plan")
            .start(source(None).into_iter(), 1)
            .err();
        assert!(matches!(e, Some(PlanError::Settings(_))), "{e:?}");
    }
}
