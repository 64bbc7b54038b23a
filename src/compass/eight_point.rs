//! The eight-point compass of AN-203: four comparators and Boolean logic, no trigonometry.

use super::error::CompassError;

/// `sin 22.5°`: the comparator threshold as a fraction of full scale (the paper's "38 %",
/// eq. 1). A literal, so the eight-point path needs no trigonometry at run time.
pub(crate) const THRESHOLD: f64 = 0.382_683_432_365_089_8;

/// One of eight compass points, 45° sectors centred on the named direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Point8 {
    /// North, [337.5°, 22.5°).
    N,
    /// North-east, [22.5°, 67.5°).
    NE,
    /// East, [67.5°, 112.5°).
    E,
    /// South-east.
    SE,
    /// South.
    S,
    /// South-west.
    SW,
    /// West.
    W,
    /// North-west.
    NW,
}

impl Point8 {
    /// The short name, as the CLI prints it (`N`, `NE`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Point8::N => "N",
            Point8::NE => "NE",
            Point8::E => "E",
            Point8::SE => "SE",
            Point8::S => "S",
            Point8::SW => "SW",
            Point8::W => "W",
            Point8::NW => "NW",
        }
    }

    /// The sector that contains a heading in degrees (any value; wrapped). Sector k covers
    /// `[k·45° − 22.5°, k·45° + 22.5°)`. Non-finite input gives `N`.
    pub fn from_heading_deg(deg: f64) -> Point8 {
        let h = crate::angle::wrap_deg_360(deg + 22.5);
        let k = if h.is_finite() {
            (h / 45.0) as usize
        } else {
            0
        };
        [
            Point8::N,
            Point8::NE,
            Point8::E,
            Point8::SE,
            Point8::S,
            Point8::SW,
            Point8::W,
            Point8::NW,
        ][k.min(7)]
    }
}

/// One comparator pair's verdict on an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisLevel {
    /// Above `+THRESHOLD · full scale`.
    High,
    /// Between the thresholds.
    Mid,
    /// Below `−THRESHOLD · full scale`.
    Low,
}

/// The two comparators of one axis: `v > +T·fs` is High, `v < −T·fs` is Low, else Mid.
pub(crate) fn axis_level(v: f64, full_scale: f64) -> AxisLevel {
    let t = THRESHOLD * full_scale;
    if v > t {
        AxisLevel::High
    } else if v < -t {
        AxisLevel::Low
    } else {
        AxisLevel::Mid
    }
}

/// The paper's Boolean mapping from the two axis levels to a direction (its table); `None`
/// for (Mid, Mid), which no point on the full-scale circle produces.
pub(crate) fn point_from_levels(x: AxisLevel, y: AxisLevel) -> Option<Point8> {
    use AxisLevel::{High, Low, Mid};
    match (x, y) {
        (High, Mid) => Some(Point8::N),
        (High, Low) => Some(Point8::NE),
        (Mid, Low) => Some(Point8::E),
        (Low, Low) => Some(Point8::SE),
        (Low, Mid) => Some(Point8::S),
        (Low, High) => Some(Point8::SW),
        (Mid, High) => Some(Point8::W),
        (High, High) => Some(Point8::NW),
        (Mid, Mid) => None,
    }
}

/// The eight-point compass: level `x` (forward) and `y` (right) readings and the full scale
/// (the horizontal field magnitude, in the same unit) to a direction, with comparators only.
///
/// On a circle of radius `full_scale` it splits the headings exactly at 22.5° + k·45°. Must
/// be level and free of nearby iron, as the paper says.
///
/// # Errors
/// [`CompassError::NonFiniteInput`] for NaN/inf readings, [`CompassError::InvalidFullScale`]
/// for a full scale that is not positive and finite, [`CompassError::NoEightPointDirection`]
/// when both axes are Mid.
///
/// ```
/// use deadreckon::compass::{eight_point, Point8};
/// // heading 90° (east): x = 0, y = −H
/// assert_eq!(eight_point(0.0, -200.0, 200.0).unwrap(), Point8::E);
/// ```
pub fn eight_point(x: f64, y: f64, full_scale: f64) -> Result<Point8, CompassError> {
    if !x.is_finite() || !y.is_finite() {
        return Err(CompassError::NonFiniteInput {
            what: "eight-point x/y",
        });
    }
    if !(full_scale.is_finite() && full_scale > 0.0) {
        return Err(CompassError::InvalidFullScale { full_scale });
    }
    point_from_levels(axis_level(x, full_scale), axis_level(y, full_scale))
        .ok_or(CompassError::NoEightPointDirection)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn threshold_is_sin_22_5() {
        assert!((THRESHOLD - 22.5f64.to_radians().sin()).abs() < 1e-16);
    }

    #[test]
    fn table_of_the_paper() {
        let h = 190.0;
        for (deg, want) in [
            (0.0, Point8::N),
            (45.0, Point8::NE),
            (90.0, Point8::E),
            (135.0, Point8::SE),
            (180.0, Point8::S),
            (225.0, Point8::SW),
            (270.0, Point8::W),
            (315.0, Point8::NW),
        ] {
            let r: f64 = f64::to_radians(deg);
            let got = eight_point(h * r.cos(), -h * r.sin(), h).unwrap();
            assert_eq!(got, want, "{deg}");
            assert_eq!(Point8::from_heading_deg(deg), want);
        }
        assert_eq!(
            eight_point(1.0, 1.0, 100.0),
            Err(CompassError::NoEightPointDirection)
        );
        assert!(eight_point(1.0, 1.0, 0.0).is_err());
        assert!(eight_point(f64::NAN, 1.0, 1.0).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn sector_contains_atan2_heading(deg in 0.0f64..360.0, radius in 1e-3f64..1e5) {
            // Stay off the sector boundaries, where rounding decides either way.
            let off = (deg - 22.5).rem_euclid(45.0);
            prop_assume!(off > 1e-9 && off < 45.0 - 1e-9);
            let r = deg.to_radians();
            let (x, y) = (radius * r.cos(), -radius * r.sin());
            let atan2_deg = crate::angle::wrap_deg_360((-y).atan2(x).to_degrees());
            let p = eight_point(x, y, radius).unwrap();
            prop_assert_eq!(p, Point8::from_heading_deg(atan2_deg));
        }
    }
}
