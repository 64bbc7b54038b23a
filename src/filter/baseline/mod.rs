//! The baselines the fusion filter is measured against, taking the same
//! [`Input`](super::Input)s, one file each, their shared part in `base.rs`:
//!
//! - [`Hold`] (`hold`): the last accepted fix, as if the vehicle had stopped.
//! - [`ConstantVelocity`] (`cv`): from the last fix, straight on at its GNSS speed and course.
//! - [`PaperDr`] (`paper`): AN-203's plain dead reckoning — from the last fix,
//!   `position += speed × (sin ψ, cos ψ) × dt` with the compass heading ψ and the odometer
//!   speed as they come, nothing learned (no speed scale, no heading bias, no gating).
//!
//! None of them gates a fix: every valid GNSS position is taken as it is. Each reports an
//! [`Estimate`](super::Estimate) whose `radius95_m` grows with what the method cannot know:
//!
//! - `hold`: `r95 = 2.45·σ_fix + S`, with `S` the distance driven since the fix from the
//!   speed inputs: the vehicle cannot be farther than the path it drove, so this bounds the
//!   error. Without speed inputs `S` is extrapolated from the fix's speed, plus `½·a·τ²`
//!   for an acceleration up to `hold_accel_mps2` since then.
//! - `cv`: `r95 = 2.45·√(σ_fix² + σ_a² + σ_c²)` with along-track `σ_a = ½·a_σ·τ²` (unknown
//!   acceleration `a_σ`) and cross-track `σ_c = v·τ·√(σ_ψ0² + q_ψ·τ)` (the course wanders as a
//!   random walk of density `q_ψ` once the road bends); capped by the path bound
//!   `2.45·σ_fix + v·τ + S` when the distance `S` is known.
//! - `paper`: `r95 = 2.45·√(σ_fix² + S²·(σ_ψ² + σ_k²))`: a residual compass error `σ_ψ`
//!   (deviation left after calibration, tilt under acceleration) and an odometer scale error
//!   `σ_k`, both systematic, so the error grows in proportion to the distance `S`.
//!
//! `2.45 = √χ²₂(0.95)`. The constants are in [`BaselineConfig`]. The baselines never allocate
//! and build without `std`.

mod base;
mod cv;
mod hold;
mod paper;
#[cfg(test)]
mod test_drive;

pub(crate) use cv::ConstantVelocity;
pub(crate) use hold::Hold;
pub(crate) use paper::PaperDr;

/// `√χ²₂(0.95)`: the 95 % radius of a circular Gaussian in units of its per-axis sigma.
pub(crate) const K95: f64 = 2.447_746_830_680_816;

/// The assumptions behind the baselines' uncertainty, and their mode thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineConfig {
    /// Per-axis sigma assumed for a fix that reports none, m.
    pub default_fix_sigma_m: f64,
    /// Mode turns from `gnss` to `dr` this long after the last accepted fix, s.
    pub dr_after_s: f64,
    /// Mode turns `degraded` once `radius95_m` exceeds this, m.
    pub degraded_radius95_m: f64,
    /// Longest time a speed or heading is held when inputs stop coming, s.
    pub max_hold_s: f64,
    /// `hold` without speed inputs: the largest sustained acceleration allowed for, m/s².
    pub hold_accel_mps2: f64,
    /// `cv`: sigma of the unknown sustained acceleration, m/s².
    pub cv_accel_sigma_mps2: f64,
    /// `cv`: course random-walk density, rad²/s (how fast roads bend away from a line).
    pub cv_course_walk_rad2_per_s: f64,
    /// `cv`: course sigma at the fix, degrees.
    pub cv_course_sigma_deg: f64,
    /// `paper`: residual systematic compass error, degrees.
    pub paper_heading_sigma_deg: f64,
    /// `paper`: odometer scale error, as a fraction.
    pub paper_speed_scale_sigma: f64,
    /// Dead-reckoning horizon: `estimate(t)` returns `None` when `t` is more than this past
    /// the last input, s (as [`FusionSettings::dr_horizon_s`](super::FusionSettings)).
    pub dr_horizon_s: f64,
}

impl Default for BaselineConfig {
    fn default() -> Self {
        Self {
            default_fix_sigma_m: 5.0,
            dr_after_s: 2.5,
            degraded_radius95_m: 150.0,
            max_hold_s: 2.0,
            hold_accel_mps2: 0.5,
            cv_accel_sigma_mps2: 0.4,
            cv_course_walk_rad2_per_s: 0.003,
            cv_course_sigma_deg: 2.0,
            paper_heading_sigma_deg: 3.0,
            paper_speed_scale_sigma: 0.03,
            dr_horizon_s: 600.0,
        }
    }
}
