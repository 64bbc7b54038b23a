//! Acquisition: a chain of mutually consistent fixes starts the filter, and after an outage
//! a fix must agree with the one before it (both measured against the dead-reckoned track)
//! before it pulls the estimate.

use super::step::Core;
use super::track::{self, TrackPoint};
use super::{Fusion, Outcome, Rejection, Source, gates, sq};
use crate::angle::wrap_rad_pi;
use crate::filter::Input;
use crate::filter::ekf::reset::set_heading;
use crate::filter::ekf::state::{
    A, BG, DB, DC, DD, DE, E, K, Matrix, NO, PSI, SG, State, V, Vector, W,
};
use crate::geodesy::{Geodetic, LocalFrame};
use crate::gnss::GnssFix;
use crate::math::hypot;
use core::f64::consts::PI;

/// Fixes needed in a consistent chain to initialise or to reacquire after an outage.
const CHAIN_FIXES: u32 = 2;
/// Initial yaw-rate sigma, rad/s.
pub(super) const INIT_YAW_RATE_SIGMA_RAD_S: f64 = 0.3;
/// Initial speed sigma when nothing measured it, m/s.
const INIT_SPEED_SIGMA_MPS: f64 = 10.0;
/// Heading sigma while the heading is unknown, rad.
const UNKNOWN_HEADING_SIGMA_RAD: f64 = PI;

impl Fusion {
    /// Before initialisation: only fixes (and the latest speed and compass) matter.
    pub(super) fn push_uninitialised(&mut self, input: &Input, t: f64, source: Source) -> Outcome {
        let outcome = match input {
            Input::Fix(f) => {
                let mut f2 = f.clone();
                f2.t_s = t;
                self.acquire_initial(&f2)
            }
            Input::Speed { mps, .. } => {
                self.last_speed_mps = Some(*mps);
                self.last_speed_t_s = Some(t);
                Outcome::Ignored
            }
            Input::Heading(h) => {
                self.remember_compass(h, t);
                Outcome::Ignored
            }
            Input::YawRate { .. } => {
                self.last_gyro_t_s = Some(t);
                Outcome::Ignored
            }
            Input::Accel(a) => {
                self.push_accel(a, t);
                Outcome::Ignored
            }
        };
        self.count(source, outcome)
    }

    /// Before initialisation: a chain of mutually consistent fixes starts the filter.
    fn acquire_initial(&mut self, fix: &GnssFix) -> Outcome {
        let sigma = gates::gnss_sigma_m(fix, &self.settings);
        let anchor = *self.acquire_anchor.get_or_insert_with(|| {
            LocalFrame::new(Geodetic {
                lat_deg: fix.lat_deg,
                lon_deg: fix.lon_deg,
                height_m: 0.0,
            })
        });
        let (e, n) = anchor.lat_lon_to_en(fix.lat_deg, fix.lon_deg);
        if !(e.is_finite() && n.is_finite()) {
            return Outcome::Rejected(Rejection::Invalid);
        }
        let v_bound = fix
            .speed_mps
            .filter(|v| v.is_finite())
            .map_or(self.settings.max_speed_mps, |v| v.abs() + 10.0)
            .min(self.settings.max_speed_mps);
        let prev = self.acquire;
        let len = self.acquire.offer(fix.t_s, e, n, sigma, v_bound, 10.0);
        if len == 1 {
            // A fresh chain: re-anchor it here.
            self.acquire_anchor = Some(LocalFrame::new(Geodetic {
                lat_deg: fix.lat_deg,
                lon_deg: fix.lon_deg,
                height_m: 0.0,
            }));
            self.acquire.off_e_m = 0.0;
            self.acquire.off_n_m = 0.0;
            return Outcome::Rejected(Rejection::Holdoff);
        }
        if len < CHAIN_FIXES {
            return Outcome::Rejected(Rejection::Holdoff);
        }
        // Initialise at this fix.
        let frame = LocalFrame::new(Geodetic {
            lat_deg: fix.lat_deg,
            lon_deg: fix.lon_deg,
            height_m: fix
                .alt_m
                .filter(|h| h.is_finite() && h.abs() < 1e4)
                .unwrap_or(0.0),
        });
        let s = &self.settings;
        let mut x = Vector::zeros();
        let mut p = Matrix::zeros();
        let d2r = PI / 180.0;
        x[K] = 1.0;
        p[(E, E)] = sigma * sigma;
        p[(NO, NO)] = sigma * sigma;
        p[(PSI, PSI)] = UNKNOWN_HEADING_SIGMA_RAD * UNKNOWN_HEADING_SIGMA_RAD;
        // Speed: GNSS, else the speed sensor, else unknown.
        let (v, v_sigma) = match (fix.speed_mps.filter(|v| v.is_finite()), self.last_speed_mps) {
            (Some(g), _) => (g.abs(), s.gnss_speed_sigma_mps),
            (None, Some(m)) => (m, s.speed_sigma_mps + m.abs() * s.init_speed_scale_sigma),
            (None, None) => (0.0, INIT_SPEED_SIGMA_MPS),
        };
        x[V] = v;
        p[(V, V)] = v_sigma * v_sigma;
        p[(W, W)] = INIT_YAW_RATE_SIGMA_RAD_S * INIT_YAW_RATE_SIGMA_RAD_S;
        p[(K, K)] = s.init_speed_scale_sigma * s.init_speed_scale_sigma;
        x[A] = s
            .heading_bias_init_deg
            .map_or(0.0, |b| wrap_rad_pi(b * d2r));
        p[(A, A)] = sq(s.init_heading_bias_sigma_deg * d2r);
        p[(BG, BG)] = sq(s.init_gyro_bias_sigma_rad_s);
        p[(SG, SG)] = s.init_gyro_scale_sigma * s.init_gyro_scale_sigma;
        for i in [DB, DC, DD, DE] {
            p[(i, i)] = sq(s.init_deviation_sigma_deg * d2r);
        }
        let mut st = State { t_s: fix.t_s, x, p };
        self.heading_known = false;
        // Heading from the course, else from the displacement along the chain.
        let course = fix
            .course_deg
            .filter(|c| c.is_finite())
            .zip(fix.speed_mps)
            .filter(|(_, sp)| sp.abs() >= s.course_min_speed_mps)
            .map(|(c, sp)| (c.to_radians(), s.gnss_speed_sigma_mps / sp.abs()));
        let disp = hypot(e - prev.off_e_m, n - prev.off_n_m);
        // The displacement between the two fixes only when it is long for their sigmas (13 m
        // between 11 m fixes says nothing); else the heading starts unknown and comes from the
        // track of the next fixes (`heading_from_unknown`), a course or a compass.
        let course = course.or_else(|| {
            (fix.t_s - prev.last_t_s <= 2.0)
                .then(|| track::direction(e - prev.off_e_m, n - prev.off_n_m, sigma, prev.sigma_m))
                .flatten()
        });
        if let Some((c, sc)) = course {
            let backwards = self.last_speed_mps.is_some_and(|m| m < 0.0);
            let psi = if backwards { wrap_rad_pi(c + PI) } else { c };
            set_heading(&mut st, psi, sq(sc.max(0.5 * d2r)));
            if fix.speed_mps.is_none() && self.last_speed_mps.is_none() {
                // Nothing measured the speed: the displacement's (a measured one is not
                // overridden: its sigma would then gate the speed sensor for good).
                let dt = (fix.t_s - prev.last_t_s).max(1e-3);
                st.x[V] = if backwards { -disp / dt } else { disp / dt };
            }
            self.heading_known = true;
        }
        if !st.is_healthy() {
            return Outcome::Rejected(Rejection::Numerical);
        }
        self.frame = Some(frame);
        self.core = Some(Core::new(st, self.smoothing));
        self.last_fix_t_s = Some(fix.t_s);
        self.last_fix_seen_t_s = Some(fix.t_s);
        self.acquire.clear();
        self.acquire_anchor = None;
        self.track.clear();
        if !self.heading_known {
            self.track.start(TrackPoint {
                t_s: fix.t_s,
                e_m: 0.0,
                n_m: 0.0,
                sigma_m: sigma,
                psi_rad: st.x[PSI],
            });
        }
        Outcome::Accepted
    }

    /// Reacquisition after an outage: the fix, `(off_e_m, off_n_m)` off the dead-reckoned
    /// track, joins the chain of fixes consistent with one another; it is fused only once the
    /// chain holds [`CHAIN_FIXES`] of them.
    pub(super) fn reacquire(
        &mut self,
        core: &Core,
        t_s: f64,
        (off_e_m, off_n_m): (f64, f64),
        sigma_m: f64,
    ) -> Result<(), Rejection> {
        let drift = super::disagreement::dr_drift_mps(&core.state);
        let len = self
            .acquire
            .offer(t_s, off_e_m, off_n_m, sigma_m, drift, 5.0);
        if len < CHAIN_FIXES {
            Err(Rejection::Holdoff)
        } else {
            Ok(())
        }
    }
}
