//! The measurement update shared by every source (maths only): innovation covariance, NIS,
//! Kalman gain and the Joseph-form covariance update. Policy (which gate, what to do on a
//! rejection) is the caller's.

use super::state::{A, Matrix, N, PSI, State, Vector, symmetrise};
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
    let s = m.h * p * m.h.transpose() + m.r;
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
/// # Errors
/// As [`apply`].
pub fn apply_gated_with<const M: usize>(
    state: &mut State,
    m: &Linearised<M>,
    r_gate: &SMatrix<f64, M, M>,
    gate: f64,
) -> Result<f64, UpdateError> {
    let p = &state.p;
    let ph_t = p * m.h.transpose(); // N×M
    let hph = m.h * ph_t; // M×M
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
    // K = P Hᵀ S⁻¹, i.e. Kᵀ = S⁻¹ H P.
    let k_t = chol.solve(&ph_t.transpose()); // M×N
    let k = k_t.transpose(); // N×M
    let mut x: Vector = state.x + k * m.y;
    x[PSI] = wrap_rad_pi(x[PSI]);
    x[A] = wrap_rad_pi(x[A]);
    // Joseph form (I − K H) P (I − K H)ᵀ + K R Kᵀ, factored so that it costs O(N² M)
    // instead of two dense N³ products: A = P − K (H P), then A (I − K H)ᵀ = A − (A Hᵀ) Kᵀ.
    let a: Matrix = p - k * ph_t.transpose();
    let mut p_new: Matrix = a - (a * m.h.transpose()) * k_t + k * m.r * k_t;
    symmetrise(&mut p_new);
    // Cheap health check here (finite, positive variances); the full Cholesky test of
    // positive definiteness runs once per input in the navigator (`State::is_healthy`).
    if !x.iter().all(|v| v.is_finite())
        || !p_new.iter().all(|v| v.is_finite())
        || (0..N).any(|i| p_new[(i, i)] <= 0.0)
    {
        return Err(UpdateError::Numerical);
    }
    state.x = x;
    state.p = p_new;
    Ok(nis)
}
