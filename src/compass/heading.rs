//! The one-degree compass: heading from the horizontal components, eq. (3) of AN-203, and the
//! two heading types. See the [conventions](crate::conventions).

use super::declination::Declination;
use super::error::CompassError;
use crate::angle::wrap_deg_360;
use crate::math::{atan, atan2};

/// Wraps into `[0, 360)` without `fmod` for the values the chain produces (`[-360, 720)`),
/// falling back to [`wrap_deg_360`] otherwise. `−0.0` becomes `0.0`. Finite input only.
#[inline]
fn wrap_fast(deg: f64) -> f64 {
    if (0.0..360.0).contains(&deg) {
        deg + 0.0
    } else if (-360.0..0.0).contains(&deg) {
        let r = deg + 360.0;
        if r >= 360.0 { 0.0 } else { r }
    } else if (360.0..720.0).contains(&deg) {
        deg - 360.0
    } else {
        wrap_deg_360(deg) + 0.0
    }
}

/// A heading referred to magnetic north: degrees clockwise, in `[0, 360)`.
///
/// The only way to a [`TrueHeading`] is [`MagneticHeading::to_true`], through a
/// [`Declination`]. See the [conventions](crate::conventions).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct MagneticHeading(f64);

/// A heading referred to true (geographic) north: degrees clockwise, in `[0, 360)`.
/// See the [conventions](crate::conventions).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct TrueHeading(f64);

/// A heading with its north reference, as a compass or a heading sensor reports it. Code that
/// needs one reference converts through a [`Declination`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Heading {
    /// Referred to magnetic north.
    Magnetic(MagneticHeading),
    /// Referred to true north.
    True(TrueHeading),
}

impl Heading {
    /// Degrees clockwise from the heading's own north, `[0, 360)`.
    pub fn deg(self) -> f64 {
        match self {
            Heading::Magnetic(m) => m.deg(),
            Heading::True(t) => t.deg(),
        }
    }

    /// Whether the heading is referred to true north.
    pub fn is_true(self) -> bool {
        matches!(self, Heading::True(_))
    }

    /// From degrees and the north they are referred to (`true_north`), wrapped into `[0, 360)`;
    /// an error for non-finite degrees.
    pub fn try_from_deg(deg: f64, true_north: bool) -> Result<Self, CompassError> {
        Ok(if true_north {
            Heading::True(TrueHeading::try_from_deg(deg)?)
        } else {
            Heading::Magnetic(MagneticHeading::try_from_deg(deg)?)
        })
    }
}

/// `deg` wrapped into `[0, 360)`; the shared rule of both heading types.
fn wrapped(deg: f64) -> Result<f64, CompassError> {
    if deg.is_finite() {
        Ok(wrap_fast(deg))
    } else {
        Err(CompassError::NonFiniteInput {
            what: "heading_deg",
        })
    }
}

/// As [`wrapped`], with 0° for non-finite input.
fn wrapped_or_zero(deg: f64) -> f64 {
    wrapped(deg).unwrap_or(0.0)
}

impl MagneticHeading {
    /// From degrees, wrapped into `[0, 360)`.
    ///
    /// # Units
    /// Degrees clockwise from magnetic north.
    ///
    /// Non-finite input gives 0° (so that NaN never escapes); use
    /// [`MagneticHeading::try_from_deg`] to reject it instead.
    pub fn from_deg(deg: f64) -> Self {
        Self(wrapped_or_zero(deg))
    }

    /// From degrees, wrapped into `[0, 360)`.
    ///
    /// # Errors
    /// [`CompassError::NonFiniteInput`] for NaN or infinity.
    pub fn try_from_deg(deg: f64) -> Result<Self, CompassError> {
        wrapped(deg).map(Self)
    }

    /// Degrees clockwise from magnetic north, `[0, 360)`.
    pub fn deg(self) -> f64 {
        self.0
    }

    /// The true heading: magnetic + declination (east-positive).
    pub fn to_true(self, d: Declination) -> TrueHeading {
        TrueHeading::from_deg(self.0 + d.deg())
    }
}

impl TrueHeading {
    /// From degrees, wrapped into `[0, 360)`. Non-finite input gives 0°; use
    /// [`TrueHeading::try_from_deg`] to reject it.
    ///
    /// # Units
    /// Degrees clockwise from true north.
    pub fn from_deg(deg: f64) -> Self {
        Self(wrapped_or_zero(deg))
    }

    /// From degrees, wrapped into `[0, 360)`.
    ///
    /// # Errors
    /// [`CompassError::NonFiniteInput`] for NaN or infinity.
    pub fn try_from_deg(deg: f64) -> Result<Self, CompassError> {
        wrapped(deg).map(Self)
    }

    /// Degrees clockwise from true north, `[0, 360)`.
    pub fn deg(self) -> f64 {
        self.0
    }

    /// The magnetic heading: true − declination.
    pub fn to_magnetic(self, d: Declination) -> MagneticHeading {
        MagneticHeading::from_deg(self.0 - d.deg())
    }
}

/// Heading from the horizontal field components, AN-203 eq. (3) exactly as written:
///
/// | case | heading |
/// |---|---|
/// | x = 0, y < 0 | 90° |
/// | x = 0, y > 0 | 270° |
/// | x < 0 | 180° − atan(y/x) |
/// | x > 0, y < 0 | −atan(y/x) |
/// | x > 0, y > 0 | 360° − atan(y/x) |
/// | x > 0, y = 0 | 0° (the paper leaves it out; both of its x > 0 rows give 0° or 360°) |
///
/// `x` forward, `y` right, both levelled (see the [conventions](crate::conventions)); any
/// unit, only the ratio matters. The result equals `atan2(−y, x)` mapped into `[0, 360)`.
///
/// # Errors
/// [`CompassError::ZeroHorizontalField`] for x = y = 0 (the paper leaves it undefined);
/// [`CompassError::NonFiniteInput`] for NaN or infinite components.
///
/// ```
/// use deadreckon::compass::heading_eq3;
/// assert_eq!(heading_eq3(0.0, -1.0).unwrap().deg(), 90.0);
/// assert!((heading_eq3(1.0, 1.0).unwrap().deg() - 315.0).abs() < 1e-12);
/// assert!(heading_eq3(0.0, 0.0).is_err());
/// ```
pub fn heading_eq3(x: f64, y: f64) -> Result<MagneticHeading, CompassError> {
    if !x.is_finite() || !y.is_finite() {
        return Err(CompassError::NonFiniteInput {
            what: "horizontal field",
        });
    }
    let deg = if x == 0.0 {
        if y < 0.0 {
            90.0
        } else if y > 0.0 {
            270.0
        } else {
            return Err(CompassError::ZeroHorizontalField);
        }
    } else if x < 0.0 {
        180.0 - atan(y / x).to_degrees()
    } else if y < 0.0 {
        -atan(y / x).to_degrees()
    } else if y > 0.0 {
        360.0 - atan(y / x).to_degrees()
    } else {
        0.0
    };
    Ok(MagneticHeading::from_deg(deg))
}

/// Heading from levelled components with one `atan2`: the same function as [`heading_eq3`]
/// (`atan2(−y, x)` into `[0, 360)`), cheaper and without the case split.
///
/// # Errors
/// As [`heading_eq3`].
pub fn heading_atan2(x: f64, y: f64) -> Result<MagneticHeading, CompassError> {
    if !x.is_finite() || !y.is_finite() {
        return Err(CompassError::NonFiniteInput {
            what: "horizontal field",
        });
    }
    if x == 0.0 && y == 0.0 {
        return Err(CompassError::ZeroHorizontalField);
    }
    Ok(MagneticHeading::from_deg(atan2(-y, x).to_degrees()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::diff_deg;
    use proptest::prelude::*;

    #[test]
    fn paper_cases() {
        assert_eq!(heading_eq3(0.0, -2.0).unwrap().deg(), 90.0);
        assert_eq!(heading_eq3(0.0, 2.0).unwrap().deg(), 270.0);
        assert_eq!(heading_eq3(-1.0, 0.0).unwrap().deg(), 180.0);
        assert_eq!(heading_eq3(3.0, 0.0).unwrap().deg(), 0.0);
        assert!((heading_eq3(1.0, -1.0).unwrap().deg() - 45.0).abs() < 1e-12);
        assert!((heading_eq3(-1.0, -1.0).unwrap().deg() - 135.0).abs() < 1e-12);
        assert!((heading_eq3(-1.0, 1.0).unwrap().deg() - 225.0).abs() < 1e-12);
        assert_eq!(
            heading_eq3(0.0, 0.0),
            Err(CompassError::ZeroHorizontalField)
        );
        assert_eq!(
            heading_eq3(-0.0, 0.0),
            Err(CompassError::ZeroHorizontalField)
        );
        assert!(heading_eq3(f64::NAN, 1.0).is_err());
        assert!(heading_eq3(1.0, f64::INFINITY).is_err());
    }

    #[test]
    fn magnetic_to_true_and_back() {
        let m = MagneticHeading::from_deg(355.0);
        let t = m.to_true(Declination::from_deg(10.0));
        assert!((t.deg() - 5.0).abs() < 1e-12);
        assert!((t.to_magnetic(Declination::from_deg(10.0)).deg() - 355.0).abs() < 1e-12);
        assert_eq!(MagneticHeading::from_deg(f64::NAN).deg(), 0.0);
        assert!(MagneticHeading::try_from_deg(f64::NAN).is_err());
        assert_eq!(MagneticHeading::from_deg(-90.0).deg(), 270.0);
        assert!(MagneticHeading::from_deg(-0.0).deg().is_sign_positive());
        assert!(TrueHeading::from_deg(-0.0).deg().is_sign_positive());
    }

    #[test]
    fn fast_wrap_matches_wrap() {
        for d in [
            -720.5, -360.0, -359.9, -1e-20, -0.0, 0.0, 359.999, 360.0, 719.9, 720.0, 1e9,
        ] {
            assert_eq!(wrap_fast(d), wrap_deg_360(d) + 0.0, "{d}");
            assert!((0.0..360.0).contains(&wrap_fast(d)));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn fast_wrap_in_range(d in -1e4f64..1e4) {
            let w = wrap_fast(d);
            prop_assert!((0.0..360.0).contains(&w));
            prop_assert!(diff_deg(w, d).abs() < 1e-9);
        }

        #[test]
        fn eq3_equals_atan2(x in -1e3f64..1e3, y in -1e3f64..1e3) {
            prop_assume!(x != 0.0 || y != 0.0);
            let h = heading_eq3(x, y).unwrap().deg();
            prop_assert!((0.0..360.0).contains(&h));
            let want = wrap_deg_360((-y).atan2(x).to_degrees());
            prop_assert!(diff_deg(h, want).abs() < 1e-9, "{h} vs {want}");
            prop_assert!(diff_deg(heading_atan2(x, y).unwrap().deg(), want).abs() < 1e-12);
        }
    }
}
