//! Sensor health (policy only, no filter maths): stuck and saturated sensor streams, values
//! no sensor can produce, stale GNSS fixes and a wheel speed that contradicts GNSS.
//!
//! The [`Pipeline`](crate::pipeline::Pipeline) asks the [`HealthMonitor`] about every record
//! before converting it; a faulty sample is dropped and counted in
//! [`PipelineStats`](crate::pipeline::PipelineStats) under its own reason, never silently.
//!
//! - **Stuck** (hazard E7): a magnetometer, accelerometer or gyroscope that repeats the same
//!   three values bit for bit for [`HealthConfig::stuck_samples`] samples in a row is stuck
//!   (a real MEMS sensor always shows a few counts of noise); from that sample on, the stream
//!   is unhealthy and every repeat is dropped, until a different sample arrives. The wheel
//!   speed is not checked this way: a CAN speed at steady cruise, or 0 while parked, repeats
//!   exactly and is still true.
//! - **Saturated** (E7): a sample with an axis at or beyond the sensor's full scale, or an
//!   axis pinned to one large value ([`HealthConfig::clip_samples`] identical readings in a
//!   row above the stream's clip level) while the other axes move: a clipped axis. Dropped;
//!   the stream is unhealthy while it lasts.
//! - **Invalid** (E1): a magnitude no sensor of the kind can report (beyond
//!   [`HealthConfig::invalid_factor`] × full scale, or a wheel speed beyond
//!   [`HealthConfig::max_wheel_speed_mps`]). Dropped as `invalid_sensor`, like NaN and inf:
//!   one such speed would otherwise poison the longitudinal acceleration that the compass's
//!   tilt correction removes.
//! - **Stale fix** (D3): a fix at the same position as the previous one (within
//!   [`HealthConfig::stale_fix_max_m`]) although the vehicle should have moved at least
//!   [`HealthConfig::stale_min_motion_m`] meanwhile (by the wheel speed, else by the fix's
//!   own speed over ground): the receiver repeats its last fix. Dropped as `stale_fix`.
//! - **Wheel speed contradicts GNSS** (E8): a wheel speed below
//!   [`HealthConfig::wheel_stopped_mps`] while a GNSS fix at most
//!   [`HealthConfig::gnss_recent_s`] old says the vehicle moves at
//!   [`HealthConfig::gnss_moving_mps`] or more. Dropped as `speed_disagrees_gnss` (a
//!   stopped wheel would also make the filter hold the turn rate at zero).

use crate::geodesy::horizontal_distance_m;
use crate::gnss::GnssFix;

/// Standard gravity, m/s².
const G_MPS2: f64 = 9.80665;

/// Health settings. Units in the names; defaults documented.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HealthConfig {
    /// Identical three-axis samples in a row that make a stream stuck. Default 100.
    pub stuck_samples: u32,
    /// Identical readings of one axis in a row, above the clip level, that mark the axis
    /// clipped (saturated). Default 20.
    pub clip_samples: u32,
    /// Magnetometer full scale per axis, µT. Default 4900 (the widest common range).
    pub mag_full_scale_ut: f64,
    /// Accelerometer full scale per axis, m/s². Default 16 g.
    pub acc_full_scale_mps2: f64,
    /// Gyroscope full scale per axis, rad/s. Default 2000 °/s.
    pub gyr_full_scale_rad_s: f64,
    /// Clip level of the magnetometer, µT (the Earth's field is below 70 µT). Default 200.
    pub mag_clip_ut: f64,
    /// Clip level of the accelerometer, m/s². Default 1.5 g (a ±2 g part pinned at its rail).
    pub acc_clip_mps2: f64,
    /// Clip level of the gyroscope, rad/s. Default 3 rad/s (a car yaws at most ~1 rad/s).
    pub gyr_clip_rad_s: f64,
    /// A value beyond this many times full scale is invalid, not saturated. Default 2.
    pub invalid_factor: f64,
    /// Fastest wheel speed read as a measurement, m/s; beyond is invalid. Default 150.
    pub max_wheel_speed_mps: f64,
    /// Two fixes closer than this are the same position (for stale-fix detection), m.
    /// Default 0.2 (above the 0.0001′ resolution of NMEA latitude, 0.19 m).
    pub stale_fix_max_m: f64,
    /// A repeated position is stale only if the vehicle should have moved at least this far
    /// since the previous fix, m. Default 3.
    pub stale_min_motion_m: f64,
    /// A wheel speed older than this is not used for the stale-fix test, s. Default 1.
    pub wheel_recent_s: f64,
    /// Wheel speeds below this count as "stopped" for the GNSS agreement test, m/s.
    /// Default 0.5.
    pub wheel_stopped_mps: f64,
    /// GNSS speed at or above which a stopped wheel contradicts it, m/s. Default 5.
    pub gnss_moving_mps: f64,
    /// A fix older than this is not used for the wheel agreement test, s. Default 1.5.
    pub gnss_recent_s: f64,
}

impl Default for HealthConfig {
    fn default() -> Self {
        Self {
            stuck_samples: 100,
            clip_samples: 20,
            mag_full_scale_ut: 4900.0,
            acc_full_scale_mps2: 16.0 * G_MPS2,
            gyr_full_scale_rad_s: 2000f64.to_radians(),
            mag_clip_ut: 200.0,
            acc_clip_mps2: 1.5 * G_MPS2,
            gyr_clip_rad_s: 3.0,
            invalid_factor: 2.0,
            max_wheel_speed_mps: 150.0,
            stale_fix_max_m: 0.2,
            stale_min_motion_m: 3.0,
            wheel_recent_s: 1.0,
            wheel_stopped_mps: 0.5,
            gnss_moving_mps: 5.0,
            gnss_recent_s: 1.5,
        }
    }
}

/// A three-axis sensor stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stream {
    /// Magnetometer.
    Mag,
    /// Accelerometer.
    Acc,
    /// Gyroscope.
    Gyr,
}

/// What is wrong with one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fault {
    /// The stream repeats one sample: stuck.
    Stuck,
    /// An axis at full scale, or pinned at one large value: saturated.
    Saturated,
    /// No sensor of the kind can report this (NaN, inf, far beyond full scale).
    Invalid,
    /// A GNSS fix that repeats the previous position while the vehicle moves.
    StaleFix,
    /// A wheel speed of zero while GNSS says the vehicle moves.
    SpeedDisagreesGnss,
}

/// The state of one stream after its latest sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Status {
    /// No sample yet.
    #[default]
    Unknown,
    /// The latest sample was usable.
    Healthy,
    /// Stuck: the latest samples are all the same.
    Stuck,
    /// Saturated: the latest sample is at full scale or clipped.
    Saturated,
}

/// Health of one three-axis stream, with its counters (they saturate).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StreamHealth {
    /// After the latest sample.
    pub status: Status,
    /// Samples dropped as stuck.
    pub stuck_samples: u64,
    /// Samples dropped as saturated.
    pub saturated_samples: u64,
    /// Times the stream became unhealthy (stuck or saturated after a healthy sample).
    pub episodes: u64,
    last: Option<[f64; 3]>,
    repeats: u32,
    axis_repeats: [u32; 3],
}

impl StreamHealth {
    /// Whether the latest sample was usable (or none came yet).
    pub fn is_healthy(&self) -> bool {
        matches!(self.status, Status::Healthy | Status::Unknown)
    }

    fn check(
        &mut self,
        v: &[f64; 3],
        full_scale: f64,
        clip: f64,
        cfg: &HealthConfig,
    ) -> Option<Fault> {
        if !v.iter().all(|x| x.is_finite())
            || v.iter().any(|x| x.abs() > cfg.invalid_factor * full_scale)
        {
            // Not a reading at all: it does not count towards the repeats either.
            return Some(Fault::Invalid);
        }
        match self.last {
            Some(l) if l == *v => self.repeats = self.repeats.saturating_add(1),
            _ => self.repeats = 1,
        }
        for (i, r) in self.axis_repeats.iter_mut().enumerate() {
            let same = self.last.is_some_and(|l| l[i] == v[i]);
            *r = if same { r.saturating_add(1) } else { 1 };
        }
        self.last = Some(*v);
        let was_healthy = self.is_healthy();
        let fault = if self.repeats >= cfg.stuck_samples.max(1) {
            Some(Fault::Stuck)
        } else if v.iter().any(|x| x.abs() >= full_scale)
            || v.iter()
                .zip(self.axis_repeats.iter())
                .any(|(x, r)| x.abs() >= clip && *r >= cfg.clip_samples.max(1))
        {
            Some(Fault::Saturated)
        } else {
            None
        };
        self.status = match fault {
            Some(Fault::Stuck) => {
                self.stuck_samples = self.stuck_samples.saturating_add(1);
                Status::Stuck
            }
            Some(_) => {
                self.saturated_samples = self.saturated_samples.saturating_add(1);
                Status::Saturated
            }
            None => Status::Healthy,
        };
        if was_healthy && !self.is_healthy() {
            self.episodes = self.episodes.saturating_add(1);
        }
        fault
    }
}

/// The health of every sensor stream and the GNSS/wheel consistency state.
#[derive(Debug, Clone, Default)]
pub struct HealthMonitor {
    cfg: HealthConfig,
    /// Magnetometer.
    pub mag: StreamHealth,
    /// Accelerometer.
    pub acc: StreamHealth,
    /// Gyroscope.
    pub gyr: StreamHealth,
    last_wheel: Option<(f64, f64)>,
    last_fix: Option<(f64, f64, f64)>,
    last_gnss_speed: Option<(f64, f64)>,
}

impl HealthMonitor {
    /// A monitor with the given settings.
    pub fn new(cfg: HealthConfig) -> Self {
        Self {
            cfg,
            ..Self::default()
        }
    }

    /// The settings.
    pub fn config(&self) -> &HealthConfig {
        &self.cfg
    }

    /// One stream's health.
    pub fn stream(&self, s: Stream) -> &StreamHealth {
        match s {
            Stream::Mag => &self.mag,
            Stream::Acc => &self.acc,
            Stream::Gyr => &self.gyr,
        }
    }

    /// Checks a three-axis sample (µT, m/s² or rad/s by stream); `Some` drops it.
    pub fn sample(&mut self, s: Stream, v: &[f64; 3]) -> Option<Fault> {
        let c = self.cfg;
        match s {
            Stream::Mag => self.mag.check(v, c.mag_full_scale_ut, c.mag_clip_ut, &c),
            Stream::Acc => self
                .acc
                .check(v, c.acc_full_scale_mps2, c.acc_clip_mps2, &c),
            Stream::Gyr => self
                .gyr
                .check(v, c.gyr_full_scale_rad_s, c.gyr_clip_rad_s, &c),
        }
    }

    /// Checks a wheel speed, m/s; `Some` drops it.
    pub fn wheel_speed(&mut self, t_s: f64, mps: f64) -> Option<Fault> {
        if !mps.is_finite() || !t_s.is_finite() || mps.abs() > self.cfg.max_wheel_speed_mps {
            return Some(Fault::Invalid);
        }
        self.last_wheel = Some((t_s, mps));
        let gnss_moving = self.last_gnss_speed.is_some_and(|(tf, v)| {
            let age = t_s - tf;
            (0.0..=self.cfg.gnss_recent_s).contains(&age) && v >= self.cfg.gnss_moving_mps
        });
        (gnss_moving && mps.abs() < self.cfg.wheel_stopped_mps).then_some(Fault::SpeedDisagreesGnss)
    }

    /// Checks a GNSS fix; `Some` drops it. Fixes that are not satellite positions pass (the
    /// filter labels and rejects them itself).
    pub fn fix(&mut self, f: &GnssFix) -> Option<Fault> {
        let usable = f.kind.is_gnss_position()
            && f.t_s.is_finite()
            && f.lat_deg.is_finite()
            && f.lon_deg.is_finite();
        if !usable {
            return None;
        }
        let own_speed = f.speed_mps.filter(|v| v.is_finite() && *v >= 0.0);
        if let Some(v) = own_speed {
            self.last_gnss_speed = Some((f.t_s, v));
        }
        let prev = self.last_fix.replace((f.t_s, f.lat_deg, f.lon_deg));
        let (t0, lat0, lon0) = prev?;
        let dt = f.t_s - t0;
        if dt <= 0.0 {
            return None;
        }
        let wheel = self
            .last_wheel
            .filter(|(tw, _)| (f.t_s - tw).abs() <= self.cfg.wheel_recent_s)
            .map(|(_, v)| v.abs());
        let speed = wheel.or(own_speed)?;
        let moved = horizontal_distance_m(lat0, lon0, f.lat_deg, f.lon_deg);
        (speed * dt >= self.cfg.stale_min_motion_m && moved <= self.cfg.stale_fix_max_m)
            .then_some(Fault::StaleFix)
    }
}
