//! Standstill from the accelerometer and the gyro: a vehicle at rest is the quietest it ever
//! is. The spread (the trace of the covariance) of each sensor's samples over about a second
//! is compared with the least spread seen so far: a moving vehicle adds road and engine
//! vibration and turns. The floor forgets slowly (it may rise by
//! [`StandstillDetector::FLOOR_RISE_PER_S`] a second), so a quieter sensor or road later on
//! does not leave it too low for good.

/// Exponentially weighted mean and spread of a three-axis stream.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Spread {
    mean: [f64; 3],
    /// Exponentially weighted trace of the covariance.
    var: f64,
    /// Start of the current run of samples at least [`MIN_RATE_HZ`] apart; `None` before
    /// the first sample.
    run_since_s: Option<f64>,
    last_t_s: f64,
    /// The least `var` seen, forgetting slowly; `None` until warmed up.
    floor: Option<f64>,
}

/// Samples slower than this say nothing about vibration (a 1 Hz log), Hz.
const MIN_RATE_HZ: f64 = 10.0;

impl Spread {
    fn push(&mut self, t_s: f64, v: &[f64; 3], tau_s: f64, rise_per_s: f64) {
        let dt = t_s - self.last_t_s;
        if self.run_since_s.is_some() && (dt.is_nan() || dt <= 0.0) {
            return;
        }
        self.last_t_s = t_s;
        if self.run_since_s.is_none() || dt > 1.0 / MIN_RATE_HZ {
            // The first sample, or after a gap: the mean and spread start again.
            self.mean = *v;
            self.var = 0.0;
            self.run_since_s = Some(t_s);
            return;
        }
        let k = (dt / tau_s).min(1.0);
        let mut d2 = 0.0;
        for (m, x) in self.mean.iter_mut().zip(v) {
            let d = x - *m;
            *m += k * d;
            d2 += d * d * (1.0 - k);
        }
        self.var += k * (d2 - self.var);
        if self.warm(t_s) {
            let f = self.floor.map_or(self.var, |f| f * (1.0 + rise_per_s * dt));
            self.floor = Some(f.min(self.var).max(1e-12));
        }
    }

    /// Whether the run of samples is long enough (three time constants) for its spread to
    /// mean anything.
    fn warm(&self, t_s: f64) -> bool {
        self.run_since_s.is_some_and(|t0| {
            t_s - t0 >= 3.0 * StandstillDetector::TAU_S && t_s - self.last_t_s <= 1.0 / MIN_RATE_HZ
        })
    }

    /// Whether the spread is within `ratio` of its floor at `t_s`; `None` when it says
    /// nothing (no floor yet, too slow, not heard).
    fn quiet(&self, t_s: f64, ratio: f64) -> Option<bool> {
        if !self.warm(t_s) {
            return None;
        }
        self.floor.map(|f| self.var <= ratio * f)
    }
}

/// Stands still when the accelerometer's spread (and the gyro's, when there is one) is within
/// [`Self::RATIO`] of the least it has shown.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StandstillDetector {
    acc: Spread,
    gyr: Spread,
}

impl StandstillDetector {
    /// Time constant of the spreads, s.
    pub const TAU_S: f64 = 1.0;
    /// A spread this many times the floor still counts as quiet. The spread's own
    /// estimation noise over a second, about 15 %, and the floor, the least of many such
    /// estimates, put rest at up to about 1.5× the floor; moving at a few m/s is beyond it.
    pub const RATIO: f64 = 1.8;
    /// Relative rise of the floor per second.
    pub const FLOOR_RISE_PER_S: f64 = 1.0 / 600.0;

    /// Takes an accelerometer sample (m/s², any frame).
    pub fn push_acc(&mut self, t_s: f64, mps2: &[f64; 3]) {
        self.acc
            .push(t_s, mps2, Self::TAU_S, Self::FLOOR_RISE_PER_S);
    }

    /// Takes a gyro sample (rad/s, any frame).
    pub fn push_gyr(&mut self, t_s: f64, rad_s: &[f64; 3]) {
        self.gyr
            .push(t_s, rad_s, Self::TAU_S, Self::FLOOR_RISE_PER_S);
    }

    /// Whether the vehicle stands still at `t_s`: the accelerometer quiet, and the gyro
    /// too if it was heard in the last second.
    /// An accelerometer slower than 10 Hz never says still.
    pub fn still(&self, t_s: f64) -> bool {
        let gyro_heard = self.gyr.run_since_s.is_some() && t_s - self.gyr.last_t_s <= 1.0;
        let gyro_quiet = !gyro_heard || self.gyr.quiet(t_s, Self::RATIO).unwrap_or(false);
        self.acc.quiet(t_s, Self::RATIO).unwrap_or(false) && gyro_quiet
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reproducible noise in [−1, 1].
    fn noise(i: u64) -> f64 {
        let x = i
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn rest_is_quiet_and_driving_is_not() {
        let mut d = StandstillDetector::default();
        let mut t = 0.0;
        let mut i = 0u64;
        let mut step = |d: &mut StandstillDetector, sigma: f64| {
            t += 0.05;
            i += 3;
            let a = [
                sigma * noise(i),
                sigma * noise(i + 1),
                -9.81 + sigma * noise(i + 2),
            ];
            d.push_acc(t, &a);
            t
        };
        // 30 s at rest (0.05 m/s² of noise), 30 s driving (three times that), rest again.
        let mut still_at_rest = 0;
        for k in 0..600 {
            let t = step(&mut d, 0.05);
            if k > 100 && d.still(t) {
                still_at_rest += 1;
            }
        }
        assert!(still_at_rest > 450, "{still_at_rest} of 499");
        let mut still_driving = 0;
        for k in 0..600 {
            let t = step(&mut d, 0.15);
            if k > 60 && d.still(t) {
                still_driving += 1;
            }
        }
        assert_eq!(still_driving, 0);
        let mut again = 0;
        for k in 0..200 {
            let t = step(&mut d, 0.05);
            if k > 80 && d.still(t) {
                again += 1;
            }
        }
        assert!(again > 100, "{again} of 119");
    }

    #[test]
    fn a_slow_accelerometer_never_says_still() {
        let mut d = StandstillDetector::default();
        for i in 0..100 {
            d.push_acc(f64::from(i), &[0.0, 0.0, -9.81]);
            assert!(!d.still(f64::from(i)));
        }
    }

    #[test]
    fn nothing_is_still_before_the_floor_is_known() {
        let mut d = StandstillDetector::default();
        d.push_acc(0.0, &[0.0, 0.0, -9.81]);
        d.push_acc(0.05, &[0.0, 0.0, -9.81]);
        assert!(!d.still(0.05));
    }
}
