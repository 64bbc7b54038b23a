//! What the fusion filter gives a smoother that records its run: the epochs of the
//! fixed-interval smoother ([`SmoothingEpoch`]), and the estimate a smoothed state makes.
//! The backward pass itself is [`Smoother`](crate::filter::smoother::Smoother) (std).

use super::step::Core;
use super::{Fusion, Source};
use crate::filter::Estimate;
use crate::filter::ekf::cross::{Cross, SmoothingEpoch};
use crate::filter::ekf::radius95::radius95_m;
use crate::filter::ekf::state::{E, NO, State};

fn sq(x: f64) -> f64 {
    x * x
}

impl Fusion {
    /// From now on, carries what a smoother needs through every prediction and update (the
    /// cross-covariance to the last epoch, `Cross`). Costs a 13×13 product per prediction
    /// step and per update; the estimates do not change.
    pub fn track_for_smoothing(&mut self) {
        self.smoothing = true;
        if let Some(core) = &mut self.core {
            core.cross.get_or_insert_with(|| {
                let mut c = Cross::start(&core.state);
                c.break_chain();
                c
            });
        }
    }

    /// Whether the run is tracked for a smoother.
    pub fn is_tracked_for_smoothing(&self) -> bool {
        self.smoothing
    }

    /// Closes a smoother's epoch for the output time `t_s`: the filter's state at its own
    /// latest time, the previous epoch's state given everything since, their
    /// cross-covariance, and the state predicted to `t_s` as the estimate at `t_s` sees it.
    /// The next epoch starts here. `None` before initialisation, past the horizon, or
    /// without [`track_for_smoothing`](Self::track_for_smoothing).
    ///
    /// Exact only while the filter goes forward: an input fused again after a rollback (a
    /// record in the reorder window) would leave the epochs already closed behind. A
    /// smoothed replay sorts its records before the filter sees them.
    pub fn smoothing_epoch(&mut self, t_s: f64) -> Option<SmoothingEpoch> {
        if self.core.as_ref().is_some_and(|c| !c.lone.is_empty()) {
            // The epoch is the state with every single sample so far (their steps).
            self.step(None, t_s, Source::Speed);
        }
        let at: Core = self.core_at(t_s)?;
        let gnss_alone = self.gnss_alone(t_s);
        let core = self.core.as_mut()?;
        if gnss_alone
            && core.batch.is_empty()
            && core.lone.is_empty()
            && at.state.t_s > core.state.t_s
        {
            // GNSS alone: no input arrives inside an outage, so every output there would be a
            // prediction of one epoch, with none of the process noise since on the chain (the
            // backward pass could move them only by that epoch's correction). The filter goes
            // on to the output time instead, and each output is an epoch of its own.
            *core = at;
            let now = core.state;
            return Some(core.cross.as_mut()?.close(&now, &now));
        }
        let cross = core.cross.as_mut()?;
        Some(cross.close(&core.state, &at.state))
    }

    /// The estimate of a smoothed state `st` at the time of the forward estimate `forward`,
    /// which the forward state `forward_state` gave: the position, heading, speed, sigmas and
    /// radius of `st` (with what the forward estimate added to its own covariance then: the
    /// fixes' latency, the reach without a heading); the mode, the time and distance since the
    /// last fix and the counters as the forward pass saw them.
    pub fn estimate_from_state(
        &self,
        st: &State,
        forward_state: &State,
        forward: &Estimate,
    ) -> Option<Estimate> {
        let latency_var = (sq(forward.sigma_e_m) - forward_state.p[(E, E)]).max(0.0);
        let p = &forward_state.p;
        let own_r95 = radius95_m(
            p[(E, E)] + latency_var,
            p[(E, NO)],
            p[(NO, NO)] + latency_var,
        );
        // The forward radius was widened to the distance driven: the heading was unknown.
        let heading_known = forward.radius95_m <= own_r95 * (1.0 + 1e-9) + 1e-9;
        let mut est = self.describe(st, latency_var, heading_known, forward.dist_since_fix_m)?;
        est.t_s = forward.t_s;
        est.mode = forward.mode;
        est.since_fix_s = forward.since_fix_s;
        est.counters = forward.counters;
        Some(est)
    }
}
