//! From log records to navigator inputs: the compass chain for magnetometer samples, yaw rate
//! from the gyro, speed, fixes; ground truth set aside.
//!
//! Policy lives here, not in the filter: which accelerometer sample goes with which
//! magnetometer sample, when the World Magnetic Model is consulted, how often a heading is
//! emitted. The maths stays in [`crate::compass`] and [`crate::filter`].
//!
//! Records come in time order (the [`DeadReckoner`](super::DeadReckoner) sees to it);
//! nothing here looks ahead.

use super::gravity::GravityYaw;
use super::heading_rate::HeadingRate;
use super::health::{Fault, HealthConfig, HealthMonitor, Stream};
use super::mounting::{MountEstimator, MountMode, MountSettings, MountState, Mounting};
use super::standstill::StandstillDetector;
use crate::calibration::{OnlineCalibrator, OnlineSettings};
use crate::compass::{Compass, CompassConfig, CompassError, Declination, Heading, wmm_field};
use crate::filter::{AccelObs, HeadingObs, Input};
use crate::geodesy::horizontal_distance_m;
use crate::gnss::{GnssFix, PLAUSIBLE_ALT_M};
use crate::sample::{Record, Truth};
use chrono::{DateTime, Duration, Utc};

/// Time constant of the low-pass on the differentiated speed (the longitudinal acceleration
/// taken out of the accelerometer before the compass's tilt), s.
const ACCEL_LONG_TAU_S: f64 = 0.3;
/// Speed samples further apart than this give no acceleration (it is reset to 0), s.
const ACCEL_LONG_MAX_GAP_S: f64 = 2.0;

/// Settings of the record → input conversion. Units in the names; defaults documented.
#[derive(Debug, Clone)]
pub struct PipelineConfig {
    /// The compass: iron correction and, when the user knows it, a fixed declination.
    /// Without a fixed declination the World Magnetic Model is evaluated at the first fix
    /// that carries a date, and again after moving `wmm_refresh_m`.
    pub compass: CompassConfig,
    /// 1σ of a compass heading given to the filter, degrees. Default 3°.
    pub heading_sigma_deg: f64,
    /// 1σ of a heading sentence (HDG/HDT/...) given to the filter, degrees. Default 2°.
    pub heading_sentence_sigma_deg: f64,
    /// At most one compass heading per this interval, s (compass errors are correlated in
    /// time; feeding every 100 Hz sample would make the filter overconfident). Default 0.2 s.
    pub heading_interval_s: f64,
    /// An accelerometer sample older than this is not paired with a magnetometer sample, s.
    /// Default 0.1 s.
    pub accel_max_age_s: f64,
    /// Remove the vehicle's own acceleration (speed change, speed × yaw rate) from the
    /// accelerometer before levelling. Default true.
    pub remove_vehicle_accel: bool,
    /// Distance after which the World Magnetic Model is evaluated again, m. Default 20 km.
    pub wmm_refresh_m: f64,
    /// Track hard-iron drift while driving (`calibration::online`), learning only from
    /// samples whose |B| and dip agree with the World Magnetic Model. Needs a calibration
    /// that outputs µT (`compass.check_field_magnitude`); without one every sample is off
    /// the model and nothing is learned. Default off: on the simulated drives a fitted
    /// calibration stays right, and the tracker's small steps on anomalies inside the gate
    /// (bridges, trucks) cost more than they gain (60 s outages, median d/S 0.82 % → 0.95 %).
    pub online_hard_iron: Option<OnlineSettings>,
    /// Sensor health checks (stuck, saturated, stale fixes, wheel vs GNSS): `crate::pipeline::health`.
    pub health: HealthConfig,
    /// Take the yaw rate as the gyro vector projected on the down direction found from the
    /// (low-passed) accelerometer, `−ω·f̂` (`f` the specific force, which points up), instead
    /// of the body-frame gyro z. This works whatever the sensor's orientation (a phone in a
    /// holder, no `--mount`), because the gyro and the accelerometer share one frame; before
    /// the first accelerometer sample, and for logs without one, gyro z is used. Default
    /// false (see [`GravityYaw`]).
    pub yaw_from_gravity: bool,
    /// Time constant of the low-pass on the accelerometer that gives the gravity direction
    /// for [`yaw_from_gravity`](Self::yaw_from_gravity), s. Default 2 s.
    pub gravity_time_constant_s: f64,
    /// How far back in time a record may arrive, behind the newest one, and still be fused
    /// at its own time by a [`DeadReckoner`](super::DeadReckoner), s. Older records are
    /// counted `late` and not used. Default 1.5 s: a receiver's cycle, a phone app's fix
    /// that lags its row by a second, a receiver latency.
    pub reorder_window_s: f64,
    /// The sensor mounting: estimated from the data (default) or fixed
    /// (`super::mounting`).
    pub mount: MountMode,
    /// Settings of the mounting estimator.
    pub mount_settings: MountSettings,
    /// Without a speed sensor (no speed record in the last 2 s, or one demoted), hand each
    /// accelerometer sample on to the navigator as an [`Input::Accel`]: its forward axis
    /// carries the speed through an outage, and its stops ([`StandstillDetector`]) make
    /// zero-velocity updates. Only once the mounting is known (given, found, or a log in
    /// the body frame): a provisional mounting's forward axis is arbitrary. Default true.
    pub accel_speed: bool,
}

impl Default for PipelineConfig {
    fn default() -> Self {
        Self {
            compass: CompassConfig::default(),
            heading_sigma_deg: 3.0,
            heading_sentence_sigma_deg: 2.0,
            heading_interval_s: 0.2,
            accel_max_age_s: 0.1,
            remove_vehicle_accel: true,
            wmm_refresh_m: 20_000.0,
            online_hard_iron: None,
            health: HealthConfig::default(),
            yaw_from_gravity: false,
            gravity_time_constant_s: 2.0,
            reorder_window_s: 1.5,
            mount: MountMode::Auto,
            mount_settings: MountSettings::default(),
            accel_speed: true,
        }
    }
}

/// What one record became.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// An input for the navigators.
    Input(Input),
    /// A ground-truth record (never fused).
    Truth(Truth),
}

/// Declares the reasons a record produces nothing once: the [`Dropped`] enum, a counter of
/// each in [`PipelineStats`] (the field named after it), and their sum.
macro_rules! drop_reasons {
    ($($(#[doc = $doc:literal])* $reason:ident => $field:ident,)*) => {
        /// Why a record produced nothing. Counted in [`PipelineStats`], a field each.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Dropped {
            $($(#[doc = $doc])* $reason,)*
        }

        impl Dropped {
            /// Every reason, in declaration order.
            pub const ALL: [Dropped; [$(Dropped::$reason),*].len()] = [$(Dropped::$reason),*];

            /// The reason's name: its counter's name in [`PipelineStats`].
            pub fn as_str(self) -> &'static str {
                match self {
                    $(Dropped::$reason => stringify!($field),)*
                }
            }
        }

        /// Counters of the conversion.
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct PipelineStats {
            /// Records seen: always `inputs + truths + dropped()`.
            pub records: u64,
            /// Inputs produced.
            pub inputs: u64,
            /// Truth records passed on.
            pub truths: u64,
            /// Headings flagged magnetically disturbed (still passed on, with the flag).
            pub disturbed: u64,
            /// Times the World Magnetic Model was evaluated.
            pub wmm_evaluations: u64,
            /// Magnetometer samples the online hard-iron tracker learned from.
            pub online_used: u64,
            $($(#[doc = $doc])* pub $field: u64,)*
        }

        impl PipelineStats {
            /// The records dropped for `why`.
            pub fn count(&self, why: Dropped) -> u64 {
                match why {
                    $(Dropped::$reason => self.$field,)*
                }
            }

            fn count_mut(&mut self, why: Dropped) -> &mut u64 {
                match why {
                    $(Dropped::$reason => &mut self.$field,)*
                }
            }
        }
    };
}

drop_reasons! {
    /// Accelerometer samples: kept for pairing with the magnetometer, not inputs themselves.
    Accelerometer => accelerometer,
    /// Magnetometer samples before the declination was known (no fix with a date yet, or
    /// only fixes dated outside the World Magnetic Model, after which headings go out
    /// magnetic).
    AwaitingField => awaiting_field,
    /// Magnetometer samples inside the heading interval of the previous heading.
    Decimated => decimated,
    /// Magnetometer samples without a usable heading (non-finite input, zero horizontal
    /// field).
    NoHeading => no_heading,
    /// Non-finite sensor values, or ones no sensor of the kind can report.
    InvalidSensor => invalid_sensor,
    /// Samples of a stuck sensor stream (`crate::pipeline::health`, hazard E7).
    Stuck => stuck,
    /// Saturated (full-scale or clipped) samples (`crate::pipeline::health`, hazard E7).
    Saturated => saturated,
    /// GNSS fixes repeating the previous position while the vehicle moves (hazard D3).
    StaleFix => stale_fix,
    /// Wheel speeds of zero while GNSS says the vehicle moves (hazard E8).
    SpeedDisagreesGnss => speed_disagrees_gnss,
    /// Sensor samples while the automatic mounting is not yet known
    /// ([`super::mounting::MountMode::Auto`]).
    AwaitingMount => awaiting_mount,
}

impl PipelineStats {
    /// Records that produced no input, by any reason (accelerometer samples included).
    pub fn dropped(&self) -> u64 {
        Dropped::ALL
            .iter()
            .fold(0u64, |a, &why| a.saturating_add(self.count(why)))
    }
}

/// The streaming record → input converter.
#[derive(Debug, Clone)]
pub struct Pipeline {
    cfg: PipelineConfig,
    compass: Compass,
    fixed_declination: bool,
    field_unavailable: bool,
    field_at: Option<(f64, f64)>,
    last_acc: Option<(f64, [f64; 3])>,
    last_speed: Option<(f64, f64)>,
    accel_long_mps2: f64,
    yaw_rate_rad_s: f64,
    last_gyr_t_s: f64,
    heading_rate: HeadingRate,
    online: Option<OnlineCalibrator>,
    online_pending: u32,
    last_heading_t_s: f64,
    utc_offset: Option<(f64, DateTime<Utc>)>,
    gravity: GravityYaw,
    stats: PipelineStats,
    health: HealthMonitor,
    mount_estimator: MountEstimator,
    standstill: StandstillDetector,
    demoted: Demoted,
}

/// The streams the navigator has demoted ([`Pipeline::set_demoted`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Demoted {
    speed: bool,
    gyro: bool,
    /// When they were last set, s.
    t_s: f64,
}

/// A speed sensor counts as present when a speed record came within this time, s.
pub(crate) const SPEED_HEARD_S: f64 = 2.0;

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Pipeline {
    /// A pipeline with the given settings.
    ///
    /// # Errors
    /// When the compass configuration is invalid.
    pub fn new(cfg: PipelineConfig) -> Result<Self, CompassError> {
        let compass = Compass::new(cfg.compass)?;
        Ok(Self {
            fixed_declination: cfg.compass.declination.is_some(),
            field_unavailable: false,
            compass,
            field_at: None,
            last_acc: None,
            last_speed: None,
            accel_long_mps2: 0.0,
            yaw_rate_rad_s: 0.0,
            last_gyr_t_s: f64::NEG_INFINITY,
            heading_rate: HeadingRate::default(),
            online: None,
            online_pending: 0,
            last_heading_t_s: f64::NEG_INFINITY,
            utc_offset: None,
            gravity: GravityYaw::default(),
            stats: PipelineStats::default(),
            health: HealthMonitor::new(cfg.health),
            mount_estimator: MountEstimator::new(cfg.mount_settings),
            standstill: StandstillDetector::default(),
            demoted: Demoted {
                t_s: f64::NEG_INFINITY,
                ..Demoted::default()
            },
            cfg,
        })
    }

    /// The counters so far.
    pub fn stats(&self) -> &PipelineStats {
        &self.stats
    }

    /// The sensor streams' health (`crate::pipeline::health`).
    pub fn health(&self) -> &HealthMonitor {
        &self.health
    }

    /// UTC at a time on the common clock, from the latest fix that carried UTC.
    pub fn utc_at(&self, t_s: f64) -> Option<DateTime<Utc>> {
        let (t0, u0) = self.utc_offset?;
        let dt_us = libm::round((t_s - t0) * 1e6);
        if !dt_us.is_finite() || dt_us.abs() > 1e15 {
            return None;
        }
        u0.checked_add_signed(Duration::microseconds(dt_us as i64))
    }

    /// The mounting in use: the given one, or the one found; the identity while an
    /// automatic mounting passes body-frame-looking samples unchanged (always, for a log
    /// without an accelerometer); `None` while an automatic mounting is still being learned.
    pub fn mounting(&self) -> Option<Mounting> {
        match self.cfg.mount {
            MountMode::Fixed(m) => Some(m),
            MountMode::Auto => match self.mount_estimator.settled() {
                Some(m) => Some(m),
                None => self
                    .mount_estimator
                    .looks_like_body_frame()
                    .then_some(Mounting::IDENTITY),
            },
        }
    }

    /// Whether the accelerometer carries the speed at `t_s`
    /// ([`PipelineConfig::accel_speed`]): no speed record heard lately, or the odometer
    /// demoted.
    fn accel_carries_speed(&self, t_s: f64) -> bool {
        let speed_heard = !self.demoted.speed
            && self
                .last_speed
                .is_some_and(|(ts, _)| t_s - ts <= SPEED_HEARD_S);
        self.cfg.accel_speed && !speed_heard
    }

    /// Tells the pipeline which streams the navigator ignores for now (demoted: they
    /// disagree with GNSS, `docs/filter.md`): a demoted odometer leaves the speed to the
    /// accelerometer ([`PipelineConfig::accel_speed`]), and a demoted gyro's rate is no
    /// longer the turn rate taken out of the accelerometer before the compass's tilt (the
    /// heading rate is).
    pub fn set_demoted(&mut self, speed: bool, gyro: bool) {
        self.demoted.speed = speed;
        self.demoted.gyro = gyro;
    }

    /// Whether a fix at `t_s` is due to take the navigator's demotions
    /// ([`Self::set_demoted`]): a second after the last (they change only at fixes, and a
    /// second is soon enough; asking at every 10 Hz fix cost 1 % of a replay).
    pub fn demotions_due(&mut self, t_s: f64) -> bool {
        let due = !(t_s - self.demoted.t_s < 1.0 && t_s >= self.demoted.t_s);
        if due {
            self.demoted.t_s = t_s;
        }
        due
    }

    /// The mounting estimator (`super::mounting`).
    pub fn mount_estimator(&self) -> &MountEstimator {
        &self.mount_estimator
    }

    /// With a fixed mounting: what the data say instead, when they have settled on a mounting
    /// more than [`Mounting::CONTRADICTION_DEG`] from it or with other signs.
    pub fn mount_contradiction(&self) -> Option<Mounting> {
        let MountMode::Fixed(given) = self.cfg.mount else {
            return None;
        };
        let found = self.mount_estimator.settled()?;
        (!found.agrees_with(&given, Mounting::CONTRADICTION_DEG)).then_some(found)
    }

    /// The mounting for a sample of `stream` now; `None`: the sample waits (is dropped).
    fn mount_for(&self, stream: Stream) -> Option<Mounting> {
        if let Some(m) = self.mounting() {
            return Some(m);
        }
        match (self.mount_estimator.state(), stream) {
            (MountState::Level { provisional }, Stream::Gyr | Stream::Acc) => Some(provisional),
            _ => None,
        }
    }

    fn refresh_field(&mut self, lat_deg: f64, lon_deg: f64, alt_m: f64, utc: DateTime<Utc>) {
        if self.fixed_declination {
            return;
        }
        if let Some((la, lo)) = self.field_at {
            if surely_within(la, lo, lat_deg, lon_deg, self.cfg.wmm_refresh_m)
                || horizontal_distance_m(la, lo, lat_deg, lon_deg) < self.cfg.wmm_refresh_m
            {
                return;
            }
        }
        let Ok(field) = wmm_field(lat_deg, lon_deg, alt_m, utc.date_naive()) else {
            // Outside the bundled models (a 2018 log): headings stay magnetic, and the
            // filter's heading bias absorbs the declination.
            self.field_unavailable = true;
            return;
        };
        // Keep what the online tracker has learned so far.
        let mut cc = *self.compass.config();
        cc.declination = Some(Declination::from_deg(field.declination_deg));
        cc.expected = Some(field);
        if let (Some(settings), true) = (self.cfg.online_hard_iron, cc.check_field_magnitude) {
            self.online = OnlineCalibrator::new(cc.iron, &field, settings);
        }
        if let Ok(c) = Compass::new(cc) {
            self.compass = c;
            self.field_at = Some((lat_deg, lon_deg));
            self.stats.wmm_evaluations = self.stats.wmm_evaluations.saturating_add(1);
        }
    }

    fn drop(&mut self, why: Dropped) -> Result<Item, Dropped> {
        let c = self.stats.count_mut(why);
        *c = c.saturating_add(1);
        Err(why)
    }

    fn emit(&mut self, item: Item) -> Result<Item, Dropped> {
        match item {
            Item::Input(_) => self.stats.inputs = self.stats.inputs.saturating_add(1),
            Item::Truth(_) => self.stats.truths = self.stats.truths.saturating_add(1),
        }
        Ok(item)
    }

    /// Converts one record: an input or a truth, or why it produced none (counted by
    /// reason). Records must come in time order; [`DeadReckoner`](super::DeadReckoner)
    /// puts them in it.
    ///
    /// # Errors
    /// The reason the record produced no item ([`Dropped::Accelerometer`] for an
    /// accelerometer sample, which is kept for tilt).
    pub fn push(&mut self, r: &Record) -> Result<Item, Dropped> {
        self.stats.records = self.stats.records.saturating_add(1);
        match r {
            Record::Fix(f) => {
                if let Some(why) = self.health_fix(f) {
                    return self.drop(why);
                }
                if f.kind.is_gnss_position() {
                    self.mount_estimator
                        .push_fix(f.t_s, f.speed_mps, f.course_deg);
                }
                if let Some(u) = f.utc {
                    self.utc_offset = Some((f.t_s, u));
                    if f.kind.is_gnss_position() && f.lat_deg.is_finite() && f.lon_deg.is_finite() {
                        self.refresh_field(f.lat_deg, f.lon_deg, wmm_height_m(f), u);
                    }
                }
                self.emit(Item::Input(Input::Fix(f.clone())))
            }
            Record::Spd { t_s, mps } => {
                if !mps.is_finite() || !t_s.is_finite() {
                    return self.drop(Dropped::InvalidSensor);
                }
                if let Some(why) = self.health_speed(*t_s, *mps) {
                    return self.drop(why);
                }
                if let Some((t0, v0)) = self.last_speed {
                    let dt = t_s - t0;
                    if dt > 1e-3 && dt < ACCEL_LONG_MAX_GAP_S {
                        // Low-pass the differentiated speed.
                        let a = (mps - v0) / dt;
                        let k = (dt / ACCEL_LONG_TAU_S).min(1.0);
                        self.accel_long_mps2 += k * (a - self.accel_long_mps2);
                    } else if dt >= ACCEL_LONG_MAX_GAP_S {
                        self.accel_long_mps2 = 0.0;
                    }
                }
                self.last_speed = Some((*t_s, *mps));
                self.emit(Item::Input(Input::Speed {
                    t_s: *t_s,
                    mps: *mps,
                }))
            }
            Record::Gyr { t_s, rad_s } => {
                if !finite3(rad_s) || !t_s.is_finite() {
                    return self.drop(Dropped::InvalidSensor);
                }
                if let Some(why) = self.health_sample(Stream::Gyr, rad_s) {
                    return self.drop(why);
                }
                self.mount_estimator.push_gyr(rad_s);
                let Some(m) = self.mount_for(Stream::Gyr) else {
                    return self.drop(Dropped::AwaitingMount);
                };
                let rad_s = &m.apply_gyr(*rad_s);
                if self.accel_carries_speed(*t_s) {
                    self.standstill.push_gyr(*t_s, rad_s);
                }
                let yaw = if self.cfg.yaw_from_gravity {
                    self.gravity.yaw_rate(rad_s).unwrap_or(rad_s[2])
                } else {
                    rad_s[2]
                };
                self.yaw_rate_rad_s = yaw;
                self.last_gyr_t_s = *t_s;
                self.emit(Item::Input(Input::YawRate {
                    t_s: *t_s,
                    rad_s: yaw,
                }))
            }
            Record::Acc { t_s, mps2 } => {
                if !finite3(mps2) || !t_s.is_finite() {
                    return self.drop(Dropped::InvalidSensor);
                }
                if let Some(why) = self.health_sample(Stream::Acc, mps2) {
                    // Not paired with the magnetometer: its headings go without tilt
                    // (flagged `tilt_unreliable`).
                    self.last_acc = None;
                    return self.drop(why);
                }
                self.mount_estimator.push_acc(mps2);
                let Some(m) = self.mount_for(Stream::Acc) else {
                    self.last_acc = None;
                    return self.drop(Dropped::AwaitingMount);
                };
                let mps2 = &m.apply_acc(*mps2);
                self.last_acc = Some((*t_s, *mps2));
                let carries = self.accel_carries_speed(*t_s);
                if carries {
                    self.standstill.push_acc(*t_s, mps2);
                }
                if self.cfg.yaw_from_gravity {
                    self.gravity.push_accel(
                        *t_s,
                        *mps2,
                        self.yaw_rate_rad_s,
                        self.cfg.gravity_time_constant_s,
                    );
                }
                // Only with the forward axis known: a provisional mounting's is arbitrary.
                if carries && self.mounting().is_some() {
                    return self.emit(Item::Input(Input::Accel(AccelObs {
                        t_s: *t_s,
                        forward_mps2: mps2[0],
                        still: self.standstill.still(*t_s),
                    })));
                }
                self.drop(Dropped::Accelerometer)
            }
            Record::Mag { t_s, ut } => self.mag(*t_s, ut),
            Record::Heading {
                t_s,
                heading_deg,
                is_true,
            } => {
                let Ok(heading) = Heading::try_from_deg(*heading_deg, *is_true) else {
                    return self.drop(Dropped::InvalidSensor);
                };
                if !t_s.is_finite() {
                    return self.drop(Dropped::InvalidSensor);
                }
                self.emit(Item::Input(Input::Heading(HeadingObs {
                    t_s: *t_s,
                    heading,
                    sigma_deg: self.cfg.heading_sentence_sigma_deg,
                    flags: Default::default(),
                })))
            }
            Record::Truth(t) => self.emit(Item::Truth(*t)),
        }
    }

    /// Feeds the online hard-iron tracker; every 50 learned samples the compass takes its
    /// correction (rebuilding the compass per sample would cost more than the heading).
    fn track_hard_iron(&mut self, ut: &[f64; 3], acc: Option<[f64; 3]>) {
        let Some(online) = self.online.as_mut() else {
            return;
        };
        if online.update(*ut, acc).is_some_and(|o| o.used) {
            self.stats.online_used = self.stats.online_used.saturating_add(1);
            self.online_pending += 1;
            if self.online_pending >= 50 {
                self.online_pending = 0;
                let mut cc = *self.compass.config();
                cc.iron = *online.correction();
                if let Ok(c) = Compass::new(cc) {
                    self.compass = c;
                }
            }
        }
    }

    fn mag(&mut self, t_s: f64, ut: &[f64; 3]) -> Result<Item, Dropped> {
        if !finite3(ut) || !t_s.is_finite() {
            return self.drop(Dropped::InvalidSensor);
        }
        if let Some(why) = self.health_sample(Stream::Mag, ut) {
            return self.drop(why);
        }
        let Some(m) = self.mount_for(Stream::Mag) else {
            return self.drop(Dropped::AwaitingMount);
        };
        let ut = &m.apply_mag(*ut);
        if !self.fixed_declination && self.field_at.is_none() && !self.field_unavailable {
            return self.drop(Dropped::AwaitingField);
        }
        let acc = self
            .last_acc
            .filter(|(ta, _)| (t_s - ta).abs() <= self.cfg.accel_max_age_s)
            .map(|(_, a)| a);
        self.track_hard_iron(ut, acc);
        if t_s - self.last_heading_t_s < self.cfg.heading_interval_s {
            return self.drop(Dropped::Decimated);
        }
        let vehicle = if self.cfg.remove_vehicle_accel && acc.is_some() {
            let v = self.last_speed.map(|(_, v)| v).unwrap_or(0.0);
            Some([self.accel_long_mps2, v * self.turn_rate_rad_s(t_s), 0.0])
        } else {
            None
        };
        if t_s - self.last_gyr_t_s > GYRO_FRESH_S {
            // The level heading's rate: no loop through the tilt it corrects.
            if let Ok(Some(level)) = self.compass.heading(*ut, None, None).map(|r| r.magnetic) {
                self.heading_rate.push(t_s, level.deg());
            }
        }
        let Ok(reading) = self.compass.heading(*ut, acc, vehicle) else {
            return self.drop(Dropped::NoHeading);
        };
        let heading = match (reading.true_heading, reading.magnetic) {
            (Some(t), _) => Heading::True(t),
            (None, Some(m)) => Heading::Magnetic(m),
            (None, None) => return self.drop(Dropped::NoHeading),
        };
        if reading.flags.magnetic_disturbance {
            self.stats.disturbed = self.stats.disturbed.saturating_add(1);
        }
        self.last_heading_t_s = t_s;
        self.emit(Item::Input(Input::Heading(HeadingObs {
            t_s,
            heading,
            sigma_deg: self.cfg.heading_sigma_deg,
            flags: reading.flags,
        })))
    }
}

impl Pipeline {
    /// The vehicle's turn rate for the centripetal term of the tilt: the gyro's yaw rate while
    /// it reports, else the rate of the compass's own heading.
    fn turn_rate_rad_s(&self, t_s: f64) -> f64 {
        if t_s - self.last_gyr_t_s <= GYRO_FRESH_S && !self.demoted.gyro {
            self.yaw_rate_rad_s
        } else {
            self.heading_rate.rate_rad_s(t_s)
        }
    }
}

/// How long a gyro reading stands for the turn rate, s.
const GYRO_FRESH_S: f64 = 0.5;

// ------------------------------------------------------------------ health hooks (E1, E7, E8, D3)

fn dropped(f: Fault) -> Dropped {
    match f {
        Fault::Stuck => Dropped::Stuck,
        Fault::Saturated => Dropped::Saturated,
        Fault::Invalid => Dropped::InvalidSensor,
        Fault::StaleFix => Dropped::StaleFix,
        Fault::SpeedDisagreesGnss => Dropped::SpeedDisagreesGnss,
    }
}

/// Whether two points are surely closer than `limit_m` (half of it, by a bound that needs no
/// trigonometry), so that the exact [`horizontal_distance_m`] would say so too: it is called
/// at every fix, and this test settles nearly all of them. The horizontal distance through a
/// local frame is at most the ECEF chord, which is at most `R (|Δφ| + |Δλ|)` with `R` the
/// largest radius of curvature of the ellipsoid, `a / √(1 − e²)` = 6 399 594 m (taken as
/// 6.5e6); half the limit leaves a margin far beyond any rounding of either computation.
/// `false` (and so the exact test) for anything else: non-finite input, a limit that is not
/// a positive number, a difference across the ±180° meridian.
fn surely_within(a_lat: f64, a_lon: f64, b_lat: f64, b_lon: f64, limit_m: f64) -> bool {
    const R_MAX_M: f64 = 6.5e6;
    let span_rad = ((a_lat - b_lat).abs() + (a_lon - b_lon).abs()).to_radians();
    span_rad * R_MAX_M < 0.5 * limit_m
}

/// The height for the World Magnetic Model: the fix's height above the ellipsoid
/// ([`GnssFix::ellipsoidal_height_m`]: the altitude plus the geoid separation when the fix
/// has one) when its altitude is plausible ([`PLAUSIBLE_ALT_M`]), else 0 (hazard D9: an
/// absurd altitude must not cost the compass its declination).
fn wmm_height_m(f: &GnssFix) -> f64 {
    f.alt_m
        .filter(|h| h.is_finite() && PLAUSIBLE_ALT_M.contains(h))
        .and(f.ellipsoidal_height_m())
        .unwrap_or(0.0)
}

impl Pipeline {
    fn health_sample(&mut self, s: Stream, v: &[f64; 3]) -> Option<Dropped> {
        self.health.sample(s, v).map(dropped)
    }

    fn health_speed(&mut self, t_s: f64, mps: f64) -> Option<Dropped> {
        self.health.wheel_speed(t_s, mps).map(dropped)
    }

    fn health_fix(&mut self, f: &crate::gnss::GnssFix) -> Option<Dropped> {
        self.health.fix(f).map(dropped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(axis: [f64; 3], angle_rad: f64, v: [f64; 3]) -> [f64; 3] {
        // Rodrigues.
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let k = [axis[0] / n, axis[1] / n, axis[2] / n];
        let (s, c) = angle_rad.sin_cos();
        let kxv = [
            k[1] * v[2] - k[2] * v[1],
            k[2] * v[0] - k[0] * v[2],
            k[0] * v[1] - k[1] * v[0],
        ];
        let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
        [0, 1, 2].map(|i| v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c))
    }

    fn yaw_rates(cfg: &PipelineConfig, map: impl Fn([f64; 3]) -> [f64; 3]) -> Vec<f64> {
        // The samples as the sensor gives them: no mounting (this is about the gravity
        // projection, which needs none).
        let cfg = PipelineConfig {
            mount: MountMode::Fixed(Mounting::IDENTITY),
            ..cfg.clone()
        };
        let mut p = Pipeline::new(cfg).unwrap();
        let mut out = Vec::new();
        for i in 0..200 {
            let t = f64::from(i) * 0.05;
            // Level vehicle, gravity plus a little road noise; a right turn after 5 s.
            let noise = 0.05 * (f64::from(i) * 1.7).sin();
            let acc = [noise, -noise, -9.81];
            let w = if t < 5.0 { 0.0 } else { 0.2 };
            let gyr = [0.01 * noise, -0.02 * noise, w];
            let _ = p.push(&Record::Acc {
                t_s: t,
                mps2: map(acc),
            });
            if let Ok(Item::Input(Input::YawRate { rad_s, .. })) = p.push(&Record::Gyr {
                t_s: t,
                rad_s: map(gyr),
            }) {
                out.push(rad_s);
            }
        }
        out
    }

    #[test]
    fn gravity_yaw_is_independent_of_the_sensor_orientation() {
        let grav = PipelineConfig {
            yaw_from_gravity: true,
            ..PipelineConfig::default()
        };
        let body = yaw_rates(&grav, |v| v);
        // The body-frame result equals gyro z.
        let plain = yaw_rates(&PipelineConfig::default(), |v| v);
        for (a, b) in body.iter().zip(&plain) {
            assert!((a - b).abs() < 2e-4, "{a} vs {b}");
        }
        // A phone upright in a holder (x=-z,y=x,z=-y style) and an arbitrary tilt.
        for (axis, ang) in [
            ([1.0, 0.0, 0.0], 90.0_f64),
            ([0.3, -1.0, 0.4], 137.0),
            ([0.0, 1.0, 0.0], 180.0),
        ] {
            let turned = yaw_rates(&grav, |v| rot(axis, ang.to_radians(), v));
            let z_only = yaw_rates(&PipelineConfig::default(), |v| {
                rot(axis, ang.to_radians(), v)
            });
            assert_eq!(turned.len(), body.len());
            for (a, b) in turned.iter().zip(&body) {
                assert!((a - b).abs() < 1e-9, "{axis:?} {ang}: {a} vs {b}");
            }
            // Gyro z alone is wrong in these frames during the turn.
            let last = z_only.last().copied().unwrap_or(0.0);
            assert!((last - 0.2).abs() > 0.01, "{axis:?} {ang}: z gave {last}");
        }
    }

    #[test]
    fn gravity_yaw_falls_back_to_gyro_z_and_skips_bad_samples() {
        let mut g = GravityYaw::default();
        assert_eq!(g.yaw_rate(&[0.0, 0.0, 0.3]), None);
        // A bump far from g is not taken.
        g.push_accel(0.0, [0.0, 0.0, -30.0], 0.0, 2.0);
        assert_eq!(g.down(), None);
        g.push_accel(0.1, [0.0, -9.81, 0.0], 0.0, 2.0);
        let d = g.down().unwrap();
        assert!((d[1] - 1.0).abs() < 1e-12);
        // While turning the direction is held.
        g.push_accel(0.2, [9.81, 0.0, 0.0], 0.5, 2.0);
        assert_eq!(g.down().unwrap(), d);
        assert!((g.yaw_rate(&[0.0, 0.25, 0.0]).unwrap() - 0.25).abs() < 1e-12);
        // No accelerometer in the log: the pipeline uses gyro z.
        let mut p = Pipeline::new(PipelineConfig {
            yaw_from_gravity: true,
            ..PipelineConfig::default()
        })
        .unwrap();
        let got = p.push(&Record::Gyr {
            t_s: 1.0,
            rad_s: [0.1, 0.2, 0.3],
        });
        assert_eq!(
            got,
            Ok(Item::Input(Input::YawRate {
                t_s: 1.0,
                rad_s: 0.3
            }))
        );
    }

    #[test]
    fn the_wmm_height_is_above_the_ellipsoid() {
        let mut f = GnssFix::new(0.0, 48.1, 11.6);
        assert_eq!(wmm_height_m(&f), 0.0);
        f.alt_m = Some(520.0);
        assert_eq!(wmm_height_m(&f), 520.0);
        f.geoid_sep_m = Some(47.0);
        assert_eq!(wmm_height_m(&f), 567.0);
        // An absurd altitude is no height, whatever the separation.
        f.alt_m = Some(1e6);
        assert_eq!(wmm_height_m(&f), 0.0);
    }
}
