//! The Earth's main field from the World Magnetic Model at a place and date.

use chrono::{DateTime, Datelike, Utc};
use world_magnetic_model::GeomagneticField;
use world_magnetic_model::time::Date;
use world_magnetic_model::uom::si::angle::degree;
use world_magnetic_model::uom::si::f32::{Angle, Length};
use world_magnetic_model::uom::si::length::meter;
use world_magnetic_model::uom::si::magnetic_flux_density::microtesla;

use crate::geodesy::Geodetic;
use crate::sim::SimError;

/// The WMM field at one place and date.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarthField {
    /// North, east, down components, µT.
    pub ned_ut: [f64; 3],
    /// Declination, degrees, east-positive.
    pub declination_deg: f64,
    /// Inclination (dip), degrees, down-positive.
    pub inclination_deg: f64,
}

impl EarthField {
    /// Total intensity, µT.
    pub fn total_ut(&self) -> f64 {
        let [n, e, d] = self.ned_ut;
        (n * n + e * e + d * d).sqrt()
    }
}

/// The WMM field at `at` on `utc`'s date.
///
/// # Errors
/// [`SimError::Wmm`] when the model rejects the place or the date (outside WMM2020/2025).
pub(crate) fn earth_field(at: &Geodetic, utc: DateTime<Utc>) -> Result<EarthField, SimError> {
    let date = Date::from_ordinal_date(utc.year(), utc.ordinal() as u16)
        .map_err(|e| SimError::Wmm(e.to_string()))?;
    let f = GeomagneticField::new(
        Length::new::<meter>(at.height_m as f32),
        Angle::new::<degree>(at.lat_deg as f32),
        Angle::new::<degree>(at.lon_deg as f32),
        date,
    )
    .map_err(|e| SimError::Wmm(format!("{e:?}")))?;
    Ok(EarthField {
        ned_ut: [
            f.x().get::<microtesla>() as f64,
            f.y().get::<microtesla>() as f64,
            f.z().get::<microtesla>() as f64,
        ],
        declination_deg: f.declination().get::<degree>() as f64,
        inclination_deg: f.inclination().get::<degree>() as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use chrono::TimeZone;

    #[test]
    fn munich_2026() {
        // WMM2025 at Munich: F ≈ 48.9 µT, dip ≈ 64.3°, declination ≈ +4.3° (NOAA calculator).
        let utc = Utc.with_ymd_and_hms(2026, 6, 1, 8, 0, 0).unwrap();
        let f = earth_field(
            &Geodetic {
                lat_deg: 48.1372,
                lon_deg: 11.5756,
                height_m: 520.0,
            },
            utc,
        )
        .unwrap();
        assert!((f.total_ut() - 48.9).abs() < 0.7, "{f:?}");
        assert!((f.inclination_deg - 64.3).abs() < 1.0, "{f:?}");
        assert!((f.declination_deg - 4.3).abs() < 1.0, "{f:?}");
    }

    #[test]
    fn out_of_model_is_an_error() {
        let utc = Utc.with_ymd_and_hms(2040, 1, 1, 0, 0, 0).unwrap();
        let g = Geodetic {
            lat_deg: 48.0,
            lon_deg: 11.0,
            height_m: 0.0,
        };
        assert!(matches!(earth_field(&g, utc), Err(SimError::Wmm(_))));
    }
}
