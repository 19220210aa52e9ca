//! sdfast core: pure-Rust numerics for two-stage UAV formation reconfiguration.
pub mod median;
pub mod motion;
pub mod scenario;

#[cfg(feature = "python")]
mod python;
