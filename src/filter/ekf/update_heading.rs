//! Compass heading measurement model (maths only).
//!
//! The compass reads `z = ψ − A − B sin ψ − C cos ψ − D sin 2ψ − E cos 2ψ`: true heading minus
//! the heading bias A (mounting yaw, and declination for a magnetic compass) minus the
//! deviation that residual hard iron (B, C) and soft iron (D, E) leave (Archibald Smith's
//! coefficients). See `docs/filter.md`.

use super::state::{A, DB, DC, DD, DE, N, PSI, Vector};
use super::update::Linearised;
use crate::angle::wrap_rad_pi;
use crate::math::sin_cos;
use nalgebra::{SMatrix, SVector};

/// [`predicted`] with the sine and cosine of ψ at hand (those of 2ψ follow from them).
#[inline]
fn predicted_with(x: &Vector, s1: f64, c1: f64) -> f64 {
    let (s2, c2) = (2.0 * s1 * c1, c1 * c1 - s1 * s1);
    x[PSI] - x[A] - x[DB] * s1 - x[DC] * c1 - x[DD] * s2 - x[DE] * c2
}

/// Linearised compass measurement of `heading_rad` with variance `var_rad2`.
pub(crate) fn heading(x: &Vector, heading_rad: f64, var_rad2: f64) -> Linearised<1> {
    let (s1, c1) = sin_cos(x[PSI]);
    let (s2, c2) = (2.0 * s1 * c1, c1 * c1 - s1 * s1);
    let mut h = SMatrix::<f64, 1, N>::zeros();
    h[(0, PSI)] = 1.0 - x[DB] * c1 + x[DC] * s1 - 2.0 * x[DD] * c2 + 2.0 * x[DE] * s2;
    h[(0, A)] = -1.0;
    h[(0, DB)] = -s1;
    h[(0, DC)] = -c1;
    h[(0, DD)] = -s2;
    h[(0, DE)] = -c2;
    Linearised {
        y: SVector::<f64, 1>::new(wrap_rad_pi(heading_rad - predicted_with(x, s1, c1))),
        h,
        r: SMatrix::<f64, 1, 1>::new(var_rad2),
    }
}
