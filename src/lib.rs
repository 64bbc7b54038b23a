#![cfg_attr(not(feature = "std"), no_std)]
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod angle;
pub mod calibration;
pub mod compass;
pub mod filter;
pub mod geodesy;
pub mod gnss;
pub mod math;
pub mod nmea_out;
pub mod pipeline;
pub mod sample;
pub mod units;

pub use pipeline::DeadReckoner;

#[cfg(feature = "std")]
pub mod drift;
#[cfg(all(feature = "std", unix))]
pub mod live;
#[cfg(feature = "std")]
pub mod log;
#[cfg(feature = "std")]
pub mod replay;
#[cfg(feature = "std")]
pub mod sim;
#[cfg(feature = "std")]
pub mod smoothing;

/// The crate's conventions: frames, signs, units and time. Every type that depends on one
/// links here.
#[doc = include_str!("../docs/conventions.md")]
pub mod conventions {}
