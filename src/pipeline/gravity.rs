//! The gravity direction from a low-passed accelerometer, and the yaw rate about it.

use crate::units::STANDARD_GRAVITY_MPS2;

/// The gravity direction in the sensor frame, low-passed from the accelerometer, and the yaw
/// rate about it.
///
/// The specific force `f` of a vehicle that is not accelerating points up, so the down unit
/// vector is `d = −f/|f|` and the rate of turn about the vertical (positive turning right,
/// heading increasing, `docs/conventions.md`) is `ω·d` for a gyro `ω` in the same frame. In
/// the body frame, level, `d = (0, 0, 1)` and this is gyro z. Samples whose magnitude is far
/// from g (bumps, hard braking) or taken while turning (the centripetal acceleration would
/// tilt the estimate) do not update the direction; it is held.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GravityYaw {
    /// Low-passed specific force, m/s², sensor frame.
    f_mps2: Option<[f64; 3]>,
    t_s: f64,
}

impl GravityYaw {
    /// Samples farther than this from g do not update the direction, m/s².
    pub const MAX_G_ERROR_MPS2: f64 = 1.5;
    /// While turning faster than this the direction is held, rad/s.
    pub const MAX_TURN_RAD_S: f64 = 0.1;

    /// Takes one accelerometer sample (specific force, m/s², sensor frame) at `t_s`, with the
    /// latest turn rate `turn_rad_s`, low-passed with time constant `tau_s`.
    pub fn push_accel(&mut self, t_s: f64, f_mps2: [f64; 3], turn_rad_s: f64, tau_s: f64) {
        let norm = crate::math::sqrt(f_mps2.iter().map(|x| x * x).sum());
        if !norm.is_finite() || (norm - STANDARD_GRAVITY_MPS2).abs() > Self::MAX_G_ERROR_MPS2 {
            return;
        }
        match &mut self.f_mps2 {
            None => {
                self.f_mps2 = Some(f_mps2);
                self.t_s = t_s;
            }
            Some(f) => {
                let dt = t_s - self.t_s;
                if dt.is_nan() || dt <= 0.0 {
                    return;
                }
                self.t_s = t_s;
                if turn_rad_s.abs() > Self::MAX_TURN_RAD_S {
                    return;
                }
                let k = if tau_s > 0.0 {
                    (dt / tau_s).min(1.0)
                } else {
                    1.0
                };
                for (a, b) in f.iter_mut().zip(f_mps2) {
                    *a += k * (b - *a);
                }
            }
        }
    }

    /// The down unit vector in the sensor frame, once an accelerometer sample was taken.
    pub fn down(&self) -> Option<[f64; 3]> {
        let f = self.f_mps2?;
        let n = crate::math::sqrt(f.iter().map(|x| x * x).sum());
        (n.is_finite() && n > 1.0).then(|| [-f[0] / n, -f[1] / n, -f[2] / n])
    }

    /// Yaw rate about the vertical, rad/s (positive turning right) from a gyro sample in the
    /// sensor frame; `None` before the gravity direction is known.
    pub fn yaw_rate(&self, gyro_rad_s: &[f64; 3]) -> Option<f64> {
        let d = self.down()?;
        Some(gyro_rad_s[0] * d[0] + gyro_rad_s[1] * d[1] + gyro_rad_s[2] * d[2])
    }
}
