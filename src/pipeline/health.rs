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
//!
//! A dropped sample vouches for nothing: a wheel speed dropped as `speed_disagrees_gnss` is
//! not used to judge the next fix, and a stale fix's speed is not used to judge the wheel.
//! A stream with NaN thresholds in its settings simply never trips the check concerned.

use crate::geodesy::horizontal_distance_m;
use crate::gnss::GnssFix;
use crate::units::STANDARD_GRAVITY_MPS2;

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
            acc_full_scale_mps2: 16.0 * STANDARD_GRAVITY_MPS2,
            gyr_full_scale_rad_s: 2000f64.to_radians(),
            mag_clip_ut: 200.0,
            acc_clip_mps2: 1.5 * STANDARD_GRAVITY_MPS2,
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

    #[inline]
    fn check(
        &mut self,
        v: &[f64; 3],
        full_scale: f64,
        clip: f64,
        cfg: &HealthConfig,
    ) -> Option<Fault> {
        // The tests below run on every sample of three streams (hundreds a second): written
        // as plain boolean arithmetic over the three axes, without short-circuits.
        let invalid_abs = cfg.invalid_factor * full_scale;
        let mut invalid = false;
        for x in v {
            invalid |= !x.is_finite() | (x.abs() > invalid_abs);
        }
        if invalid {
            // Not a reading at all: it does not count towards the repeats either.
            return Some(Fault::Invalid);
        }
        let same_axes = match self.last {
            Some(l) => [l[0] == v[0], l[1] == v[1], l[2] == v[2]],
            None => [false; 3],
        };
        self.repeats = if same_axes[0] & same_axes[1] & same_axes[2] {
            self.repeats.saturating_add(1)
        } else {
            1
        };
        for (r, same) in self.axis_repeats.iter_mut().zip(same_axes) {
            *r = if same { r.saturating_add(1) } else { 1 };
        }
        self.last = Some(*v);
        let was_healthy = self.is_healthy();
        let clip_samples = cfg.clip_samples.max(1);
        let mut saturated = false;
        for (x, r) in v.iter().zip(self.axis_repeats) {
            let a = x.abs();
            saturated |= (a >= full_scale) | ((a >= clip) & (r >= clip_samples));
        }
        let fault = if self.repeats >= cfg.stuck_samples.max(1) {
            Some(Fault::Stuck)
        } else if saturated {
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
        let c = &self.cfg;
        match s {
            Stream::Mag => self.mag.check(v, c.mag_full_scale_ut, c.mag_clip_ut, c),
            Stream::Acc => self.acc.check(v, c.acc_full_scale_mps2, c.acc_clip_mps2, c),
            Stream::Gyr => self
                .gyr
                .check(v, c.gyr_full_scale_rad_s, c.gyr_clip_rad_s, c),
        }
    }

    /// Checks a wheel speed, m/s; `Some` drops it.
    pub fn wheel_speed(&mut self, t_s: f64, mps: f64) -> Option<Fault> {
        if !mps.is_finite() || !t_s.is_finite() || mps.abs() > self.cfg.max_wheel_speed_mps {
            return Some(Fault::Invalid);
        }
        let gnss_moving = self.last_gnss_speed.is_some_and(|(tf, v)| {
            let age = t_s - tf;
            (0.0..=self.cfg.gnss_recent_s).contains(&age) && v >= self.cfg.gnss_moving_mps
        });
        if gnss_moving && mps.abs() < self.cfg.wheel_stopped_mps {
            // Dropped: it does not vouch for the fixes either.
            return Some(Fault::SpeedDisagreesGnss);
        }
        self.last_wheel = Some((t_s, mps));
        None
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
        let prev = self.last_fix.replace((f.t_s, f.lat_deg, f.lon_deg));
        let stale = prev.is_some_and(|p| self.is_stale(f, p, own_speed));
        if stale {
            // A stale fix's speed is as stale as its position.
            return Some(Fault::StaleFix);
        }
        if let Some(v) = own_speed {
            self.last_gnss_speed = Some((f.t_s, v));
        }
        None
    }

    /// Whether `f` repeats the previous fix `(t, lat, lon)` although the vehicle moves.
    fn is_stale(&self, f: &GnssFix, prev: (f64, f64, f64), own_speed: Option<f64>) -> bool {
        let (t0, lat0, lon0) = prev;
        let dt = f.t_s - t0;
        if dt <= 0.0 {
            return false;
        }
        let wheel = self
            .last_wheel
            .filter(|(tw, _)| (f.t_s - tw).abs() <= self.cfg.wheel_recent_s)
            .map(|(_, v)| v.abs());
        let Some(speed) = wheel.or(own_speed) else {
            return false;
        };
        // The distance (a local frame: trigonometry) only when the vehicle should have moved.
        speed * dt >= self.cfg.stale_min_motion_m
            && horizontal_distance_m(lat0, lon0, f.lat_deg, f.lon_deg) <= self.cfg.stale_fix_max_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stuck_after_n_identical_samples_and_recovers_on_change() {
        let mut h = HealthMonitor::default();
        let v = [20.0, -3.0, 44.0];
        for i in 1..100 {
            assert_eq!(h.sample(Stream::Mag, &v), None, "sample {i}");
        }
        assert_eq!(h.sample(Stream::Mag, &v), Some(Fault::Stuck));
        assert_eq!(h.mag.status, Status::Stuck);
        assert_eq!(h.sample(Stream::Mag, &v), Some(Fault::Stuck));
        assert_eq!((h.mag.stuck_samples, h.mag.episodes), (2, 1));
        assert_eq!(h.sample(Stream::Mag, &[20.1, -3.0, 44.0]), None);
        assert!(h.mag.is_healthy());
        assert!(h.acc.is_healthy() && h.gyr.status == Status::Unknown);
    }

    #[test]
    fn full_scale_and_clipped_axis_are_saturated() {
        let mut h = HealthMonitor::default();
        let fs = HealthConfig::default().acc_full_scale_mps2;
        assert_eq!(
            h.sample(Stream::Acc, &[fs, 0.0, -9.8]),
            Some(Fault::Saturated)
        );
        assert_eq!(h.sample(Stream::Acc, &[0.1, 0.0, -9.8]), None);
        // x pinned at 2 g while y moves: clipped after 20 readings.
        let mut faults = 0;
        for i in 0..30 {
            if h.sample(Stream::Acc, &[19.6133, 0.01 * i as f64, -9.8])
                .is_some()
            {
                faults += 1;
            }
        }
        assert_eq!(faults, 11);
        assert_eq!(h.acc.episodes, 2);
        // A small axis value repeating (a quantised zero) is not clipping.
        for i in 0..30 {
            assert_eq!(h.sample(Stream::Gyr, &[0.0, 0.0, 0.001 * i as f64]), None);
        }
    }

    #[test]
    fn impossible_values_are_invalid_and_do_not_count_as_repeats() {
        let mut h = HealthMonitor::default();
        for bad in [f64::NAN, f64::INFINITY, 1e300] {
            assert_eq!(
                h.sample(Stream::Gyr, &[0.0, bad, 0.0]),
                Some(Fault::Invalid)
            );
        }
        assert_eq!(h.gyr.status, Status::Unknown);
        assert_eq!(h.wheel_speed(0.0, 1e300), Some(Fault::Invalid));
        assert_eq!(h.wheel_speed(0.0, -f64::INFINITY), Some(Fault::Invalid));
        assert_eq!(h.wheel_speed(0.0, -3.0), None);
    }

    fn fix(t: f64, lat: f64, speed: Option<f64>) -> GnssFix {
        let mut f = GnssFix::new(t, lat, 11.0);
        f.speed_mps = speed;
        f
    }

    #[test]
    fn repeated_position_while_moving_is_stale() {
        let mut h = HealthMonitor::default();
        assert_eq!(h.fix(&fix(0.0, 48.0, Some(15.0))), None);
        // Moved 15 m: fine.
        assert_eq!(h.fix(&fix(1.0, 48.000135, Some(15.0))), None);
        // Same position 1 s later at 15 m/s (the fix's own speed): stale.
        assert_eq!(
            h.fix(&fix(2.0, 48.000135, Some(15.0))),
            Some(Fault::StaleFix)
        );
        // A stopped wheel while the (last good) fix said 15 m/s is itself dropped, and does
        // not vouch for the next repeat.
        assert_eq!(h.wheel_speed(2.5, 0.0), Some(Fault::SpeedDisagreesGnss));
        assert_eq!(
            h.fix(&fix(3.0, 48.000135, Some(15.0))),
            Some(Fault::StaleFix)
        );
        // Later the wheel is believed: a repeated position is just a parked car.
        assert_eq!(h.wheel_speed(5.0, 0.0), None);
        assert_eq!(h.fix(&fix(5.5, 48.000135, Some(15.0))), None);
        // 10 Hz at 3 m/s: 0.3 m expected, below the 3 m threshold: not judged.
        assert_eq!(h.wheel_speed(5.55, 3.0), None);
        assert_eq!(h.fix(&fix(5.6, 48.000135, None)), None);
    }

    #[test]
    fn stopped_wheel_while_gnss_moves_disagrees() {
        let mut h = HealthMonitor::default();
        assert_eq!(h.fix(&fix(0.0, 48.0, Some(15.0))), None);
        assert_eq!(h.wheel_speed(0.5, 0.0), Some(Fault::SpeedDisagreesGnss));
        assert_eq!(h.wheel_speed(0.6, 14.9), None);
        // The fix is too old to judge.
        assert_eq!(h.wheel_speed(2.0, 0.0), None);
        // GNSS slow: a stopped wheel is believed.
        assert_eq!(h.fix(&fix(3.0, 48.0, Some(0.3))), None);
        assert_eq!(h.wheel_speed(3.1, 0.0), None);
    }
}
