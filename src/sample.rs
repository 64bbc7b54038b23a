//! What every source produces: one sample on the common clock (no_std).
//!
//! Readers, live sources, the simulator and embedding apps all hand [`Record`]s to
//! [`DeadReckoner`](crate::DeadReckoner).

use crate::gnss::GnssFix;

/// A reference position and motion from the log (simulator ground truth). Never fused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Time, s.
    pub t_s: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// True heading, degrees, when known.
    pub heading_deg: Option<f64>,
    /// Speed, m/s, when known.
    pub speed_mps: Option<f64>,
}

/// One sample from a log, in the vehicle frame once a mounting has been applied
/// (sensor frame before). Times are seconds on the log's common clock.
#[derive(Debug, Clone, PartialEq)]
pub enum Record {
    /// A GNSS epoch.
    Fix(GnssFix),
    /// Magnetometer, µT.
    Mag {
        /// Time, s.
        t_s: f64,
        /// Field, µT, x y z.
        ut: [f64; 3],
    },
    /// Accelerometer, specific force, m/s².
    Acc {
        /// Time, s.
        t_s: f64,
        /// Specific force, m/s², x y z.
        mps2: [f64; 3],
    },
    /// Gyroscope, rad/s.
    Gyr {
        /// Time, s.
        t_s: f64,
        /// Rate, rad/s, x y z.
        rad_s: [f64; 3],
    },
    /// Vehicle speed along its forward axis, m/s, negative in reverse.
    Spd {
        /// Time, s.
        t_s: f64,
        /// Speed, m/s.
        mps: f64,
    },
    /// A heading from a heading sentence (HDG, HDM, HDT, THS).
    Heading {
        /// Time, s.
        t_s: f64,
        /// Heading, degrees.
        heading_deg: f64,
        /// Whether referred to true north (HDT, THS) or magnetic (HDG, HDM).
        is_true: bool,
    },
    /// Ground truth.
    Truth(Truth),
}

impl Record {
    /// The record's time, s.
    pub fn t_s(&self) -> f64 {
        match self {
            Record::Fix(f) => f.t_s,
            Record::Mag { t_s, .. }
            | Record::Acc { t_s, .. }
            | Record::Gyr { t_s, .. }
            | Record::Spd { t_s, .. }
            | Record::Heading { t_s, .. } => *t_s,
            Record::Truth(t) => t.t_s,
        }
    }
}

/// The stream a record belongs to (one per record kind).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stream {
    /// GNSS fixes.
    Fix = 0,
    /// Magnetometer.
    Mag,
    /// Accelerometer.
    Acc,
    /// Gyroscope.
    Gyr,
    /// Vehicle speed.
    Spd,
    /// Heading sentences.
    Heading,
    /// Ground truth.
    Truth,
}

impl Stream {
    /// How many streams there are.
    pub const COUNT: usize = 7;
}

impl Record {
    /// The record's stream.
    pub fn stream(&self) -> Stream {
        match self {
            Record::Fix(_) => Stream::Fix,
            Record::Mag { .. } => Stream::Mag,
            Record::Acc { .. } => Stream::Acc,
            Record::Gyr { .. } => Stream::Gyr,
            Record::Spd { .. } => Stream::Spd,
            Record::Heading { .. } => Stream::Heading,
            Record::Truth(_) => Stream::Truth,
        }
    }
}

/// A vehicle's sensors, as a configuration names them: `gnss`, `speed` (odometer, wheel or
/// CAN speed), `compass` (magnetometer and heading sentences), `accel`, `gyro`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sensor {
    /// GNSS fixes.
    Gnss,
    /// Vehicle speed.
    Speed,
    /// Magnetometer and heading sentences.
    Compass,
    /// Accelerometer.
    Accel,
    /// Gyroscope.
    Gyro,
}

impl Sensor {
    /// Every sensor, in the order of [`Sensors`]' names.
    pub const ALL: [Sensor; 5] = [
        Sensor::Gnss,
        Sensor::Speed,
        Sensor::Compass,
        Sensor::Accel,
        Sensor::Gyro,
    ];

    /// The name in a sensor list.
    pub fn as_str(self) -> &'static str {
        match self {
            Sensor::Gnss => "gnss",
            Sensor::Speed => "speed",
            Sensor::Compass => "compass",
            Sensor::Accel => "accel",
            Sensor::Gyro => "gyro",
        }
    }

    /// The sensor a stream's records come from; `None` for ground truth.
    pub fn of(stream: Stream) -> Option<Sensor> {
        Some(match stream {
            Stream::Fix => Sensor::Gnss,
            Stream::Spd => Sensor::Speed,
            Stream::Mag | Stream::Heading => Sensor::Compass,
            Stream::Acc => Sensor::Accel,
            Stream::Gyr => Sensor::Gyro,
            Stream::Truth => return None,
        })
    }
}

/// A set of sensors (`gnss,speed,compass`): which streams of a log a configuration keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Sensors(u8);

impl Sensors {
    /// Every sensor.
    pub const ALL: Sensors = Sensors(0b1_1111);

    /// No sensor.
    pub const fn none() -> Self {
        Sensors(0)
    }

    /// This set with `s` added.
    pub const fn with(self, s: Sensor) -> Self {
        Sensors(self.0 | 1 << s as u8)
    }

    /// Whether `s` is in the set.
    pub fn has(self, s: Sensor) -> bool {
        self.0 & (1 << s as u8) != 0
    }

    /// Whether a configuration with these sensors keeps `r` (ground truth is always kept).
    pub fn keeps(self, r: &Record) -> bool {
        Sensor::of(r.stream()).is_none_or(|s| self.has(s))
    }
}

impl Default for Sensors {
    fn default() -> Self {
        Self::ALL
    }
}

impl core::str::FromStr for Sensors {
    type Err = UnknownSensor;
    /// Parses a comma-separated list of [`Sensor`] names (blanks around names allowed).
    fn from_str(s: &str) -> Result<Self, UnknownSensor> {
        let mut set = Sensors::none();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let sensor = Sensor::ALL
                .into_iter()
                .find(|x| x.as_str().eq_ignore_ascii_case(name))
                .ok_or(UnknownSensor)?;
            set = set.with(sensor);
        }
        if set == Sensors::none() {
            return Err(UnknownSensor);
        }
        Ok(set)
    }
}

/// A sensor list naming a sensor not in [`Sensor::ALL`], or no sensor at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnknownSensor;

impl core::fmt::Display for UnknownSensor {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("want a comma-separated list of gnss, speed, compass, accel, gyro")
    }
}

impl core::fmt::Display for Sensors {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let mut first = true;
        for s in Sensor::ALL.into_iter().filter(|s| self.has(*s)) {
            if !first {
                f.write_str(",")?;
            }
            f.write_str(s.as_str())?;
            first = false;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_lists_parse_print_and_keep_their_streams() {
        let s: Sensors = "gnss, speed,COMPASS".parse().unwrap();
        assert_eq!(s.to_string(), "gnss,speed,compass");
        assert!(s.keeps(&Record::Spd { t_s: 0.0, mps: 1.0 }));
        assert!(s.keeps(&Record::Heading {
            t_s: 0.0,
            heading_deg: 1.0,
            is_true: true
        }));
        assert!(!s.keeps(&Record::Gyr {
            t_s: 0.0,
            rad_s: [0.0; 3]
        }));
        let truth = Truth {
            t_s: 0.0,
            lat_deg: 0.0,
            lon_deg: 0.0,
            heading_deg: None,
            speed_mps: None,
        };
        assert!(
            "gnss"
                .parse::<Sensors>()
                .unwrap()
                .keeps(&Record::Truth(truth))
        );
        assert!("gnss,lidar".parse::<Sensors>().is_err());
        assert!(" , ".parse::<Sensors>().is_err());
        assert_eq!(Sensors::ALL.to_string(), "gnss,speed,compass,accel,gyro");
        assert_eq!(Sensors::default(), Sensors::ALL);
    }
}
