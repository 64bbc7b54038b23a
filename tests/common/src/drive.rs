//! A small synthetic-drive generator for the filter's scenario tests: a scripted vehicle
//! motion with ground truth, and sensors with the errors a car sees (speed scale, gyro bias and
//! scale, compass bias, deviation and tilt errors under acceleration, GNSS correlated noise,
//! outages, multipath jumps, a bogus fix after a tunnel).
//!
//! Deliberately independent of the filter's model: the truth is integrated at 100 Hz with
//! exact arcs, and the sensor errors are generated in their own terms.

use deadreckon::compass::{CompassFlags, Heading, MagneticHeading};
use deadreckon::filter::{Estimate, HeadingObs, Input, Navigator};
use deadreckon::geodesy::{Geodetic, LocalFrame};
use deadreckon::gnss::GnssFix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Truth step, s.
pub const DT: f64 = 0.01;

/// One phase of scripted motion: longitudinal acceleration and yaw rate for a duration.
#[derive(Debug, Clone, Copy)]
pub struct Phase {
    pub dur_s: f64,
    pub accel_mps2: f64,
    pub yaw_rate_rad_s: f64,
}

/// Ground truth at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Truth {
    pub t_s: f64,
    pub e_m: f64,
    pub n_m: f64,
    pub heading_rad: f64,
    pub speed_mps: f64,
    pub yaw_rate_rad_s: f64,
    pub accel_mps2: f64,
}

/// Sensor error model and what is present.
#[derive(Debug, Clone)]
pub struct Sensors {
    pub speed: bool,
    pub gyro: bool,
    pub compass: bool,
    pub gnss_motion: bool,
    /// Measured speed = scale · true speed.
    pub speed_scale: f64,
    pub speed_noise_mps: f64,
    pub speed_hz: f64,
    pub gyro_bias_rad_s: f64,
    pub gyro_bias_walk_rad_s_per_sqrt_s: f64,
    pub gyro_scale_error: f64,
    pub gyro_noise_rad_s: f64,
    pub gyro_hz: f64,
    /// True heading = compass + bias (mounting + declination).
    pub compass_bias_deg: f64,
    /// Smith's B, C, D, E, degrees.
    pub compass_deviation_deg: [f64; 4],
    pub compass_noise_deg: f64,
    /// Heading error per m/s² of horizontal acceleration (tilt error under acceleration), deg.
    pub compass_accel_deg_per_mps2: f64,
    pub compass_hz: f64,
    pub compass_sigma_deg: f64,
    pub gnss_hz: f64,
    pub gnss_white_m: f64,
    pub gnss_gm_m: f64,
    pub gnss_gm_tau_s: f64,
    pub gnss_sigma_report_m: f64,
    pub gnss_speed_noise_mps: f64,
    /// A fix is stamped this long after the instant it describes, s.
    pub gnss_latency_s: f64,
    /// Below this true speed the speed sensor reads 0, m/s.
    pub speed_cutoff_mps: f64,
    /// Speed quantisation step, m/s.
    pub speed_quantum_mps: f64,
    /// GNSS outages: [start, end) in s.
    pub outages: Vec<(f64, f64)>,
    /// Multipath: (start s, duration s, east m, north m).
    pub jumps: Vec<(f64, f64, f64, f64)>,
    /// Times at which a bogus fix far away replaces the real one.
    pub bogus: Vec<f64>,
    /// Magnetically disturbed intervals: compass off by 40° and flagged.
    pub disturbed: Vec<(f64, f64)>,
}

impl Default for Sensors {
    fn default() -> Self {
        Self {
            speed: true,
            gyro: true,
            compass: true,
            gnss_motion: true,
            speed_scale: 1.0,
            speed_noise_mps: 0.05,
            speed_hz: 20.0,
            gyro_bias_rad_s: 0.0,
            gyro_bias_walk_rad_s_per_sqrt_s: 0.0,
            gyro_scale_error: 0.0,
            gyro_noise_rad_s: 0.08f64.to_radians(),
            gyro_hz: 20.0,
            compass_bias_deg: 0.0,
            compass_deviation_deg: [0.0; 4],
            compass_noise_deg: 0.5,
            compass_accel_deg_per_mps2: 0.0,
            compass_hz: 20.0,
            compass_sigma_deg: 1.0,
            gnss_hz: 1.0,
            gnss_white_m: 0.7,
            gnss_gm_m: 1.65,
            gnss_gm_tau_s: 60.0,
            gnss_sigma_report_m: 1.8,
            gnss_speed_noise_mps: 0.08,
            gnss_latency_s: 0.0,
            speed_cutoff_mps: 0.0,
            speed_quantum_mps: 0.0,
            outages: Vec::new(),
            jumps: Vec::new(),
            bogus: Vec::new(),
            disturbed: Vec::new(),
        }
    }
}

/// A generated drive.
pub struct Drive {
    pub frame: LocalFrame,
    pub truth: Vec<Truth>,
    pub inputs: Vec<Input>,
}

pub fn origin() -> LocalFrame {
    LocalFrame::new(Geodetic {
        lat_deg: 48.137,
        lon_deg: 11.575,
        height_m: 520.0,
    })
}

/// Integrates the phases from rest at the origin heading `heading0_deg`. Speed never crosses
/// zero within a phase (it stops at zero).
pub fn integrate(phases: &[Phase], heading0_deg: f64) -> Vec<Truth> {
    let mut out = Vec::new();
    let (mut t, mut e, mut n, mut psi, mut v) = (0.0, 0.0, 0.0, heading0_deg.to_radians(), 0.0f64);
    for ph in phases {
        let steps = (ph.dur_s / DT).round() as usize;
        for _ in 0..steps {
            let v0 = v;
            let mut v1 = v + ph.accel_mps2 * DT;
            if v0 > 0.0 && v1 < 0.0 && ph.accel_mps2 < 0.0 {
                v1 = 0.0;
            }
            if v0 <= 0.0 && v1 > 0.0 && ph.accel_mps2 > 0.0 && v0 < 0.0 {
                v1 = 0.0;
            }
            let vm = 0.5 * (v0 + v1);
            let w = if vm.abs() < 0.05 {
                0.0
            } else {
                ph.yaw_rate_rad_s
            };
            // Exact arc.
            let dpsi = w * DT;
            let (de, dn) = if dpsi.abs() < 1e-9 {
                (vm * DT * psi.sin(), vm * DT * psi.cos())
            } else {
                let r = vm / w;
                (
                    r * (psi.cos() - (psi + dpsi).cos()),
                    r * ((psi + dpsi).sin() - psi.sin()),
                )
            };
            e += de;
            n += dn;
            psi += dpsi;
            v = v1;
            t += DT;
            out.push(Truth {
                t_s: t,
                e_m: e,
                n_m: n,
                heading_rad: psi,
                speed_mps: v,
                yaw_rate_rad_s: w,
                accel_mps2: (v1 - v0) / DT,
            });
        }
    }
    out
}

/// A city drive: `blocks` blocks of 150–400 m at 8–14 m/s, 90° turns left or right, a red
/// light every few blocks.
pub fn city_phases(seed: u64, blocks: usize) -> Vec<Phase> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ph = vec![Phase {
        dur_s: 3.0,
        accel_mps2: 0.0,
        yaw_rate_rad_s: 0.0,
    }];
    for b in 0..blocks {
        let vmax: f64 = rng.random_range(8.0..14.0);
        let acc: f64 = rng.random_range(1.0..2.0);
        let len: f64 = rng.random_range(150.0..400.0);
        let t_acc = vmax / acc;
        let d_acc = 0.5 * acc * t_acc * t_acc;
        // Accelerate from the turn speed (5 m/s) or from rest.
        let stop = b % 4 == 3;
        let v0 = if b == 0 { 0.0 } else { 5.0 };
        let t_up = (vmax - v0) / acc;
        ph.push(Phase {
            dur_s: t_up,
            accel_mps2: acc,
            yaw_rate_rad_s: 0.0,
        });
        let cruise = ((len - d_acc) / vmax).max(2.0);
        ph.push(Phase {
            dur_s: cruise,
            accel_mps2: 0.0,
            yaw_rate_rad_s: 0.0,
        });
        let vend = if stop { 0.0 } else { 5.0 };
        ph.push(Phase {
            dur_s: (vmax - vend) / acc,
            accel_mps2: -acc,
            yaw_rate_rad_s: 0.0,
        });
        if stop {
            ph.push(Phase {
                dur_s: rng.random_range(5.0..20.0),
                accel_mps2: 0.0,
                yaw_rate_rad_s: 0.0,
            });
            ph.push(Phase {
                dur_s: 5.0 / acc,
                accel_mps2: acc,
                yaw_rate_rad_s: 0.0,
            });
        }
        // 90° turn at 5 m/s on a 12 m radius.
        let w: f64 = 5.0 / 12.0 * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        ph.push(Phase {
            dur_s: core::f64::consts::FRAC_PI_2 / w.abs(),
            accel_mps2: 0.0,
            yaw_rate_rad_s: w,
        });
    }
    ph.push(Phase {
        dur_s: 5.0 / 1.5,
        accel_mps2: -1.5,
        yaw_rate_rad_s: 0.0,
    });
    ph
}

fn in_any(t: f64, w: &[(f64, f64)]) -> bool {
    w.iter().any(|&(a, b)| t >= a && t < b)
}

fn every(t: f64, hz: f64) -> bool {
    // True on the truth step closest to each 1/hz tick.
    let k = (t * hz).round();
    (t - k / hz).abs() < 0.5 * DT
}

/// Generates the sensor inputs for a truth track.
pub fn sense(truth: &[Truth], s: &Sensors, seed: u64) -> Drive {
    let frame = origin();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let std = Normal::new(0.0, 1.0).unwrap();
    let g = |rng: &mut ChaCha8Rng| std.sample(rng);
    let mut inputs = Vec::new();
    let (mut gm_e, mut gm_n) = (s.gnss_gm_m * g(&mut rng), s.gnss_gm_m * g(&mut rng));
    let mut gyro_bias = s.gyro_bias_rad_s;
    let mut last_t_gnss = -1.0;
    let mut bogus_left: Vec<f64> = s.bogus.clone();
    for tr in truth {
        let t = tr.t_s;
        // GNSS correlated error: first-order Gauss-Markov at the truth rate.
        let a = (-DT / s.gnss_gm_tau_s).exp();
        let q = s.gnss_gm_m * (1.0 - a * a).sqrt();
        gm_e = a * gm_e + q * g(&mut rng);
        gm_n = a * gm_n + q * g(&mut rng);
        gyro_bias += s.gyro_bias_walk_rad_s_per_sqrt_s * DT.sqrt() * g(&mut rng);
        if s.speed && every(t, s.speed_hz) {
            let mut z = s.speed_scale * tr.speed_mps + s.speed_noise_mps * g(&mut rng);
            if s.speed_quantum_mps > 0.0 {
                z = (z / s.speed_quantum_mps).round() * s.speed_quantum_mps;
            }
            let z = if tr.speed_mps.abs() <= s.speed_cutoff_mps.max(1e-9) {
                0.0
            } else {
                z
            };
            inputs.push(Input::Speed { t_s: t, mps: z });
        }
        if s.gyro && every(t, s.gyro_hz) {
            let z = (1.0 + s.gyro_scale_error) * tr.yaw_rate_rad_s
                + gyro_bias
                + s.gyro_noise_rad_s * g(&mut rng);
            inputs.push(Input::YawRate { t_s: t, rad_s: z });
        }
        if s.compass && every(t, s.compass_hz) {
            let psi = tr.heading_rad;
            let d = s.compass_deviation_deg;
            let dev = d[0] * psi.sin()
                + d[1] * psi.cos()
                + d[2] * (2.0 * psi).sin()
                + d[3] * (2.0 * psi).cos();
            let a_lat = tr.speed_mps * tr.yaw_rate_rad_s;
            let tilt = s.compass_accel_deg_per_mps2
                * (tr.accel_mps2 * (psi + 0.3).sin() + a_lat * (psi + 0.3).cos());
            let mut flags = CompassFlags::default();
            let mut extra = 0.0;
            if in_any(t, &s.disturbed) {
                flags.magnetic_disturbance = true;
                extra = 40.0;
            }
            let z = psi.to_degrees() - s.compass_bias_deg - dev
                + tilt
                + extra
                + s.compass_noise_deg * g(&mut rng);
            inputs.push(Input::Heading(HeadingObs {
                t_s: t,
                heading: Heading::Magnetic(MagneticHeading::from_deg(z)),
                sigma_deg: s.compass_sigma_deg,
                flags,
            }));
        }
        if every(t, s.gnss_hz) && t - last_t_gnss > 0.5 / s.gnss_hz && !in_any(t, &s.outages) {
            last_t_gnss = t;
            let mut e = tr.e_m + gm_e + s.gnss_white_m * g(&mut rng);
            let mut n = tr.n_m + gm_n + s.gnss_white_m * g(&mut rng);
            for &(t0, dur, je, jn) in &s.jumps {
                if t >= t0 && t < t0 + dur {
                    e += je;
                    n += jn;
                }
            }
            let (mut lat, mut lon) = frame.en_to_lat_lon(e, n);
            // A bogus fix replaces the first real one at or after each bogus time.
            if let Some(i) = bogus_left.iter().position(|&tb| t >= tb) {
                bogus_left.remove(i);
                lat = -33.9;
                lon = 151.2;
            }
            let mut fix = GnssFix::new(t + s.gnss_latency_s, lat, lon);
            fix.sigma_m = Some(s.gnss_sigma_report_m);
            if s.gnss_motion {
                let ve = tr.speed_mps * tr.heading_rad.sin() + s.gnss_speed_noise_mps * g(&mut rng);
                let vn = tr.speed_mps * tr.heading_rad.cos() + s.gnss_speed_noise_mps * g(&mut rng);
                let sp = ve.hypot(vn);
                fix.speed_mps = Some(sp);
                fix.course_deg = Some(deadreckon::angle::wrap_deg_360(ve.atan2(vn).to_degrees()));
            }
            inputs.push(Input::Fix(fix));
        }
    }
    inputs.sort_by(|a, b| a.t_s().total_cmp(&b.t_s()));
    Drive {
        frame,
        truth: truth.to_vec(),
        inputs,
    }
}

/// Scores of one run.
#[derive(Debug, Clone, Default)]
pub struct Score {
    /// Per outage: (end error m, distance m).
    pub ends: Vec<(f64, f64)>,
    /// Outage epochs (1 s) scored and those inside radius95.
    pub epochs: usize,
    pub covered: usize,
    /// Largest error at any scored epoch outside outages (GNSS mode), m.
    pub max_gnss_err_m: f64,
    /// Largest jump of the estimate between consecutive 1 s epochs beyond the truth motion, m.
    pub max_jump_m: f64,
    pub last: Option<Estimate>,
}

impl Score {
    pub fn d_over_s_pct(&self) -> Vec<f64> {
        self.ends
            .iter()
            .map(|(e, d)| 100.0 * e / d.max(1.0))
            .collect()
    }
}

/// Feeds the drive to `nav`, scoring once a second and at every outage end.
pub fn run(nav: &mut dyn Navigator, drive: &Drive, outages: &[(f64, f64)]) -> Score {
    let mut sc = Score::default();
    let mut next_t = 1.0;
    let mut ti = 0;
    let truth_at = |t: f64| -> &Truth {
        let i = ((t / DT).round() as usize)
            .saturating_sub(1)
            .min(drive.truth.len() - 1);
        &drive.truth[i]
    };
    let mut prev: Option<(f64, f64, f64, f64)> = None;
    let mut score_at = |nav: &dyn Navigator, t: f64, sc: &mut Score| {
        let Some(est) = nav.estimate(t) else { return };
        let tr = truth_at(est.t_s);
        let (e, n) = drive.frame.lat_lon_to_en(est.lat_deg, est.lon_deg);
        let err = (e - tr.e_m).hypot(n - tr.n_m);
        if in_any(t, outages) {
            sc.epochs += 1;
            if err <= est.radius95_m {
                sc.covered += 1;
            }
        } else if t > 60.0 && outages.iter().all(|&(_, b)| t > b + 20.0 || t < b) {
            sc.max_gnss_err_m = sc.max_gnss_err_m.max(err);
        }
        if let Some((pe, pn, te, tn)) = prev {
            let jump = ((e - pe) - (tr.e_m - te)).hypot((n - pn) - (tr.n_m - tn));
            sc.max_jump_m = sc.max_jump_m.max(jump);
        }
        prev = Some((e, n, tr.e_m, tr.n_m));
        sc.last = Some(est);
    };
    let mut pending: Vec<(f64, f64)> = outages.to_vec();
    for input in &drive.inputs {
        let t = input.t_s();
        while next_t <= t {
            score_at(nav, next_t, &mut sc);
            next_t += 1.0;
        }
        // Outage ends: score just before the first fix after the outage.
        if let Input::Fix(_) = input {
            pending.retain(|&(a, b)| {
                if t >= b {
                    if let Some(est) = nav.estimate(b) {
                        // The estimate just before the first fix after the outage.
                        let tr = truth_at(est.t_s);
                        let (e, n) = drive.frame.lat_lon_to_en(est.lat_deg, est.lon_deg);
                        let err = (e - tr.e_m).hypot(n - tr.n_m);
                        let i0 = ((a / DT) as usize).min(drive.truth.len() - 1);
                        let i1 = ((est.t_s / DT) as usize).min(drive.truth.len() - 1);
                        let dist: f64 = drive.truth[i0..i1]
                            .iter()
                            .map(|tr| tr.speed_mps.abs() * DT)
                            .sum();
                        if std::env::var("DRIFT_VERBOSE").is_ok() {
                            eprintln!(
                                "end {b} est t {} mode {:?} err {err} truth t {}",
                                est.t_s, est.mode, tr.t_s
                            );
                        }
                        sc.ends.push((err, dist));
                    }
                    false
                } else {
                    true
                }
            });
        }
        nav.push(input);
        ti += 1;
    }
    let _ = ti;
    sc
}

/// Outage windows of `len_s` every `period_s` from `first_s` while before `end_s`.
pub fn outage_windows(first_s: f64, len_s: f64, period_s: f64, end_s: f64) -> Vec<(f64, f64)> {
    let mut w = Vec::new();
    let mut t = first_s;
    while t + len_s < end_s - 5.0 {
        w.push((t, t + len_s));
        t += period_s;
    }
    w
}

pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

pub fn p95(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        f64::NAN
    } else {
        v[((v.len() as f64 * 0.95).ceil() as usize)
            .saturating_sub(1)
            .min(v.len() - 1)]
    }
}
