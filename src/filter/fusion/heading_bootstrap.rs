//! The heading bootstrap: where the heading comes from when nothing holds it (no course, no
//! compass yet, or a heading that the positions contradict), and where the compass's heading
//! bias comes from before it is known.
//!
//! - A course over ground starts the heading outright.
//! - While the heading is unknown, the fixes make a [`Track`](super::track::Track); once its
//!   chord is long enough for the fixes' sigmas, the heading starts from its direction.
//! - A heading that the direction of a track contradicts (beyond 3 sigma of both) is replaced,
//!   and what the filter learned through it goes back to the priors.
//! - The heading bias starts from the circular mean of (course − compass) over pairs taken
//!   while the vehicle drives steadily.

use super::acquisition::INIT_YAW_RATE_SIGMA_RAD_S;
use super::disagreement::ResetReason;
use super::step::Core;
use super::track::{TrackHeading, TrackPoint};
use super::{Fusion, sq};
use crate::angle::wrap_rad_pi;
use crate::filter::FusionSettings;
use crate::filter::ekf::reset::{flip_speed, reset_position, set_heading};
use crate::filter::ekf::state::{self, A, BG, K, PSI, SG, State, V, W};
use crate::gnss::GnssFix;
use crate::math::{atan2, hypot, sin_cos, sqrt};
use core::f64::consts::PI;

/// A compass reading is paired with a course for the bias start when this close in time, s.
const PAIR_WINDOW_S: f64 = 0.5;
/// Course/compass pairs for the bias start are taken below this horizontal acceleration, m/s².
const STEADY_ACCEL_MPS2: f64 = 0.5;
/// A heading from the track this far from the filter's means the heading was wrong (and what
/// the filter learned through it is suspect), rad (45°).
const WRONG_HEADING_RAD: f64 = PI / 4.0;
/// Longest gap between fixes of a track for the heading, s.
const TRACK_MAX_GAP_S: f64 = 5.0;

/// The last compass reading, for pairing with a course.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct CompassSample {
    pub(super) t_s: f64,
    pub(super) heading_rad: f64,
}

/// Circular mean of angle samples (radians), for the heading bias start.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct CircularMean {
    sin_sum: f64,
    cos_sum: f64,
    /// Samples taken.
    pub count: u32,
}

impl CircularMean {
    /// Adds a sample.
    pub(super) fn add(&mut self, rad: f64) {
        let (s, c) = sin_cos(rad);
        self.sin_sum += s;
        self.cos_sum += c;
        self.count = self.count.saturating_add(1);
    }

    /// The mean direction and the mean resultant length `R̄ ∈ [0, 1]` (1: all equal).
    pub(super) fn mean(&self) -> Option<(f64, f64)> {
        if self.count == 0 {
            return None;
        }
        let n = self.count as f64;
        let r = hypot(self.sin_sum, self.cos_sum) / n;
        (r > 1e-9).then(|| (atan2(self.sin_sum, self.cos_sum), r))
    }
}

impl Fusion {
    /// Starts the heading from a course `c` (rad) with variance `var`: the direction of
    /// travel, reversed when a speed sensor says the speed is negative. Without one the sign
    /// of the speed is not observed (a negative speed only means the position updates pulled
    /// it there while the heading was unknown): the vehicle drives forward.
    pub(super) fn heading_from_course(&mut self, core: &mut Core, c: f64, var: f64) {
        if core.state.x[V] < 0.0 && !self.speed_sensor_recent(core.state.t_s) {
            flip_speed(&mut core.state);
        }
        let backwards = core.state.x[V] < 0.0;
        set_heading(
            &mut core.state,
            if backwards { wrap_rad_pi(c + PI) } else { c },
            var,
        );
        core.break_chain();
        self.heading_known = true;
        self.course_conflicts = 0;
    }

    /// While the heading is unknown (no course, no compass), the fixes make a track, whether
    /// the filter accepted them or not (a filter driving the wrong way gates them); once it is
    /// long enough for their sigmas the heading starts from its direction. `rejected`: the
    /// fix was not fused (its distance from the prediction, m); then the position is reset to
    /// it as well, the fix counts as accepted and this returns true.
    pub(super) fn heading_from_unknown(
        &mut self,
        core: &mut Core,
        fix: &GnssFix,
        (e, n, sigma): (f64, f64, f64),
        rejected: Option<f64>,
    ) -> bool {
        if self.heading_known {
            self.track.clear();
            return false;
        }
        self.track.extend(
            TrackPoint {
                t_s: fix.t_s,
                e_m: e,
                n_m: n,
                sigma_m: sigma,
                psi_rad: core.state.x[PSI],
            },
            TRACK_MAX_GAP_S,
        );
        let Some(h) = self.track.heading() else {
            return false;
        };
        self.track.clear();
        self.heading_from_track(core, &h, fix.t_s, rejected.is_some());
        let Some(dist) = rejected else {
            return false;
        };
        reset_position(&mut core.state, e, n, sigma * sigma);
        core.break_chain();
        self.log_reset(fix.t_s, ResetReason::PersistentDisagreement, dist);
        self.fix_taken(core, fix);
        true
    }

    /// Takes the heading from the direction of travel `h` of a track of fixes when the
    /// heading is unknown or contradicts it (beyond 3 sigma of both). Returns whether it did.
    /// Without a speed sensor the vehicle is taken to drive forward, unless a compass holds
    /// the heading and the track runs opposite to it: then it reverses.
    pub(super) fn heading_from_track(
        &mut self,
        core: &mut Core,
        h: &TrackHeading,
        t_s: f64,
        log: bool,
    ) -> bool {
        let st = &mut core.state;
        let travel = if st.x[V] < 0.0 {
            wrap_rad_pi(st.x[PSI] + PI)
        } else {
            st.x[PSI]
        };
        let diff = wrap_rad_pi(h.travel_rad - travel);
        let sigma_psi = sqrt(st.p[(PSI, PSI)].max(0.0));
        if self.heading_known && diff.abs() <= 3.0 * hypot(h.sigma_rad, sigma_psi) {
            return false;
        }
        let speed_sensor = self.speed_sensor_recent(t_s);
        let compass =
            self.heading_known && self.bias_known && Self::recent(self.last_heading_t_s, t_s);
        if compass && !speed_sensor && diff.abs() > 0.75 * PI {
            flip_speed(st);
        } else {
            if !speed_sensor && st.x[V] < 0.0 {
                flip_speed(st);
            }
            let psi = if st.x[V] < 0.0 {
                h.travel_rad + PI
            } else {
                h.travel_rad
            };
            let forward = st.x[V] >= 0.0;
            set_heading(st, psi, sq(h.sigma_rad));
            if !self.heading_known || diff.abs() > WRONG_HEADING_RAD {
                // What the positions taught the filter through a heading that was unknown or
                // wrong (speed, speed scale, gyro bias and scale) is suspect: back to the
                // priors, the speed from the sensor (or the track).
                let (v, v_sigma) = match self.last_speed_mps.filter(|_| speed_sensor) {
                    Some(m) => (
                        m,
                        self.settings.speed_sigma_mps
                            + m.abs() * self.settings.init_speed_scale_sigma,
                    ),
                    None => (
                        if forward { h.speed_mps } else { -h.speed_mps },
                        self.settings.gnss_speed_sigma_mps.max(0.2 * h.speed_mps),
                    ),
                };
                restart_motion(st, v, v_sigma, &self.settings);
            } else if !speed_sensor && st.x[V].abs() < 0.5 * h.speed_mps {
                // Speed unknown (nothing measured it): the track's.
                st.x[V] = if forward { h.speed_mps } else { -h.speed_mps };
            }
        }
        core.break_chain();
        self.heading_known = true;
        self.course_conflicts = 0;
        if log {
            self.log_reset(t_s, ResetReason::HeadingFromTrack, 0.0);
        }
        true
    }

    /// Heading bias start while it is unknown: the circular mean of (course − compass) over
    /// pairs of a course `c` (rad) at `t_s` and a compass reading within [`PAIR_WINDOW_S`],
    /// taken while the vehicle drives steadily; once there are `heading_bias_init_pairs` of
    /// them the bias starts from their mean.
    pub(super) fn bias_start(&mut self, core: &mut Core, t_s: f64, c: f64) {
        if self.bias_known {
            return;
        }
        let steady =
            self.horizontal_accel_mps2(core) < STEADY_ACCEL_MPS2 && core.state.x[W].abs() < 0.05;
        let Some(cs) = self
            .last_compass
            .filter(|cs| steady && (t_s - cs.t_s).abs() <= PAIR_WINDOW_S)
        else {
            return;
        };
        // Without a speed sensor the bias is learned driving forward (the speed's sign is
        // not observed: a reversed state must not teach the compass a bias of 180°).
        let reversing = core.state.x[V] < 0.0 && self.speed_sensor_recent(t_s);
        let along = if reversing { c + PI } else { c };
        self.bias_mean.add(wrap_rad_pi(along - cs.heading_rad));
        if self.bias_mean.count < self.settings.heading_bias_init_pairs {
            return;
        }
        if let Some((mean, _r)) = self.bias_mean.mean() {
            let d2r = PI / 180.0;
            let st = &mut core.state;
            for i in 0..state::N {
                st.p[(A, i)] = 0.0;
                st.p[(i, A)] = 0.0;
            }
            st.x[A] = mean;
            st.p[(A, A)] = sq(self.settings.init_heading_bias_sigma_deg * d2r);
            core.break_chain();
            self.bias_known = true;
        }
    }
}

/// The motion states back to their priors after a heading that was wrong: speed `v` with
/// sigma `v_sigma`, turn rate, speed scale, gyro bias and scale, with no correlations.
fn restart_motion(st: &mut State, v: f64, v_sigma: f64, s: &FusionSettings) {
    for r in [V, W, K, BG, SG] {
        for i in 0..state::N {
            st.p[(r, i)] = 0.0;
            st.p[(i, r)] = 0.0;
        }
    }
    st.x[V] = v;
    st.p[(V, V)] = sq(v_sigma);
    st.x[W] = 0.0;
    st.p[(W, W)] = sq(INIT_YAW_RATE_SIGMA_RAD_S);
    st.x[K] = 1.0;
    st.p[(K, K)] = sq(s.init_speed_scale_sigma);
    st.x[BG] = 0.0;
    st.p[(BG, BG)] = sq(s.init_gyro_bias_sigma_rad_s);
    st.x[SG] = 0.0;
    st.p[(SG, SG)] = sq(s.init_gyro_scale_sigma);
}
