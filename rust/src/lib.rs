//! sdfast core: pure-Rust numerics for two-stage UAV formation reconfiguration.
// Checks such as `!(x > 0.0)` are meant to reject NaN too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
pub mod assign;
pub mod avoid;
pub mod collision;
pub mod density;
pub mod energy;
pub mod error;
pub mod flight;
// The thesis' straight-line and turn-aware models, under the names they have always had.
pub use flight::straight as motion;
pub use flight::turn;
pub mod kinematics;
pub mod median;
pub mod parallel;
pub mod scenario;
pub mod standby;

#[cfg(feature = "python")]
mod python;
