//! Tilt: roll and pitch from an accelerometer, and tilt compensation of the magnetic field,
//! AN-203 eq. (4), in the paper's own convention, the crate's, and the vector form.
//!
//! The crate's convention ([conventions](crate::conventions)): body x forward, y right,
//! z down; roll θ about x, positive right side down; pitch φ about y, positive nose up;
//! attitude applied yaw, then pitch, then roll. The accelerometer reads specific force: at
//! rest and level (0, 0, −g).

use super::error::CompassError;
use crate::math::{atan2, cos, sin, sqrt};

/// Roll and pitch, radians, in the crate's [conventions](crate::conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tilt {
    /// Roll θ, rad, positive right side down.
    pub roll_rad: f64,
    /// Pitch φ, rad, positive nose up.
    pub pitch_rad: f64,
}

impl Tilt {
    /// Level: zero roll and pitch.
    pub const LEVEL: Tilt = Tilt {
        roll_rad: 0.0,
        pitch_rad: 0.0,
    };

    /// From degrees.
    pub fn from_deg(roll_deg: f64, pitch_deg: f64) -> Self {
        Tilt {
            roll_rad: roll_deg.to_radians(),
            pitch_rad: pitch_deg.to_radians(),
        }
    }

    /// Roll, degrees.
    pub fn roll_deg(&self) -> f64 {
        self.roll_rad.to_degrees()
    }

    /// Pitch, degrees.
    pub fn pitch_deg(&self) -> f64 {
        self.pitch_rad.to_degrees()
    }
}

/// Roll and pitch from the specific force the accelerometer measures.
///
/// roll = atan2(−f_y, −f_z), pitch = atan2(f_x, √(f_y² + f_z²)). Pitch is defined for every
/// attitude; roll loses meaning as pitch nears ±90° (the vector form
/// [`heading_vector_deg`] does not need it).
///
/// # Units
/// `accel_body_mps2` in m/s² (any unit works: only the direction matters).
///
/// # Errors
/// [`CompassError::NonFiniteInput`] for NaN/inf; [`CompassError::ZeroAcceleration`] for a
/// zero vector.
pub fn tilt_from_accel(accel_body_mps2: [f64; 3]) -> Result<Tilt, CompassError> {
    let [fx, fy, fz] = accel_body_mps2;
    if !(fx.is_finite() && fy.is_finite() && fz.is_finite()) {
        return Err(CompassError::NonFiniteInput {
            what: "accel_body_mps2",
        });
    }
    if fx == 0.0 && fy == 0.0 && fz == 0.0 {
        return Err(CompassError::ZeroAcceleration);
    }
    Ok(Tilt {
        roll_rad: atan2(-fy, -fz),
        pitch_rad: atan2(fx, sqrt(fy * fy + fz * fz)),
    })
}

#[cfg(test)]
/// Removes a known vehicle acceleration from an accelerometer reading, so that what is left
/// is the reaction to gravity alone: `f − a_vehicle`.
///
/// # Units
/// Both in m/s², body frame.
pub(crate) fn remove_vehicle_accel(
    accel_body_mps2: [f64; 3],
    vehicle_accel_mps2: [f64; 3],
) -> [f64; 3] {
    [
        accel_body_mps2[0] - vehicle_accel_mps2[0],
        accel_body_mps2[1] - vehicle_accel_mps2[1],
        accel_body_mps2[2] - vehicle_accel_mps2[2],
    ]
}

/// The vehicle's own acceleration in the body frame from its motion: longitudinal from the
/// change of speed, lateral (centripetal) from speed × yaw rate. Vertical is taken as zero.
/// Accurate while the vehicle is roughly level and not sliding.
///
/// # Units
/// `speed_rate_mps2` (dv/dt) m/s², `speed_mps` m/s, `yaw_rate_rad_s` rad/s positive
/// turning right. Returns m/s², body frame (x forward, y right, z down).
pub fn vehicle_accel_body(speed_rate_mps2: f64, speed_mps: f64, yaw_rate_rad_s: f64) -> [f64; 3] {
    [speed_rate_mps2, speed_mps * yaw_rate_rad_s, 0.0]
}

#[cfg(test)]
/// Whether an accelerometer reading is close enough to gravity alone to be trusted for tilt:
/// `| |f| − g | ≤ tolerance`.
///
/// # Units
/// All in m/s².
pub(crate) fn accel_is_gravity(
    accel_body_mps2: [f64; 3],
    gravity_mps2: f64,
    tolerance_mps2: f64,
) -> bool {
    let [x, y, z] = accel_body_mps2;
    let n = sqrt(x * x + y * y + z * z);
    (n - gravity_mps2).abs() <= tolerance_mps2
}

/// The levelled field, crate convention: the body-frame field rotated by roll then pitch
/// into the heading frame (x horizontal forward, y horizontal right, z down):
///
/// ```text
/// XH = X·cos φ + Y·sin θ·sin φ + Z·cos θ·sin φ
/// YH = Y·cos θ − Z·sin θ
/// ZH = −X·sin φ + Y·sin θ·cos φ + Z·cos θ·cos φ
/// ```
///
/// with θ roll, φ pitch. Heading is then `atan2(−YH, XH)`.
///
/// # Units
/// Field in any unit (returned in the same); angles in radians.
pub fn level_field(mag_body: [f64; 3], tilt: Tilt) -> [f64; 3] {
    let (sr, cr) = (sin(tilt.roll_rad), cos(tilt.roll_rad));
    let (sp, cp) = (sin(tilt.pitch_rad), cos(tilt.pitch_rad));
    level_field_sc(mag_body, sr, cr, sp, cp)
}

/// [`level_field`] with the sines and cosines of roll and pitch given.
#[inline]
pub(crate) fn level_field_sc(mag_body: [f64; 3], sr: f64, cr: f64, sp: f64, cp: f64) -> [f64; 3] {
    let [x, y, z] = mag_body;
    let yz = y * sr + z * cr;
    [x * cp + yz * sp, y * cr - z * sr, -x * sp + yz * cp]
}

/// AN-203 eq. (4) exactly as printed, in the paper's convention:
///
/// ```text
/// XH = X·cos φ + Y·sin θ·sin φ − Z·cos θ·sin φ
/// YH = Y·cos θ + Z·sin θ
/// ```
///
/// **Convention of this form**: X forward, Y right, **Z positive up** (the sign of the Z
/// terms only fits an upward Z axis), roll θ positive right side down, pitch φ positive nose
/// up. Reading Z positive up makes it identical to [`level_field`]; with the crate's Z-down
/// readings pass `z_up = −z_down`. Returns (XH, YH), for eq. (3).
///
/// # Units
/// Field in any unit; angles in radians.
pub fn tilt_compensate_an203(
    x: f64,
    y: f64,
    z_up: f64,
    roll_rad: f64,
    pitch_rad: f64,
) -> (f64, f64) {
    let (st, ct) = (sin(roll_rad), cos(roll_rad));
    let (sp, cp) = (sin(pitch_rad), cos(pitch_rad));
    (x * cp + y * st * sp - z_up * ct * sp, y * ct + z_up * st)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Tilt-compensated heading in the vector (cross-product) form, with no Euler angles:
/// down = −f, east = down × m, north = east × down; heading is the angle of the `forward`
/// axis from north towards east, `atan2(east·forward, north·forward)`.
///
/// Works for any sensor orientation (pass the vehicle's forward axis expressed in the sensor
/// frame; `[1, 0, 0]` for the crate's body frame) and stays well defined near ±90° pitch,
/// where roll from [`tilt_from_accel`] is meaningless.
///
/// # Units
/// Field in any unit, specific force in any unit; degrees `[0, 360)` clockwise from
/// magnetic north.
///
/// # Errors
/// [`CompassError::NonFiniteInput`]; [`CompassError::ZeroAcceleration`] for f = 0;
/// [`CompassError::ZeroHorizontalField`] when the field is parallel to gravity or the
/// forward axis is vertical.
pub fn heading_vector_deg(
    mag_body: [f64; 3],
    accel_body_mps2: [f64; 3],
    forward: [f64; 3],
) -> Result<f64, CompassError> {
    let all = [mag_body, accel_body_mps2, forward];
    if all.iter().flatten().any(|v| !v.is_finite()) {
        return Err(CompassError::NonFiniteInput {
            what: "vector heading input",
        });
    }
    if dot(accel_body_mps2, accel_body_mps2) == 0.0 {
        return Err(CompassError::ZeroAcceleration);
    }
    let down = [
        -accel_body_mps2[0],
        -accel_body_mps2[1],
        -accel_body_mps2[2],
    ];
    let east = cross(down, mag_body);
    let north = cross(east, down);
    let (e, n) = (dot(east, forward), dot(north, forward));
    // east and north have lengths |d|·|m_h| and |d|²·|m_h|: scale east to match.
    let e = e * sqrt(dot(down, down));
    if e == 0.0 && n == 0.0 {
        return Err(CompassError::ZeroHorizontalField);
    }
    Ok(crate::angle::wrap_deg_360(atan2(e, n).to_degrees()))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::angle::diff_deg;
    use crate::compass::heading::heading_eq3;
    use crate::units::STANDARD_GRAVITY_MPS2;
    use proptest::prelude::*;

    /// Body-frame vector of a navigation-frame (north, east, down) vector at the given
    /// attitude: v_body = Rx(roll)ᵀ·Ry(pitch)ᵀ·Rz(yaw)ᵀ·v_ned (yaw, then pitch, then roll).
    pub(crate) fn ned_to_body(v: [f64; 3], yaw_deg: f64, tilt: Tilt) -> [f64; 3] {
        let (sy, cy) = yaw_deg.to_radians().sin_cos();
        let (sp, cp) = tilt.pitch_rad.sin_cos();
        let (sr, cr) = tilt.roll_rad.sin_cos();
        let a = [cy * v[0] + sy * v[1], -sy * v[0] + cy * v[1], v[2]];
        let b = [cp * a[0] - sp * a[2], a[1], sp * a[0] + cp * a[2]];
        [b[0], cr * b[1] + sr * b[2], -sr * b[1] + cr * b[2]]
    }

    /// The Earth's field (north, east, down) for a horizontal magnitude and a dip.
    pub(crate) fn field_ned(h: f64, dip_deg: f64) -> [f64; 3] {
        [h, 0.0, h * dip_deg.to_radians().tan()]
    }

    pub(crate) fn accel_at(yaw_deg: f64, tilt: Tilt) -> [f64; 3] {
        ned_to_body([0.0, 0.0, -STANDARD_GRAVITY_MPS2], yaw_deg, tilt)
    }

    #[test]
    fn level_at_rest() {
        let t = tilt_from_accel([0.0, 0.0, -9.81]).unwrap();
        assert_eq!(t.roll_rad, 0.0);
        assert_eq!(t.pitch_rad, 0.0);
        // nose up: gravity reaction leans forward, f_x > 0
        let t = tilt_from_accel(accel_at(0.0, Tilt::from_deg(0.0, 10.0))).unwrap();
        assert!((t.pitch_deg() - 10.0).abs() < 1e-12);
        // right side down: f_y < 0
        let f = accel_at(0.0, Tilt::from_deg(10.0, 0.0));
        assert!(f[1] < 0.0);
        assert!((tilt_from_accel(f).unwrap().roll_deg() - 10.0).abs() < 1e-12);
        assert_eq!(
            tilt_from_accel([0.0; 3]),
            Err(CompassError::ZeroAcceleration)
        );
        assert!(tilt_from_accel([f64::NAN, 0.0, 1.0]).is_err());
    }

    #[test]
    fn uncompensated_heading_error_at_10_deg_pitch_70_deg_dip() {
        // The paper's motivation: heading east, nose up 10°, dip 70°.
        let tilt = Tilt::from_deg(0.0, 10.0);
        let m = ned_to_body(field_ned(20.0, 70.0), 90.0, tilt);
        let raw = heading_eq3(m[0], m[1]).unwrap().deg();
        let err = diff_deg(raw, 90.0).abs();
        // closed form: atan(sin 10° · tan 70°) = 25.5°
        let want = (10f64.to_radians().sin() * 70f64.to_radians().tan())
            .atan()
            .to_degrees();
        assert!((err - want).abs() < 1e-9, "{err} vs {want}");
        assert!(err > 25.0);
        let lv = level_field(m, tilt_from_accel(accel_at(90.0, tilt)).unwrap());
        assert!(diff_deg(heading_eq3(lv[0], lv[1]).unwrap().deg(), 90.0).abs() < 1e-9);
    }

    #[test]
    fn vehicle_acceleration_is_removed() {
        let tilt = Tilt::from_deg(0.0, 0.0);
        let g = accel_at(0.0, tilt);
        let veh = vehicle_accel_body(3.0, 10.0, 0.2);
        let measured = [g[0] + veh[0], g[1] + veh[1], g[2] + veh[2]];
        assert!(!accel_is_gravity(measured, STANDARD_GRAVITY_MPS2, 0.5));
        let naive = tilt_from_accel(measured).unwrap();
        assert!(naive.pitch_deg().abs() > 10.0);
        let clean = remove_vehicle_accel(measured, veh);
        assert!(accel_is_gravity(clean, STANDARD_GRAVITY_MPS2, 0.5));
        let t = tilt_from_accel(clean).unwrap();
        assert!(t.pitch_deg().abs() < 1e-12 && t.roll_deg().abs() < 1e-12);
    }

    #[test]
    fn vector_form_near_vertical_pitch() {
        let tilt = Tilt::from_deg(0.0, 89.9);
        for yaw in [10.0, 100.0, 250.0] {
            let m = ned_to_body(field_ned(20.0, 60.0), yaw, tilt);
            let f = accel_at(yaw, tilt);
            // Forward axis almost vertical: still a heading.
            let h = heading_vector_deg(m, f, [1.0, 0.0, 0.0]).unwrap();
            assert!(diff_deg(h, yaw).abs() < 1e-6, "{h} {yaw}");
            // Any reference axis works: nose up 90°, the belly (body z) faces along the track.
            let h = heading_vector_deg(m, f, [0.0, 0.0, 1.0]).unwrap();
            assert!(diff_deg(h, yaw).abs() < 1e-6, "{h} {yaw}");
        }
        assert!(heading_vector_deg([0.0, 0.0, 1.0], [0.0, 0.0, -9.8], [1.0, 0.0, 0.0]).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn tilt_compensation_recovers_heading(
            yaw in 0.0f64..360.0,
            roll in -80.0f64..80.0,
            pitch in -80.0f64..80.0,
            dip in 0.0f64..85.0,
            h in 5.0f64..40.0,
        ) {
            let tilt = Tilt::from_deg(roll, pitch);
            let m = ned_to_body(field_ned(h, dip), yaw, tilt);
            let f = accel_at(yaw, tilt);
            let t = tilt_from_accel(f).unwrap();
            prop_assert!((t.roll_deg() - roll).abs() < 1e-9);
            prop_assert!((t.pitch_deg() - pitch).abs() < 1e-9);

            // crate convention
            let lv = level_field(m, t);
            let hd = heading_eq3(lv[0], lv[1]).unwrap().deg();
            prop_assert!(diff_deg(hd, yaw).abs() < 1e-9, "crate {hd} vs {yaw}");
            // levelled vertical is the down component
            prop_assert!((lv[2] - h * dip.to_radians().tan()).abs() < 1e-9);

            // the paper's eq. (4), Z read positive up
            let (xh, yh) = tilt_compensate_an203(m[0], m[1], -m[2], t.roll_rad, t.pitch_rad);
            let hp = heading_eq3(xh, yh).unwrap().deg();
            prop_assert!(diff_deg(hp, yaw).abs() < 1e-9, "paper {hp} vs {yaw}");

            // vector form
            let hv = heading_vector_deg(m, f, [1.0, 0.0, 0.0]).unwrap();
            prop_assert!(diff_deg(hv, yaw).abs() < 1e-9, "vector {hv} vs {yaw}");
        }
    }
}
