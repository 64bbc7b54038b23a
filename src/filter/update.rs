//! The measurement update shared by every source (maths only): innovation covariance, NIS,
//! Kalman gain and the Joseph-form covariance update. Policy (which gate, what to do on a
//! rejection) is the caller's.

use super::state::{A, Matrix, N, PSI, State, Vector, all_finite, symmetrise};
use crate::angle::wrap_rad_pi;
use nalgebra::{SMatrix, SVector};

/// Why an update could not be applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UpdateError {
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
pub struct Linearised<const M: usize> {
    /// Innovation.
    pub y: SVector<f64, M>,
    /// Measurement Jacobian.
    pub h: SMatrix<f64, M, N>,
    /// Measurement noise covariance.
    pub r: SMatrix<f64, M, M>,
}

/// NIS of a linearised measurement against `p`, or `None` when `S` is not positive definite.
pub fn nis<const M: usize>(p: &Matrix, m: &Linearised<M>) -> Option<f64> {
    let h = Sparse::new(&m.h);
    let s = h.mul(&h.mul_t(p)) + m.r;
    let chol = s.cholesky()?;
    let sy = chol.solve(&m.y);
    let v = m.y.dot(&sy);
    v.is_finite().then_some(v)
}

/// Applies the measurement to `state` if its NIS is at most `gate`; otherwise leaves `state`
/// untouched. Returns the NIS on success.
///
/// # Errors
/// [`UpdateError::Gate`] when NIS > `gate`; [`UpdateError::Numerical`] when `S` is singular
/// or the updated state would not be finite with an SPD covariance (state untouched).
pub fn apply<const M: usize>(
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
pub fn apply_gated_with<const M: usize>(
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
        let Some(cg) = (hph + r_gate).cholesky() else {
            return Err(UpdateError::Numerical);
        };
        Some(m.y.dot(&cg.solve(&m.y)))
    };
    let s = hph + m.r; // M×M
    let Some(chol) = s.cholesky() else {
        return Err(UpdateError::Numerical);
    };
    let nis = nis.unwrap_or_else(|| m.y.dot(&chol.solve(&m.y)));
    if !nis.is_finite() {
        return Err(UpdateError::Numerical);
    }
    if nis > gate {
        return Err(UpdateError::Gate { nis });
    }
    // K = P Hᵀ S⁻¹, i.e. Kᵀ = S⁻¹ H P = S⁻¹ Uᵀ.
    let k: SMatrix<f64, N, M> = chol.solve(&u.transpose()).transpose();
    let mut x: Vector = state.x + k * m.y;
    x[PSI] = wrap_rad_pi(x[PSI]);
    x[A] = wrap_rad_pi(x[A]);
    // Joseph form (I − K H) P (I − K H)ᵀ + K R Kᵀ, in two rank-M passes:
    // A = (I − K H) P = P − K Uᵀ, then A (I − K H)ᵀ + K R Kᵀ = A + (K R − A Hᵀ) Kᵀ.
    let mut a: Matrix = *p;
    add_outer(&mut a, &(-k), &u);
    let c: SMatrix<f64, N, M> = k * m.r - h.mul_t(&a);
    let mut p_new = a;
    add_outer(&mut p_new, &c, &k);
    symmetrise(&mut p_new);
    // Cheap health check here (finite, positive variances); the full Cholesky test of
    // positive definiteness runs once per input in the navigator (`State::is_healthy`).
    if !all_finite(&x) || !all_finite(&p_new) || (0..N).any(|i| p_new[(i, i)] <= 0.0) {
        return Err(UpdateError::Numerical);
    }
    state.x = x;
    state.p = p_new;
    Ok(nis)
}

/// `P ← P + L Rᵀ` for `N×M` factors (a rank-`M` update), column by column.
#[inline]
fn add_outer<const M: usize>(p: &mut Matrix, l: &SMatrix<f64, N, M>, r: &SMatrix<f64, N, M>) {
    for j in 0..N {
        for mm in 0..M {
            let rj = r[(j, mm)];
            if rj == 0.0 {
                continue;
            }
            for i in 0..N {
                p[(i, j)] += l[(i, mm)] * rj;
            }
        }
    }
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
