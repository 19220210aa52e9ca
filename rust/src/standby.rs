//! Standby points that minimize time rather than distance (docs/model.md, "The time-optimal standby point").
//!
//! * Time objective, `min_x sum_j q_j tau(P_j - x)`: with `A = diag(V_max, sqrt(k), ...)`,
//!   `Q_j = A P_j`, `y = A x`, it is `k f = sum_j q_j |Q_j - y| - beta y_x + const`,
//!   `beta = V_l / V_max` per unit weight: a Fermat–Weber problem with a linear term, solved
//!   by [`crate::median::fermat_weber_batch`] with its own vertex test and certificate.
//! * With acceleration the objective is not convex: candidates are the data points and the
//!   convex optimum, each refined by a compass search; the best local optimum is returned.
//! * Formation level: `min_X sum_b q_b max_i tau_i(P_ib - x_i)`, convex in all the UAVs'
//!   points together at constant speed, solved as a cone program by [`crate::conic`]. Where the
//!   model is not convex (an acceleration) [`formation_standby`] descends a log-sum-exp
//!   smoothing of the max with a shrinking temperature from a given start, keeping the best
//!   point by the exact objective.
//! * The time-optimal batch runs in pieces of sets (`time_batch`).

use crate::error::Result;
use crate::median::{check_batch, Options, Sets};
use crate::motion::{safe_scale, Speeds};
use crate::parallel::Run;
use rayon::prelude::*;

/// `tau` (or the acceleration profile) summed with weights: the expected switch time from `x`.
pub fn expected_time(points: &[f64], q: &[f64], x: &[f64], speeds: &Speeds) -> f64 {
    if speeds.acceleration().is_none() {
        if let Some(t) = small_expected_time(points, q, x, speeds) {
            return t;
        }
        // Constant-speed times are homogeneous: a set whose offsets are subnormal (or near
        // overflow) is summed at unit scale and scaled back once, so the sum is not made of
        // subnormal terms, each rounded to a few bits.
        let largest = points
            .chunks(x.len())
            .flat_map(|p| p.iter().zip(x).map(|(a, b)| (a - b).abs()))
            .fold(0.0f64, f64::max);
        let s = safe_scale(largest);
        if s != 1.0 {
            let unit = |d: &[f64]| speeds.switch_time(&d.iter().map(|v| v / s).collect::<Vec<_>>());
            return s * expected(points, q, x, &unit);
        }
    }
    weighted_sum(points, q, x, |d| speeds.switch_time(d))
}

/// The most points and coordinates of a set whose constant-speed expected time takes
/// [`small_expected_time`].
const SMALL_POINTS: usize = 32;
const SMALL_DIMENSIONS: usize = 4;

/// [`expected_time`] at constant speed of a small set whose displacements need no scaling
/// (each one's largest component within 1e-150..1e150, or 0): the move times four at a time
/// ([`Speeds::switch_times_split`]), summed as [`expected_time`] sums them, so the same bits.
/// None for any other set.
fn small_expected_time(points: &[f64], q: &[f64], x: &[f64], speeds: &Speeds) -> Option<f64> {
    let mut small = SmallSet::new();
    if !small.weigh(q) {
        return None;
    }
    small.expected_time(points, x, speeds)
}

/// The larger of `m` and `v`, `m` when `v` is NaN: `f64::max` for the non-negative numbers
/// and NaNs it is used on here, as a plain comparison (f64::max must also order signed zeros).
#[inline(always)]
fn larger(m: f64, v: f64) -> f64 {
    if v > m {
        v
    } else {
        m
    }
}

/// A small set's weights relative to the largest (subnormal weights would underflow in their
/// products) and their sum, as [`expected`] computes them, and the buffers of its move times:
/// reused from set to set (a batch keeps one per thread).
#[derive(Clone)]
struct SmallSet {
    rel: [f64; SMALL_POINTS],
    dx: [f64; SMALL_POINTS],
    lateral2: [f64; SMALL_POINTS],
    t: [f64; SMALL_POINTS],
    m: usize,
    largest: f64,
    sum: f64,
}

impl SmallSet {
    fn new() -> SmallSet {
        SmallSet {
            rel: [0.0; SMALL_POINTS],
            dx: [0.0; SMALL_POINTS],
            lateral2: [0.0; SMALL_POINTS],
            t: [0.0; SMALL_POINTS],
            m: 0,
            largest: 0.0,
            sum: 0.0,
        }
    }

    /// Takes a set's weights; false when it has more than [`SMALL_POINTS`].
    fn weigh(&mut self, q: &[f64]) -> bool {
        if q.len() > SMALL_POINTS {
            return false;
        }
        self.largest = q.iter().fold(0.0f64, |m, &w| larger(m, w));
        for (r, w) in self.rel.iter_mut().zip(q) {
            *r = w / self.largest;
        }
        self.m = q.len();
        self.sum = self.rel[..q.len()].iter().sum();
        true
    }

    /// [`small_expected_time`] of the weighed set's `points` from `x`.
    fn expected_time(&mut self, points: &[f64], x: &[f64], speeds: &Speeds) -> Option<f64> {
        let (d, m) = (x.len(), self.m);
        if d == 0 || d > SMALL_DIMENSIONS || points.len() != m * d {
            return None;
        }
        for (j, p) in points.chunks_exact(d).enumerate() {
            let mut diff = [0.0; SMALL_DIMENSIONS];
            let mut largest = 0.0f64;
            for a in 0..d {
                diff[a] = p[a] - x[a];
                largest = larger(largest, diff[a].abs());
            }
            if !((1e-150..=1e150).contains(&largest) || largest == 0.0) {
                return None;
            }
            self.dx[j] = diff[0];
            self.lateral2[j] = diff[1..d].iter().map(|v| v * v).sum();
        }
        let t = &mut self.t[..m];
        speeds.switch_times_split(&self.dx[..m], &self.lateral2[..m], t);
        let sum: f64 = t.iter().zip(&self.rel).map(|(t, w)| w * t).sum();
        Some(sum / self.sum)
    }
}

/// Any switch time `time(P_j - x)` summed with weights `q`, per unit weight.
pub fn expected(points: &[f64], q: &[f64], x: &[f64], time: &dyn Fn(&[f64]) -> f64) -> f64 {
    weighted_sum(points, q, x, time)
}

/// [`expected`] for any `time` (inlined where it is known: the batches call it per set).
#[inline]
fn weighted_sum(points: &[f64], q: &[f64], x: &[f64], time: impl Fn(&[f64]) -> f64) -> f64 {
    let d = x.len();
    // Weights relative to the largest: subnormal weights would underflow in their products.
    let largest = q.iter().fold(0.0f64, |m, &w| m.max(w));
    let total: f64 = q.iter().map(|w| w / largest).sum();
    // Small dimensions on the stack: no allocation per set.
    let mut small = [0.0; 4];
    let mut large = Vec::new();
    let diff = if d <= small.len() {
        &mut small[..d]
    } else {
        large.resize(d, 0.0);
        &mut large[..]
    };
    points
        .chunks(d)
        .zip(q)
        .map(|(p, &w)| {
            diff.iter_mut()
                .zip(p)
                .zip(x)
                .for_each(|((o, a), b)| *o = a - b);
            (w / largest) * time(diff)
        })
        .sum::<f64>()
        / total
}

/// [`expected_time`] of each set of a batch from its point in `x` (`n_sets x d`), in parallel
/// on `run`'s threads.
pub fn expected_time_batch(sets: Sets, x: &[f64], speeds: &Speeds, run: Run) -> Result<Vec<f64>> {
    let n_sets = check_batch(&sets, &[], &Options::default(), x.len())?;
    let Sets {
        points,
        weights,
        m,
        d,
    } = sets;
    let ones = vec![1.0; m];
    let one = |(i, t): (usize, &mut f64)| {
        let pts = &points[i * m * d..(i + 1) * m * d];
        let q = weights.of(i, m).unwrap_or(&ones);
        *t = expected_time(pts, q, &x[i * d..(i + 1) * d], speeds);
    };
    let mut out = vec![0.0; n_sets];
    let parallel = run.is_parallel();
    run.install(|| {
        if parallel {
            out.par_iter_mut()
                .enumerate()
                .with_min_len(1024)
                .for_each(one);
        } else {
            out.iter_mut().enumerate().for_each(one);
        }
    })?;
    Ok(out)
}

/// Rounds of a compass search at most. Halving from 5 % of the span to 1e-10 of it takes 29
/// rounds, every move strictly decreases the objective and stays in the search box (so at
/// most about 60 moves an axis per step size); the cap bounds the loop whatever rounding does.
const COMPASS_ROUNDS: usize = 100_000;

/// Compass search from `x` within the box `[lo, hi]` (per axis): the best of +-step along
/// each axis, halving the step when none improves, until it is below `tol` (or
/// [`COMPASS_ROUNDS`] rounds).
fn compass(
    f: &dyn Fn(&[f64]) -> f64,
    x: &mut [f64],
    (lo, hi): (&[f64], &[f64]),
    mut step: f64,
    tol: f64,
) -> f64 {
    let mut fx = f(x);
    let mut trial = x.to_vec();
    for _ in 0..COMPASS_ROUNDS {
        if !(step > tol) {
            break;
        }
        let mut moved = false;
        for a in 0..x.len() {
            for sign in [1.0, -1.0] {
                trial.copy_from_slice(x);
                trial[a] += sign * step;
                if !(trial[a] >= lo[a] && trial[a] <= hi[a]) {
                    continue;
                }
                let ft = f(&trial);
                if ft < fx {
                    fx = ft;
                    x.copy_from_slice(&trial);
                    moved = true;
                    // The other sign leads back to where this step came from, which was
                    // worse: not evaluated again.
                    break;
                }
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    fx
}

/// Standby point of one set with the acceleration profile (not convex): see [`local_standby`].
pub fn accel_standby(
    points: &[f64],
    q: &[f64],
    d: usize,
    speeds: &Speeds,
    start: &[f64],
) -> (Vec<f64>, f64) {
    local_standby(points, q, d, start, &|diff| speeds.switch_time(diff), 1e-10)
}

/// Standby point of one set for a switch time that is not convex in the displacement (the
/// acceleration profile, turn-aware times): the data points and `start` (a convex optimum)
/// are refined by compass search on the expected `time`, down to steps of `rtol` times the
/// set's span; returns the best point and its expected time. A local optimum among those
/// candidates.
pub fn local_standby(
    points: &[f64],
    q: &[f64],
    d: usize,
    start: &[f64],
    time: &dyn Fn(&[f64]) -> f64,
    rtol: f64,
) -> (Vec<f64>, f64) {
    let search = Search::new(points, q, d, start, time);
    let mut best = (start.to_vec(), f64::INFINITY);
    for cand in search.candidates() {
        let found = search.refine(cand, 0.05, rtol);
        if found.1 < best.1 {
            best = found;
        }
    }
    best
}

/// Step (share of the span) down to which [`screened_standby`] searches from every candidate.
const SCREEN_STEP: f64 = 0.01;

/// [`local_standby`] for a costly `time` (the aircraft model's plans): every candidate is
/// searched down to steps of [`SCREEN_STEP`] of the span, and only the `keep` best go on to
/// `rtol`. About a third of the evaluations; the same answer unless a candidate that trails
/// at 1 % of the span overtakes after it.
pub fn screened_standby(
    points: &[f64],
    q: &[f64],
    d: usize,
    start: &[f64],
    time: &dyn Fn(&[f64]) -> f64,
    rtol: f64,
    keep: usize,
) -> (Vec<f64>, f64) {
    screened(points, q, d, start, &|y: &[f64], _| time(y), rtol, keep)
}

/// [`screened_standby`] with `time(d, refining)`: the screening may be coarser.
#[allow(clippy::too_many_arguments)]
fn screened(
    points: &[f64],
    q: &[f64],
    d: usize,
    start: &[f64],
    time: &dyn Fn(&[f64], bool) -> f64,
    rtol: f64,
    keep: usize,
) -> (Vec<f64>, f64) {
    let coarse = SCREEN_STEP.max(rtol);
    let screen = |y: &[f64]| time(y, false);
    let search = Search::new(points, q, d, start, &screen);
    let mut found: Vec<(Vec<f64>, f64)> = search
        .candidates()
        .map(|cand| search.refine(cand, 0.05, coarse))
        .collect();
    // Ascending expected time; NaN (never expected: times are +inf when unplannable) last.
    found.sort_by(|a, b| a.1.total_cmp(&b.1));
    let fine = |y: &[f64]| time(y, true);
    let search = Search::new(points, q, d, start, &fine);
    let mut best = (start.to_vec(), f64::INFINITY);
    for (x, _) in found.iter().take(keep.max(1)) {
        let refined = search.refine(x, coarse, rtol);
        if refined.1 < best.1 {
            best = refined;
        }
    }
    best
}

/// [`screened_standby`] for `sets` sets at once (`points` `(sets, M, D)`, `q` `(sets, M)`,
/// `starts` `(sets, D)`), the sets in parallel. `time()` makes the time function of one
/// set's searches, `(d, refining)`: the screening (`false`) may be coarser than the
/// refinement (`true`), which goes on with the same function (so a plan map learns from
/// every candidate of its set, in one order). `stop()` ends the work early (None then).
#[allow(clippy::too_many_arguments)]
pub fn screened_standby_sets<T: Fn(&[f64], bool) -> f64>(
    points: &[f64],
    q: &[f64],
    d: usize,
    starts: &[f64],
    time: &(dyn Fn() -> T + Sync),
    rtol: f64,
    keep: usize,
    stop: &(dyn Fn() -> bool + Sync),
) -> Option<Vec<(Vec<f64>, f64)>> {
    let sets = starts.len() / d.max(1);
    let m = q.len().checked_div(sets).unwrap_or(0);
    (0..sets)
        .into_par_iter()
        .map(|i| {
            if stop() {
                return None;
            }
            let f = time();
            Some(screened(
                &points[i * m * d..(i + 1) * m * d],
                &q[i * m..(i + 1) * m],
                d,
                &starts[i * d..(i + 1) * d],
                &f,
                rtol,
                keep,
            ))
        })
        .collect()
}

/// A set's compass searches: its objective, span and search box.
struct Search<'a> {
    points: &'a [f64],
    q: &'a [f64],
    d: usize,
    start: &'a [f64],
    time: &'a dyn Fn(&[f64]) -> f64,
    span: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl<'a> Search<'a> {
    fn new(
        points: &'a [f64],
        q: &'a [f64],
        d: usize,
        start: &'a [f64],
        time: &'a dyn Fn(&[f64]) -> f64,
    ) -> Self {
        let span = points
            .chunks(d)
            .flat_map(|a| {
                points
                    .chunks(d)
                    .map(move |b| a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum::<f64>())
            })
            .fold(0.0f64, f64::max)
            .sqrt()
            .max(1e-300);
        // The search stays within a span of the slots' bounding box (and of the start).
        let bound = |pick: fn(f64, f64) -> f64, margin: f64| -> Vec<f64> {
            (0..d)
                .map(|a| points.chunks(d).map(|p| p[a]).fold(start[a], pick) + margin)
                .collect()
        };
        let (lo, hi) = (bound(f64::min, -span), bound(f64::max, span));
        Search {
            points,
            q,
            d,
            start,
            time,
            span,
            lo,
            hi,
        }
    }

    /// The start, then each data point.
    fn candidates(&self) -> impl Iterator<Item = &'a [f64]> {
        std::iter::once(self.start).chain(self.points.chunks(self.d))
    }

    /// Compass search from `x` with steps from `first` down to `last` (shares of the span).
    fn refine(&self, x: &[f64], first: f64, last: f64) -> (Vec<f64>, f64) {
        let f = |y: &[f64]| expected(self.points, self.q, y, self.time);
        let mut x = x.to_vec();
        let fx = compass(
            &f,
            &mut x,
            (&self.lo, &self.hi),
            first * self.span,
            last * self.span,
        );
        (x, fx)
    }
}

/// Objective of the formation-level standby: `sum_b q_b max_i tau_i(P_ib - x_i)` over
/// formations b, with `slots` `(N, M, D)` and `x` `(N, D)`; `q` sums to 1.
pub fn formation_time(
    slots: &[f64],
    q: &[f64],
    x: &[f64],
    n: usize,
    m: usize,
    d: usize,
    speeds: &Speeds,
) -> f64 {
    let mut diff = vec![0.0; d];
    (0..m)
        .map(|b| {
            let worst = (0..n)
                .map(|i| {
                    let p = &slots[(i * m + b) * d..(i * m + b + 1) * d];
                    diff.iter_mut()
                        .zip(p)
                        .zip(&x[i * d..(i + 1) * d])
                        .for_each(|((o, a), c)| *o = a - c);
                    speeds.move_time(&diff)
                })
                .fold(0.0f64, f64::max);
            q[b] * worst
        })
        .sum()
}

/// Gradient of `tau` at displacement `d`: `(V_l e_x + (V_max^2 d_x, k d_lat) / root) / k`.
fn tau_gradient(d: &[f64], speeds: &Speeds, out: &mut [f64]) {
    let (vl, vm) = (speeds.leader(), speeds.max());
    let k = vm * vm - vl * vl;
    let lat2: f64 = d[1..].iter().map(|v| v * v).sum();
    let root = (vm * vm * d[0] * d[0] + k * lat2).sqrt();
    if root == 0.0 {
        out.iter_mut().for_each(|o| *o = 0.0);
        return;
    }
    out[0] = (vl + vm * vm * d[0] / root) / k;
    for a in 1..d.len() {
        out[a] = d[a] / root;
    }
}

/// Formation-level standby points `(N, D)`, starting from `x` (the per-UAV choice) and never
/// worse than it on `formation_time`: returns the objective at the returned points.
pub fn formation_standby(
    slots: &[f64],
    q: &[f64],
    n: usize,
    m: usize,
    d: usize,
    speeds: &Speeds,
    x: &mut [f64],
) -> f64 {
    let exact = |x: &[f64]| formation_time(slots, q, x, n, m, d, speeds);
    let mut best_f = exact(x);
    let mut best = x.to_vec();
    let mut cur = x.to_vec();
    let mut temp = 0.05 * best_f.max(1e-300);
    let (mut taus, mut grad, mut g1) = (vec![0.0; n], vec![0.0; n * d], vec![0.0; d]);
    let mut diff = vec![0.0; d];
    // Smoothed objective and its gradient at temperature `temp`.
    let mut smooth = |x: &[f64], temp: f64, grad: &mut [f64]| -> f64 {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let mut total = 0.0;
        for b in 0..m {
            for i in 0..n {
                let p = &slots[(i * m + b) * d..(i * m + b + 1) * d];
                diff.iter_mut()
                    .zip(p)
                    .zip(&x[i * d..(i + 1) * d])
                    .for_each(|((o, a), c)| *o = a - c);
                taus[i] = speeds.move_time(&diff);
            }
            let top = taus.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let z: f64 = taus.iter().map(|t| ((t - top) / temp).exp()).sum();
            total += q[b] * (top + temp * z.ln());
            for i in 0..n {
                let weight = q[b] * ((taus[i] - top) / temp).exp() / z;
                let p = &slots[(i * m + b) * d..(i * m + b + 1) * d];
                diff.iter_mut()
                    .zip(p)
                    .zip(&x[i * d..(i + 1) * d])
                    .for_each(|((o, a), c)| *o = a - c);
                tau_gradient(&diff, speeds, &mut g1);
                // d tau(P - x) / dx = -grad tau.
                grad[i * d..(i + 1) * d]
                    .iter_mut()
                    .zip(&g1)
                    .for_each(|(g, v)| *g -= weight * v);
            }
        }
        total
    };
    let speed_scale = speeds.max() + speeds.leader();
    for _stage in 0..12 {
        let mut step = best_f * speed_scale; // a step of the order of the distances
        for _ in 0..200 {
            let f0 = smooth(&cur, temp, &mut grad);
            let gn2: f64 = grad.iter().map(|g| g * g).sum();
            if gn2 == 0.0 {
                break;
            }
            // Armijo backtracking along -grad.
            let mut accepted = false;
            let mut trial = cur.clone();
            let mut scratch = vec![0.0; n * d];
            for _ in 0..60 {
                trial
                    .iter_mut()
                    .zip(&cur)
                    .zip(&grad)
                    .for_each(|((t, c), g)| *t = c - step * g);
                if smooth(&trial, temp, &mut scratch) <= f0 - 0.25 * step * gn2 {
                    accepted = true;
                    break;
                }
                step *= 0.5;
            }
            if !accepted {
                break;
            }
            cur.copy_from_slice(&trial);
            let fe = exact(&cur);
            if fe < best_f {
                best_f = fe;
                best.copy_from_slice(&cur);
            }
            step *= 2.0;
        }
        temp *= 0.25;
    }
    x.copy_from_slice(&best);
    best_f
}

mod time_batch;
pub use time_batch::{time_standby_batch, time_standby_columns};

#[cfg(test)]
mod tests;
