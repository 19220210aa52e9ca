//! The Python bindings (`sdfast._core`): the only file that knows pyo3. It takes contiguous
//! float64 buffers that the Python layer has shaped, runs the core with the GIL released,
//! and maps core errors to `ValueError` in one place.

use crate::collision;
use crate::energy::{self, Aircraft};
use crate::kinematics::{self, Guidance, Model, State};
use crate::median::{self, MedianError, Options, Solution, Status, Weights};
use crate::motion::{map_rows, Speeds};
use crate::scenario::{self, Costs, HistSpec, Problem, Stats};
use crate::standby;
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyReadonlyArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// Sets per chunk between checks for Ctrl-C.
const CHUNK_SETS: usize = 1 << 16;

/// One field of every solution, as a numpy array.
fn column<'py, T: numpy::Element>(
    py: Python<'py>,
    sols: &[Solution],
    f: impl Fn(&Solution) -> T,
) -> Bound<'py, PyArray1<T>> {
    sols.iter().map(f).collect::<Vec<_>>().into_pyarray(py)
}

fn to_py_err(e: MedianError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Run `f` on the pool the caller asked for: None = the global pool, Some(n) = n threads.
fn with_workers<T: Send>(workers: Option<usize>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    match workers {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| {
                    PyValueError::new_err(format!("workers: cannot start {n} threads: {e}"))
                })?;
            Ok(pool.install(f))
        }
    }
}

type BatchOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<u8>>,
);

/// Geometric median of a batch: points (B, M, D), weights None, (1, M) or (B, M).
/// Returns flat arrays x (B*D), segment (B*2*D), fun, gap, nit, vertex, unique, status (B each).
#[pyfunction]
#[pyo3(signature = (points, weights, tol, max_iter, closed_form, workers))]
fn geometric_median_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    weights: Option<PyReadonlyArray2<'py, f64>>,
    tol: f64,
    max_iter: u32,
    closed_form: bool,
    workers: Option<usize>,
) -> PyResult<BatchOut<'py>> {
    let shape = points.shape();
    let (n_sets, m, d) = (shape[0], shape[1], shape[2]);
    let pts = points.as_slice()?;
    let wbuf = weights.as_ref().map(|w| w.as_slice()).transpose()?;
    let shared = weights
        .as_ref()
        .is_some_and(|w| w.shape()[0] == 1 && n_sets != 1);
    let opts = Options {
        tol,
        max_iter,
        closed_form,
    };
    let mut x = vec![0.0; n_sets * d];
    let mut segment = vec![0.0; n_sets * 2 * d];
    let mut sols: Vec<Solution> = Vec::with_capacity(n_sets);
    let parallel = workers != Some(1);
    let mut start = 0;
    while start < n_sets.max(1) {
        let end = (start + CHUNK_SETS).min(n_sets);
        let rows = wbuf.map(|w| if shared { w } else { &w[start * m..end * m] });
        let w = Weights::from_rows(rows, shared);
        let (xs, ss) = (
            &mut x[start * d..end * d],
            &mut segment[start * 2 * d..end * 2 * d],
        );
        let chunk = &pts[start * m * d..end * m * d];
        let part = py
            .detach(|| {
                with_workers(workers, || {
                    median::geometric_median_batch(chunk, w, m, d, &opts, xs, ss, parallel)
                })
            })?
            .map_err(|e| match e {
                // Report the set's index in the whole batch, not in the chunk.
                MedianError::NonFinitePoint {
                    set: Some(s),
                    point,
                } => MedianError::NonFinitePoint {
                    set: Some(s + start),
                    point,
                },
                MedianError::BadWeight {
                    set: Some(s),
                    point,
                    value,
                } => MedianError::BadWeight {
                    set: Some(s + start),
                    point,
                    value,
                },
                MedianError::ZeroWeights { set: Some(s) } => MedianError::ZeroWeights {
                    set: Some(s + start),
                },
                e => e,
            })
            .map_err(to_py_err)?;
        sols.extend(part);
        py.check_signals()?;
        if end == n_sets {
            break;
        }
        start = end;
    }
    Ok((
        x.into_pyarray(py),
        segment.into_pyarray(py),
        column(py, &sols, |s| s.fun),
        column(py, &sols, |s| s.gap),
        column(py, &sols, |s| s.nit as i64),
        column(py, &sols, |s| s.vertex),
        column(py, &sols, |s| s.unique),
        column(py, &sols, |s| s.status as u8),
    ))
}

type SingleOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    f64,
    f64,
    u32,
    i64,
    bool,
    u8,
);

/// Geometric median of one set: points (M, D), weights None or (M,). Returns
/// (x, segment (2, D), fun, gap, nit, vertex, unique, status). Small sets are fast enough
/// that the GIL stays held.
#[pyfunction]
#[pyo3(signature = (points, weights, tol, max_iter, closed_form))]
fn geometric_median_single<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    weights: Option<PyReadonlyArray1<'py, f64>>,
    tol: f64,
    max_iter: u32,
    closed_form: bool,
) -> PyResult<SingleOut<'py>> {
    let d = points.shape()[1];
    let pts = points.as_slice()?;
    let w = weights.as_ref().map(|w| w.as_slice()).transpose()?;
    let opts = Options {
        tol,
        max_iter,
        closed_form,
    };
    let run = || median::geometric_median(pts, w, d, &opts);
    let (x, segment, s) = if pts.len() > 4096 {
        py.detach(run)
    } else {
        run()
    }
    .map_err(to_py_err)?;
    let segment = Array2::from_shape_vec((2, d), segment)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((
        x.into_pyarray(py),
        segment.into_pyarray(py),
        s.fun,
        s.gap,
        s.nit,
        s.vertex,
        s.unique,
        s.status as u8,
    ))
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Leader-frame speed along each direction: directions (N, D) -> (N,).
#[pyfunction]
#[pyo3(signature = (directions, leader_speed, max_speed))]
fn relative_speed<'py>(
    py: Python<'py>,
    directions: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let speeds = Speeds::new(leader_speed, max_speed, None).map_err(value_error)?;
    let d = directions.shape()[1];
    let u = directions.as_slice()?;
    let mut out = vec![0.0; directions.shape()[0]];
    py.detach(|| map_rows(u, d, &mut out, |row| speeds.relative_speed(row)));
    Ok(out.into_pyarray(py))
}

/// Eq. 3.21's constants, in the order of `Aircraft::new`.
type AircraftArgs = (f64, f64, f64, f64, f64, f64, f64);

fn aircraft(a: AircraftArgs) -> PyResult<Aircraft> {
    Aircraft::new(a.0, a.1, a.2, a.3, a.4, a.5, a.6).map_err(value_error)
}

/// Power required (W) at each Earth speed (N,) -> (N,).
#[pyfunction]
#[pyo3(signature = (speed, constants))]
fn power_required<'py>(
    py: Python<'py>,
    speed: PyReadonlyArray1<'py, f64>,
    constants: AircraftArgs,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let ac = aircraft(constants)?;
    let v = speed.as_slice()?;
    if let Some(bad) = v.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(PyValueError::new_err(format!(
            "speed: must be finite and > 0, got {bad}"
        )));
    }
    Ok(v.iter()
        .map(|&v| ac.power(v))
        .collect::<Vec<_>>()
        .into_pyarray(py))
}

/// The speed of least power (thesis eq. 5.7).
#[pyfunction]
#[pyo3(signature = (constants,))]
fn min_power_speed(constants: AircraftArgs) -> PyResult<f64> {
    Ok(aircraft(constants)?.min_power_speed())
}

/// Energy-optimal Earth speed of each return flight: displacements (N, D) -> (N,).
#[pyfunction]
#[pyo3(signature = (displacements, leader_speed, max_speed, idle_time, constants))]
fn optimal_return_speed<'py>(
    py: Python<'py>,
    displacements: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    idle_time: f64,
    constants: AircraftArgs,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let ac = aircraft(constants)?;
    let speeds = Speeds::new(leader_speed, max_speed, None).map_err(value_error)?;
    if !(idle_time >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "idle_time: must be >= 0 (inf: no limit), got {idle_time}"
        )));
    }
    let d = displacements.shape()[1];
    let rows: Vec<&[f64]> = displacements.as_slice()?.chunks(d.max(1)).collect();
    let out: Result<Vec<f64>, _> = rows
        .iter()
        .map(|row| energy::optimal_return_speed(&ac, &speeds, row, idle_time))
        .collect();
    Ok(out.map_err(value_error)?.into_pyarray(py))
}

/// Move time of each displacement: displacements (N, D) -> (N,); trapezoidal with an acceleration.
#[pyfunction]
#[pyo3(signature = (displacements, leader_speed, max_speed, acceleration))]
fn move_time<'py>(
    py: Python<'py>,
    displacements: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    acceleration: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let speeds = Speeds::new(leader_speed, max_speed, acceleration).map_err(value_error)?;
    let d = displacements.shape()[1];
    let x = displacements.as_slice()?;
    let mut out = vec![0.0; displacements.shape()[0]];
    py.detach(|| map_rows(x, d, &mut out, |row| speeds.switch_time(row)));
    Ok(out.into_pyarray(py))
}

fn problem_and_costs(
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: &PyReadonlyArray3<'_, f64>,
    standby: &PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<(Problem, Costs)> {
    let problem = Problem::new(m, &commands, &starts).map_err(value_error)?;
    let k = trans.shape()[0];
    // (K, M) standby costs, or (K, M, M): Approach 2's own transition costs.
    let costs = if standby.ndim() == 3 {
        Costs::paired(k, m, trans.as_slice()?, standby.as_slice()?)
    } else {
        Costs::new(k, m, trans.as_slice()?, standby.as_slice()?)
    };
    let costs = costs.map_err(value_error)?;
    Ok((problem, costs))
}

fn stats_dict<'py>(py: Python<'py>, s: &Stats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t0", s.t0_mean())?;
    d.set_item("t0_min", s.t0_min)?;
    d.set_item("t0_max", s.t0_max)?;
    d.set_item("varying", s.varying)?;
    d.set_item("count", s.count)?;
    d.set_item("pathological", s.pathological)?;
    d.set_item("tp_sum", s.tp_sum)?;
    d.set_item("tp_sq_sum", s.tp_sq_sum)?;
    d.set_item("tp_min", s.tp_min)?;
    d.set_item("tp_max", s.tp_max)?;
    d.set_item("faster", s.faster)?;
    d.set_item("delta_sum", s.delta_sum())?;
    d.set_item("delta_sq_sum", s.delta_sq_sum())?;
    d.set_item("delta_min", s.delta_min())?;
    d.set_item("delta_max", s.delta_max())?;
    d.set_item("hist", s.hist.clone().into_pyarray(py))?;
    Ok(d)
}

/// Add one chunk's statistics (one per cost set) to the running total.
fn merge_into(total: &mut Option<Vec<Stats>>, part: Vec<Stats>) {
    match total.as_mut() {
        None => *total = Some(part),
        Some(all) => all.iter_mut().zip(&part).for_each(|(a, b)| a.merge(b)),
    }
}

/// Exhaustive statistics over every scenario, one dict per cost set. Runs in chunks of tasks
/// with the GIL released, checking for Ctrl-C and calling `progress(done, total)` in between.
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans, standby, hist_lo, hist_hi, bins, progress=None))]
#[allow(clippy::too_many_arguments)]
fn scenario_stats<'py>(
    py: Python<'py>,
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: PyReadonlyArray3<'py, f64>,
    standby: PyReadonlyArrayDyn<'py, f64>,
    hist_lo: f64,
    hist_hi: f64,
    bins: usize,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let (problem, costs) = problem_and_costs(m, commands, starts, &trans, &standby)?;
    let hist = HistSpec {
        lo: hist_lo,
        hi: hist_hi,
        bins,
    };
    let total = problem.count().unwrap_or(u128::MAX);
    // Small runs go in one piece; large ones in about 100 chunks for Ctrl-C and progress,
    // each with enough tasks to keep every thread busy to its end.
    let pieces = if total < 10_000_000 { 1 } else { 100 };
    let tasks = scenario::plan(&problem, 16 * rayon::current_num_threads() * pieces);
    let chunk = tasks.len().div_ceil(pieces).max(1);
    let mut merged: Option<Vec<Stats>> = None;
    let mut done: u64 = 0;
    for part in tasks.chunks(chunk) {
        let stats = py
            .detach(|| scenario::evaluate_tasks(&problem, &costs, part, &hist))
            .map_err(value_error)?;
        done += stats[0].count;
        merge_into(&mut merged, stats);
        py.check_signals()?;
        if let Some(cb) = &progress {
            cb.call1((done, total))?;
        }
    }
    let merged = merged.unwrap_or_default();
    merged.iter().map(|s| stats_dict(py, s)).collect()
}

/// Monte Carlo statistics from `samples` uniform scenarios, one dict per cost set.
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans, standby, samples, seed, hist_lo, hist_hi, bins))]
#[allow(clippy::too_many_arguments)]
fn scenario_monte_carlo<'py>(
    py: Python<'py>,
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: PyReadonlyArray3<'py, f64>,
    standby: PyReadonlyArrayDyn<'py, f64>,
    samples: u64,
    seed: u64,
    hist_lo: f64,
    hist_hi: f64,
    bins: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    const CALL: u64 = 1 << 22;
    let (problem, costs) = problem_and_costs(m, commands, starts, &trans, &standby)?;
    let hist = HistSpec {
        lo: hist_lo,
        hi: hist_hi,
        bins,
    };
    let mut merged: Option<Vec<Stats>> = None;
    let mut call = 0u64;
    while call * CALL < samples.max(1) {
        let n = CALL.min(samples - call * CALL);
        let call_seed = seed.wrapping_add(call.wrapping_mul(0xD1B5_4A32_D192_ED03));
        let stats = py
            .detach(|| scenario::monte_carlo(&problem, &costs, n, call_seed, &hist))
            .map_err(value_error)?;
        merge_into(&mut merged, stats);
        py.check_signals()?;
        call += 1;
    }
    merged
        .unwrap_or_default()
        .iter()
        .map(|s| stats_dict(py, s))
        .collect()
}

/// Monte Carlo statistics of Markov command chains, one dict per cost set (paired costs).
#[pyfunction]
#[pyo3(signature = (transition, trans, standby, start, steps, samples, seed, hist_lo, hist_hi, bins))]
#[allow(clippy::too_many_arguments)]
fn markov_monte_carlo<'py>(
    py: Python<'py>,
    transition: PyReadonlyArray2<'py, f64>,
    trans: PyReadonlyArray3<'py, f64>,
    standby: PyReadonlyArray3<'py, f64>,
    start: usize,
    steps: usize,
    samples: u64,
    seed: u64,
    hist_lo: f64,
    hist_hi: f64,
    bins: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let (k, m) = (trans.shape()[0], trans.shape()[1]);
    let costs = Costs::paired(k, m, trans.as_slice()?, standby.as_slice()?).map_err(value_error)?;
    let hist = HistSpec {
        lo: hist_lo,
        hi: hist_hi,
        bins,
    };
    let t = transition.as_slice()?;
    let stats = py
        .detach(|| scenario::markov_monte_carlo(&costs, t, start, steps, samples, seed, &hist))
        .map_err(value_error)?;
    stats.iter().map(|s| stats_dict(py, s)).collect()
}

type Separations<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn separations(py: Python<'_>, found: Vec<(f64, f64)>) -> Separations<'_> {
    let (dist, time): (Vec<f64>, Vec<f64>) = found.into_iter().unzip();
    (dist.into_pyarray(py), time.into_pyarray(py))
}

/// Least distance and its time for every pair of piecewise-linear paths: times (T,), positions
/// (T, N, D) -> (P,), (P,), pairs (0, 1), (0, 2), ...
#[pyfunction]
#[pyo3(signature = (times, positions))]
fn min_separation<'py>(
    py: Python<'py>,
    times: PyReadonlyArray1<'py, f64>,
    positions: PyReadonlyArray3<'py, f64>,
) -> PyResult<Separations<'py>> {
    let (n, d) = (positions.shape()[1], positions.shape()[2]);
    let (t, p) = (times.as_slice()?, positions.as_slice()?);
    let found = py.detach(|| collision::min_separation(t, p, n, d));
    Ok(separations(py, found))
}

/// The same for straight-line flights from (N, D) to (N, D) in durations (N,), all from time 0.
#[pyfunction]
#[pyo3(signature = (start, end, duration))]
fn straight_separation<'py>(
    py: Python<'py>,
    start: PyReadonlyArray2<'py, f64>,
    end: PyReadonlyArray2<'py, f64>,
    duration: PyReadonlyArray1<'py, f64>,
) -> PyResult<Separations<'py>> {
    let d = start.shape()[1];
    let found =
        collision::straight_separation(start.as_slice()?, end.as_slice()?, duration.as_slice()?, d);
    Ok(separations(py, found))
}

type Rows<'py> = (
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray2<u8>>,
    Bound<'py, PyArray2<f64>>,
);

/// Every scenario in order: starts (N,), sequences (N, L), t_p (N, K) (0-based formations).
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans, standby))]
fn scenario_rows<'py>(
    py: Python<'py>,
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: PyReadonlyArray3<'py, f64>,
    standby: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Rows<'py>> {
    let (problem, costs) = problem_and_costs(m, commands, starts, &trans, &standby)?;
    let (l, k) = (problem.len(), costs.width());
    let (s, seqs, tps) = py.detach(|| scenario::scenario_rows(&problem, &costs));
    let n = s.len();
    let seqs = Array2::from_shape_vec((n, l), seqs).map_err(value_error)?;
    let tps = Array2::from_shape_vec((n, k), tps).map_err(value_error)?;
    Ok((
        s.into_pyarray(py),
        seqs.into_pyarray(py),
        tps.into_pyarray(py),
    ))
}

/// Exact mean of t_p over all scenarios, per cost set (K,).
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans, standby))]
fn scenario_mean_tp<'py>(
    py: Python<'py>,
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: PyReadonlyArray3<'py, f64>,
    standby: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (problem, costs) = problem_and_costs(m, commands, starts, &trans, &standby)?;
    Ok(costs.mean_tp(&problem).into_pyarray(py))
}

type StandbyOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<u8>>,
);

/// Time-optimal standby points of a batch: points (B, M, D), weights None, (1, M) or (B, M).
/// Returns flat x (B*D), expected time, gap (s; NaN with acceleration: no certificate), nit,
/// vertex (-1 with acceleration), status.
#[pyfunction]
#[pyo3(signature = (points, weights, leader_speed, max_speed, acceleration, tol, max_iter, workers))]
#[allow(clippy::too_many_arguments)]
fn standby_time_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    weights: Option<PyReadonlyArray2<'py, f64>>,
    leader_speed: f64,
    max_speed: f64,
    acceleration: Option<f64>,
    tol: f64,
    max_iter: u32,
    workers: Option<usize>,
) -> PyResult<StandbyOut<'py>> {
    let shape = points.shape();
    let (n_sets, m, d) = (shape[0], shape[1], shape[2]);
    let pts = points.as_slice()?;
    let wbuf = weights.as_ref().map(|w| w.as_slice()).transpose()?;
    let shared = weights
        .as_ref()
        .is_some_and(|w| w.shape()[0] == 1 && n_sets != 1);
    let w = Weights::from_rows(wbuf, shared);
    let constant = Speeds::new(leader_speed, max_speed, None).map_err(value_error)?;
    let speeds = Speeds::new(leader_speed, max_speed, acceleration).map_err(value_error)?;
    let opts = Options {
        tol,
        max_iter,
        closed_form: true,
    };
    let mut x = vec![0.0; n_sets * d];
    let parallel = workers != Some(1);
    let mut sols = py
        .detach(|| {
            with_workers(workers, || {
                standby::time_standby_batch(pts, w, m, d, &constant, &opts, &mut x, parallel)
            })
        })?
        .map_err(to_py_err)?;
    if acceleration.is_some() {
        py.detach(|| {
            for (i, sol) in sols.iter_mut().enumerate() {
                let xi = &mut x[i * d..(i + 1) * d];
                let (best, time) = standby::accel_standby(
                    &pts[i * m * d..(i + 1) * m * d],
                    &w.values(i, m),
                    d,
                    &speeds,
                    xi,
                );
                xi.copy_from_slice(&best);
                sol.fun = time;
                sol.gap = f64::NAN;
                sol.vertex = -1;
            }
        });
    }
    Ok((
        x.into_pyarray(py),
        column(py, &sols, |s| s.fun),
        column(py, &sols, |s| s.gap),
        column(py, &sols, |s| s.nit as i64),
        column(py, &sols, |s| s.vertex),
        column(py, &sols, |s| s.status as u8),
    ))
}

/// Formation-level standby points from the start x0 (N, D): slots (N, M, D), probabilities
/// q (M,). Returns the points (N, D) and the expected formation switch time.
#[pyfunction]
#[pyo3(signature = (slots, q, leader_speed, max_speed, x0))]
fn standby_formation<'py>(
    py: Python<'py>,
    slots: PyReadonlyArray3<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    x0: PyReadonlyArray2<'py, f64>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, f64)> {
    let speeds = Speeds::new(leader_speed, max_speed, None).map_err(value_error)?;
    let shape = slots.shape();
    let (n, m, d) = (shape[0], shape[1], shape[2]);
    let (s, qs) = (slots.as_slice()?, q.as_slice()?);
    let mut x = x0.as_slice()?.to_vec();
    let f = py.detach(|| standby::formation_standby(s, qs, n, m, d, &speeds, &mut x));
    let x = Array2::from_shape_vec((n, d), x).map_err(value_error)?;
    Ok((x.into_pyarray(py), f))
}

/// The formation-level objective at given standby points x (N, D).
#[pyfunction]
#[pyo3(signature = (slots, q, leader_speed, max_speed, x))]
fn formation_time<'py>(
    slots: PyReadonlyArray3<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    x: PyReadonlyArray2<'py, f64>,
) -> PyResult<f64> {
    let speeds = Speeds::new(leader_speed, max_speed, None).map_err(value_error)?;
    let shape = slots.shape();
    Ok(standby::formation_time(
        slots.as_slice()?,
        q.as_slice()?,
        x.as_slice()?,
        shape[0],
        shape[1],
        shape[2],
        &speeds,
    ))
}

/// Open-loop flights: starts (B, 4) as (x, y, psi, v), turn-rate commands u (B, n), speed
/// commands (B, n), history (B, h). Returns states (B, n + 1, 3) as (x, y, psi).
#[pyfunction]
#[pyo3(signature = (starts, u, v_cmd, history, dt, delay, omega_max, v_min, v_max, accel_max))]
#[allow(clippy::too_many_arguments)]
fn integrate_batch<'py>(
    py: Python<'py>,
    starts: PyReadonlyArray2<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    v_cmd: PyReadonlyArray2<'py, f64>,
    history: PyReadonlyArray2<'py, f64>,
    dt: f64,
    delay: f64,
    omega_max: f64,
    v_min: f64,
    v_max: f64,
    accel_max: f64,
) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
    let model = Model {
        dt,
        delay,
        omega_max,
        v_min,
        v_max,
        accel_max,
    };
    let b = starts.shape()[0];
    let n = u.shape()[1];
    let s0: Vec<State> = starts
        .as_slice()?
        .chunks(4)
        .map(|r| State::new(r[0], r[1], r[2], r[3]))
        .collect();
    let (u, v, h) = (u.as_slice()?, v_cmd.as_slice()?, history.as_slice()?);
    let mut out = vec![0.0; 3 * b * (n + 1)];
    py.detach(|| kinematics::fly_batch(&model, &s0, u, v, h, &mut out))
        .map_err(value_error)?;
    // The buffer moves into numpy: no copy.
    let arr = numpy::ndarray::Array3::from_shape_vec((b, n + 1, 3), out).map_err(value_error)?;
    Ok(arr.into_pyarray(py))
}

type SwitchOut<'py> = (
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
    Vec<Bound<'py, PyArray2<f64>>>,
);

/// Simulated switches between leader-frame slots: starts and targets (B, 2). Returns arrived
/// (B,), arrival times (B,; inf when the time limit came first) and, with `record`, one
/// (steps + 1, 6) array per switch of (t, x, y, psi, v, omega) in the Earth frame.
#[pyfunction]
#[pyo3(signature = (starts, targets, dt, delay, omega_max, v_min, v_max, accel_max, leader_speed, heading_gain, speed_gain, arrival_radius, time_limit, record))]
#[allow(clippy::too_many_arguments)]
fn simulate_switch_batch<'py>(
    py: Python<'py>,
    starts: PyReadonlyArray2<'py, f64>,
    targets: PyReadonlyArray2<'py, f64>,
    dt: f64,
    delay: f64,
    omega_max: f64,
    v_min: f64,
    v_max: f64,
    accel_max: f64,
    leader_speed: f64,
    heading_gain: f64,
    speed_gain: f64,
    arrival_radius: f64,
    time_limit: f64,
    record: bool,
) -> PyResult<SwitchOut<'py>> {
    let model = Model {
        dt,
        delay,
        omega_max,
        v_min,
        v_max,
        accel_max,
    };
    model.check().map_err(value_error)?;
    let g = Guidance {
        leader_speed,
        heading_gain,
        speed_gain,
        arrival_radius,
        time_limit,
    };
    let (a, b) = (starts.as_slice()?, targets.as_slice()?);
    let pairs: Vec<([f64; 2], [f64; 2])> = a
        .chunks(2)
        .zip(b.chunks(2))
        .map(|(p, q)| ([p[0], p[1]], [q[0], q[1]]))
        .collect();
    let runs: Vec<kinematics::Switch> = py.detach(|| {
        pairs
            .par_iter()
            .map(|(p, q)| kinematics::simulate_switch(&model, &g, *p, *q, record))
            .collect()
    });
    let arrived: Vec<bool> = runs.iter().map(|r| r.arrival.is_some()).collect();
    let times: Vec<f64> = runs
        .iter()
        .map(|r| r.arrival.unwrap_or(f64::INFINITY))
        .collect();
    let mut series = Vec::new();
    for r in &runs {
        let flat: Vec<f64> = r
            .samples
            .iter()
            .flat_map(|s| [s.t, s.x, s.y, s.psi, s.v, s.omega])
            .collect();
        let arr = Array2::from_shape_vec((r.samples.len(), 6), flat).map_err(value_error)?;
        series.push(arr.into_pyarray(py));
    }
    Ok((arrived.into_pyarray(py), times.into_pyarray(py), series))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(geometric_median_batch, m)?)?;
    m.add_function(wrap_pyfunction!(geometric_median_single, m)?)?;
    m.add_function(wrap_pyfunction!(relative_speed, m)?)?;
    m.add_function(wrap_pyfunction!(power_required, m)?)?;
    m.add_function(wrap_pyfunction!(min_power_speed, m)?)?;
    m.add_function(wrap_pyfunction!(optimal_return_speed, m)?)?;
    m.add_function(wrap_pyfunction!(move_time, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_stats, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(markov_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(min_separation, m)?)?;
    m.add_function(wrap_pyfunction!(straight_separation, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_rows, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_mean_tp, m)?)?;
    m.add_function(wrap_pyfunction!(standby_time_batch, m)?)?;
    m.add_function(wrap_pyfunction!(standby_formation, m)?)?;
    m.add_function(wrap_pyfunction!(formation_time, m)?)?;
    m.add_function(wrap_pyfunction!(integrate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_switch_batch, m)?)?;
    let messages: Vec<&str> = Status::ALL.iter().map(|s| s.message()).collect();
    let success: Vec<bool> = Status::ALL.iter().map(|s| s.success()).collect();
    m.add("STATUS_MESSAGES", messages)?;
    m.add("STATUS_SUCCESS", success)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
