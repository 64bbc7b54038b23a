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

/// Discrete process noise over `dt` at `x`: integrated white acceleration along the track
/// (the step's midpoint heading `ψ + ω dt/2`) and white yaw acceleration (with their
/// position/heading cross terms), plus random walks.
#[inline]
pub fn process_noise(x: &Vector, dt: f64, q: &ProcessNoise) -> Matrix {
    let mut m = Matrix::zeros();
    let (s, c) = sin_cos(x[PSI] + 0.5 * x[W] * dt);
    add_process_noise(&mut m, s, c, dt, q);
    m
}

/// `P ← P + Q` ([`process_noise`]) without forming `Q`; `(s, c)` is the sine and cosine of
/// the midpoint heading.
#[inline]
fn add_process_noise(m: &mut Matrix, s: f64, c: f64, dt: f64, q: &ProcessNoise) {
    let dt2 = dt * dt;
    let dt3 = dt2 * dt;
    // Along-track: speed and the position it integrates into.
    let qa = q.accel;
    let pp = qa * dt3 / 3.0;
    let pv = qa * dt2 / 2.0;
    m[(E, E)] += pp * s * s + q.position * dt;
    m[(NO, NO)] += pp * c * c + q.position * dt;
    m[(E, NO)] += pp * s * c;
    m[(NO, E)] += pp * s * c;
    m[(E, V)] += pv * s;
    m[(V, E)] += pv * s;
    m[(NO, V)] += pv * c;
    m[(V, NO)] += pv * c;
    m[(V, V)] += qa * dt;
    // Heading and yaw rate.
    let qw = q.yaw_accel;
    if q.yaw_accel_into_heading {
        m[(PSI, PSI)] += qw * dt3 / 3.0;
        m[(PSI, W)] += qw * dt2 / 2.0;
        m[(W, PSI)] += qw * dt2 / 2.0;
    }
    m[(PSI, PSI)] += q.heading * dt;
    m[(W, W)] += qw * dt;
    m[(K, K)] += q.speed_scale * dt;
    m[(A, A)] += q.heading_bias * dt;
    m[(BG, BG)] += q.gyro_bias * dt;
    m[(SG, SG)] += q.gyro_scale * dt;
    for i in [DB, DC, DD, DE] {
        m[(i, i)] += q.deviation * dt;
    }
}

/// Propagates `state` by `dt` (> 0) in place: `x ← f(x)`, `P ← F P Fᵀ + Q`, symmetrised.
///
/// `F = I + G` with `G` nonzero only in rows `e`, `n`, `ψ` and columns `ψ`, `v`, `ω`
/// ([`jacobian`]), so `F P Fᵀ = P + G P + (G P)ᵀ + G P Gᵀ` is computed on those rows only.
#[inline]
pub fn predict(state: &mut State, dt: f64, q: &ProcessNoise) {
    let x = state.x;
    let psi_m = x[PSI] + 0.5 * x[W] * dt;
    let (s, c) = sin_cos(psi_m);
    let v = x[V];
    // G's rows e, n, ψ over its columns ψ, v, ω (as in `jacobian`).
    let rows = [E, NO, PSI];
    let cols = [PSI, V, W];
    let g = [
        [v * c * dt, s * dt, 0.5 * v * c * dt * dt],
        [-v * s * dt, c * dt, -0.5 * v * s * dt * dt],
        [0.0, 0.0, dt],
    ];
    let p = &mut state.p;
    // G P: 3×N.
    let mut gp = [[0.0f64; N]; 3];
    for (a, out) in gp.iter_mut().enumerate() {
        for (j, o) in out.iter_mut().enumerate() {
            *o = g[a][0] * p[(cols[0], j)] + g[a][1] * p[(cols[1], j)] + g[a][2] * p[(cols[2], j)];
        }
    }
    // G P Gᵀ: 3×3, before P changes.
    let mut gpg = [[0.0f64; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            gpg[a][b] =
                gp[a][cols[0]] * g[b][0] + gp[a][cols[1]] * g[b][1] + gp[a][cols[2]] * g[b][2];
        }
    }
    for (a, &ra) in rows.iter().enumerate() {
        for j in 0..N {
            p[(ra, j)] += gp[a][j];
            p[(j, ra)] += gp[a][j];
        }
    }
    for (a, &ra) in rows.iter().enumerate() {
        for (b, &rb) in rows.iter().enumerate() {
            p[(ra, rb)] += gpg[a][b];
        }
    }
    add_process_noise(p, s, c, dt, q);
    super::state::symmetrise(p);
    // `transition`, with the sine and cosine already at hand.
    let y = &mut state.x;
    y[E] += v * s * dt;
    y[NO] += v * c * dt;
    y[PSI] = wrap_rad_pi(x[PSI] + x[W] * dt);
    state.t_s += dt;
}
