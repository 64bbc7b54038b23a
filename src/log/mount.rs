//! Sensor-to-vehicle mounting, the text form: [`Mount`] is
//! [`pipeline::Mounting`](crate::pipeline::Mounting) (one rotation for the sensor package,
//! and the accelerometer's and gyro's signs; see `docs/conventions.md`: body x forward,
//! y right, z down), parsed here.
//!
//! Three ways to say it ([`Mount::from_str`](std::str::FromStr)):
//! - an axis remap, `x=-z,y=x,z=-y`: each body axis is a signed sensor axis (a proper
//!   rotation: every sensor axis used once, determinant +1);
//! - angles, `rpy=ROLL,PITCH,YAW` in degrees: the sensor frame's attitude in the body frame
//!   (aerospace z-y-x: yaw, then pitch, then roll), so
//!   `v_body = Rz(yaw)·Ry(pitch)·Rx(roll)·v_sensor`;
//! - `identity` (or an empty string): samples unchanged.
//!
//! Either may be followed by `;acc=-` (the accelerometer reads the negative of the specific
//! force) and `;gyr=-` (the gyro's sign is the negative of the frame's), as
//! [`Display`](std::fmt::Display) writes them.

pub use crate::pipeline::mounting::Mounting as Mount;
use crate::pipeline::mounting::det;
use std::fmt;
use std::str::FromStr;

/// Why a mounting string was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MountError(pub String);

impl fmt::Display for MountError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "bad mounting: {}", self.0)
    }
}

impl std::error::Error for MountError {}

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
        let mut parts = s.split(';');
        let rotation = parse_rotation(parts.next().unwrap_or("").trim())?;
        let (mut acc_negated, mut gyr_negated) = (false, false);
        for p in parts {
            match p.trim() {
                "acc=-" => acc_negated = true,
                "gyr=-" => gyr_negated = true,
                "acc=+" | "gyr=+" => {}
                other => {
                    return Err(MountError(format!(
                        "`{other}`: after `;` want acc=- or gyr=-"
                    )));
                }
            }
        }
        Ok(rotation.with_signs(acc_negated, gyr_negated))
    }
}

fn parse_rotation(s: &str) -> Result<Mount, MountError> {
    {
        if s.is_empty() || s == "identity" {
            return Ok(Mount::IDENTITY);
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
            return Mount::from_rpy_deg(a[0], a[1], a[2])
                .ok_or_else(|| MountError("angles must be finite".into()));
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
        Mount::from_matrix(m).ok_or_else(|| MountError(format!("`{s}` is not a rotation")))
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
        let p: Mount = "x=-z,y=-x,z=y;acc=-".parse().unwrap();
        assert!(p.acc_negated() && !p.gyr_negated());
        assert_eq!(p.to_string().parse::<Mount>().unwrap(), p);
        assert!("x=x,y=y,z=z;gyr=-".parse::<Mount>().unwrap().gyr_negated());
        assert!("identity;mag=-".parse::<Mount>().is_err());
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
