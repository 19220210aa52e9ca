//! Standby points that minimize time rather than distance (docs/model.md, "The time-optimal standby point").
//!
//! * Time objective, `min_x sum_j q_j tau(P_j - x)`: with `A = diag(V_max, sqrt(k), ...)`,
//!   `Q_j = A P_j`, `y = A x`, it is `k f = sum_j q_j |Q_j - y| - beta y_x + const`,
//!   `beta = V_l / V_max` per unit weight: a Fermat–Weber problem with a linear term, solved
//!   by [`crate::median::fermat_weber_batch`] with its own vertex test and certificate.
//! * With acceleration the objective is not convex: candidates are the data points and the
//!   convex optimum, each refined by a compass search; the best local optimum is returned.
//! * Formation level: `min_X sum_b q_b max_i tau_i(P_ib - x_i)`, convex in all the UAVs'
//!   points together; minimized by gradient descent on a log-sum-exp smoothing of the max with
//!   a shrinking temperature, keeping the best point by the exact objective, from the per-UAV
//!   time-optimal points.

use crate::error::Error;
use crate::error::Result;
use crate::median::{check_batch, fermat_weber_span, Options, Sets, Solution, Status, CHUNK_SETS};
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

/// Sets per piece of the time-optimal batch (see [`time_standby_batch`]).
const PIECE_SETS: usize = 256;

/// A thread's buffers for the pieces of the time-optimal batch.
struct Scratch {
    times: PieceTimes,
    centres: Vec<f64>,
    q_pts: Vec<f64>,
    segment: Vec<f64>,
    shift: Vec<f64>,
}

/// The expected times of a piece of the time-optimal batch at its returned points, as
/// [`expected_time`] computes them to the bit: each set's weights relative to the largest and
/// its displacements, then every move time of the piece in one vector loop
/// ([`Speeds::switch_times_split`]), then each set's weighted sum. A set whose displacements
/// need scaling (see [`small_expected_time`]) is left to [`expected_time`].
struct PieceTimes {
    m: usize,
    rel: Vec<f64>,
    dx: Vec<f64>,
    lateral2: Vec<f64>,
    t: Vec<f64>,
    /// Per set: the sum of its relative weights, its total weight, whether its displacements
    /// are in range, and the rounding of its returned point.
    sum: Vec<f64>,
    total: Vec<f64>,
    in_range: Vec<bool>,
    shift_length: Vec<f64>,
}

impl PieceTimes {
    fn new(sets: usize, m: usize) -> PieceTimes {
        PieceTimes {
            m,
            rel: vec![0.0; sets * m],
            dx: vec![0.0; sets * m],
            lateral2: vec![0.0; sets * m],
            t: vec![0.0; sets * m],
            sum: vec![0.0; sets],
            total: vec![0.0; sets],
            in_range: vec![false; sets],
            shift_length: vec![0.0; sets],
        }
    }

    /// Set `k` of the piece: its points, weights and returned point `x`.
    fn take(&mut self, k: usize, points: &[f64], q: &[f64], x: &[f64]) {
        let (m, d) = (self.m, x.len());
        let span = k * m..(k + 1) * m;
        let largest = q.iter().fold(0.0f64, |m, &w| larger(m, w));
        for (r, w) in self.rel[span.clone()].iter_mut().zip(q) {
            *r = w / largest;
        }
        self.sum[k] = self.rel[span.clone()].iter().sum();
        self.total[k] = self.sum[k] * largest;
        let mut in_range = d <= SMALL_DIMENSIONS;
        if in_range {
            let rows = self.dx[span.clone()]
                .iter_mut()
                .zip(&mut self.lateral2[span]);
            for ((dx, lateral2), p) in rows.zip(points.chunks_exact(d)) {
                let mut diff = [0.0; SMALL_DIMENSIONS];
                let mut most = 0.0f64;
                for a in 0..d {
                    diff[a] = p[a] - x[a];
                    most = larger(most, diff[a].abs());
                }
                in_range &= (1e-150..=1e150).contains(&most) || most == 0.0;
                *dx = diff[0];
                *lateral2 = diff[1..d].iter().map(|v| v * v).sum();
            }
        }
        self.in_range[k] = in_range;
    }

    /// Set `k`'s expected time once the move times are in, or None when it was out of range.
    fn expected(&self, k: usize) -> Option<f64> {
        let span = k * self.m..(k + 1) * self.m;
        let sum: f64 = self.t[span.clone()]
            .iter()
            .zip(&self.rel[span])
            .map(|(t, w)| w * t)
            .sum();
        self.in_range[k].then_some(sum / self.sum[k])
    }
}

/// The middle of the bounding box of a set of points of `centre.len()` coordinates, into
/// `centre`, and the points less it times `scale` (per axis), into `out`; `D` is the number of
/// coordinates when known at compile time (the loops are then unrolled), or 0.
#[inline(always)]
fn centre_and_scale<const D: usize>(
    set: &[f64],
    scale: &[f64],
    centre: &mut [f64],
    out: &mut [f64],
) {
    let d = if D == 0 { centre.len() } else { D };
    if D == 0 {
        for (a, c) in centre.iter_mut().enumerate() {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in set.chunks_exact(d) {
                // Comparisons, not f64::min/max: a NaN coordinate is the solver's to report.
                lo = if p[a] < lo { p[a] } else { lo };
                hi = if p[a] > hi { p[a] } else { hi };
            }
            // Halves first: the midpoint of -1e308 and 1e308 stays finite.
            *c = lo / 2.0 + hi / 2.0;
        }
    } else {
        // The same, in one pass over the set's rows (D independent chains).
        let (mut lo, mut hi) = ([f64::INFINITY; D], [f64::NEG_INFINITY; D]);
        for p in set.chunks_exact(D) {
            for a in 0..D {
                lo[a] = if p[a] < lo[a] { p[a] } else { lo[a] };
                hi[a] = if p[a] > hi[a] { p[a] } else { hi[a] };
            }
        }
        for a in 0..D {
            centre[a] = lo[a] / 2.0 + hi[a] / 2.0;
        }
    }
    for (o, p) in out.chunks_exact_mut(d).zip(set.chunks_exact(d)) {
        for a in 0..d {
            o[a] = (p[a] - centre[a]) * scale[a];
        }
    }
}

/// Time-optimal standby points of `n_sets` sets: the points `x`, and per set the solver's
/// solution, its `fun` replaced by the expected time and its `gap` converted to seconds (both
/// per unit weight). With an acceleration in `speeds` each constant-speed optimum is refined by
/// [`accel_standby`] (no certificate: `gap` NaN, `vertex` -1). `run` as in
/// [`crate::median::geometric_median_batch`].
pub fn time_standby_batch(
    sets: Sets,
    speeds: &Speeds,
    opts: &Options,
    x: &mut [f64],
    run: Run,
) -> Result<Vec<Solution>> {
    let n_sets = check_batch(&sets, &[], opts, x.len())?;
    let Sets {
        points,
        weights,
        m,
        d,
    } = sets;
    let (vl, vm) = (speeds.leader(), speeds.max());
    let constant = Speeds::new(vl, vm, None)?;
    // Scaled by A / V_max = diag(1, sqrt(1 - r^2)), r = V_l / V_max (no squares of the speeds,
    // so no overflow), after centring each set on the middle of its bounding box: scaling raw
    // coordinates far from the origin would round away the set's own spread.
    let r = vl / vm;
    let lateral = ((1.0 - r) * (1.0 + r)).sqrt();
    let scale: Vec<f64> = (0..d).map(|a| if a == 0 { 1.0 } else { lateral }).collect();
    let mut linear = vec![0.0; d];
    linear[0] = -r;
    // Seconds per unit of the scaled objective, and the Lipschitz constant of tau (its
    // steepest direction is straight behind, at V_max - V_l).
    let seconds = 1.0 / (vm * (1.0 - r) * (1.0 + r));
    let lipschitz = 1.0 / (vm * (1.0 - r));
    let ones = vec![1.0; m];
    let mut sols = vec![Solution::UNSET; n_sets];
    // A piece of sets at a time, centred, solved and taken back while it is in the cache (a
    // pass over the whole batch for each step would go to memory three times).
    let piece = |scratch: &mut Scratch, (p, (xs, out)): (usize, (&mut [f64], &mut [Solution]))| {
        let sets = p * PIECE_SETS..p * PIECE_SETS + out.len();
        let raw = &points[sets.start * m * d..sets.end * m * d];
        let (centres, q_pts) = (
            &mut scratch.centres[..out.len() * d],
            &mut scratch.q_pts[..raw.len()],
        );
        for (k, (centre, q)) in centres
            .chunks_mut(d)
            .zip(q_pts.chunks_mut(m * d))
            .enumerate()
        {
            let set = &raw[k * m * d..(k + 1) * m * d];
            match d {
                2 => centre_and_scale::<2>(set, &scale, centre, q),
                3 => centre_and_scale::<3>(set, &scale, centre, q),
                _ => centre_and_scale::<0>(set, &scale, centre, q),
            }
        }
        let scaled = Sets {
            points: q_pts,
            weights: weights.span(sets.clone(), m),
            m,
            d,
        };
        let segment = &mut scratch.segment[..2 * xs.len()];
        let solved = fermat_weber_span(scaled, &linear, opts, (sets.start, n_sets), xs, segment)
            .map_err(|e| (p, e))?;
        // Back to the caller's frame, each set's weights relative to the largest, and its
        // displacements from its point; then the piece's move times in one vector loop.
        let times = &mut scratch.times;
        for (k, ((xi, sol), solved)) in xs.chunks_mut(d).zip(out.iter_mut()).zip(solved).enumerate()
        {
            *sol = solved;
            let i = sets.start + k;
            let pts = &points[i * m * d..(i + 1) * m * d];
            let centre = &centres[k * d..(k + 1) * d];
            // The rounding of each coordinate; its length from the largest (far from the
            // origin the roundings' squares would overflow).
            let shift = &mut scratch.shift;
            shift.fill(0.0);
            if sol.vertex >= 0 {
                // The caller's data point exactly, not a round trip through the scaling.
                let v = sol.vertex as usize;
                xi.copy_from_slice(&pts[v * d..(v + 1) * d]);
            } else {
                for a in 0..d {
                    let local = xi[a] / scale[a];
                    xi[a] = local + centre[a];
                    shift[a] = ((xi[a] - centre[a]) - local).abs();
                }
            }
            let most = shift.iter().fold(0.0f64, |m, &e| m.max(e));
            times.shift_length[k] = if (1e-150..=1e150).contains(&most) {
                shift.iter().map(|e| e * e).sum::<f64>().sqrt()
            } else if most > 0.0 {
                most * shift.iter().map(|e| (e / most).powi(2)).sum::<f64>().sqrt()
            } else {
                0.0
            };
            times.take(k, pts, weights.of(i, m).unwrap_or(&ones), xi);
        }
        let n = out.len() * m;
        constant.switch_times_split(&times.dx[..n], &times.lateral2[..n], &mut times.t[..n]);
        for (k, (xi, sol)) in xs.chunks(d).zip(out.iter_mut()).enumerate() {
            let i = sets.start + k;
            sol.fun = match times.expected(k) {
                Some(t) => t,
                None => {
                    let pts = &points[i * m * d..(i + 1) * m * d];
                    expected_time(pts, weights.of(i, m).unwrap_or(&ones), xi, &constant)
                }
            };
            // Adding the centre back rounds x: the gap covers the time at the returned point.
            // The solver's gap is in the caller's weights: per unit weight, scaled as above.
            let rounding = lipschitz * times.shift_length[k];
            sol.gap = sol.gap * seconds / times.total[k] + rounding;
            if sol.status == Status::Converged && rounding > opts.tol * sol.fun {
                sol.status = Status::RoundingLimit;
            }
        }
        Ok(())
    };
    let scratch = || Scratch {
        times: PieceTimes::new(PIECE_SETS, m),
        centres: vec![0.0; PIECE_SETS * d],
        q_pts: vec![0.0; PIECE_SETS * m * d],
        segment: vec![0.0; PIECE_SETS * 2 * d],
        shift: vec![0.0; d],
    };
    let parallel = run.is_parallel();
    let mut run = run;
    let mut done = 0;
    // Chunks of the batch between progress reports (and checks for an interruption).
    for (xs, out) in x
        .chunks_mut(CHUNK_SETS * d)
        .zip(sols.chunks_mut(CHUNK_SETS))
    {
        let first_piece = done / PIECE_SETS;
        let count = out.len();
        let errors: Vec<(usize, Error)> = run.install(|| {
            if parallel {
                let pieces = xs
                    .par_chunks_mut(PIECE_SETS * d)
                    .zip(out.par_chunks_mut(PIECE_SETS));
                pieces
                    .enumerate()
                    .map_init(scratch, |s, (p, piece_data)| {
                        piece(s, (first_piece + p, piece_data))
                    })
                    .filter_map(std::result::Result::err)
                    .collect()
            } else {
                let mut s = scratch();
                let pieces = xs
                    .chunks_mut(PIECE_SETS * d)
                    .zip(out.chunks_mut(PIECE_SETS));
                pieces
                    .enumerate()
                    .map(|(p, piece_data)| piece(&mut s, (first_piece + p, piece_data)))
                    .filter_map(std::result::Result::err)
                    .take(1)
                    .collect()
            }
        })?;
        // The first bad set's message: pieces are in the batch's order.
        if let Some((_, e)) = errors.into_iter().min_by_key(|(p, _)| *p) {
            return Err(e);
        }
        done += count;
        run.report(done as u64, n_sets as u64)?;
    }
    if speeds.acceleration().is_some() {
        let refine = |(i, (xi, sol)): (usize, (&mut [f64], &mut Solution))| {
            let q = weights.values(i, m);
            let (best, time) =
                accel_standby(&points[i * m * d..(i + 1) * m * d], &q, d, speeds, xi);
            xi.copy_from_slice(&best);
            sol.fun = time;
            sol.gap = f64::NAN;
            sol.vertex = -1;
        };
        run.install(|| {
            if parallel {
                x.par_chunks_mut(d)
                    .zip(sols.par_iter_mut())
                    .enumerate()
                    .for_each(refine);
            } else {
                x.chunks_mut(d)
                    .zip(sols.iter_mut())
                    .enumerate()
                    .for_each(refine);
            }
        })?;
    }
    Ok(sols)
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
    let f = |x: &[f64]| expected(points, q, x, time);
    // The search stays within a span of the slots' bounding box (and of the start).
    let bound = |pick: fn(f64, f64) -> f64, margin: f64| -> Vec<f64> {
        (0..d)
            .map(|a| points.chunks(d).map(|p| p[a]).fold(start[a], pick) + margin)
            .collect()
    };
    let (lo, hi) = (bound(f64::min, -span), bound(f64::max, span));
    let mut best = (start.to_vec(), f64::INFINITY);
    for cand in std::iter::once(start).chain(points.chunks(d)) {
        let mut x = cand.to_vec();
        let fx = compass(&f, &mut x, (&lo, &hi), 0.05 * span, rtol * span);
        if fx < best.1 {
            best = (x, fx);
        }
    }
    best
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

#[cfg(test)]
mod tests;
