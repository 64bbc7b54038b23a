//! Replaying a log: records in, estimates on a time grid out: an iterator adapter over
//! [`DeadReckoner`], nothing more.
//!
//! An estimate is taken every `every_s` seconds of log time, during outages too, from the
//! state once every record up to that time has been fused (the reorder window included), and
//! nothing later. Past the navigator's dead-reckoning horizon no estimate is given, so a gap
//! of any length costs nothing.

use crate::filter::Navigator;
use crate::pipeline::{DeadReckoner, Grid, Sample};
use crate::sample::Record;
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
pub struct Replay<I, N> {
    records: I,
    dr: DeadReckoner<N, Grid>,
    ready: VecDeque<Sample>,
    done: bool,
}

impl<I, N> Replay<I, N> {
    /// A replay of `records` through `dr`.
    pub fn new(records: I, dr: DeadReckoner<N, Grid>) -> Self {
        Self {
            records,
            dr,
            ready: VecDeque::new(),
            done: false,
        }
    }

    /// The dead reckoner (its counters, what it learned, its navigator).
    pub fn dead_reckoner(&self) -> &DeadReckoner<N, Grid> {
        &self.dr
    }

    /// The record source (a reader's counters).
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
            if self.done {
                return None;
            }
            let ready = &mut self.ready;
            let next = self.records.next();
            // Read by reference where the source left it, not moved out first.
            if let Some(Ok(r)) = &next {
                self.dr.push_sampled(r, &mut |s| ready.push_back(*s));
                continue;
            }
            self.done = true;
            match next {
                Some(Err(e)) => return Some(Err(e)),
                _ => self.dr.finish(&mut |s| ready.push_back(*s)),
            }
        }
    }
}
