//! Scenario engine (see docs/model.md, "Scenarios"): every start followed by every distinct
//! permutation of the command multiset H, Approach 1 (stay) against Approach 2 (standby), on
//! any transition-cost matrices `C` and standby-cost vectors `c0` (one pair per "cost set": a
//! UAV, the formation), exhaustively or by Monte Carlo.

mod columns;
mod costs;
mod enumerate;
mod plan;
mod problem;
mod sampling;
mod stats;

pub use columns::Kernel;
pub use costs::Costs;
pub use enumerate::{
    evaluate, evaluate_tasks, evaluate_tasks_with, plan, plan_tasks, scenario_rows, Task,
};
pub use plan::{fold_pieces, plan_pieces, run_piece, Mode, Piece, PIECE_SCENARIOS};
pub use problem::Problem;
pub use sampling::{check_transition, markov_monte_carlo, monte_carlo, Chain, Draws};
pub use stats::{HistSpec, Stats};
