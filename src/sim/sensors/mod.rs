//! Sensor error models, one file per sensor. Each takes the vehicle's [`TruthState`] and
//! returns what the sensor would log, with the errors its config describes.
//!
//! [`TruthState`]: super::trajectory::TruthState

pub(crate) mod accelerometer;
pub(crate) mod field;
pub(crate) mod gnss;
pub(crate) mod gyro;
pub(crate) mod magnetometer;
pub(crate) mod speed;

pub(crate) use accelerometer::Accelerometer;
pub(crate) use field::{EarthField, earth_field};
pub(crate) use gnss::GnssReceiver;
pub(crate) use gyro::Gyro;
pub(crate) use magnetometer::Magnetometer;
pub(crate) use speed::SpeedSensor;

use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::trajectory::TruthState;

/// Earth's rotation rate, rad/s (WGS84).
pub(crate) const EARTH_RATE_RAD_S: f64 = 7.292_115e-5;

/// An independent, reproducible random stream: one per sensor, all from the drive's seed.
pub(crate) fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(id);
    r
}

/// Rotation taking north/east/down vectors into the body frame (x fwd, y right, z down) for
/// the vehicle's roll, pitch and heading (z-y-x, [`conventions`](crate::conventions)).
pub(crate) fn body_from_ned(st: &TruthState) -> Matrix3<f64> {
    Rotation3::from_euler_angles(st.roll_rad, st.pitch_rad, st.heading_rad)
        .matrix()
        .transpose()
}

/// Rotation taking body vectors into the sensor board's frame, for a board whose attitude in
/// the body frame is `rpy_deg` (roll, pitch, yaw).
pub(crate) fn sensor_from_body(rpy_deg: &[f64; 3]) -> Matrix3<f64> {
    Rotation3::from_euler_angles(
        rpy_deg[0].to_radians(),
        rpy_deg[1].to_radians(),
        rpy_deg[2].to_radians(),
    )
    .matrix()
    .transpose()
}

/// Normal gravity on WGS84 at a latitude and height (Somigliana with the free-air term),
/// m/s². Munich, 520 m: 9.8075.
pub(crate) fn normal_gravity_mps2(lat_deg: f64, height_m: f64) -> f64 {
    let s2 = lat_deg.to_radians().sin().powi(2);
    let s22 = (2.0 * lat_deg.to_radians()).sin().powi(2);
    9.780_327 * (1.0 + 0.005_302_4 * s2 - 0.000_005_8 * s22) - 3.086e-6 * height_m
}

/// Rounds `x` to a multiple of `step` (no rounding for `step == 0`).
pub(crate) fn quantise(x: f64, step: f64) -> f64 {
    if step > 0.0 {
        (x / step).round() * step
    } else {
        x
    }
}

pub(crate) fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

pub(crate) fn m3(a: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(
        a[0][0], a[0][1], a[0][2], a[1][0], a[1][1], a[1][2], a[2][0], a[2][1], a[2][2],
    )
}

#[cfg(test)]
pub(crate) mod test_util {
    /// Mean and sample standard deviation.
    pub(crate) fn mean_sd(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let v = x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, v.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_heading_convention() {
        // conventions.md: a level vehicle heading ψ sees x = H cos ψ, y = −H sin ψ.
        let st = TruthState {
            heading_rad: 30f64.to_radians(),
            ..TruthState::default()
        };
        let b = body_from_ned(&st) * Vector3::new(20.0, 0.0, 44.0);
        assert!((b.x - 20.0 * 30f64.to_radians().cos()).abs() < 1e-12);
        assert!((b.y + 20.0 * 30f64.to_radians().sin()).abs() < 1e-12);
        assert!((b.z - 44.0).abs() < 1e-12);
    }

    #[test]
    fn gravity_at_munich() {
        assert!((normal_gravity_mps2(48.1372, 520.0) - 9.8075).abs() < 2e-4);
    }
}
