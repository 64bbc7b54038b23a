//! What every navigator reports: a position with its quality.

/// The heading sigma reported by a navigator without a heading estimate (the `hold`
/// baseline), degrees: the standard deviation of a heading uniform on the circle,
/// 360°/√12 = 103.92°, written to 0.1°.
pub(crate) const UNIFORM_HEADING_SIGMA_DEG: f64 = 103.9;

/// The navigator's mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// Not yet initialised: no position to report.
    Init,
    /// GNSS fixes are being accepted.
    Gnss,
    /// Dead reckoning through a GNSS outage.
    Dr,
    /// Dead reckoning whose uncertainty has grown beyond the configured limit.
    Degraded,
}

impl Mode {
    /// `init gnss dr degraded`, as the CLI prints it.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Init => "init",
            Mode::Gnss => "gnss",
            Mode::Dr => "dr",
            Mode::Degraded => "degraded",
        }
    }
}

/// Accepted and rejected measurements of one source. Counters saturate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SourceCounters {
    /// Measurements fused.
    pub accepted: u64,
    /// Measurements rejected (gate, invalid value, policy).
    pub rejected: u64,
    /// Of `rejected`: those ignored while the stream was demoted (it disagreed with GNSS
    /// beyond its modelled errors).
    pub demoted: u64,
    /// Times the stream was demoted.
    pub demotions: u64,
    /// Whether the stream is demoted after the latest input.
    pub demoted_now: bool,
}

/// Counters per measurement source.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// GNSS positions (and their speed/course).
    pub gnss: SourceCounters,
    /// Compass headings.
    pub heading: SourceCounters,
    /// Vehicle speed.
    pub speed: SourceCounters,
    /// Yaw rate.
    pub yaw_rate: SourceCounters,
    /// Accelerometer samples along the forward axis (the speed without a speed sensor);
    /// accepted: the ones a zero-velocity update (a stop) came from.
    pub accel: SourceCounters,
    /// Filter resets after persistent disagreement.
    pub resets: u64,
}

/// A navigator's estimate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Time, s, on the common clock.
    pub t_s: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// True heading of the vehicle's forward axis, degrees, `[0, 360)`.
    pub heading_deg: f64,
    /// Heading standard deviation, degrees (`UNIFORM_HEADING_SIGMA_DEG` from a navigator
    /// without a heading estimate).
    pub heading_sigma_deg: f64,
    /// Speed, m/s (negative in reverse).
    pub speed_mps: f64,
    /// East position standard deviation, m.
    pub sigma_e_m: f64,
    /// North position standard deviation, m.
    pub sigma_n_m: f64,
    /// Radius of the 95 % horizontal confidence circle, m.
    pub radius95_m: f64,
    /// Mode.
    pub mode: Mode,
    /// Time since the last accepted GNSS fix, s.
    pub since_fix_s: f64,
    /// Distance travelled since the last accepted GNSS fix, m.
    pub dist_since_fix_m: f64,
    /// Counters of accepted and rejected measurements per source.
    pub counters: Counters,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_heading_sigma_is_that_of_a_uniform_circle() {
        // Variance of U(0, 360°) is 360²/12.
        let sd = 360.0 / crate::math::sqrt(12.0);
        assert!((UNIFORM_HEADING_SIGMA_DEG - sd).abs() < 0.05, "{sd}");
    }
}
