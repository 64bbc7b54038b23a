//! Vehicle speed (odometer, CAN) measurement model (maths only): `z = k · v`.

use super::state::{K, N, V, Vector};
use super::update::Linearised;
use nalgebra::{SMatrix, SVector};

/// Linearised speed measurement `speed_mps` (negative in reverse) with variance `var_m2s2`.
pub fn speed(x: &Vector, speed_mps: f64, var_m2s2: f64) -> Linearised<1> {
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, V)] = x[K];
    h[(0, K)] = x[V];
    Linearised {
        y: SVector::<f64, 1>::new(speed_mps - x[K] * x[V]),
        h,
        r: SMatrix::<f64, 1, 1>::new(var_m2s2),
    }
}

/// A stopped vehicle: pseudo-measurement `v = 0` with variance `var_m2s2`.
pub fn zero_speed(x: &Vector, var_m2s2: f64) -> Linearised<1> {
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, V)] = 1.0;
    Linearised {
        y: SVector::<f64, 1>::new(-x[V]),
        h,
        r: SMatrix::<f64, 1, 1>::new(var_m2s2),
    }
}
