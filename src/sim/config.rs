//! Every simulator parameter, with realistic documented defaults.
//!
//! One struct per sensor plus the vehicle and the place; [`SimConfig::validate`] checks the
//! whole set once before a drive is simulated. Units are in the names; `sigma` is a standard
//! deviation in the quantity's unit.

use chrono::{DateTime, TimeZone, Utc};

use super::SimError;
use crate::geodesy::Geodetic;
use crate::units::KMH_PER_MPS;

/// The vehicle's kinematics: how hard it accelerates, brakes, corners and leans.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleConfig {
    /// Largest forward acceleration at standstill, m/s² (a family car: 2.0–3.0). It falls
    /// linearly to zero at `top_speed_mps`.
    pub accel_max_mps2: f64,
    /// Deceleration the driver plans with when approaching a stop or a slower stretch, m/s².
    pub brake_plan_mps2: f64,
    /// Hardest braking the driver uses, m/s².
    pub decel_max_mps2: f64,
    /// Largest change of acceleration, m/s³ (comfortable driving: 1–3).
    pub jerk_max_mps3: f64,
    /// Largest lateral acceleration the driver accepts in a curve, m/s² (2.0–3.0 in town).
    pub lat_accel_max_mps2: f64,
    /// Top speed, m/s.
    pub top_speed_mps: f64,
    /// Body roll per lateral acceleration, degrees per m/s² (cars: 0.3–0.7, i.e. 3–7°/g).
    pub roll_per_lat_accel_deg: f64,
    /// Body pitch per longitudinal acceleration, degrees per m/s² (squat/dive, 0.2–0.5).
    pub pitch_per_long_accel_deg: f64,
    /// Time constant of the body's roll and pitch response, s.
    pub body_tau_s: f64,
}

impl Default for VehicleConfig {
    fn default() -> Self {
        Self {
            accel_max_mps2: 2.5,
            brake_plan_mps2: 1.8,
            decel_max_mps2: 4.0,
            jerk_max_mps3: 2.5,
            lat_accel_max_mps2: 2.5,
            top_speed_mps: 50.0,
            roll_per_lat_accel_deg: 0.5,
            pitch_per_long_accel_deg: 0.3,
            body_tau_s: 0.3,
        }
    }
}

/// How the sensor board sits in the vehicle: sensor frame = R(roll, pitch, yaw) · body frame
/// (z-y-x, [`conventions`](crate::conventions)). The magnetometer, accelerometer and gyro
/// share the board.
#[derive(Debug, Clone, PartialEq)]
pub struct MountConfig {
    /// Board roll, pitch, yaw relative to the body, degrees.
    pub rpy_deg: [f64; 3],
}

impl Default for MountConfig {
    fn default() -> Self {
        // A board fitted by hand: square to the vehicle within a degree.
        Self {
            rpy_deg: [0.4, -0.6, 0.8],
        }
    }
}

/// Magnetometer: the WMM field through the vehicle's hard and soft iron, plus local
/// disturbances, noise and quantisation.
#[derive(Debug, Clone, PartialEq)]
pub struct MagConfig {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Hard iron (a constant field added in the sensor frame), µT. Cars: a few to tens of µT.
    pub hard_iron_ut: [f64; 3],
    /// Soft-iron matrix (rows: sensor x, y, z), dimensionless, with cross terms.
    pub soft_iron: [[f64; 3]; 3],
    /// White noise per axis, µT (1σ).
    pub noise_sigma_ut: f64,
    /// Quantisation step, µT per count; 0 for none. HMR2300: 67 µG = 0.0067 µT.
    pub count_ut: f64,
    /// Peak amplitude of the anomaly inside tunnels (reinforcing steel), µT.
    pub tunnel_anomaly_ut: f64,
    /// Peak amplitude of the anomaly on steel bridges, µT.
    pub bridge_anomaly_ut: f64,
    /// Peak amplitude of the anomaly between tall buildings (urban canyon), µT.
    pub canyon_anomaly_ut: f64,
    /// Mean time between passing trucks or trams, s (0 for none).
    pub truck_mean_interval_s: f64,
    /// Largest peak field of a passing truck at the sensor, µT.
    pub truck_peak_ut: f64,
}

impl Default for MagConfig {
    fn default() -> Self {
        Self {
            rate_hz: 20.0,
            hard_iron_ut: [14.0, -9.0, 6.0],
            soft_iron: [
                [1.06, 0.035, -0.012],
                [0.035, 0.95, 0.021],
                [-0.012, 0.021, 1.02],
            ],
            noise_sigma_ut: 0.12,
            count_ut: 0.0067,
            tunnel_anomaly_ut: 8.0,
            bridge_anomaly_ut: 12.0,
            canyon_anomaly_ut: 2.0,
            truck_mean_interval_s: 120.0,
            truck_peak_ut: 6.0,
        }
    }
}

/// Accelerometer: specific force (gravity through grade and roll plus the vehicle's own
/// acceleration), bias, noise and road vibration.
#[derive(Debug, Clone, PartialEq)]
pub struct AccConfig {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Constant bias per axis, m/s² (consumer MEMS after factory trim: 0.02–0.1).
    pub bias_mps2: [f64; 3],
    /// White noise per axis, m/s² (1σ).
    pub noise_sigma_mps2: f64,
    /// Extra road/engine vibration per axis, m/s² (1σ) per m/s of speed.
    pub vibration_sigma_mps2_per_mps: f64,
}

impl Default for AccConfig {
    fn default() -> Self {
        Self {
            rate_hz: 20.0,
            bias_mps2: [0.06, -0.04, 0.09],
            noise_sigma_mps2: 0.03,
            vibration_sigma_mps2_per_mps: 0.006,
        }
    }
}

/// Gyro (all three axes; the yaw axis matters): scale error, bias, bias random walk, noise.
/// Earth rotation is included in what it measures.
#[derive(Debug, Clone, PartialEq)]
pub struct GyroConfig {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Turn-on bias per axis, rad/s (MEMS: 0.1–1 °/s uncompensated).
    pub bias_rad_s: [f64; 3],
    /// Bias random walk, rad/s per √s (1σ growth of the bias).
    pub bias_walk_rad_s_per_sqrt_s: f64,
    /// White noise per sample and axis, rad/s (1σ).
    pub noise_sigma_rad_s: f64,
    /// Scale-factor error (0.01 reads 1 % high).
    pub scale_error: f64,
}

impl Default for GyroConfig {
    fn default() -> Self {
        Self {
            rate_hz: 20.0,
            bias_rad_s: [
                0.2f64.to_radians(),
                -0.15f64.to_radians(),
                0.35f64.to_radians(),
            ],
            bias_walk_rad_s_per_sqrt_s: 0.0015f64.to_radians(),
            noise_sigma_rad_s: 0.08f64.to_radians(),
            scale_error: 0.012,
        }
    }
}

/// Vehicle speed (CAN odometer): scale error, noise, quantisation, a low-speed cut-off.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedConfig {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Scale-factor error (tyre wear, pressure, load: 0.01–0.04; 0.025 reads 2.5 % high).
    pub scale_error: f64,
    /// White noise, m/s (1σ).
    pub noise_sigma_mps: f64,
    /// Quantisation step, m/s; 0 for none (0.1 km/h = 0.0278 m/s).
    pub quantum_mps: f64,
    /// Below this true speed the wheel sensors report 0, m/s.
    pub cutoff_mps: f64,
}

impl Default for SpeedConfig {
    fn default() -> Self {
        Self {
            rate_hz: 20.0,
            scale_error: 0.025,
            noise_sigma_mps: 0.05,
            quantum_mps: 0.1 / KMH_PER_MPS,
            cutoff_mps: 0.4,
        }
    }
}

/// GNSS receiver: time-correlated error scaled by HDOP, multipath, outages, reacquisition.
#[derive(Debug, Clone, PartialEq)]
pub struct GnssConfig {
    /// Fix rate, Hz (1–10).
    pub rate_hz: f64,
    /// Per-axis 1σ horizontal error at HDOP 1, m. The fix reports `sigma_m = this × HDOP`.
    pub sigma_at_hdop1_m: f64,
    /// Correlation time of the position error (first-order Gauss–Markov), s.
    pub error_corr_s: f64,
    /// Share of the error variance that is white (uncorrelated epoch to epoch), 0–1.
    pub white_share: f64,
    /// HDOP under open sky (mean).
    pub hdop_open: f64,
    /// HDOP in an urban canyon (mean).
    pub hdop_canyon: f64,
    /// Probability per epoch that a multipath jump starts in a canyon.
    pub multipath_prob: f64,
    /// Smallest and largest multipath jump, m.
    pub multipath_m: [f64; 2],
    /// Longest multipath episode, epochs.
    pub multipath_max_epochs: u32,
    /// Time to reacquire after leaving a tunnel, s.
    pub reacquire_s: f64,
    /// Size of the error of the first fixes after an outage, m (uniform 0.5–1.5×).
    pub bad_first_fix_m: f64,
    /// How many bad fixes follow an outage.
    pub bad_first_fixes: u32,
    /// Whether the receiver's first fixes after power-on are bad the same way (a cold start).
    pub cold_start_bad: bool,
    /// Probability that a receiver leaving a tunnel first emits a bogus fix thousands of
    /// kilometres away.
    pub bogus_fix_prob: f64,
    /// Receiver latency: the fix is logged this long after its validity time, s.
    pub latency_s: f64,
    /// GNSS speed noise, m/s (1σ per axis of velocity).
    pub velocity_sigma_mps: f64,
}

impl Default for GnssConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1.0,
            sigma_at_hdop1_m: 1.8,
            error_corr_s: 60.0,
            white_share: 0.15,
            hdop_open: 1.0,
            hdop_canyon: 3.0,
            multipath_prob: 0.04,
            multipath_m: [20.0, 80.0],
            multipath_max_epochs: 5,
            reacquire_s: 3.0,
            bad_first_fix_m: 40.0,
            bad_first_fixes: 2,
            cold_start_bad: true,
            bogus_fix_prob: 0.2,
            latency_s: 0.15,
            velocity_sigma_mps: 0.08,
        }
    }
}

/// Longest drive the simulator accepts, s (4 h). The true trajectory is kept in memory at the
/// integration step (about 140 bytes a state: 200 MB for 4 h at 10 ms).
pub const MAX_DURATION_S: f64 = 4.0 * 3600.0;

/// A whole simulated drive: place, date, length, vehicle and sensors.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Start position. Default: Munich (48.137 N, 11.575 E, 520 m; dip ≈ 64°).
    pub origin: Geodetic,
    /// UTC at the start of the drive (inside WMM2025). Default 2026-06-01 08:00:00.
    pub start_utc: DateTime<Utc>,
    /// Length of the drive, s, at most [`MAX_DURATION_S`].
    pub duration_s: f64,
    /// Standstill before the vehicle drives off, s.
    pub initial_rest_s: f64,
    /// Internal integration step of the trajectory, s.
    pub step_s: f64,
    /// TRUTH record rate, Hz.
    pub truth_hz: f64,
    /// Vehicle kinematics.
    pub vehicle: VehicleConfig,
    /// Sensor board mounting.
    pub mount: MountConfig,
    /// Magnetometer.
    pub mag: MagConfig,
    /// Accelerometer.
    pub acc: AccConfig,
    /// Gyro.
    pub gyro: GyroConfig,
    /// Vehicle speed.
    pub speed: SpeedConfig,
    /// GNSS receiver.
    pub gnss: GnssConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            origin: Geodetic {
                lat_deg: 48.1372,
                lon_deg: 11.5756,
                height_m: 520.0,
            },
            start_utc: Utc
                .with_ymd_and_hms(2026, 6, 1, 8, 0, 0)
                .single()
                .unwrap_or_default(),
            duration_s: 1800.0,
            initial_rest_s: 10.0,
            step_s: 0.01,
            truth_hz: 10.0,
            vehicle: VehicleConfig::default(),
            mount: MountConfig::default(),
            mag: MagConfig::default(),
            acc: AccConfig::default(),
            gyro: GyroConfig::default(),
            speed: SpeedConfig::default(),
            gnss: GnssConfig::default(),
        }
    }
}

fn check(ok: bool, field: &'static str, value: f64) -> Result<(), SimError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SimError::InvalidConfig { field, value })
    }
}

fn finite3(v: &[f64; 3], field: &'static str) -> Result<(), SimError> {
    for x in v {
        check(true, field, *x)?;
    }
    Ok(())
}

impl SimConfig {
    /// Checks every parameter once.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] naming the first parameter out of range, with its value.
    pub fn validate(&self) -> Result<(), SimError> {
        let o = &self.origin;
        check(o.lat_deg.abs() <= 85.0, "origin.lat_deg", o.lat_deg)?;
        check(o.lon_deg.abs() <= 180.0, "origin.lon_deg", o.lon_deg)?;
        check(o.height_m.abs() < 9000.0, "origin.height_m", o.height_m)?;
        check(
            self.duration_s > 0.0 && self.duration_s <= MAX_DURATION_S,
            "duration_s",
            self.duration_s,
        )?;
        check(
            self.initial_rest_s >= 0.0,
            "initial_rest_s",
            self.initial_rest_s,
        )?;
        check(
            self.step_s > 0.0 && self.step_s <= 0.05,
            "step_s",
            self.step_s,
        )?;
        check(
            self.truth_hz > 0.0 && self.truth_hz <= 100.0,
            "truth_hz",
            self.truth_hz,
        )?;
        let v = &self.vehicle;
        check(
            v.accel_max_mps2 > 0.0,
            "vehicle.accel_max_mps2",
            v.accel_max_mps2,
        )?;
        check(
            v.brake_plan_mps2 > 0.0,
            "vehicle.brake_plan_mps2",
            v.brake_plan_mps2,
        )?;
        check(
            v.decel_max_mps2 >= v.brake_plan_mps2,
            "vehicle.decel_max_mps2",
            v.decel_max_mps2,
        )?;
        check(
            v.jerk_max_mps3 > 0.0,
            "vehicle.jerk_max_mps3",
            v.jerk_max_mps3,
        )?;
        check(
            v.lat_accel_max_mps2 > 0.0,
            "vehicle.lat_accel_max_mps2",
            v.lat_accel_max_mps2,
        )?;
        check(
            v.top_speed_mps > 1.0,
            "vehicle.top_speed_mps",
            v.top_speed_mps,
        )?;
        check(
            v.roll_per_lat_accel_deg.abs() < 5.0,
            "vehicle.roll_per_lat_accel_deg",
            v.roll_per_lat_accel_deg,
        )?;
        check(
            v.pitch_per_long_accel_deg.abs() < 5.0,
            "vehicle.pitch_per_long_accel_deg",
            v.pitch_per_long_accel_deg,
        )?;
        check(v.body_tau_s > 0.0, "vehicle.body_tau_s", v.body_tau_s)?;
        finite3(&self.mount.rpy_deg, "mount.rpy_deg")?;
        let m = &self.mag;
        let rate_ok = |r: f64| r > 0.0 && r <= 1000.0;
        check(rate_ok(m.rate_hz), "mag.rate_hz", m.rate_hz)?;
        finite3(&m.hard_iron_ut, "mag.hard_iron_ut")?;
        for row in &m.soft_iron {
            finite3(row, "mag.soft_iron")?;
        }
        let det = det3(&m.soft_iron);
        check(det.abs() > 1e-3, "mag.soft_iron (determinant)", det)?;
        check(
            m.noise_sigma_ut >= 0.0,
            "mag.noise_sigma_ut",
            m.noise_sigma_ut,
        )?;
        check(m.count_ut >= 0.0, "mag.count_ut", m.count_ut)?;
        check(
            m.tunnel_anomaly_ut >= 0.0,
            "mag.tunnel_anomaly_ut",
            m.tunnel_anomaly_ut,
        )?;
        check(
            m.bridge_anomaly_ut >= 0.0,
            "mag.bridge_anomaly_ut",
            m.bridge_anomaly_ut,
        )?;
        check(
            m.canyon_anomaly_ut >= 0.0,
            "mag.canyon_anomaly_ut",
            m.canyon_anomaly_ut,
        )?;
        check(
            m.truck_mean_interval_s >= 0.0,
            "mag.truck_mean_interval_s",
            m.truck_mean_interval_s,
        )?;
        check(m.truck_peak_ut >= 0.0, "mag.truck_peak_ut", m.truck_peak_ut)?;
        let a = &self.acc;
        check(rate_ok(a.rate_hz), "acc.rate_hz", a.rate_hz)?;
        finite3(&a.bias_mps2, "acc.bias_mps2")?;
        check(
            a.noise_sigma_mps2 >= 0.0,
            "acc.noise_sigma_mps2",
            a.noise_sigma_mps2,
        )?;
        check(
            a.vibration_sigma_mps2_per_mps >= 0.0,
            "acc.vibration_sigma_mps2_per_mps",
            a.vibration_sigma_mps2_per_mps,
        )?;
        let g = &self.gyro;
        check(rate_ok(g.rate_hz), "gyro.rate_hz", g.rate_hz)?;
        finite3(&g.bias_rad_s, "gyro.bias_rad_s")?;
        check(
            g.bias_walk_rad_s_per_sqrt_s >= 0.0,
            "gyro.bias_walk_rad_s_per_sqrt_s",
            g.bias_walk_rad_s_per_sqrt_s,
        )?;
        check(
            g.noise_sigma_rad_s >= 0.0,
            "gyro.noise_sigma_rad_s",
            g.noise_sigma_rad_s,
        )?;
        check(g.scale_error.abs() < 0.5, "gyro.scale_error", g.scale_error)?;
        let s = &self.speed;
        check(rate_ok(s.rate_hz), "speed.rate_hz", s.rate_hz)?;
        check(
            s.scale_error.abs() < 0.5,
            "speed.scale_error",
            s.scale_error,
        )?;
        check(
            s.noise_sigma_mps >= 0.0,
            "speed.noise_sigma_mps",
            s.noise_sigma_mps,
        )?;
        check(s.quantum_mps >= 0.0, "speed.quantum_mps", s.quantum_mps)?;
        check(s.cutoff_mps >= 0.0, "speed.cutoff_mps", s.cutoff_mps)?;
        let n = &self.gnss;
        check((1.0..=10.0).contains(&n.rate_hz), "gnss.rate_hz", n.rate_hz)?;
        check(
            n.sigma_at_hdop1_m > 0.0,
            "gnss.sigma_at_hdop1_m",
            n.sigma_at_hdop1_m,
        )?;
        check(n.error_corr_s > 0.0, "gnss.error_corr_s", n.error_corr_s)?;
        check(
            (0.0..=1.0).contains(&n.white_share),
            "gnss.white_share",
            n.white_share,
        )?;
        check(n.hdop_open >= 0.5, "gnss.hdop_open", n.hdop_open)?;
        check(n.hdop_canyon >= 0.5, "gnss.hdop_canyon", n.hdop_canyon)?;
        check(
            (0.0..=1.0).contains(&n.multipath_prob),
            "gnss.multipath_prob",
            n.multipath_prob,
        )?;
        check(
            n.multipath_m[0] >= 0.0 && n.multipath_m[1] >= n.multipath_m[0],
            "gnss.multipath_m",
            n.multipath_m[1],
        )?;
        check(n.reacquire_s >= 0.0, "gnss.reacquire_s", n.reacquire_s)?;
        check(
            n.bad_first_fix_m >= 0.0,
            "gnss.bad_first_fix_m",
            n.bad_first_fix_m,
        )?;
        check(
            (0.0..=1.0).contains(&n.bogus_fix_prob),
            "gnss.bogus_fix_prob",
            n.bogus_fix_prob,
        )?;
        check(
            (0.0..=2.0).contains(&n.latency_s),
            "gnss.latency_s",
            n.latency_s,
        )?;
        check(
            n.velocity_sigma_mps >= 0.0,
            "gnss.velocity_sigma_mps",
            n.velocity_sigma_mps,
        )?;
        Ok(())
    }
}

/// Determinant of a 3×3 matrix.
pub(crate) fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert_eq!(SimConfig::default().validate(), Ok(()));
    }

    #[test]
    fn bad_values_are_named() {
        let mut c = SimConfig::default();
        c.gnss.rate_hz = 20.0;
        assert_eq!(
            c.validate(),
            Err(SimError::InvalidConfig {
                field: "gnss.rate_hz",
                value: 20.0
            })
        );
        let mut c = SimConfig::default();
        c.mag.noise_sigma_ut = f64::NAN;
        assert!(matches!(
            c.validate(),
            Err(SimError::InvalidConfig {
                field: "mag.noise_sigma_ut",
                ..
            })
        ));
    }
}
