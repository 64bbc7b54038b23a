//! Sensor-to-vehicle mounting, applied once to MAG, ACC and GYR samples at the reader's
//! boundary (see `docs/conventions.md`: body x forward, y right, z down).
//!
//! Two ways to say it ([`Mount::from_str`](std::str::FromStr)):
//! - an axis remap, `x=-z,y=x,z=-y`: each body axis is a signed sensor axis (a proper
//!   rotation: every sensor axis used once, determinant +1);
//! - angles, `rpy=ROLL,PITCH,YAW` in degrees: the sensor frame's attitude in the body frame
//!   (aerospace z-y-x: yaw, then pitch, then roll), so
//!   `v_body = Rz(yaw)·Ry(pitch)·Rx(roll)·v_sensor`.
//!
//! `identity` (or an empty string) leaves samples unchanged.

use std::fmt;
use std::str::FromStr;

/// A sensor-to-body rotation matrix: `v_body = m · v_sensor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mount {
    m: [[f64; 3]; 3],
}

impl Default for Mount {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// Why a mounting string was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MountError(pub String);

impl fmt::Display for MountError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "bad mounting: {}", self.0)
    }
}

impl std::error::Error for MountError {}

fn rot_x(a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}
fn rot_y(a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}
fn rot_z(a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}
fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}
fn det(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

impl Mount {
    /// No rotation.
    pub const IDENTITY: Mount = Mount {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };

    /// From the sensor's roll, pitch and yaw in the body frame.
    ///
    /// # Units
    /// Degrees.
    ///
    /// # Errors
    /// A non-finite angle.
    pub fn from_rpy_deg(roll_deg: f64, pitch_deg: f64, yaw_deg: f64) -> Result<Self, MountError> {
        if !(roll_deg.is_finite() && pitch_deg.is_finite() && yaw_deg.is_finite()) {
            return Err(MountError("angles must be finite".into()));
        }
        let m = mul(
            &mul(&rot_z(yaw_deg.to_radians()), &rot_y(pitch_deg.to_radians())),
            &rot_x(roll_deg.to_radians()),
        );
        Ok(Self { m })
    }

    /// The matrix, rows are body axes.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        self.m
    }

    /// Whether this is the identity.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// Rotates a sensor-frame vector into the body frame.
    pub fn apply(&self, v: [f64; 3]) -> [f64; 3] {
        let m = &self.m;
        [
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
        ]
    }
}

fn axis(s: &str) -> Option<usize> {
    match s {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    }
}

impl FromStr for Mount {
    type Err = MountError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim().to_ascii_lowercase();
        if s.is_empty() || s == "identity" {
            return Ok(Self::IDENTITY);
        }
        if let Some(angles) = s.strip_prefix("rpy=") {
            let v: Vec<&str> = angles.split(',').map(str::trim).collect();
            if v.len() != 3 {
                return Err(MountError(format!(
                    "`{s}`: want rpy=ROLL,PITCH,YAW (degrees)"
                )));
            }
            let mut a = [0.0; 3];
            for (o, t) in a.iter_mut().zip(&v) {
                *o = t
                    .parse::<f64>()
                    .map_err(|_| MountError(format!("`{t}` is not a number")))?;
            }
            return Self::from_rpy_deg(a[0], a[1], a[2]);
        }
        let mut m = [[0.0; 3]; 3];
        let mut seen_body = [false; 3];
        let mut seen_sensor = [false; 3];
        for part in s.split(',') {
            let (b, src) = part
                .split_once('=')
                .ok_or_else(|| MountError(format!("`{part}`: want AXIS=[-]AXIS")))?;
            let bi = axis(b.trim()).ok_or_else(|| MountError(format!("`{b}` is not x, y or z")))?;
            let src = src.trim();
            let (sign, name) = match src.strip_prefix('-') {
                Some(n) => (-1.0, n),
                None => (1.0, src.strip_prefix('+').unwrap_or(src)),
            };
            let si =
                axis(name).ok_or_else(|| MountError(format!("`{src}` is not ±x, ±y or ±z")))?;
            if seen_body[bi] || seen_sensor[si] {
                return Err(MountError(format!("`{s}`: every axis exactly once")));
            }
            seen_body[bi] = true;
            seen_sensor[si] = true;
            m[bi][si] = sign;
        }
        if seen_body != [true; 3] {
            return Err(MountError(format!("`{s}`: name x, y and z")));
        }
        if det(&m) < 0.0 {
            return Err(MountError(format!(
                "`{s}` is a mirror image, not a rotation (flip one sign)"
            )));
        }
        Ok(Self { m })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn remap() {
        let m: Mount = "x=-z,y=x,z=-y".parse().unwrap();
        assert_eq!(m.apply([1.0, 2.0, 3.0]), [-3.0, 1.0, -2.0]);
        assert!("x=x,y=y,z=-z".parse::<Mount>().is_err(), "mirror");
        assert!("x=x,y=x,z=z".parse::<Mount>().is_err());
        assert!("x=x,y=y".parse::<Mount>().is_err());
        assert!("identity".parse::<Mount>().unwrap().is_identity());
    }

    #[test]
    fn rpy_matches_remap() {
        // Yaw +90°: the sensor's x points along body y (right).
        let m: Mount = "rpy=0,0,90".parse().unwrap();
        let r: Mount = "x=-y,y=x,z=z".parse().unwrap();
        for (a, b) in m.matrix().iter().flatten().zip(r.matrix().iter().flatten()) {
            assert_abs_diff_eq!(a, b, epsilon = 1e-12);
        }
        assert!("rpy=1,2".parse::<Mount>().is_err());
        assert!("rpy=nan,0,0".parse::<Mount>().is_err());
    }
}
