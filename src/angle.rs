//! Angle wrapping. Conventions: [`docs/conventions.md`](https://docs.rs/deadreckon/latest/deadreckon/conventions/index.html).
//!
//! Headings live in `[0, 360)` degrees; differences (innovations, errors) in `(-180, 180]`
//! degrees or `(-π, π]` radians, so that a correction across north is never 358°.

use core::f64::consts::{PI, TAU};

/// Wraps degrees into `[0, 360)`. Non-finite input is returned unchanged (callers validate).
#[inline]
pub fn wrap_deg_360(deg: f64) -> f64 {
    let r = deg % 360.0;
    let r = if r < 0.0 { r + 360.0 } else { r };
    // `-1e-20 % 360 + 360` rounds to exactly 360.0.
    if r >= 360.0 { 0.0 } else { r }
}

/// Wraps degrees into `(-180, 180]`.
#[inline]
pub fn wrap_deg_180(deg: f64) -> f64 {
    let r = wrap_deg_360(deg);
    if r > 180.0 { r - 360.0 } else { r }
}

/// Wraps radians into `(-π, π]`.
#[inline]
pub fn wrap_rad_pi(rad: f64) -> f64 {
    let r = rad % TAU;
    let r = if r <= -PI {
        r + TAU
    } else if r > PI {
        r - TAU
    } else {
        r
    };
    if r <= -PI { r + TAU } else { r }
}

/// Signed smallest difference `a − b` of two headings in degrees, in `(-180, 180]`.
#[inline]
pub fn diff_deg(a_deg: f64, b_deg: f64) -> f64 {
    wrap_deg_180(a_deg - b_deg)
}

/// The sector of `heading_deg` among `n` equal sectors of the circle, sector `k` centred on
/// `k · 360°/n` (sector 0 straddles north), in `0..n`.
#[inline]
pub fn sector_index(heading_deg: f64, n: usize) -> usize {
    let width_deg = 360.0 / n as f64;
    ((wrap_deg_360(heading_deg + 0.5 * width_deg) / width_deg) as usize).min(n.saturating_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn wraps_known_values() {
        assert_eq!(wrap_deg_360(-90.0), 270.0);
        assert_eq!(wrap_deg_360(360.0), 0.0);
        assert_eq!(wrap_deg_360(-1e-20), 0.0);
        assert_eq!(wrap_deg_180(190.0), -170.0);
        assert_eq!(wrap_deg_180(180.0), 180.0);
        assert_eq!(wrap_deg_180(-180.0), 180.0);
        assert_eq!(diff_deg(1.0, 359.0), 2.0);
        assert_eq!(diff_deg(359.0, 1.0), -2.0);
    }

    #[test]
    fn sectors_are_centred_on_their_headings() {
        assert_eq!(sector_index(0.0, 16), 0);
        assert_eq!(sector_index(355.0, 16), 0);
        assert_eq!(sector_index(11.2, 16), 0);
        assert_eq!(sector_index(11.3, 16), 1);
        assert_eq!(sector_index(337.4, 16), 15);
        assert_eq!(sector_index(22.4, 8), 0);
        assert_eq!(sector_index(22.6, 8), 1);
        assert_eq!(sector_index(f64::NAN, 8), 0);
    }

    proptest! {
        #[test]
        fn wrap_360_in_range(d in -1e6f64..1e6) {
            let w = wrap_deg_360(d);
            prop_assert!((0.0..360.0).contains(&w));
            prop_assert!(wrap_deg_180(w - d).abs() < 1e-6);
        }

        #[test]
        fn wrap_pi_in_range(r in -1e4f64..1e4) {
            let w = wrap_rad_pi(r);
            prop_assert!(w > -PI && w <= PI);
            let k = ((r - w) / TAU).round();
            prop_assert!((r - w - k * TAU).abs() < 1e-9);
        }
    }
}
