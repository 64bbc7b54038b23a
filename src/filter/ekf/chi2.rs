//! Chi-square quantiles for the innovation gates (1 and 2 degrees of freedom).

/// The `p` quantile of chi-square with 2 degrees of freedom: `−2 ln(1 − p)`.
pub(crate) fn quantile_2dof(p: f64) -> f64 {
    -2.0 * crate::math::ln(1.0 - p)
}

/// The `p` quantile of chi-square with 1 degree of freedom: `x²` where `P(|Z| ≤ x) = p`,
/// found by bisection on `erfc` (done once, when the filter is built).
pub(crate) fn quantile_1dof(p: f64) -> f64 {
    let tail = 1.0 - p;
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        // P(|Z| > x) = erfc(x / √2).
        if libm::erfc(mid / core::f64::consts::SQRT_2) > tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x = 0.5 * (lo + hi);
    x * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_quantiles() {
        // Tables: chi2(1) 0.95 = 3.841, 0.9999 = 15.137; chi2(2) 0.95 = 5.991, 0.9999 = 18.421.
        assert!((quantile_1dof(0.95) - 3.841).abs() < 1e-3);
        assert!((quantile_1dof(0.9999) - 15.137).abs() < 1e-3);
        assert!((quantile_2dof(0.95) - 5.991).abs() < 1e-3);
        assert!((quantile_2dof(0.9999) - 18.421).abs() < 1e-3);
    }
}
