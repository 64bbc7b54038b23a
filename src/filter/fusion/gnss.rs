//! The GNSS update policy once the filter runs: a fix's position is screened (physically
//! impossible motion, reacquisition after an outage), gated and fused; the speed and course
//! of a fix that was taken follow. A fix that disagrees goes to
//! [`disagreement`](super::disagreement); one that comes while the heading is unknown also
//! feeds the [`heading bootstrap`](super::heading_bootstrap).

use super::gates::{self, apply};
use super::step::Core;
use super::{Fusion, Rejection, sq};
use crate::angle::wrap_rad_pi;
use crate::filter::ekf::reset::{flip_speed, reset_speed};
use crate::filter::ekf::state::{E, NO, PSI, V, W};
use crate::filter::ekf::update_gnss;
use crate::gnss::GnssFix;
use crate::math::{hypot, sqrt};
use core::f64::consts::PI;

impl Fusion {
    /// A fix's east and north on the filter's frame, m, and its per-axis sigma, m; `None`
    /// without a frame or off it.
    fn fix_sigma_and_en(&self, fix: &GnssFix) -> Option<(f64, f64, f64)> {
        let frame = self.frame.as_ref()?;
        let (e, n) = frame.lat_lon_to_en(fix.lat_deg, fix.lon_deg);
        (e.is_finite() && n.is_finite()).then(|| (e, n, gates::gnss_sigma_m(fix, &self.settings)))
    }

    /// Fuses a fix into `core`, or says why not.
    pub(super) fn push_fix(&mut self, core: &mut Core, fix: &GnssFix) -> Result<(), Rejection> {
        let Some((e, n, sigma)) = self.fix_sigma_and_en(fix) else {
            return Err(Rejection::Invalid);
        };
        let s = self.settings;
        let dt_prev = self.last_fix_seen_t_s.map(|t| fix.t_s - t);
        self.last_fix_seen_t_s = Some(fix.t_s);
        let var = gates::correlated_var(sigma * sigma, dt_prev, s.gnss_correlation_s);
        let mut m = update_gnss::position(&core.state.x, e, n, var, s.gnss_latency_s);
        // An unknown part of the latency is an along-track error of speed × latency sigma.
        let along = update_gnss::latency_cov(&core.state.x, s.gnss_latency_sigma_s);
        m.r += along;
        let (off_e, off_n) = (m.y[0], m.y[1]);
        let dist = hypot(off_e, off_n);
        let since_fix = self.last_fix_t_s.map_or(f64::INFINITY, |t| fix.t_s - t);
        let p = &core.state.p;
        let pred_sigma = sqrt(p[(E, E)].max(p[(NO, NO)]).max(0.0));
        let comb_sigma = hypot(sigma, pred_sigma);
        let mut verdict = if gates::implausible_motion(dist, since_fix, comb_sigma, &s) {
            Err(Rejection::ImplausibleMotion)
        } else if since_fix > s.gnss_timeout_s {
            self.speed_after_outage(core, fix);
            self.reacquire(core, fix.t_s, (off_e, off_n), sigma)
        } else {
            Ok(())
        };
        if verdict.is_ok() {
            let r_gate = nalgebra::SMatrix::<f64, 2, 2>::identity() * (sigma * sigma) + along;
            verdict = core
                .apply_gated(&m, &r_gate, self.gates.two)
                .map(|_| ())
                .map_err(gates::rejection);
        }
        match verdict {
            Ok(()) => {
                self.fix_taken(core, fix);
                self.heading_from_unknown(core, fix, (e, n, sigma), None);
                Ok(())
            }
            Err(Rejection::Holdoff) => {
                if self.heading_from_unknown(core, fix, (e, n, sigma), Some(dist)) {
                    return Ok(());
                }
                Err(Rejection::Holdoff)
            }
            Err(r) => {
                if r != Rejection::ImplausibleMotion
                    && self.heading_from_unknown(core, fix, (e, n, sigma), Some(dist))
                {
                    return Ok(());
                }
                self.disagreement(core, fix, (e, n, sigma), (off_e, off_n), r)
            }
        }
    }

    /// Without a speed sensor, a fix after an outage whose speed is beyond the gate of the
    /// dead-reckoned one (the accelerometer carried it off on a slope its bias was not
    /// learned on, say) gives the speed outright: else the track would drift away from the
    /// fixes faster than reacquisition allows, and never be reacquired.
    fn speed_after_outage(&mut self, core: &mut Core, fix: &GnssFix) {
        let s = self.settings;
        let plausible = |v: &f64| v.is_finite() && (0.0..=s.max_speed_mps).contains(v);
        let Some(sp) = fix.speed_mps.filter(plausible) else {
            return;
        };
        if self.speed_sensor_recent(fix.t_s) {
            return;
        }
        let m = update_gnss::speed(&core.state.x, sp, sq(s.gnss_speed_sigma_mps));
        let innovation_var = (m.h * core.state.p * m.h.transpose())[(0, 0)] + m.r[(0, 0)];
        if m.y[0] * m.y[0] <= self.gates.one * innovation_var {
            return;
        }
        self.take_receiver_speed(core, fix, sp);
    }

    /// The receiver's speed `sp` outright, along the travel ([`travel_sign`]), and the
    /// accelerometer's bias learned afresh.
    fn take_receiver_speed(&mut self, core: &mut Core, fix: &GnssFix, sp: f64) {
        let s = self.settings;
        if !(0.0..=s.max_speed_mps).contains(&sp) {
            // No vehicle drives this fast: a receiver's glitch, not a speed to take.
            return;
        }
        let v = travel_sign(core, fix, s.course_min_speed_mps) * sp;
        reset_speed(&mut core.state, v, sq(s.gnss_speed_sigma_mps));
        // The speed starts afresh; the smoother's chain holds through the rest.
        core.forget(&[V]);
        self.accel_speed.forget_bias();
    }

    /// A fix was taken (fused, or the position reset to it): the chains start afresh, the
    /// outage clock restarts, and its course and speed are fused.
    pub(super) fn fix_taken(&mut self, core: &mut Core, fix: &GnssFix) {
        self.disagree.clear();
        self.disagree_track.clear();
        self.acquire.clear();
        self.last_fix_t_s = Some(fix.t_s);
        self.speed_at_fix_mps = core.state.x[V].abs();
        core.dist_since_fix_m = 0.0;
        self.fuse_motion(core, fix);
        self.spread
            .observe(fix.t_s, core.state.x[W], core.state.x[V]);
        if let Some(sp) = fix.speed_mps {
            self.accel_speed.at_fix(fix.t_s, sp);
        }
    }

    /// Course and speed over ground from an accepted fix; heading and bias starts.
    fn fuse_motion(&mut self, core: &mut Core, fix: &GnssFix) {
        let s = self.settings;
        let d2r = PI / 180.0;
        let speed = fix.speed_mps.filter(|v| v.is_finite() && *v >= 0.0);
        if let Some(sp) = speed {
            let m = update_gnss::speed(&core.state.x, sp, sq(s.gnss_speed_sigma_mps));
            let gated = apply(core, &m, self.gates.one).is_err();
            if gated && self.accel_carries_speed(fix.t_s) {
                // Nothing else measures the speed, and it is not what the receiver says:
                // the accelerometer carried it off (a bias learned on another slope). The
                // receiver's speed, and the bias learned afresh. (Without the accelerometer
                // a gated speed is the receiver's glitch as often: it stays gated.)
                self.take_receiver_speed(core, fix, sp);
            }
            if sp < s.stop_speed_mps && !self.speed_sensor_recent(fix.t_s) {
                self.zero_rate(core, fix.t_s);
            }
        }
        let Some((course, sp)) = fix
            .course_deg
            .filter(|c| c.is_finite())
            .zip(speed)
            .filter(|(_, sp)| *sp >= s.course_min_speed_mps)
        else {
            return;
        };
        let c = course * d2r;
        let sc = (s.gnss_speed_sigma_mps / sp).max(0.3 * d2r);
        // In a turn an uncertain latency is a heading error of turn rate × latency sigma.
        let var = sc * sc + sq(core.state.x[W] * s.gnss_latency_sigma_s);
        if !self.heading_known {
            self.heading_from_course(core, c, var);
        } else {
            let m = update_gnss::course(&core.state.x, c, var, s.gnss_latency_s);
            let opposite = m.y[0].abs() > 0.75 * PI;
            let accepted = !opposite && apply(core, &m, self.gates.one).is_ok();
            self.course_verdict(core, fix.t_s, accepted, opposite, (c, var));
        }
        // Without a speed sensor reverse cannot be told from a U-turn (a gyro turns the
        // same way either way): a filter that drives backwards, its heading opposite to the
        // course, drives forward instead; unless a compass whose bias is known says reverse.
        // (A speed just below zero with the heading along the course is no reverse: the
        // course's speed lifts it.)
        let compass_says = self.bias_known && Self::recent(self.last_heading_t_s, fix.t_s);
        let backwards =
            core.state.x[V] < 0.0 && wrap_rad_pi(core.state.x[PSI] - c).abs() > 0.5 * PI;
        if backwards && !self.speed_sensor_recent(fix.t_s) && !compass_says {
            flip_speed(&mut core.state);
            core.state.x[PSI] = wrap_rad_pi(core.state.x[PSI] + PI);
            core.break_chain();
        }
        self.bias_start(core, fix.t_s, c);
    }
}

/// The sign of the speed a receiver's speed takes when it is set outright: forward when the
/// heading is within 90° of the fix's course (backward when it is turned round), else the
/// state's own sign, forward when that is about zero (at a stop a speed a hair below zero is
/// no reverse).
fn travel_sign(core: &Core, fix: &GnssFix, course_min_speed_mps: f64) -> f64 {
    let x = &core.state.x;
    let course = fix
        .course_deg
        .filter(|c| c.is_finite())
        .zip(fix.speed_mps)
        .filter(|(_, sp)| *sp >= course_min_speed_mps);
    let backward = match course {
        Some((c, _)) => wrap_rad_pi(x[PSI] - c.to_radians()).abs() > 0.5 * PI,
        None => x[V] < -1.0,
    };
    if backward { -1.0 } else { 1.0 }
}
