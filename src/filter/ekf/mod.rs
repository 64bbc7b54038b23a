//! The extended Kalman filter's maths: the state and its covariance, the time update, the
//! measurement models and the update they share (maths only: no gates chosen, no counters,
//! no decision whether to fuse; that is [`fusion`](super::fusion)'s). The model and its
//! Jacobians are in `docs/filter.md`.

pub(crate) mod chi2;
pub(crate) mod cross;
pub(crate) mod predict;
pub(crate) mod radius95;
pub(crate) mod reset;
pub(crate) mod state;
pub(crate) mod update;
pub(crate) mod update_gnss;
pub(crate) mod update_heading;
pub(crate) mod update_speed;
pub(crate) mod update_yaw;

#[cfg(test)]
mod tests;
