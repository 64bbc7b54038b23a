//! The measurement update shared by every source (maths only): innovation covariance, NIS,
//! Kalman gain and the Joseph-form covariance update. Policy (which gate, what to do on a
//! rejection) is the caller's.

use super::state::{A, Matrix, N, PSI, State, Vector, all_finite};
use crate::angle::wrap_rad_pi;
use nalgebra::{SMatrix, SVector};

/// Why an update could not be applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum UpdateError {
    /// The innovation's NIS exceeded the gate.
    Gate {
        /// Normalised innovation squared.
        nis: f64,
    },
    /// `S` was not positive definite, or the result was not finite and SPD.
    Numerical,
}

/// A linearised measurement of dimension `M`: innovation `y = z − h(x)` (angles wrapped),
/// Jacobian `H = ∂h/∂x` and noise covariance `R`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Linearised<const M: usize> {
    /// Innovation.
    pub y: SVector<f64, M>,
    /// Measurement Jacobian.
    pub h: SMatrix<f64, M, N>,
    /// Measurement noise covariance.
    pub r: SMatrix<f64, M, M>,
}

#[cfg(test)]
/// NIS of a linearised measurement against `p`, or `None` when `S` is not positive definite.
pub(crate) fn nis<const M: usize>(p: &Matrix, m: &Linearised<M>) -> Option<f64> {
    let h = Sparse::new(&m.h);
    let s_inv = spd_inverse(&(h.mul(&h.mul_t(p)) + m.r))?;
    let v = m.y.dot(&(s_inv * m.y));
    v.is_finite().then_some(v)
}

#[cfg(test)]
/// Applies the measurement to `state` if its NIS is at most `gate`; otherwise leaves `state`
/// untouched. Returns the NIS on success.
///
/// # Errors
/// [`UpdateError::Gate`] when NIS > `gate`; [`UpdateError::Numerical`] when `S` is singular
/// or the updated state would not be finite with an SPD covariance (state untouched).
pub(crate) fn apply<const M: usize>(
    state: &mut State,
    m: &Linearised<M>,
    gate: f64,
) -> Result<f64, UpdateError> {
    apply_gated_with(state, m, &m.r, gate)
}

/// As [`apply`], but the gate's NIS uses the noise covariance `r_gate` while the update uses
/// `m.r`. A reading whose error is correlated in time is weighted with an inflated `m.r`
/// (so that a run of them is not trusted as independent) yet gated with its own, smaller
/// one (so that a jump of one reading still stands out).
///
/// Every product with `H` visits only its nonzero entries (a measurement touches 1–6 of
/// the 13 states), so the update costs `O(N² M)`.
///
/// # Errors
/// As [`apply`].
pub(crate) fn apply_gated_with<const M: usize>(
    state: &mut State,
    m: &Linearised<M>,
    r_gate: &SMatrix<f64, M, M>,
    gate: f64,
) -> Result<f64, UpdateError> {
    if M == 1 {
        let h: [f64; N] = core::array::from_fn(|j| m.h[(0, j)]);
        return apply_scalar(state, m.y[0], &h, m.r[(0, 0)], r_gate[(0, 0)], gate);
    }
    apply_general(state, m, r_gate, gate)
}

/// [`apply_gated_with`] for any `M`: the computation the scalar one ([`apply_scalar`])
/// reproduces to the bit.
pub(crate) fn apply_general<const M: usize>(
    state: &mut State,
    m: &Linearised<M>,
    r_gate: &SMatrix<f64, M, M>,
    gate: f64,
) -> Result<f64, UpdateError> {
    let h = Sparse::new(&m.h);
    let p = &state.p;
    let u = h.mul_t(p); // P Hᵀ, N×M
    let hph = h.mul(&u); // H P Hᵀ, M×M
    let nis = if r_gate == &m.r {
        None
    } else {
        let Some(gi) = spd_inverse(&(hph + r_gate)) else {
            return Err(UpdateError::Numerical);
        };
        Some(m.y.dot(&(gi * m.y)))
    };
    let s = hph + m.r; // M×M
    let Some(s_inv) = spd_inverse(&s) else {
        return Err(UpdateError::Numerical);
    };
    let nis = nis.unwrap_or_else(|| m.y.dot(&(s_inv * m.y)));
    if !nis.is_finite() {
        return Err(UpdateError::Numerical);
    }
    if nis > gate {
        return Err(UpdateError::Gate { nis });
    }
    // K = P Hᵀ S⁻¹ = U S⁻¹.
    let k: SMatrix<f64, N, M> = u * s_inv;
    let mut x: Vector = state.x + k * m.y;
    x[PSI] = wrap_rad_pi(x[PSI]);
    x[A] = wrap_rad_pi(x[A]);
    // Joseph form (I − K H) P (I − K H)ᵀ + K R Kᵀ, expanded with U = P Hᵀ and S = H U + R:
    // P − K Uᵀ − U Kᵀ + K S Kᵀ = P − K Uᵀ + C Kᵀ with C = K S − U (an identity for any gain
    // K), evaluated on the lower triangle in one pass and mirrored, so exactly symmetric.
    let c: SMatrix<f64, N, M> = k * s - u;
    let mut p_new: Matrix = *p;
    for j in 0..N {
        for i in j..N {
            let mut d = 0.0;
            for mm in 0..M {
                d += c[(i, mm)] * k[(j, mm)] - k[(i, mm)] * u[(j, mm)];
            }
            let v = p_new[(i, j)] + d;
            p_new[(i, j)] = v;
            p_new[(j, i)] = v;
        }
    }
    // Cheap health check here (finite, positive variances); the full Cholesky test of
    // positive definiteness runs once per input in the navigator (`State::is_healthy`).
    if !all_finite(&x) || !all_finite(&p_new) || (0..N).any(|i| p_new[(i, i)] <= 0.0) {
        return Err(UpdateError::Numerical);
    }
    state.x = x;
    state.p = p_new;
    Ok(nis)
}

/// [`apply_gated_with`] for a scalar measurement (every one but the GNSS position): innovation
/// `y`, Jacobian row `h`, noise variance `r`, and `r_gate` for the gate's NIS. The same
/// operations on the same numbers as [`apply_general`] with `M = 1`, in the same order (so the
/// same result to the bit, up to the sign of zeros), without its matrix temporaries:
/// `P Hᵀ` gathers the columns of the nonzero entries of `h`, and the new covariance's lower
/// triangle is computed once, checked (finite: its sum is; positive diagonal) and mirrored
/// into `P` only when the update is accepted.
fn apply_scalar(
    state: &mut State,
    y: f64,
    h: &[f64; N],
    r: f64,
    r_gate: f64,
    gate: f64,
) -> Result<f64, UpdateError> {
    let p = &state.p;
    // U = P Hᵀ over the nonzero entries of `h`, in column order.
    let mut u = [0.0f64; N];
    for (col, &v) in h.iter().enumerate() {
        if v != 0.0 {
            let pc = p.column(col);
            for (ui, &pi) in u.iter_mut().zip(pc.iter()) {
                *ui += pi * v;
            }
        }
    }
    let mut hph = 0.0;
    for (col, &v) in h.iter().enumerate() {
        if v != 0.0 {
            hph += v * u[col];
        }
    }
    let nis = if r_gate == r {
        None
    } else {
        let g = hph + r_gate;
        if !(g > 0.0 && g.is_finite()) {
            return Err(UpdateError::Numerical);
        }
        let gi = 1.0 / g;
        Some(y * (gi * y))
    };
    let s = hph + r;
    if !(s > 0.0 && s.is_finite()) {
        return Err(UpdateError::Numerical);
    }
    let s_inv = 1.0 / s;
    let nis = nis.unwrap_or(y * (s_inv * y));
    if !nis.is_finite() {
        return Err(UpdateError::Numerical);
    }
    if nis > gate {
        return Err(UpdateError::Gate { nis });
    }
    let k: [f64; N] = core::array::from_fn(|i| u[i] * s_inv);
    let mut x: Vector = state.x;
    for (xi, &ki) in x.iter_mut().zip(k.iter()) {
        *xi += ki * y;
    }
    x[PSI] = wrap_rad_pi(x[PSI]);
    x[A] = wrap_rad_pi(x[A]);
    // Joseph form as in `apply_general`: P − K Uᵀ + C Kᵀ with C = K S − U, lower triangle.
    let c: [f64; N] = core::array::from_fn(|i| k[i] * s - u[i]);
    let mut lower = [0.0f64; N * (N + 1) / 2];
    let mut at = 0;
    for j in 0..N {
        let pc = p.column(j);
        for i in j..N {
            lower[at] = pc[i] + (0.0 + (c[i] * k[j] - k[i] * u[j]));
            at += 1;
        }
    }
    let finite = super::state::all_finite_slice(&lower);
    // The diagonal of column j is its first element.
    let mut diag_at = 0;
    let mut diag_ok = true;
    for j in 0..N {
        diag_ok &= lower[diag_at] > 0.0;
        diag_at += N - j;
    }
    if !all_finite(&x) || !finite || !diag_ok {
        return Err(UpdateError::Numerical);
    }
    state.x = x;
    let p = &mut state.p;
    let mut at = 0;
    for j in 0..N {
        for i in j..N {
            let v = lower[at];
            p[(i, j)] = v;
            p[(j, i)] = v;
            at += 1;
        }
    }
    Ok(nis)
}

/// The inverse of a symmetric `M×M` innovation covariance, `None` unless it is positive
/// definite: closed forms for the scalar and 2-D measurements (every one the filter makes),
/// a Cholesky factorisation beyond.
#[inline]
pub(crate) fn spd_inverse<const M: usize>(s: &SMatrix<f64, M, M>) -> Option<SMatrix<f64, M, M>> {
    let mut inv = SMatrix::<f64, M, M>::zeros();
    match M {
        1 => {
            let v = s[(0, 0)];
            if !(v > 0.0 && v.is_finite()) {
                return None;
            }
            inv[(0, 0)] = 1.0 / v;
        }
        2 => {
            let (a, b, c) = (s[(0, 0)], 0.5 * (s[(0, 1)] + s[(1, 0)]), s[(1, 1)]);
            let det = a * c - b * b;
            if !(a > 0.0 && det > 0.0 && det.is_finite()) {
                return None;
            }
            inv[(0, 0)] = c / det;
            inv[(1, 1)] = a / det;
            inv[(0, 1)] = -b / det;
            inv[(1, 0)] = -b / det;
        }
        _ => return s.cholesky().map(|c| c.inverse()),
    }
    Some(inv)
}

/// A measurement Jacobian by its nonzero entries: at most `N` per row.
struct Sparse<const M: usize> {
    /// Per row: (column, value) pairs, the first `len[row]` used.
    entries: [[(usize, f64); N]; M],
    len: [usize; M],
}

impl<const M: usize> Sparse<M> {
    fn new(h: &SMatrix<f64, M, N>) -> Self {
        let mut entries = [[(0usize, 0.0f64); N]; M];
        let mut len = [0usize; M];
        for row in 0..M {
            for col in 0..N {
                let v = h[(row, col)];
                if v != 0.0 {
                    entries[row][len[row]] = (col, v);
                    len[row] += 1;
                }
            }
        }
        Self { entries, len }
    }

    /// `X Hᵀ` for an `N×N` matrix `X`: `N×M`.
    #[inline]
    fn mul_t(&self, x: &Matrix) -> SMatrix<f64, N, M> {
        let mut out = SMatrix::<f64, N, M>::zeros();
        for row in 0..M {
            for &(col, v) in &self.entries[row][..self.len[row]] {
                for i in 0..N {
                    out[(i, row)] += x[(i, col)] * v;
                }
            }
        }
        out
    }

    /// `H X` for an `N×M` matrix `X`: `M×M`.
    #[inline]
    fn mul(&self, x: &SMatrix<f64, N, M>) -> SMatrix<f64, M, M> {
        let mut out = SMatrix::<f64, M, M>::zeros();
        for row in 0..M {
            for &(col, v) in &self.entries[row][..self.len[row]] {
                for c in 0..M {
                    out[(row, c)] += v * x[(col, c)];
                }
            }
        }
        out
    }
}
