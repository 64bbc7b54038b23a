//! What a magnetometer must resolve for a given heading resolution (AN-203: 0.1° on 200 mG
//! of horizontal field needs 200 mG · tan 0.1° = 0.35 mG).

use crate::math::{atan, tan};

/// The smallest field change the sensor must resolve for `resolution_deg` of heading at a
/// horizontal field `horizontal_field`: `H · tan(resolution)`.
///
/// # Units
/// `horizontal_field` in any unit (mG, µT, nT); the result in the same unit.
///
/// Returns `None` for a non-finite or non-positive field, or a resolution outside
/// `(0°, 90°)`.
///
/// ```
/// use deadreckon::compass::required_sensitivity;
/// // the paper: 0.1° on 200 mG needs 0.349 mG
/// let s = required_sensitivity(0.1, 200.0).unwrap();
/// assert!((s - 0.349).abs() < 1e-3);
/// ```
pub fn required_sensitivity(resolution_deg: f64, horizontal_field: f64) -> Option<f64> {
    if !(horizontal_field.is_finite() && horizontal_field > 0.0) {
        return None;
    }
    if !(resolution_deg.is_finite() && resolution_deg > 0.0 && resolution_deg < 90.0) {
        return None;
    }
    Some(horizontal_field * tan(resolution_deg.to_radians()))
}

/// The heading resolution a sensor of `sensitivity` gives at a horizontal field
/// `horizontal_field`: `atan(s / H)`, degrees.
///
/// # Units
/// Both fields in the same unit; degrees out.
///
/// Returns `None` for non-finite or non-positive inputs.
pub fn heading_resolution_deg(sensitivity: f64, horizontal_field: f64) -> Option<f64> {
    if !(horizontal_field.is_finite() && horizontal_field > 0.0) {
        return None;
    }
    if !(sensitivity.is_finite() && sensitivity > 0.0) {
        return None;
    }
    Some(atan(sensitivity / horizontal_field).to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_figures() {
        let s = required_sensitivity(0.1, 200.0).unwrap();
        assert!((s - 0.349).abs() < 5e-4, "{s}");
        // a 0.07 mG sensor has 5× margin
        assert!((s / 0.07 - 5.0).abs() < 0.05);
        let r = heading_resolution_deg(s, 200.0).unwrap();
        assert!((r - 0.1).abs() < 1e-12);
        assert!(required_sensitivity(0.1, 0.0).is_none());
        assert!(required_sensitivity(f64::NAN, 200.0).is_none());
        assert!(required_sensitivity(90.0, 200.0).is_none());
        assert!(heading_resolution_deg(-1.0, 200.0).is_none());
    }
}
