//! The fusion filter's state vector and covariance (the model is in `docs/filter.md`).
//!
//! | index | symbol | meaning | unit |
//! |---|---|---|---|
//! | 0 | e | east of the local origin | m |
//! | 1 | n | north of the local origin | m |
//! | 2 | ψ | true heading of the body x axis, clockwise from north | rad, (−π, π] |
//! | 3 | v | true speed along body x, negative in reverse | m/s |
//! | 4 | ω | true yaw rate about body z (down), positive turning right | rad/s |
//! | 5 | k | speed scale: measured speed = k · v | 1 |
//! | 6 | A | heading bias: true = compass + A + deviation | rad |
//! | 7 | b_g | gyro bias: gyro = (1 + s_g) ω + b_g | rad/s |
//! | 8 | s_g | gyro scale error | 1 |
//! | 9..=12 | B, C, D, E | compass deviation: Archibald Smith's coefficients, deviation = B sin ψ + C cos ψ + D sin 2ψ + E cos 2ψ | rad |

use nalgebra::{SMatrix, SVector};

/// Number of states.
pub(crate) const N: usize = 13;
/// East, m.
pub(crate) const E: usize = 0;
/// North, m.
pub(crate) const NO: usize = 1;
/// Heading, rad.
pub(crate) const PSI: usize = 2;
/// Speed, m/s.
pub(crate) const V: usize = 3;
/// Yaw rate, rad/s.
pub(crate) const W: usize = 4;
/// Speed scale.
pub(crate) const K: usize = 5;
/// Heading bias (Smith's A), rad.
pub(crate) const A: usize = 6;
/// Gyro bias, rad/s.
pub(crate) const BG: usize = 7;
/// Gyro scale error.
pub(crate) const SG: usize = 8;
/// Smith's B (sin ψ), rad.
pub(crate) const DB: usize = 9;
/// Smith's C (cos ψ), rad.
pub(crate) const DC: usize = 10;
/// Smith's D (sin 2ψ), rad.
pub(crate) const DD: usize = 11;
/// Smith's E (cos 2ψ), rad.
pub(crate) const DE: usize = 12;

/// State vector.
pub type Vector = SVector<f64, N>;
/// State covariance.
pub type Matrix = SMatrix<f64, N, N>;

/// State and covariance at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Time of the state, s.
    pub t_s: f64,
    /// State vector.
    pub x: Vector,
    /// Covariance.
    pub p: Matrix,
}

impl State {
    /// Whether every element of `x` and `P` is finite, `P` symmetric to rounding and positive
    /// definite (its Cholesky factorisation succeeds).
    pub fn is_healthy(&self) -> bool {
        self.t_s.is_finite() && all_finite(&self.x) && is_spd(&self.p)
    }
}

/// The per-input check of the navigator: `x` finite and the Cholesky factorisation of `P`
/// succeeding (which fails on any non-finite element of the lower triangle). Symmetry holds
/// by construction, since every operation on `P` symmetrises it; the property tests check the
/// full [`State::is_healthy`] after every input.
pub(crate) fn is_healthy_fast(st: &State) -> bool {
    all_finite(&st.x) && cholesky_succeeds(&st.p)
}

/// Whether `p` is finite, symmetric (to 1e-9 of the diagonal) and positive definite (its Cholesky
/// factorisation succeeds).
pub(crate) fn is_spd(p: &Matrix) -> bool {
    if !all_finite(p) {
        return false;
    }
    for i in 0..N {
        if p[(i, i)] <= 0.0 {
            return false;
        }
        for j in 0..i {
            let tol = 1e-9 * (p[(i, i)] + p[(j, j)]);
            if (p[(i, j)] - p[(j, i)]).abs() > tol {
                return false;
            }
        }
    }
    cholesky_succeeds(p)
}

/// Whether the Cholesky factorisation `P = L Lᵀ` runs to the end with positive pivots: the
/// test of positive definiteness. Computed as `L D Lᵀ` row by row (Crout's order: no square
/// roots; the pivots `D` are the squares of `L`'s diagonal, so they are all positive exactly
/// when the Cholesky factorisation succeeds), about 360 multiply-adds for 13 states, because
/// it runs once per input: each row is its own instance of `ldl_row`, so that every loop
/// bound is a constant and the whole factorisation unrolls. Fails on any non-finite element
/// of the lower triangle (it reaches a pivot).
pub(crate) fn cholesky_succeeds(p: &Matrix) -> bool {
    const { assert!(N == 13, "one ldl_row per state") };
    // l[j][k], k < j: row j of the unit lower triangle L; inv_d[j] = 1 / D_j.
    let mut l = [[0.0f64; N]; N];
    let mut inv_d = [0.0f64; N];
    ldl_row::<0>(p, &mut l, &mut inv_d)
        && ldl_row::<1>(p, &mut l, &mut inv_d)
        && ldl_row::<2>(p, &mut l, &mut inv_d)
        && ldl_row::<3>(p, &mut l, &mut inv_d)
        && ldl_row::<4>(p, &mut l, &mut inv_d)
        && ldl_row::<5>(p, &mut l, &mut inv_d)
        && ldl_row::<6>(p, &mut l, &mut inv_d)
        && ldl_row::<7>(p, &mut l, &mut inv_d)
        && ldl_row::<8>(p, &mut l, &mut inv_d)
        && ldl_row::<9>(p, &mut l, &mut inv_d)
        && ldl_row::<10>(p, &mut l, &mut inv_d)
        && ldl_row::<11>(p, &mut l, &mut inv_d)
        && ldl_row::<12>(p, &mut l, &mut inv_d)
}

/// Row `I` of the `L D Lᵀ` factorisation of `p`, the rows before it in `l` and `inv_d`;
/// `false` when its pivot is not positive and finite.
#[inline(always)]
fn ldl_row<const I: usize>(p: &Matrix, l: &mut [[f64; N]; N], inv_d: &mut [f64; N]) -> bool {
    // t[k] = L_Ik D_k for the columns done so far.
    let mut t = [0.0f64; I];
    for j in 0..I {
        let mut s = p[(I, j)];
        for k in 0..j {
            s -= t[k] * l[j][k];
        }
        t[j] = s;
        l[I][j] = s * inv_d[j];
    }
    let mut d = p[(I, I)];
    for k in 0..I {
        d -= t[k] * l[I][k];
    }
    if !(d > 0.0 && d.is_finite()) {
        return false;
    }
    inv_d[I] = 1.0 / d;
    true
}

/// Whether every element of a vector or matrix is finite: their sum is finite exactly when
/// every element is, unless it overflows (then each is tested). The sum runs in four lanes,
/// which the compiler vectorises.
#[inline]
pub(crate) fn all_finite<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> bool {
    all_finite_slice(m.as_slice())
}

/// [`all_finite`] of a slice.
#[inline]
pub(crate) fn all_finite_slice(v: &[f64]) -> bool {
    let mut lanes = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (acc, x) in lanes.iter_mut().zip(c) {
            *acc += x;
        }
    }
    let mut sum = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    for x in rest {
        sum += x;
    }
    sum.is_finite() || v.iter().all(|x| x.is_finite())
}

/// Makes `p` exactly symmetric: `(P + Pᵀ) / 2`.
#[inline]
pub(crate) fn symmetrise(p: &mut Matrix) {
    for i in 0..N {
        for j in 0..i {
            let m = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = m;
            p[(j, i)] = m;
        }
    }
}
