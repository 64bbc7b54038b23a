//! How well two series agree over a short window (maths only): the last [`WINDOW`] pairs
//! `(reference, reading)` of an aiding stream against GNSS, with the statistics that say
//! whether the reading's modelled errors (a bias, a scale) explain the difference. The
//! policy that pairs the samples and acts on the figures is
//! [`fusion::demotion`](super::fusion).

use crate::angle::wrap_rad_pi;
use crate::math::{cos, ln, sin, sqrt};

/// Pairs a window holds.
pub(crate) const WINDOW: usize = 16;

/// The latest `N` pairs `(x, y)` ([`WINDOW`] unless given): `x` the GNSS reference, `y` the
/// stream's reading (or `x` a reading's time, `y` its value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PairWindow<const N: usize = WINDOW> {
    x: [f64; N],
    y: [f64; N],
    len: usize,
    next: usize,
}

impl<const N: usize> Default for PairWindow<N> {
    fn default() -> Self {
        Self {
            x: [0.0; N],
            y: [0.0; N],
            len: 0,
            next: 0,
        }
    }
}

/// A straight line `y = slope x + offset` fitted by least squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LineFit {
    /// Slope.
    pub slope: f64,
    /// Root mean square of the residuals, in `y`'s unit.
    pub rms: f64,
    /// Standard deviation of `x`: how well the window determines the slope.
    pub x_spread: f64,
}

impl<const N: usize> PairWindow<N> {
    /// Adds a pair, overwriting the oldest once full.
    pub(crate) fn push(&mut self, x: f64, y: f64) {
        self.x[self.next] = x;
        self.y[self.next] = y;
        self.next = (self.next + 1) % N;
        self.len = (self.len + 1).min(N);
    }

    /// Whether the window holds `N` pairs.
    pub(crate) fn is_full(&self) -> bool {
        self.len == N
    }

    fn pairs(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.x[..self.len]
            .iter()
            .copied()
            .zip(self.y[..self.len].iter().copied())
    }

    /// The median of the `y` whose `x` is within `tolerance` of `x0` (`None` if none is).
    pub(crate) fn median_y_near(&self, x0: f64, tolerance: f64) -> Option<f64> {
        let mut near = [0.0f64; N];
        let mut n = 0;
        for (x, y) in self.pairs() {
            if (x0 - x).abs() <= tolerance {
                near[n] = y;
                n += 1;
            }
        }
        let near = &mut near[..n];
        near.sort_unstable_by(f64::total_cmp);
        (n > 0).then(|| near[n / 2])
    }

    /// The sums of `sin` and `cos` of the angle differences `y − x` (their resultant).
    fn resultant(&self) -> (f64, f64) {
        let (mut s, mut c) = (0.0, 0.0);
        for (x, y) in self.pairs() {
            let d = wrap_rad_pi(y - x);
            s += sin(d);
            c += cos(d);
        }
        (s, c)
    }

    /// Circular standard deviation, rad, of the angle differences `y − x` about their mean
    /// (`√(−2 ln R)`, `R` the mean resultant length): a constant offset between the two
    /// (a heading bias) does not count. `None` when empty.
    pub(crate) fn circular_spread_rad(&self) -> Option<f64> {
        if self.len == 0 {
            return None;
        }
        let (s, c) = self.resultant();
        let n = self.len as f64;
        let r = (sqrt(s * s + c * c) / n).min(1.0);
        Some(if r <= 0.0 {
            f64::INFINITY
        } else {
            sqrt(-2.0 * ln(r))
        })
    }

    /// Mean of the angle differences `y − x`, rad (`None` when empty or without a mean
    /// direction).
    #[cfg(test)]
    pub(crate) fn circular_mean_rad(&self) -> Option<f64> {
        let (s, c) = self.resultant();
        (s != 0.0 || c != 0.0).then(|| crate::math::atan2(s, c))
    }

    /// The scale `k` of `y = k x` (least squares through zero) and the residuals' RMS
    /// relative to the mean `|x|`: a scale error does not count. `None` when empty or
    /// `x` is all zero.
    pub(crate) fn scale_fit(&self) -> Option<(f64, f64)> {
        let (mut sxx, mut sxy, mut sx) = (0.0, 0.0, 0.0);
        for (x, y) in self.pairs() {
            sxx += x * x;
            sxy += x * y;
            sx += x.abs();
        }
        if self.len == 0 || sxx <= 0.0 {
            return None;
        }
        let k = sxy / sxx;
        let mut ss = 0.0;
        for (x, y) in self.pairs() {
            ss += (y - k * x) * (y - k * x);
        }
        let n = self.len as f64;
        Some((k, sqrt(ss / n) / (sx / n)))
    }

    /// The line `y = slope x + offset` by least squares (a scale and a bias do not count).
    /// `None` with fewer than two pairs.
    pub(crate) fn line_fit(&self) -> Option<LineFit> {
        if self.len < 2 {
            return None;
        }
        let n = self.len as f64;
        let (mut mx, mut my) = (0.0, 0.0);
        for (x, y) in self.pairs() {
            mx += x;
            my += y;
        }
        mx /= n;
        my /= n;
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for (x, y) in self.pairs() {
            sxx += (x - mx) * (x - mx);
            sxy += (x - mx) * (y - my);
            syy += (y - my) * (y - my);
        }
        let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        let ss = (syy - slope * sxy).max(0.0);
        Some(LineFit {
            slope,
            rms: sqrt(ss / n),
            x_spread: sqrt(sxx / n),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn filled(f: impl Fn(usize) -> (f64, f64)) -> PairWindow {
        let mut w = PairWindow::default();
        for i in 0..WINDOW {
            let (x, y) = f(i);
            w.push(x, y);
        }
        w
    }

    #[test]
    fn a_constant_offset_has_no_spread_and_is_the_mean() {
        let w = filled(|i| {
            (
                i as f64 * 0.4 - 3.0,
                wrap_rad_pi(i as f64 * 0.4 - 3.0 + 0.5),
            )
        });
        assert!(w.is_full());
        assert_abs_diff_eq!(w.circular_spread_rad().unwrap(), 0.0, epsilon = 1e-6);
        assert_abs_diff_eq!(w.circular_mean_rad().unwrap(), 0.5, epsilon = 1e-12);
    }

    #[test]
    fn alternating_offsets_give_their_circular_spread() {
        // ±0.3 rad about the mean: R = cos 0.3.
        let w = filled(|i| (0.0, if i % 2 == 0 { 0.3 } else { -0.3 }));
        let want = sqrt(-2.0 * ln(cos(0.3)));
        assert_abs_diff_eq!(w.circular_spread_rad().unwrap(), want, epsilon = 1e-12);
        // Opposite directions cancel: no mean direction, an infinite spread.
        let w = filled(|i| (0.0, if i % 2 == 0 { 1.5 } else { -1.5 - 0.1416 }));
        assert!(w.circular_spread_rad().unwrap() > 2.0);
    }

    #[test]
    fn a_scale_is_explained_and_noise_is_not() {
        let w = filled(|i| (10.0 + i as f64, 1.05 * (10.0 + i as f64)));
        let (k, rel) = w.scale_fit().unwrap();
        assert_abs_diff_eq!(k, 1.05, epsilon = 1e-12);
        assert_abs_diff_eq!(rel, 0.0, epsilon = 1e-9);
        let w = filled(|i| (10.0, if i % 2 == 0 { 12.0 } else { 8.0 }));
        let (k, rel) = w.scale_fit().unwrap();
        assert_abs_diff_eq!(k, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(rel, 0.2, epsilon = 1e-12);
        assert_eq!(PairWindow::<WINDOW>::default().scale_fit(), None);
    }

    #[test]
    fn a_line_fit_finds_slope_and_residual() {
        let w = filled(|i| {
            let x = i as f64 * 0.01 - 0.08;
            (x, -x + 0.002)
        });
        let f = w.line_fit().unwrap();
        assert_abs_diff_eq!(f.slope, -1.0, epsilon = 1e-9);
        assert_abs_diff_eq!(f.rms, 0.0, epsilon = 1e-9);
        assert!(f.x_spread > 0.04);
        let mut w = PairWindow::<WINDOW>::default();
        w.push(1.0, 1.0);
        assert_eq!(w.line_fit(), None);
    }

    #[test]
    fn the_median_is_of_the_pairs_near_enough() {
        let mut w = PairWindow::<4>::default();
        for (t, v) in [(0.0, 9.0), (1.0, 5.0), (1.1, 7.0), (1.2, 6.0), (1.3, 100.0)] {
            w.push(t, v);
        }
        // (0, 9) was overwritten; of the rest, 1.3 is too far from 0.9.
        assert_eq!(w.median_y_near(0.9, 0.35), Some(6.0));
        assert_eq!(w.median_y_near(5.0, 0.5), None);
    }

    #[test]
    fn the_oldest_pair_is_overwritten() {
        let mut w = filled(|_| (0.0, 2.0));
        for _ in 0..WINDOW {
            w.push(0.0, 0.0);
        }
        assert_abs_diff_eq!(w.circular_mean_rad().unwrap(), 0.0, epsilon = 1e-12);
    }
}
