//! Accelerometer: specific force `f = C_bn (a − g)` in the body frame, through the mounting,
//! plus a constant bias, white noise and road vibration that grows with speed.
//!
//! The vehicle's acceleration `a` in north/east/down is its along-road acceleration along the
//! road's direction (grade included) plus the centripetal term `v_h · ψ̇` to the right; `g` is
//! normal gravity at the place. At rest and level the reading is `(0, 0, −g)`.

use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{body_from_ned, sensor_from_body};
use crate::sim::config::{AccConfig, MountConfig};
use crate::sim::trajectory::TruthState;

/// A simulated accelerometer.
#[derive(Debug, Clone)]
pub(crate) struct Accelerometer {
    cfg: AccConfig,
    sensor_from_body: Matrix3<f64>,
    gravity_mps2: f64,
    rng: ChaCha8Rng,
}

impl Accelerometer {
    /// An accelerometer with `cfg`, mounted as `mount`, where gravity is `gravity_mps2`.
    pub(crate) fn new(
        cfg: &AccConfig,
        mount: &MountConfig,
        gravity_mps2: f64,
        rng: ChaCha8Rng,
    ) -> Self {
        Self {
            cfg: cfg.clone(),
            sensor_from_body: sensor_from_body(&mount.rpy_deg),
            gravity_mps2,
            rng,
        }
    }

    /// The true specific force in the body frame, m/s².
    pub(crate) fn specific_force_body(&self, st: &TruthState) -> Vector3<f64> {
        let (sg, cg) = st.grade_rad.sin_cos();
        let (sh, ch) = st.heading_rad.sin_cos();
        let along = Vector3::new(cg * ch, cg * sh, -sg);
        let right = Vector3::new(-sh, ch, 0.0);
        let v_h = st.speed_mps * cg;
        let a_ned = along * st.accel_mps2 + right * (v_h * st.heading_rate_rad_s);
        let g_ned = Vector3::new(0.0, 0.0, self.gravity_mps2);
        body_from_ned(st) * (a_ned - g_ned)
    }

    /// What the sensor reads, m/s², sensor frame.
    pub(crate) fn sample(&mut self, st: &TruthState) -> [f64; 3] {
        let f = self.sensor_from_body * self.specific_force_body(st);
        let sigma = self
            .cfg
            .noise_sigma_mps2
            .hypot(self.cfg.vibration_sigma_mps2_per_mps * st.speed_mps);
        let mut out = [0.0; 3];
        for k in 0..3 {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            out[k] = f[k] + self.cfg.bias_mps2[k] + sigma * n;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::sensors::stream;
    use crate::sim::sensors::test_util::mean_sd;

    fn level_mount() -> MountConfig {
        MountConfig { rpy_deg: [0.0; 3] }
    }

    #[test]
    fn at_rest_bias_and_noise_are_recovered() {
        let cfg = AccConfig::default();
        let mut a = Accelerometer::new(&cfg, &level_mount(), 9.81, stream(3, 2));
        let st = TruthState::default();
        let xs: Vec<[f64; 3]> = (0..20_000).map(|_| a.sample(&st)).collect();
        let expect = [0.0, 0.0, -9.81];
        for k in 0..3 {
            let col: Vec<f64> = xs.iter().map(|x| x[k]).collect();
            let (m, sd) = mean_sd(&col);
            let se = cfg.noise_sigma_mps2 / (20_000f64).sqrt();
            assert!(
                (m - expect[k] - cfg.bias_mps2[k]).abs() < 4.0 * se,
                "{k}: {m}"
            );
            assert!((sd / cfg.noise_sigma_mps2 - 1.0).abs() < 0.03, "{k}: {sd}");
        }
    }

    #[test]
    fn grade_roll_and_acceleration() {
        let a = Accelerometer::new(&AccConfig::default(), &level_mount(), 9.81, stream(3, 2));
        // Standing on an 8 % grade, nose up: x reads +g sin(grade).
        let g8 = 0.08f64.atan();
        let st = TruthState {
            grade_rad: g8,
            pitch_rad: g8,
            ..TruthState::default()
        };
        let f = a.specific_force_body(&st);
        assert!((f.x - 9.81 * g8.sin()).abs() < 1e-9 && f.y.abs() < 1e-9);
        // Level, accelerating at 2 m/s²: x reads +2.
        let st = TruthState {
            accel_mps2: 2.0,
            heading_rad: 1.0,
            ..TruthState::default()
        };
        let f = a.specific_force_body(&st);
        assert!((f.x - 2.0).abs() < 1e-9 && (f.z + 9.81).abs() < 1e-9);
        // Turning right at 10 m/s and 0.2 rad/s, rolled 1° left: y reads +2 m/s² plus the
        // gravity leak of the roll.
        let roll = -1f64.to_radians();
        let st = TruthState {
            speed_mps: 10.0,
            heading_rate_rad_s: 0.2,
            roll_rad: roll,
            ..TruthState::default()
        };
        let f = a.specific_force_body(&st);
        let expect_y = 2.0 * roll.cos() - 9.81 * roll.sin();
        assert!((f.y - expect_y).abs() < 1e-9, "{} {}", f.y, expect_y);
    }
}
