//! Unit tests of the filter maths: Jacobians against central finite differences, the
//! structured covariance prediction against the plain `F P Fᵀ + Q`, and the update's
//! all-or-nothing behaviour.

mod jacobians;
mod numerics;
