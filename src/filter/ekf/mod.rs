//! The extended Kalman filter's maths: the state and its covariance, the time update, the
//! measurement models and the update they share (maths only: no gates chosen, no counters,
//! no decision whether to fuse; that is [`fusion`](super::fusion)'s). The model and its
//! Jacobians are in `docs/filter.md`.

pub mod chi2;
pub mod cross;
pub mod predict;
pub mod radius95;
pub mod reset;
pub mod state;
pub mod update;
pub mod update_gnss;
pub mod update_heading;
pub mod update_speed;
pub mod update_yaw;

#[cfg(test)]
mod tests;
