//! Yaw-rate gyro measurement model (maths only): `z = (1 + s_g) ω + b_g`, and the zero-rate
//! pseudo-measurement of a stopped vehicle (`ω = 0`).

use super::state::{BG, N, SG, Vector, W};
use super::update::Linearised;
use nalgebra::{SMatrix, SVector};

/// Linearised gyro measurement `rate_rad_s` about body z (down) with variance `var`.
pub(crate) fn gyro(x: &Vector, rate_rad_s: f64, var: f64) -> Linearised<1> {
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, W)] = 1.0 + x[SG];
    h[(0, SG)] = x[W];
    h[(0, BG)] = 1.0;
    Linearised {
        y: SVector::<f64, 1>::new(rate_rad_s - (1.0 + x[SG]) * x[W] - x[BG]),
        h,
        r: SMatrix::<f64, 1, 1>::new(var),
    }
}

/// A stopped vehicle does not turn: pseudo-measurement `ω = 0` with variance `var`.
pub(crate) fn zero_rate(x: &Vector, var: f64) -> Linearised<1> {
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, W)] = 1.0;
    Linearised {
        y: SVector::<f64, 1>::new(-x[W]),
        h,
        r: SMatrix::<f64, 1, 1>::new(var),
    }
}
