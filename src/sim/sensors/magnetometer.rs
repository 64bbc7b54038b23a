//! Magnetometer: Earth field + local anomalies, through attitude, mounting, soft iron and
//! hard iron, then noise and quantisation.
//!
//! `m_sensor = S · M · C_bn · (B_wmm + B_anomaly) + b + n`, rounded to the count, where `C_bn`
//! rotates north/east/down into the body, `M` the body into the board, `S` is the soft-iron
//! matrix and `b` the hard iron. Anomalies are external fields in north/east/down: a pattern
//! along the road inside tunnels, on bridges and between tall buildings, and passing trucks
//! (a bell-shaped pulse in time, random direction, at a Poisson rate).

use nalgebra::{Matrix3, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{body_from_ned, m3, quantise, sensor_from_body, v3};
use crate::sim::config::{MagConfig, MountConfig};
use crate::sim::trajectory::TruthState;

/// One passing truck or tram.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Truck {
    t_s: f64,
    half_width_s: f64,
    peak_ned_ut: [f64; 3],
}

/// A simulated magnetometer.
#[derive(Debug, Clone)]
pub(crate) struct Magnetometer {
    cfg: MagConfig,
    sensor_from_body: Matrix3<f64>,
    soft: Matrix3<f64>,
    hard: Vector3<f64>,
    phases: [f64; 6],
    trucks: Vec<Truck>,
    rng: ChaCha8Rng,
}

impl Magnetometer {
    /// A magnetometer with `cfg`, mounted as `mount`, for a drive of `duration_s`.
    pub(crate) fn new(
        cfg: &MagConfig,
        mount: &MountConfig,
        duration_s: f64,
        mut rng: ChaCha8Rng,
    ) -> Self {
        let mut phases = [0.0; 6];
        for p in &mut phases {
            *p = rng.random_range(0.0..core::f64::consts::TAU);
        }
        let mut trucks = Vec::new();
        if cfg.truck_mean_interval_s > 0.0 && cfg.truck_peak_ut > 0.0 {
            let mut t = 0.0;
            loop {
                let u: f64 = rng.random_range(1e-12..1.0);
                t += -cfg.truck_mean_interval_s * u.ln();
                if t > duration_s {
                    break;
                }
                let amp = cfg.truck_peak_ut * rng.random_range(0.2..1.0);
                let d: [f64; 3] = [
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                ];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-9);
                trucks.push(Truck {
                    t_s: t,
                    half_width_s: rng.random_range(1.0..3.0),
                    peak_ned_ut: [amp * d[0] / n, amp * d[1] / n, amp * d[2] / n],
                });
            }
        }
        Self {
            cfg: cfg.clone(),
            sensor_from_body: sensor_from_body(&mount.rpy_deg),
            soft: m3(&cfg.soft_iron),
            hard: v3(&cfg.hard_iron_ut),
            phases,
            trucks,
            rng,
        }
    }

    /// The external anomaly (north, east, down, µT) at the vehicle's place and time.
    pub(crate) fn anomaly_ned_ut(&self, st: &TruthState) -> [f64; 3] {
        let s = st.odometer_m;
        let p = &self.phases;
        let amp = if st.env.tunnel {
            self.cfg.tunnel_anomaly_ut
        } else if st.env.bridge {
            self.cfg.bridge_anomaly_ut
        } else if st.env.canyon {
            self.cfg.canyon_anomaly_ut
        } else {
            0.0
        };
        let mut a = [
            amp * ((s / 13.0 + p[0]).sin() * 0.7 + (s / 41.0 + p[1]).sin() * 0.3),
            amp * ((s / 17.0 + p[2]).sin() * 0.7 + (s / 53.0 + p[3]).sin() * 0.3),
            amp * ((s / 11.0 + p[4]).sin() * 0.6 + (s / 37.0 + p[5]).sin() * 0.4),
        ];
        for tr in &self.trucks {
            let x = (st.t_s - tr.t_s) / tr.half_width_s;
            if x.abs() < 4.0 {
                let w = (-0.5 * x * x).exp();
                for (ai, pi) in a.iter_mut().zip(tr.peak_ned_ut) {
                    *ai += w * pi;
                }
            }
        }
        a
    }

    /// What the sensor reads (µT, sensor frame) with the Earth field `field_ned_ut` here.
    pub(crate) fn sample(&mut self, st: &TruthState, field_ned_ut: &[f64; 3]) -> [f64; 3] {
        let an = self.anomaly_ned_ut(st);
        let b_ned = Vector3::new(
            field_ned_ut[0] + an[0],
            field_ned_ut[1] + an[1],
            field_ned_ut[2] + an[2],
        );
        self.sample_clean(&(body_from_ned(st) * b_ned))
    }

    /// What the sensor reads for a field `b_body_ut` in the body frame (no anomaly added).
    pub(crate) fn sample_clean(&mut self, b_body_ut: &Vector3<f64>) -> [f64; 3] {
        let m = self.soft * (self.sensor_from_body * b_body_ut) + self.hard;
        let mut out = [0.0; 3];
        for (o, mi) in out.iter_mut().zip(m.iter()) {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            *o = quantise(mi + self.cfg.noise_sigma_ut * n, self.cfg.count_ut);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::sensors::stream;
    use crate::sim::sensors::test_util::mean_sd;

    #[test]
    fn statistics_match_the_config() {
        let cfg = MagConfig {
            count_ut: 0.0067,
            noise_sigma_ut: 0.5,
            truck_mean_interval_s: 0.0,
            ..MagConfig::default()
        };
        let mount = MountConfig { rpy_deg: [0.0; 3] };
        let mut m = Magnetometer::new(&cfg, &mount, 100.0, stream(7, 1));
        let b = Vector3::new(20.0, -5.0, 43.0);
        let expect = m3(&cfg.soft_iron) * b + v3(&cfg.hard_iron_ut);
        let xs: Vec<[f64; 3]> = (0..20_000).map(|_| m.sample_clean(&b)).collect();
        for k in 0..3 {
            let col: Vec<f64> = xs.iter().map(|x| x[k]).collect();
            let (mean, sd) = mean_sd(&col);
            // Mean within 4 standard errors; sigma within 3 %.
            assert!(
                (mean - expect[k]).abs() < 4.0 * 0.5 / (20_000f64).sqrt(),
                "{k}: {mean} vs {}",
                expect[k]
            );
            assert!((sd / 0.5 - 1.0).abs() < 0.03, "{k}: {sd}");
            // Every reading is a whole number of counts.
            for v in &col {
                let c = v / 0.0067;
                assert!((c - c.round()).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn soft_and_hard_iron_recovered_by_least_squares() {
        // Known fields in; fit m = A b + c column by column; A and c must be the config's.
        let cfg = MagConfig {
            noise_sigma_ut: 0.1,
            ..MagConfig::default()
        };
        let mut m = Magnetometer::new(&cfg, &MountConfig { rpy_deg: [0.0; 3] }, 1.0, stream(9, 1));
        let mut rng = stream(9, 2);
        let mut ata = nalgebra::Matrix4::<f64>::zeros();
        let mut atm = nalgebra::Matrix4x3::<f64>::zeros();
        for _ in 0..5000 {
            let b = Vector3::new(
                rng.random_range(-50.0..50.0),
                rng.random_range(-50.0..50.0),
                rng.random_range(-50.0..50.0),
            );
            let y = m.sample_clean(&b);
            let row = nalgebra::Vector4::new(b.x, b.y, b.z, 1.0);
            ata += row * row.transpose();
            atm += row * nalgebra::RowVector3::new(y[0], y[1], y[2]);
        }
        let sol = ata.try_inverse().unwrap() * atm; // 4x3: rows = coefficients of b and 1
        for r in 0..3 {
            for c in 0..3 {
                assert!(
                    (sol[(c, r)] - cfg.soft_iron[r][c]).abs() < 2e-3,
                    "S[{r}][{c}]"
                );
            }
            assert!((sol[(3, r)] - cfg.hard_iron_ut[r]).abs() < 0.05, "b[{r}]");
        }
    }

    #[test]
    fn level_vehicle_sees_the_convention() {
        let cfg = MagConfig {
            hard_iron_ut: [0.0; 3],
            soft_iron: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            noise_sigma_ut: 0.0,
            count_ut: 0.0,
            truck_mean_interval_s: 0.0,
            ..MagConfig::default()
        };
        let mut m = Magnetometer::new(&cfg, &MountConfig { rpy_deg: [0.0; 3] }, 1.0, stream(1, 1));
        let st = TruthState {
            heading_rad: 90f64.to_radians(),
            ..TruthState::default()
        };
        let r = m.sample(&st, &[21.0, 1.5, 44.0]);
        // Heading east: x = H cos 90° ≈ east component, y = −H sin 90° ≈ −north component.
        assert!(
            (r[0] - 1.5).abs() < 1e-9 && (r[1] + 21.0).abs() < 1e-9 && (r[2] - 44.0).abs() < 1e-9
        );
    }

    #[test]
    fn tunnels_and_trucks_disturb() {
        let cfg = MagConfig {
            truck_mean_interval_s: 10.0,
            ..MagConfig::default()
        };
        let m = Magnetometer::new(&cfg, &MountConfig::default(), 1000.0, stream(2, 1));
        assert!(
            m.trucks.len() > 50 && m.trucks.len() < 160,
            "{}",
            m.trucks.len()
        );
        let mut st = TruthState::default();
        st.env.tunnel = true;
        let peak = (0..2000)
            .map(|i| {
                st.odometer_m = i as f64;
                st.t_s = -100.0;
                let a = m.anomaly_ned_ut(&st);
                (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
            })
            .fold(0.0, f64::max);
        assert!(peak > 0.5 * cfg.tunnel_anomaly_ut && peak < 2.0 * cfg.tunnel_anomaly_ut);
    }
}
