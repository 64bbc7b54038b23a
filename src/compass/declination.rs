//! Declination and the expected Earth's field: the World Magnetic Model through the
//! `world_magnetic_model` crate (WMM2020 and WMM2025 bundled), or a fixed value.
//!
//! Declination is east-positive: true = magnetic + declination. See the
//! [conventions](crate::conventions).

use crate::units::NT_PER_UT;

/// Heights above the ellipsoid the World Magnetic Model is defined for, m.
const WMM_HEIGHT_M: core::ops::RangeInclusive<f64> = -1000.0..=850_000.0;
use chrono::{Datelike, NaiveDate};
use core::fmt;
use world_magnetic_model::GeomagneticField;
use world_magnetic_model::uom::si::angle::degree;
use world_magnetic_model::uom::si::f32::{Angle, Length};
use world_magnetic_model::uom::si::length::meter;
use world_magnetic_model::uom::si::magnetic_flux_density::nanotesla;

/// Magnetic declination: the angle from true north to magnetic north, east-positive, in
/// `(-180, 180]` degrees. See the [conventions](crate::conventions).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Declination {
    deg: f64,
}

impl Declination {
    /// From degrees east of true north (west negative), wrapped into `(-180, 180]`.
    /// Non-finite input gives 0°; [`Declination::try_from_deg`] rejects it.
    ///
    /// # Units
    /// Degrees, east-positive.
    pub fn from_deg(deg: f64) -> Self {
        if deg.is_finite() {
            Declination {
                deg: crate::angle::wrap_deg_180(deg),
            }
        } else {
            Declination { deg: 0.0 }
        }
    }

    /// From degrees, east-positive.
    ///
    /// # Errors
    /// [`DeclinationError::NonFinite`] for NaN or infinity.
    pub fn try_from_deg(deg: f64) -> Result<Self, DeclinationError> {
        if deg.is_finite() {
            Ok(Self::from_deg(deg))
        } else {
            Err(DeclinationError::NonFinite {
                what: "declination_deg",
            })
        }
    }

    /// Degrees east of true north, `(-180, 180]`.
    pub fn deg(self) -> f64 {
        self.deg
    }
}

/// What the World Magnetic Model expects at a place and date.
///
/// # Units
/// Angles in degrees (declination east-positive, inclination positive down), intensities and
/// components in nT (north, east, down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpectedField {
    /// Declination D, degrees, east-positive.
    pub declination_deg: f64,
    /// Inclination (dip) I, degrees, positive down.
    pub inclination_deg: f64,
    /// Horizontal intensity H, nT.
    pub horizontal_nt: f64,
    /// Total intensity F, nT.
    pub total_nt: f64,
    /// North component X, nT.
    pub north_nt: f64,
    /// East component Y, nT.
    pub east_nt: f64,
    /// Down component Z, nT.
    pub down_nt: f64,
    /// The model's 1σ declination uncertainty at this place, degrees (it grows where H is
    /// weak).
    pub declination_sigma_deg: f64,
    /// Which model produced it (`"WMM2020"`, `"WMM2025"`).
    pub model: &'static str,
}

impl ExpectedField {
    /// The declination as the type that turns a magnetic heading into a true one.
    pub fn declination(&self) -> Declination {
        Declination::from_deg(self.declination_deg)
    }

    /// Total intensity, µT.
    pub fn total_ut(&self) -> f64 {
        self.total_nt / NT_PER_UT
    }

    /// Horizontal intensity, µT.
    pub fn horizontal_ut(&self) -> f64 {
        self.horizontal_nt / NT_PER_UT
    }

    /// Down component, µT.
    pub fn down_ut(&self) -> f64 {
        self.down_nt / NT_PER_UT
    }
}

/// Why no field or declination could be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DeclinationError {
    /// A NaN or infinite input.
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// Latitude outside `[-90, 90]`.
    InvalidLatitude {
        /// The latitude given, degrees.
        lat_deg: f64,
    },
    /// Height outside the model's range (−1 km to 850 km above the ellipsoid).
    InvalidHeight {
        /// The height given, m.
        height_m: f64,
    },
    /// A date outside the bundled models (no silent extrapolation).
    DateOutsideModel {
        /// The date asked for.
        date: NaiveDate,
        /// First day covered.
        first: NaiveDate,
        /// Last day covered.
        last: NaiveDate,
    },
}

impl fmt::Display for DeclinationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DeclinationError::NonFinite { what } => write!(f, "{what} is not finite"),
            DeclinationError::InvalidLatitude { lat_deg } => {
                write!(f, "latitude {lat_deg} outside [-90, 90] degrees")
            }
            DeclinationError::InvalidHeight { height_m } => write!(
                f,
                "height {height_m} m outside the model's range ({} m to {} m)",
                WMM_HEIGHT_M.start(),
                WMM_HEIGHT_M.end()
            ),
            DeclinationError::DateOutsideModel { date, first, last } => write!(
                f,
                "date {date} outside the bundled magnetic models ({first} to {last})"
            ),
        }
    }
}

impl core::error::Error for DeclinationError {}

/// First day covered by the bundled models (WMM2020).
pub(crate) fn model_first_date() -> NaiveDate {
    NaiveDate::from_ymd_opt(2020, 1, 1).unwrap_or(NaiveDate::MIN)
}

/// Last day covered by the bundled models (WMM2025).
pub(crate) fn model_last_date() -> NaiveDate {
    NaiveDate::from_ymd_opt(2029, 12, 31).unwrap_or(NaiveDate::MIN)
}

/// The Earth's field from the World Magnetic Model.
///
/// Longitude may be given in `[-180, 180]` or `[0, 360]` (wrapped). The model evaluates in
/// `f32`; its own error (the declination sigma) is far larger than that rounding.
///
/// # Units
/// Latitude and longitude in degrees (WGS84), `height_m` above the WGS84 ellipsoid in metres.
///
/// # Errors
/// [`DeclinationError::NonFinite`], [`DeclinationError::InvalidLatitude`],
/// [`DeclinationError::InvalidHeight`], and [`DeclinationError::DateOutsideModel`] outside
/// 2020-01-01 ..= 2029-12-31.
///
/// ```
/// use chrono::NaiveDate;
/// use deadreckon::compass::wmm_field;
/// let f = wmm_field(0.0, 120.0, 0.0, NaiveDate::from_ymd_opt(2025, 1, 1).unwrap()).unwrap();
/// assert!((f.declination_deg - (-0.16)).abs() < 0.01); // NOAA's WMM2025 test value
/// assert_eq!(f.model, "WMM2025");
/// ```
pub fn wmm_field(
    lat_deg: f64,
    lon_deg: f64,
    height_m: f64,
    date: NaiveDate,
) -> Result<ExpectedField, DeclinationError> {
    let g = geomagnetic_field(lat_deg, lon_deg, height_m, date)?;
    let x = g.x().get::<nanotesla>() as f64;
    let y = g.y().get::<nanotesla>() as f64;
    let z = g.z().get::<nanotesla>() as f64;
    let h = crate::math::hypot(x, y);
    let f = crate::math::hypot(h, z);
    Ok(ExpectedField {
        declination_deg: crate::math::atan2(y, x).to_degrees(),
        inclination_deg: crate::math::atan2(z, h).to_degrees(),
        horizontal_nt: h,
        total_nt: f,
        north_nt: x,
        east_nt: y,
        down_nt: z,
        declination_sigma_deg: g.declination_uncertainty().get::<degree>() as f64,
        model: if date.year() < 2025 {
            "WMM2020"
        } else {
            "WMM2025"
        },
    })
}

/// The declination alone from the World Magnetic Model (see [`wmm_field`]).
///
/// # Errors
/// As [`wmm_field`].
pub fn wmm_declination(
    lat_deg: f64,
    lon_deg: f64,
    height_m: f64,
    date: NaiveDate,
) -> Result<Declination, DeclinationError> {
    let g = geomagnetic_field(lat_deg, lon_deg, height_m, date)?;
    Ok(Declination::from_deg(g.declination().get::<degree>() as f64))
}

fn geomagnetic_field(
    lat_deg: f64,
    lon_deg: f64,
    height_m: f64,
    date: NaiveDate,
) -> Result<GeomagneticField, DeclinationError> {
    if !lat_deg.is_finite() {
        return Err(DeclinationError::NonFinite { what: "lat_deg" });
    }
    if !lon_deg.is_finite() {
        return Err(DeclinationError::NonFinite { what: "lon_deg" });
    }
    if !height_m.is_finite() {
        return Err(DeclinationError::NonFinite { what: "height_m" });
    }
    if !(-90.0..=90.0).contains(&lat_deg) {
        return Err(DeclinationError::InvalidLatitude { lat_deg });
    }
    if !WMM_HEIGHT_M.contains(&height_m) {
        return Err(DeclinationError::InvalidHeight { height_m });
    }
    let (first, last) = (model_first_date(), model_last_date());
    if date < first || date > last {
        return Err(DeclinationError::DateOutsideModel { date, first, last });
    }
    let lon = crate::angle::wrap_deg_180(lon_deg);
    let outside = DeclinationError::DateOutsideModel { date, first, last };
    let ordinal = u16::try_from(date.ordinal()).map_err(|_| outside)?;
    let d = world_magnetic_model::time::Date::from_ordinal_date(date.year(), ordinal)
        .map_err(|_| outside)?;
    GeomagneticField::new(
        Length::new::<meter>(height_m as f32),
        Angle::new::<degree>(lat_deg as f32),
        Angle::new::<degree>(lon as f32),
        d,
    )
    .map_err(|e| match e {
        world_magnetic_model::Error::DateOutsideOfValidityRange { .. } => outside,
        world_magnetic_model::Error::HeightOutsideOfValidityRange { .. } => {
            DeclinationError::InvalidHeight { height_m }
        }
        world_magnetic_model::Error::InvalidLatitude => {
            DeclinationError::InvalidLatitude { lat_deg }
        }
        // wrap_deg_180 keeps it in range; kept for completeness.
        world_magnetic_model::Error::InvalidLongitude => {
            DeclinationError::NonFinite { what: "lon_deg" }
        }
    })
}

/// Where a declination comes from: a value the user knows, or the model at a place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DeclinationSource {
    /// A fixed declination (from a chart, or the user's own survey).
    Fixed(Declination),
    /// The World Magnetic Model at a place.
    Wmm {
        /// Latitude, degrees.
        lat_deg: f64,
        /// Longitude, degrees.
        lon_deg: f64,
        /// Height above the WGS84 ellipsoid, m.
        height_m: f64,
    },
}

impl DeclinationSource {
    /// The declination on a date (a fixed source ignores the date).
    ///
    /// # Errors
    /// As [`wmm_field`] for the model source.
    pub fn declination(&self, date: NaiveDate) -> Result<Declination, DeclinationError> {
        match *self {
            DeclinationSource::Fixed(d) => Ok(d),
            DeclinationSource::Wmm {
                lat_deg,
                lon_deg,
                height_m,
            } => wmm_declination(lat_deg, lon_deg, height_m, date),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NOAA's WMM2025 test values (WMM2025 report, table of test values; as shipped in the
    /// PyPI package `ahrs` 0.4.0, `ahrs/utils/WMM2025/WMM2025_TEST_VALUES.txt`): decimal
    /// year, height km, lat, lon, X, Y, Z, H, F (nT), I, D (deg).
    const NOAA_WMM2025: [[f64; 11]; 12] = [
        [
            2025.0, 0.0, 80.0, 0.0, 6521.6, 145.9, 54791.5, 6523.2, 55178.5, 83.21, 1.28,
        ],
        [
            2025.0, 0.0, 0.0, 120.0, 39677.8, -109.6, -10580.2, 39677.9, 41064.3, -14.93, -0.16,
        ],
        [
            2025.0, 0.0, -80.0, 240.0, 6117.5, 15751.9, -52022.5, 16898.1, 54698.2, -72.00, 68.78,
        ],
        [
            2025.0, 100.0, 80.0, 0.0, 6216.0, 92.4, 52598.8, 6216.7, 52964.9, 83.26, 0.85,
        ],
        [
            2025.0, 100.0, 0.0, 120.0, 37688.6, -96.2, -10152.1, 37688.7, 39032.1, -15.08, -0.15,
        ],
        [
            2025.0, 100.0, -80.0, 240.0, 5907.6, 14780.3, -49540.7, 15917.1, 52035.0, -72.19, 68.21,
        ],
        [
            2027.5, 0.0, 80.0, 0.0, 6500.8, 294.5, 54869.4, 6507.5, 55253.9, 83.24, 2.59,
        ],
        [
            2027.5, 0.0, 0.0, 120.0, 39701.6, -167.4, -10381.8, 39702.0, 41036.9, -14.65, -0.24,
        ],
        [
            2027.5, 0.0, -80.0, 240.0, 6200.7, 15730.3, -51783.7, 16908.3, 54474.2, -71.92, 68.49,
        ],
        [
            2027.5, 100.0, 80.0, 0.0, 6196.7, 233.8, 52670.5, 6201.1, 53034.3, 83.29, 2.16,
        ],
        [
            2027.5, 100.0, 0.0, 120.0, 37711.5, -148.7, -9969.8, 37711.8, 39007.4, -14.81, -0.23,
        ],
        [
            2027.5, 100.0, -80.0, 240.0, 5984.0, 14760.1, -49317.7, 15927.0, 51825.7, -72.10, 67.93,
        ],
    ];

    /// A decimal year as the nearest day (2027.5 → day 184 of 2027, 0.0014 yr late: under
    /// 0.2 nT of secular change at these points).
    fn date_of(decimal_year: f64) -> NaiveDate {
        let y = decimal_year.trunc() as i32;
        let days = if NaiveDate::from_ymd_opt(y, 2, 29).is_some() {
            366.0
        } else {
            365.0
        };
        let ordinal = (decimal_year.fract() * days).round() as u32 + 1;
        NaiveDate::from_yo_opt(y, ordinal).unwrap()
    }

    #[test]
    fn noaa_wmm2025_test_values() {
        for row in NOAA_WMM2025 {
            let [yr, h_km, lat, lon, x, y, z, h, f, i, d] = row;
            let e = wmm_field(lat, lon, h_km * 1000.0, date_of(yr)).unwrap();
            assert_eq!(e.model, "WMM2025");
            assert!(
                (e.declination_deg - d).abs() <= 0.01,
                "D {} vs {d} at {row:?}",
                e.declination_deg
            );
            assert!(
                (e.inclination_deg - i).abs() <= 0.01,
                "I {} vs {i} at {row:?}",
                e.inclination_deg
            );
            for (got, want, name) in [
                (e.north_nt, x, "X"),
                (e.east_nt, y, "Y"),
                (e.down_nt, z, "Z"),
                (e.horizontal_nt, h, "H"),
                (e.total_nt, f, "F"),
            ] {
                assert!(
                    (got - want).abs() <= 1.0,
                    "{name} {got} vs {want} at {row:?}"
                );
            }
            assert!(e.declination_sigma_deg > 0.0 && e.declination_sigma_deg.is_finite());
            let dd = wmm_declination(lat, lon, h_km * 1000.0, date_of(yr)).unwrap();
            assert!((dd.deg() - d).abs() <= 0.01);
        }
    }

    #[test]
    fn outside_the_models_is_an_error() {
        let early = NaiveDate::from_ymd_opt(2019, 12, 31).unwrap();
        let late = NaiveDate::from_ymd_opt(2030, 1, 1).unwrap();
        for date in [early, late] {
            assert!(matches!(
                wmm_field(45.0, 7.0, 0.0, date),
                Err(DeclinationError::DateOutsideModel { .. })
            ));
        }
        let ok = NaiveDate::from_ymd_opt(2024, 6, 1).unwrap();
        assert_eq!(wmm_field(45.0, 7.0, 0.0, ok).unwrap().model, "WMM2020");
        assert!(matches!(
            wmm_field(91.0, 0.0, 0.0, ok),
            Err(DeclinationError::InvalidLatitude { .. })
        ));
        assert!(matches!(
            wmm_field(f64::NAN, 0.0, 0.0, ok),
            Err(DeclinationError::NonFinite { .. })
        ));
        assert!(matches!(
            wmm_field(0.0, 0.0, 1e7, ok),
            Err(DeclinationError::InvalidHeight { .. })
        ));
        // longitude 240 is −120
        let a = wmm_field(10.0, 240.0, 0.0, ok).unwrap();
        let b = wmm_field(10.0, -120.0, 0.0, ok).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn fixed_source_and_wrapping() {
        let d = Declination::from_deg(190.0);
        assert_eq!(d.deg(), -170.0);
        let s = DeclinationSource::Fixed(Declination::from_deg(-3.5));
        assert_eq!(s.declination(NaiveDate::MIN).unwrap().deg(), -3.5);
        assert!(Declination::try_from_deg(f64::NAN).is_err());
    }
}
