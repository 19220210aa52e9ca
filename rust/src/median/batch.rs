//! Batches of point sets: their checks, their chunks (progress and Ctrl-C between them), their
//! threads, and the choice between four sets in flight ([`super::lanes`]) and one at a time.

use super::answers::{Answers, ColumnsMut, BLOCK_MAX};
#[cfg(target_arch = "x86_64")]
use super::lanes;
use super::{
    check_dimensions, check_options, no_points, solve_one, Options, Sets, Solution, Weights, Work,
};
use crate::error::{Error, Result};
use crate::parallel::Run;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Dyn, U2, U3};
use rayon::prelude::*;

/// Sets per chunk of a batch: after each chunk the progress callback runs (Ctrl-C, progress).
pub const CHUNK_SETS: usize = 1 << 16;

/// `n` unset solutions, written by `run`'s threads when it has several: the pages of a large
/// batch's result are first touched there, in parallel, not one after another in the caller.
pub fn unset_solutions(n: usize, run: &Run) -> Result<Vec<Solution>> {
    if !run.is_parallel() {
        return Ok(vec![Solution::UNSET; n]);
    }
    run.install(|| {
        (0..n)
            .into_par_iter()
            .with_min_len(COLUMN_SETS)
            .map(|_| Solution::UNSET)
            .collect()
    })
}

/// Sets per task of [`unset_solutions`].
const COLUMN_SETS: usize = 4096;

/// A set's index in the batch and its error: a batch reports the first bad set's.
type SetError = (usize, Error);

/// The error of the first bad set among some sets' outcomes.
fn first_error(errors: impl Iterator<Item = SetError>) -> std::result::Result<(), SetError> {
    errors.min_by_key(|(i, _)| *i).map_or(Ok(()), Err)
}

/// Sets per block of the one-set path (a thread's task).
const ONE_SET_BLOCK: usize = 64;

/// Solve the sets of `points` and `weights`, sets `first..first + x.len() / d` of a batch of
/// `n_sets` (the indices that messages name), writing each answer in place.
#[allow(clippy::too_many_arguments)]
fn batch_impl<D: Dim + Copy + Send + Sync>(
    dim: D,
    points: &[f64],
    weights: Weights,
    linear: &[f64],
    m: usize,
    opts: &Options,
    (first, n_sets): (usize, usize),
    x: &mut [f64],
    segment: &mut [f64],
    out: Answers,
    parallel: bool,
) -> std::result::Result<(), SetError>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    let d = dim.value();
    let single = n_sets == 1;
    type Item<'a> = (usize, ((&'a mut [f64], &'a mut [f64]), Answers<'a>));
    let block = |work: &mut Work<D>, (b, ((xs, ss), answers)): Item| {
        answers.with_block(|sols| {
            for (i, ((xi, si), sol)) in xs
                .chunks_mut(d)
                .zip(ss.chunks_mut(2 * d))
                .zip(sols.iter_mut())
                .enumerate()
            {
                let i = b * ONE_SET_BLOCK + i;
                let k = first + i;
                let set = if single { None } else { Some(k) };
                let pts = &points[i * m * d..(i + 1) * m * d];
                *sol = solve_one(work, pts, weights.of(i, m), linear, set, opts, xi, si)
                    .map_err(|e| (k, e))?;
            }
            Ok(())
        })
    };
    let pieces = out.pieces(ONE_SET_BLOCK);
    if parallel && x.len() > d {
        let errors = x
            .par_chunks_mut(ONE_SET_BLOCK * d)
            .zip(segment.par_chunks_mut(ONE_SET_BLOCK * 2 * d))
            .zip(pieces.into_par_iter())
            .enumerate()
            .map_init(|| Work::new(dim), block)
            .filter_map(std::result::Result::err)
            .collect::<Vec<_>>();
        first_error(errors.into_iter())
    } else {
        let mut work = Work::new(dim);
        let items = x
            .chunks_mut(ONE_SET_BLOCK * d)
            .zip(segment.chunks_mut(ONE_SET_BLOCK * 2 * d))
            .zip(pieces);
        items
            .enumerate()
            .try_for_each(|item| block(&mut work, item))
    }
}

#[cfg(target_arch = "x86_64")]
/// Sets per block of the lanes kernel (each block runs on one thread, four sets in flight).
const LANES_BLOCK: usize = BLOCK_MAX;

/// The sets of `points` and `weights` by the lanes kernel, in blocks: sets `first..first +
/// x.len() / D` of their batch (for messages).
#[cfg(target_arch = "x86_64")]
#[allow(clippy::too_many_arguments)]
fn lanes_batch<const D: usize>(
    points: &[f64],
    weights: Weights,
    linear: &[f64],
    m: usize,
    opts: &Options,
    first: usize,
    x: &mut [f64],
    segment: &mut [f64],
    out: Answers,
    parallel: bool,
) -> std::result::Result<(), SetError> {
    type Item<'a> = (usize, ((&'a mut [f64], &'a mut [f64]), Answers<'a>));
    let block = |(b, ((xs, ss), answers)): Item| {
        let sets = b * LANES_BLOCK..b * LANES_BLOCK + answers.len();
        answers.with_block(|sols| {
            lanes::solve_block::<D>(
                &points[sets.start * m * D..sets.end * m * D],
                weights.span(sets.clone(), m),
                linear,
                m,
                opts,
                first + sets.start,
                xs,
                ss,
                sols,
            )
            .0
        })
    };
    let pieces = out.pieces(LANES_BLOCK);
    if parallel {
        let errors = x
            .par_chunks_mut(LANES_BLOCK * D)
            .zip(segment.par_chunks_mut(LANES_BLOCK * 2 * D))
            .zip(pieces.into_par_iter())
            .enumerate()
            .map(block)
            .filter_map(std::result::Result::err)
            .collect::<Vec<_>>();
        first_error(errors.into_iter())
    } else {
        let blocks = x
            .chunks_mut(LANES_BLOCK * D)
            .zip(segment.chunks_mut(LANES_BLOCK * 2 * D))
            .zip(pieces);
        first_error(
            blocks
                .enumerate()
                .map(block)
                .filter_map(std::result::Result::err),
        )
    }
}

/// The checks of a batch before it is solved: the options, `m` and `d`, the buffers' sizes for
/// the `n_sets` answers, the weights' and the linear term's. Returns `n_sets`.
pub fn check_batch(sets: &Sets, linear: &[f64], opts: &Options, x_len: usize) -> Result<usize> {
    let Sets {
        points,
        weights,
        m,
        d,
    } = *sets;
    check_options(opts)?;
    if m == 0 {
        return Err(no_points());
    }
    check_dimensions(d)?;
    let n_sets = x_len / d;
    if x_len != n_sets * d || points.len() != n_sets * m * d {
        return Err(Error::new(
            "points",
            format!("buffer sizes do not match {n_sets} sets of {m} points in {d} dimensions"),
        ));
    }
    let wlen_ok = match weights {
        Weights::Equal => true,
        Weights::Shared(w) => w.len() == m,
        Weights::PerSet(w) => w.len() == n_sets * m,
    };
    if !wlen_ok {
        return Err(Error::new(
            "weights",
            format!("expected {m} weights per set"),
        ));
    }
    if !(linear.is_empty() || linear.len() == d) {
        return Err(Error::new("linear", format!("expected {d} numbers")));
    }
    let ln = linear.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(ln < 1.0) {
        return Err(Error::new(
            "linear",
            format!("its length must be below 1 (got {ln}): the objective would be unbounded"),
        ));
    }
    Ok(n_sets)
}

/// Weighted geometric median of each set of a batch.
///
/// `x` receives `(n_sets, d)` and `segment` `(n_sets, 2, d)` (both ends equal to `x` when the
/// minimizer is unique). The sets run in chunks of [`CHUNK_SETS`] on `run`'s threads, with its
/// progress after each chunk. On bad input the error of the first bad set is returned.
pub fn geometric_median_batch(
    sets: Sets,
    opts: &Options,
    x: &mut [f64],
    segment: &mut [f64],
    run: Run,
) -> Result<Vec<Solution>> {
    fermat_weber_batch(sets, &[], opts, x, segment, run)
}

/// The geometric median with a linear term, `min_x sum_j w_j |P_j - x| + W linear . x`
/// (`W = sum_j w_j`, `|linear| < 1`, one `linear` of length `d` for every set, or empty for
/// none): the scaled form of the time-optimal standby point. Collinear and closed forms do not
/// apply with a linear term, and the minimizer may leave the hull of the points.
pub fn fermat_weber_batch(
    sets: Sets,
    linear: &[f64],
    opts: &Options,
    x: &mut [f64],
    segment: &mut [f64],
    run: Run,
) -> Result<Vec<Solution>> {
    let n_sets = check_batch(&sets, linear, opts, x.len())?;
    let mut sols = unset_solutions(n_sets, &run)?;
    fermat_weber_into(
        sets,
        linear,
        opts,
        x,
        segment,
        Answers::Solutions(&mut sols),
        run,
    )?;
    Ok(sols)
}

/// [`geometric_median_batch`] with the answers' fields written to `columns` (each of the
/// batch's length) instead of a vector of solutions: the caller's arrays are written in
/// place by the threads that solve the sets.
pub fn geometric_median_columns(
    sets: Sets,
    opts: &Options,
    x: &mut [f64],
    segment: &mut [f64],
    columns: ColumnsMut,
    run: Run,
) -> Result<()> {
    let n_sets = check_batch(&sets, &[], opts, x.len())?;
    columns.check(n_sets)?;
    fermat_weber_into(sets, &[], opts, x, segment, Answers::Columns(columns), run)
}

/// [`fermat_weber_batch`] into `out`, for a batch its callers have checked ([`check_batch`])
/// and whose length `out` has.
fn fermat_weber_into(
    sets: Sets,
    linear: &[f64],
    opts: &Options,
    x: &mut [f64],
    segment: &mut [f64],
    out: Answers,
    mut run: Run,
) -> Result<()> {
    let n_sets = out.len();
    if segment.len() != 2 * x.len() {
        return Err(Error::new(
            "segment",
            format!("expected {} numbers", 2 * x.len()),
        ));
    }
    let Sets {
        points,
        weights,
        m,
        d,
    } = sets;
    let parallel = run.is_parallel();
    let mut first = 0;
    let chunks = x
        .chunks_mut(CHUNK_SETS * d)
        .zip(segment.chunks_mut(CHUNK_SETS * 2 * d))
        .zip(out.pieces(CHUNK_SETS));
    for ((xs, ss), out) in chunks {
        let count = out.len();
        let local = Sets {
            points: &points[first * m * d..(first + count) * m * d],
            weights: weights.span(first..first + count, m),
            m,
            d,
        };
        let chunk = || solve_span(local, linear, opts, (first, n_sets), xs, ss, out, parallel);
        run.install(chunk)?.map_err(|(_, e)| e)?;
        first += xs.len() / d;
        run.report(first as u64, n_sets as u64)?;
    }
    Ok(())
}

/// The sets of `sets`, sets `first..first + x.len() / d` of a batch of `n_sets` (the indices
/// that messages name; a batch of one set names none), solved in place: four in flight per
/// thread where the lanes apply, else one at a time.
#[allow(clippy::too_many_arguments)]
fn solve_span(
    sets: Sets,
    linear: &[f64],
    opts: &Options,
    span: (usize, usize),
    x: &mut [f64],
    segment: &mut [f64],
    out: Answers,
    parallel: bool,
) -> std::result::Result<(), SetError> {
    let Sets {
        points,
        weights,
        m,
        d,
    } = sets;
    let (first, n_sets) = span;
    match d {
        #[cfg(target_arch = "x86_64")]
        2 if lanes::applies(m, d, n_sets) => lanes_batch::<2>(
            points, weights, linear, m, opts, first, x, segment, out, parallel,
        ),
        #[cfg(target_arch = "x86_64")]
        3 if lanes::applies(m, d, n_sets) => lanes_batch::<3>(
            points, weights, linear, m, opts, first, x, segment, out, parallel,
        ),
        2 => batch_impl(
            U2, points, weights, linear, m, opts, span, x, segment, out, parallel,
        ),
        3 => batch_impl(
            U3, points, weights, linear, m, opts, span, x, segment, out, parallel,
        ),
        _ => batch_impl(
            Dyn(d),
            points,
            weights,
            linear,
            m,
            opts,
            span,
            x,
            segment,
            out,
            parallel,
        ),
    }
}

/// [`fermat_weber_batch`] of some sets of a larger batch, in the calling thread: `sets` are
/// sets `first..first + x.len() / d` of a batch of `n_sets` (`span`), the indices its
/// messages name. The answers are those of the whole batch's solve, bit for bit.
pub fn fermat_weber_span(
    sets: Sets,
    linear: &[f64],
    opts: &Options,
    span: (usize, usize),
    x: &mut [f64],
    segment: &mut [f64],
) -> Result<Vec<Solution>> {
    let count = check_batch(&sets, linear, opts, x.len())?;
    if segment.len() != 2 * x.len() || span.0 + count > span.1 {
        return Err(Error::new(
            "segment",
            format!("expected {} numbers", 2 * x.len()),
        ));
    }
    let mut sols = vec![Solution::UNSET; count];
    let out = Answers::Solutions(&mut sols);
    solve_span(sets, linear, opts, span, x, segment, out, false).map_err(|(_, e)| e)?;
    Ok(sols)
}
