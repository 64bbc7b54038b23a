//! GNSS measurement models (maths only): position (with latency), course and speed over
//! ground. See `docs/filter.md`.

use super::state::{E, N, NO, PSI, V, Vector, W};
use super::update::Linearised;
use crate::angle::wrap_rad_pi;
use crate::math::sin_cos;
use nalgebra::{SMatrix, SVector};

/// Position `[e, n]` in metres on the local frame, measured with per-axis variance `var_m2`.
/// A fix delayed by `latency_s` shows the position `latency_s` earlier:
/// `h = [e − v sin ψ · L, n − v cos ψ · L]`.
pub(crate) fn position(
    x: &Vector,
    e_m: f64,
    n_m: f64,
    var_m2: f64,
    latency_s: f64,
) -> Linearised<2> {
    let (s, c) = sin_cos(x[PSI]);
    let v = x[V];
    let l = latency_s;
    let pred_e = x[E] - v * s * l;
    let pred_n = x[NO] - v * c * l;
    let mut h = SMatrix::<f64, 2, N>::zeros();
    h[(0, E)] = 1.0;
    h[(1, NO)] = 1.0;
    if l != 0.0 {
        h[(0, PSI)] = -v * c * l;
        h[(0, V)] = -s * l;
        h[(1, PSI)] = v * s * l;
        h[(1, V)] = -c * l;
    }
    Linearised {
        y: SVector::<f64, 2>::new(e_m - pred_e, n_m - pred_n),
        h,
        r: SMatrix::<f64, 2, 2>::identity() * var_m2,
    }
}

/// Course over ground, rad: the heading `latency_s` ago (`ψ − ω L`) when moving forward, that
/// + π in reverse (the sign of the speed state decides). Innovation wrapped to (−π, π].
pub(crate) fn course(x: &Vector, course_rad: f64, var_rad2: f64, latency_s: f64) -> Linearised<1> {
    let back = x[PSI] - x[W] * latency_s;
    let pred = if x[V] < 0.0 {
        back + core::f64::consts::PI
    } else {
        back
    };
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, PSI)] = 1.0;
    h[(0, W)] = -latency_s;
    Linearised {
        y: SVector::<f64, 1>::new(wrap_rad_pi(course_rad - pred)),
        h,
        r: SMatrix::<f64, 1, 1>::new(var_rad2),
    }
}

/// Speed over ground `|v|`, m/s.
pub(crate) fn speed(x: &Vector, speed_mps: f64, var_m2s2: f64) -> Linearised<1> {
    let sign = if x[V] < 0.0 { -1.0 } else { 1.0 };
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, V)] = sign;
    Linearised {
        y: SVector::<f64, 1>::new(speed_mps - sign * x[V]),
        h,
        r: SMatrix::<f64, 1, 1>::new(var_m2s2),
    }
}

/// Covariance of the along-track position error that an uncertain GNSS latency (sigma
/// `sigma_s`) causes at the current speed and heading, m².
pub(crate) fn latency_cov(x: &Vector, sigma_s: f64) -> SMatrix<f64, 2, 2> {
    let (s, c) = sin_cos(x[PSI]);
    let d = x[V] * sigma_s;
    let var = d * d;
    SMatrix::<f64, 2, 2>::new(var * s * s, var * s * c, var * s * c, var * c * c)
}
