//! Dead-reckoning navigators: the fusion filter and the baselines it is measured against.
//!
//! Every navigator takes the same [`Input`]s one at a time and reports an [`Estimate`].
//! A batch replay is an iterator over the same calls, not a second algorithm.

pub(crate) mod agreement;
pub(crate) mod baseline;
pub(crate) mod ekf;
pub(crate) mod estimate;
pub(crate) mod fusion;
pub(crate) mod input;
pub(crate) mod methods;
pub(crate) mod settings;
#[cfg(feature = "std")]
pub(crate) mod smoother;

pub use ekf::cross::SmoothingEpoch;
pub use ekf::state::{Matrix as StateCovariance, State, Vector as StateVector};
pub use estimate::{Counters, Estimate, Mode, SourceCounters};
pub use fusion::{Fusion, Learned, ResetEvent, ResetReason};
pub use input::{AccelObs, HeadingObs, Input};
pub use methods::METHODS;
pub use methods::{AnyNavigator, Method};
pub use settings::{DisturbedHeading, FusionSettings, SettingsError};
#[cfg(feature = "std")]
pub use smoother::{DEFAULT_MAX_EPOCHS, Smoothed, Smoother};

/// What became of one input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// Fused into the state.
    Accepted,
    /// Rejected; the state is unchanged.
    Rejected(Rejection),
    /// Not used by this navigator (for example a yaw rate given to `hold`); not an error.
    Ignored,
}

/// Why an input was rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rejection {
    /// The innovation failed the chi-square gate: normalised innovation squared.
    Gate {
        /// NIS of the innovation.
        nis: f64,
    },
    /// A non-finite or out-of-range value.
    Invalid,
    /// Time at or before the filter's time (older than it can use).
    Stale,
    /// Older than the reorder window of a [`DeadReckoner`](crate::DeadReckoner): it can no
    /// longer be fused at its own time.
    Late,
    /// Dropped before the navigator by the record-to-input conversion (counted there).
    Dropped(crate::pipeline::Dropped),
    /// Not a GNSS position (receiver dead reckoning, no fix).
    NotGnss,
    /// Implausible motion implied between fixes.
    ImplausibleMotion,
    /// A compass reading flagged as disturbed or undefined.
    Flagged,
    /// Below the speed threshold for a course or heading-bias update.
    TooSlow,
    /// Held back until a second, consistent fix confirms it (initialisation, reacquisition
    /// after an outage).
    Holdoff,
    /// From a stream that disagrees with GNSS beyond its modelled errors over a window, and
    /// is ignored until it agrees again (counted in [`SourceCounters::demoted`]).
    Demoted,
    /// The update was numerically unusable (singular innovation covariance, or a result that
    /// is not finite and positive definite); the state is unchanged.
    Numerical,
}

/// A navigator: the fusion filter or a baseline.
pub trait Navigator {
    /// The method name used on the command line (`fusion`, `hold`, `cv`, `paper`).
    fn name(&self) -> &'static str;
    /// Takes one input. Inputs must come in non-decreasing time; older ones are rejected.
    fn push(&mut self, input: &Input) -> Outcome;
    /// The estimate predicted to `t_s` (≥ the last input's time) without changing the state;
    /// `None` before initialisation and beyond the dead-reckoning horizon (`t_s` more than
    /// the navigator's `dr_horizon_s` after the last input). Its cost is bounded whatever
    /// the gap, and once it is `None` at some `t_s` it stays `None` for every later one
    /// until the next input, so a caller sampling a grid may skip to that input.
    fn estimate(&self, t_s: f64) -> Option<Estimate>;
    /// Counters of accepted and rejected inputs per source.
    fn counters(&self) -> Counters;
    /// What the navigator has learned about its sensors; `None` for navigators that learn
    /// nothing, and before initialisation.
    fn learned(&self) -> Option<Learned> {
        None
    }
}
