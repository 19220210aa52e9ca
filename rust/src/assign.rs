//! Slot assignment (docs/model.md, "Slot assignment"): N interchangeable UAVs take the N slots
//! of a formation, UAV i slot `perm[i]`, with the switch times of the cost model.
//!
//! * Bottleneck: the least makespan `max_i c[i][perm[i]]` is the least threshold among the
//!   matrix's own values whose graph `{c <= t}` has a perfect matching (binary search,
//!   Hopcroft–Karp); among those assignments, the least sum (a min-sum solve on that graph).
//! * Sum: the least total time (shortest augmenting paths with potentials, O(N^3)); among
//!   the optimal assignments (the tight edges), the least makespan.
//! * CAPT: the least sum of squared leader-frame distances; ties broken the same way.
//!
//! An optimum is unique when the graph of its tight edges (zero reduced cost under the final
//! potentials) has no alternating cycle.

use crate::error::{Error, Result};
use crate::motion::Speeds;
use crate::parallel::Run;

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

/// One assignment: UAV i takes slot `perm[i]` in `times[i]` seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    pub perm: Vec<usize>,
    pub times: Vec<f64>,
    pub makespan: f64,
    pub total: f64,
    /// Whether no other assignment has the same objective values.
    pub unique: bool,
}

/// Maximum bipartite matching of rows to columns over the allowed edges (Hopcroft–Karp);
/// `match_col[j]` is the row of column j. Returns the matching's size.
fn hopcroft_karp<F: Fn(usize, usize) -> bool>(
    n: usize,
    allowed: &F,
    match_col: &mut [usize],
) -> usize {
    const FREE: usize = usize::MAX;
    let mut match_row = vec![FREE; n];
    match_col.iter_mut().for_each(|m| *m = FREE);
    let mut dist = vec![0usize; n];
    let mut size = 0;
    let mut queue = Vec::with_capacity(n);
    loop {
        // Breadth-first layers from the free rows.
        queue.clear();
        queue.extend((0..n).filter(|&i| match_row[i] == FREE));
        for i in 0..n {
            dist[i] = if match_row[i] == FREE { 0 } else { usize::MAX };
        }
        let mut found = false;
        let mut head = 0;
        while head < queue.len() {
            let i = queue[head];
            head += 1;
            for (j, &r) in match_col.iter().enumerate() {
                if !allowed(i, j) {
                    continue;
                }
                if r == FREE {
                    found = true;
                } else if dist[r] == usize::MAX {
                    dist[r] = dist[i] + 1;
                    queue.push(r);
                }
            }
        }
        if !found {
            return size;
        }
        // Depth-first augmentation along the layers.
        fn augment<F: Fn(usize, usize) -> bool>(
            i: usize,
            n: usize,
            allowed: &F,
            dist: &mut [usize],
            match_row: &mut [usize],
            match_col: &mut [usize],
        ) -> bool {
            for j in 0..n {
                if !allowed(i, j) {
                    continue;
                }
                let r = match_col[j];
                let next = r == usize::MAX
                    || (dist[r] == dist[i] + 1
                        && augment(r, n, allowed, dist, match_row, match_col));
                if next {
                    match_row[i] = j;
                    match_col[j] = i;
                    return true;
                }
            }
            dist[i] = usize::MAX;
            false
        }
        for i in 0..n {
            if match_row[i] == FREE && augment(i, n, allowed, &mut dist, &mut match_row, match_col)
            {
                size += 1;
            }
        }
    }
}

/// Least-sum perfect matching of an `n x n` matrix (row-major; `INFINITY` forbids an edge),
/// by shortest augmenting paths with potentials (Crouse's form of Jonker–Volgenant: one
/// Dijkstra over the remaining columns per row, the potentials updated once per path).
/// Returns `perm` (row -> column), whether it is the only optimum, and the tight edges (zero
/// reduced cost: every optimal assignment uses only those). A perfect matching over the finite
/// entries must exist.
fn min_sum(n: usize, cost: &[f64]) -> (Vec<usize>, bool, Vec<bool>) {
    const NONE: usize = usize::MAX;
    let inf = f64::INFINITY;
    let (mut u, mut v) = (vec![0.0; n], vec![0.0; n]);
    let (mut col_of, mut row_of) = (vec![NONE; n], vec![NONE; n]);
    let (mut path, mut dist) = (vec![NONE; n], vec![inf; n]);
    let (mut in_rows, mut in_cols) = (vec![false; n], vec![false; n]);
    let mut remaining: Vec<usize> = Vec::with_capacity(n);
    for cur in 0..n {
        dist.fill(inf);
        in_rows.fill(false);
        in_cols.fill(false);
        remaining.clear();
        remaining.extend((0..n).rev());
        let (mut i, mut reach) = (cur, 0.0);
        let sink = loop {
            in_rows[i] = true;
            let (ui, row) = (u[i], &cost[i * n..(i + 1) * n]);
            let (mut lowest, mut at) = (inf, 0);
            for (k, &j) in remaining.iter().enumerate() {
                let r = reach + row[j] - ui - v[j];
                if r < dist[j] {
                    path[j] = i;
                    dist[j] = r;
                }
                // On a tie prefer a free column: the path ends sooner.
                if dist[j] < lowest || (dist[j] == lowest && row_of[j] == NONE) {
                    lowest = dist[j];
                    at = k;
                }
            }
            reach = lowest;
            let j = remaining.swap_remove(at);
            in_cols[j] = true;
            if row_of[j] == NONE {
                break j;
            }
            i = row_of[j];
        };
        u[cur] += reach;
        for r in 0..n {
            if in_rows[r] && r != cur {
                u[r] += reach - dist[col_of[r]];
            }
        }
        for c in 0..n {
            if in_cols[c] {
                v[c] -= reach - dist[c];
            }
        }
        let mut j = sink;
        loop {
            let r = path[j];
            row_of[j] = r;
            std::mem::swap(&mut col_of[r], &mut j);
            if r == cur {
                break;
            }
        }
    }
    // Tight edges: reduced cost within rounding of zero, relative to the matrix's scale.
    let scale = cost
        .iter()
        .filter(|c| c.is_finite())
        .fold(0.0f64, |a, c| a.max(c.abs()));
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE) * n as f64;
    let mut tight = vec![false; n * n];
    for ((row, flags), &ui) in cost.chunks_exact(n).zip(tight.chunks_exact_mut(n)).zip(&u) {
        for ((&c, t), &vj) in row.iter().zip(flags.iter_mut()).zip(&v) {
            *t = c.is_finite() && c - ui - vj <= tol;
        }
    }
    let unique = !has_alternating_cycle(n, &col_of, &|i, j| tight[i * n + j]);
    (col_of, unique, tight)
}

/// Among the assignments on the `allowed` edges, one of least makespan of `cost`.
fn least_makespan_on(n: usize, cost: &[f64], allowed: &[bool]) -> Vec<usize> {
    let restricted: Vec<f64> = cost
        .iter()
        .zip(allowed)
        .map(|(&c, &ok)| if ok { c } else { f64::INFINITY })
        .collect();
    let t = bottleneck_threshold(n, &restricted);
    let mut match_col = vec![0usize; n];
    hopcroft_karp(n, &|i, j| restricted[i * n + j] <= t, &mut match_col);
    let mut perm = vec![0usize; n];
    for (j, &i) in match_col.iter().enumerate() {
        perm[i] = j;
    }
    perm
}

/// Whether the tight edges hold a cycle that alternates with the matching `perm`: then
/// another perfect matching of the same cost exists. Row i points to row i' when i has a
/// tight edge to i's partner column `perm[i']`.
fn has_alternating_cycle<F: Fn(usize, usize) -> bool>(n: usize, perm: &[usize], tight: &F) -> bool {
    let mut row_at = vec![0usize; n];
    for (i, &j) in perm.iter().enumerate() {
        row_at[j] = i;
    }
    // 0 unvisited, 1 on the stack, 2 done; an explicit stack keeps deep graphs safe.
    let mut state = vec![0u8; n];
    for root in 0..n {
        if state[root] != 0 {
            continue;
        }
        let mut stack = vec![(root, 0usize)];
        state[root] = 1;
        while let Some(&mut (i, ref mut next)) = stack.last_mut() {
            if *next == n {
                state[i] = 2;
                stack.pop();
                continue;
            }
            let j = *next;
            *next += 1;
            if j == perm[i] || !tight(i, j) {
                continue;
            }
            let r = row_at[j];
            match state[r] {
                1 => return true,
                0 => {
                    state[r] = 1;
                    stack.push((r, 0));
                }
                _ => {}
            }
        }
    }
    false
}

/// The optimal assignment for an `n x n` time matrix `cost` (row-major: UAV i to slot j) and,
/// for CAPT, the matrix of squared distances `squared`.
pub fn assign_costs(
    n: usize,
    cost: &[f64],
    squared: &[f64],
    objective: Objective,
) -> Result<Assignment> {
    if n == 0 {
        return Err(Error::new("start", "at least one UAV is needed (N = 0)"));
    }
    if cost.len() != n * n || (objective == Objective::Capt && squared.len() != n * n) {
        return Err(Error::new("target", format!("expected {n} x {n} costs")));
    }
    if let Some(bad) = cost.iter().find(|c| !(c.is_finite() && **c >= 0.0)) {
        return Err(Error::new(
            "target",
            format!("every switch time must be finite and >= 0, got {bad}"),
        ));
    }
    let (perm, unique) = match objective {
        Objective::Sum | Objective::Capt => {
            // Ties on the sum: the least makespan among the optimal assignments, so that the
            // formation's switch time of an assignment is well defined.
            let primary = if objective == Objective::Sum {
                cost
            } else {
                squared
            };
            let (_, unique, tight) = min_sum(n, primary);
            (least_makespan_on(n, cost, &tight), unique)
        }
        Objective::Bottleneck => {
            let t = bottleneck_threshold(n, cost);
            // Ties at the makespan: the least sum among the assignments under the threshold.
            let capped: Vec<f64> = cost
                .iter()
                .map(|&c| if c <= t { c } else { f64::INFINITY })
                .collect();
            let (perm, unique, _) = min_sum(n, &capped);
            (perm, unique)
        }
    };
    let times: Vec<f64> = perm
        .iter()
        .enumerate()
        .map(|(i, &j)| cost[i * n + j])
        .collect();
    let makespan = times.iter().fold(0.0f64, |a, &t| a.max(t));
    let total = times.iter().sum();
    Ok(Assignment {
        perm,
        times,
        makespan,
        total,
        unique,
    })
}

/// The least makespan: the smallest of the matrix's values `t` for which the edges `c <= t`
/// hold a perfect matching (`INFINITY` forbids an edge; a perfect matching over the finite
/// entries must exist). Rows join one at a time along a minimax augmenting path (Dijkstra with
/// the largest edge as the path's length): the threshold only grows, to the least value that
/// lets the new row in. O(N^3); thresholds are the stored values.
fn bottleneck_threshold(n: usize, cost: &[f64]) -> f64 {
    const NONE: usize = usize::MAX;
    let mut row_of = vec![NONE; n]; // column -> row
    let mut col_of = vec![NONE; n]; // row -> column
    let (mut label, mut from, mut done) = (vec![0.0; n], vec![0usize; n], vec![false; n]);
    let mut t = f64::NEG_INFINITY;
    for r in 0..n {
        label.fill(f64::INFINITY);
        done.fill(false);
        let (mut row, mut reach) = (r, f64::NEG_INFINITY);
        let free = loop {
            let costs = &cost[row * n..(row + 1) * n];
            let (mut best, mut best_j) = (f64::INFINITY, NONE);
            for j in 0..n {
                if done[j] {
                    continue;
                }
                let w = reach.max(costs[j]);
                if w < label[j] {
                    label[j] = w;
                    from[j] = row;
                }
                // Within the threshold every path is as good: prefer a free column there.
                let key = label[j].max(t);
                if key < best
                    || (key == best
                        && row_of[j] == NONE
                        && best_j != NONE
                        && row_of[best_j] != NONE)
                {
                    best = key;
                    best_j = j;
                }
            }
            let j = best_j;
            done[j] = true;
            if row_of[j] == NONE {
                t = t.max(label[j]);
                break j;
            }
            row = row_of[j];
            reach = label[j];
        };
        // Augment back along the path to row r.
        let mut j = free;
        loop {
            let i = from[j];
            let next = col_of[i];
            row_of[j] = i;
            col_of[i] = j;
            if i == r {
                break;
            }
            j = next;
        }
    }
    t
}

/// The switch times (cost model) and squared distances from every start to every target of
/// one problem: `start`, `target` (n x d, row-major).
fn cost_matrices(
    start: &[f64],
    target: &[f64],
    n: usize,
    d: usize,
    speeds: &Speeds,
    with_squared: bool,
) -> (Vec<f64>, Vec<f64>) {
    let mut cost = Vec::with_capacity(n * n);
    let mut squared = Vec::with_capacity(if with_squared { n * n } else { 0 });
    let mut diff = vec![0.0; d];
    for a in start.chunks_exact(d) {
        for b in target.chunks_exact(d) {
            diff.iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (p, q))| *o = q - p);
            cost.push(speeds.switch_time(&diff));
            if with_squared {
                squared.push(diff.iter().map(|x| x * x).sum());
            }
        }
    }
    (cost, squared)
}

/// Problems per chunk between calls of the progress callback.
const CHUNK: usize = 1 << 14;

/// Assignments of a batch: `start` and `target` hold `batch` problems of `n` points in `d`
/// dimensions each (row-major), timed by `speeds` (the cost model's switch time).
pub fn assign_batch(
    start: &[f64],
    target: &[f64],
    (n, d): (usize, usize),
    speeds: &Speeds,
    objective: Objective,
    mut run: Run,
) -> Result<Vec<Assignment>> {
    let size = n * d;
    if d == 0 {
        return Err(Error::new(
            "start",
            "points need at least one coordinate (D = 0)",
        ));
    }
    if start.len() != target.len() || (size > 0 && start.len() % size != 0) {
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
    let batch = start.len().checked_div(size).unwrap_or(0);
    let one = |k: usize| {
        let (a, b) = (
            &start[k * size..(k + 1) * size],
            &target[k * size..(k + 1) * size],
        );
        let (cost, squared) = cost_matrices(a, b, n, d, speeds, objective == Objective::Capt);
        assign_costs(n, &cost, &squared, objective)
    };
    if n == 0 {
        return Err(Error::new("start", "at least one UAV is needed (N = 0)"));
    }
    let mut out = Vec::with_capacity(batch);
    let mut first = 0;
    while first < batch {
        let last = (first + CHUNK).min(batch);
        for a in run.map_indices(first..last, one)? {
            out.push(a?);
        }
        first = last;
        run.report(first as u64, batch as u64)?;
    }
    Ok(out)
}
