//! GNSS receiver: position with a time-correlated error scaled by HDOP, multipath jumps in
//! urban canyons, no fixes in tunnels, a reacquisition delay, bad first fixes after an outage
//! (sometimes a bogus fix thousands of kilometres away) and after power-on, latency, and a
//! Doppler velocity.
//!
//! Error model per horizontal axis: `e = σ(HDOP) · (√(1−w) · u + √w · n)` with `u` a unit
//! first-order Gauss–Markov process of correlation time `error_corr_s`, `n` white, `w` the
//! white share, `σ(HDOP) = sigma_at_hdop1_m × HDOP`, which the fix reports as `sigma_m`
//! (receivers do not know about multipath, so jumps are not reflected in `sigma_m`).

use chrono::{DateTime, Duration, Utc};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::geodesy::LocalFrame;
use crate::gnss::{FixKind, GnssFix};
use crate::sim::config::GnssConfig;
use crate::sim::trajectory::TruthState;

/// Why an epoch's position is off beyond the ordinary noise (for tests and plots).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum FixFault {
    /// Ordinary noise only.
    #[default]
    None,
    /// A multipath jump.
    Multipath,
    /// One of the first fixes after an outage.
    BadFirst,
    /// A bogus fix thousands of kilometres away.
    Bogus,
}

/// A simulated receiver.
#[derive(Debug, Clone)]
pub(crate) struct GnssReceiver {
    cfg: GnssConfig,
    rng: ChaCha8Rng,
    gm: [f64; 3],
    hdop_gm: f64,
    multipath_left: u32,
    multipath_en: [f64; 2],
    in_outage: bool,
    since_exit_s: f64,
    bad_left: u32,
    bad_en: [f64; 2],
    bogus_pending: bool,
    last_t_s: Option<f64>,
    /// What made the last fix's error (for tests).
    pub last_fault: FixFault,
}

impl GnssReceiver {
    /// A receiver with `cfg`.
    pub(crate) fn new(cfg: &GnssConfig, mut rng: ChaCha8Rng) -> Self {
        let gm = [
            StandardNormal.sample(&mut rng),
            StandardNormal.sample(&mut rng),
            StandardNormal.sample(&mut rng),
        ];
        let bad_left = if cfg.cold_start_bad {
            cfg.bad_first_fixes
        } else {
            0
        };
        let r = cfg.bad_first_fix_m * rng.random_range(0.5..1.5);
        let a: f64 = rng.random_range(0.0..core::f64::consts::TAU);
        Self {
            cfg: cfg.clone(),
            rng,
            gm,
            hdop_gm: 0.0,
            multipath_left: 0,
            multipath_en: [0.0; 2],
            in_outage: false,
            since_exit_s: 0.0,
            bad_left,
            bad_en: [r * a.sin(), r * a.cos()],
            bogus_pending: false,
            last_t_s: None,
            last_fault: FixFault::None,
        }
    }

    fn n(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    fn random_dir(&mut self, r: f64) -> [f64; 2] {
        let a: f64 = self.rng.random_range(0.0..core::f64::consts::TAU);
        [r * a.sin(), r * a.cos()]
    }

    /// The epoch valid at `st.t_s` (the truth there), or `None` when there is no fix (tunnel,
    /// reacquisition). `frame` maps the truth's east/north to latitude and longitude,
    /// `origin_height_m` and `declination_deg` fill the altitude and magnetic variation,
    /// `start_utc` is the UTC of `t = 0`. Calls must come in time order.
    pub(crate) fn epoch(
        &mut self,
        st: &TruthState,
        frame: &LocalFrame,
        start_utc: DateTime<Utc>,
        declination_deg: f64,
    ) -> Option<GnssFix> {
        let dt = self
            .last_t_s
            .map(|t| (st.t_s - t).max(0.0))
            .unwrap_or(1.0 / self.cfg.rate_hz);
        self.last_t_s = Some(st.t_s);
        // Error processes run whether or not a fix comes out (the sky moves on).
        let phi = (-dt / self.cfg.error_corr_s).exp();
        let q = (1.0 - phi * phi).sqrt();
        for k in 0..3 {
            let n = self.n();
            self.gm[k] = phi * self.gm[k] + q * n;
        }
        let phi_h = (-dt / 120.0).exp();
        let nh = self.n();
        self.hdop_gm = phi_h * self.hdop_gm + (1.0 - phi_h * phi_h).sqrt() * nh;

        if st.env.tunnel {
            if !self.in_outage {
                self.in_outage = true;
                self.bogus_pending = self.rng.random_bool(self.cfg.bogus_fix_prob);
            }
            self.since_exit_s = 0.0;
            self.multipath_left = 0;
            return None;
        }
        if self.in_outage {
            self.since_exit_s += dt;
            if self.since_exit_s < self.cfg.reacquire_s {
                return None;
            }
            self.in_outage = false;
            self.bad_left = self.cfg.bad_first_fixes;
            let r = self.cfg.bad_first_fix_m * self.rng.random_range(0.5..1.5);
            self.bad_en = self.random_dir(r);
        }

        let hdop = if st.env.canyon {
            (self.cfg.hdop_canyon * (1.0 + 0.3 * self.hdop_gm)).max(1.2)
        } else {
            (self.cfg.hdop_open * (1.0 + 0.15 * self.hdop_gm)).max(0.6)
        };
        let sigma = self.cfg.sigma_at_hdop1_m * hdop;
        let w = self.cfg.white_share;
        let (a, b) = ((1.0 - w).sqrt(), w.sqrt());
        let (n0, n1, n2) = (self.n(), self.n(), self.n());
        let mut de = sigma * (a * self.gm[0] + b * n0);
        let mut dn = sigma * (a * self.gm[1] + b * n1);
        let du = 1.7 * sigma * (a * self.gm[2] + b * n2);

        self.last_fault = FixFault::None;
        if st.env.canyon {
            if self.multipath_left == 0 && self.rng.random_bool(self.cfg.multipath_prob) {
                self.multipath_left = self
                    .rng
                    .random_range(1..=self.cfg.multipath_max_epochs.max(1));
                let [lo, hi] = self.cfg.multipath_m;
                let r = if hi > lo {
                    self.rng.random_range(lo..hi)
                } else {
                    lo
                };
                self.multipath_en = self.random_dir(r);
            }
        } else {
            self.multipath_left = 0;
        }
        if self.multipath_left > 0 {
            self.multipath_left -= 1;
            de += self.multipath_en[0];
            dn += self.multipath_en[1];
            self.last_fault = FixFault::Multipath;
        }
        if self.bad_left > 0 {
            // The first fixes after an outage: a large error that shrinks by half each epoch.
            self.bad_left -= 1;
            de += self.bad_en[0];
            dn += self.bad_en[1];
            self.bad_en = [self.bad_en[0] * 0.5, self.bad_en[1] * 0.5];
            self.last_fault = FixFault::BadFirst;
        }

        let (mut lat, mut lon) = frame.en_to_lat_lon(st.east_m + de, st.north_m + dn);
        if self.bogus_pending {
            self.bogus_pending = false;
            lat = (lat - 31.0).clamp(-89.0, 89.0);
            lon = crate::angle::wrap_deg_180(lon + 37.0);
            self.last_fault = FixFault::Bogus;
        }

        // Doppler velocity: truth plus white noise per axis.
        let vh = st.horizontal_speed_mps();
        let ve = vh * st.heading_rad.sin() + self.cfg.velocity_sigma_mps * self.n();
        let vn = vh * st.heading_rad.cos() + self.cfg.velocity_sigma_mps * self.n();
        let speed = ve.hypot(vn);
        let course = (speed > 0.5).then(|| crate::angle::wrap_deg_360(ve.atan2(vn).to_degrees()));

        let latency_jitter = 0.01 * self.rng.random_range(-1.0..1.0);
        let t_log =
            ((st.t_s + self.cfg.latency_s + latency_jitter).max(st.t_s) * 1e4).round() / 1e4;
        let utc = start_utc + Duration::milliseconds((st.t_s * 1000.0).round() as i64);
        let sats = (16.0 / hdop).round().clamp(4.0, 20.0) as u8;
        Some(GnssFix {
            t_s: t_log,
            utc: Some(utc),
            lat_deg: lat,
            lon_deg: lon,
            // The simulator's heights are above the ellipsoid: no geoid separation.
            alt_m: Some(frame.origin().height_m + st.up_m + du),
            geoid_sep_m: None,
            kind: FixKind::Gps,
            sats: Some(sats),
            hdop: Some((hdop * 10.0).round() / 10.0),
            speed_mps: Some(speed),
            course_deg: course,
            sigma_m: Some(sigma),
            mag_var_deg: Some((declination_deg * 10.0).round() / 10.0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geodesy::Geodetic;
    use crate::sim::sensors::stream;
    use crate::sim::sensors::test_util::mean_sd;
    use chrono::TimeZone;

    fn frame() -> LocalFrame {
        LocalFrame::new(Geodetic {
            lat_deg: 48.0,
            lon_deg: 11.0,
            height_m: 500.0,
        })
    }

    fn utc0() -> DateTime<Utc> {
        Utc.with_ymd_and_hms(2026, 6, 1, 8, 0, 0).unwrap()
    }

    #[test]
    fn error_sigma_scales_with_hdop_and_latency_is_applied() {
        let cfg = GnssConfig {
            error_corr_s: 1.0, // nearly independent epochs at 1 Hz for the statistics
            ..GnssConfig::default()
        };
        let f = frame();
        for canyon in [false, true] {
            let mut r = GnssReceiver::new(
                &GnssConfig {
                    multipath_prob: 0.0,
                    ..cfg.clone()
                },
                stream(6, 5),
            );
            let mut norm = Vec::new();
            let mut st = TruthState::default();
            st.env.canyon = canyon;
            for i in 0..20_000 {
                st.t_s = i as f64;
                let fix = r.epoch(&st, &f, utc0(), 4.0).unwrap();
                let (e, n) = f.lat_lon_to_en(fix.lat_deg, fix.lon_deg);
                let s = fix.sigma_m.unwrap();
                norm.push(e / s);
                norm.push(n / s);
                let lat = fix.t_s - st.t_s;
                assert!((lat - cfg.latency_s).abs() <= 0.0101, "{lat}");
                let hd = fix.hdop.unwrap();
                assert!(if canyon { hd >= 1.2 } else { hd < 2.0 });
            }
            let (m, sd) = mean_sd(&norm);
            assert!(m.abs() < 0.05, "{m}");
            assert!((sd - 1.0).abs() < 0.05, "canyon {canyon}: {sd}");
        }
    }

    #[test]
    fn cold_start_fixes_are_bad_then_good() {
        let f = frame();
        let mut r = GnssReceiver::new(&GnssConfig::default(), stream(3, 5));
        let st = TruthState::default();
        let first = r.epoch(&st, &f, utc0(), 4.0).unwrap();
        assert_eq!(r.last_fault, FixFault::BadFirst);
        let (e, n) = f.lat_lon_to_en(first.lat_deg, first.lon_deg);
        assert!(e.hypot(n) > 10.0, "{e} {n}");
        r.epoch(&st, &f, utc0(), 4.0);
        r.epoch(&st, &f, utc0(), 4.0);
        assert_eq!(r.last_fault, FixFault::None);
    }

    #[test]
    fn tunnel_outage_then_bad_first_fix_and_multipath() {
        let cfg = GnssConfig {
            bogus_fix_prob: 1.0,
            multipath_prob: 0.2,
            ..GnssConfig::default()
        };
        let f = frame();
        let mut r = GnssReceiver::new(&cfg, stream(8, 5));
        let mut st = TruthState::default();
        let mut got = Vec::new();
        for i in 0..200 {
            st.t_s = i as f64;
            st.env.tunnel = (50..80).contains(&i);
            st.env.canyon = i >= 120;
            got.push((i, r.epoch(&st, &f, utc0(), 4.0), r.last_fault));
        }
        assert!(got[50..80].iter().all(|g| g.1.is_none()));
        // Reacquisition takes 3 s from the last tunnel epoch, then the bogus fix, then a bad one.
        assert!(got[80..82].iter().all(|g| g.1.is_none()));
        let bogus = got[82].1.as_ref().unwrap();
        assert!((bogus.lat_deg - 48.0).abs() > 20.0);
        assert_eq!(got[82].2, FixFault::Bogus);
        assert_eq!(got[83].2, FixFault::BadFirst);
        let mp = got[120..]
            .iter()
            .filter(|g| g.2 == FixFault::Multipath)
            .count();
        assert!(mp > 10, "{mp}");
        for g in &got[120..] {
            if g.2 == FixFault::Multipath {
                let fix = g.1.as_ref().unwrap();
                let (e, n) = f.lat_lon_to_en(fix.lat_deg, fix.lon_deg);
                assert!(e.hypot(n) > 5.0);
            }
        }
    }
}
