//! Exhaustive enumeration: the task plan, the depth-first walk over the distinct permutations
//! of H with its tail tables, and the statistics of every scenario.

use super::columns::{Columns, Kernel, Levels};
use super::costs::Costs;
use super::problem::Problem;
use super::stats::{check_hist, HistSpec, Stats, StatsSink};
use crate::error::Result;
use crate::parallel::Run;
use rayon::prelude::*;

/// A unit of parallel work: a start and a fixed prefix of the commands.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    pub start: u8,
    pub prefix: Vec<u8>,
}

/// Split the enumeration into at least `min_tasks` tasks (when it can), in scenario order.
pub fn plan(p: &Problem, min_tasks: usize) -> Vec<Task> {
    let mut tasks: Vec<Task> = p
        .starts
        .iter()
        .map(|&s| Task {
            start: s,
            prefix: vec![],
        })
        .collect();
    // Keep at least two free positions so each task runs a real enumeration.
    while tasks.len() < min_tasks && tasks[0].prefix.len() + 2 < p.len() {
        let mut next = Vec::with_capacity(tasks.len() * p.m);
        for t in &tasks {
            let mut left = p.counts.clone();
            t.prefix.iter().for_each(|&c| left[c as usize] -= 1);
            for (c, &n) in left.iter().enumerate() {
                if n > 0 {
                    let mut prefix = t.prefix.clone();
                    prefix.push(c as u8);
                    next.push(Task {
                        start: t.start,
                        prefix,
                    });
                }
            }
        }
        tasks = next;
    }
    tasks
}

/// Depth-first enumeration of the distinct permutations of what a task leaves free, in
/// lexicographic order. The values still available sit in an ascending linked list, so no level
/// scans all M formations, and the last two positions are unrolled: O(1) amortized per
/// scenario, with few unpredictable branches.
/// The orderings of the commands a prefix leaves, from a [`TailTable`]: each ordering's
/// values per cost set one after another (`stride` apart), and the least and the greatest
/// value of each cost set over the orderings (`ends`, `2 * stride` values).
#[derive(Clone, Copy)]
pub(super) struct TailRun<'a> {
    pub vals: &'a [f64],
    pub ends: &'a [f64],
}

impl TailRun<'_> {
    fn stride(&self) -> usize {
        self.ends.len() / 2
    }
}

/// What the enumeration feeds: one scenario (its sequence and `t_p` per cost set), or a run of
/// scenarios that share the time `acc` of a prefix and differ in their last commands (`acc`
/// plus each of `run`'s tails; no sequences).
trait Sink {
    fn one(&mut self, seq: &[u8], tp: &[f64]);
    fn many(&mut self, acc: &[f64], run: TailRun<'_>);
}

impl Sink for Columns<'_> {
    fn one(&mut self, _seq: &[u8], tp: &[f64]) {
        Columns::one(self, tp);
    }

    fn many(&mut self, acc: &[f64], run: TailRun<'_>) {
        Columns::many(self, acc, run);
    }
}

impl Sink for StatsSink {
    fn one(&mut self, _seq: &[u8], tp: &[f64]) {
        self.record(tp);
    }

    fn many(&mut self, acc: &[f64], run: TailRun<'_>) {
        let tails = run.vals;
        if acc.len() > self.0.len() {
            if let [st] = self.0.as_mut_slice() {
                // One paired set: a tight loop over (t_p, t_0) tails.
                let (a, b) = (acc[0], acc[1]);
                tails
                    .chunks_exact(2)
                    .for_each(|t| st.record_pair(a + t[0], b + t[1]));
                return;
            }
            let mut vals = [0.0; 32];
            for tail in tails.chunks_exact(acc.len()) {
                for ((v, a), t) in vals.iter_mut().zip(acc).zip(tail) {
                    *v = a + t;
                }
                self.record(&vals[..acc.len()]);
            }
            return;
        }
        if let [st] = self.0.as_mut_slice() {
            // One cost set (the common case): a tight loop over contiguous tails.
            let a = acc[0];
            st.count += tails.len() as u64;
            tails.iter().for_each(|&t| st.record_uncounted(a + t));
        } else {
            for tail in tails.chunks_exact(acc.len()) {
                for ((st, &a), &t) in self.0.iter_mut().zip(acc).zip(tail) {
                    st.record(a + t);
                }
            }
        }
    }
}

/// A closure that sees every scenario with its sequence (used without a tail table).
struct Visit<F: FnMut(&[u8], &[f64])>(F);

impl<F: FnMut(&[u8], &[f64])> Sink for Visit<F> {
    fn one(&mut self, seq: &[u8], tp: &[f64]) {
        (self.0)(seq, tp);
    }

    fn many(&mut self, acc: &[f64], run: TailRun<'_>) {
        for tail in run.vals.chunks_exact(run.stride()) {
            let tp: Vec<f64> = acc.iter().zip(tail).map(|(a, t)| a + t).collect();
            (self.0)(&[], &tp);
        }
    }
}

struct Dfs<'a, S: Sink> {
    c: &'a Costs,
    tails: Option<&'a TailTable>,
    k: usize,
    left: Vec<u32>,
    /// Linked list of formations with `left > 0`; `NIL` ends it; `next[m]` is the head.
    next: Vec<u8>,
    prev: Vec<u8>,
    seq: Vec<u8>,
    /// `acc[d * k + s]`: cost set s's time through the first d commands.
    acc: Vec<f64>,
    tp: Vec<f64>,
    sink: &'a mut S,
}

const NIL: u8 = u8::MAX;

impl<S: Sink> Dfs<'_, S> {
    fn unlink(&mut self, v: u8) {
        let (p, n) = (self.prev[v as usize], self.next[v as usize]);
        self.next[p as usize] = n;
        if n != NIL {
            self.prev[n as usize] = p;
        }
    }

    fn relink(&mut self, v: u8) {
        let (p, n) = (self.prev[v as usize], self.next[v as usize]);
        self.next[p as usize] = v;
        if n != NIL {
            self.prev[n as usize] = v;
        }
    }

    fn leaf(&mut self, depth: usize, last: u8, a: u8, b: u8) {
        let k = self.k;
        let (ca, cb) = (self.c.tr(last, a), self.c.tr(a, b));
        for s in 0..k {
            self.tp[s] = self.acc[depth * k + s] + ca[s] + cb[s];
        }
        self.seq[depth] = a;
        self.seq[depth + 1] = b;
        self.sink.one(&self.seq, &self.tp);
    }

    fn run(&mut self, depth: usize, last: u8) {
        let l = self.seq.len();
        let head = self.next[self.left.len()];
        if let Some(table) = self.tails.filter(|t| depth + t.r == l) {
            // The commands left, ascending, then every ordering from the table.
            let mut sorted = [0u8; 5];
            let (mut n, mut v) = (0, head);
            while v != NIL {
                for _ in 0..self.left[v as usize] {
                    sorted[n] = v;
                    n += 1;
                }
                v = self.next[v as usize];
            }
            let k = self.k;
            self.sink.many(
                &self.acc[depth * k..(depth + 1) * k],
                table.tails(last, &sorted[..n]),
            );
            return;
        }
        if depth + 2 == l {
            if self.left[head as usize] == 2 {
                self.leaf(depth, last, head, head);
            } else {
                let other = self.next[head as usize];
                self.leaf(depth, last, head, other);
                self.leaf(depth, last, other, head);
            }
            return;
        }
        let k = self.k;
        let mut v = head;
        while v != NIL {
            let step = self.c.tr(last, v);
            let (done, next) = self.acc.split_at_mut((depth + 1) * k);
            for ((n, d), c) in next[..k].iter_mut().zip(&done[depth * k..]).zip(step) {
                *n = d + c;
            }
            self.seq[depth] = v;
            self.left[v as usize] -= 1;
            let emptied = self.left[v as usize] == 0;
            if emptied {
                self.unlink(v);
            }
            self.run(depth + 1, v);
            if emptied {
                self.relink(v);
            }
            self.left[v as usize] += 1;
            v = self.next[v as usize];
        }
    }
}

/// Every way to finish from formation `last` with the last `r` commands (r = 3 to 5) left, by
/// the multiset of those commands: the time of each ordering per cost set. The enumeration's
/// last `r` levels become a loop over a short array, shared by every prefix that leaves the
/// same commands.
struct TailTable {
    m: usize,
    /// Values per tail: K, or more with zeros after them (whole groups for [`Columns`]).
    stride: usize,
    r: usize,
    /// Where the block of key `last m^r + (sorted commands in base m)` starts (in strides),
    /// and its count of tails.
    first: Vec<u32>,
    len: Vec<u8>,
    /// Per key, a block: each cost set's least tail, then each one's greatest (a stride each;
    /// `t -> fl(acc + t)` is monotone, so a run's extremes of `t_p` are `acc` plus these), then
    /// the tails.
    vals: Vec<f64>,
}

impl TailTable {
    /// None when even the 3-command table would be large (many formations or cost sets): the
    /// enumeration then runs to the leaves. The table is computed once per run; five commands
    /// only for large runs of few formations.
    fn new(p: &Problem, c: &Costs, kernel: Kernel) -> Option<Self> {
        const MAX_KEYS: usize = 1 << 18;
        // Five commands: at most 16 MB of tails (they stream from the caches), built only for
        // runs of at least 64 times as many scenarios as the table has tails.
        const MAX_BYTES: usize = 16 << 20;
        let (m, k) = (p.m, c.width);
        if k > 16 {
            return None;
        }
        let stride = if columns(c, kernel) {
            Columns::padded(k)
        } else {
            k
        };
        let count = p.count().unwrap_or(u128::MAX);
        // The same choice for either kernel (the grouping of additions sets the last bits).
        let padded = Columns::padded(k);
        let fits = |r: usize| {
            p.len() >= r
                && m.checked_pow(r as u32 + 1).is_some_and(|keys| {
                    keys <= MAX_KEYS
                        && (r < 5 || (keys * padded * 8 <= MAX_BYTES && count >= 64 * keys as u128))
                })
        };
        let r = [5usize, 4, 3].into_iter().find(|&r| fits(r))?;
        let keys = m.pow(r as u32 + 1);
        let mut t = TailTable {
            m,
            stride,
            r,
            first: vec![0; keys],
            len: vec![0; keys],
            vals: vec![],
        };
        let mut multiset = vec![0u8; r];
        loop {
            for last in 0..m as u8 {
                let key = t.key(last, &multiset);
                t.first[key] = (t.vals.len() / stride) as u32;
                let from = t.vals.len();
                t.vals.resize(from + 2 * stride, 0.0);
                let mut perm = multiset.clone();
                loop {
                    for s in 0..k {
                        let mut time = 0.0;
                        let mut prev = last;
                        for &x in &perm {
                            time += c.tr(prev, x)[s];
                            prev = x;
                        }
                        t.vals.push(time);
                    }
                    t.vals.extend(std::iter::repeat_n(0.0, stride - k));
                    t.len[key] += 1;
                    if !next_permutation(&mut perm) {
                        break;
                    }
                }
                let (ends, tails) = t.vals[from..].split_at_mut(2 * stride);
                let (lo, hi) = ends.split_at_mut(stride);
                lo[..k].fill(f64::INFINITY);
                hi[..k].fill(f64::NEG_INFINITY);
                for tail in tails.chunks_exact(stride) {
                    for s in 0..k {
                        lo[s] = lo[s].min(tail[s]);
                        hi[s] = hi[s].max(tail[s]);
                    }
                }
            }
            // Next non-decreasing sequence of r values below m.
            let Some(i) = (0..r).rev().find(|&i| (multiset[i] as usize) < m - 1) else {
                break;
            };
            let v = multiset[i] + 1;
            multiset[i..].iter_mut().for_each(|x| *x = v);
        }
        Some(t)
    }

    #[inline]
    fn key(&self, last: u8, sorted: &[u8]) -> usize {
        sorted
            .iter()
            .fold(last as usize, |key, &x| key * self.m + x as usize)
    }

    #[inline]
    fn tails(&self, last: u8, sorted: &[u8]) -> TailRun<'_> {
        let key = self.key(last, sorted);
        let from = self.first[key] as usize * self.stride;
        let (ends, tails) = self.vals[from..].split_at(2 * self.stride);
        TailRun {
            vals: &tails[..self.len[key] as usize * self.stride],
            ends,
        }
    }
}

/// The next permutation in lexicographic order (false after the last one).
fn next_permutation(v: &mut [u8]) -> bool {
    let Some(i) = (1..v.len()).rev().find(|&i| v[i - 1] < v[i]) else {
        return false;
    };
    let j = (i..v.len()).rev().find(|&j| v[i - 1] < v[j]).unwrap_or(i);
    v.swap(i - 1, j);
    v[i..].reverse();
    true
}

/// Visit every scenario of a task in lexicographic order, with its sequence and its `t_p` per
/// cost set.
/// With `tails`, runs of scenarios reach `sink.many` without their sequences.
fn for_each_scenario<S: Sink>(
    p: &Problem,
    c: &Costs,
    task: &Task,
    tails: Option<&TailTable>,
    sink: &mut S,
) {
    let (l, k, m) = (p.len(), c.width, p.m);
    let mut left = p.counts.clone();
    task.prefix.iter().for_each(|&x| left[x as usize] -= 1);
    let mut acc = vec![0.0; (l + 1) * k];
    let mut last = task.start;
    for (i, &x) in task.prefix.iter().enumerate() {
        let step = c.tr(last, x);
        for s in 0..k {
            acc[(i + 1) * k + s] = acc[i * k + s] + step[s];
        }
        last = x;
    }
    let mut seq = vec![0u8; l];
    seq[..task.prefix.len()].copy_from_slice(&task.prefix);
    let (mut next, mut prev) = (vec![NIL; m + 1], vec![NIL; m + 1]);
    let mut tail = m as u8; // the head sentinel
    for v in 0..m {
        if left[v] > 0 {
            next[tail as usize] = v as u8;
            prev[v] = tail;
            tail = v as u8;
        }
    }
    let depth = task.prefix.len();
    if depth == l {
        // Nothing left free (L = 0 cannot happen; a fully fixed task is one scenario).
        sink.one(&seq, &acc[l * k..]);
        return;
    }
    if depth + 1 == l {
        let x = next[m];
        seq[depth] = x;
        let step = c.tr(last, x);
        let tp: Vec<f64> = (0..k).map(|s| acc[depth * k + s] + step[s]).collect();
        sink.one(&seq, &tp);
        return;
    }
    let mut dfs = Dfs {
        c,
        tails,
        k,
        left,
        next,
        prev,
        seq,
        acc,
        tp: vec![0.0; k],
        sink,
    };
    dfs.run(depth, last);
}

/// Whether `kernel` runs these costs as [`Columns`]: several cost sets with a fixed `t_0`.
fn columns(c: &Costs, kernel: Kernel) -> bool {
    kernel == Kernel::Columns && !c.is_paired() && c.k() > 1 && Columns::available()
}

/// What every task of a run shares: the tail table, the kernel and, for the columns kernel,
/// the bins' levels.
pub(super) struct Shared {
    tails: Option<TailTable>,
    kernel: Kernel,
    levels: Option<Levels>,
}

impl Shared {
    pub(super) fn new(p: &Problem, c: &Costs, h: &HistSpec, kernel: Kernel) -> Self {
        let scenarios = p.count().unwrap_or(u128::MAX);
        let levels = columns(c, kernel).then(|| Levels::new(&c.fresh_stats(p, h), scenarios));
        Shared {
            tails: TailTable::new(p, c, kernel),
            kernel,
            levels,
        }
    }
}

/// Per-task statistics of `tasks`, in task order (the tasks run in parallel).
fn run_tasks(
    p: &Problem,
    c: &Costs,
    tasks: &[Task],
    shared: &Shared,
    h: &HistSpec,
) -> Vec<Vec<Stats>> {
    let tails = shared.tails.as_ref();
    tasks
        .par_iter()
        .map(|task| {
            if columns(c, shared.kernel) {
                let levels = shared
                    .levels
                    .as_ref()
                    .expect("levels for the columns kernel");
                let mut sink = Columns::new(c.fresh_stats(p, h), levels);
                for_each_scenario(p, c, task, tails, &mut sink);
                return sink.into_stats();
            }
            let mut sink = StatsSink(c.fresh_stats(p, h));
            for_each_scenario(p, c, task, tails, &mut sink);
            sink.0
        })
        .collect()
}

/// Add per-task statistics to the running total, in task order: a left fold whose result does
/// not depend on how the tasks were spread over threads or chunks.
fn fold_into(total: &mut [Stats], per_task: &[Vec<Stats>]) {
    for stats in per_task {
        total.iter_mut().zip(stats).for_each(|(a, b)| a.merge(b));
    }
}

/// Exhaustive statistics of the given tasks, one `Stats` per cost set (merged in task order).
pub fn evaluate_tasks(p: &Problem, c: &Costs, tasks: &[Task], h: &HistSpec) -> Result<Vec<Stats>> {
    evaluate_tasks_with(p, c, tasks, h, Kernel::from_env())
}

/// [`evaluate_tasks`] with the statistics kernel given (the results are the same bits).
pub fn evaluate_tasks_with(
    p: &Problem,
    c: &Costs,
    tasks: &[Task],
    h: &HistSpec,
    kernel: Kernel,
) -> Result<Vec<Stats>> {
    check_hist(h)?;
    let shared = Shared::new(p, c, h, kernel);
    let mut total = c.fresh_stats(p, h);
    fold_into(&mut total, &run_tasks(p, c, tasks, &shared, h));
    Ok(total)
}

/// Exhaustive statistics of every scenario, one `Stats` per cost set: the pieces of
/// `plan::plan_pieces` folded in order (see `plan`), on `run`'s threads, with its progress
/// `(scenarios done, total)` after each chunk. For one piece (under 10^8 scenarios)
/// bit-identical to `evaluate_tasks(p, c, &plan_tasks(p), h)`.
pub fn evaluate(p: &Problem, c: &Costs, h: &HistSpec, run: Run) -> Result<Vec<Stats>> {
    super::plan::run_all(p, c, h, super::plan::Mode::Exhaustive, run)
}

/// The tasks of an exhaustive run. They depend on the problem alone (about one task per 2^16
/// scenarios, between 64 and 4096), never on the thread count: with the merge in task order,
/// every machine and thread count gives the same bits.
pub fn plan_tasks(p: &Problem) -> Vec<Task> {
    let total = p.count().unwrap_or(u128::MAX);
    plan(p, (total >> 16).clamp(64, 4096) as usize)
}

/// The statistics of tasks `tasks[range]` of [`plan_tasks`], folded in task order from fresh
/// statistics, on `threads` in chunks of at least 64 tasks (at most 100 chunks; one for runs
/// under 10^7 scenarios), so that the threads rarely wait for each other at a chunk's end.
/// `on_chunk(scenarios)` runs after each chunk. `shared`: the run's tables, if built already.
pub(super) fn evaluate_range(
    p: &Problem,
    c: &Costs,
    h: &HistSpec,
    tasks: &[Task],
    threads: &Run,
    on_chunk: &mut dyn FnMut(u64) -> Result<()>,
    shared: Option<&Shared>,
) -> Result<Vec<Stats>> {
    check_hist(h)?;
    let scenarios: u128 = tasks.iter().map(|t| p.count_task(t)).sum();
    let chunks = if scenarios < 10_000_000 {
        1
    } else {
        (tasks.len() / 64).clamp(1, 100)
    };
    let built;
    let shared = match shared {
        Some(s) => s,
        None => {
            built = Shared::new(p, c, h, Kernel::from_env());
            &built
        }
    };
    let mut stats = c.fresh_stats(p, h);
    // A chunk's per-task statistics are all held until they are folded: cap the chunk so that
    // they fit in RETAINED_BYTES (one histogram per cost set and task), but never below one
    // task per thread. The fold is in task order, so the bits do not depend on the chunks.
    let per_task_bytes = (c.k() * (h.bins + 2) * 8).max(1);
    let lanes = threads
        .workers
        .unwrap_or_else(rayon::current_num_threads)
        .max(1);
    let fit = (RETAINED_BYTES / per_task_bytes).max(lanes);
    let size = tasks.len().div_ceil(chunks).max(1).min(fit);
    for part in tasks.chunks(size) {
        let parallel = threads.is_parallel();
        let per_task = threads.install(|| {
            if parallel {
                run_tasks(p, c, part, shared, h)
            } else {
                part.iter()
                    .map(|task| {
                        let one = std::slice::from_ref(task);
                        run_tasks(p, c, one, shared, h).remove(0)
                    })
                    .collect()
            }
        })?;
        fold_into(&mut stats, &per_task);
        on_chunk(per_task.iter().map(|s| s[0].count).sum::<u64>())?;
    }
    Ok(stats)
}

/// The most bytes of per-task histograms a chunk holds before they are folded.
const RETAINED_BYTES: usize = 256 << 20;

/// Every scenario in order: starts `(N_s,)`, sequences `(N_s, L)`, `t_p` `(N_s, K)`.
pub fn scenario_rows(p: &Problem, c: &Costs) -> (Vec<u8>, Vec<u8>, Vec<f64>) {
    let (mut starts, mut seqs, mut tps) = (vec![], vec![], vec![]);
    for &s in &p.starts {
        let task = Task {
            start: s,
            prefix: vec![],
        };
        let mut sink = Visit(|seq: &[u8], tp: &[f64]| {
            starts.push(s);
            seqs.extend_from_slice(seq);
            tps.extend_from_slice(tp);
        });
        for_each_scenario(p, c, &task, None, &mut sink);
    }
    (starts, seqs, tps)
}
