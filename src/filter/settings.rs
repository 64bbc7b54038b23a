//! The fusion filter's settings: every tuning constant, with its unit in its name and a
//! documented default, validated once by [`Fusion::new`](crate::filter::Fusion::new).
//!
//! Process-noise entries are the square roots of white-noise power spectral densities, so a
//! random walk driven by `x_rw_..._per_sqrt_s` grows by that many units over one second
//! (one sigma) and by `√t` times as much over `t` seconds.

/// What to do with a compass reading flagged [`magnetic_disturbance`](crate::compass::CompassFlags::magnetic_disturbance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DisturbedHeading {
    /// Reject it (`Rejection::Flagged`).
    Skip,
    /// Fuse it with its sigma multiplied by this factor (> 1).
    Inflate(f64),
}

/// Settings of [`Fusion`](crate::filter::Fusion). `FusionSettings::default()` suits a car
/// with a 1–10 Hz GNSS receiver, a wheel or CAN speed and a MEMS yaw gyro or a compass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionSettings {
    // --- process noise ---------------------------------------------------------------
    /// Longitudinal acceleration noise driving the speed state, m/s² per √Hz. Default 1.0.
    pub accel_sigma_mps2: f64,
    /// Yaw acceleration noise driving the turn-rate state while a yaw-rate gyro reports (the
    /// state must follow the gyro into and out of turns), rad/s² per √Hz. Default 1.0.
    pub yaw_accel_sigma_rad_s2: f64,
    /// The same without a gyro: the turn rate then comes from course or compass changes and is
    /// carried through outages, rad/s² per √Hz. Default 0.3.
    pub yaw_accel_sigma_no_gyro_rad_s2: f64,
    /// Heading random walk without a gyro, so that the heading can follow the start of a turn
    /// faster than the steady turn-rate state does, degrees per √s. Default 1.0.
    pub heading_rw_no_gyro_deg_per_sqrt_s: f64,
    /// Unmodelled position motion (side slip, lane changes the model misses), m per √s.
    /// Default 0.05.
    pub position_rw_m_per_sqrt_s: f64,
    /// Random walk of the speed scale factor, 1 per √s. Default 1e-5.
    pub speed_scale_rw_per_sqrt_s: f64,
    /// Random walk of the heading bias, degrees per √s. Default 0.003.
    pub heading_bias_rw_deg_per_sqrt_s: f64,
    /// Random walk of the compass deviation coefficients (B, C, D, E), degrees per √s.
    /// Default 0.0005.
    pub deviation_rw_deg_per_sqrt_s: f64,
    /// Random walk of the gyro bias, rad/s per √s (the simulator's
    /// `GyroConfig::bias_walk_rad_s_per_sqrt_s` is in the same unit).
    /// Default 0.002 °/s per √s (consumer MEMS).
    pub gyro_bias_rw_rad_s_per_sqrt_s: f64,
    /// Random walk of the gyro scale error, 1 per √s. Default 1e-6.
    pub gyro_scale_rw_per_sqrt_s: f64,

    // --- initial uncertainty ---------------------------------------------------------
    /// Initial speed-scale sigma, 1. Default 0.05 (5 %).
    pub init_speed_scale_sigma: f64,
    /// Heading-bias sigma after its circular-mean initialisation, degrees. Default 5.
    pub init_heading_bias_sigma_deg: f64,
    /// Initial sigma of each compass deviation coefficient, degrees. Default 2.
    pub init_deviation_sigma_deg: f64,
    /// Initial gyro-bias sigma, rad/s. Default 0.5 °/s.
    pub init_gyro_bias_sigma_rad_s: f64,
    /// Initial gyro-scale-error sigma, 1. Default 0.02.
    pub init_gyro_scale_sigma: f64,
    /// Known heading bias (true heading − compass heading: mounting yaw plus declination for a
    /// magnetic compass), degrees. `None` (default): learned from course over ground.
    pub heading_bias_init_deg: Option<f64>,
    /// Course/compass pairs (taken in steady, straight driving) whose circular mean starts the
    /// heading bias. Default 10.
    pub heading_bias_init_pairs: u32,

    // --- measurement noise -----------------------------------------------------------
    /// Vehicle-speed noise, m/s (1 sigma per sample). Default 0.1.
    pub speed_sigma_mps: f64,
    /// Yaw-rate noise, rad/s (1 sigma per sample). Default 0.3 °/s.
    pub yaw_rate_sigma_rad_s: f64,
    /// Smallest compass sigma used, degrees (the compass's own sigma is used when larger).
    /// Default 1.0.
    pub heading_sigma_floor_deg: f64,
    /// Compass error correlation time, s: readings closer than this share their error, so
    /// each is weighted as if they came this far apart. Default 10 (deviation, tilt under
    /// acceleration and passing traffic change slowly).
    pub heading_correlation_s: f64,
    /// The same without a gyro, s. Default 2: the compass is then the only heading source
    /// through turns, and weighting it as if a reading came every 10 s made the filter's
    /// heading sigma, and its radius, some nine times the error (`docs/filter.md`).
    pub heading_correlation_no_gyro_s: f64,
    /// Sigma multiplier for compass readings flagged `tilt_unreliable`. Default 2.
    pub tilt_unreliable_sigma_factor: f64,
    /// Extra compass sigma per m/s² of horizontal acceleration (longitudinal from the speed,
    /// lateral `v·ω`): an accelerometer that reads the vehicle's acceleration as tilt turns it
    /// into heading error, degrees per m/s². Default 8.
    pub heading_sigma_per_accel_deg_per_mps2: f64,
    /// Handling of compass readings flagged `magnetic_disturbance`. Default `Skip`.
    pub disturbed_heading: DisturbedHeading,
    /// GNSS position sigma per axis when the fix gives neither sigma nor HDOP, m. Default 5.
    pub gnss_sigma_default_m: f64,
    /// User equivalent range error multiplying HDOP when the fix gives HDOP but no sigma, m.
    /// Default 3.
    pub gnss_uere_m: f64,
    /// Smallest GNSS position sigma used, m. Default 0.5.
    pub gnss_sigma_floor_m: f64,
    /// GNSS position error correlation time, s (as for the compass): receiver position errors
    /// wander over tens of seconds, so a run of fixes is not averaged below their own sigma.
    /// Gating still uses each fix's own sigma. Default 30.
    pub gnss_correlation_s: f64,
    /// GNSS speed-over-ground noise, m/s. Default 0.2.
    pub gnss_speed_sigma_mps: f64,
    /// GNSS position latency: a fix stamped `t` describes the position at `t − latency`, s.
    /// Applied to position and course. Default 0 (time stamps are the receiver's epoch times);
    /// set the delivery delay (consumer receivers: 0.1–0.2 s) when the logger stamps fixes
    /// on arrival and it is known, e.g. the simulator's `gnss.latency_s`.
    pub gnss_latency_s: f64,
    /// Uncertainty of that latency, s: fixes are weighted and gated with the along-track
    /// error it causes (speed × this). Default 0.1.
    pub gnss_latency_sigma_s: f64,

    // --- policy ------------------------------------------------------------------------
    /// Probability of the chi-square innovation gate (per measurement). Default 0.9999.
    pub gate_probability: f64,
    /// Course over ground is used, and speed counts as moving, from this speed on, m/s.
    /// Default 2.0.
    pub course_min_speed_mps: f64,
    /// Below this speed the vehicle is taken as stopped: heading held, turn rate zero, m/s.
    /// Default 0.15.
    pub stop_speed_mps: f64,
    /// Fastest plausible vehicle speed, m/s, for the implausible-motion test. Default 90.
    pub max_speed_mps: f64,
    /// Persistent GNSS disagreement for this long ends in a logged position reset, s.
    /// Default 8.
    pub reset_after_s: f64,
    /// No accepted fix for this long means dead reckoning, s. Default 2.5.
    pub gnss_timeout_s: f64,
    /// A 95 % radius beyond this means `degraded`, m. Default 50.
    pub degraded_radius95_m: f64,
    /// Longest single prediction step; longer gaps are subdivided, s. Default 0.2.
    pub max_predict_step_s: f64,
    /// Dead-reckoning horizon: `estimate(t)` returns `None` when `t` is more than this past
    /// the last input (no speed, yaw rate, heading or fix for that long: the position is not
    /// known any more, and a replay writes no rows until the next input), s. Default 600,
    /// well beyond the outages the drift benchmark measures (up to 120 s).
    pub dr_horizon_s: f64,
    /// An input up to this much older than the filter's time is taken as current, s.
    /// Default 0.02.
    pub reorder_tolerance_s: f64,
    /// Speed and yaw-rate samples are collected for up to this long and fused as one mean
    /// per stream (`motion_batch`), s; a GNSS fix or a compass
    /// heading fuses them earlier. 0 fuses every sample at once. Default 0.1 (a 100 Hz bus
    /// costs one update per 10 samples, with the same information and no lag).
    pub motion_window_s: f64,

    // --- demotion (`fusion/demotion.rs`): a stream that disagrees with GNSS --------------
    /// A compass whose difference from the GNSS course has a circular spread beyond this
    /// over its last 16 pairs (at least 1 s apart, driving straight at 5 m/s or more) is
    /// demoted: its headings are ignored until the spread has stayed below half of it for
    /// 16 fresh pairs, deg. A constant difference (the heading bias) does not count; a compass
    /// is fused only once its first 16 pairs have been judged. Default 45; `inf` never
    /// demotes (and fuses the compass from the start).
    pub demote_heading_spread_deg: f64,
    /// A wheel speed whose RMS difference from the GNSS speed, after the best scale,
    /// exceeds this fraction of the speed over its last 16 pairs (or whose scale is outside
    /// 0.5–2) is demoted until the difference has stayed below half of it for 16 fresh
    /// pairs. Default 0.2; `inf` never demotes.
    pub demote_speed_rel_rms: f64,
    /// A gyro whose mean rate between fixes (1–3 s apart at 5 m/s or more) differs from the
    /// GNSS course rate, after the best bias and scale, by an RMS beyond this over its last
    /// 16 pairs (or whose scale is outside 0.5–1.5 while the vehicle turns) is demoted until
    /// the difference has stayed below half of it, with turns, for 16 fresh pairs, rad/s.
    /// Default 0.1; `inf` never demotes.
    pub demote_yaw_rate_rms_rad_s: f64,
}

impl Default for FusionSettings {
    fn default() -> Self {
        Self {
            accel_sigma_mps2: 1.0,
            yaw_accel_sigma_rad_s2: 1.0,
            yaw_accel_sigma_no_gyro_rad_s2: 0.3,
            heading_rw_no_gyro_deg_per_sqrt_s: 1.0,
            position_rw_m_per_sqrt_s: 0.05,
            speed_scale_rw_per_sqrt_s: 1e-5,
            heading_bias_rw_deg_per_sqrt_s: 0.003,
            deviation_rw_deg_per_sqrt_s: 0.0005,
            gyro_bias_rw_rad_s_per_sqrt_s: 0.002f64.to_radians(),
            gyro_scale_rw_per_sqrt_s: 1e-6,
            init_speed_scale_sigma: 0.05,
            init_heading_bias_sigma_deg: 5.0,
            init_deviation_sigma_deg: 2.0,
            init_gyro_bias_sigma_rad_s: 0.5f64.to_radians(),
            init_gyro_scale_sigma: 0.02,
            heading_bias_init_deg: None,
            heading_bias_init_pairs: 10,
            speed_sigma_mps: 0.1,
            yaw_rate_sigma_rad_s: 0.3f64.to_radians(),
            heading_sigma_floor_deg: 1.0,
            heading_correlation_s: 10.0,
            heading_correlation_no_gyro_s: 2.0,
            tilt_unreliable_sigma_factor: 2.0,
            heading_sigma_per_accel_deg_per_mps2: 8.0,
            disturbed_heading: DisturbedHeading::Skip,
            gnss_sigma_default_m: 5.0,
            gnss_uere_m: 3.0,
            gnss_sigma_floor_m: 0.5,
            gnss_correlation_s: 30.0,
            gnss_speed_sigma_mps: 0.2,
            gnss_latency_s: 0.0,
            gnss_latency_sigma_s: 0.1,
            gate_probability: 0.9999,
            course_min_speed_mps: 2.0,
            stop_speed_mps: 0.15,
            max_speed_mps: 90.0,
            reset_after_s: 8.0,
            gnss_timeout_s: 2.5,
            degraded_radius95_m: 50.0,
            max_predict_step_s: 0.2,
            dr_horizon_s: 600.0,
            reorder_tolerance_s: 0.02,
            motion_window_s: 0.1,
            demote_heading_spread_deg: 45.0,
            demote_speed_rel_rms: 0.2,
            demote_yaw_rate_rms_rad_s: 0.1,
        }
    }
}

/// A setting out of its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettingsError {
    /// The field's name.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What it must be.
    pub requirement: &'static str,
}

impl core::fmt::Display for SettingsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "fusion setting {} = {} must be {}",
            self.field, self.value, self.requirement
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for SettingsError {}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    requirement: &'static str,
) -> Result<(), SettingsError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SettingsError {
            field,
            value,
            requirement,
        })
    }
}

impl FusionSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field out of range, with its value and what it must be.
    pub fn validate(&self) -> Result<(), SettingsError> {
        const NN: &str = "finite and >= 0";
        const POS: &str = "finite and > 0";
        let s = self;
        let nonneg: [(&'static str, f64); 16] = [
            ("gnss_latency_sigma_s", s.gnss_latency_sigma_s),
            (
                "heading_rw_no_gyro_deg_per_sqrt_s",
                s.heading_rw_no_gyro_deg_per_sqrt_s,
            ),
            (
                "heading_sigma_per_accel_deg_per_mps2",
                s.heading_sigma_per_accel_deg_per_mps2,
            ),
            ("position_rw_m_per_sqrt_s", s.position_rw_m_per_sqrt_s),
            ("speed_scale_rw_per_sqrt_s", s.speed_scale_rw_per_sqrt_s),
            (
                "heading_bias_rw_deg_per_sqrt_s",
                s.heading_bias_rw_deg_per_sqrt_s,
            ),
            ("deviation_rw_deg_per_sqrt_s", s.deviation_rw_deg_per_sqrt_s),
            (
                "gyro_bias_rw_rad_s_per_sqrt_s",
                s.gyro_bias_rw_rad_s_per_sqrt_s,
            ),
            ("gyro_scale_rw_per_sqrt_s", s.gyro_scale_rw_per_sqrt_s),
            ("init_deviation_sigma_deg", s.init_deviation_sigma_deg),
            ("heading_correlation_s", s.heading_correlation_s),
            (
                "heading_correlation_no_gyro_s",
                s.heading_correlation_no_gyro_s,
            ),
            ("gnss_correlation_s", s.gnss_correlation_s),
            ("gnss_latency_s", s.gnss_latency_s),
            ("reorder_tolerance_s", s.reorder_tolerance_s),
            ("motion_window_s", s.motion_window_s),
        ];
        for (f, v) in nonneg {
            check(f, v, v >= 0.0, NN)?;
        }
        let positive: [(&'static str, f64); 23] = [
            (
                "yaw_accel_sigma_no_gyro_rad_s2",
                s.yaw_accel_sigma_no_gyro_rad_s2,
            ),
            ("accel_sigma_mps2", s.accel_sigma_mps2),
            ("yaw_accel_sigma_rad_s2", s.yaw_accel_sigma_rad_s2),
            ("init_speed_scale_sigma", s.init_speed_scale_sigma),
            ("init_heading_bias_sigma_deg", s.init_heading_bias_sigma_deg),
            ("init_gyro_bias_sigma_rad_s", s.init_gyro_bias_sigma_rad_s),
            ("init_gyro_scale_sigma", s.init_gyro_scale_sigma),
            ("speed_sigma_mps", s.speed_sigma_mps),
            ("yaw_rate_sigma_rad_s", s.yaw_rate_sigma_rad_s),
            ("heading_sigma_floor_deg", s.heading_sigma_floor_deg),
            ("gnss_sigma_default_m", s.gnss_sigma_default_m),
            ("gnss_uere_m", s.gnss_uere_m),
            ("gnss_sigma_floor_m", s.gnss_sigma_floor_m),
            ("gnss_speed_sigma_mps", s.gnss_speed_sigma_mps),
            ("course_min_speed_mps", s.course_min_speed_mps),
            ("stop_speed_mps", s.stop_speed_mps),
            ("max_speed_mps", s.max_speed_mps),
            ("reset_after_s", s.reset_after_s),
            ("gnss_timeout_s", s.gnss_timeout_s),
            ("degraded_radius95_m", s.degraded_radius95_m),
            ("max_predict_step_s", s.max_predict_step_s),
            ("dr_horizon_s", s.dr_horizon_s),
            (
                "tilt_unreliable_sigma_factor",
                s.tilt_unreliable_sigma_factor,
            ),
        ];
        for (f, v) in positive {
            check(f, v, v > 0.0, POS)?;
        }
        for (f, v) in [
            ("demote_heading_spread_deg", s.demote_heading_spread_deg),
            ("demote_speed_rel_rms", s.demote_speed_rel_rms),
            ("demote_yaw_rate_rms_rad_s", s.demote_yaw_rate_rms_rad_s),
        ] {
            // `inf` turns the test off.
            let finite_or_off = if v == f64::INFINITY { 1.0 } else { v };
            check(f, finite_or_off, v > 0.0, "> 0 (inf: never)")?;
        }
        check(
            "gate_probability",
            s.gate_probability,
            s.gate_probability > 0.5 && s.gate_probability < 1.0 - 1e-12,
            "in (0.5, 1)",
        )?;
        check(
            "tilt_unreliable_sigma_factor",
            s.tilt_unreliable_sigma_factor,
            s.tilt_unreliable_sigma_factor >= 1.0,
            ">= 1",
        )?;
        check(
            "stop_speed_mps",
            s.stop_speed_mps,
            s.stop_speed_mps < s.course_min_speed_mps,
            "below course_min_speed_mps",
        )?;
        check(
            "gnss_latency_s",
            s.gnss_latency_s,
            s.gnss_latency_s <= 2.0,
            "<= 2",
        )?;
        check(
            "max_predict_step_s",
            s.max_predict_step_s,
            s.max_predict_step_s <= 5.0,
            "<= 5",
        )?;
        check(
            "motion_window_s",
            s.motion_window_s,
            s.motion_window_s <= 1.0,
            "<= 1",
        )?;
        check(
            "init_speed_scale_sigma",
            s.init_speed_scale_sigma,
            s.init_speed_scale_sigma < 0.5,
            "< 0.5",
        )?;
        if let Some(b) = s.heading_bias_init_deg {
            check("heading_bias_init_deg", b, true, "finite")?;
        }
        if s.heading_bias_init_pairs == 0 || s.heading_bias_init_pairs > 1000 {
            return Err(SettingsError {
                field: "heading_bias_init_pairs",
                value: s.heading_bias_init_pairs as f64,
                requirement: "in 1..=1000",
            });
        }
        if let DisturbedHeading::Inflate(k) = s.disturbed_heading {
            check("disturbed_heading", k, k >= 1.0, "Inflate(factor >= 1)")?;
        }
        Ok(())
    }
}
