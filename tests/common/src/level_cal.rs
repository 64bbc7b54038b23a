//! A calibration drive generator for the z-observability tests: a vehicle circling in a car
//! park whose body tilts by a few degrees (kerbs, ramps, a sloped floor), its magnetometer
//! behind the vehicle's hard and soft iron in the World Magnetic Model's field at a place and
//! date, its accelerometer feeling gravity and the circle's centripetal acceleration; and the
//! heading error a correction gives at a chosen attitude, at every heading.
//!
//! Independent of the library's own maths: the attitude is composed here from rotation
//! matrices (yaw, then pitch, then roll, the crate's convention), and the heading is taken
//! from the corrected reading levelled with the exact attitude.

use chrono::NaiveDate;
use deadreckon::compass::{ExpectedField, IronCorrection, wmm_field};
use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.806_65;

/// A place and date, and the model's field there (µT, magnetic frame: north = horizontal).
#[derive(Debug, Clone, Copy)]
pub struct Place {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub date: NaiveDate,
    pub field: ExpectedField,
}

impl Place {
    pub fn new(lat_deg: f64, lon_deg: f64, y: i32, m: u32, d: u32) -> Self {
        let date = NaiveDate::from_ymd_opt(y, m, d).expect("date");
        let field = wmm_field(lat_deg, lon_deg, 0.0, date).expect("WMM");
        Place {
            lat_deg,
            lon_deg,
            date,
            field,
        }
    }
    /// Munich, 2026-06-01 (WMM2025: H 21.1 µT, Z 44.0 µT, dip 64°).
    pub fn munich() -> Self {
        Place::new(48.137, 11.575, 2026, 6, 1)
    }
    /// Horizontal intensity, µT.
    pub fn h_ut(&self) -> f64 {
        self.field.horizontal_nt / 1000.0
    }
    /// Down component, µT.
    pub fn z_ut(&self) -> f64 {
        self.field.down_nt / 1000.0
    }
    /// The field in the magnetic navigation frame (magnetic north, east, down), µT.
    pub fn b_mag_ned(&self) -> Vector3<f64> {
        Vector3::new(self.h_ut(), 0.0, self.z_ut())
    }
}

/// Body-from-navigation rotation for an attitude (yaw, then pitch, then roll; degrees):
/// `v_body = R · v_ned`.
pub fn body_from_ned(yaw_deg: f64, roll_deg: f64, pitch_deg: f64) -> Matrix3<f64> {
    let nav_from_body = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians())
        * Rotation3::from_axis_angle(&Vector3::y_axis(), pitch_deg.to_radians())
        * Rotation3::from_axis_angle(&Vector3::x_axis(), roll_deg.to_radians());
    nav_from_body.matrix().transpose()
}

/// The vehicle's iron: `raw = D·m + h` (D symmetric).
#[derive(Debug, Clone, Copy)]
pub struct Iron {
    pub d: Matrix3<f64>,
    pub h_ut: Vector3<f64>,
}

impl Iron {
    /// Hard iron (20, −35, 12) µT; soft iron with an 8 % x–y scale difference, 4 % x–y
    /// coupling, z scale +5 % and z couplings of 2–2.5 %.
    pub fn car() -> Self {
        Iron {
            d: Matrix3::new(1.07, 0.04, 0.02, 0.04, 0.94, -0.025, 0.02, -0.025, 1.05),
            h_ut: Vector3::new(20.0, -35.0, 12.0),
        }
    }
    pub fn raw(&self, m: Vector3<f64>) -> Vector3<f64> {
        self.d * m + self.h_ut
    }
}

/// A car-park calibration drive.
#[derive(Debug, Clone, Copy)]
pub struct Circles {
    /// Full turns.
    pub turns: f64,
    /// Speed, m/s, and circle radius, m (the centripetal acceleration is v²/r).
    pub speed_mps: f64,
    pub radius_m: f64,
    /// Largest body tilt in roll and in pitch, degrees (a sum of two slow sinusoids).
    pub tilt_deg: f64,
    /// A constant floor slope, percent, rising towards `slope_dir_deg` (0 for none).
    pub slope_pct: f64,
    pub slope_dir_deg: f64,
    pub rate_hz: f64,
    pub mag_noise_ut: f64,
    pub acc_noise_mps2: f64,
    pub seed: u64,
}

impl Default for Circles {
    fn default() -> Self {
        Circles {
            turns: 2.0,
            speed_mps: 4.0,
            radius_m: 12.0,
            tilt_deg: 4.0,
            slope_pct: 0.0,
            slope_dir_deg: 0.0,
            rate_hz: 20.0,
            mag_noise_ut: 0.15,
            acc_noise_mps2: 0.03,
            seed: 1,
        }
    }
}

/// One sample of the drive.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub t_s: f64,
    pub yaw_deg: f64,
    pub roll_deg: f64,
    pub pitch_deg: f64,
    /// Raw magnetometer, µT (with noise).
    pub mag_ut: [f64; 3],
    /// Accelerometer (specific force), m/s², body frame.
    pub acc_mps2: [f64; 3],
}

impl Circles {
    pub fn samples(&self, place: &Place, iron: &Iron) -> Vec<Sample> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let phase = Normal::new(0.0, 2.0).expect("normal");
        let ph: Vec<f64> = (0..4).map(|_| phase.sample(&mut rng)).collect();
        let nm = Normal::new(0.0, self.mag_noise_ut).expect("normal");
        let na = Normal::new(0.0, self.acc_noise_mps2).expect("normal");
        let omega = self.speed_mps / self.radius_m;
        let dur = self.turns * 2.0 * std::f64::consts::PI / omega;
        let n = (dur * self.rate_hz) as usize;
        let b = place.b_mag_ned();
        let tau = 2.0 * std::f64::consts::PI;
        (0..n)
            .map(|i| {
                let t = i as f64 / self.rate_hz;
                let yaw_deg = (omega * t).to_degrees();
                let a = self.tilt_deg;
                let mut roll =
                    a * (0.6 * (tau * t / 7.3 + ph[0]).sin() + 0.4 * (tau * t / 2.9 + ph[1]).sin());
                let mut pitch =
                    a * (0.6 * (tau * t / 5.1 + ph[2]).sin() + 0.4 * (tau * t / 3.7 + ph[3]).sin());
                // a sloped floor: nose up when heading up the slope, right side down when
                // the slope rises to the left
                let g = (self.slope_pct / 100.0).atan().to_degrees();
                let rel = (yaw_deg - self.slope_dir_deg).to_radians();
                pitch += g * rel.cos();
                roll += g * rel.sin();
                let r = body_from_ned(yaw_deg, roll, pitch);
                let m = r * b;
                let raw = iron.raw(m);
                let f = r * Vector3::new(0.0, 0.0, -G_MPS2)
                    + Vector3::new(0.0, self.speed_mps * omega, 0.0);
                Sample {
                    t_s: t,
                    yaw_deg,
                    roll_deg: roll,
                    pitch_deg: pitch,
                    mag_ut: [
                        raw[0] + nm.sample(&mut rng),
                        raw[1] + nm.sample(&mut rng),
                        raw[2] + nm.sample(&mut rng),
                    ],
                    acc_mps2: [
                        f[0] + na.sample(&mut rng),
                        f[1] + na.sample(&mut rng),
                        f[2] + na.sample(&mut rng),
                    ],
                }
            })
            .collect()
    }
}

/// The magnetometer readings of a drive.
pub fn mag(samples: &[Sample]) -> Vec<[f64; 3]> {
    samples.iter().map(|s| s.mag_ut).collect()
}

fn wrap180(d: f64) -> f64 {
    (d + 540.0).rem_euclid(360.0) - 180.0
}

/// Largest heading error of a correction over every whole-degree heading, at roll and
/// pitch of both signs (`±roll_deg`, `±pitch_deg`), noise-free readings, levelled with the
/// exact attitude.
pub fn worst_heading_error_deg(
    c: &IronCorrection,
    place: &Place,
    iron: &Iron,
    roll_deg: f64,
    pitch_deg: f64,
) -> f64 {
    let b = place.b_mag_ned();
    let mut worst: f64 = 0.0;
    for (sr, sp) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let (roll, pitch) = (sr * roll_deg, sp * pitch_deg);
        for k in 0..360 {
            let yaw = k as f64;
            let r = body_from_ned(yaw, roll, pitch);
            let raw = iron.raw(r * b);
            let m = c.apply([raw[0], raw[1], raw[2]]);
            // level: v_level = R_tiltᵀ · m, with R_tilt the body-from-heading-frame rotation
            let lv = body_from_ned(0.0, roll, pitch).transpose() * Vector3::from(m);
            let h = (-lv[1]).atan2(lv[0]).to_degrees();
            worst = worst.max(wrap180(h - yaw).abs());
        }
    }
    worst
}

/// The crate's own log format for a drive: `T,MAG,x,y,z` and `T,ACC,x,y,z`.
pub fn log_text(samples: &[Sample]) -> String {
    let mut s = String::from("# car-park circles with a few degrees of tilt\n");
    for x in samples {
        s.push_str(&format!(
            "{:.3},MAG,{:.4},{:.4},{:.4}\n{:.3},ACC,{:.4},{:.4},{:.4}\n",
            x.t_s,
            x.mag_ut[0],
            x.mag_ut[1],
            x.mag_ut[2],
            x.t_s,
            x.acc_mps2[0],
            x.acc_mps2[1],
            x.acc_mps2[2]
        ));
    }
    s
}
