//! Scenario engine (SPEC section 3): every start followed by every distinct permutation of the
//! command multiset H, Approach 1 (stay) against Approach 2 (standby), on any transition-cost
//! matrices `C` and standby-cost vectors `c0` (one pair per "cost set": a UAV, the formation).

use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError(pub String);

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ScenarioError {}

fn err<T>(msg: String) -> Result<T, ScenarioError> {
    Err(ScenarioError(msg))
}

/// The command model: M formations, the multiset H (0-based) and the allowed starts.
#[derive(Clone, Debug)]
pub struct Problem {
    m: usize,
    /// H sorted ascending: the first permutation in lexicographic order.
    sorted: Vec<u8>,
    counts: Vec<u32>,
    starts: Vec<u8>,
}

impl Problem {
    /// `commands` and `starts` are 0-based formation indices below `m` (at most 255 formations).
    pub fn new(m: usize, commands: &[usize], starts: &[usize]) -> Result<Self, ScenarioError> {
        if m == 0 || m > 255 {
            return err(format!(
                "slots: the number of formations must be 1..=255, got {m}"
            ));
        }
        if commands.is_empty() {
            return err("commands: at least one command is needed".into());
        }
        if starts.is_empty() {
            return err("starts: at least one start formation is needed".into());
        }
        if let Some(&c) = commands.iter().find(|&&c| c >= m) {
            return err(format!(
                "commands: formation {} does not exist (there are {m})",
                c + 1
            ));
        }
        if let Some(&s) = starts.iter().find(|&&s| s >= m) {
            return err(format!(
                "starts: formation {} does not exist (there are {m})",
                s + 1
            ));
        }
        let mut counts = vec![0u32; m];
        commands.iter().for_each(|&c| counts[c] += 1);
        let mut sorted: Vec<u8> = commands.iter().map(|&c| c as u8).collect();
        sorted.sort_unstable();
        let mut starts: Vec<u8> = starts.iter().map(|&s| s as u8).collect();
        starts.sort_unstable();
        starts.dedup();
        Ok(Problem {
            m,
            sorted,
            counts,
            starts,
        })
    }

    pub fn m(&self) -> usize {
        self.m
    }

    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    pub fn counts(&self) -> &[u32] {
        &self.counts
    }

    pub fn starts(&self) -> &[u8] {
        &self.starts
    }

    /// `N_s = M_s * L! / prod_j n_j!` when it fits in a u128 (the Python layer has the exact count).
    pub fn count(&self) -> Option<u128> {
        multinomial(&self.counts)?.checked_mul(self.starts.len() as u128)
    }
}

/// `(sum n)! / prod n_j!` as a product of binomials, each exact; None on overflow.
fn multinomial(counts: &[u32]) -> Option<u128> {
    let mut total: u128 = 1;
    let mut placed: u128 = 0;
    for &n in counts {
        for i in 1..=n as u128 {
            placed += 1;
            // total * placed / i stays exact: the running value is C(placed, i) * previous.
            let g = gcd(total, i);
            total = (total / g).checked_mul(placed / (i / g))?;
        }
    }
    Some(total)
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// K cost sets over M formations. Approach 1 always has a transition matrix; Approach 2 has a
/// standby-cost vector (`c0[b]`: from the standby point to b, the long-idle case of SPEC 3) or,
/// "paired", a transition matrix of its own (`C0[a][b]`: after formation a, to b; finite idle
/// time, energy). Paired sets ride through the enumeration as K more columns: every scenario
/// then carries its `t_p` and its `t_0`.
/// Layout: `trans[(a * m + b) * width + s]` (s < K: Approach 1; s >= K: Approach 2 when
/// paired), `standby[b * K + s]`.
#[derive(Clone, Debug)]
pub struct Costs {
    sets: usize,
    width: usize,
    m: usize,
    trans: Vec<f64>,
    standby: Vec<f64>,
}

fn check_costs(values: &[f64]) -> Result<(), ScenarioError> {
    if values.iter().all(|c| c.is_finite() && *c >= 0.0) {
        Ok(())
    } else {
        err("costs: every cost must be finite and >= 0".into())
    }
}

impl Costs {
    /// From `(K, M, M)` transition costs and `(K, M)` standby costs, row-major.
    pub fn new(k: usize, m: usize, trans: &[f64], standby: &[f64]) -> Result<Self, ScenarioError> {
        if k == 0 || trans.len() != k * m * m || standby.len() != k * m {
            return err(format!(
                "costs: expected {k} sets of ({m}, {m}) transition and ({m},) standby costs"
            ));
        }
        check_costs(trans)?;
        check_costs(standby)?;
        let mut c0 = vec![0.0; k * m];
        for s in 0..k {
            for b in 0..m {
                c0[b * k + s] = standby[s * m + b];
            }
        }
        Ok(Costs {
            sets: k,
            width: k,
            m,
            trans: interleave(&[trans], k, m),
            standby: c0,
        })
    }

    /// From `(K, M, M)` transition costs for each approach, row-major: Approach 2's cost of a
    /// command depends on the formation before it.
    pub fn paired(
        k: usize,
        m: usize,
        trans: &[f64],
        standby_trans: &[f64],
    ) -> Result<Self, ScenarioError> {
        if k == 0 || trans.len() != k * m * m || standby_trans.len() != k * m * m {
            return err(format!(
                "costs: expected {k} sets of ({m}, {m}) transition costs for each approach"
            ));
        }
        check_costs(trans)?;
        check_costs(standby_trans)?;
        Ok(Costs {
            sets: k,
            width: 2 * k,
            m,
            trans: interleave(&[trans, standby_trans], k, m),
            standby: vec![0.0; k * m],
        })
    }

    /// Whether Approach 2 has transition costs (t_0 varies by scenario).
    pub fn is_paired(&self) -> bool {
        self.width > self.sets
    }

    /// Values per scenario: K, or 2K when paired (`t_p` then `t_0` per set).
    pub fn width(&self) -> usize {
        self.width
    }

    /// The number of cost sets K.
    pub fn k(&self) -> usize {
        self.sets
    }

    #[inline]
    fn tr(&self, a: u8, b: u8) -> &[f64] {
        let i = (a as usize * self.m + b as usize) * self.width;
        &self.trans[i..i + self.width]
    }

    /// Approach 2's mission time per cost set with a standby vector: `t_0 = sum_k c0[h_k]`
    /// (independent of the order; zeros when paired, where it varies).
    pub fn t0(&self, p: &Problem) -> Vec<f64> {
        let k = self.sets;
        let mut t0 = vec![0.0; k];
        for (b, &n) in p.counts.iter().enumerate() {
            let row = &self.standby[b * k..(b + 1) * k];
            t0.iter_mut().zip(row).for_each(|(t, c)| *t += n as f64 * c);
        }
        t0
    }

    /// Fresh statistics, one per cost set.
    fn fresh_stats(&self, p: &Problem, h: &HistSpec) -> Vec<Stats> {
        if self.is_paired() {
            (0..self.sets).map(|_| Stats::new_paired(h)).collect()
        } else {
            self.t0(p).iter().map(|&t0| Stats::new(t0, h)).collect()
        }
    }

    /// Exact mean of `t_p` over all scenarios (SPEC 3): a uniform shuffle of H is uniform over
    /// the distinct scenarios, so only the expected transition counts matter. Paired: `width`
    /// values, the means of `t_p` then of `t_0`.
    pub fn mean_tp(&self, p: &Problem) -> Vec<f64> {
        let l = p.len() as f64;
        let ms = p.starts.len() as f64;
        let mut mean = vec![0.0; self.width];
        for &s in &p.starts {
            for (a, &na) in p.counts.iter().enumerate() {
                for (k, c) in self.tr(s, a as u8).iter().enumerate() {
                    mean[k] += na as f64 / l / ms * c;
                }
            }
        }
        for (a, &na) in p.counts.iter().enumerate() {
            for (b, &nb) in p.counts.iter().enumerate() {
                let pairs = na as f64 * (nb as f64 - if a == b { 1.0 } else { 0.0 });
                for (k, c) in self.tr(a as u8, b as u8).iter().enumerate() {
                    mean[k] += pairs / l * c;
                }
            }
        }
        mean
    }
}

/// Matrices `(K, M, M)` row-major, one after another, as `[(a * m + b) * width + column]`.
fn interleave(parts: &[&[f64]], k: usize, m: usize) -> Vec<f64> {
    let width = k * parts.len();
    let mut t = vec![0.0; width * m * m];
    for (p, part) in parts.iter().enumerate() {
        for s in 0..k {
            for ab in 0..m * m {
                t[ab * width + p * k + s] = part[s * m * m + ab];
            }
        }
    }
    t
}

/// Below this `t_p` counts as 0 (pathological): `1/t_p` of a subnormal overflows.
const MIN_TP: f64 = f64::MIN_POSITIVE;

/// Histogram of `Delta_time` on `[lo, hi)` with `bins` equal bins plus an underflow and an
/// overflow bin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistSpec {
    pub lo: f64,
    pub hi: f64,
    pub bins: usize,
}

/// Streaming statistics of one cost set over scenarios. With `t_0` fixed, per scenario only
/// sums of `t_p` and of `1/t_p` are kept (and the histogram): `Delta = 1 - t_0/t_p` gives the
/// Delta statistics from them, and Delta grows with `t_p`, so its extremes come from those of
/// `t_p`. With `t_0` varying (paired costs), `t_0` and Delta get sums and extremes of their own.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    /// Approach 2's time when fixed; 0 when it varies (see `t0_sum`).
    pub t0: f64,
    pub varying: bool,
    pub t0_sum: f64,
    pub t0_min: f64,
    pub t0_max: f64,
    d_sum: f64,
    d_sq_sum: f64,
    d_min: f64,
    d_max: f64,
    pub count: u64,
    /// Scenarios with `t_p = 0`: no command moves the UAV; left out of the Delta statistics.
    pub pathological: u64,
    pub tp_sum: f64,
    pub tp_sq_sum: f64,
    pub tp_min: f64,
    pub tp_max: f64,
    /// Smallest positive `t_p`.
    pub tp_min_pos: f64,
    pub inv_sum: f64,
    pub inv_sq_sum: f64,
    /// Scenarios where Approach 2 is faster (`t_0 < t_p`).
    pub faster: u64,
    /// Histogram of Delta: `[underflow, bins..., overflow]`.
    pub hist: Vec<u64>,
    bin_a: f64,
    bin_b: f64,
    bin_scale: f64,
    hist_top: f64,
    hist_hi: f64,
}

impl Stats {
    pub fn new(t0: f64, h: &HistSpec) -> Self {
        let bin_scale = h.bins as f64 / (h.hi - h.lo);
        Stats {
            t0,
            varying: false,
            t0_sum: 0.0,
            t0_min: t0,
            t0_max: t0,
            d_sum: 0.0,
            d_sq_sum: 0.0,
            d_min: f64::INFINITY,
            d_max: f64::NEG_INFINITY,
            count: 0,
            pathological: 0,
            tp_sum: 0.0,
            tp_sq_sum: 0.0,
            tp_min: f64::INFINITY,
            tp_max: f64::NEG_INFINITY,
            tp_min_pos: f64::INFINITY,
            inv_sum: 0.0,
            inv_sq_sum: 0.0,
            faster: 0,
            hist: vec![0; h.bins + 2],
            bin_a: 1.0 + (1.0 - h.lo) * bin_scale,
            bin_b: t0 * bin_scale,
            bin_scale,
            hist_top: h.bins as f64,
            hist_hi: h.hi,
        }
    }

    /// Statistics for scenarios whose `t_0` varies (paired costs).
    pub fn new_paired(h: &HistSpec) -> Self {
        Stats {
            varying: true,
            t0_min: f64::INFINITY,
            t0_max: f64::NEG_INFINITY,
            ..Stats::new(0.0, h)
        }
    }

    /// One scenario with its own `t_0`.
    #[inline(always)]
    fn record_pair(&mut self, tp: f64, t0: f64) {
        // Plain comparisons, as in `record_uncounted`: costs are never NaN.
        self.count += 1;
        self.tp_sum += tp;
        self.tp_sq_sum += tp * tp;
        if tp < self.tp_min {
            self.tp_min = tp;
        }
        if tp > self.tp_max {
            self.tp_max = tp;
        }
        self.t0_sum += t0;
        if t0 < self.t0_min {
            self.t0_min = t0;
        }
        if t0 > self.t0_max {
            self.t0_max = t0;
        }
        self.faster += (t0 < tp) as u64;
        if tp >= MIN_TP {
            let inv = 1.0 / tp;
            let d = 1.0 - t0 * inv;
            if tp < self.tp_min_pos {
                self.tp_min_pos = tp;
            }
            self.d_sum += d;
            self.d_sq_sum += d * d;
            if d < self.d_min {
                self.d_min = d;
            }
            if d > self.d_max {
                self.d_max = d;
            }
            let pos = (self.bin_a - self.bin_scale * t0 * inv)
                .max(0.0)
                .min(self.hist_top);
            let over = (d > self.hist_hi) as usize;
            self.hist[pos as i64 as usize + over] += 1;
        } else {
            self.pathological += 1;
        }
    }

    #[inline(always)]
    fn record(&mut self, tp: f64) {
        self.count += 1;
        self.record_uncounted(tp);
    }

    /// `record` without the count, for runs whose length is added at once.
    #[inline(always)]
    fn record_uncounted(&mut self, tp: f64) {
        self.tp_sum += tp;
        self.tp_sq_sum += tp * tp;
        // Plain comparisons (t_p is never NaN): new extremes are rare, so these branches are cheap.
        if tp < self.tp_min {
            self.tp_min = tp;
        }
        if tp > self.tp_max {
            self.tp_max = tp;
        }
        self.faster += (self.t0 < tp) as u64;
        if tp >= MIN_TP {
            let inv = 1.0 / tp;
            self.inv_sum += inv;
            self.inv_sq_sum += inv * inv;
            if tp < self.tp_min_pos {
                self.tp_min_pos = tp;
            }
            // Bin 1 + (Delta - lo) * scale with Delta = 1 - t_0/t_p, clamped, no branches: bin 0
            // is the underflow (Delta < lo), the last bin is closed (Delta = hi counts in it, as
            // in numpy) and the one after it is the overflow (Delta > hi).
            let pos = (self.bin_a - self.bin_b * inv).max(0.0).min(self.hist_top);
            let over = (1.0 - self.t0 * inv > self.hist_hi) as usize;
            self.hist[pos as i64 as usize + over] += 1;
        } else {
            self.pathological += 1;
        }
    }

    pub fn merge(&mut self, o: &Stats) {
        self.t0_sum += o.t0_sum;
        self.t0_min = self.t0_min.min(o.t0_min);
        self.t0_max = self.t0_max.max(o.t0_max);
        self.d_sum += o.d_sum;
        self.d_sq_sum += o.d_sq_sum;
        self.d_min = self.d_min.min(o.d_min);
        self.d_max = self.d_max.max(o.d_max);
        self.count += o.count;
        self.pathological += o.pathological;
        self.tp_sum += o.tp_sum;
        self.tp_sq_sum += o.tp_sq_sum;
        self.tp_min = self.tp_min.min(o.tp_min);
        self.tp_max = self.tp_max.max(o.tp_max);
        self.tp_min_pos = self.tp_min_pos.min(o.tp_min_pos);
        self.inv_sum += o.inv_sum;
        self.inv_sq_sum += o.inv_sq_sum;
        self.faster += o.faster;
        self.hist.iter_mut().zip(&o.hist).for_each(|(a, b)| *a += b);
    }

    /// Scenarios in the Delta statistics (all but the pathological ones).
    pub fn regular(&self) -> u64 {
        self.count - self.pathological
    }

    /// `sum Delta = n - t_0 sum 1/t_p` (fixed `t_0`).
    pub fn delta_sum(&self) -> f64 {
        if self.varying {
            return self.d_sum;
        }
        self.regular() as f64 - self.t0 * self.inv_sum
    }

    /// `sum Delta^2 = n - 2 t_0 sum 1/t_p + t_0^2 sum 1/t_p^2` (fixed `t_0`).
    pub fn delta_sq_sum(&self) -> f64 {
        if self.varying {
            return self.d_sq_sum;
        }
        self.regular() as f64 - 2.0 * self.t0 * self.inv_sum + self.t0 * self.t0 * self.inv_sq_sum
    }

    pub fn delta_min(&self) -> f64 {
        if self.varying {
            return self.d_min;
        }
        1.0 - self.t0 / self.tp_min_pos
    }

    pub fn delta_max(&self) -> f64 {
        if self.varying {
            return self.d_max;
        }
        1.0 - self.t0 / self.tp_max
    }

    /// Mean of Approach 2's time over the scenarios.
    pub fn t0_mean(&self) -> f64 {
        if self.varying {
            self.t0_sum / self.count as f64
        } else {
            self.t0
        }
    }
}

fn check_hist(h: &HistSpec) -> Result<(), ScenarioError> {
    if !(h.lo.is_finite() && h.hi.is_finite() && h.lo < h.hi) || h.bins == 0 {
        return err(format!(
            "histogram: needs finite lo < hi and at least one bin, got [{}, {}) with {} bins",
            h.lo, h.hi, h.bins
        ));
    }
    Ok(())
}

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
/// What the enumeration feeds: one scenario (its sequence and `t_p` per cost set), or a run of
/// scenarios that share the time `acc` of a prefix and differ in their last three commands
/// (`tails`, cost-set values of each ordering one after another; no sequences).
trait Sink {
    fn one(&mut self, seq: &[u8], tp: &[f64]);
    fn many(&mut self, acc: &[f64], tails: &[f64]);
}

/// Statistics per cost set.
struct StatsSink(Vec<Stats>);

impl StatsSink {
    /// One scenario's values: `t_p` per set, then `t_0` per set when they vary.
    #[inline]
    fn record(&mut self, vals: &[f64]) {
        let k = self.0.len();
        if vals.len() > k {
            for (s, st) in self.0.iter_mut().enumerate() {
                st.record_pair(vals[s], vals[k + s]);
            }
        } else {
            self.0
                .iter_mut()
                .zip(vals)
                .for_each(|(st, &t)| st.record(t));
        }
    }
}

impl Sink for StatsSink {
    fn one(&mut self, _seq: &[u8], tp: &[f64]) {
        self.record(tp);
    }

    fn many(&mut self, acc: &[f64], tails: &[f64]) {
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

    fn many(&mut self, acc: &[f64], tails: &[f64]) {
        for tail in tails.chunks_exact(acc.len()) {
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
            let mut sorted = [0u8; 4];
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

/// Every way to finish from formation `last` with the last `r` commands (r = 3 or 4) left, by
/// the multiset of those commands: the time of each ordering per cost set. The enumeration's
/// last `r` levels become a loop over a short array, shared by every prefix that leaves the
/// same commands.
struct TailTable {
    m: usize,
    k: usize,
    r: usize,
    /// Index of the first tail of key `last m^r + (sorted commands in base m)`, and the count.
    first: Vec<u32>,
    len: Vec<u8>,
    vals: Vec<f64>,
}

impl TailTable {
    /// None when even the 3-command table would be large (many formations or cost sets): the
    /// enumeration then runs to the leaves.
    fn new(p: &Problem, c: &Costs) -> Option<Self> {
        const MAX_KEYS: usize = 1 << 18;
        let (m, k) = (p.m, c.width);
        let fits = |r: usize| {
            p.len() >= r
                && m.checked_pow(r as u32 + 1)
                    .is_some_and(|keys| keys <= MAX_KEYS)
        };
        let r = [4usize, 3].into_iter().find(|&r| fits(r))?;
        if k > 16 {
            return None;
        }
        let keys = m.pow(r as u32 + 1);
        let mut t = TailTable {
            m,
            k,
            r,
            first: vec![0; keys],
            len: vec![0; keys],
            vals: vec![],
        };
        let mut multiset = vec![0u8; r];
        loop {
            for last in 0..m as u8 {
                let key = t.key(last, &multiset);
                t.first[key] = (t.vals.len() / k) as u32;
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
                    t.len[key] += 1;
                    if !next_permutation(&mut perm) {
                        break;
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
    fn tails(&self, last: u8, sorted: &[u8]) -> &[f64] {
        let key = self.key(last, sorted);
        let from = self.first[key] as usize * self.k;
        &self.vals[from..from + self.len[key] as usize * self.k]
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

/// Exhaustive statistics of the given tasks, one `Stats` per cost set.
pub fn evaluate_tasks(
    p: &Problem,
    c: &Costs,
    tasks: &[Task],
    h: &HistSpec,
) -> Result<Vec<Stats>, ScenarioError> {
    check_hist(h)?;
    let fresh = || c.fresh_stats(p, h);
    let tails = TailTable::new(p, c);
    let per_task: Vec<Vec<Stats>> = tasks
        .par_iter()
        .map(|task| {
            let mut sink = StatsSink(fresh());
            for_each_scenario(p, c, task, tails.as_ref(), &mut sink);
            sink.0
        })
        .collect();
    // Merge in task order: the result does not depend on the thread count.
    let mut total = fresh();
    for stats in &per_task {
        total.iter_mut().zip(stats).for_each(|(a, b)| a.merge(b));
    }
    Ok(total)
}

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

/// Monte Carlo statistics from `samples` uniform scenarios (uniform start, uniform shuffle of
/// H), reproducible from `seed` whatever the thread count.
pub fn monte_carlo(
    p: &Problem,
    c: &Costs,
    samples: u64,
    seed: u64,
    h: &HistSpec,
) -> Result<Vec<Stats>, ScenarioError> {
    check_hist(h)?;
    Ok(seeded_chunks(
        samples,
        seed,
        || c.fresh_stats(p, h),
        |rng, n, sink| {
            let mut seq = p.sorted.clone();
            let mut tp = vec![0.0; c.width];
            for _ in 0..n {
                let start = p.starts[rng.random_range(0..p.starts.len())];
                seq.shuffle(rng);
                tp.iter_mut().for_each(|t| *t = 0.0);
                let mut prev = start;
                for &x in &seq {
                    tp.iter_mut().zip(c.tr(prev, x)).for_each(|(t, s)| *t += s);
                    prev = x;
                }
                sink.record(&tp);
            }
        },
    ))
}

/// Monte Carlo in chunks of 2^14 draws, each chunk with an RNG seeded from `seed` and its
/// index, merged in chunk order: reproducible whatever the thread count. `draw(rng, n, sink)`
/// records `n` samples.
fn seeded_chunks(
    samples: u64,
    seed: u64,
    fresh: impl Fn() -> Vec<Stats> + Sync,
    draw: impl Fn(&mut StdRng, u64, &mut StatsSink) + Sync,
) -> Vec<Stats> {
    const CHUNK: u64 = 1 << 14;
    let per_chunk: Vec<Vec<Stats>> = (0..samples.div_ceil(CHUNK))
        .into_par_iter()
        .map(|chunk| {
            let mut rng = StdRng::seed_from_u64(seed ^ chunk.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let mut sink = StatsSink(fresh());
            draw(&mut rng, CHUNK.min(samples - chunk * CHUNK), &mut sink);
            sink.0
        })
        .collect();
    let mut total = fresh();
    for stats in &per_chunk {
        total.iter_mut().zip(stats).for_each(|(a, b)| a.merge(b));
    }
    total
}

/// Check a row-stochastic `m x m` matrix (row-major): entries finite and >= 0, rows summing to 1.
pub fn check_transition(t: &[f64], m: usize) -> Result<(), ScenarioError> {
    if t.len() != m * m {
        return err(format!(
            "transition: expected ({m}, {m}) probabilities, got {} values",
            t.len()
        ));
    }
    for (a, row) in t.chunks(m).enumerate() {
        if let Some(b) = row.iter().position(|p| !(p.is_finite() && *p >= 0.0)) {
            return err(format!(
                "transition[{a}][{b}]: a probability must be finite and >= 0, got {}",
                row[b]
            ));
        }
        let sum: f64 = row.iter().sum();
        if (sum - 1.0).abs() > 1e-9 {
            return err(format!("transition[{a}]: the row must sum to 1, got {sum}"));
        }
    }
    Ok(())
}

/// Monte Carlo statistics of `samples` Markov command chains of `steps` commands from formation
/// `start` (SPEC 8): each command drawn from the current formation's row of `transition`.
/// Reproducible from `seed` whatever the thread count.
pub fn markov_monte_carlo(
    c: &Costs,
    transition: &[f64],
    start: usize,
    steps: usize,
    samples: u64,
    seed: u64,
    h: &HistSpec,
) -> Result<Vec<Stats>, ScenarioError> {
    check_hist(h)?;
    let m = c.m;
    check_transition(transition, m)?;
    if start >= m {
        return err(format!(
            "start: formation {} does not exist (there are {m})",
            start + 1
        ));
    }
    if steps == 0 {
        return err("steps: at least one command is needed".into());
    }
    if !c.is_paired() {
        // t_0 = sum c0[h_k] varies with the chain: Approach 2 needs its transition matrix.
        return err("costs: a Markov chain needs transition costs for both approaches".into());
    }
    // Cumulative rows, infinite from the last positive entry on: a draw at the rounding
    // limit of the row sum still lands on a formation of positive probability.
    let mut cum = vec![0.0; m * m];
    for a in 0..m {
        let row = &transition[a * m..(a + 1) * m];
        let last = row.iter().rposition(|&p| p > 0.0).unwrap_or(m - 1);
        let mut acc = 0.0;
        for b in 0..m {
            acc += row[b];
            cum[a * m + b] = if b >= last { f64::INFINITY } else { acc };
        }
    }
    let fresh = || {
        (0..c.sets)
            .map(|_| Stats::new_paired(h))
            .collect::<Vec<_>>()
    };
    Ok(seeded_chunks(samples, seed, fresh, |rng, n, sink| {
        let mut vals = vec![0.0; c.width];
        for _ in 0..n {
            vals.iter_mut().for_each(|v| *v = 0.0);
            let mut prev = start;
            for _ in 0..steps {
                let u: f64 = rng.random();
                let row = &cum[prev * m..(prev + 1) * m];
                let next = row.iter().position(|&q| u < q).unwrap_or(m - 1);
                vals.iter_mut()
                    .zip(c.tr(prev as u8, next as u8))
                    .for_each(|(v, s)| *v += s);
                prev = next;
            }
            sink.record(&vals);
        }
    }))
}
