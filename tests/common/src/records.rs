//! A record-level generator for the hazard tests: a scripted drive (from `drive.rs`'s exact
//! integrator) turned into the raw `Record`s a logger writes — magnetometer in µT from the
//! World Magnetic Model field at the place, accelerometer specific force, gyroscope, wheel
//! speed and GNSS fixes with UTC — so that the tests go through `Pipeline` (compass chain,
//! declination from the model, health checks) and `Fusion`, and a runner that checks the
//! invariants after every record.
//!
//! Faults are injected by editing the generated records (the tests do it in the open).

use crate::drive::{self, Phase, Truth};
use chrono::{DateTime, Duration, NaiveDate, TimeZone, Utc};
use deadreckon::DeadReckoner;
use deadreckon::compass::{ExpectedField, wmm_field};
use deadreckon::filter::{
    Counters, Estimate, Fusion, FusionSettings, Input, Learned, Navigator, Outcome,
};
use deadreckon::gnss::GnssFix;
use deadreckon::log::Record;
use deadreckon::pipeline::{Pipeline, PipelineConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::cell::RefCell;
use std::rc::Rc;

/// Sensor rates and noise of the generated log.
#[derive(Debug, Clone)]
pub struct Rates {
    pub mag_hz: f64,
    pub acc_hz: f64,
    pub gyr_hz: f64,
    pub spd_hz: f64,
    pub gnss_hz: f64,
    pub mag_noise_ut: f64,
    pub acc_noise_mps2: f64,
    pub gyr_noise_rad_s: f64,
    pub spd_noise_mps: f64,
    pub gnss_noise_m: f64,
    pub gnss_sigma_m: f64,
    /// Intervals without any GNSS fix, s.
    pub outages: Vec<(f64, f64)>,
}

impl Default for Rates {
    fn default() -> Self {
        Self {
            mag_hz: 50.0,
            acc_hz: 50.0,
            gyr_hz: 50.0,
            spd_hz: 20.0,
            gnss_hz: 1.0,
            mag_noise_ut: 0.1,
            acc_noise_mps2: 0.02,
            gyr_noise_rad_s: 0.05f64.to_radians(),
            spd_noise_mps: 0.03,
            gnss_noise_m: 0.5,
            gnss_sigma_m: 1.5,
            outages: Vec::new(),
        }
    }
}

/// The date of every generated drive (inside WMM2025).
pub fn day() -> NaiveDate {
    NaiveDate::from_ymd_opt(2026, 6, 15).unwrap()
}

/// UTC at drive time `t_s` (the drive starts 12:00:00).
pub fn utc_at(t_s: f64) -> DateTime<Utc> {
    let t0 = Utc.from_utc_datetime(&day().and_hms_opt(12, 0, 0).unwrap());
    t0 + Duration::microseconds((t_s * 1e6).round() as i64)
}

/// The model field at the drive's origin.
pub fn field() -> ExpectedField {
    let o = drive::origin();
    wmm_field(o.origin().lat_deg, o.origin().lon_deg, 520.0, day()).unwrap()
}

/// Body-frame magnetometer reading (µT) of a level vehicle at true heading `psi_rad`.
pub fn mag_ut(f: &ExpectedField, psi_rad: f64) -> [f64; 3] {
    let m = psi_rad - f.declination_deg.to_radians();
    let h = f.horizontal_nt / 1000.0;
    let z = f.total_nt / 1000.0 * f.inclination_deg.to_radians().sin();
    [h * m.cos(), -h * m.sin(), z]
}

fn tick(t: f64, hz: f64) -> bool {
    let k = (t * hz).round();
    (t - k / hz).abs() < 0.5 * drive::DT
}

fn in_any(t: f64, w: &[(f64, f64)]) -> bool {
    w.iter().any(|&(a, b)| t >= a && t < b)
}

/// The records of a truth track, in time order (same-time records: speed, gyro, acc, mag, fix).
pub fn records(truth: &[Truth], r: &Rates, seed: u64) -> Vec<Record> {
    let frame = drive::origin();
    let fld = field();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n01 = Normal::new(0.0, 1.0).unwrap();
    let mut g = move || n01.sample(&mut rng);
    let mut out = Vec::new();
    for tr in truth {
        let t = tr.t_s;
        if tick(t, r.spd_hz) {
            out.push(Record::Spd {
                t_s: t,
                mps: tr.speed_mps + r.spd_noise_mps * g(),
            });
        }
        if tick(t, r.gyr_hz) {
            out.push(Record::Gyr {
                t_s: t,
                rad_s: [
                    r.gyr_noise_rad_s * g(),
                    r.gyr_noise_rad_s * g(),
                    tr.yaw_rate_rad_s + r.gyr_noise_rad_s * g(),
                ],
            });
        }
        if tick(t, r.acc_hz) {
            // Specific force of a level car: forward acceleration on x, centripetal v·ω on
            // y (turning right pushes the sensor's reading to +y), gravity reaction on z.
            out.push(Record::Acc {
                t_s: t,
                mps2: [
                    tr.accel_mps2 + r.acc_noise_mps2 * g(),
                    tr.speed_mps * tr.yaw_rate_rad_s + r.acc_noise_mps2 * g(),
                    -9.80665 + r.acc_noise_mps2 * g(),
                ],
            });
        }
        if tick(t, r.mag_hz) {
            let m = mag_ut(&fld, tr.heading_rad);
            out.push(Record::Mag {
                t_s: t,
                ut: [
                    m[0] + r.mag_noise_ut * g(),
                    m[1] + r.mag_noise_ut * g(),
                    m[2] + r.mag_noise_ut * g(),
                ],
            });
        }
        if tick(t, r.gnss_hz) && !in_any(t, &r.outages) {
            let e = tr.e_m + r.gnss_noise_m * g();
            let n = tr.n_m + r.gnss_noise_m * g();
            let (lat, lon) = frame.en_to_lat_lon(e, n);
            let mut f = GnssFix::new(t, lat, lon);
            f.utc = Some(utc_at(t));
            f.alt_m = Some(520.0);
            f.sigma_m = Some(r.gnss_sigma_m);
            f.sats = Some(9);
            f.hdop = Some(0.9);
            let ve = tr.speed_mps * tr.heading_rad.sin() + 0.05 * g();
            let vn = tr.speed_mps * tr.heading_rad.cos() + 0.05 * g();
            f.speed_mps = Some(ve.hypot(vn));
            f.course_deg = Some(deadreckon::angle::wrap_deg_360(ve.atan2(vn).to_degrees()));
            out.push(Record::Fix(f));
        }
    }
    out
}

pub fn straight(dur_s: f64, accel: f64) -> Phase {
    Phase {
        dur_s,
        accel_mps2: accel,
        yaw_rate_rad_s: 0.0,
    }
}

pub fn turn(deg: f64, rate_deg_s: f64) -> Phase {
    Phase {
        dur_s: (deg / rate_deg_s).abs(),
        accel_mps2: 0.0,
        yaw_rate_rad_s: rate_deg_s.to_radians() * deg.signum(),
    }
}

/// A warm-up that lets the filter learn the compass bias and the speed scale: accelerate to
/// 15 m/s, two gentle turns, straight. 60 s.
pub fn warm_up() -> Vec<Phase> {
    vec![
        straight(2.0, 0.0),
        straight(10.0, 1.5),
        straight(15.0, 0.0),
        turn(45.0, 9.0),
        straight(10.0, 0.0),
        turn(-45.0, 9.0),
        straight(13.0, 0.0),
    ]
}

/// Warm-up then `extra`, from heading `heading0_deg`.
pub fn track(extra: &[Phase], heading0_deg: f64) -> Vec<Truth> {
    let mut p = warm_up();
    p.extend_from_slice(extra);
    drive::integrate(&p, heading0_deg)
}

/// Truth at time `t_s` (the step at or just before it).
pub fn truth_at(truth: &[Truth], t_s: f64) -> Truth {
    let i = ((t_s / drive::DT).round() as usize)
        .saturating_sub(1)
        .min(truth.len() - 1);
    truth[i]
}

/// One record's fate.
#[derive(Debug, Clone)]
pub struct Step {
    pub index: usize,
    pub record: Record,
    pub input: Option<Input>,
    pub outcome: Option<Outcome>,
}

/// The result of a run.
pub struct Run {
    pub pipeline: Pipeline,
    pub fusion: Fusion,
    pub steps: Vec<Step>,
    /// The estimate after every record that produced an input (once initialised).
    pub estimates: Vec<Estimate>,
}

impl Run {
    /// Outcomes of inputs whose record time lies in `[a, b)` and that match `pick`.
    pub fn outcomes(&self, a: f64, b: f64, pick: impl Fn(&Input) -> bool) -> Vec<Outcome> {
        self.steps
            .iter()
            .filter(|s| {
                let t = s.record.t_s();
                t >= a && t < b
            })
            .filter_map(|s| match (&s.input, s.outcome) {
                (Some(i), Some(o)) if pick(i) => Some(o),
                _ => None,
            })
            .collect()
    }

    /// The latest estimate at or before `t_s`.
    pub fn estimate_at(&self, t_s: f64) -> Option<Estimate> {
        self.estimates
            .iter()
            .rev()
            .find(|e| e.t_s <= t_s + 1e-9)
            .copied()
    }
}

pub fn is_fix(i: &Input) -> bool {
    matches!(i, Input::Fix(_))
}
pub fn is_heading(i: &Input) -> bool {
    matches!(i, Input::Heading(_))
}
pub fn is_speed(i: &Input) -> bool {
    matches!(i, Input::Speed { .. })
}

/// Cholesky succeeds: symmetric positive definite.
pub fn is_spd(p: &deadreckon::filter::StateCovariance) -> bool {
    let sym = (0..p.nrows()).all(|i| {
        (0..p.ncols()).all(|j| (p[(i, j)] - p[(j, i)]).abs() <= 1e-9 * (1.0 + p[(i, j)].abs()))
    });
    sym && p.clone_owned().cholesky().is_some()
}

/// A navigator that tells the test what it was given: every input and its outcome go to a
/// log shared with the test (not restored when the dead reckoner re-fuses records, so a run
/// that re-fused anything is refused by the runners).
#[derive(Debug, Clone)]
pub struct Recording<N> {
    pub inner: N,
    pub log: Rc<RefCell<Vec<(Input, Outcome)>>>,
}

impl<N: Navigator> Recording<N> {
    pub fn new(inner: N) -> Self {
        Self {
            inner,
            log: Rc::default(),
        }
    }
}

impl<N: Navigator> Navigator for Recording<N> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn push(&mut self, input: &Input) -> Outcome {
        let o = self.inner.push(input);
        self.log.borrow_mut().push((input.clone(), o));
        o
    }
    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        self.inner.estimate(t_s)
    }
    fn counters(&self) -> Counters {
        self.inner.counters()
    }
    fn learned(&self) -> Option<Learned> {
        self.inner.learned()
    }
}

/// Records → [`DeadReckoner`] (pipeline and fusion) over `records`, asserting the invariants
/// after every record: the state finite, P symmetric positive definite, every estimate finite
/// with a mode.
pub fn run_with(records: &[Record], pcfg: PipelineConfig, fs: FusionSettings) -> Run {
    let nav = Recording::new(Fusion::new(fs).expect("fusion"));
    let log = nav.log.clone();
    let mut dr = DeadReckoner::new(pcfg, nav).expect("pipeline");
    let mut steps = Vec::with_capacity(records.len());
    let mut estimates = Vec::new();
    for (index, r) in records.iter().enumerate() {
        let before = log.borrow().len();
        let outcome = dr.push(r);
        let fusion = &dr.navigator().inner;
        let input = log.borrow().get(before).map(|(i, _)| i.clone());
        if input.is_some() {
            if let Some(st) = fusion.state() {
                assert!(
                    st.x.iter().all(|v| v.is_finite()),
                    "state not finite after record {index}: {r:?}"
                );
                assert!(is_spd(&st.p), "P not SPD after record {index}: {r:?}");
                let e = fusion
                    .estimate(st.t_s)
                    .unwrap_or_else(|| panic!("no estimate after record {index}"));
                assert!(e.radius95_m.is_finite() && e.radius95_m > 0.0);
                estimates.push(e);
            }
        }
        steps.push(Step {
            index,
            record: r.clone(),
            outcome: input.as_ref().map(|_| outcome),
            input,
        });
    }
    let order = dr.stats().order;
    assert_eq!(
        order.refused, 0,
        "the generated records are in time order: {order:?}"
    );
    let s = dr.pipeline().stats();
    // Pipeline accounting: every record is an input, a truth or a counted drop.
    assert_eq!(
        s.records,
        s.inputs + s.truths + s.dropped(),
        "pipeline accounting: {s:?}"
    );
    Run {
        pipeline: dr.pipeline().clone(),
        fusion: dr.navigator().inner.clone(),
        steps,
        estimates,
    }
}

/// The filter's settings for the generated logs: the defaults, except that the fixes are
/// stamped with the instant they describe (no receiver latency).
pub fn settings() -> FusionSettings {
    FusionSettings {
        gnss_latency_s: 0.0,
        ..FusionSettings::default()
    }
}

pub fn run(records: &[Record]) -> Run {
    run_with(records, PipelineConfig::default(), settings())
}

/// Horizontal error of an estimate against the truth, m.
pub fn error_m(e: &Estimate, truth: &[Truth]) -> f64 {
    let tr = truth_at(truth, e.t_s);
    let (x, y) = drive::origin().lat_lon_to_en(e.lat_deg, e.lon_deg);
    (x - tr.e_m).hypot(y - tr.n_m)
}

/// Largest position error of the run's estimates with `a <= t < b`, m.
pub fn max_err(r: &Run, truth: &[Truth], a: f64, b: f64) -> f64 {
    r.estimates
        .iter()
        .filter(|e| e.t_s >= a && e.t_s < b)
        .map(|e| error_m(e, truth))
        .fold(0.0, f64::max)
}

/// Heading error of an estimate against the truth, degrees in (−180, 180].
pub fn heading_error_deg(e: &Estimate, truth: &[Truth]) -> f64 {
    let tr = truth_at(truth, e.t_s);
    deadreckon::angle::wrap_deg_180(e.heading_deg - tr.heading_rad.to_degrees())
}
