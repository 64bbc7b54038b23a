//! From records to estimates (no_std, no allocation per record).
//!
//! [`DeadReckoner`] is the one way from a [`Record`](crate::sample::Record) to an
//! [`Estimate`](crate::filter::Estimate): replay, the drift benchmark, the command line, the
//! examples and the tests all push records through it. Inside, in this order:
//! - `reorder`: records in arrival order are fused at their own time, within a bounded
//!   window (checkpoints of the whole state and a short ring of records to re-run);
//! - `mounting`: MAG, ACC and GYR samples into the body frame, with a mounting given or
//!   estimated from the data;
//! - `convert`: the compass chain, yaw rate, speed and fixes become navigator inputs
//!   (accelerometer pairing, World Magnetic Model refresh, `health` checks, online hard
//!   iron); without a speed sensor, the accelerometer's forward axis and `standstill`;
//! - a [`Navigator`](crate::filter::Navigator): the fusion filter or a baseline;
//! - `schedule`: estimates taken at fixed times (a grid, or a list), handed on once no
//!   record inside the window can change them.

pub(crate) mod convert;
pub(crate) mod dead_reckoner;
pub(crate) mod gravity;
pub(crate) mod heading_rate;
pub(crate) mod health;
pub(crate) mod mounting;
pub(crate) mod reorder;
pub(crate) mod schedule;
pub(crate) mod standstill;

pub use convert::{Dropped, Item, Pipeline, PipelineConfig, PipelineStats};
pub use dead_reckoner::{DeadReckoner, DeadReckonerError, DeadReckonerStats, OrderStats, Sample};
pub use gravity::GravityYaw;
pub use health::{HealthConfig, Status};
pub use mounting::{MountEstimator, MountMode, MountSettings, MountState, Mounting};
pub use schedule::{Grid, GridError, Never, Schedule, Times};
pub use standstill::StandstillDetector;
