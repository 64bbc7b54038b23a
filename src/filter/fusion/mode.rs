//! The navigator's mode from its state (policy only).

use crate::filter::Mode;
use crate::filter::settings::FusionSettings;

/// `gnss` while fixes are accepted, `dr` once none has been for `gnss_timeout_s`, and
/// `degraded` whenever the 95 % radius exceeds `degraded_radius95_m`.
pub(crate) fn mode(since_fix_s: f64, radius95_m: f64, s: &FusionSettings) -> Mode {
    if radius95_m.is_nan() || radius95_m > s.degraded_radius95_m {
        Mode::Degraded
    } else if since_fix_s <= s.gnss_timeout_s {
        Mode::Gnss
    } else {
        Mode::Dr
    }
}
