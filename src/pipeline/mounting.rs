//! Sensor-to-vehicle mounting: the type ([`Mounting`]) and its estimation from the data
//! ([`MountEstimator`]), no_std and allocation-free.
//!
//! # The mounting
//! One rotation `m` for the sensor package (`v_body = m · v_sensor`, body x forward, y right,
//! z down, `docs/conventions.md`), and a sign for the accelerometer and one for the gyro:
//! some logs (a processed phone file, a logger that writes gravity instead of specific
//! force) carry an accelerometer or a gyro whose axes are the negative of the others'. The
//! magnetometer takes the rotation alone.
//!
//! # Estimation (online, from GNSS intervals)
//! Between two GNSS fixes that carry speed (and, when moving, course), the estimator averages
//! the accelerometer and gyro samples of the interval and pairs them with what GNSS says the
//! vehicle did over it:
//! - **down** from gravity: the mean specific force over intervals where the speed and the
//!   course hardly change (still or steady), `down = −f̄/|f̄|`;
//! - **forward** from the regression of the accelerometer on the speed change `dv/dt` (its
//!   horizontal part: the direction the sensor feels the car accelerate);
//! - **right** from the regression on the centripetal term `v·ψ̇` (ψ̇ the GNSS course rate).
//!   Forward × right must be down; when it is up, the accelerometer reads the negative of the
//!   specific force (accelerometer sign −1);
//! - **the gyro's sign** from the regression of the gyro on the course rate: its component
//!   along down must be positive (yaw rate positive turning right); when it is negative, the
//!   gyro's sign convention disagrees with the accelerometer's frame (gyro sign −1).
//!
//! The mounting is settled once gravity has [`MountSettings::min_gravity_intervals`] steady
//! intervals, the forward direction is known to [`MountSettings::forward_sigma_deg`], and the
//! gyro's sign is clear ([`MountSettings::sign_t`] standard errors). The accelerometer's own
//! handedness needs turns at speed; without them after [`MountSettings::handedness_wait_s`] of
//! moving it is taken as specific force. A mounting within [`MountSettings::snap_deg`] of an
//! axis remap is snapped to it (a body-frame log gives exactly the identity). Once settled it
//! is fixed: the estimator keeps its sums but the pipeline does not change the mounting again.
//!
//! Fixes without speed, or without course when moving, give no interval; a log without GNSS
//! speed never settles.

use crate::math::sqrt;
use core::fmt;

type M3 = [[f64; 3]; 3];

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: &[f64; 3]) -> f64 {
    sqrt(dot(a, a))
}
fn scale(a: &[f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add_to(acc: &mut [f64; 3], v: &[f64; 3]) {
    acc[0] += v[0];
    acc[1] += v[1];
    acc[2] += v[2];
}
fn unit(a: &[f64; 3]) -> Option<[f64; 3]> {
    let n = norm(a);
    (n.is_finite() && n > 1e-12).then(|| scale(a, 1.0 / n))
}
fn mul(a: &M3, b: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    r
}
fn rot_x(a: f64) -> M3 {
    let (s, c) = crate::math::sin_cos(a);
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}
fn rot_y(a: f64) -> M3 {
    let (s, c) = crate::math::sin_cos(a);
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}
fn rot_z(a: f64) -> M3 {
    let (s, c) = crate::math::sin_cos(a);
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// The determinant of a 3×3 matrix.
pub(crate) fn det(m: &M3) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// A sensor-to-body mounting: a rotation, and the signs of the accelerometer and the gyro.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mounting {
    m: M3,
    acc_sign: f64,
    gyr_sign: f64,
}

impl Default for Mounting {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Mounting {
    /// No rotation, no sign change.
    pub const IDENTITY: Mounting = Mounting {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        acc_sign: 1.0,
        gyr_sign: 1.0,
    };

    /// From a rotation matrix (rows are body axes in the sensor frame); `None` unless it is a
    /// proper rotation (orthonormal to 1e-6, determinant +1).
    pub fn from_matrix(m: M3) -> Option<Self> {
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 1.0 } else { 0.0 };
                let got = dot(&m[i], &m[j]);
                if (got - want).abs().is_nan() || (got - want).abs() >= 1e-6 {
                    return None;
                }
            }
        }
        (det(&m) > 0.0).then_some(Self {
            m,
            acc_sign: 1.0,
            gyr_sign: 1.0,
        })
    }

    /// From the sensor's roll, pitch and yaw in the body frame (aerospace z-y-x:
    /// `v_body = Rz(yaw)·Ry(pitch)·Rx(roll)·v_sensor`); `None` for a non-finite angle.
    ///
    /// # Units
    /// Degrees.
    pub fn from_rpy_deg(roll_deg: f64, pitch_deg: f64, yaw_deg: f64) -> Option<Self> {
        if !(roll_deg.is_finite() && pitch_deg.is_finite() && yaw_deg.is_finite()) {
            return None;
        }
        let m = mul(
            &mul(&rot_z(yaw_deg.to_radians()), &rot_y(pitch_deg.to_radians())),
            &rot_x(roll_deg.to_radians()),
        );
        Some(Self {
            m,
            acc_sign: 1.0,
            gyr_sign: 1.0,
        })
    }

    /// The same rotation with the accelerometer's and the gyro's signs (each ±1; anything
    /// negative is −1).
    pub fn with_signs(mut self, acc_negated: bool, gyr_negated: bool) -> Self {
        self.acc_sign = if acc_negated { -1.0 } else { 1.0 };
        self.gyr_sign = if gyr_negated { -1.0 } else { 1.0 };
        self
    }

    /// The rotation matrix, rows are body axes.
    pub fn matrix(&self) -> M3 {
        self.m
    }

    /// Whether the accelerometer reads the negative of the specific force.
    pub fn acc_negated(&self) -> bool {
        self.acc_sign < 0.0
    }

    /// Whether the gyro's sign is the negative of the accelerometer frame's.
    pub fn gyr_negated(&self) -> bool {
        self.gyr_sign < 0.0
    }

    /// Whether this is the identity.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// Rotates a sensor-frame vector into the body frame (the magnetometer's mapping).
    pub fn apply(&self, v: [f64; 3]) -> [f64; 3] {
        let m = &self.m;
        [dot(&m[0], &v), dot(&m[1], &v), dot(&m[2], &v)]
    }

    /// An accelerometer sample into the body frame.
    pub fn apply_acc(&self, v: [f64; 3]) -> [f64; 3] {
        scale(&self.apply(v), self.acc_sign)
    }

    /// A gyro sample into the body frame.
    pub fn apply_gyr(&self, v: [f64; 3]) -> [f64; 3] {
        scale(&self.apply(v), self.gyr_sign)
    }

    /// A magnetometer sample into the body frame.
    pub fn apply_mag(&self, v: [f64; 3]) -> [f64; 3] {
        self.apply(v)
    }

    /// `self` after `first`: the mounting that takes raw samples through `first`, then `self`.
    pub fn after(&self, first: &Mounting) -> Mounting {
        Mounting {
            m: mul(&self.m, &first.m),
            acc_sign: self.acc_sign * first.acc_sign,
            gyr_sign: self.gyr_sign * first.gyr_sign,
        }
    }

    /// The angle between the two rotations, degrees (signs not compared).
    pub fn angle_to_deg(&self, other: &Mounting) -> f64 {
        // trace(A·Bᵀ) = 1 + 2 cos θ.
        let mut tr = 0.0;
        for i in 0..3 {
            tr += dot(&self.m[i], &other.m[i]);
        }
        let c = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0);
        crate::math::atan2(sqrt(1.0 - c * c), c).to_degrees()
    }

    /// A given mounting more than this from the one the data settle on contradicts them,
    /// degrees (`replay` and `drift` warn).
    pub const CONTRADICTION_DEG: f64 = 15.0;

    /// Whether `other` says the same, within `tol_deg` and with the same signs.
    pub fn agrees_with(&self, other: &Mounting, tol_deg: f64) -> bool {
        self.acc_sign == other.acc_sign
            && self.gyr_sign == other.gyr_sign
            && self.angle_to_deg(other) <= tol_deg
    }

    /// The nearest axis remap when every body axis is within `tol_deg` of a signed sensor
    /// axis, else `self`.
    pub fn snapped(&self, tol_deg: f64) -> Mounting {
        let cos_tol = crate::math::cos(tol_deg.to_radians());
        let mut m = [[0.0; 3]; 3];
        for (i, row) in self.m.iter().enumerate() {
            let (k, v) = row.iter().enumerate().fold((0, 0.0_f64), |b, (k, v)| {
                if v.abs() > b.1.abs() { (k, *v) } else { b }
            });
            if v.abs() < cos_tol {
                return *self;
            }
            m[i][k] = v.signum();
        }
        match Mounting::from_matrix(m) {
            Some(r) => Mounting { m: r.m, ..*self },
            None => *self,
        }
    }

    /// Roll, pitch and yaw of the rotation, degrees (the inverse of
    /// [`from_rpy_deg`](Self::from_rpy_deg)).
    pub fn rpy_deg(&self) -> [f64; 3] {
        let m = &self.m;
        let pitch = crate::math::asin((-m[2][0]).clamp(-1.0, 1.0));
        let roll = crate::math::atan2(m[2][1], m[2][2]);
        let yaw = crate::math::atan2(m[1][0], m[0][0]);
        [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()]
    }

    fn axis_remap(&self) -> Option<[(f64, usize); 3]> {
        let mut out = [(0.0, 0); 3];
        for (o, row) in out.iter_mut().zip(&self.m) {
            let k = row.iter().position(|v| v.abs() == 1.0)?;
            if row.iter().filter(|v| **v != 0.0).count() != 1 {
                return None;
            }
            *o = (row[k], k);
        }
        Some(out)
    }
}

/// `identity`, an axis remap (`x=-z,y=-x,z=y`) or `rpy=ROLL,PITCH,YAW` (degrees, one
/// decimal), then `;acc=-` and `;gyr=-` for negated sensors: the syntax of `--mount`.
impl fmt::Display for Mounting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let rot = Mounting {
            acc_sign: 1.0,
            gyr_sign: 1.0,
            ..*self
        };
        if rot.is_identity() {
            f.write_str("identity")?;
        } else if let Some(axes) = self.axis_remap() {
            for (i, (s, k)) in axes.iter().enumerate() {
                let sep = if i > 0 { "," } else { "" };
                let sign = if *s < 0.0 { "-" } else { "" };
                write!(f, "{sep}{}={sign}{}", AXES[i], AXES[*k])?;
            }
        } else {
            let [r, p, y] = self.rpy_deg();
            write!(f, "rpy={r:.1},{p:.1},{y:.1}")?;
        }
        if self.acc_negated() {
            f.write_str(";acc=-")?;
        }
        if self.gyr_negated() {
            f.write_str(";gyr=-")?;
        }
        Ok(())
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// How the pipeline mounts MAG, ACC and GYR samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum MountMode {
    /// Estimated from the data ([`MountEstimator`]): samples pass unchanged while they look
    /// like a body frame (or no accelerometer has been seen: a log without one is taken as
    /// mounted); otherwise gyro samples take the provisional level mounting once down and the
    /// gyro's sign are known, and magnetometer samples wait (counted `awaiting_mount`) until
    /// the mounting is settled. The default.
    #[default]
    Auto,
    /// This mounting, always; the estimator still runs, and
    /// [`Pipeline::mount_contradiction`](super::Pipeline::mount_contradiction) says when the
    /// data disagree.
    Fixed(Mounting),
}

// ------------------------------------------------------------------------- estimation

/// Settings of the [`MountEstimator`]. Units in the names; defaults documented.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountSettings {
    /// An interval counts as steady (for gravity) when `|dv/dt|` is below this, m/s².
    /// Default 0.15.
    pub steady_accel_mps2: f64,
    /// ... and the course rate below this (or the vehicle is still), rad/s. Default 0.02.
    pub steady_turn_rad_s: f64,
    /// Course rates are taken only above this speed (GNSS course is noise when slow), m/s.
    /// Default 3.
    pub min_speed_mps: f64,
    /// Fix intervals longer than this are not paired, s. Default 2.
    pub max_interval_s: f64,
    /// Steady intervals before gravity is trusted. Default 10.
    pub min_gravity_intervals: u32,
    /// The forward direction's standard error must be below this, degrees. Default 3.
    pub forward_sigma_deg: f64,
    /// A sign is decided at this many standard errors. Default 5.
    pub sign_t: f64,
    /// Without a decided accelerometer handedness after this long moving, it is taken as
    /// specific force, s. Default 600.
    pub handedness_wait_s: f64,
    /// A mounting within this of an axis remap is snapped to it, degrees. Default 10.
    pub snap_deg: f64,
    /// While nothing is settled, data whose mean specific force is within this of the body
    /// frame's up (−z) is taken as already in the body frame, degrees. Default 20.
    pub identity_tolerance_deg: f64,
}

impl Default for MountSettings {
    fn default() -> Self {
        Self {
            steady_accel_mps2: 0.15,
            steady_turn_rad_s: 0.02,
            min_speed_mps: 3.0,
            max_interval_s: 2.0,
            min_gravity_intervals: 10,
            forward_sigma_deg: 3.0,
            sign_t: 5.0,
            handedness_wait_s: 600.0,
            snap_deg: 10.0,
            identity_tolerance_deg: 20.0,
        }
    }
}

/// A simple regression of a 3-vector on a scalar, with intercept.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Reg {
    n: f64,
    su: f64,
    suu: f64,
    sa: [f64; 3],
    sau: [f64; 3],
    saa: f64,
}

impl Reg {
    fn push(&mut self, u: f64, a: &[f64; 3]) {
        self.n += 1.0;
        self.su += u;
        self.suu += u * u;
        add_to(&mut self.sa, a);
        add_to(&mut self.sau, &scale(a, u));
        self.saa += dot(a, a);
    }

    /// The slope vector and the standard error of each of its components.
    fn slope(&self) -> Option<([f64; 3], f64)> {
        if self.n < 5.0 {
            return None;
        }
        let uu = self.suu - self.su * self.su / self.n;
        if uu.is_nan() || uu <= 1e-9 {
            return None;
        }
        let c = [0, 1, 2].map(|k| (self.sau[k] - self.sa[k] * self.su / self.n) / uu);
        let aa = self.saa - dot(&self.sa, &self.sa) / self.n;
        let rss = (aa - dot(&c, &c) * uu).max(0.0);
        let se = sqrt(rss / (3.0 * (self.n - 2.0)) / uu);
        se.is_finite().then_some((c, se))
    }
}

/// Where the estimate stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MountState {
    /// No accelerometer sample yet.
    NoAccelerometer,
    /// Accelerometer samples, nothing decided yet.
    Learning,
    /// Down and the gyro's sign are known, forward not yet: `provisional` turns gyro z into
    /// the yaw rate; its forward axis is arbitrary.
    Level {
        /// Down from gravity, the gyro's sign from the course rate, forward arbitrary.
        provisional: Mounting,
    },
    /// Everything decided.
    Settled(Mounting),
}

/// The online mounting estimator: records in (sensor frame, time order), a [`MountState`] out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountEstimator {
    s: MountSettings,
    acc_all: [f64; 3],
    acc_all_n: f64,
    acc_sum: [f64; 3],
    acc_n: f64,
    gyr_sum: [f64; 3],
    gyr_n: f64,
    /// The previous fix: time, speed, course (radians, when valid).
    prev: Option<(f64, f64, Option<f64>)>,
    gravity: [f64; 3],
    gravity_n: u32,
    long: Reg,
    lat: Reg,
    gyr: Reg,
    moving_s: f64,
    settled: Option<Mounting>,
}

impl MountEstimator {
    /// An estimator with these settings.
    pub fn new(s: MountSettings) -> Self {
        Self {
            s,
            acc_all: [0.0; 3],
            acc_all_n: 0.0,
            acc_sum: [0.0; 3],
            acc_n: 0.0,
            gyr_sum: [0.0; 3],
            gyr_n: 0.0,
            prev: None,
            gravity: [0.0; 3],
            gravity_n: 0,
            long: Reg::default(),
            lat: Reg::default(),
            gyr: Reg::default(),
            moving_s: 0.0,
            settled: None,
        }
    }

    /// An accelerometer sample, m/s², sensor frame.
    pub fn push_acc(&mut self, v: &[f64; 3]) {
        if !v.iter().all(|x| x.is_finite()) {
            return;
        }
        add_to(&mut self.acc_all, v);
        add_to(&mut self.acc_sum, v);
        self.acc_all_n += 1.0;
        self.acc_n += 1.0;
    }

    /// A gyro sample, rad/s, sensor frame.
    pub fn push_gyr(&mut self, v: &[f64; 3]) {
        if !v.iter().all(|x| x.is_finite()) {
            return;
        }
        add_to(&mut self.gyr_sum, v);
        self.gyr_n += 1.0;
    }

    /// A GNSS fix's time, speed (m/s) and course (degrees, when known): closes the interval
    /// since the previous fix.
    pub fn push_fix(&mut self, t_s: f64, speed_mps: Option<f64>, course_deg: Option<f64>) {
        let Some(v) = speed_mps.filter(|v| v.is_finite() && *v >= 0.0) else {
            return;
        };
        if !t_s.is_finite() {
            return;
        }
        let course = course_deg
            .filter(|c| c.is_finite() && v >= self.s.min_speed_mps)
            .map(f64::to_radians);
        if let Some((t0, v0, c0)) = self.prev {
            let dt = t_s - t0;
            if dt > 1e-3 && dt <= self.s.max_interval_s {
                self.interval(dt, v0, v, c0, course);
            }
        }
        self.prev = Some((t_s, v, course));
        self.acc_sum = [0.0; 3];
        self.acc_n = 0.0;
        self.gyr_sum = [0.0; 3];
        self.gyr_n = 0.0;
    }

    fn interval(&mut self, dt: f64, v0: f64, v1: f64, c0: Option<f64>, c1: Option<f64>) {
        let u_long = (v1 - v0) / dt;
        let turn = match (c0, c1) {
            (Some(a), Some(b)) => Some(crate::angle::wrap_rad_pi(b - a) / dt),
            _ => None,
        };
        if self.acc_n > 0.0 {
            let a = scale(&self.acc_sum, 1.0 / self.acc_n);
            let still = v0 < 0.3 && v1 < 0.3;
            let straight = turn.is_some_and(|w| w.abs() < self.s.steady_turn_rad_s);
            if u_long.abs() < self.s.steady_accel_mps2 && (still || straight) {
                add_to(&mut self.gravity, &a);
                self.gravity_n = self.gravity_n.saturating_add(1);
            }
            if !still {
                self.long.push(u_long, &a);
            }
            if let Some(w) = turn {
                self.lat.push(0.5 * (v0 + v1) * w, &a);
            }
        }
        if let Some(w) = turn {
            self.moving_s += dt;
            if self.gyr_n > 0.0 {
                let g = scale(&self.gyr_sum, 1.0 / self.gyr_n);
                self.gyr.push(w, &g);
            }
        }
        if self.settled.is_none() {
            if let MountState::Settled(m) = self.solve() {
                self.settled = Some(m);
            }
        }
    }

    /// Any record: accelerometer, gyro and GNSS position fixes are taken, the rest ignored.
    pub fn push_record(&mut self, r: &crate::sample::Record) {
        use crate::sample::Record;
        match r {
            Record::Acc { mps2, .. } => self.push_acc(mps2),
            Record::Gyr { rad_s, .. } => self.push_gyr(rad_s),
            Record::Fix(f) if f.kind.is_gnss_position() => {
                self.push_fix(f.t_s, f.speed_mps, f.course_deg);
            }
            _ => {}
        }
    }

    /// Whether any accelerometer sample came.
    pub fn has_accelerometer(&self) -> bool {
        self.acc_all_n > 0.0
    }

    /// Whether the data so far look like a body frame (nothing settled yet): the mean specific
    /// force within [`MountSettings::identity_tolerance_deg`] of up (−z), and no evidence that
    /// the gyro's yaw sign is reversed.
    pub fn looks_like_body_frame(&self) -> bool {
        if self.acc_all_n <= 0.0 {
            return true;
        }
        let Some(up) = unit(&self.acc_all) else {
            return false;
        };
        let cos_tol = crate::math::cos(self.s.identity_tolerance_deg.to_radians());
        if -up[2] < cos_tol {
            return false;
        }
        match self.gyr.slope() {
            Some((c, se)) => c[2] > -self.s.sign_t * se,
            None => true,
        }
    }

    /// The first mounting that settled, once it has.
    pub fn settled(&self) -> Option<Mounting> {
        self.settled
    }

    /// Where the estimate stands now (from every sum so far; [`settled`](Self::settled)
    /// keeps the first that settled).
    pub fn state(&self) -> MountState {
        if let Some(m) = self.settled {
            return MountState::Settled(m);
        }
        self.solve()
    }

    fn solve(&self) -> MountState {
        if self.acc_all_n <= 0.0 {
            return MountState::NoAccelerometer;
        }
        if self.gravity_n < self.s.min_gravity_intervals {
            return MountState::Learning;
        }
        let g = scale(&self.gravity, 1.0 / f64::from(self.gravity_n));
        let Some(down_f) = unit(&scale(&g, -1.0)) else {
            return MountState::Learning;
        };
        // The gyro's yaw sign against the down of the specific-force reading.
        let Some((cw, sew)) = self.gyr.slope() else {
            return MountState::Learning;
        };
        let yaw = dot(&cw, &down_f);
        if yaw.abs() < self.s.sign_t * sew {
            return MountState::Learning;
        }
        let rel_gyr_negated = yaw < 0.0;
        let provisional = level_mounting(&down_f).with_signs(false, rel_gyr_negated);
        let (Some((cl, sel)), Some((ct, set))) = (self.long.slope(), self.lat.slope()) else {
            return MountState::Level { provisional };
        };
        let h = sub(&cl, &scale(&down_f, dot(&cl, &down_f)));
        let n = norm(&h);
        if !(n > 0.3 && (sel / n).to_degrees() < self.s.forward_sigma_deg) {
            return MountState::Level { provisional };
        }
        let fwd_f = scale(&h, 1.0 / n);
        // Handedness: forward × right must be down for a specific-force reading.
        let hand = dot(&cross(&fwd_f, &ct), &down_f);
        let acc_negated = if hand.abs() >= self.s.sign_t * set {
            hand < 0.0
        } else if self.moving_s >= self.s.handedness_wait_s {
            false
        } else {
            return MountState::Level { provisional };
        };
        let s_a = if acc_negated { -1.0 } else { 1.0 };
        let down = scale(&down_f, s_a);
        let fwd = scale(&fwd_f, s_a);
        let right = cross(&down, &fwd);
        let m = Mounting {
            m: [fwd, right, down],
            acc_sign: s_a,
            // The gyro's yaw along the true down: yaw·s_a.
            gyr_sign: if rel_gyr_negated != acc_negated {
                -1.0
            } else {
                1.0
            },
        };
        MountState::Settled(m.snapped(self.s.snap_deg))
    }
}

/// A rotation whose z is `down`, its x the sensor axis most nearly horizontal made level.
fn level_mounting(down: &[f64; 3]) -> Mounting {
    let k = (0..3)
        .min_by(|a, b| down[*a].abs().total_cmp(&down[*b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let h = sub(&e, &scale(down, dot(&e, down)));
    let fwd = unit(&h).unwrap_or([1.0, 0.0, 0.0]);
    let right = cross(down, &fwd);
    Mounting {
        m: [fwd, right, *down],
        acc_sign: 1.0,
        gyr_sign: 1.0,
    }
    .snapped(10.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_round_trips_the_pixel_mounting() {
        let m = Mounting::from_matrix([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
            .unwrap()
            .with_signs(true, false);
        assert_eq!(format!("{m}"), "x=-z,y=-x,z=y;acc=-");
        assert_eq!(m.apply_acc([1.0, 2.0, 3.0]), [3.0, 1.0, -2.0]);
        assert_eq!(m.apply_gyr([1.0, 2.0, 3.0]), [-3.0, -1.0, 2.0]);
        assert_eq!(format!("{}", Mounting::IDENTITY), "identity");
        let r = Mounting::from_rpy_deg(3.0, -4.0, 30.0).unwrap();
        assert_eq!(format!("{r}"), "rpy=3.0,-4.0,30.0");
        assert_eq!(r.snapped(10.0), r);
        let near = Mounting::from_rpy_deg(2.0, 1.0, 89.0)
            .unwrap()
            .snapped(10.0);
        assert_eq!(format!("{near}"), "x=-y,y=x,z=z");
        assert!(
            Mounting::from_matrix([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]).is_none()
        );
    }

    #[test]
    fn nothing_settles_without_speed_or_accelerometer() {
        let mut e = MountEstimator::new(MountSettings::default());
        assert_eq!(e.state(), MountState::NoAccelerometer);
        assert!(e.looks_like_body_frame());
        for i in 0..100 {
            e.push_acc(&[0.0, 9.81, 0.0]);
            e.push_gyr(&[0.0, 0.0, 0.0]);
            e.push_fix(f64::from(i), None, None);
        }
        assert_eq!(e.state(), MountState::Learning);
        assert!(
            !e.looks_like_body_frame(),
            "gravity along y is not a body frame"
        );
    }
}
