//! Latency from the arrival of the input that made an epoch due to the epoch's bytes being
//! written: a fixed histogram shared by the output threads (10 µs buckets up to 50 ms).

use crate::units::US_PER_MS;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

const BUCKET_US: u64 = 10;
const BUCKETS: usize = 5000;

/// The histogram.
#[derive(Debug)]
pub(crate) struct Latency {
    buckets: Vec<AtomicU64>,
    over: AtomicU64,
    max_us: AtomicU64,
}

impl Default for Latency {
    fn default() -> Self {
        Self {
            buckets: (0..BUCKETS).map(|_| AtomicU64::new(0)).collect(),
            over: AtomicU64::new(0),
            max_us: AtomicU64::new(0),
        }
    }
}

/// Percentiles of the latency, ms (each a bucket's upper edge).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LatencySummary {
    /// Epochs measured.
    pub count: u64,
    /// Median, ms.
    pub p50_ms: f64,
    /// 99th percentile, ms.
    pub p99_ms: f64,
    /// Largest, ms.
    pub max_ms: f64,
}

impl Latency {
    /// Adds one measurement.
    pub(crate) fn record(&self, d: Duration) {
        let us = u64::try_from(d.as_micros()).unwrap_or(u64::MAX);
        let i = usize::try_from(us / BUCKET_US).unwrap_or(usize::MAX);
        match self.buckets.get(i) {
            Some(b) => b.fetch_add(1, Ordering::Relaxed),
            None => self.over.fetch_add(1, Ordering::Relaxed),
        };
        self.max_us.fetch_max(us, Ordering::Relaxed);
    }

    /// The percentiles so far.
    pub(crate) fn summary(&self) -> LatencySummary {
        let counts: Vec<u64> = self
            .buckets
            .iter()
            .map(|b| b.load(Ordering::Relaxed))
            .collect();
        let over = self.over.load(Ordering::Relaxed);
        let count = counts.iter().sum::<u64>() + over;
        let max_ms = self.max_us.load(Ordering::Relaxed) as f64 / US_PER_MS;
        let pct = |p: f64| -> f64 {
            let want = ((count as f64) * p).ceil().max(1.0) as u64;
            let mut acc = 0;
            for (i, c) in counts.iter().enumerate() {
                acc += c;
                if acc >= want {
                    return ((i as u64 + 1) * BUCKET_US) as f64 / US_PER_MS;
                }
            }
            max_ms
        };
        if count == 0 {
            return LatencySummary::default();
        }
        LatencySummary {
            count,
            p50_ms: pct(0.5),
            p99_ms: pct(0.99),
            max_ms,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles() {
        let l = Latency::default();
        for i in 0..100u64 {
            l.record(Duration::from_micros(100 + i));
        }
        l.record(Duration::from_secs(1));
        let s = l.summary();
        assert_eq!(s.count, 101);
        assert!((s.p50_ms - 0.16).abs() < 1e-9, "{s:?}");
        assert!((s.p99_ms - 0.2).abs() < 1e-9, "{s:?}");
        assert_eq!(s.max_ms, 1000.0);
    }
}
