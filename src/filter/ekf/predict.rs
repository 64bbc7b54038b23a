//! Time update: the motion model, its Jacobian and the process noise (maths only).
//!
//! Midpoint-heading integration over one step `dt`:
//! `ψm = ψ + ω dt/2`, `e' = e + v sin ψm dt`, `n' = n + v cos ψm dt`, `ψ' = ψ + ω dt`;
//! every other state is a random walk. See `docs/filter.md`.
//!
//! Without any motion sensor the turn rate is instead a first-order Gauss-Markov process
//! with time constant `τ` ([`ProcessNoise::yaw_rate_tau_s`]): over a step it decays by
//! `a = exp(−dt/τ)`, the heading turns by `ω h` with `h = τ (1 − a)` (the integral of the
//! decaying rate), and the midpoint heading is `ψ + ω h/2`. `τ = ∞` is the random walk above
//! (`a = 1`, `h = dt`), computed exactly as before.

use super::state::{A, BG, DB, DC, DD, DE, E, K, Matrix, N, NO, PSI, SG, State, V, Vector, W};
use crate::angle::wrap_rad_pi;
use crate::math::sin_cos;

/// Process-noise power spectral densities (variances per second) in state units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ProcessNoise {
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
    /// Time constant of the turn rate's mean reversion towards zero, s; `f64::INFINITY`
    /// makes it a random walk (with a gyro, whose samples it follows).
    pub yaw_rate_tau_s: f64,
}

/// The turn rate's decay `a = exp(−dt/τ)` and the heading's lever `h = τ (1 − a)` over a
/// step of `dt` (`(1, dt)` for `τ = ∞`).
#[inline]
pub(crate) fn yaw_rate_decay(dt: f64, tau_s: f64) -> (f64, f64) {
    if tau_s.is_finite() && tau_s > 0.0 {
        let a = crate::math::exp(-dt / tau_s);
        (a, tau_s * (1.0 - a))
    } else {
        (1.0, dt)
    }
}

#[cfg(test)]
/// The state after `dt` seconds of motion (no noise), the turn rate a random walk.
#[inline]
pub(crate) fn transition(x: &Vector, dt: f64) -> Vector {
    transition_with(x, dt, f64::INFINITY)
}

/// Jacobian `∂transition/∂x` at `x`.
#[inline]
// Its callers outside tests are the std-only smoothing and replay code.
#[cfg_attr(not(feature = "std"), allow(dead_code))]
pub(crate) fn jacobian(x: &Vector, dt: f64) -> Matrix {
    jacobian_with(x, dt, f64::INFINITY)
}

#[cfg(test)]
/// The state after `dt` seconds of motion (no noise), the turn rate reverting to zero with
/// time constant `yaw_rate_tau_s` (`f64::INFINITY`: [`transition`]).
#[inline]
pub(crate) fn transition_with(x: &Vector, dt: f64, yaw_rate_tau_s: f64) -> Vector {
    let (a, h) = yaw_rate_decay(dt, yaw_rate_tau_s);
    let mut y = *x;
    let psi_m = x[PSI] + 0.5 * x[W] * h;
    let (s, c) = sin_cos(psi_m);
    y[E] += x[V] * s * dt;
    y[NO] += x[V] * c * dt;
    y[PSI] = wrap_rad_pi(x[PSI] + x[W] * h);
    y[W] = a * x[W];
    y
}

/// Jacobian `∂transition_with/∂x` at `x`.
#[inline]
pub(crate) fn jacobian_with(x: &Vector, dt: f64, yaw_rate_tau_s: f64) -> Matrix {
    let (a, h) = yaw_rate_decay(dt, yaw_rate_tau_s);
    let mut f = Matrix::identity();
    let psi_m = x[PSI] + 0.5 * x[W] * h;
    let (s, c) = sin_cos(psi_m);
    let v = x[V];
    f[(E, PSI)] = v * c * dt;
    f[(E, V)] = s * dt;
    f[(E, W)] = 0.5 * v * c * dt * h;
    f[(NO, PSI)] = -v * s * dt;
    f[(NO, V)] = c * dt;
    f[(NO, W)] = -0.5 * v * s * dt * h;
    f[(PSI, W)] = h;
    f[(W, W)] = a;
    f
}

#[cfg(test)]
/// Discrete process noise over `dt` at `x`: integrated white acceleration along the track
/// (the step's midpoint heading `ψ + ω dt/2`) and white yaw acceleration (with their
/// position/heading cross terms), plus random walks.
#[inline]
pub(crate) fn process_noise(x: &Vector, dt: f64, q: &ProcessNoise) -> Matrix {
    let mut m = Matrix::zeros();
    let (_, h) = yaw_rate_decay(dt, q.yaw_rate_tau_s);
    let (s, c) = sin_cos(x[PSI] + 0.5 * x[W] * h);
    add_process_noise(&mut m, s, c, dt, q);
    m
}

/// `P ← P + Q` ([`process_noise`]) without forming `Q`; `(s, c)` is the sine and cosine of
/// the midpoint heading.
#[inline]
pub(crate) fn add_process_noise(m: &mut Matrix, s: f64, c: f64, dt: f64, q: &ProcessNoise) {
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
/// `F = I + G` with `G` nonzero only in rows `e`, `n`, `ψ`, `ω` and columns `ψ`, `v`, `ω`
/// ([`jacobian_with`] at `q.yaw_rate_tau_s`), so `F P Fᵀ = P + G P + (G P)ᵀ + G P Gᵀ` is
/// computed on those rows only; rows `ψ` and `ω` of `G` have their one entry in column `ω`.
/// `P` comes in exactly symmetric (every operation on it keeps it so): an element outside
/// the block of the four rows and their columns changes by the same `G P` term on both sides
/// of the diagonal, so only that block's six pairs need symmetrising (`G P Gᵀ` is not
/// symmetric to rounding). The result is the one of the plain `P + G P + (G P)ᵀ + G P Gᵀ`
/// loops followed by a full symmetrisation, to the bit (up to the sign of zeros).
#[inline]
pub(crate) fn predict(state: &mut State, dt: f64, q: &ProcessNoise) {
    let x = state.x;
    let (a, h) = yaw_rate_decay(dt, q.yaw_rate_tau_s);
    let psi_m = x[PSI] + 0.5 * x[W] * h;
    let (s, c) = sin_cos(psi_m);
    let v = x[V];
    // G's rows e and n over its columns ψ, v, ω; rows ψ and ω are `h` and `a − 1` in column ω.
    let g_e = [v * c * dt, s * dt, 0.5 * v * c * dt * h];
    let g_n = [-v * s * dt, c * dt, -0.5 * v * s * dt * h];
    let g_w = a - 1.0;
    let p = &mut state.p;
    // G P: 4×N, rows e, n, ψ, ω.
    let mut gp = [[0.0f64; N]; 4];
    for j in 0..N {
        let (pp, pv, pw) = (p[(PSI, j)], p[(V, j)], p[(W, j)]);
        gp[0][j] = g_e[0] * pp + g_e[1] * pv + g_e[2] * pw;
        gp[1][j] = g_n[0] * pp + g_n[1] * pv + g_n[2] * pw;
        gp[2][j] = h * pw;
        gp[3][j] = g_w * pw;
    }
    // G P Gᵀ: 4×4 over rows (e, n, ψ, ω), before P changes.
    let mut gpg = [[0.0f64; 4]; 4];
    for (i, out) in gpg.iter_mut().enumerate() {
        let (gps, gpv, gpw) = (gp[i][PSI], gp[i][V], gp[i][W]);
        out[0] = gps * g_e[0] + gpv * g_e[1] + gpw * g_e[2];
        out[1] = gps * g_n[0] + gpv * g_n[1] + gpw * g_n[2];
        out[2] = gpw * h;
        out[3] = gpw * g_w;
    }
    const ROWS: [usize; 4] = [E, NO, PSI, W];
    const OTHERS: [usize; N - 4] = [V, K, A, BG, SG, DB, DC, DD, DE];
    // Outside the block: the same sum on both sides.
    for (i, &ri) in ROWS.iter().enumerate() {
        for &j in &OTHERS {
            let m = p[(ri, j)] + gp[i][j];
            p[(ri, j)] = m;
            p[(j, ri)] = m;
        }
    }
    // The block: (P + G P + (G P)ᵀ) is symmetric in it too; then G P Gᵀ on each side.
    for (i, &ri) in ROWS.iter().enumerate() {
        let d = (p[(ri, ri)] + gp[i][ri]) + gp[i][ri];
        p[(ri, ri)] = d + gpg[i][i];
        for (k, &rk) in ROWS.iter().enumerate().skip(i + 1) {
            let m = (p[(ri, rk)] + gp[i][rk]) + gp[k][ri];
            p[(ri, rk)] = m + gpg[i][k];
            p[(rk, ri)] = m + gpg[k][i];
        }
    }
    add_process_noise(p, s, c, dt, q);
    for (i, &ri) in ROWS.iter().enumerate() {
        for &rk in &ROWS[i + 1..] {
            let m = 0.5 * (p[(ri, rk)] + p[(rk, ri)]);
            p[(ri, rk)] = m;
            p[(rk, ri)] = m;
        }
    }
    // `transition`, with the sine and cosine already at hand.
    let y = &mut state.x;
    y[E] += v * s * dt;
    y[NO] += v * c * dt;
    y[PSI] = wrap_rad_pi(x[PSI] + x[W] * h);
    y[W] = a * x[W];
    state.t_s += dt;
}
