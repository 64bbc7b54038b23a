//! Speed and yaw-rate samples held back to be fused as one mean (policy only, no filter maths).
//!
//! A CAN bus or an IMU delivers speed and yaw rate at 50–200 Hz; one EKF update per sample
//! is most of the cost of a replay, and buys nothing the mean of the samples does not carry:
//! with white noise of σ per sample, the mean of `n` samples has σ/√n, the same information.
//! So the navigator collects the samples of each stream since its last update
//! ([`FusionSettings::motion_window_s`](super::FusionSettings::motion_window_s)) and fuses
//! their mean at the state's own time, *before* predicting across the interval they cover:
//! the prediction then integrates the mean speed and turn rate over exactly that interval,
//! with no lag. Each speed sample is still gated on its own when it arrives (a glitch does
//! not hide in a mean), and every sample is counted accepted or rejected there.

/// The running mean of one stream's samples since the last update.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mean {
    sum: f64,
    /// Samples taken.
    pub n: u32,
    /// Time of the first sample, s.
    pub first_t_s: f64,
    /// Time of the latest sample, s.
    pub last_t_s: f64,
}

impl Mean {
    /// Adds a sample taken at `t_s`.
    #[inline]
    pub fn add(&mut self, t_s: f64, v: f64) {
        if self.n == 0 {
            self.first_t_s = t_s;
        }
        self.sum += v;
        self.n = self.n.saturating_add(1);
        self.last_t_s = t_s;
    }

    /// The mean, `None` without samples.
    #[inline]
    pub fn mean(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / f64::from(self.n))
    }
}

/// The samples waiting for the next update.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionBatch {
    /// Vehicle speed, m/s.
    pub speed: Mean,
    /// Yaw rate, rad/s.
    pub yaw: Mean,
}

impl MotionBatch {
    /// Whether no sample waits.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.speed.n == 0 && self.yaw.n == 0
    }

    /// When to fuse the batch, s. A batch of several samples covers the interval since the
    /// state's time densely: it is fused there and the prediction carries its mean across.
    /// A single sample (a stream fused sample by sample) is fused at its own time and held
    /// until the next, as a filter fusing every sample would. Never before the state's time.
    pub fn fuse_at_s(&self, state_t_s: f64) -> f64 {
        match (self.speed.n, self.yaw.n) {
            (1, 0) => self.speed.first_t_s.max(state_t_s),
            (0, 1) => self.yaw.first_t_s.max(state_t_s),
            _ => state_t_s,
        }
    }

    /// Empties the batch.
    #[inline]
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_of_samples() {
        let mut b = MotionBatch::default();
        assert!(b.is_empty() && b.speed.mean().is_none());
        b.speed.add(0.01, 10.0);
        b.speed.add(0.02, 12.0);
        b.yaw.add(0.015, -0.1);
        assert_eq!(b.speed.mean(), Some(11.0));
        assert_eq!((b.speed.n, b.speed.last_t_s), (2, 0.02));
        assert_eq!(b.yaw.mean(), Some(-0.1));
        assert_eq!((b.speed.first_t_s, b.yaw.first_t_s), (0.01, 0.015));
        assert_eq!(b.fuse_at_s(0.0), 0.0);
        let mut one = MotionBatch::default();
        one.yaw.add(1.0, 0.2);
        assert_eq!(one.fuse_at_s(0.5), 1.0);
        assert_eq!(one.fuse_at_s(1.2), 1.2);
        b.clear();
        assert!(b.is_empty());
    }
}
