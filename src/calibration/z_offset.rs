//! What a calibration knows of its z (vertical) hard iron, and what an error in the
//! corrected vertical field costs the heading once the vehicle tilts.
//!
//! # The cost of a z error
//!
//! Tilt compensation turns the body-frame field into the level frame (see
//! [`level_field`](crate::compass::tilt::level_field)). An error `δz` in the corrected body
//! z component enters the levelled horizontal field as the vector
//! `δz·(cos θ·sin φ, −sin θ)` (θ roll, φ pitch), whose length is `δz·sin τ` with τ the total
//! tilt, `cos τ = cos θ·cos φ`. A fixed error vector of length `e` added to a horizontal field
//! of length `H` turns its direction by at most `asin(e/H)` (at the heading where the error
//! is perpendicular to the sum), so the worst heading error over all headings is
//!
//! ```text
//! ψ_err,max = asin( min(1, |δz|·sin τ / H) )
//! ```
//!
//! At τ = 10° and Munich's H = 21.1 µT that is 0.47° per µT; at 10° pitch and 5° roll
//! (τ = 11.2°) 0.53° per µT. Level driving leaves it at zero: a z error is invisible on the
//! level and grows with the slope.

use crate::math::{asin, cos, sin};

/// Where a calibration's z offset (`hard_iron[2]`) comes from, and how well it is known.
///
/// # Units
/// `*_in` in the input unit of the samples (the unit of `hard_iron`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ZOffset {
    /// A 3-D fit: the data tilt enough for the fitted surface to pin it.
    Fitted {
        /// One-sigma uncertainty of the z offset from the fit's linearised covariance
        /// (`None` when the covariance is singular).
        sigma_in: Option<f64>,
    },
    /// A 2-D (level) fit whose vertical row is constrained by the World Magnetic Model at
    /// the place: the mean corrected vertical field is the model's, and the z scale is
    /// fitted from how the field's magnitude varies with the data's tilt (see
    /// `vertical`).
    Model {
        /// One-sigma uncertainty of the z offset (it trades against the z scale: the
        /// corrected vertical field at the data's own tilts is far better known).
        sigma_in: f64,
        /// One-sigma uncertainty of the z scale, as a fraction of it.
        z_scale_sigma: f64,
        /// Whether the refinement against the model's field ran (`false`: the z scale was
        /// taken equal to the mean horizontal scale, the rule of [`FitMethod::MinMax`] or
        /// a refinement that did not converge).
        ///
        /// [`FitMethod::MinMax`]: super::FitMethod::MinMax
        refined: bool,
    },
    /// A 2-D fit without a place: nothing tells the z offset from the vertical field, so it
    /// is left uncorrected (0).
    Unobserved {
        /// How well the data alone could pin it: the one-sigma uncertainty of the z offset
        /// of a 3-D fit on the same samples, `None` when the samples are too flat for one.
        sigma_in: Option<f64>,
    },
}

impl ZOffset {
    /// The name used in the calibration file: `"fitted"`, `"model"` or `"unobserved"`.
    pub fn name(&self) -> &'static str {
        match self {
            ZOffset::Fitted { .. } => "fitted",
            ZOffset::Model { .. } => "model",
            ZOffset::Unobserved { .. } => "unobserved",
        }
    }

    /// One-sigma uncertainty of the z offset, input unit, when known.
    pub fn sigma_in(&self) -> Option<f64> {
        match *self {
            ZOffset::Model { sigma_in, .. } => Some(sigma_in),
            ZOffset::Fitted { sigma_in } | ZOffset::Unobserved { sigma_in } => sigma_in,
        }
    }

    /// One-sigma error of the corrected vertical field at a tilt of `tilt_deg` away from the
    /// data's own (level on average) attitude, in the corrected unit, for a correction
    /// whose z scale is `s_zz` and a field of horizontal `h` and vertical `z` (corrected
    /// unit).
    ///
    /// For [`ZOffset::Fitted`] and [`ZOffset::Unobserved`] it is `|s_zz|·σ` (the z offset
    /// itself); for [`ZOffset::Model`] the vertical field at the data's level attitude is
    /// the model's, and what is uncertain is the z scale, applied to how far the body z
    /// component moves at that tilt: `σ_scale·(H·sin τ + |Z|·(1 − cos τ))`.
    pub fn vertical_sigma_at_tilt(&self, s_zz: f64, h: f64, z: f64, tilt_deg: f64) -> Option<f64> {
        let t = tilt_deg.to_radians();
        let v = match *self {
            ZOffset::Model { z_scale_sigma, .. } => {
                z_scale_sigma * (h * sin(t) + z.abs() * (1.0 - cos(t)))
            }
            ZOffset::Fitted { sigma_in } | ZOffset::Unobserved { sigma_in } => {
                s_zz.abs() * sigma_in?
            }
        };
        v.is_finite().then_some(v)
    }
}

/// The worst heading error over all headings that an error `z_error` in the corrected
/// vertical (body z) field causes at a total tilt of `tilt_deg`, with a horizontal field of
/// `horizontal` (same unit as `z_error`): `asin(min(1, |δz|·sin τ / H))` (module docs).
/// 90° when the horizontal field is not positive.
///
/// # Units
/// Field in any unit (both the same), degrees in and out.
///
/// ```
/// use deadreckon::calibration::heading_error_from_z_error_deg;
/// // 1 µT of z error at 10° tilt under Munich's 21.1 µT horizontal field
/// let e = heading_error_from_z_error_deg(1.0, 21.1, 10.0);
/// assert!((e - 0.4715).abs() < 1e-3);
/// ```
pub fn heading_error_from_z_error_deg(z_error: f64, horizontal: f64, tilt_deg: f64) -> f64 {
    if horizontal.is_nan() || horizontal <= 0.0 || !z_error.is_finite() || !tilt_deg.is_finite() {
        return 90.0;
    }
    let x = (z_error.abs() * sin(tilt_deg.to_radians()).abs() / horizontal).min(1.0);
    asin(x).to_degrees()
}

#[cfg(test)]
/// The total tilt of a roll and a pitch: `acos(cos θ·cos φ)`, degrees.
pub(crate) fn total_tilt_deg(roll_deg: f64, pitch_deg: f64) -> f64 {
    let c = (cos(roll_deg.to_radians()) * cos(pitch_deg.to_radians())).clamp(-1.0, 1.0);
    crate::math::atan2(crate::math::sqrt((1.0 - c * c).max(0.0)), c).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compass::tilt::tests::{field_ned, ned_to_body};
    use crate::compass::tilt::{Tilt, level_field};

    #[test]
    fn the_formula_is_the_worst_heading_error_of_a_levelled_z_error() {
        // A field of H = 21, dip 64°, a z error of 2 units, 10° pitch and 5° roll: the
        // largest heading error over 0.1° steps of heading is the formula's.
        let (h, dip, dz) = (21.0, 64.0, 2.0);
        let tilt = Tilt::from_deg(5.0, 10.0);
        let mut worst: f64 = 0.0;
        for k in 0..3600 {
            let yaw = k as f64 / 10.0;
            let mut m = ned_to_body(field_ned(h, dip), yaw, tilt);
            m[2] += dz;
            let lv = level_field(m, tilt);
            let hd = (-lv[1]).atan2(lv[0]).to_degrees();
            worst = worst.max(crate::angle::diff_deg(hd, yaw).abs());
        }
        let tau = total_tilt_deg(5.0, 10.0);
        assert!((tau - 11.17).abs() < 0.01, "{tau}");
        let want = heading_error_from_z_error_deg(dz, h, tau);
        assert!((worst - want).abs() < 0.01, "{worst} vs {want}");
        // level: no cost; no horizontal field: the worst
        assert_eq!(heading_error_from_z_error_deg(5.0, 21.0, 0.0), 0.0);
        assert_eq!(heading_error_from_z_error_deg(5.0, 0.0, 10.0), 90.0);
        assert_eq!(heading_error_from_z_error_deg(f64::NAN, 21.0, 10.0), 90.0);
        assert_eq!(heading_error_from_z_error_deg(1e9, 21.0, 10.0), 90.0);
    }

    #[test]
    fn vertical_sigma_by_source() {
        let f = ZOffset::Fitted {
            sigma_in: Some(0.5),
        };
        assert_eq!(f.vertical_sigma_at_tilt(2.0, 20.0, 40.0, 10.0), Some(1.0));
        assert_eq!(f.name(), "fitted");
        let m = ZOffset::Model {
            sigma_in: 3.0,
            z_scale_sigma: 0.1,
            refined: true,
        };
        let want =
            0.1 * (20.0 * 10f64.to_radians().sin() + 40.0 * (1.0 - 10f64.to_radians().cos()));
        assert!((m.vertical_sigma_at_tilt(1.0, 20.0, 40.0, 10.0).unwrap() - want).abs() < 1e-12);
        assert_eq!(m.sigma_in(), Some(3.0));
        let u = ZOffset::Unobserved { sigma_in: None };
        assert_eq!(u.vertical_sigma_at_tilt(1.0, 20.0, 40.0, 10.0), None);
        assert_eq!(u.name(), "unobserved");
    }
}
