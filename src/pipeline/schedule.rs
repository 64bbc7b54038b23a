//! When a [`DeadReckoner`](super::DeadReckoner) takes estimates: a time grid, or a list of
//! times.
//!
//! An estimate for time `s` is taken once every record with a time at or before `s` has been
//! fused, just before the first record after `s`: it uses everything known at `s` and
//! nothing later.

/// The estimate times.
pub trait Schedule {
    /// The first time of the schedule at or after `t_s`, if there is one.
    fn at_or_after(&self, t_s: f64) -> Option<f64>;
    /// The first time of the schedule strictly after `t_s`, if there is one.
    fn after(&self, t_s: f64) -> Option<f64>;
}

/// No estimates taken: the caller asks [`DeadReckoner::estimate`](super::DeadReckoner::estimate)
/// itself.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Never;

impl Schedule for Never {
    fn at_or_after(&self, _t_s: f64) -> Option<f64> {
        None
    }
    fn after(&self, _t_s: f64) -> Option<f64> {
        None
    }
}

/// Shortest grid interval, s: finer grids are refused (one estimate per millisecond of log is
/// already a thousand rows a second).
pub(crate) const MIN_EVERY_S: f64 = 1e-3;

/// Times `k × every_s` on the log's clock, for every integer `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    every_s: f64,
}

/// A grid interval below `MIN_EVERY_S`, or not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridError {
    /// The interval asked for, s.
    pub every_s: f64,
}

impl core::fmt::Display for GridError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "an estimate every {} s: want a finite interval of at least {} s",
            self.every_s, MIN_EVERY_S
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for GridError {}

impl Grid {
    /// A grid every `every_s` seconds.
    ///
    /// # Errors
    /// [`GridError`] for an interval below `MIN_EVERY_S` or not finite.
    pub fn new(every_s: f64) -> Result<Self, GridError> {
        if every_s.is_finite() && every_s >= MIN_EVERY_S {
            Ok(Self { every_s })
        } else {
            Err(GridError { every_s })
        }
    }

    /// The interval, s.
    pub fn every_s(&self) -> f64 {
        self.every_s
    }

    fn at(&self, k: f64) -> f64 {
        k * self.every_s
    }
}

impl Schedule for Grid {
    fn at_or_after(&self, t_s: f64) -> Option<f64> {
        if !t_s.is_finite() {
            return None;
        }
        let mut k = libm::ceil(t_s / self.every_s);
        // The division rounds: step to the neighbour the comparison asks for.
        if self.at(k - 1.0) >= t_s {
            k -= 1.0;
        }
        if self.at(k) < t_s {
            k += 1.0;
        }
        Some(self.at(k))
    }

    fn after(&self, t_s: f64) -> Option<f64> {
        if !t_s.is_finite() {
            return None;
        }
        let mut k = libm::floor(t_s / self.every_s) + 1.0;
        if self.at(k - 1.0) > t_s {
            k -= 1.0;
        }
        if self.at(k) <= t_s {
            k += 1.0;
        }
        Some(self.at(k))
    }
}

/// A sorted list of times (the drift benchmark's sample times inside its outage windows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Times<'a> {
    times_s: &'a [f64],
}

impl<'a> Times<'a> {
    /// The times, which must be sorted ascending; `None` when they are not (or hold NaN).
    pub fn new(times_s: &'a [f64]) -> Option<Self> {
        times_s
            .windows(2)
            .all(|w| w[0] <= w[1])
            .then_some(Self { times_s })
            .filter(|_| times_s.iter().all(|t| !t.is_nan()))
    }
}

impl Schedule for Times<'_> {
    fn at_or_after(&self, t_s: f64) -> Option<f64> {
        let i = self.times_s.partition_point(|x| *x < t_s);
        self.times_s.get(i).copied()
    }
    fn after(&self, t_s: f64) -> Option<f64> {
        let i = self.times_s.partition_point(|x| *x <= t_s);
        self.times_s.get(i).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_steps_exactly_and_refuses_fine_intervals() {
        let g = Grid::new(0.1).unwrap();
        assert_eq!(g.at_or_after(0.0), Some(0.0));
        assert_eq!(g.at_or_after(0.3), Some(3.0 * 0.1));
        assert_eq!(g.after(3.0 * 0.1), Some(4.0 * 0.1));
        assert_eq!(g.after(0.05), Some(0.1));
        assert_eq!(g.at_or_after(-0.05), Some(-0.0));
        let mut t = g.at_or_after(12.34).unwrap();
        for _ in 0..1000 {
            let n = g.after(t).unwrap();
            assert!(n > t && (n - t - 0.1).abs() < 1e-9, "{t} -> {n}");
            assert_eq!(g.at_or_after(n), Some(n));
            t = n;
        }
        assert!(Grid::new(0.0009).is_err());
        assert!(Grid::new(f64::NAN).is_err());
        assert!(Grid::new(f64::INFINITY).is_err());
        assert!(Grid::new(0.001).is_ok());
        assert_eq!(g.after(f64::NAN), None);
    }

    #[test]
    fn times_are_found_in_order() {
        let v = [1.0, 2.0, 2.0, 5.5];
        let s = Times::new(&v).unwrap();
        assert_eq!(s.at_or_after(0.0), Some(1.0));
        assert_eq!(s.at_or_after(2.0), Some(2.0));
        assert_eq!(s.after(2.0), Some(5.5));
        assert_eq!(s.after(5.5), None);
        assert!(Times::new(&[2.0, 1.0]).is_none());
        assert!(Times::new(&[f64::NAN]).is_none());
    }
}
