//! Slot assignment (docs/model.md, "Slot assignment"): N interchangeable UAVs take the N slots
//! of a formation, UAV i slot `perm[i]`, with the switch times of the cost model.
//!
//! * Bottleneck: the least makespan `max_i c[i][perm[i]]` is the least of the matrix's own
//!   values `t` whose graph `{c <= t}` has a perfect matching, found by adding rows one at a
//!   time along minimax augmenting paths; among those assignments, the least sum (a min-sum
//!   solve on that graph).
//! * Sum: the least total time (shortest augmenting paths with potentials, O(N^3)); among
//!   the optimal assignments (the tight edges), the least makespan.
//! * CAPT: the least sum of squared leader-frame distances; ties broken the same way.
//!
//! An optimum is unique when the graph of its tight edges (zero reduced cost under the final
//! potentials) has no alternating cycle.

use crate::error::{Error, Result};
use crate::motion::Speeds;
use crate::parallel::Run;

mod solvers;
use solvers::{Bottleneck, MinSum};

/// What the assignment minimizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// The makespan, then the sum among makespan-optimal assignments.
    Bottleneck,
    /// The total time.
    Sum,
    /// The sum of squared leader-frame distances (Turpin, Michael and Kumar's CAPT).
    Capt,
}

impl Objective {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "bottleneck" => Ok(Objective::Bottleneck),
            "sum" => Ok(Objective::Sum),
            "capt" => Ok(Objective::Capt),
            _ => Err(Error::new(
                "objective",
                format!("expected one of bottleneck, sum, capt, got {name:?}"),
            )),
        }
    }
}

/// The assignments of a batch of problems of N UAVs, flat: problem k's UAV i takes slot
/// `perm[k * N + i]` in `times[k * N + i]` seconds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Assignments {
    pub perm: Vec<usize>,
    pub times: Vec<f64>,
    /// Each problem's makespan: its last UAV's arrival.
    pub makespan: Vec<f64>,
    pub total: Vec<f64>,
    /// Whether no other assignment has the same objective values.
    pub unique: Vec<bool>,
}

/// One assignment's makespan (its last UAV's arrival), total time and uniqueness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub makespan: f64,
    pub total: f64,
    /// Whether no other assignment has the same objective values.
    pub unique: bool,
}

impl Assignments {
    /// Room for `problems` assignments of `n` UAVs: `perm` and `times` sized, the rest empty.
    fn for_problems(problems: usize, n: usize) -> Self {
        Assignments {
            perm: vec![0; problems * n],
            times: vec![0.0; problems * n],
            makespan: Vec::with_capacity(problems),
            total: Vec::with_capacity(problems),
            unique: Vec::with_capacity(problems),
        }
    }

    fn push(&mut self, s: Summary) {
        self.makespan.push(s.makespan);
        self.total.push(s.total);
        self.unique.push(s.unique);
    }
}

const NONE: usize = usize::MAX;

/// `if condition { a } else { b }` without a branch (a conditional move): these solvers'
/// conditions are data-dependent, and a mispredicted branch costs more than both sides. Float
/// choices are written as `lesser`/`greater` and added infinities instead, since without
/// SSE4.1 a float select becomes a branch.
fn pick<T>(condition: bool, a: T, b: T) -> T {
    std::hint::select_unpredictable(condition, a, b)
}

/// A column's place in a search, as one integer: by `key` (a distance, clamped at 0 so that
/// the bits of the float order as its value), then a free column (no `owner`) before a taken
/// one. Comparing integers keeps the scan free of branches.
fn rank(key: f64, owner: usize) -> u64 {
    (greater(key, 0.0).to_bits() << 1) | (owner != NONE) as u64
}

/// The smaller of two numbers that are never NaN: one `minsd`, without `f64::min`'s NaN rules.
fn lesser(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The smallest of `values` (never NaN) and its first index, without branches.
fn argmin(values: impl Iterator<Item = f64>) -> (f64, usize) {
    let (mut low, mut at) = (f64::INFINITY, 0);
    for (j, v) in values.enumerate() {
        at = pick(v < low, j, at);
        low = lesser(low, v);
    }
    (low, at)
}

/// The larger of two numbers that are never NaN (see [`lesser`]).
fn greater(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// One problem's matrices and the solvers' buffers, reused across the problems of a batch.
#[derive(Default)]
struct Solver {
    /// Switch times, UAV i to slot j (row-major).
    cost: Vec<f64>,
    /// Squared leader-frame distances (CAPT only).
    squared: Vec<f64>,
    /// `cost` with the edges outside a solve's graph set to `INFINITY`.
    masked: Vec<f64>,
    /// Each pair's x offset and squared lateral distance, for `load`.
    dx: Vec<f64>,
    lateral2: Vec<f64>,
    min_sum: MinSum,
    bottleneck: Bottleneck,
}

impl Solver {
    /// The switch times (cost model) and, for CAPT, squared distances from every start to
    /// every target of one problem: `start`, `target` (n x d, row-major).
    fn load(&mut self, start: &[f64], target: &[f64], d: usize, speeds: &Speeds, squared: bool) {
        // Each pair's x offset and squared lateral distance first, then the times in one pass
        // that the compiler vectorizes.
        // Sized first and written in place: pushes would store each length back to memory.
        let m = (start.len() / d) * (target.len() / d);
        self.dx.resize(m, 0.0);
        self.lateral2.resize(m, 0.0);
        let pairs = start
            .chunks_exact(d)
            .flat_map(|a| target.chunks_exact(d).map(move |b| (a, b)));
        let out = self.dx.iter_mut().zip(self.lateral2.iter_mut());
        for ((dx, lateral2), (a, b)) in out.zip(pairs) {
            *dx = b[0] - a[0];
            let rest = a[1..].iter().zip(&b[1..]);
            *lateral2 = rest.map(|(p, q)| (q - p) * (q - p)).sum();
        }
        self.cost.resize(m, 0.0);
        speeds.switch_times_split(&self.dx, &self.lateral2, &mut self.cost);
        self.squared.clear();
        if squared {
            let pairs = self.dx.iter().zip(&self.lateral2);
            self.squared.extend(pairs.map(|(&x, &l)| x * x + l));
        }
    }

    /// Solve the loaded `n x n` problem: UAV i takes slot `perm[i]` in `times[i]` seconds.
    fn solve(
        &mut self,
        n: usize,
        objective: Objective,
        perm_out: &mut [usize],
        times_out: &mut [f64],
    ) -> Result<Summary> {
        let within = |m: &[f64]| m.iter().all(|&c| (0.0..f64::INFINITY).contains(&c));
        if !within(&self.cost) {
            let bad = self.cost.iter().find(|c| !(c.is_finite() && **c >= 0.0));
            return Err(Error::new(
                "target",
                format!(
                    "every switch time must be finite and >= 0, got {}",
                    bad.copied().unwrap_or(f64::NAN)
                ),
            ));
        }
        if objective == Objective::Capt && !within(&self.squared) {
            return Err(Error::new(
                "target",
                "squared distances beyond the float range",
            ));
        }
        let largest = |m: &[f64]| m.iter().fold(0.0f64, |a, &c| a.max(c));
        let inf = f64::INFINITY;
        let (perm, unique) = match objective {
            Objective::Sum | Objective::Capt => {
                let primary = if objective == Objective::Sum {
                    &self.cost
                } else {
                    &self.squared
                };
                let unique = self.min_sum.solve(n, primary, largest(primary));
                // Ties on the sum: the least makespan among the optimal assignments, so that
                // the formation's switch time of an assignment is well defined.
                self.masked.clear();
                self.masked
                    .extend(self.cost.iter().enumerate().map(|(k, &c)| {
                        if self.min_sum.tight.has(k / n, k % n) {
                            c
                        } else {
                            inf
                        }
                    }));
                self.bottleneck.solve(n, &self.masked);
                (&self.bottleneck.col_of, unique)
            }
            Objective::Bottleneck => {
                let t = self.bottleneck.solve(n, &self.cost);
                // Ties at the makespan: the least sum among the assignments under it.
                self.masked.clear();
                self.masked
                    .extend(self.cost.iter().map(|&c| if c <= t { c } else { inf }));
                let unique = self.min_sum.solve(n, &self.masked, largest(&self.cost));
                (&self.min_sum.col_of, unique)
            }
        };
        let (mut makespan, mut total) = (0.0f64, 0.0);
        for (i, ((&j, p), t)) in perm.iter().zip(perm_out).zip(times_out).enumerate() {
            let c = self.cost[i * n + j];
            (*p, *t) = (j, c);
            makespan = makespan.max(c);
            total += c;
        }
        Ok(Summary {
            makespan,
            total,
            unique,
        })
    }
}

/// The optimal assignment for an `n x n` time matrix `cost` (row-major: UAV i to slot j) and,
/// for CAPT, the matrix of squared distances `squared`.
pub fn assign_costs(
    n: usize,
    cost: &[f64],
    squared: &[f64],
    objective: Objective,
) -> Result<Assignments> {
    if n == 0 {
        return Err(Error::new("start", "at least one UAV is needed (N = 0)"));
    }
    if cost.len() != n * n || (objective == Objective::Capt && squared.len() != n * n) {
        return Err(Error::new("target", format!("expected {n} x {n} costs")));
    }
    let mut solver = Solver {
        cost: cost.to_vec(),
        squared: squared.to_vec(),
        ..Default::default()
    };
    let mut out = Assignments::for_problems(1, n);
    let summary = solver.solve(n, objective, &mut out.perm, &mut out.times)?;
    out.push(summary);
    Ok(out)
}

/// `start` and `target`: whole problems of `n` finite points in `d >= 1` dimensions each.
fn check_points(start: &[f64], target: &[f64], n: usize, d: usize) -> Result<()> {
    if n == 0 {
        return Err(Error::new("start", "at least one UAV is needed (N = 0)"));
    }
    if d == 0 {
        return Err(Error::new(
            "start",
            "points need at least one coordinate (D = 0)",
        ));
    }
    if start.len() != target.len() || !start.len().is_multiple_of(n * d) {
        return Err(Error::new(
            "target",
            "expected as many slots as UAVs, of the same dimension",
        ));
    }
    for (name, points) in [("start", start), ("target", target)] {
        if !points.iter().all(|v| v.is_finite()) {
            return Err(Error::new(name, "contains NaN or infinity"));
        }
    }
    Ok(())
}

/// One problem's assignment (`start`, `target`: `n x d`, row-major), timed by `speeds`: UAV i
/// takes slot `perm[i]` in `times[i]` seconds (`n` each). The small call of the batch's work,
/// on the calling thread and without allocating.
pub fn assign_one(
    start: &[f64],
    target: &[f64],
    (n, d): (usize, usize),
    speeds: &Speeds,
    objective: Objective,
    perm: &mut [usize],
    times: &mut [f64],
) -> Result<Summary> {
    check_points(start, target, n, d)?;
    if start.len() != n * d || perm.len() != n || times.len() != n {
        return Err(Error::new(
            "start",
            format!("expected one problem of {n} x {d}"),
        ));
    }
    with_solver(n, |solver| {
        solver.load(start, target, d, speeds, objective == Objective::Capt);
        solver.solve(n, objective, perm, times)
    })
}

/// Largest problem (N^2) whose solver buffers a thread keeps for its next call.
const KEPT: usize = 64 * 64;

/// `f` with this thread's solver: kept from call to call for small problems, since for one
/// 8 x 8 problem setting up the buffers would cost as much as solving it.
fn with_solver<T>(n: usize, f: impl FnOnce(&mut Solver) -> T) -> T {
    thread_local! {
        static SOLVER: std::cell::RefCell<Solver> = std::cell::RefCell::default();
    }
    if n * n > KEPT {
        return f(&mut Solver::default());
    }
    SOLVER.with(|s| match s.try_borrow_mut() {
        Ok(mut solver) => f(&mut solver),
        Err(_) => f(&mut Solver::default()), // a nested call on this thread
    })
}

/// Problems per chunk between calls of the progress callback.
const CHUNK: usize = 1 << 14;
/// Problems per task: one solver's buffers serve them all.
const TASK: usize = 256;

/// Assignments of a batch: `start` and `target` hold `batch` problems of `n` points in `d`
/// dimensions each (row-major), timed by `speeds` (the cost model's switch time).
pub fn assign_batch(
    start: &[f64],
    target: &[f64],
    (n, d): (usize, usize),
    speeds: &Speeds,
    objective: Objective,
    mut run: Run,
) -> Result<Assignments> {
    check_points(start, target, n, d)?;
    let size = n * d;
    let batch = start.len() / size;
    // Every problem's outputs written in place (allocated zeroed: the pages are touched by
    // the tasks that fill them, not copied from parts).
    let mut out = Assignments {
        perm: vec![0; batch * n],
        times: vec![0.0; batch * n],
        makespan: vec![0.0; batch],
        total: vec![0.0; batch],
        unique: vec![false; batch],
    };
    // Problems `first..` into their outputs, one solver for all of them.
    let task = |first: usize, part: Part| -> Result<()> {
        with_solver(n, |solver| {
            let slots = part
                .perm
                .chunks_exact_mut(n)
                .zip(part.times.chunks_exact_mut(n));
            let summaries = part
                .makespan
                .iter_mut()
                .zip(part.total.iter_mut())
                .zip(part.unique);
            for (k, ((p, t), ((makespan, total), unique))) in (first..).zip(slots.zip(summaries)) {
                let span = k * size..(k + 1) * size;
                solver.load(
                    &start[span.clone()],
                    &target[span],
                    d,
                    speeds,
                    objective == Objective::Capt,
                );
                let s = solver.solve(n, objective, p, t)?;
                (*makespan, *total, *unique) = (s.makespan, s.total, s.unique);
            }
            Ok(())
        })
    };
    let parallel = run.is_parallel();
    let mut first = 0;
    while first < batch {
        let last = (first + CHUNK).min(batch);
        let parts: Vec<(usize, Part)> = out
            .parts(first..last, n)
            .enumerate()
            .map(|(t, part)| (first + t * TASK, part))
            .collect();
        let done: Vec<Result<()>> = run.install(|| {
            if parallel {
                use rayon::prelude::*;
                parts
                    .into_par_iter()
                    .map(|(a, part)| task(a, part))
                    .collect()
            } else {
                parts.into_iter().map(|(a, part)| task(a, part)).collect()
            }
        })?;
        done.into_iter().collect::<Result<()>>()?;
        first = last;
        run.report(first as u64, batch as u64)?;
    }
    Ok(out)
}

/// One task's share of a batch's outputs: [`TASK`] problems (fewer at the end).
struct Part<'a> {
    perm: &'a mut [usize],
    times: &'a mut [f64],
    makespan: &'a mut [f64],
    total: &'a mut [f64],
    unique: &'a mut [bool],
}

impl Assignments {
    /// The outputs of problems `range` of `n` UAVs, cut into tasks' parts.
    fn parts(&mut self, range: std::ops::Range<usize>, n: usize) -> impl Iterator<Item = Part<'_>> {
        let (a, b) = (range.start, range.end);
        let perm = self.perm[a * n..b * n].chunks_mut(TASK * n);
        let times = self.times[a * n..b * n].chunks_mut(TASK * n);
        let makespan = self.makespan[a..b].chunks_mut(TASK);
        let total = self.total[a..b].chunks_mut(TASK);
        let unique = self.unique[a..b].chunks_mut(TASK);
        perm.zip(times).zip(makespan.zip(total).zip(unique)).map(
            |((perm, times), ((makespan, total), unique))| Part {
                perm,
                times,
                makespan,
                total,
                unique,
            },
        )
    }
}
