//! Levenberg–Marquardt on a sum of squared residuals, with static matrices (no heap).

use nalgebra::{SMatrix, SVector};

/// Minimises `Σ rᵢ(x)²`. `eval(x, jtj, jtr)` must fill `JᵀJ` and `Jᵀr` and return `Σ rᵢ²`
/// (and is called with `None` when only the cost is needed). Returns the best `x` found and
/// its cost; stops after `max_iter` iterations or when the relative cost change is below
/// 1e-12.
pub(crate) fn levenberg_marquardt<const N: usize>(
    x0: SVector<f64, N>,
    max_iter: usize,
    mut eval: impl FnMut(
        &SVector<f64, N>,
        Option<(&mut SMatrix<f64, N, N>, &mut SVector<f64, N>)>,
    ) -> f64,
) -> (SVector<f64, N>, f64) {
    let mut x = x0;
    let mut jtj = SMatrix::<f64, N, N>::zeros();
    let mut jtr = SVector::<f64, N>::zeros();
    let mut cost = eval(&x, Some((&mut jtj, &mut jtr)));
    if !cost.is_finite() {
        return (x, cost);
    }
    let mut lambda = 1e-3;
    for _ in 0..max_iter {
        let mut a = jtj;
        for i in 0..N {
            a[(i, i)] += lambda * jtj[(i, i)].max(1e-12);
        }
        let Some(chol) = a.cholesky() else {
            lambda *= 10.0;
            continue;
        };
        let step = chol.solve(&(-jtr));
        let xn = x + step;
        let cn = eval(&xn, None);
        if cn.is_finite() && cn < cost {
            let rel = (cost - cn) / cost.max(1e-300);
            x = xn;
            cost = eval(&x, Some((&mut jtj, &mut jtr)));
            lambda = (lambda * 0.3).max(1e-12);
            if rel < 1e-12 {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    (x, cost)
}

/// One-sigma uncertainties of the parameters at a least-squares solution: the square roots
/// of the diagonal of `σ²·(JᵀJ)⁻¹`, with `σ² = cost / (n_obs − N)` the residual variance
/// (the usual linearised covariance; it understates the spread of a fit that is nearly
/// degenerate, so use it to tell well-determined parameters from poorly determined ones,
/// not as an exact error). Pass `residual_variance` `Some(1.0)` when the residuals are
/// already in units of their sigma. `None` when `JᵀJ` is singular or there are no
/// degrees of freedom.
pub(crate) fn parameter_sigmas<const N: usize>(
    jtj: &SMatrix<f64, N, N>,
    cost: f64,
    n_obs: usize,
    residual_variance: Option<f64>,
) -> Option<SVector<f64, N>> {
    let var = match residual_variance {
        Some(v) => v,
        None if n_obs > N => cost / (n_obs - N) as f64,
        None => return None,
    };
    let inv = jtj.cholesky()?.inverse();
    let out = SVector::<f64, N>::from_fn(|i, _| crate::math::sqrt((inv[(i, i)] * var).max(0.0)));
    out.iter().all(|v| v.is_finite()).then_some(out)
}

#[cfg(test)]
/// The covariance `(JᵀJ)⁻¹` of a fit whose residuals are in units of their sigma, `None`
/// when `JᵀJ` is singular.
pub(crate) fn covariance<const N: usize>(jtj: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    let inv = jtj.cholesky()?.inverse();
    inv.iter().all(|v| v.is_finite()).then_some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_a_line() {
        // r_i = a·t_i + b − y_i, y = 2t + 1
        let ts = [0.0, 1.0, 2.0, 3.0];
        let (x, cost) = levenberg_marquardt(SVector::<f64, 2>::zeros(), 50, |x, jac| {
            let mut c = 0.0;
            let mut acc = jac;
            if let Some((jtj, jtr)) = acc.as_mut() {
                jtj.fill(0.0);
                jtr.fill(0.0);
            }
            for &t in &ts {
                let r = x[0] * t + x[1] - (2.0 * t + 1.0);
                c += r * r;
                if let Some((jtj, jtr)) = acc.as_mut() {
                    let j = SVector::<f64, 2>::new(t, 1.0);
                    **jtj += j * j.transpose();
                    **jtr += j * r;
                }
            }
            c
        });
        assert!(
            (x[0] - 2.0).abs() < 1e-6 && (x[1] - 1.0).abs() < 1e-6,
            "{x}"
        );
        assert!(cost < 1e-10);
    }

    #[test]
    fn sigmas_of_a_line_fit_match_the_textbook_formula() {
        // y = 2t + 1 + e with e = ±0.1 alternating: σ² = Σe²/(n − 2), σ_a² = σ²/Σ(t − t̄)²
        let ts: [f64; 6] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let mut jtj = SMatrix::<f64, 2, 2>::zeros();
        for &t in &ts {
            let j = SVector::<f64, 2>::new(t, 1.0);
            jtj += j * j.transpose();
        }
        let cost = 6.0 * 0.01;
        let s = parameter_sigmas(&jtj, cost, 6, None).unwrap();
        let var = cost / 4.0;
        let sxx: f64 = ts.iter().map(|t| (t - 2.5) * (t - 2.5)).sum();
        assert!((s[0] - (var / sxx).sqrt()).abs() < 1e-12);
        assert!(parameter_sigmas(&jtj, cost, 2, None).is_none());
        assert!(parameter_sigmas(&SMatrix::<f64, 2, 2>::zeros(), cost, 6, None).is_none());
        let c = covariance(&jtj).unwrap();
        assert!((c[(0, 0)] - 1.0 / sxx).abs() < 1e-12);
    }
}
