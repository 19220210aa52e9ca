//! Bindings of the scenario engine (crate::scenario): exhaustive statistics, Monte Carlo,
//! Markov chains, per-scenario rows and the exact mean of t_p.

use super::median::shape;
use super::{detached, guarded, to_py};
use crate::scenario::{self, Chain, Costs, Draws, HistSpec, Mode, Piece, Problem, Stats};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyReadonlyArray2, PyReadonlyArray3, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

/// The command model from Python: (M, commands, starts), 0-based formations.
type ProblemArgs = (usize, Vec<usize>, Vec<usize>);

/// K cost sets from Python: transition costs (K, M, M), and standby costs (K, M) or, paired,
/// Approach 2's transition costs (K, M, M).
type CostArgs<'py> = (PyReadonlyArray3<'py, f64>, PyReadonlyArrayDyn<'py, f64>);

fn problem_and_costs(
    (m, commands, starts): &ProblemArgs,
    (trans, standby): &CostArgs<'_>,
) -> PyResult<(Problem, Costs)> {
    let m = *m;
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

/// Statistics of K cost sets over every scenario, or over `sample` uniform ones (Monte Carlo
/// from `seed`), in one dict of (K,) arrays. `progress(done, total)` and Ctrl-C are checked
/// after each chunk.
#[pyfunction]
#[pyo3(signature = (problem, costs, hist, sample=None, seed=0, workers=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(super) fn scenario_stats<'py>(
    py: Python<'py>,
    problem: ProblemArgs,
    costs: CostArgs<'py>,
    hist: (f64, f64, usize),
    sample: Option<u64>,
    seed: u64,
    workers: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("scenario_stats", || {
        let (problem, costs) = problem_and_costs(&problem, &costs)?;
        let h = HistSpec::from(hist);
        let stats = detached(py, workers, progress.as_ref(), |run| match sample {
            None => scenario::evaluate(&problem, &costs, &h, run),
            Some(samples) => {
                scenario::monte_carlo(&problem, &costs, &h, Draws { samples, seed }, run)
            }
        })?;
        stats_dict(py, &stats)
    })
}

/// Monte Carlo statistics of Markov command chains (paired costs), as `scenario_stats`;
/// `chain` is (start, steps), `draws` (samples, seed).
#[pyfunction]
#[pyo3(signature = (transition, costs, chain, draws, hist, workers=None))]
pub(super) fn markov_monte_carlo<'py>(
    py: Python<'py>,
    transition: PyReadonlyArray2<'py, f64>,
    costs: (PyReadonlyArray3<'py, f64>, PyReadonlyArray3<'py, f64>),
    chain: (usize, usize),
    draws: (u64, u64),
    hist: (f64, f64, usize),
    workers: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("markov_monte_carlo", || {
        let (trans, standby) = costs;
        let (k, m) = (trans.shape()[0], trans.shape()[1]);
        let costs = Costs::paired(k, m, trans.as_slice()?, standby.as_slice()?).map_err(to_py)?;
        let chain = Chain {
            transition: transition.as_slice()?,
            start: chain.0,
            steps: chain.1,
        };
        let draws = Draws {
            samples: draws.0,
            seed: draws.1,
        };
        let stats = detached(py, workers, None, |run| {
            scenario::markov_monte_carlo(&costs, &chain, &HistSpec::from(hist), draws, run)
        })?;
        stats_dict(py, &stats)
    })
}

/// Every scenario in order, as a dict: start (N,), sequence (N, L), values (N, width): t_p
/// per cost set, then t_0 per set when paired (0-based formations).
#[pyfunction]
#[pyo3(signature = (problem, costs))]
pub(super) fn scenario_rows<'py>(
    py: Python<'py>,
    problem: ProblemArgs,
    costs: CostArgs<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("scenario_rows", || {
        let (problem, costs) = problem_and_costs(&problem, &costs)?;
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
    })
}

/// Exact mean of t_p over all scenarios, per cost set (K,).
#[pyfunction]
#[pyo3(signature = (problem, trans))]
pub(super) fn scenario_mean_tp<'py>(
    py: Python<'py>,
    problem: ProblemArgs,
    trans: PyReadonlyArray3<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guarded("scenario_mean_tp", || {
        let (m, commands, starts) = problem;
        let problem = Problem::new(m, &commands, &starts).map_err(to_py)?;
        let k = trans.shape()[0];
        let costs = Costs::new(k, m, trans.as_slice()?, &vec![0.0; k * m]).map_err(to_py)?;
        Ok(costs.mean_tp(&problem).into_pyarray(py))
    })
}

/// A validated row-stochastic matrix (M, M): raises naming the entry or row.
#[pyfunction]
#[pyo3(signature = (transition,))]
pub(super) fn check_transition(transition: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
    guarded("check_transition", || {
        let m = transition.shape()[0];
        scenario::check_transition(transition.as_slice()?, m).map_err(to_py)
    })
}

/// A run's mode from Python: None (exhaustive) or (samples, seed).
fn mode(sample: Option<(u64, u64)>) -> Mode {
    match sample {
        None => Mode::Exhaustive,
        Some((samples, seed)) => Mode::Sampled(Draws { samples, seed }),
    }
}

/// The pieces of a run, each about `per_piece` scenarios or draws: a list of (first, last).
#[pyfunction]
#[pyo3(signature = (problem, sample, per_piece))]
pub(super) fn plan_pieces(
    problem: ProblemArgs,
    sample: Option<(u64, u64)>,
    per_piece: u64,
) -> PyResult<Vec<(usize, usize)>> {
    guarded("plan_pieces", || {
        let (m, commands, starts) = problem;
        let problem = Problem::new(m, &commands, &starts).map_err(to_py)?;
        let pieces = scenario::plan_pieces(&problem, mode(sample), per_piece).map_err(to_py)?;
        Ok(pieces.iter().map(|p| (p.first, p.last)).collect())
    })
}

/// One piece's statistics, encoded as bytes (GIL released; progress and Ctrl-C between
/// chunks).
#[pyfunction]
#[pyo3(signature = (problem, costs, hist, sample, piece, workers=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(super) fn run_piece<'py>(
    py: Python<'py>,
    problem: ProblemArgs,
    costs: CostArgs<'py>,
    hist: (f64, f64, usize),
    sample: Option<(u64, u64)>,
    piece: (usize, usize),
    workers: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    guarded("run_piece", || {
        let (problem, costs) = problem_and_costs(&problem, &costs)?;
        let h = HistSpec::from(hist);
        let piece = Piece {
            first: piece.0,
            last: piece.1,
        };
        let stats = detached(py, workers, progress.as_ref(), |run| {
            scenario::run_piece(&problem, &costs, &h, mode(sample), piece, run)
        })?;
        Ok(PyBytes::new(py, &Stats::encode(&stats)))
    })
}

/// Pieces' encoded statistics folded in the order given: the run's statistics, as
/// `scenario_stats` gives them.
#[pyfunction]
#[pyo3(signature = (hist, parts))]
pub(super) fn merge_pieces<'py>(
    py: Python<'py>,
    hist: (f64, f64, usize),
    parts: Vec<Bound<'py, PyBytes>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("merge_pieces", || {
        let h = HistSpec::from(hist);
        let decoded: Vec<Vec<Stats>> = parts
            .iter()
            .map(|b| Stats::decode(b.as_bytes(), &h))
            .collect::<crate::error::Result<_>>()
            .map_err(to_py)?;
        let stats = scenario::fold_pieces(&decoded).map_err(to_py)?;
        stats_dict(py, &stats)
    })
}
