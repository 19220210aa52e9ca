//! The Rust core's tests of its public API: each file of tests/ is a module here, and this
//! file a module of the library's own test binary (rust/src/lib.rs, under cfg(test)). The
//! files stay where they are, with their proptest regression files; they use the crate as
//! `sdfast::...`. One test binary keeps `cargo test --release` to one build of the crate.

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
#[path = "plan_map.rs"]
mod plan_map;
#[path = "realism.rs"]
mod realism;
#[path = "scenario.rs"]
mod scenario;
#[path = "standby.rs"]
mod standby;
#[path = "turn.rs"]
mod turn;
