//! Bindings of the scenario engine (crate::scenario): exhaustive statistics, Monte Carlo,
//! Markov chains, per-scenario rows and the exact mean of t_p.

use super::median::shape;
use super::{detached, to_py};
use crate::scenario::{self, Costs, HistSpec, Problem, Stats};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyReadonlyArray2, PyReadonlyArray3, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The problem and K cost sets: trans (K, M, M); standby (K, M) or, paired, (K, M, M).
fn problem_and_costs(
    m: usize,
    commands: &[usize],
    starts: &[usize],
    trans: &PyReadonlyArray3<'_, f64>,
    standby: &PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<(Problem, Costs)> {
    let problem = Problem::new(m, commands, starts).map_err(to_py)?;
    let k = trans.shape()[0];
    let (c, c0) = (trans.as_slice()?, standby.as_slice()?);
    let costs = if standby.ndim() == 3 {
        Costs::paired(k, m, c, c0)
    } else {
        Costs::new(k, m, c, c0)
    };
    Ok((problem, costs.map_err(to_py)?))
}

/// The statistics of K cost sets as one dict of (K,) arrays (`hist`: (K, bins + 2)).
fn stats_dict<'py>(py: Python<'py>, stats: &[Stats]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&Stats) -> f64| stats.iter().map(f).collect::<Vec<_>>().into_pyarray(py);
    let count =
        |f: &dyn Fn(&Stats) -> u64| stats.iter().map(f).collect::<Vec<_>>().into_pyarray(py);
    d.set_item("t0", col(&|s| s.t0_mean()))?;
    d.set_item("t0_min", col(&|s| s.t0_min))?;
    d.set_item("t0_max", col(&|s| s.t0_max))?;
    d.set_item("count", count(&|s| s.count))?;
    d.set_item("pathological", count(&|s| s.pathological))?;
    d.set_item("faster", count(&|s| s.faster))?;
    d.set_item("tp_sum", col(&|s| s.tp_sum))?;
    d.set_item("tp_sq_sum", col(&|s| s.tp_sq_sum))?;
    d.set_item("tp_min", col(&|s| s.tp_min))?;
    d.set_item("tp_max", col(&|s| s.tp_max))?;
    d.set_item("delta_sum", col(&|s| s.delta_sum()))?;
    d.set_item("delta_sq_sum", col(&|s| s.delta_sq_sum()))?;
    d.set_item("delta_min", col(&|s| s.delta_min()))?;
    d.set_item("delta_max", col(&|s| s.delta_max()))?;
    let bins = stats.first().map_or(0, |s| s.hist.len());
    let hist: Vec<u64> = stats.iter().flat_map(|s| s.hist.iter().copied()).collect();
    d.set_item(
        "hist",
        Array2::from_shape_vec((stats.len(), bins), hist)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    Ok(d)
}

/// Exhaustive statistics over every scenario, K cost sets in one dict of (K,) arrays.
/// `progress(done, total)` and Ctrl-C are checked between chunks.
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans, standby, hist, workers=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn scenario_stats<'py>(
    py: Python<'py>,
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: PyReadonlyArray3<'py, f64>,
    standby: PyReadonlyArrayDyn<'py, f64>,
    hist: (f64, f64, usize),
    workers: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (problem, costs) = problem_and_costs(m, &commands, &starts, &trans, &standby)?;
    let h = HistSpec {
        lo: hist.0,
        hi: hist.1,
        bins: hist.2,
    };
    let stats = detached(py, progress.as_ref(), |p| {
        scenario::evaluate(&problem, &costs, &h, workers, p)
    })?;
    stats_dict(py, &stats)
}

/// Monte Carlo statistics from `samples` uniform scenarios, as `scenario_stats`.
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans, standby, samples, seed, hist, workers=None, progress=None))]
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
    hist: (f64, f64, usize),
    workers: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (problem, costs) = problem_and_costs(m, &commands, &starts, &trans, &standby)?;
    let h = HistSpec {
        lo: hist.0,
        hi: hist.1,
        bins: hist.2,
    };
    let stats = detached(py, progress.as_ref(), |p| {
        scenario::monte_carlo(&problem, &costs, samples, seed, &h, workers, p)
    })?;
    stats_dict(py, &stats)
}

/// Monte Carlo statistics of Markov command chains (paired costs), as `scenario_stats`.
#[pyfunction]
#[pyo3(signature = (transition, trans, standby, start, steps, samples, seed, hist, workers=None))]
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
    hist: (f64, f64, usize),
    workers: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (k, m) = (trans.shape()[0], trans.shape()[1]);
    let costs = Costs::paired(k, m, trans.as_slice()?, standby.as_slice()?).map_err(to_py)?;
    let h = HistSpec {
        lo: hist.0,
        hi: hist.1,
        bins: hist.2,
    };
    let t = transition.as_slice()?;
    let stats = detached(py, None, |p| {
        scenario::markov_monte_carlo(&costs, t, start, steps, samples, seed, &h, workers, p)
    })?;
    stats_dict(py, &stats)
}

/// Every scenario in order, as a dict: start (N,), sequence (N, L), values (N, width): t_p
/// per cost set, then t_0 per set when paired (0-based formations).
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans, standby))]
fn scenario_rows<'py>(
    py: Python<'py>,
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: PyReadonlyArray3<'py, f64>,
    standby: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (problem, costs) = problem_and_costs(m, &commands, &starts, &trans, &standby)?;
    let (l, width) = (problem.len(), costs.width());
    let (s, seqs, values) = py.detach(|| scenario::scenario_rows(&problem, &costs));
    let n = s.len();
    let out = PyDict::new(py);
    out.set_item("start", s.into_pyarray(py))?;
    out.set_item(
        "sequence",
        Array2::from_shape_vec((n, l), seqs)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    out.set_item(
        "values",
        Array2::from_shape_vec((n, width), values)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    Ok(out)
}

/// Exact mean of t_p over all scenarios, per cost set (K,).
#[pyfunction]
#[pyo3(signature = (m, commands, starts, trans))]
fn scenario_mean_tp<'py>(
    py: Python<'py>,
    m: usize,
    commands: Vec<usize>,
    starts: Vec<usize>,
    trans: PyReadonlyArray3<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let problem = Problem::new(m, &commands, &starts).map_err(to_py)?;
    let k = trans.shape()[0];
    let costs = Costs::new(k, m, trans.as_slice()?, &vec![0.0; k * m]).map_err(to_py)?;
    Ok(costs.mean_tp(&problem).into_pyarray(py))
}

/// A validated row-stochastic matrix (M, M): raises naming the entry or row.
#[pyfunction]
#[pyo3(signature = (transition,))]
fn check_transition(transition: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
    let m = transition.shape()[0];
    scenario::check_transition(transition.as_slice()?, m).map_err(to_py)
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scenario_stats, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(markov_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_rows, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_mean_tp, m)?)?;
    m.add_function(wrap_pyfunction!(check_transition, m)?)?;
    Ok(())
}
