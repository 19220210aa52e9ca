//! The Rust core's integration tests as one test binary: each file of tests/ is a module
//! here (the files stay where they are, with their proptest regression files). One binary is
//! one link, which keeps `cargo test --release` to one optimized build of the tests.

#[path = "assign.rs"]
mod assign;
#[path = "avoid.rs"]
mod avoid;
#[path = "conic.rs"]
mod conic;
#[path = "flight.rs"]
mod flight;
#[path = "kinematics.rs"]
mod kinematics;
#[path = "median.rs"]
mod median;
#[path = "never_panic.rs"]
mod never_panic;
#[path = "realism.rs"]
mod realism;
#[path = "scenario.rs"]
mod scenario;
#[path = "standby.rs"]
mod standby;
#[path = "turn.rs"]
mod turn;
