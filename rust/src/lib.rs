//! sdfast core: pure-Rust numerics for two-stage UAV formation reconfiguration.
// Checks such as `!(x > 0.0)` are meant to reject NaN too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
pub mod assign;
pub mod collision;
pub mod density;
pub mod energy;
pub mod error;
pub mod flight;
pub mod kinematics;
pub mod median;
pub mod motion;
pub mod parallel;
pub mod scenario;
pub mod standby;
pub mod turn;

#[cfg(feature = "python")]
mod python;
