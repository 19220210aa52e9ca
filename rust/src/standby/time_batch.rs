//! The time-optimal batch: pieces of sets centred, scaled, solved by the Fermat–Weber lanes
//! and taken back, with each set's expected time at its returned point.

use super::{accel_standby, expected_time, larger, SMALL_DIMENSIONS};
use crate::error::{Error, Result};
use crate::median::{
    check_batch, fermat_weber_span, unset_solutions, Answers, ColumnsMut, Options, Sets, Solution,
    Status, Weights, BLOCK_MAX, CHUNK_SETS,
};
use crate::motion::Speeds;
use crate::parallel::Run;
use rayon::prelude::*;

/// Sets per piece of the time-optimal batch (see [`time_standby_batch`]).
const PIECE_SETS: usize = 256;
// A piece's answers are one block of the batch's (`Answers::with_block`).
const _: () = assert!(PIECE_SETS <= BLOCK_MAX);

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

    /// The weights of the piece's `n` sets (`weights` of the piece's own, `ones` for equal
    /// ones) relative to each set's largest, and their sums: each step over every set of the
    /// piece before the next.
    fn weigh(&mut self, n: usize, weights: Weights, ones: &[f64]) {
        let m = self.m;
        let mut largest = [0.0; PIECE_SETS];
        for (k, l) in largest[..n].iter_mut().enumerate() {
            let q = weights.of(k, m).unwrap_or(ones);
            *l = q.iter().fold(0.0f64, |m, &w| larger(m, w));
        }
        for (k, rel) in self.rel[..n * m].chunks_exact_mut(m).enumerate() {
            let q = weights.of(k, m).unwrap_or(ones);
            for (r, w) in rel.iter_mut().zip(q) {
                *r = w / largest[k];
            }
        }
        for (k, rel) in self.rel[..n * m].chunks_exact(m).enumerate() {
            self.sum[k] = rel.iter().sum();
            self.total[k] = self.sum[k] * largest[k];
        }
    }

    /// Set `k` of the piece: its points and returned point `x` (`D` as in
    /// [`centre_and_scale`]); after [`PieceTimes::weigh`].
    #[inline(always)]
    fn take<const D: usize>(&mut self, k: usize, points: &[f64], x: &[f64]) {
        let (m, d) = (self.m, if D == 0 { x.len() } else { D });
        let x = &x[..d];
        let span = k * m..(k + 1) * m;
        let mut in_range = d <= SMALL_DIMENSIONS;
        if in_range {
            let rows = self.dx[span.clone()]
                .iter_mut()
                .zip(&mut self.lateral2[span]);
            for ((dx, lateral2), p) in rows.zip(points.chunks_exact(d)) {
                let p = &p[..d];
                let mut diff = [0.0; SMALL_DIMENSIONS];
                let mut most = 0.0f64;
                for a in 0..d {
                    diff[a] = p[a] - x[a];
                    most = larger(most, diff[a].abs());
                }
                in_range &= (1e-150..=1e150).contains(&most) || most == 0.0;
                *dx = diff[0];
                // As `sum()` adds the squares (from -0.0: the same bits as from 0.0 here).
                let mut lat = 0.0;
                for v in &diff[1..d] {
                    lat += v * v;
                }
                *lateral2 = lat;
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
    let (scale, centre) = (&scale[..d], &centre[..d]);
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
    let mut sols = unset_solutions(n_sets, &run)?;
    time_standby_into(sets, speeds, opts, x, Answers::Solutions(&mut sols), run)?;
    Ok(sols)
}

/// [`time_standby_batch`] with the answers' fields written to `columns` (each of the batch's
/// length): the caller's arrays are written in place by the threads that solve the sets.
pub fn time_standby_columns(
    sets: Sets,
    speeds: &Speeds,
    opts: &Options,
    x: &mut [f64],
    columns: ColumnsMut,
    run: Run,
) -> Result<()> {
    let n_sets = check_batch(&sets, &[], opts, x.len())?;
    columns.check(n_sets)?;
    time_standby_into(sets, speeds, opts, x, Answers::Columns(columns), run)
}

/// [`time_standby_batch`] into `out`, for a batch its callers have checked ([`check_batch`])
/// and whose length `out` has.
fn time_standby_into(
    sets: Sets,
    speeds: &Speeds,
    opts: &Options,
    x: &mut [f64],
    out: Answers,
    run: Run,
) -> Result<()> {
    let n_sets = out.len();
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
    let batch = TimeBatch {
        points,
        weights,
        m,
        d,
        scale,
        linear,
        opts,
        n_sets,
        constant,
        lipschitz,
        seconds,
        ones,
    };
    // With an acceleration, each constant-speed optimum of a piece is refined in the piece.
    let refine = |i: usize, xi: &mut [f64], sol: &mut Solution| {
        let q = weights.values(i, m);
        let (best, time) = accel_standby(&points[i * m * d..(i + 1) * m * d], &q, d, speeds, xi);
        xi.copy_from_slice(&best);
        sol.fun = time;
        sol.gap = f64::NAN;
        sol.vertex = -1;
    };
    let accel = speeds.acceleration().is_some();
    let piece = |scratch: &mut Scratch, (p, (xs, answers)): (usize, (&mut [f64], Answers))| {
        answers.with_block(|sols| {
            batch.piece(scratch, p, xs, sols)?;
            if accel {
                for (k, (xi, sol)) in xs.chunks_mut(d).zip(sols.iter_mut()).enumerate() {
                    refine(p * PIECE_SETS + k, xi, sol);
                }
            }
            Ok(())
        })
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
    for (xs, out) in x.chunks_mut(CHUNK_SETS * d).zip(out.pieces(CHUNK_SETS)) {
        let first_piece = done / PIECE_SETS;
        let count = out.len();
        let errors: Vec<(usize, Error)> = run.install(|| {
            let pieces = xs
                .chunks_mut(PIECE_SETS * d)
                .zip(out.pieces(PIECE_SETS))
                .enumerate()
                .map(|(p, data)| (first_piece + p, data));
            if parallel {
                let pieces: Vec<_> = pieces.collect();
                pieces
                    .into_par_iter()
                    .map_init(scratch, piece)
                    .filter_map(std::result::Result::err)
                    .collect()
            } else {
                let mut s = scratch();
                pieces
                    .map(|data| piece(&mut s, data))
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
    Ok(())
}

/// What every piece of a time-optimal batch shares (see [`time_standby_batch`]).
struct TimeBatch<'a> {
    points: &'a [f64],
    weights: Weights<'a>,
    m: usize,
    d: usize,
    /// The axes' scales, the linear term and the options of the scaled problem.
    scale: Vec<f64>,
    linear: Vec<f64>,
    opts: &'a Options,
    n_sets: usize,
    /// The constant-speed model, the Lipschitz constant of tau and seconds per unit of the
    /// scaled objective.
    constant: Speeds,
    lipschitz: f64,
    seconds: f64,
    ones: Vec<f64>,
}

impl TimeBatch<'_> {
    /// Piece `p` of the batch (its points `xs`, its solutions `out`): centred, solved and
    /// taken back while it is in the cache (a pass over the whole batch for each step would go
    /// to memory three times).
    fn piece(
        &self,
        scratch: &mut Scratch,
        p: usize,
        xs: &mut [f64],
        out: &mut [Solution],
    ) -> std::result::Result<(), (usize, Error)> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            return unsafe { self.piece_avx2(scratch, p, xs, out) };
        }
        self.piece_any(scratch, p, xs, out)
    }

    /// [`TimeBatch::piece`] compiled for AVX2 (no fused multiply-adds: the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn piece_avx2(
        &self,
        scratch: &mut Scratch,
        p: usize,
        xs: &mut [f64],
        out: &mut [Solution],
    ) -> std::result::Result<(), (usize, Error)> {
        self.piece_any(scratch, p, xs, out)
    }

    /// [`TimeBatch::piece`] with the loops over coordinates unrolled where `d` is 2 or 3.
    #[inline(always)]
    fn piece_any(
        &self,
        scratch: &mut Scratch,
        p: usize,
        xs: &mut [f64],
        out: &mut [Solution],
    ) -> std::result::Result<(), (usize, Error)> {
        match self.d {
            2 => self.piece_of::<2>(scratch, p, xs, out),
            3 => self.piece_of::<3>(scratch, p, xs, out),
            _ => self.piece_of::<0>(scratch, p, xs, out),
        }
    }

    /// [`TimeBatch::piece`] for `D` coordinates (0: `self.d`, not known at compile time).
    #[inline(always)]
    fn piece_of<const D: usize>(
        &self,
        scratch: &mut Scratch,
        p: usize,
        xs: &mut [f64],
        out: &mut [Solution],
    ) -> std::result::Result<(), (usize, Error)> {
        let d = if D == 0 { self.d } else { D };
        let TimeBatch {
            points,
            weights,
            m,
            d: _,
            ref scale,
            ref linear,
            opts,
            n_sets,
            ref constant,
            lipschitz,
            seconds,
            ref ones,
        } = *self;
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
            centre_and_scale::<D>(set, scale, centre, q);
        }
        let scaled = Sets {
            points: q_pts,
            weights: weights.span(sets.clone(), m),
            m,
            d,
        };
        let segment = &mut scratch.segment[..2 * xs.len()];
        let solved = fermat_weber_span(scaled, linear, opts, (sets.start, n_sets), xs, segment)
            .map_err(|e| (p, e))?;
        // Back to the caller's frame, each set's weights relative to the largest, and its
        // displacements from its point; then the piece's move times in one vector loop.
        let times = &mut scratch.times;
        times.weigh(out.len(), weights.span(sets.clone(), m), ones);
        for (k, ((xi, sol), solved)) in xs.chunks_mut(d).zip(out.iter_mut()).zip(solved).enumerate()
        {
            *sol = solved;
            let i = sets.start + k;
            let pts = &points[i * m * d..(i + 1) * m * d];
            let centre = &centres[k * d..(k + 1) * d];
            // The rounding of each coordinate; its length from the largest (far from the
            // origin the roundings' squares would overflow).
            let shift = &mut scratch.shift[..d];
            shift.fill(0.0);
            let scale = &scale[..d];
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
            times.take::<D>(k, pts, xi);
        }
        let n = out.len() * m;
        constant.switch_times_split(&times.dx[..n], &times.lateral2[..n], &mut times.t[..n]);
        for (k, (xi, sol)) in xs.chunks(d).zip(out.iter_mut()).enumerate() {
            let i = sets.start + k;
            sol.fun = match times.expected(k) {
                Some(t) => t,
                None => {
                    let pts = &points[i * m * d..(i + 1) * m * d];
                    expected_time(pts, weights.of(i, m).unwrap_or(ones), xi, constant)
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
    }
}
