//! Time update: the motion model, its Jacobian and the process noise (maths only).
//!
//! Midpoint-heading integration over one step `dt`:
//! `ψm = ψ + ω dt/2`, `e' = e + v sin ψm dt`, `n' = n + v cos ψm dt`, `ψ' = ψ + ω dt`;
//! every other state is a random walk. See `docs/filter.md`.

use super::state::{A, BG, DB, DC, DD, DE, E, K, Matrix, N, NO, PSI, SG, State, V, Vector, W};
use crate::angle::wrap_rad_pi;
use crate::math::sin_cos;

/// Process-noise power spectral densities (variances per second) in state units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoise {
    /// Acceleration, (m/s²)²/Hz.
    pub accel: f64,
    /// Yaw acceleration, (rad/s²)²/Hz.
    pub yaw_accel: f64,
    /// Whether the yaw acceleration also integrates into the heading within the step
    /// (`Q_ψψ = q dt³/3`, `Q_ψω = q dt²/2`). `false` with a gyro: the turn-rate state then
    /// follows the gyro sample by sample, and the heading's uncertainty comes from the gyro's
    /// (through `F`), not from the loose turn-rate noise that lets the state follow it.
    pub yaw_accel_into_heading: bool,
    /// Heading random walk, rad²/s (used without a gyro: turns begin faster than a steady
    /// turn-rate state follows).
    pub heading: f64,
    /// Position random walk, m²/s.
    pub position: f64,
    /// Speed scale, 1/s.
    pub speed_scale: f64,
    /// Heading bias, rad²/s.
    pub heading_bias: f64,
    /// Deviation coefficients, rad²/s.
    pub deviation: f64,
    /// Gyro bias, (rad/s)²/s.
    pub gyro_bias: f64,
    /// Gyro scale, 1/s.
    pub gyro_scale: f64,
}

/// The state after `dt` seconds of motion (no noise).
#[inline]
pub fn transition(x: &Vector, dt: f64) -> Vector {
    let mut y = *x;
    let psi_m = x[PSI] + 0.5 * x[W] * dt;
    let (s, c) = sin_cos(psi_m);
    y[E] += x[V] * s * dt;
    y[NO] += x[V] * c * dt;
    y[PSI] = wrap_rad_pi(x[PSI] + x[W] * dt);
    y
}

/// Jacobian `∂transition/∂x` at `x`.
#[inline]
pub fn jacobian(x: &Vector, dt: f64) -> Matrix {
    let mut f = Matrix::identity();
    let psi_m = x[PSI] + 0.5 * x[W] * dt;
    let (s, c) = sin_cos(psi_m);
    let v = x[V];
    f[(E, PSI)] = v * c * dt;
    f[(E, V)] = s * dt;
    f[(E, W)] = 0.5 * v * c * dt * dt;
    f[(NO, PSI)] = -v * s * dt;
    f[(NO, V)] = c * dt;
    f[(NO, W)] = -0.5 * v * s * dt * dt;
    f[(PSI, W)] = dt;
    f
}

/// Discrete process noise over `dt` at `x`: integrated white acceleration along track and
/// white yaw acceleration (with their position/heading cross terms), plus random walks.
#[inline]
pub fn process_noise(x: &Vector, dt: f64, q: &ProcessNoise) -> Matrix {
    let mut m = Matrix::zeros();
    let (s, c) = sin_cos(x[PSI]);
    let dt2 = dt * dt;
    let dt3 = dt2 * dt;
    // Along-track: speed and the position it integrates into.
    let qa = q.accel;
    let pp = qa * dt3 / 3.0;
    let pv = qa * dt2 / 2.0;
    m[(E, E)] = pp * s * s + q.position * dt;
    m[(NO, NO)] = pp * c * c + q.position * dt;
    m[(E, NO)] = pp * s * c;
    m[(NO, E)] = pp * s * c;
    m[(E, V)] = pv * s;
    m[(V, E)] = pv * s;
    m[(NO, V)] = pv * c;
    m[(V, NO)] = pv * c;
    m[(V, V)] = qa * dt;
    // Heading and yaw rate.
    let qw = q.yaw_accel;
    if q.yaw_accel_into_heading {
        m[(PSI, PSI)] = qw * dt3 / 3.0;
        m[(PSI, W)] = qw * dt2 / 2.0;
        m[(W, PSI)] = qw * dt2 / 2.0;
    }
    m[(PSI, PSI)] += q.heading * dt;
    m[(W, W)] = qw * dt;
    m[(K, K)] = q.speed_scale * dt;
    m[(A, A)] = q.heading_bias * dt;
    m[(BG, BG)] = q.gyro_bias * dt;
    m[(SG, SG)] = q.gyro_scale * dt;
    for i in [DB, DC, DD, DE] {
        m[(i, i)] = q.deviation * dt;
    }
    m
}

/// Propagates `state` by `dt` (> 0) in place: `x ← f(x)`, `P ← F P Fᵀ + Q`, symmetrised.
#[inline]
pub fn predict(state: &mut State, dt: f64, q: &ProcessNoise) {
    let f = jacobian(&state.x, dt);
    let qd = process_noise(&state.x, dt, q);
    state.x = transition(&state.x, dt);
    // F = I + G with G nonzero only in rows E, NO, PSI: F P Fᵀ = P + G P + (G P)ᵀ + G P Gᵀ,
    // computed on those rows only.
    let mut gp = [[0.0f64; N]; 3];
    for (r, row) in [E, NO, PSI].into_iter().enumerate() {
        for (j, out) in gp[r].iter_mut().enumerate() {
            let mut acc = 0.0;
            for k in [PSI, V, W] {
                let g = f[(row, k)];
                if k != row && g != 0.0 {
                    acc += g * state.p[(k, j)];
                }
            }
            *out = acc;
        }
    }
    let p = &mut state.p;
    let rows = [E, NO, PSI];
    // G P Gᵀ (3×3 block) before P changes.
    let mut gpg = [[0.0f64; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            let mut acc = 0.0;
            for k in [PSI, V, W] {
                let g = f[(rows[b], k)];
                if k != rows[b] && g != 0.0 {
                    acc += gp[a][k] * g;
                }
            }
            gpg[a][b] = acc;
        }
    }
    for (a, &ra) in rows.iter().enumerate() {
        for j in 0..N {
            p[(ra, j)] += gp[a][j];
        }
    }
    for (a, &ra) in rows.iter().enumerate() {
        for j in 0..N {
            p[(j, ra)] += gp[a][j];
        }
    }
    for (a, &ra) in rows.iter().enumerate() {
        for (b, &rb) in rows.iter().enumerate() {
            p[(ra, rb)] += gpg[a][b];
        }
    }
    *p += qd;
    super::state::symmetrise(p);
    state.t_s += dt;
}
