//! A whole simulated drive: road, trajectory, every sensor, as time-ordered records.

use crate::calibration::{Calibration, CalibrationError, FitMethod, FitSettings, fit, fit_auto};
use crate::compass::{CompassConfig, DeclinationError, IronCorrection, wmm_field};
use crate::geodesy::{Geodetic, LocalFrame};
use crate::log::{Record, Truth};
use crate::sim::sensors::{
    Accelerometer, EarthField, GnssReceiver, Gyro, Magnetometer, SpeedSensor, earth_field,
    normal_gravity_mps2, stream,
};
use crate::sim::{Scenario, SimConfig, SimError, Trajectory, trajectory};
use core::fmt;

/// Random stream ids, one per consumer of randomness.
mod streams {
    pub(super) const ROAD: u64 = 0;
    pub(super) const MAG: u64 = 1;
    pub(super) const ACC: u64 = 2;
    pub(super) const GYRO: u64 = 3;
    pub(super) const SPEED: u64 = 4;
    pub(super) const GNSS: u64 = 5;
}

/// Phase offsets of the sensor clocks against the accelerometer's, s: real sensors are not
/// sampled at the same instant.
const MAG_PHASE_S: f64 = 0.004;
const SPD_PHASE_S: f64 = 0.008;
const GYR_PHASE_S: f64 = 0.002;

/// A simulated drive.
#[derive(Debug, Clone)]
pub struct SimDrive {
    /// The scenario.
    pub scenario: Scenario,
    /// The seed.
    pub seed: u64,
    /// The configuration it ran with.
    pub config: SimConfig,
    /// The true motion at the integration step.
    pub trajectory: Trajectory,
    /// The local frame the trajectory's east/north refer to.
    pub frame: LocalFrame,
    /// The WMM field at the start.
    pub field: EarthField,
    /// Every record, time-ordered: FIX, MAG, ACC, GYR, SPD and TRUTH.
    pub records: Vec<Record>,
    magnetometer: Magnetometer,
}

impl SimDrive {
    /// The TRUTH records.
    pub fn truths(&self) -> Vec<Truth> {
        self.records
            .iter()
            .filter_map(|r| match r {
                Record::Truth(t) => Some(*t),
                _ => None,
            })
            .collect()
    }

    /// The hard- and soft-iron correction that undoes this drive's magnetometer model
    /// exactly, `m = S⁻¹·(raw − h)`: what a perfect calibration of the vehicle would give.
    /// The board's small mounting misalignment is not part of it.
    pub fn exact_iron_correction(&self) -> IronCorrection {
        let s = crate::sim::sensors::m3(&self.config.mag.soft_iron)
            .try_inverse()
            .unwrap_or_else(nalgebra::Matrix3::identity);
        let mut soft_iron = [[0.0; 3]; 3];
        for (r, row) in soft_iron.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = s[(r, c)];
            }
        }
        IronCorrection {
            soft_iron,
            hard_iron: self.config.mag.hard_iron_ut,
        }
    }

    /// The compass calibration a user would get for this drive, the paper's way: a 2-D
    /// ellipse fit (scaled to the World Magnetic Model's field at the start) on its first
    /// [`CAL_FIT_S`] of magnetometer samples — the mixed drive's car-park circles — else the
    /// automatic choice ([`fit_auto`]) on the whole drive.
    ///
    /// Not the automatic choice on the first minutes: there it takes the little tilt of a
    /// car park for 3-D coverage and picks ellipsoid fits whose z hard iron is tens of µT
    /// off.
    ///
    /// # Errors
    /// [`SimCalibrationError::Model`] when the model has no field at the start,
    /// [`SimCalibrationError::Fit`] with the whole drive's fit error when neither fit
    /// succeeds.
    pub fn fitted_calibration(&self) -> Result<Calibration, SimCalibrationError> {
        let o = &self.config.origin;
        let expected = wmm_field(
            o.lat_deg,
            o.lon_deg,
            o.height_m,
            self.config.start_utc.date_naive(),
        )
        .map_err(SimCalibrationError::Model)?;
        let mag = |until_s: f64| -> Vec<[f64; 3]> {
            self.records
                .iter()
                .filter_map(|r| match r {
                    Record::Mag { t_s, ut } if *t_s <= until_s => Some(*ut),
                    _ => None,
                })
                .collect()
        };
        let settings = FitSettings::default();
        fit(
            &mag(CAL_FIT_S),
            FitMethod::Ellipse,
            Some(&expected),
            &settings,
        )
        .or_else(|_| fit_auto(&mag(f64::INFINITY), Some(&expected), &settings))
        .map_err(SimCalibrationError::Fit)
    }

    /// The compass settings of this drive's vehicle, calibrated as `how` says; the board's
    /// small mounting misalignment stays uncorrected either way. The field magnitude is
    /// checked when the correction outputs µT (always for [`SimCalibration::Exact`]).
    ///
    /// # Errors
    /// As [`SimDrive::fitted_calibration`], for [`SimCalibration::Fitted`].
    pub fn compass_config(
        &self,
        how: SimCalibration,
    ) -> Result<CompassConfig, SimCalibrationError> {
        let (iron, in_ut) = match how {
            SimCalibration::Exact => (self.exact_iron_correction(), true),
            SimCalibration::Fitted => {
                let cal = self.fitted_calibration()?;
                (cal.correction, cal.scaled_to_place)
            }
        };
        Ok(CompassConfig {
            iron,
            check_field_magnitude: in_ut,
            ..CompassConfig::default()
        })
    }

    /// As [`SimDrive::compass_config`], but a drive whose own samples cannot be fitted keeps
    /// an uncalibrated compass (no correction, no field-magnitude check; the online
    /// hard-iron tracker still runs) instead of failing: the drive is still one a user could
    /// have. The fit's error comes back beside it, for a warning.
    ///
    /// # Errors
    /// [`SimCalibrationError::Model`] when the model has no field at the start.
    pub fn compass_config_or_uncalibrated(
        &self,
        how: SimCalibration,
    ) -> Result<(CompassConfig, Option<CalibrationError>), SimCalibrationError> {
        match self.compass_config(how) {
            Ok(c) => Ok((c, None)),
            Err(SimCalibrationError::Fit(e)) => Ok((
                CompassConfig {
                    check_field_magnitude: false,
                    ..CompassConfig::default()
                },
                Some(e),
            )),
            Err(e) => Err(e),
        }
    }

    /// Magnitude of the external magnetic anomaly (tunnels, bridges, buildings, trucks) the
    /// magnetometer saw at `st`, µT.
    pub fn mag_anomaly_at(&self, st: &crate::sim::TruthState) -> f64 {
        let a = self.magnetometer.anomaly_ned_ut(st);
        (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
    }
}

/// [`SimDrive::fitted_calibration`] fits on the drive's first this many seconds, s.
pub const CAL_FIT_S: f64 = 180.0;

/// How a simulated vehicle's compass is calibrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimCalibration {
    /// Fitted on the drive's own samples, as a user would ([`SimDrive::fitted_calibration`]).
    Fitted,
    /// The simulator's own iron, a perfect calibration ([`SimDrive::exact_iron_correction`]).
    Exact,
}

/// Why a simulated drive's compass could not be calibrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimCalibrationError {
    /// The World Magnetic Model has no field at the drive's start.
    Model(DeclinationError),
    /// No fit succeeded.
    Fit(CalibrationError),
}

/// The `warning:` line for a simulated drive whose compass runs uncalibrated because its
/// fit failed ([`SimDrive::compass_config_or_uncalibrated`]).
pub fn uncalibrated_warning(seed: u64, fit_error: &CalibrationError) -> String {
    format!(
        "warning: seed {seed}: the compass calibration fitted from the drive failed ({fit_error}); its compass runs uncalibrated"
    )
}

impl fmt::Display for SimCalibrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimCalibrationError::Model(e) => write!(f, "simulated drive: {e}"),
            SimCalibrationError::Fit(e) => write!(f, "calibrating the simulated drive: {e}"),
        }
    }
}

impl std::error::Error for SimCalibrationError {}

fn round_us(t: f64) -> f64 {
    (t * 1e6).round() / 1e6
}

/// Simulates `scenario` with `cfg` and `seed`.
///
/// # Errors
/// [`SimError::InvalidConfig`] for a parameter out of range, [`SimError::Wmm`] when the place
/// or date is outside the magnetic model.
pub fn simulate(scenario: Scenario, cfg: &SimConfig, seed: u64) -> Result<SimDrive, SimError> {
    cfg.validate()?;
    let mut road_rng = stream(seed, streams::ROAD);
    let (road, heading0) = scenario.road(cfg.duration_s, &mut road_rng);
    let traj = trajectory::drive(&road, heading0, cfg)?;
    let frame = LocalFrame::new(cfg.origin);
    let field0 = earth_field(&cfg.origin, cfg.start_utc)?;

    let mut mag = Magnetometer::new(
        &cfg.mag,
        &cfg.mount,
        cfg.duration_s,
        stream(seed, streams::MAG),
    );
    let mag_model = mag.clone();
    let g = normal_gravity_mps2(cfg.origin.lat_deg, cfg.origin.height_m);
    let mut acc = Accelerometer::new(&cfg.acc, &cfg.mount, g, stream(seed, streams::ACC));
    let mut gyro = Gyro::new(
        &cfg.gyro,
        &cfg.mount,
        cfg.origin.lat_deg,
        stream(seed, streams::GYRO),
    );
    let mut spd = SpeedSensor::new(&cfg.speed, stream(seed, streams::SPEED));
    let mut gnss = GnssReceiver::new(&cfg.gnss, stream(seed, streams::GNSS));

    let dur = cfg.duration_s;
    let ticks = |hz: f64| (0..=((dur * hz).floor() as usize)).map(move |k| k as f64 / hz);
    let mut records = Vec::new();

    // The field varies over a drive of tens of kilometres: refresh it every kilometre.
    let mut field = field0;
    let mut field_at = (0.0f64, 0.0f64);
    for t in ticks(cfg.mag.rate_hz) {
        let t = round_us(t + MAG_PHASE_S);
        let Some(st) = traj.at(t) else { continue };
        if t > dur {
            break;
        }
        if (st.east_m - field_at.0).hypot(st.north_m - field_at.1) > 1000.0 {
            let (lat, lon) = frame.en_to_lat_lon(st.east_m, st.north_m);
            field = earth_field(
                &Geodetic {
                    lat_deg: lat,
                    lon_deg: lon,
                    height_m: cfg.origin.height_m + st.up_m,
                },
                cfg.start_utc,
            )?;
            field_at = (st.east_m, st.north_m);
        }
        let ut = mag.sample(&st, &field.ned_ut);
        records.push(Record::Mag { t_s: t, ut });
    }
    for t in ticks(cfg.acc.rate_hz) {
        let t = round_us(t);
        let Some(st) = traj.at(t) else { continue };
        records.push(Record::Acc {
            t_s: t,
            mps2: acc.sample(&st),
        });
    }
    for t in ticks(cfg.gyro.rate_hz) {
        let t = round_us(t + GYR_PHASE_S);
        if t > dur {
            break;
        }
        let Some(st) = traj.at(t) else { continue };
        records.push(Record::Gyr {
            t_s: t,
            rad_s: gyro.sample(&st),
        });
    }
    for t in ticks(cfg.speed.rate_hz) {
        let t = round_us(t + SPD_PHASE_S);
        if t > dur {
            break;
        }
        let Some(st) = traj.at(t) else { continue };
        records.push(Record::Spd {
            t_s: t,
            mps: spd.sample(&st),
        });
    }
    for t in ticks(cfg.gnss.rate_hz) {
        let t = round_us(t);
        let Some(st) = traj.at(t) else { continue };
        if let Some(fix) = gnss.epoch(&st, &frame, cfg.start_utc, field0.declination_deg) {
            if fix.t_s <= dur {
                records.push(Record::Fix(fix));
            }
        }
    }
    for t in ticks(cfg.truth_hz) {
        let t = round_us(t);
        let Some(st) = traj.at(t) else { continue };
        let (lat, lon) = frame.en_to_lat_lon(st.east_m, st.north_m);
        records.push(Record::Truth(Truth {
            t_s: t,
            lat_deg: lat,
            lon_deg: lon,
            heading_deg: Some(crate::angle::wrap_deg_360(st.heading_rad.to_degrees())),
            speed_mps: Some(st.horizontal_speed_mps()),
        }));
    }
    records.sort_by(|a, b| a.t_s().total_cmp(&b.t_s()));
    Ok(SimDrive {
        scenario,
        seed,
        config: cfg.clone(),
        trajectory: traj,
        frame,
        field: field0,
        records,
        magnetometer: mag_model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn short() -> SimConfig {
        SimConfig {
            duration_s: 120.0,
            ..SimConfig::default()
        }
    }

    fn minutes(m: f64) -> SimConfig {
        SimConfig {
            duration_s: m * 60.0,
            ..SimConfig::default()
        }
    }

    #[test]
    fn the_mixed_drive_is_calibrated_on_its_car_park_circles() {
        let d = simulate(Scenario::Mixed, &minutes(4.0), 1).unwrap();
        let cal = d.fitted_calibration().unwrap();
        assert_eq!(cal.method, FitMethod::Ellipse);
        assert!(cal.scaled_to_place);
        // The 2-D fit finds the horizontal hard iron (the vertical one it leaves at 0).
        let want = d.config.mag.hard_iron_ut;
        let got = cal.correction.hard_iron;
        for k in 0..2 {
            assert!((got[k] - want[k]).abs() < 2.0, "{got:?} vs {want:?}");
        }
        let fitted = d.compass_config(SimCalibration::Fitted).unwrap();
        assert_eq!(fitted.iron, cal.correction);
        assert!(fitted.check_field_magnitude);
        assert_eq!(fitted.deviation, None);
        let exact = d.compass_config(SimCalibration::Exact).unwrap();
        assert_eq!(exact.iron, d.exact_iron_correction());
        assert!(exact.check_field_magnitude);
    }

    #[test]
    fn a_drive_without_circles_cannot_be_fitted_and_says_so() {
        // Seed 2's road has no full turn in its first minutes, nor in the whole drive.
        let d = simulate(Scenario::Highway, &minutes(4.0), 2).unwrap();
        let e = d.fitted_calibration().unwrap_err();
        assert!(matches!(e, SimCalibrationError::Fit(_)), "{e:?}");
        assert!(
            e.to_string()
                .starts_with("calibrating the simulated drive: "),
            "{e}"
        );
        assert!(d.compass_config(SimCalibration::Fitted).is_err());
        // Or it goes uncalibrated, with the fit's error to warn about.
        let (c, why) = d
            .compass_config_or_uncalibrated(SimCalibration::Fitted)
            .unwrap();
        assert!(why.is_some());
        assert_eq!(c.iron, IronCorrection::identity());
        assert!(!c.check_field_magnitude);
        // The exact calibration needs no fit.
        assert!(d.compass_config(SimCalibration::Exact).is_ok());
    }

    #[test]
    fn deterministic_for_a_seed() {
        let a = simulate(Scenario::City, &short(), 11).unwrap();
        let b = simulate(Scenario::City, &short(), 11).unwrap();
        assert_eq!(a.records, b.records);
        let c = simulate(Scenario::City, &short(), 12).unwrap();
        assert_ne!(a.records, c.records);
    }

    #[test]
    fn records_are_time_ordered_with_the_documented_rates() {
        let d = simulate(Scenario::Highway, &short(), 1).unwrap();
        assert!(d.records.windows(2).all(|w| w[0].t_s() <= w[1].t_s()));
        let count = |f: fn(&Record) -> bool| d.records.iter().filter(|r| f(r)).count();
        assert_eq!(count(|r| matches!(r, Record::Truth(_))), 1201);
        let mags = count(|r| matches!(r, Record::Mag { .. }));
        assert!((2399..=2401).contains(&mags), "{mags}");
        let fixes = count(|r| matches!(r, Record::Fix(_)));
        assert!((118..=121).contains(&fixes), "{fixes}");
        assert!(d.records.iter().all(|r| r.t_s().is_finite()));
    }

    #[test]
    fn the_mixed_drive_has_a_tunnel_gap_and_moves() {
        let d = simulate(Scenario::Mixed, &SimConfig::default(), 1).unwrap();
        let fixes: Vec<f64> = d
            .records
            .iter()
            .filter_map(|r| match r {
                Record::Fix(f) => Some(f.t_s),
                _ => None,
            })
            .collect();
        let longest_gap = fixes.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(longest_gap > 30.0, "{longest_gap}");
        let dist = d.trajectory.states.last().unwrap().odometer_m;
        assert!(dist > 15_000.0, "{dist}");
    }
}
