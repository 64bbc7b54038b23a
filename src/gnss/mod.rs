//! GNSS fixes as the rest of the crate sees them.

pub(crate) mod fix;

pub use fix::{FixKind, GnssFix, PLAUSIBLE_ALT_M, PLAUSIBLE_GEOID_SEP_M};
