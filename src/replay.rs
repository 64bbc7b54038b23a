//! Replaying a log through a navigator: records in, estimates on a fixed time grid out.
//!
//! This is the streaming core behind `deadreckon replay` and the drift benchmark: the
//! [`Pipeline`] turns records into inputs, the navigator takes them one at a time, and an
//! estimate is taken every `every_s` seconds of log time — during outages too — from the
//! state as it stood before the next input. Nothing looks ahead.

use crate::filter::{Estimate, Navigator, Outcome};
use crate::log::{Record, Truth};
use crate::pipeline::{Item, Pipeline};

/// What [`Replay::push`] produced for one record.
#[derive(Debug, Default)]
pub struct Step {
    /// The navigator's outcome for the record's input, if it became one.
    pub outcome: Option<Outcome>,
    /// The truth record, if it was one.
    pub truth: Option<Truth>,
}

/// A navigator fed by a pipeline, sampled on a time grid.
pub struct Replay<N: Navigator + ?Sized> {
    pipeline: Pipeline,
    every_s: f64,
    next_t_s: Option<f64>,
    last_t_s: f64,
    nav: Box<N>,
}

impl<N: Navigator + ?Sized> Replay<N> {
    /// A replay emitting an estimate every `every_s` seconds (grid aligned to multiples of
    /// `every_s` on the log's clock). `every_s` must be positive and finite.
    pub fn new(pipeline: Pipeline, nav: Box<N>, every_s: f64) -> Self {
        Self {
            pipeline,
            every_s: if every_s.is_finite() && every_s > 0.0 {
                every_s
            } else {
                1.0
            },
            next_t_s: None,
            last_t_s: f64::NEG_INFINITY,
            nav,
        }
    }

    /// The pipeline (its counters and its UTC clock).
    pub fn pipeline(&self) -> &Pipeline {
        &self.pipeline
    }

    /// The navigator.
    pub fn navigator(&self) -> &N {
        &self.nav
    }

    fn emit_until(&mut self, t_s: f64, out: &mut impl FnMut(&Estimate)) {
        if let Some(mut t) = self.next_t_s {
            while t <= t_s {
                let Some(e) = self.nav.estimate(t) else {
                    // Beyond the navigator's horizon: nothing until the next input, so the
                    // rest of the grid up to `t_s` is skipped (a gap of any length costs
                    // one call).
                    t = (libm::floor(t_s / self.every_s) + 1.0) * self.every_s;
                    if t <= t_s {
                        t += self.every_s;
                    }
                    break;
                };
                out(&e);
                t += self.every_s;
            }
            self.next_t_s = Some(t);
        }
    }

    /// Takes one record: first emits the grid estimates due before it, then feeds it.
    pub fn push(&mut self, r: &Record, out: &mut impl FnMut(&Estimate)) -> Step {
        let t = r.t_s();
        if t.is_finite() && t > self.last_t_s {
            self.emit_until(t, out);
            self.last_t_s = t;
        }
        let mut step = Step::default();
        match self.pipeline.push(r) {
            Some(Item::Input(i)) => {
                step.outcome = Some(self.nav.push(&i));
                if self.next_t_s.is_none() && self.nav.estimate(i.t_s()).is_some() {
                    let t0 = i.t_s();
                    self.next_t_s = Some((t0 / self.every_s).ceil() * self.every_s);
                }
            }
            Some(Item::Truth(tr)) => step.truth = Some(tr),
            None => {}
        }
        step
    }

    /// Emits the grid estimates up to the last record's time.
    pub fn finish(&mut self, out: &mut impl FnMut(&Estimate)) {
        let t = self.last_t_s;
        if t.is_finite() {
            self.emit_until(t, out);
        }
    }
}
