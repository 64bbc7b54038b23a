//! The AN-203 compass and what goes past it.

pub mod flags;

pub use flags::CompassFlags;
