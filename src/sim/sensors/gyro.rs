//! Gyro: body rates from the Euler-angle rates plus Earth rotation, through the mounting,
//! then `(1 + scale_error) · ω + bias(t) + noise`, with the bias a random walk from its
//! turn-on value.

use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{EARTH_RATE_RAD_S, body_from_ned, sensor_from_body, v3};
use crate::sim::config::{GyroConfig, MountConfig};
use crate::sim::trajectory::TruthState;

/// A simulated three-axis gyro.
#[derive(Debug, Clone)]
pub(crate) struct Gyro {
    cfg: GyroConfig,
    sensor_from_body: Matrix3<f64>,
    earth_ned: Vector3<f64>,
    bias: Vector3<f64>,
    last_t_s: Option<f64>,
    rng: ChaCha8Rng,
}

impl Gyro {
    /// A gyro with `cfg`, mounted as `mount`, at latitude `lat_deg` (for Earth rotation).
    pub(crate) fn new(
        cfg: &GyroConfig,
        mount: &MountConfig,
        lat_deg: f64,
        rng: ChaCha8Rng,
    ) -> Self {
        let (s, c) = lat_deg.to_radians().sin_cos();
        Self {
            cfg: cfg.clone(),
            sensor_from_body: sensor_from_body(&mount.rpy_deg),
            earth_ned: Vector3::new(EARTH_RATE_RAD_S * c, 0.0, -EARTH_RATE_RAD_S * s),
            bias: v3(&cfg.bias_rad_s),
            last_t_s: None,
            rng,
        }
    }

    #[cfg(test)]
    /// The current bias, rad/s, sensor frame.
    pub(crate) fn bias_rad_s(&self) -> [f64; 3] {
        [self.bias.x, self.bias.y, self.bias.z]
    }

    /// The true angular rate of the body (relative to inertial space), rad/s, body frame.
    pub(crate) fn rate_body(&self, st: &TruthState) -> Vector3<f64> {
        let (sr, cr) = st.roll_rad.sin_cos();
        let (sp, cp) = st.pitch_rad.sin_cos();
        let (dr, dp, dy) = (
            st.roll_rate_rad_s,
            st.pitch_rate_rad_s,
            st.heading_rate_rad_s,
        );
        let euler = Vector3::new(
            dr - dy * sp,
            dp * cr + dy * sr * cp,
            -dp * sr + dy * cr * cp,
        );
        euler + body_from_ned(st) * self.earth_ned
    }

    /// What the sensor reads at `st.t_s`, rad/s, sensor frame. Calls must come in time order
    /// (the bias walks between them).
    pub(crate) fn sample(&mut self, st: &TruthState) -> [f64; 3] {
        if let Some(t0) = self.last_t_s {
            let dt = (st.t_s - t0).max(0.0);
            let q = self.cfg.bias_walk_rad_s_per_sqrt_s * dt.sqrt();
            for k in 0..3 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                self.bias[k] += q * n;
            }
        }
        self.last_t_s = Some(st.t_s);
        let w = self.sensor_from_body * self.rate_body(st) * (1.0 + self.cfg.scale_error);
        let mut out = [0.0; 3];
        for k in 0..3 {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            out[k] = w[k] + self.bias[k] + self.cfg.noise_sigma_rad_s * n;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::sensors::stream;
    use crate::sim::sensors::test_util::mean_sd;

    fn level() -> MountConfig {
        MountConfig { rpy_deg: [0.0; 3] }
    }

    #[test]
    fn bias_noise_and_scale_are_recovered() {
        let cfg = GyroConfig {
            bias_walk_rad_s_per_sqrt_s: 0.0,
            ..GyroConfig::default()
        };
        let n = 20_000;
        let mut g = Gyro::new(&cfg, &level(), 0.0, stream(4, 3));
        let mut st = TruthState::default();
        let rest: Vec<f64> = (0..n)
            .map(|i| {
                st.t_s = i as f64 * 0.05;
                g.sample(&st)[2]
            })
            .collect();
        let (m0, sd) = mean_sd(&rest);
        let se = cfg.noise_sigma_rad_s / (n as f64).sqrt();
        assert!((m0 - cfg.bias_rad_s[2]).abs() < 4.0 * se, "{m0}");
        assert!((sd / cfg.noise_sigma_rad_s - 1.0).abs() < 0.03);
        st.heading_rate_rad_s = 0.3;
        let turn: Vec<f64> = (0..n)
            .map(|i| {
                st.t_s = 1000.0 + i as f64 * 0.05;
                g.sample(&st)[2]
            })
            .collect();
        let (m1, _) = mean_sd(&turn);
        let scale = (m1 - m0) / 0.3 - 1.0;
        assert!((scale - cfg.scale_error).abs() < 1e-3, "{scale}");
    }

    #[test]
    fn bias_walk_grows_as_sqrt_time() {
        let cfg = GyroConfig {
            bias_walk_rad_s_per_sqrt_s: 1e-3,
            ..GyroConfig::default()
        };
        // Across 400 independent gyros, the bias after 100 s has sd 1e-3 · √100 = 0.01.
        let ends: Vec<f64> = (0..400)
            .map(|k| {
                let mut g = Gyro::new(&cfg, &level(), 0.0, stream(100 + k, 3));
                let mut st = TruthState::default();
                for i in 0..=100 {
                    st.t_s = i as f64;
                    g.sample(&st);
                }
                g.bias_rad_s()[2] - cfg.bias_rad_s[2]
            })
            .collect();
        let (_, sd) = mean_sd(&ends);
        assert!((sd / 0.01 - 1.0).abs() < 0.15, "{sd}");
    }

    #[test]
    fn earth_rate_at_rest() {
        let cfg = GyroConfig {
            bias_rad_s: [0.0; 3],
            noise_sigma_rad_s: 0.0,
            scale_error: 0.0,
            bias_walk_rad_s_per_sqrt_s: 0.0,
            ..GyroConfig::default()
        };
        let g = Gyro::new(&cfg, &level(), 48.0, stream(1, 3));
        let w = g.rate_body(&TruthState::default());
        assert!((w.z + EARTH_RATE_RAD_S * 48f64.to_radians().sin()).abs() < 1e-12);
        assert!((w.x - EARTH_RATE_RAD_S * 48f64.to_radians().cos()).abs() < 1e-12);
    }
}
