//! The navigators by name, as the command line, the drift benchmark and the Python package
//! choose them: [`Method`] names one, [`AnyNavigator`] holds one (no_std, no allocation,
//! `Clone`, so that [`DeadReckoner`](crate::DeadReckoner) can keep checkpoints of it).

use super::baseline::{ConstantVelocity, Hold, PaperDr};
use super::{
    Counters, Estimate, Fusion, FusionSettings, Input, Learned, Navigator, Outcome, SettingsError,
};

/// A navigation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// The fusion EKF ([`Fusion`]).
    Fusion,
    /// AN-203's dead reckoning: speed × compass heading (`PaperDr`).
    Paper,
    /// Constant velocity from the last GNSS fix (`ConstantVelocity`).
    Cv,
    /// Hold the last fix (`Hold`).
    Hold,
}

/// The method names, in the order the benchmark reports them.
pub const METHODS: [&str; 4] = ["fusion", "paper", "cv", "hold"];

impl Method {
    /// Every method, in the order of [`METHODS`].
    pub const ALL: [Method; 4] = [Method::Fusion, Method::Paper, Method::Cv, Method::Hold];

    /// The name used on the command line and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Fusion => "fusion",
            Method::Paper => "paper",
            Method::Cv => "cv",
            Method::Hold => "hold",
        }
    }

    /// The method of a name in [`METHODS`]; `None` for any other.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.as_str() == name)
    }

    /// A fresh navigator of this method; `fusion` uses `settings`, the baselines their
    /// defaults.
    ///
    /// # Errors
    /// The fusion filter's first setting out of range.
    pub fn navigator(self, settings: &FusionSettings) -> Result<AnyNavigator, SettingsError> {
        Ok(match self {
            Method::Fusion => AnyNavigator::Fusion(Fusion::new(*settings)?),
            Method::Paper => AnyNavigator::Paper(PaperDr::new()),
            Method::Cv => AnyNavigator::Cv(ConstantVelocity::new()),
            Method::Hold => AnyNavigator::Hold(Hold::new()),
        })
    }
}

impl core::fmt::Display for Method {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One navigator of any [`Method`], dispatched statically. The variants differ in size on
/// purpose: boxing the filter would cost an allocation, which the no_std core has not got.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum AnyNavigator {
    /// The fusion EKF.
    Fusion(Fusion),
    /// AN-203's dead reckoning.
    Paper(PaperDr),
    /// Constant velocity.
    Cv(ConstantVelocity),
    /// Hold the last fix.
    Hold(Hold),
}

impl AnyNavigator {
    /// The method this navigator implements.
    pub fn method(&self) -> Method {
        match self {
            AnyNavigator::Fusion(_) => Method::Fusion,
            AnyNavigator::Paper(_) => Method::Paper,
            AnyNavigator::Cv(_) => Method::Cv,
            AnyNavigator::Hold(_) => Method::Hold,
        }
    }

    /// The fusion filter, when this is one (for its resets and state).
    pub fn as_fusion(&self) -> Option<&Fusion> {
        match self {
            AnyNavigator::Fusion(f) => Some(f),
            _ => None,
        }
    }
}

macro_rules! each {
    ($self:ident, $n:ident => $e:expr) => {
        match $self {
            AnyNavigator::Fusion($n) => $e,
            AnyNavigator::Paper($n) => $e,
            AnyNavigator::Cv($n) => $e,
            AnyNavigator::Hold($n) => $e,
        }
    };
}

impl Navigator for AnyNavigator {
    fn name(&self) -> &'static str {
        each!(self, n => n.name())
    }
    fn push(&mut self, input: &Input) -> Outcome {
        each!(self, n => n.push(input))
    }
    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        each!(self, n => n.estimate(t_s))
    }
    fn counters(&self) -> Counters {
        each!(self, n => n.counters())
    }
    fn learned(&self) -> Option<Learned> {
        each!(self, n => n.learned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_builds_and_reports_it() {
        for name in METHODS {
            let m = Method::from_name(name).expect(name);
            assert_eq!(m.as_str(), name);
            let n = m.navigator(&FusionSettings::default()).expect(name);
            assert_eq!(n.name(), name);
            assert_eq!(n.method(), m);
        }
        assert!(Method::from_name("kalman").is_none());
        let bad = FusionSettings {
            gnss_latency_s: f64::NAN,
            ..FusionSettings::default()
        };
        assert!(Method::Fusion.navigator(&bad).is_err());
        assert!(Method::Hold.navigator(&bad).is_ok());
    }
}
