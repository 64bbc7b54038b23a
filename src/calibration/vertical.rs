//! The vertical row of a level (2-D) calibration: what level driving can and cannot say
//! about the z axis, and a fit of the z offset and z scale constrained by the World
//! Magnetic Model's field at the place.
//!
//! # What level data observe
//!
//! The raw z reading is `z_raw = c_x·X + c_y·Y + m_z/k + h_z` (X, Y the corrected horizontal
//! body components, `m_z` the true body z field, `k` the z scale, `c` the z row's coupling
//! to the horizontal field). Driving in circles turns X and Y through a full circle, so the
//! couplings `c` are seen in how `z_raw` varies with heading ([`z_couplings`]) with or
//! without a place. On the level `m_z` is the constant vertical field Z, so only
//! `Z/k + h_z` is seen: without a place the z offset cannot be told from the vertical field.
//! With a place the model gives Z, and the z offset follows once `k` is known; a tilt of a
//! few degrees moves `m_z` by only `H·sin τ` (1.5 µT at 4° in Munich), which is what there
//! is to see `k` with.
//!
//! # The constrained fit ([`fit_with_model`])
//!
//! With a place, the corrected field must have the model's total intensity F at every
//! sample and the model's vertical field Z on average (the vehicle is level on average).
//! Unknowns: the horizontal block `S_xy` (3), the horizontal hard iron (2) and the z scale
//! `k`; the z offset is eliminated by the mean-vertical condition,
//! `h_z = mean(z_raw) − c·mean(X, Y) − Z/k`, and the couplings `c` are held at their
//! regression values. Levenberg–Marquardt minimises
//!
//! ```text
//! Σᵢ ((|mᵢ| − F) / |∇ᵢ| / σ_r)²  +  ((k − k₀) / (σ_k·k₀))²
//! ```
//!
//! with `mᵢ = S·(rawᵢ − h)`, `∇ᵢ` the gradient of `|mᵢ|` with respect to the raw reading
//! (the first-order distance in the input unit: without it the fit would shrink the z
//! scale to shrink the noise it sees), `σ_r` the residuals' RMS, and a prior that holds `k`
//! at the mean horizontal scale `k₀` within `σ_k` (default 15 %) where the tilt does not
//! show it. Because the magnitude is modelled per sample, the tilt's displacement of the
//! horizontal components (`Z·sin τ`, 3 µT at 4°) no longer biases the ellipse's centre, as it
//! does a plain conic fit on a short drive.
//!
//! What stays unseen: the horizontal rows' coupling to z (a soft-iron term `D_xz` moves X by
//! `D_xz·Δm_z` at a tilt), and the model's own dip error (`F·δI` in the vertical field).

use super::lm::levenberg_marquardt;
use super::normalise::is_finite3;
use crate::compass::IronCorrection;
use crate::math::sqrt;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// The horizontal part of a level calibration, scaled: `(X, Y) = S_xy·(raw_xy − h_xy)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Horizontal {
    /// `S_xy`, row-major, corrected unit per input unit.
    pub s_xy: [[f64; 2]; 2],
    /// Horizontal hard iron, input unit.
    pub h_xy: [f64; 2],
}

impl Horizontal {
    /// `(X, Y)` of a raw reading.
    #[inline]
    pub(crate) fn apply(&self, p: &[f64; 3]) -> [f64; 2] {
        let (dx, dy) = (p[0] - self.h_xy[0], p[1] - self.h_xy[1]);
        [
            self.s_xy[0][0] * dx + self.s_xy[0][1] * dy,
            self.s_xy[1][0] * dx + self.s_xy[1][1] * dy,
        ]
    }

    /// The mean horizontal scale `√|det S_xy|`.
    pub(crate) fn mean_scale(&self) -> f64 {
        let s = &self.s_xy;
        sqrt((s[0][0] * s[1][1] - s[0][1] * s[1][0]).abs())
    }
}

/// The z row's couplings and the level z reading: `z_raw ≈ b₀ + c_x·X + c_y·Y`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ZCouplings {
    /// `(c_x, c_y)`, input unit per corrected unit.
    pub c: [f64; 2],
    /// `b₀`: the z reading at X = Y = 0, input unit.
    pub b0_in: f64,
}

/// The least-squares regression of the raw z reading on the corrected horizontal
/// components. `None` when the horizontal components do not vary (fewer than three finite
/// samples, or a singular design).
pub(crate) fn z_couplings(samples: &[[f64; 3]], hz: &Horizontal) -> Option<ZCouplings> {
    let mut ata = Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    let mut n = 0usize;
    for p in samples.iter().filter(|p| is_finite3(p)) {
        let [x, y] = hz.apply(p);
        let phi = Vector3::new(1.0, x, y);
        ata += phi * phi.transpose();
        atb += phi * p[2];
        n += 1;
    }
    if n < 3 {
        return None;
    }
    let b = ata.cholesky()?.solve(&atb);
    b.iter().all(|v| v.is_finite()).then_some(ZCouplings {
        c: [b[1], b[2]],
        b0_in: b[0],
    })
}

/// The correction `m = S·(raw − h)` with horizontal part `hz`, z scale `k`, couplings `c`
/// and z offset `h_z`: `m_z = k·(z_raw − h_z) − k·(c_x·X + c_y·Y)`.
pub(crate) fn correction(hz: &Horizontal, c: [f64; 2], k: f64, h_z: f64) -> IronCorrection {
    let s = &hz.s_xy;
    IronCorrection {
        soft_iron: [
            [s[0][0], s[0][1], 0.0],
            [s[1][0], s[1][1], 0.0],
            [
                -k * (c[0] * s[0][0] + c[1] * s[1][0]),
                -k * (c[0] * s[0][1] + c[1] * s[1][1]),
                k,
            ],
        ],
        hard_iron: [hz.h_xy[0], hz.h_xy[1], h_z],
    }
}

/// The z offset that gives the mean corrected vertical field `z_mean` with z scale `k`:
/// `h_z = mean(z_raw) − c·mean(X, Y) − z_mean/k`.
fn z_offset_for(means: &Means, hz: &Horizontal, c: [f64; 2], k: f64, z_mean: f64) -> f64 {
    let [xm, ym] = hz.apply(&[means.raw[0], means.raw[1], 0.0]);
    means.raw[2] - (c[0] * xm + c[1] * ym) - z_mean / k
}

/// Means of the finite samples.
#[derive(Debug, Clone, Copy)]
struct Means {
    raw: [f64; 3],
    n: usize,
}

fn means(samples: &[[f64; 3]]) -> Option<Means> {
    let mut s = [0.0; 3];
    let mut n = 0usize;
    for p in samples.iter().filter(|p| is_finite3(p)) {
        for k in 0..3 {
            s[k] += p[k];
        }
        n += 1;
    }
    (n > 0).then(|| Means {
        raw: [s[0] / n as f64, s[1] / n as f64, s[2] / n as f64],
        n,
    })
}

/// The level rule: z scale `k`, the regression's couplings, and the z offset that makes the
/// mean corrected vertical field `z_mean` (the model's vertical field at the place).
pub(crate) fn level_rule(
    samples: &[[f64; 3]],
    hz: &Horizontal,
    c: [f64; 2],
    k: f64,
    z_mean: f64,
) -> Option<IronCorrection> {
    let m = means(samples)?;
    let h_z = z_offset_for(&m, hz, c, k, z_mean);
    let out = correction(hz, c, k, h_z);
    out.is_finite().then_some(out)
}

/// The model's field at the place, in the corrected unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ModelField {
    /// Total intensity F.
    pub total: f64,
    /// Vertical (down) component Z.
    pub down: f64,
}

impl ModelField {
    /// Horizontal intensity `√(F² − Z²)`.
    pub(crate) fn horizontal(&self) -> f64 {
        sqrt((self.total * self.total - self.down * self.down).max(0.0))
    }

    /// Whether the dip is steep enough (|Z| ≥ 0.3·F, dip ≥ 17.5°) for the body z field to be
    /// read from the horizontal components' magnitude: `m_z = ±√(F² − X² − Y²)` amplifies
    /// the horizontal noise by `H/|Z|`, 3.2× at that dip.
    pub(crate) fn z_from_magnitude(&self) -> bool {
        self.down.abs() >= 0.3 * self.total
    }
}

/// Settings of [`fit_with_model`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct VerticalSettings {
    /// One-sigma prior on the z scale, as a fraction of the mean horizontal scale (the
    /// z scale the fit keeps where the tilt does not show it).
    pub z_scale_prior_sigma: f64,
    /// Levenberg–Marquardt iterations of each horizontal refinement.
    pub max_iter: usize,
    /// Rounds of (z row, horizontal refinement).
    pub rounds: usize,
}

impl Default for VerticalSettings {
    fn default() -> Self {
        VerticalSettings {
            z_scale_prior_sigma: 0.15,
            max_iter: 40,
            rounds: 2,
        }
    }
}

/// The result of [`fit_with_model`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ModelFit {
    /// The correction.
    pub correction: IronCorrection,
    /// One-sigma uncertainty of the z offset, input unit.
    pub z_offset_sigma_in: f64,
    /// One-sigma uncertainty of the z scale, fraction.
    pub z_scale_sigma: f64,
    /// RMS tilt of the samples seen in the field, degrees: `√(2·var(m_z))/H`.
    pub tilt_rms_deg: f64,
}

/// The z scale is fitted from the tilt only when the tilt's variance of `m_z` is at least
/// this many times the noise's (signal-to-noise 1: ±2° of tilt in Munich gives about 30, level
/// driving about 0).
pub(crate) const MIN_TILT_SNR: f64 = 1.0;

/// The fitted z scale is kept only within this many prior sigmas of the mean horizontal
/// scale (the z row fitted from the tilt).
pub(crate) const MAX_PRIOR_SIGMAS: f64 = 2.0;

/// The z row with the model: z scale, couplings, and the variance of the true body z field.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ZRow {
    c: [f64; 2],
    k: f64,
    z_scale_sigma: f64,
    var_mz: f64,
}

/// The z row by least squares on `z_raw = b₀ + c_x·X + c_y·Y + β·m̂_z` (β = 1/k), with
/// `m̂_z = sign(Z)·√(F² − X² − Y²)` the body z field the magnitude implies. `m̂_z` carries the
/// horizontal noise (amplified by `H/|Z|`), which would pull β towards 0 (regression
/// dilution); its variance, from the second differences of the time-ordered `m̂_z`
/// (`var(Δ²m̂) = 6σ²` for white noise on a slowly changing signal), is taken off the normal
/// matrix (the errors-in-variables moment correction), and a prior holds β at `1/k₀` within
/// `prior_sigma` where the tilt does not show it. Level data leave the moment at the noise
/// level and β at the prior; unordered samples inflate the noise estimate, and the same
/// happens. Without a steep enough dip, the couplings alone and `k = k₀`.
fn z_row(
    samples: &[[f64; 3]],
    hz: &Horizontal,
    field: ModelField,
    k0: f64,
    prior_sigma: f64,
) -> Option<ZRow> {
    let plain = z_couplings(samples, hz)?;
    let fallback = ZRow {
        c: plain.c,
        k: k0,
        z_scale_sigma: prior_sigma,
        var_mz: 0.0,
    };
    if !field.z_from_magnitude() {
        return Some(fallback);
    }
    let f2 = field.total * field.total;
    let sign = if field.down < 0.0 { -1.0 } else { 1.0 };
    let mhat = |p: &[f64; 3]| {
        let [x, y] = hz.apply(p);
        sign * sqrt((f2 - x * x - y * y).max(0.0))
    };
    let mut a = SMatrix::<f64, 4, 4>::zeros();
    let mut b = SVector::<f64, 4>::zeros();
    let (mut szz, mut n) = (0.0, 0usize);
    let (mut s_m, mut s_mm) = (0.0, 0.0);
    let mut d2 = (0.0, 0usize);
    let mut prev: [Option<f64>; 2] = [None, None];
    for p in samples.iter().filter(|p| is_finite3(p)) {
        let [x, y] = hz.apply(p);
        let m = mhat(p);
        let phi = SVector::<f64, 4>::from([1.0, x, y, m]);
        a += phi * phi.transpose();
        b += phi * p[2];
        szz += p[2] * p[2];
        s_m += m;
        s_mm += m * m;
        n += 1;
        if let [Some(m1), Some(m2)] = prev {
            let dd = m - 2.0 * m1 + m2;
            d2 = (d2.0 + dd * dd, d2.1 + 1);
        }
        prev = [Some(m), prev[0]];
    }
    if n < 8 || d2.1 == 0 {
        return Some(fallback);
    }
    let nf = n as f64;
    let noise_var_m = d2.0 / d2.1 as f64 / 6.0;
    // the tilt must move m_z by more than the noise does, else the moment correction
    // divides noise by noise: k stays at the prior's k₀
    let var_m = (s_mm / nf - (s_m / nf) * (s_m / nf) - noise_var_m).max(0.0);
    if var_m < MIN_TILT_SNR * noise_var_m {
        return Some(fallback);
    }
    // residual variance of z about the plain regression (tilt included: a stronger prior)
    let plain_rss = {
        let th = SVector::<f64, 4>::from([plain.b0_in, plain.c[0], plain.c[1], 0.0]);
        (szz - 2.0 * th.dot(&b) + (th.transpose() * a * th)[0]).max(0.0)
    };
    let mut var_z = plain_rss / (nf - 3.0).max(1.0);
    let beta0 = 1.0 / k0;
    let sigma_beta = prior_sigma * beta0;
    let mut out = None;
    for _ in 0..2 {
        let mut ac = a;
        ac[(3, 3)] -= nf * noise_var_m;
        let w = var_z / (sigma_beta * sigma_beta);
        ac[(3, 3)] += w;
        let mut bc = b;
        bc[3] += w * beta0;
        let Some(ch) = ac.cholesky() else {
            return Some(fallback);
        };
        let th = ch.solve(&bc);
        let inv = ch.inverse();
        let rss = (szz - 2.0 * th.dot(&b) + (th.transpose() * a * th)[0]).max(0.0);
        out = Some((th, inv, var_z));
        var_z = (rss / (nf - 4.0).max(1.0)).max(f64::MIN_POSITIVE);
    }
    let (th, inv, var_z) = out?;
    let beta = th[3];
    // A z scale further from k₀ than MAX_PRIOR_SIGMAS of the prior is not the tilt speaking
    // but something else moving z with heading or time (a sloped floor, a field anomaly on
    // the drive): the prior's k₀ is kept.
    let dev = (1.0 / beta - k0).abs() / (prior_sigma * k0);
    if !(beta > 0.0 && dev <= MAX_PRIOR_SIGMAS && th.iter().all(|v| v.is_finite())) {
        return Some(fallback);
    }
    let sigma_b = sqrt((inv[(3, 3)] * var_z).max(0.0));
    Some(ZRow {
        c: [th[1], th[2]],
        k: 1.0 / beta,
        z_scale_sigma: sigma_b / beta,
        var_mz: var_m,
    })
}

/// The mean body z field of samples that tilt by `var_mz` (variance of `m_z`) about a
/// level mean attitude: `Z·E[cos τ]`, with `E[τ²] ≈ 2·var(m_z)/H²` (a tilt τ in a
/// direction at random to the field moves `m_z` by `H·sin τ·cos β`).
fn mean_vertical(field: ModelField, var_mz: f64) -> f64 {
    let h = field.horizontal();
    if h > 0.0 {
        field.down * (1.0 - (var_mz / (h * h)).min(0.5))
    } else {
        field.down
    }
}

/// Parameters of the horizontal refinement: `[s_xx, s_yy, s_xy, h_x, h_y]`.
type P = SVector<f64, 5>;

/// The horizontal refinement against the model's total intensity, with the z row held.
struct Problem<'a> {
    samples: &'a [[f64; 3]],
    means: Means,
    c: [f64; 2],
    k: f64,
    z_mean: f64,
    total: f64,
    /// Residual sigma, input unit.
    sigma_r: f64,
    step: [f64; 5],
}

impl Problem<'_> {
    fn horizontal(x: &P) -> Horizontal {
        Horizontal {
            s_xy: [[x[0], x[2]], [x[2], x[1]]],
            h_xy: [x[3], x[4]],
        }
    }

    fn correction(&self, x: &P) -> Option<IronCorrection> {
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        let hz = Self::horizontal(x);
        let h_z = z_offset_for(&self.means, &hz, self.c, self.k, self.z_mean);
        let c = correction(&hz, self.c, self.k, h_z);
        c.is_finite().then_some(c)
    }

    /// The first-order distance of a sample from the surface `|m| = F`, input unit.
    #[inline]
    fn residual(c: &IronCorrection, p: &[f64; 3], f: f64) -> f64 {
        let m = c.apply(*p);
        let n = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        if n.is_nan() || n <= 0.0 {
            return f64::INFINITY;
        }
        let s = &c.soft_iron;
        // ∇|m| = Sᵀ·m / |m|
        let g = [
            (s[0][0] * m[0] + s[1][0] * m[1] + s[2][0] * m[2]) / n,
            (s[0][1] * m[0] + s[1][1] * m[1] + s[2][1] * m[2]) / n,
            (s[0][2] * m[0] + s[1][2] * m[1] + s[2][2] * m[2]) / n,
        ];
        let gn = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if gn > 0.0 {
            (n - f) / gn
        } else {
            f64::INFINITY
        }
    }

    fn finite(&self) -> impl Iterator<Item = &[f64; 3]> + '_ {
        self.samples.iter().filter(|p| is_finite3(p))
    }

    /// RMS of the residuals at `x`, input unit.
    fn rms(&self, x: &P) -> Option<f64> {
        let c = self.correction(x)?;
        let mut ss = 0.0;
        for p in self.finite() {
            let r = Self::residual(&c, p, self.total);
            ss += r * r;
        }
        let v = sqrt(ss / self.means.n as f64);
        v.is_finite().then_some(v)
    }

    /// Cost, and with `jac` the Gauss–Newton `JᵀJ` and `Jᵀr` by central differences.
    fn eval(&self, x: &P, jac: Option<(&mut SMatrix<f64, 5, 5>, &mut P)>) -> f64 {
        let Some(c0) = self.correction(x) else {
            return f64::INFINITY;
        };
        let inv = 1.0 / self.sigma_r;
        let f = self.total;
        let Some((jtj, jtr)) = jac else {
            let mut cost = 0.0;
            for p in self.finite() {
                let r = Self::residual(&c0, p, f) * inv;
                cost += r * r;
            }
            return cost;
        };
        let mut plus = [c0; 5];
        let mut minus = [c0; 5];
        for j in 0..5 {
            let mut xp = *x;
            let mut xm = *x;
            xp[j] += self.step[j];
            xm[j] -= self.step[j];
            match (self.correction(&xp), self.correction(&xm)) {
                (Some(a), Some(b)) => {
                    plus[j] = a;
                    minus[j] = b;
                }
                _ => return f64::INFINITY,
            }
        }
        jtj.fill(0.0);
        jtr.fill(0.0);
        let mut cost = 0.0;
        for p in self.finite() {
            let r = Self::residual(&c0, p, f) * inv;
            cost += r * r;
            let mut j = P::zeros();
            for k in 0..5 {
                let a = Self::residual(&plus[k], p, f);
                let b = Self::residual(&minus[k], p, f);
                j[k] = (a - b) * inv / (2.0 * self.step[k]);
            }
            *jtj += j * j.transpose();
            *jtr += j * r;
        }
        if cost.is_finite() && jtj.iter().all(|v| v.is_finite()) {
            cost
        } else {
            f64::INFINITY
        }
    }
}

/// The horizontal block and centre refined so that the corrected field has the model's
/// total intensity at every sample, the z row held. `None` when it does not converge.
fn refine_horizontal(
    samples: &[[f64; 3]],
    means: Means,
    hz: &Horizontal,
    row: &ZRow,
    z_mean: f64,
    total: f64,
    max_iter: usize,
) -> Option<Horizontal> {
    let s = &hz.s_xy;
    let x0 = P::from([
        s[0][0],
        s[1][1],
        0.5 * (s[0][1] + s[1][0]),
        hz.h_xy[0],
        hz.h_xy[1],
    ]);
    let scale = hz.mean_scale();
    let radius_in = total / scale;
    let mut pr = Problem {
        samples,
        means,
        c: row.c,
        k: row.k,
        z_mean,
        total,
        sigma_r: 1.0,
        step: [
            1e-6 * scale,
            1e-6 * scale,
            1e-6 * scale,
            1e-6 * radius_in,
            1e-6 * radius_in,
        ],
    };
    pr.sigma_r = pr.rms(&x0)?.max(1e-9 * radius_in);
    let (x, cost) = levenberg_marquardt(x0, max_iter, |x, jac| pr.eval(x, jac));
    (cost.is_finite() && pr.correction(&x).is_some()).then(|| Problem::horizontal(&x))
}

/// The level calibration refined against the model's field (module docs): starts from the
/// horizontal fit `hz` and the z scale `k0` (the mean horizontal scale), and alternates the
/// z row (couplings, z scale) and the horizontal refinement, `settings.rounds`
/// times.
///
/// `None` when there are fewer than 8 samples or a step does not give a finite fit: the
/// caller keeps the level rule then.
pub(crate) fn fit_with_model(
    samples: &[[f64; 3]],
    hz: &Horizontal,
    k0: f64,
    field: ModelField,
    settings: &VerticalSettings,
) -> Option<ModelFit> {
    let means = means(samples)?;
    if means.n < 8
        || !(k0 > 0.0 && field.total > 0.0 && field.total.is_finite() && field.down.is_finite())
        || settings.z_scale_prior_sigma.is_nan()
        || settings.z_scale_prior_sigma <= 0.0
    {
        return None;
    }
    let prior = settings.z_scale_prior_sigma;
    let mut h = *hz;
    for _ in 0..settings.rounds {
        let row = z_row(samples, &h, field, k0, prior)?;
        let z_mean = mean_vertical(field, row.var_mz);
        h = refine_horizontal(
            samples,
            means,
            &h,
            &row,
            z_mean,
            field.total,
            settings.max_iter,
        )?;
    }
    let row = z_row(samples, &h, field, k0, prior)?;
    let z_mean = mean_vertical(field, row.var_mz);
    let h_z = z_offset_for(&means, &h, row.c, row.k, z_mean);
    let correction = correction(&h, row.c, row.k, h_z);
    // h_z = mean(z) − c·mean(X, Y) − Z/k: the z scale's uncertainty dominates
    let z_offset_sigma_in = (z_mean / row.k).abs() * row.z_scale_sigma;
    let hh = field.horizontal();
    let tilt_rms_deg = if hh > 0.0 {
        crate::math::asin((sqrt(2.0 * row.var_mz) / hh).min(1.0)).to_degrees()
    } else {
        0.0
    };
    (correction.is_finite() && z_offset_sigma_in.is_finite()).then_some(ModelFit {
        correction,
        z_offset_sigma_in,
        z_scale_sigma: row.z_scale_sigma,
        tilt_rms_deg,
    })
}
