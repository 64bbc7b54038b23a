//! The radius of the circle around the estimate that holds 95 % of a 2-D Gaussian's mass.

use crate::math::{exp, sqrt};

/// `√χ²₂(0.95) = √(−2 ln 0.05)`: the 95 % radius of a circular Gaussian, in per-axis sigmas.
pub(crate) const K95_2D: f64 = 2.447_746_830_680_816_6;
/// `√χ²₁(0.95)`: the 95 % half-width of a 1-D Gaussian, in sigmas.
pub(crate) const K95_1D: f64 = 1.959_963_984_540_054_3;

/// `mass_within_q` over `nodes` midpoint nodes, each `q(u)` computed on the way.
#[cfg(test)]
fn mass_within(r: f64, l1: f64, l2: f64, nodes: usize) -> (f64, f64) {
    let (mut acc, mut slope) = (0.0, 0.0);
    for i in 0..nodes {
        let e = node_term(r, node_variance(i, l1, l2, nodes), &mut slope);
        acc += 1.0 - e;
    }
    (acc / nodes as f64, slope / nodes as f64)
}

/// Probability that a zero-mean Gaussian with principal variances `l1`, `l2` lies within `r`,
/// and its derivative in `r`. With `tan θ = √(l2/l1) tan u` the polar integral becomes
/// `P(r) = (1/2π) ∫₀^{2π} (1 − exp(−r² / (2 q(u)))) du`, `q(u) = l1 cos²u + l2 sin²u`:
/// a bounded, smooth periodic integrand, taken by the midpoint rule on a quarter period.
///
/// The midpoint rule converges geometrically on such an integrand, the faster the rounder the
/// ellipse: `q.len()` nodes from [`nodes_for`] keep the error below 1e-9 of the radius. `q` holds
/// `q(u)` at the nodes: they do not change with `r`.
fn mass_within_q(r: f64, q: &[f64]) -> (f64, f64) {
    let (mut acc, mut slope) = (0.0, 0.0);
    for &qi in q {
        let e = node_term(r, qi, &mut slope);
        acc += 1.0 - e;
    }
    (acc / q.len() as f64, slope / q.len() as f64)
}

/// `q(u)` at midpoint node `i` of `nodes`.
#[inline]
fn node_variance(i: usize, l1: f64, l2: f64, nodes: usize) -> f64 {
    let u = (i as f64 + 0.5) * core::f64::consts::FRAC_PI_2 / nodes as f64;
    let (s, c) = crate::math::sin_cos(u);
    l1 * c * c + l2 * s * s
}

/// The integrand `exp(−r²/(2q))` at a node, its term of the slope added to `slope`.
#[inline]
fn node_term(r: f64, q: f64, slope: &mut f64) -> f64 {
    let e = exp(-0.5 * r * r / q);
    *slope += r / q * e;
    e
}

/// The most nodes [`nodes_for`] asks for.
const MAX_NODES: usize = 48;

/// Midpoint nodes on the quarter period for principal variances with ratio `l2/l1 ∈ (0, 1]`.
fn nodes_for(ratio: f64) -> usize {
    if ratio >= 0.25 {
        12
    } else if ratio >= 0.02 {
        24
    } else {
        48
    }
}

/// 95 % horizontal radius, m, of the position covariance `[[ee, en], [en, nn]]` (m²).
/// Returns `f64::INFINITY` for a non-finite or non-positive covariance.
pub(crate) fn radius95_m(ee: f64, en: f64, nn: f64) -> f64 {
    if !(ee.is_finite() && en.is_finite() && nn.is_finite()) || ee <= 0.0 || nn <= 0.0 {
        return f64::INFINITY;
    }
    let tr = 0.5 * (ee + nn);
    let d = sqrt((0.5 * (ee - nn)) * (0.5 * (ee - nn)) + en * en);
    let l1 = tr + d;
    let l2 = (tr - d).max(l1 * 1e-12);
    // K95_2D: the isotropic answer; the true one lies in [K95_1D, K95_2D]·√l1.
    // Newton's method from the isotropic answer, kept inside that bracket (bisecting when a
    // step would leave it); it converges in a handful of steps.
    let (mut lo, mut hi) = (K95_1D * sqrt(l1), K95_2D * sqrt(l1));
    let mut r = hi;
    let nodes = nodes_for(l2 / l1);
    let mut q_at = [0.0f64; MAX_NODES];
    for (i, q) in q_at.iter_mut().enumerate().take(nodes) {
        *q = node_variance(i, l1, l2, nodes);
    }
    let q = &q_at[..nodes];
    for _ in 0..40 {
        let (mass, slope) = mass_within_q(r, q);
        let f = mass - 0.95;
        if f < 0.0 {
            lo = r;
        } else {
            hi = r;
        }
        let newton = r - f / slope;
        let next = if slope > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - r).abs() <= 1e-10 * r {
            return next;
        }
        r = next;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_95_constants_are_the_chi_square_quantiles() {
        use super::super::chi2::{quantile_1dof, quantile_2dof};
        assert!((K95_2D - sqrt(quantile_2dof(0.95))).abs() < 1e-12);
        assert!((K95_1D - sqrt(quantile_1dof(0.95))).abs() < 1e-9);
    }

    #[test]
    fn isotropic_and_elongated() {
        // Isotropic: r = σ √(−2 ln 0.05).
        assert!((radius95_m(4.0, 0.0, 4.0) - 2.0 * K95_2D).abs() < 1e-6);
        // Nearly 1-D: r → 1.96 σ.
        assert!((radius95_m(1.0, 0.0, 1e-10) - 1.959_964).abs() < 2e-2);
        assert!((radius95_m(1.0, 0.0, 1e-4) - 1.960).abs() < 1e-2);
        // Rotation invariance.
        let a = radius95_m(5.0, 0.0, 1.0);
        let (c, s) = (0.6f64, 0.8f64);
        let ee = 5.0 * c * c + s * s;
        let nn = 5.0 * s * s + c * c;
        let en = (5.0 - 1.0) * c * s;
        assert!((radius95_m(ee, en, nn) - a).abs() < 1e-6);
        assert!(radius95_m(f64::NAN, 0.0, 1.0).is_infinite());
    }

    #[test]
    fn fewer_nodes_for_round_ellipses_agree_with_many() {
        // The radius with the node count in use against 400 nodes, over aspect ratios.
        for k in 0..=60 {
            let ratio = 10f64.powf(-(k as f64) / 10.0); // 1 … 1e-6
            let (l1, l2) = (4.0, 4.0 * ratio);
            let reference = {
                let (mut lo, mut hi) = (K95_1D * 2.0, K95_2D * 2.0);
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if mass_within(mid, l1, l2, 400).0 < 0.95 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            };
            let r = radius95_m(l1, 0.0, l2);
            assert!(
                (r - reference).abs() < 1e-8 * reference,
                "ratio {ratio}: {r} vs {reference}"
            );
        }
    }
}
