//! The assignment's two solvers, with buffers kept from one problem to the next: the
//! least-sum matching (shortest augmenting paths with potentials) with its test of a unique
//! optimum (alternating cycles of tight edges), and the least-makespan matching (minimax
//! augmenting paths).

use super::{argmin, greater, lesser, pick, rank, NONE};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Least-sum perfect matching by shortest augmenting paths with potentials (Crouse's form of
/// Jonker–Volgenant: one Dijkstra over the remaining columns per row, the potentials updated
/// once per path), with buffers kept from one problem to the next.
#[derive(Default)]
pub(super) struct MinSum {
    u: Vec<f64>,
    v: Vec<f64>,
    dist: Vec<f64>,
    /// The assignment found: row -> column.
    pub(super) col_of: Vec<usize>,
    row_of: Vec<usize>,
    path: Vec<usize>,
    /// 0 for a column not yet scanned in this row's search, infinity once scanned.
    closed: Vec<f64>,
    /// The tight edges (zero reduced cost): every optimal assignment uses only those.
    pub(super) tight: Edges,
    cycles: CycleSearch,
    /// A sparse matrix's finite entries by row (row i's are `entries[first[i]..first[i + 1]]`),
    /// and the search's queue of columns.
    first: Vec<usize>,
    entries: Vec<(usize, f64)>,
    /// Entries `key << 64 | column`: one integer comparison orders them by key, then column.
    queue: BinaryHeap<Reverse<u128>>,
}

/// Matrices from this size on whose finite entries are at most this share are searched by
/// their entries (a bottleneck's tie-break keeps about a fifth of a 64 x 64 matrix).
const SPARSE_FROM: usize = 24;
const SPARSE_SHARE: f64 = 0.5;

impl MinSum {
    /// Solve the `n x n` matrix `cost` (row-major; `INFINITY` forbids an edge; a perfect
    /// matching over the finite entries must exist) whose largest finite entry is `scale`.
    /// Returns whether the optimum is unique.
    ///
    /// Jonker and Volgenant's start (column reduction, then each row on its cheapest reduced
    /// column if that column is still free) leaves few rows for the augmenting paths. The
    /// loops run over every column with the scanned ones masked and select without
    /// data-dependent branches: on small matrices mispredicted branches, not arithmetic, set
    /// the time.
    pub(super) fn solve(&mut self, n: usize, cost: &[f64], scale: f64) -> bool {
        let inf = f64::INFINITY;
        for b in [&mut self.col_of, &mut self.row_of, &mut self.path] {
            b.clear();
            b.resize(n, NONE);
        }
        self.u.resize(n, 0.0);
        self.v.clear();
        self.v.resize(n, inf);
        // `dist[n]` stands for "no column" (rows not yet assigned) in the potential update.
        self.dist.resize(n + 1, inf);
        self.closed.resize(n, 0.0);
        let sparse = n >= SPARSE_FROM && {
            let finite = cost.iter().filter(|c| c.is_finite()).count();
            (finite as f64) <= SPARSE_SHARE * (n * n) as f64
        };
        if sparse {
            self.first.clear();
            self.entries.clear();
            for row in cost.chunks_exact(n) {
                self.first.push(self.entries.len());
                let finite = row.iter().enumerate().filter(|(_, c)| c.is_finite());
                self.entries.extend(finite.map(|(j, &c)| (j, c)));
            }
            self.first.push(self.entries.len());
        }
        let (u, v, dist) = (&mut self.u, &mut self.v, &mut self.dist);
        let (col_of, row_of, path) = (&mut self.col_of, &mut self.row_of, &mut self.path);
        let closed = &mut self.closed;
        // A sparse matrix's infinite entries change no minimum: its passes take the entries.
        let (first, entries) = (&self.first, &self.entries);
        let row_entries = |i: usize| &entries[first[i]..first[i + 1]];
        if sparse {
            for &(j, c) in entries.iter() {
                v[j] = lesser(v[j], c);
            }
        } else {
            for row in cost.chunks_exact(n) {
                v.iter_mut()
                    .zip(row)
                    .for_each(|(vj, &c)| *vj = lesser(*vj, c));
            }
        }
        for (i, row) in cost.chunks_exact(n).enumerate() {
            let (low, at) = if sparse {
                // The first least, as over the whole row (an entry's column grows).
                let (low, k) = argmin(row_entries(i).iter().map(|&(j, c)| c - v[j]));
                (low, row_entries(i)[k].0)
            } else {
                argmin(row.iter().zip(v.iter()).map(|(&c, &vj)| c - vj))
            };
            u[i] = low;
            if row_of[at] == NONE {
                row_of[at] = i;
                col_of[i] = at;
            }
        }
        for cur in 0..n {
            if col_of[cur] != NONE {
                continue;
            }
            dist.fill(inf);
            closed.fill(0.0);
            let (mut i, mut reach) = (cur, 0.0);
            let sink = loop {
                let at = if sparse {
                    // Relax row i's entries, then the nearest unscanned column off the queue
                    // (the same order as the dense scan: by distance, a free column first).
                    let ui = u[i];
                    for &(j, c) in &self.entries[self.first[i]..self.first[i + 1]] {
                        let r = reach + c - ui - v[j];
                        if closed[j] == 0.0 && r < dist[j] {
                            dist[j] = r;
                            path[j] = i;
                            let key = (rank(r, row_of[j]) as u128) << 64 | j as u128;
                            self.queue.push(Reverse(key));
                        }
                    }
                    loop {
                        let Reverse(entry) = self
                            .queue
                            .pop()
                            .expect("a perfect matching exists among the finite entries");
                        let (key, j) = ((entry >> 64) as u64, entry as u64 as usize);
                        if closed[j] == 0.0 && key == rank(dist[j], row_of[j]) {
                            break j;
                        }
                    }
                } else {
                    let (ui, row) = (u[i], &cost[i * n..(i + 1) * n]);
                    let (mut best, mut at) = (u64::MAX, NONE);
                    let (vs, dist, path) = (&v[..n], &mut dist[..n], &mut path[..n]);
                    let (shut, owners) = (&closed[..n], &row_of[..n]);
                    for j in 0..n {
                        // A scanned column (`shut` infinite) keeps its distance.
                        let r = reach + row[j] - ui - vs[j] + shut[j];
                        path[j] = pick(r < dist[j], i, path[j]);
                        let d = lesser(dist[j], r);
                        dist[j] = d;
                        // The nearest unscanned column, a free one on a tie (the path ends
                        // sooner).
                        let key = pick(shut[j] == 0.0, rank(d, owners[j]), u64::MAX);
                        at = pick(key < best, j, at);
                        best = best.min(key);
                    }
                    at
                };
                reach = dist[at];
                closed[at] = inf;
                if row_of[at] == NONE {
                    self.queue.clear();
                    break at;
                }
                i = row_of[at];
            };
            // Potentials: every scanned row and column moves by how much nearer than the sink
            // it was reached. The others were reached no nearer (their shift clamps to 0), and
            // a scanned row's column is a scanned one (cur's own is still "no column").
            dist[n] = reach;
            u[cur] += reach;
            for (ur, &c) in u.iter_mut().zip(col_of.iter()) {
                *ur += greater(reach - dist[c.min(n)], 0.0);
            }
            for (vc, &dc) in v.iter_mut().zip(dist.iter()) {
                *vc -= greater(reach - dc, 0.0);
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
        // Tight edges: reduced cost within rounding of zero, relative to the problem's scale
        // (its largest finite entry); the assignment's own edges always count.
        let tol = 1e-12 * scale.max(f64::MIN_POSITIVE) * n as f64;
        self.tight.reset(n);
        for (i, (row, &ui)) in cost.chunks_exact(n).zip(u.iter()).enumerate() {
            let words = self.tight.row_mut(i);
            if sparse {
                // An infinite entry is never tight.
                for &(j, c) in &self.entries[self.first[i]..self.first[i + 1]] {
                    words[j / 64] |= ((c - ui - v[j] <= tol) as u64) << (j % 64);
                }
                continue;
            }
            for (j, (&c, &vj)) in row.iter().zip(v.iter()).enumerate() {
                words[j / 64] |= ((c - ui - vj <= tol) as u64) << (j % 64);
            }
        }
        for (i, &j) in col_of.iter().enumerate() {
            self.tight.row_mut(i)[j / 64] |= 1 << (j % 64);
        }
        !self.cycles.alternating(n, col_of, &self.tight)
    }
}

/// A set of edges of an `n x n` bipartite graph: one bit per edge, a row's in `words` words.
#[derive(Default)]
pub(super) struct Edges {
    bits: Vec<u64>,
    words: usize,
}

impl Edges {
    /// No edges, for `n` rows and columns.
    fn reset(&mut self, n: usize) {
        self.words = n.div_ceil(64);
        self.bits.clear();
        self.bits.resize(n * self.words, 0);
    }

    fn row_mut(&mut self, i: usize) -> &mut [u64] {
        &mut self.bits[i * self.words..(i + 1) * self.words]
    }

    pub(super) fn has(&self, i: usize, j: usize) -> bool {
        (self.bits[i * self.words + j / 64] >> (j % 64)) & 1 == 1
    }

    /// Word `w` of row i's edges without column `skip`.
    fn word_without(&self, i: usize, w: usize, skip: usize) -> u64 {
        let word = self.bits[i * self.words + w];
        if skip / 64 == w {
            word & !(1 << (skip % 64))
        } else {
            word
        }
    }
}

/// The search for a cycle of tight edges that alternates with an assignment.
#[derive(Default)]
struct CycleSearch {
    row_at: Vec<usize>,
    /// 0 unvisited, 1 on the stack, 2 done.
    state: Vec<u8>,
    stack: Vec<(usize, usize, u64)>,
}

impl CycleSearch {
    /// Whether the `tight` edges (`n x n`) hold a cycle that alternates with the assignment
    /// `perm`: then another perfect matching of the same cost exists. Row i points to row i'
    /// when i has a tight edge to i's partner column `perm[i']`. An explicit stack keeps deep
    /// graphs safe.
    fn alternating(&mut self, n: usize, perm: &[usize], tight: &Edges) -> bool {
        self.row_at.resize(n, 0);
        for (i, &j) in perm.iter().enumerate() {
            self.row_at[j] = i;
        }
        self.state.clear();
        self.state.resize(n, 0);
        let state = &mut self.state;
        for root in 0..n {
            if state[root] != 0 {
                continue;
            }
            // Each frame: a row, the word of its edges being walked, that word's edges left.
            self.stack.clear();
            self.stack
                .push((root, 0, tight.word_without(root, 0, perm[root])));
            state[root] = 1;
            while let Some((i, w, left)) = self.stack.last_mut() {
                if *left == 0 {
                    *w += 1;
                    if *w == tight.words {
                        state[*i] = 2;
                        self.stack.pop();
                    } else {
                        *left = tight.word_without(*i, *w, perm[*i]);
                    }
                    continue;
                }
                let j = *w * 64 + left.trailing_zeros() as usize;
                *left &= *left - 1;
                let r = self.row_at[j];
                match state[r] {
                    1 => return true,
                    0 => {
                        state[r] = 1;
                        self.stack.push((r, 0, tight.word_without(r, 0, perm[r])));
                    }
                    _ => {}
                }
            }
        }
        false
    }
}

/// The least makespan and an assignment that reaches it, with buffers kept from one problem
/// to the next. Rows join one at a time along a minimax augmenting path (the path whose
/// largest edge is least): the threshold only grows, to the least value that lets the new row
/// in, and every matched edge stays within it. From [`SPARSE_FROM`] rows, free rows first try
/// paths within the lower bound over edge bit words, and the minimax paths grow like Prim's
/// tree; smaller matrices take a branch-free Dijkstra. O(N^3); thresholds are the stored
/// values.
#[derive(Default)]
pub(super) struct Bottleneck {
    /// The assignment found: row -> column.
    pub(super) col_of: Vec<usize>,
    row_of: Vec<usize>,
    label: Vec<f64>,
    from: Vec<usize>,
    /// 0 for a column not yet scanned in this row's search, infinity once scanned.
    closed: Vec<f64>,
    /// The edges within the lower bound, and a search's columns seen and rows to visit.
    within: Edges,
    seen: Vec<u64>,
    rows: Vec<usize>,
}

impl Bottleneck {
    /// Augmenting paths within the threshold `t` for every free row that has one.
    fn match_within(&mut self, n: usize, cost: &[f64], t: f64) {
        self.within.reset(n);
        for (i, row) in cost.chunks_exact(n).enumerate() {
            let words = self.within.row_mut(i);
            for (j, &c) in row.iter().enumerate() {
                words[j / 64] |= ((c <= t) as u64) << (j % 64);
            }
        }
        for r in 0..n {
            if self.col_of[r] == NONE {
                self.augment_within(n, r);
            }
        }
    }

    /// The augmenting path from the free row `r` whose largest edge is least, applied;
    /// returns the threshold, raised to that edge if it was below. Grown like Prim's tree:
    /// every reached row lowers the columns' labels (their least edge from a reached row) in
    /// one pass, every column within the threshold joins at once (a free one ends the path),
    /// and when none is left within it the threshold rises to the least label. The passes
    /// carry no chain of comparisons from column to column.
    fn minimax_path(&mut self, n: usize, cost: &[f64], r: usize, mut t: f64) -> f64 {
        let inf = f64::INFINITY;
        self.label.fill(inf);
        // 0 for a column not reached yet, infinity once reached (added to its label).
        self.closed.fill(0.0);
        self.rows.clear();
        self.rows.push(r);
        let free = 'grow: loop {
            while let Some(i) = self.rows.pop() {
                let row = &cost[i * n..(i + 1) * n];
                let (label, from, shut) =
                    (&mut self.label[..n], &mut self.from[..n], &self.closed[..n]);
                for j in 0..n {
                    let w = row[j] + shut[j];
                    from[j] = pick(w < label[j], i, from[j]);
                    label[j] = lesser(label[j], w);
                }
            }
            let mut lowest = inf;
            for j in 0..n {
                let l = self.label[j] + self.closed[j];
                if l <= t {
                    self.closed[j] = inf;
                    if self.row_of[j] == NONE {
                        break 'grow j;
                    }
                    self.rows.push(self.row_of[j]);
                } else {
                    lowest = lesser(lowest, l);
                }
            }
            if self.rows.is_empty() {
                // A perfect matching within the finite entries exists: some label is finite.
                assert!(lowest < inf, "no augmenting path within the finite entries");
                t = lowest;
            }
        };
        self.flip(free, r);
        t
    }

    /// [`Bottleneck::minimax_path`] by Dijkstra with a path's largest edge as its length, one
    /// branch-free scan of every column per step: faster on small matrices, whose data-dependent
    /// branches would mispredict.
    fn minimax_path_dense(&mut self, n: usize, cost: &[f64], r: usize, mut t: f64) -> f64 {
        let inf = f64::INFINITY;
        let (row_of, label, from, closed) = (
            &mut self.row_of,
            &mut self.label,
            &mut self.from,
            &mut self.closed,
        );
        label.fill(inf);
        closed.fill(0.0);
        let (mut row, mut reach) = (r, f64::NEG_INFINITY);
        let free = loop {
            let (mut best, mut at) = (u64::MAX, NONE);
            let costs = &cost[row * n..(row + 1) * n];
            let (label, from) = (&mut label[..n], &mut from[..n]);
            let (shut, owners) = (&closed[..n], &row_of[..n]);
            for j in 0..n {
                // A path's length is its largest edge; a scanned column (`shut` infinite)
                // keeps its label.
                let w = greater(reach, costs[j]) + shut[j];
                from[j] = pick(w < label[j], row, from[j]);
                let l = lesser(label[j], w);
                label[j] = l;
                // Within the threshold every path is as good: a free column wins there.
                let key = pick(shut[j] == 0.0, rank(greater(l, t), owners[j]), u64::MAX);
                at = pick(key < best, j, at);
                best = best.min(key);
            }
            closed[at] = inf;
            if row_of[at] == NONE {
                t = greater(t, label[at]);
                break at;
            }
            row = row_of[at];
            reach = label[at];
        };
        self.flip(free, r);
        t
    }

    /// An augmenting path from the free row `r` over the `within` edges alone (a breadth-first
    /// search a word of columns at a time), applied if found.
    fn augment_within(&mut self, n: usize, r: usize) -> bool {
        let words = self.within.words;
        self.seen.clear();
        self.seen.resize(words, 0);
        self.rows.clear();
        self.rows.push(r);
        let mut next = 0;
        while next < self.rows.len() {
            let i = self.rows[next];
            next += 1;
            for w in 0..words {
                let mut fresh = self.within.bits[i * words + w] & !self.seen[w];
                self.seen[w] |= fresh;
                while fresh != 0 {
                    let j = w * 64 + fresh.trailing_zeros() as usize;
                    fresh &= fresh - 1;
                    self.from[j] = i;
                    if self.row_of[j] == NONE {
                        self.flip(j, r);
                        return true;
                    }
                    self.rows.push(self.row_of[j]);
                }
            }
        }
        debug_assert!(self.rows.len() <= n);
        false
    }

    /// Augment back from the free column `j` along `from` to the row `r`.
    fn flip(&mut self, mut j: usize, r: usize) {
        loop {
            let i = self.from[j];
            let next = self.col_of[i];
            self.row_of[j] = i;
            self.col_of[i] = j;
            if i == r {
                break;
            }
            j = next;
        }
    }

    /// The least `t` among the values of `cost` (`n x n`, row-major; `INFINITY` forbids an
    /// edge) for which the edges `c <= t` hold a perfect matching, which must exist.
    ///
    /// The search starts at the lower bound `max(max_i min_j c, max_j min_i c)` with every row
    /// whose cheapest column is free (and within the bound) on it: any start whose edges are
    /// within the least makespan ends at it, and on most matrices few rows are left.
    pub(super) fn solve(&mut self, n: usize, cost: &[f64]) -> f64 {
        let inf = f64::INFINITY;
        for b in [&mut self.col_of, &mut self.row_of, &mut self.from] {
            b.clear();
            b.resize(n, NONE);
        }
        self.label.clear();
        self.label.resize(n, inf);
        self.closed.resize(n, 0.0);
        let (col_of, row_of, label) = (&mut self.col_of, &mut self.row_of, &mut self.label);
        // `label` holds the columns' least entries here.
        let mut t = f64::NEG_INFINITY;
        for row in cost.chunks_exact(n) {
            label
                .iter_mut()
                .zip(row)
                .for_each(|(l, &c)| *l = lesser(*l, c));
            t = greater(t, row.iter().fold(inf, |a, &c| lesser(a, c)));
        }
        t = label.iter().fold(t, |a, &l| greater(a, l));
        for (i, row) in cost.chunks_exact(n).enumerate() {
            let (low, at) = argmin(row.iter().copied());
            if low <= t && row_of[at] == NONE {
                row_of[at] = i;
                col_of[i] = at;
            }
        }
        // Rows left free first take augmenting paths within the lower bound (cheap: a word of
        // columns at a time); only those that need a larger threshold take the minimax search.
        // Small matrices leave too few rows free to pay for the edge words.
        if n >= SPARSE_FROM {
            self.match_within(n, cost, t);
        }
        for r in 0..n {
            if self.col_of[r] == NONE {
                t = if n >= SPARSE_FROM {
                    self.minimax_path(n, cost, r, t)
                } else {
                    self.minimax_path_dense(n, cost, r, t)
                };
            }
        }
        t
    }
}
