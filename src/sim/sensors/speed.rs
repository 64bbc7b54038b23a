//! Vehicle speed (CAN odometer): `(1 + scale_error) · v + noise`, quantised, zero below the
//! wheel sensors' cut-off.

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::quantise;
use crate::sim::config::SpeedConfig;
use crate::sim::trajectory::TruthState;

/// A simulated speed sensor.
#[derive(Debug, Clone)]
pub(crate) struct SpeedSensor {
    cfg: SpeedConfig,
    rng: ChaCha8Rng,
}

impl SpeedSensor {
    /// A speed sensor with `cfg`.
    pub(crate) fn new(cfg: &SpeedConfig, rng: ChaCha8Rng) -> Self {
        Self {
            cfg: cfg.clone(),
            rng,
        }
    }

    /// What the sensor reads, m/s.
    pub(crate) fn sample(&mut self, st: &TruthState) -> f64 {
        let n: f64 = StandardNormal.sample(&mut self.rng);
        if st.speed_mps < self.cfg.cutoff_mps {
            return 0.0;
        }
        let v = st.speed_mps * (1.0 + self.cfg.scale_error) + self.cfg.noise_sigma_mps * n;
        quantise(v.max(0.0), self.cfg.quantum_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::sensors::stream;
    use crate::sim::sensors::test_util::mean_sd;

    #[test]
    fn scale_noise_and_quantum_are_recovered() {
        let cfg = SpeedConfig {
            noise_sigma_mps: 0.2,
            ..SpeedConfig::default()
        };
        let mut s = SpeedSensor::new(&cfg, stream(5, 4));
        let st = TruthState {
            speed_mps: 15.0,
            ..TruthState::default()
        };
        let xs: Vec<f64> = (0..20_000).map(|_| s.sample(&st)).collect();
        let (m, sd) = mean_sd(&xs);
        // Quantisation adds q²/12 of variance.
        let sd_expect = (0.2f64.powi(2) + cfg.quantum_mps.powi(2) / 12.0).sqrt();
        assert!(
            (m / 15.0 - 1.0 - cfg.scale_error).abs() < 4.0 * sd_expect / 15.0 / (20_000f64).sqrt()
        );
        assert!((sd / sd_expect - 1.0).abs() < 0.03, "{sd}");
        for v in &xs {
            let c = v / cfg.quantum_mps;
            assert!((c - c.round()).abs() < 1e-6);
        }
        let slow = TruthState {
            speed_mps: 0.2,
            ..TruthState::default()
        };
        assert_eq!(s.sample(&slow), 0.0);
    }
}
