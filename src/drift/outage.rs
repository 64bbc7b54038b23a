//! Where to withhold GNSS: outage windows of a given length, spread over the stretches where
//! the vehicle moves, deterministic for a seed, never overlapping the log's own gaps nor
//! each other, each preceded by a stretch of good GNSS so that every method starts the
//! outage from a fresh fix.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A closed time interval `[start_s, end_s]` on the log's clock, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
}

impl Window {
    /// Length, s.
    pub fn length_s(&self) -> f64 {
        self.end_s - self.start_s
    }
    /// Whether `t_s` lies inside (ends included).
    pub fn contains(&self, t_s: f64) -> bool {
        t_s >= self.start_s && t_s <= self.end_s
    }
    /// Whether two windows share any time.
    pub fn overlaps(&self, o: &Window) -> bool {
        self.start_s <= o.end_s && o.start_s <= self.end_s
    }
}

/// How outage windows are placed. Defaults in parentheses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutageConfig {
    /// No window starts earlier than this after the first fix, s, so navigators can learn
    /// (180).
    pub lead_in_s: f64,
    /// Good GNSS required before each window (and after a log gap), s (60).
    pub recover_s: f64,
    /// A gap between consecutive fixes longer than this many times the median fix interval
    /// (and at least 2 s) is the log's own outage (3).
    pub gap_factor: f64,
    /// The vehicle must move at least this fast at the window's start, m/s (2).
    pub min_start_speed_mps: f64,
    /// and average at least this over the window, m/s (3).
    pub min_mean_speed_mps: f64,
    /// Random extra spacing before each window, up to this, s (40).
    pub jitter_s: f64,
}

impl Default for OutageConfig {
    fn default() -> Self {
        Self {
            lead_in_s: 180.0,
            recover_s: 60.0,
            gap_factor: 3.0,
            min_start_speed_mps: 2.0,
            min_mean_speed_mps: 3.0,
            jitter_s: 40.0,
        }
    }
}

/// A speed sample of the vehicle (from truth, or from the fixes of a real log).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    /// Time, s.
    pub t_s: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
}

/// The log's own GNSS gaps: intervals between consecutive fixes (time-ordered `fix_times`)
/// longer than `max(2 s, gap_factor × median interval)`.
pub(crate) fn log_gaps(fix_times: &[f64], cfg: &OutageConfig) -> Vec<Window> {
    let mut d: Vec<f64> = fix_times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|x| *x > 0.0)
        .collect();
    if d.is_empty() {
        return Vec::new();
    }
    d.sort_by(f64::total_cmp);
    let median = d[d.len() / 2];
    let limit = (cfg.gap_factor * median).max(2.0);
    fix_times
        .windows(2)
        .filter(|w| w[1] - w[0] > limit)
        .map(|w| Window {
            start_s: w[0],
            end_s: w[1],
        })
        .collect()
}

fn speed_at(motion: &[Motion], t: f64) -> f64 {
    let i = motion.partition_point(|m| m.t_s < t);
    match (i.checked_sub(1).map(|j| motion[j]), motion.get(i)) {
        (Some(a), Some(b)) => {
            if (t - a.t_s) <= (b.t_s - t) {
                a.speed_mps
            } else {
                b.speed_mps
            }
        }
        (Some(a), None) => a.speed_mps,
        (None, Some(b)) => b.speed_mps,
        (None, None) => 0.0,
    }
}

fn mean_speed(motion: &[Motion], w: &Window) -> f64 {
    let i0 = motion.partition_point(|m| m.t_s < w.start_s);
    let i1 = motion.partition_point(|m| m.t_s <= w.end_s);
    let s = &motion[i0..i1];
    if s.is_empty() {
        return 0.0;
    }
    s.iter().map(|m| m.speed_mps).sum::<f64>() / s.len() as f64
}

/// Windows of `length_s` over the log: time-ordered, non-overlapping, each starting with the
/// vehicle moving, none within `recover_s` after a log gap or overlapping one, and each
/// followed by a fix (the log goes on after it). Deterministic for `seed`.
pub(crate) fn plan(
    length_s: f64,
    fix_times: &[f64],
    motion: &[Motion],
    cfg: &OutageConfig,
    seed: u64,
) -> Vec<Window> {
    let (Some(&t0), Some(&t1)) = (fix_times.first(), fix_times.last()) else {
        return Vec::new();
    };
    if !(length_s.is_finite() && length_s > 0.0) {
        return Vec::new();
    }
    let gaps = log_gaps(fix_times, cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ length_s.to_bits().rotate_left(17));
    let mut out = Vec::new();
    let mut cursor = t0 + cfg.lead_in_s;
    let step = 5.0;
    loop {
        let start = cursor + rng.random_range(0.0..=cfg.jitter_s.max(0.0));
        let w = Window {
            start_s: start,
            end_s: start + length_s,
        };
        if w.end_s > t1 - 5.0 {
            break;
        }
        // Good GNSS before the window and fixes just after it.
        let guard = Window {
            start_s: w.start_s - cfg.recover_s,
            end_s: w.end_s + 5.0,
        };
        let clear = !gaps.iter().any(|g| g.overlaps(&guard));
        let moving = speed_at(motion, w.start_s) >= cfg.min_start_speed_mps
            && mean_speed(motion, &w) >= cfg.min_mean_speed_mps;
        if clear && moving {
            out.push(w);
            cursor = w.end_s + cfg.recover_s;
        } else {
            cursor += step;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steady(t_end: f64, v: f64) -> (Vec<f64>, Vec<Motion>) {
        let fixes: Vec<f64> = (0..=(t_end as usize)).map(|k| k as f64).collect();
        let motion = fixes
            .iter()
            .map(|&t| Motion {
                t_s: t,
                speed_mps: v,
            })
            .collect();
        (fixes, motion)
    }

    #[test]
    fn windows_are_spread_disjoint_and_deterministic() {
        let (fixes, motion) = steady(1800.0, 15.0);
        let cfg = OutageConfig::default();
        let a = plan(60.0, &fixes, &motion, &cfg, 1);
        let b = plan(60.0, &fixes, &motion, &cfg, 1);
        let c = plan(60.0, &fixes, &motion, &cfg, 2);
        assert_eq!(a, b);
        assert_ne!(a, c);
        // 1800 s − 180 s lead-in, each window 60 s + 60 s recovery + up to 40 s jitter.
        assert!((9..=14).contains(&a.len()), "{}", a.len());
        for w in a.windows(2) {
            assert!(w[1].start_s - w[0].end_s >= cfg.recover_s - 1e-9);
        }
        assert!(
            a.iter()
                .all(|w| (w.length_s() - 60.0).abs() < 1e-9 && w.start_s >= 180.0)
        );
    }

    #[test]
    fn log_gaps_and_standstill_are_avoided() {
        let (mut fixes, mut motion) = steady(1800.0, 15.0);
        // A tunnel from 600 to 700 s, a standstill from 1000 to 1300 s.
        fixes.retain(|t| !(600.0 < *t && *t < 700.0));
        for m in &mut motion {
            if (1000.0..1300.0).contains(&m.t_s) {
                m.speed_mps = 0.0;
            }
        }
        let cfg = OutageConfig::default();
        let gaps = log_gaps(&fixes, &cfg);
        assert_eq!(
            gaps,
            vec![Window {
                start_s: 600.0,
                end_s: 700.0
            }]
        );
        let w = plan(60.0, &fixes, &motion, &cfg, 5);
        for x in &w {
            assert!(x.start_s >= 760.0 || x.end_s < 595.0, "{x:?}");
            assert!(!(1000.0..1300.0).contains(&x.start_s), "{x:?}");
        }
        assert!(!w.is_empty());
    }

    #[test]
    fn empty_and_bad_inputs_give_no_windows() {
        assert!(plan(60.0, &[], &[], &OutageConfig::default(), 1).is_empty());
        let (fixes, motion) = steady(100.0, 10.0);
        assert!(plan(60.0, &fixes, &motion, &OutageConfig::default(), 1).is_empty());
        assert!(plan(f64::NAN, &fixes, &motion, &OutageConfig::default(), 1).is_empty());
    }
}
