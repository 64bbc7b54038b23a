//! Vehicle dead reckoning after Honeywell's AN-203: a tilt-compensated, iron-corrected
//! magnetometer compass, the vehicle's speed, a gyro and GNSS fused into a position that
//! survives GNSS outages, with a 95 % radius that says how far to trust it.
//!
//! # The path from a sample to an estimate
//!
//! | step | type | what it does |
//! |---|---|---|
//! | read | [`Reader`] (std) | a log or a stream of bytes → [`Record`]s, every rejected line counted under a reason |
//! | head | [`Compass`] | magnetometer + accelerometer → a [`compass::Heading`] (AN-203 eqs. 3–7, declination) |
//! | fuse | [`DeadReckoner`] | records in arrival order → inputs → any [`Navigator`], [`Fusion`] by default |
//! | estimate | [`Estimate`] | position, heading, speed, their sigmas, `radius95_m`, the mode and the time since the last fix |
//! | replay | [`Replay`], [`smoothing::SmoothedReplay`] (std) | a whole log → estimates on a time grid, forward or smoothed |
//!
//! Everything but [`log`], [`replay`], [`smoothing`], [`sim`], [`drift`] and [`live`] builds
//! without `std` (`default-features = false`) and allocates nothing per input.
//!
//! # Quick start
//!
//! ```
//! use deadreckon::filter::{FusionSettings, Input};
//! use deadreckon::gnss::GnssFix;
//! use deadreckon::{Fusion, Navigator};
//!
//! let mut nav = Fusion::new(FusionSettings::default())?;
//! for i in 0..10 {
//!     let t_s = i as f64;
//!     nav.push(&Input::Speed { t_s, mps: 10.0 });
//!     let mut fix = GnssFix::new(t_s, 48.137 + 9e-5 * t_s, 11.575); // 10 m/s north
//!     fix.speed_mps = Some(10.0);
//!     fix.course_deg = Some(0.0);
//!     nav.push(&Input::Fix(fix));
//! }
//! // Eleven seconds after the last fix: dead reckoning, with a radius that has grown.
//! let est = nav.estimate(20.0).ok_or("not initialised")?;
//! assert!((est.since_fix_s - 11.0).abs() < 1e-9); // the last fix was at 9 s
//! println!("{} ±{:.0} m", est.mode.as_str(), est.radius95_m);
//! assert!(est.radius95_m > 1.0 && est.radius95_m < 500.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Modules
//!
//! [`compass`] and [`calibration`] are the paper's compass; [`filter`] holds the navigators
//! (the [`Fusion`] EKF and the `hold`, `cv` and `paper` baselines); [`pipeline`] turns records
//! into their inputs; [`gnss`], [`geodesy`] and [`angle`] are the shared types and maths;
//! [`nmea_out`] writes estimates as NMEA; [`log`] reads the formats; [`sim`] and [`drift`]
//! simulate drives and measure drift through outages; [`live`] runs between a receiver and an
//! application. The method: `docs/filter.md`; the conventions (frames, signs, units):
//! [`conventions`].
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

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

pub use compass::Compass;
pub use filter::{Estimate, Fusion, Navigator};
pub use pipeline::DeadReckoner;
pub use sample::Record;

#[cfg(feature = "std")]
pub use log::Reader;
#[cfg(feature = "std")]
pub use replay::Replay;

/// The README's examples, run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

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
