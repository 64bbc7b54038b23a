//! Disagreement and the resets it ends in: GNSS positions that disagree with the estimate,
//! consistently, for `reset_after_s` move the position to them (and the heading, when the
//! direction they moved in contradicts it); a course that contradicts the heading for several
//! fixes in a row replaces it. Every reset is logged.

use super::step::Core;
use super::track::TrackPoint;
use super::{Fusion, Rejection};
use crate::filter::ekf::reset::{flip_speed, reset_position, set_heading};
use crate::filter::ekf::state::{PSI, State, V};
use crate::filter::ekf::update_gnss;
use crate::gnss::GnssFix;
use crate::math::{hypot, sqrt};
use core::f64::consts::PI;

/// Consecutive course rejections that end in a heading reset.
const COURSE_CONFLICTS_FOR_RESET: u32 = 3;
/// Reset events kept.
const EVENT_LOG: usize = 8;

/// Why the filter reset its position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetReason {
    /// GNSS disagreed with the estimate, consistently, for `reset_after_s`.
    PersistentDisagreement,
    /// GNSS course disagreed with the heading for several fixes in a row; the heading (or the
    /// direction of travel) was taken from the course.
    CourseDisagreement,
    /// The state stopped being finite or positive definite (defence in depth).
    Numerical,
    /// GNSS positions that disagreed persistently (or a heading that was unknown) moved in a
    /// direction the heading contradicted: the heading (and, without a speed sensor, the
    /// direction of travel) was taken from their displacement. `jump_m` is 0 (a position reset
    /// logged beside it carries the jump).
    HeadingFromTrack,
}

/// One logged reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResetEvent {
    /// Time, s.
    pub t_s: f64,
    /// Why.
    pub reason: ResetReason,
    /// How far the position jumped, m.
    pub jump_m: f64,
}

/// The last [`EVENT_LOG`] resets, and how many there have been in all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ResetLog {
    events: [Option<ResetEvent>; EVENT_LOG],
    count: u64,
}

impl Default for ResetLog {
    fn default() -> Self {
        Self {
            events: [None; EVENT_LOG],
            count: 0,
        }
    }
}

impl ResetLog {
    /// The last resets, oldest first, and how many there have been in all.
    pub(super) fn iter(&self) -> (impl Iterator<Item = ResetEvent> + '_, u64) {
        let n = self.count;
        let start = n.saturating_sub(EVENT_LOG as u64);
        (
            (start..n).filter_map(move |i| self.events[(i % EVENT_LOG as u64) as usize]),
            n,
        )
    }

    fn push(&mut self, event: ResetEvent) {
        let slot = (self.count % EVENT_LOG as u64) as usize;
        self.events[slot] = Some(event);
        self.count = self.count.saturating_add(1);
    }
}

impl Fusion {
    /// Logs a reset and counts it.
    pub(super) fn log_reset(&mut self, t_s: f64, reason: ResetReason, jump_m: f64) {
        self.reset_log.push(ResetEvent {
            t_s,
            reason,
            jump_m,
        });
        self.counters.resets = self.counters.resets.saturating_add(1);
    }

    /// A fix at `(e, n)` with per-axis sigma `sigma` that was rejected for `r`, `(off_e,
    /// off_n)` off the prediction, joins the chain of rejected fixes. Persistent,
    /// self-consistent disagreement ends in a reset to the fix (the fix is then taken);
    /// anything short of that leaves the rejection standing.
    pub(super) fn disagreement(
        &mut self,
        core: &mut Core,
        fix: &GnssFix,
        (e, n, sigma): (f64, f64, f64),
        (off_e, off_n): (f64, f64),
        r: Rejection,
    ) -> Result<(), Rejection> {
        let drift = dr_drift_mps(&core.state);
        let len = self
            .disagree
            .offer(fix.t_s, off_e, off_n, sigma, drift, 3.0);
        let point = TrackPoint {
            t_s: fix.t_s,
            e_m: e,
            n_m: n,
            sigma_m: sigma,
            psi_rad: core.state.x[PSI],
        };
        if len == 1 {
            self.disagree_track.start(point);
        } else {
            self.disagree_track.extend(point, f64::INFINITY);
        }
        if self.disagree.duration_s() >= self.settings.reset_after_s {
            // A smoother's epochs before the reset still learn where this fix puts the
            // vehicle, before the chain breaks.
            core.absorb(&update_gnss::position(
                &core.state.x,
                e,
                n,
                sigma * sigma,
                self.settings.gnss_latency_s,
            ));
            // The fixes that disagreed moved in some direction: when the heading is
            // unknown, or contradicts it, the heading was wrong, not (only) the
            // position.
            if let Some(h) = self.disagree_track.heading() {
                self.heading_from_track(core, &h, fix.t_s, true);
            }
            reset_position(&mut core.state, e, n, sigma * sigma);
            core.break_chain();
            let dist = hypot(off_e, off_n);
            self.log_reset(fix.t_s, ResetReason::PersistentDisagreement, dist);
            self.track.clear();
            self.fix_taken(core, fix);
            return Ok(());
        }
        Err(r)
    }

    /// The verdict on a fix's course `(course_rad, var)`: accepted, or rejected (`opposite`:
    /// about opposite the heading). After [`COURSE_CONFLICTS_FOR_RESET`] rejections in a row
    /// the heading (or the direction of travel) is taken from the course.
    pub(super) fn course_verdict(
        &mut self,
        core: &mut Core,
        t_s: f64,
        accepted: bool,
        opposite: bool,
        (c, var): (f64, f64),
    ) {
        if accepted {
            self.course_conflicts = 0;
        } else {
            self.course_conflicts = self.course_conflicts.saturating_add(1);
        }
        if self.course_conflicts >= COURSE_CONFLICTS_FOR_RESET {
            // Course has disagreed with the heading for several fixes in a row: never
            // reject forever. Opposite with a heading sensor and no speed sensor: the
            // vehicle reverses. Otherwise the heading is wrong: take it from the course
            // (adjusted for the sign of a measured speed).
            let heading_sensor =
                Self::recent(self.last_gyro_t_s, t_s) || Self::recent(self.last_heading_t_s, t_s);
            let speed_sensor = self.speed_sensor_recent(t_s);
            if opposite && heading_sensor && !speed_sensor {
                flip_speed(&mut core.state);
            } else {
                if !speed_sensor && core.state.x[V] < 0.0 {
                    flip_speed(&mut core.state);
                }
                let psi = if core.state.x[V] < 0.0 { c + PI } else { c };
                set_heading(&mut core.state, psi, var);
            }
            core.break_chain();
            self.log_reset(t_s, ResetReason::CourseDisagreement, 0.0);
            self.course_conflicts = 0;
        }
    }
}

/// How fast the offset between GNSS and the dead-reckoned track may change, m/s: cross-track
/// from the heading uncertainty, along-track from the speed uncertainty (3 sigma), plus slack.
pub(super) fn dr_drift_mps(st: &State) -> f64 {
    let v = st.x[V].abs();
    let sigma_psi = sqrt(st.p[(PSI, PSI)].max(0.0)).min(PI);
    let sigma_v = sqrt(st.p[(V, V)].max(0.0));
    0.5 + 0.02 * v + 3.0 * (v * sigma_psi + sigma_v)
}
