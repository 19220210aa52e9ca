//! sdfast core: pure-Rust numerics for two-stage UAV formation reconfiguration.
pub mod kinematics;
pub mod median;
pub mod motion;
pub mod scenario;
pub mod standby;

#[cfg(feature = "python")]
mod python;
