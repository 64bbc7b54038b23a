//! Vehicle speed (odometer, CAN) measurement model (maths only): `z = k · v`.

use super::state::{K, N, State, V, Vector};
use super::update::Linearised;
use nalgebra::{SMatrix, SVector};

/// Linearised speed measurement `speed_mps` (negative in reverse) with variance `var_m2s2`.
pub(crate) fn speed(x: &Vector, speed_mps: f64, var_m2s2: f64) -> Linearised<1> {
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, V)] = x[K];
    h[(0, K)] = x[V];
    Linearised {
        y: SVector::<f64, 1>::new(speed_mps - x[K] * x[V]),
        h,
        r: SMatrix::<f64, 1, 1>::new(var_m2s2),
    }
}

/// NIS of a speed sample `speed_mps` with variance `var_m2s2` against `st`, without forming
/// the Jacobian (`h = [∂/∂v = k, ∂/∂k = v]`); `None` when the innovation variance is not
/// positive.
#[inline]
pub(crate) fn sample_nis(st: &State, speed_mps: f64, var_m2s2: f64) -> Option<f64> {
    let (k, v) = (st.x[K], st.x[V]);
    let p = &st.p;
    let s = k * k * p[(V, V)] + 2.0 * k * v * p[(V, K)] + v * v * p[(K, K)] + var_m2s2;
    let y = speed_mps - k * v;
    let nis = y * y / s;
    (s > 0.0 && nis.is_finite()).then_some(nis)
}

/// A stopped vehicle: pseudo-measurement `v = 0` with variance `var_m2s2`.
pub(crate) fn zero_speed(x: &Vector, var_m2s2: f64) -> Linearised<1> {
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, V)] = 1.0;
    Linearised {
        y: SVector::<f64, 1>::new(-x[V]),
        h,
        r: SMatrix::<f64, 1, 1>::new(var_m2s2),
    }
}
