//! What a navigator takes: each measurement with its own timestamp on the common clock.

use crate::compass::{CompassFlags, Heading};
use crate::gnss::GnssFix;

/// A heading measurement from the [`Compass`](crate::compass::Compass) (or a heading sentence).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingObs {
    /// Time, s, on the common clock.
    pub t_s: f64,
    /// The heading and its north. A magnetic heading leaves the declination to the filter's
    /// heading-bias state.
    pub heading: Heading,
    /// Standard deviation of the reading, degrees.
    pub sigma_deg: f64,
    /// The compass's quality flags.
    pub flags: CompassFlags,
}

/// An accelerometer sample in the vehicle frame (after the mounting), for the speed when no
/// speed sensor measures it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelObs {
    /// Time, s, on the common clock.
    pub t_s: f64,
    /// Specific force along the vehicle's forward axis, m/s²: the along-track acceleration,
    /// less gravity's share along the axis (a slope, a pitched mounting), plus the sensor's
    /// bias. The navigator learns the last two while GNSS measures the speed, and at stops.
    pub forward_mps2: f64,
    /// Whether the accelerometer (and the gyro, if any) say the vehicle stands still: their
    /// spread over the last second at the quietest seen (`pipeline::standstill`).
    pub still: bool,
}

/// One input to a [`Navigator`](crate::filter::Navigator).
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// Vehicle speed along its forward axis, m/s, negative in reverse.
    Speed {
        /// Time, s.
        t_s: f64,
        /// Speed, m/s.
        mps: f64,
    },
    /// Yaw rate about the vehicle's down axis (positive turning right, clockwise seen from above).
    YawRate {
        /// Time, s.
        t_s: f64,
        /// Rate, rad/s.
        rad_s: f64,
    },
    /// A compass heading.
    Heading(HeadingObs),
    /// A GNSS fix.
    Fix(GnssFix),
    /// An accelerometer sample along the vehicle's forward axis (the pipeline hands them on
    /// only while no speed sensor is heard).
    Accel(AccelObs),
}

impl Input {
    /// The input's time on the common clock, s.
    pub fn t_s(&self) -> f64 {
        match self {
            Input::Speed { t_s, .. } | Input::YawRate { t_s, .. } => *t_s,
            Input::Heading(h) => h.t_s,
            Input::Fix(f) => f.t_s,
            Input::Accel(a) => a.t_s,
        }
    }
}
