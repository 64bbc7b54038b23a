//! The navigators by name, as the command line and the drift benchmark choose them (std).

extern crate std;

use super::Navigator;
use super::baseline::{ConstantVelocity, Hold, PaperDr};
use super::{Fusion, FusionSettings};
use std::boxed::Box;

/// The method names, in the order the benchmark reports them.
pub const METHODS: [&str; 4] = ["fusion", "paper", "cv", "hold"];

/// A fresh navigator for a method name (`fusion`, `paper`, `cv`, `hold`); `None` for an
/// unknown name. `fusion` uses the given settings.
pub fn navigator(name: &str, fusion: &FusionSettings) -> Option<Box<dyn Navigator>> {
    Some(match name {
        "fusion" => Box::new(Fusion::new(*fusion).ok()?),
        "paper" => Box::new(PaperDr::new()),
        "cv" => Box::new(ConstantVelocity::new()),
        "hold" => Box::new(Hold::new()),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_builds_and_reports_it() {
        for m in METHODS {
            let n = navigator(m, &FusionSettings::default()).expect(m);
            assert_eq!(n.name(), m);
        }
        assert!(navigator("kalman", &FusionSettings::default()).is_none());
    }
}
