//! Bindings of slot assignment (crate::assign).

use super::median::shape;
use super::{detached, guarded, to_py};
use crate::assign::{self, Objective};
use crate::motion::Speeds;
use crate::parallel::Run;
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyType};
use rayon::prelude::*;

/// Optimal assignments of a batch: `start`, `target` (B, N, D); `speeds` (leader_speed,
/// max_speed, acceleration). Returns a dict: perm (B, N), times (B, N), makespan, total,
/// unique (B,).
#[pyfunction]
#[pyo3(signature = (start, target, speeds, objective, workers=None))]
pub(super) fn assign_batch<'py>(
    py: Python<'py>,
    start: PyReadonlyArray3<'py, f64>,
    target: PyReadonlyArray3<'py, f64>,
    speeds: (f64, f64, Option<f64>),
    objective: &str,
    workers: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("assign_batch", || {
        let (b, n, d) = (start.shape()[0], start.shape()[1], start.shape()[2]);
        let speeds = Speeds::new(speeds.0, speeds.1, speeds.2).map_err(to_py)?;
        let objective = Objective::parse(objective).map_err(to_py)?;
        let (a, t) = (start.as_slice()?, target.as_slice()?);
        let found = if b <= 1 {
            // One problem: fast enough that the GIL stays held.
            assign::assign_batch(a, t, (n, d), &speeds, objective, Run::threads(Some(1)))
                .map_err(to_py)?
        } else {
            detached(py, workers, None, |run| {
                assign::assign_batch(a, t, (n, d), &speeds, objective, run)
            })?
        };
        assignments_dict(py, b, n, found)
    })
}

/// One assignment: `start`, `target` (N, D) float64 C-contiguous arrays of one shape, made
/// into an instance of `result` (a dict type: perm (N,), times (N,), makespan, total, unique,
/// objective). None when the arrays are not already like that (the caller converts them).
/// The GIL stays held: one problem is a few microseconds; the speeds come as separate
/// arguments (no tuple to build and take apart).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(super) fn assign_one<'py>(
    py: Python<'py>,
    start: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    leader_speed: f64,
    max_speed: f64,
    acceleration: Option<f64>,
    objective: &Bound<'py, PyString>,
    result: &Bound<'py, PyType>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    guarded("assign_one", || {
        let (Ok(start), Ok(target)) = (
            start.cast::<PyArray2<f64>>(),
            target.cast::<PyArray2<f64>>(),
        ) else {
            return Ok(None);
        };
        let (n, d) = (start.shape()[0], start.shape()[1]);
        if target.shape() != [n, d] || !start.is_c_contiguous() || !target.is_c_contiguous() {
            return Ok(None);
        }
        let speeds = Speeds::new(leader_speed, max_speed, acceleration).map_err(to_py)?;
        let parsed = Objective::parse(objective.to_str()?).map_err(to_py)?;
        // SAFETY: the GIL stays held for the whole call and nothing here writes to either array,
        // so no code can change them while the slices live. This skips rust-numpy's borrow
        // tracking, a third of the cost of a small call; the batch binding keeps it.
        let (a, t) = unsafe { (start.as_slice()?, target.as_slice()?) };
        let mut perm = [0usize; SMALL];
        let mut times = [0.0; SMALL];
        let (mut perm_heap, mut times_heap) = (vec![], vec![]);
        let (perm, times) = if n <= SMALL {
            (&mut perm[..n], &mut times[..n])
        } else {
            perm_heap.resize(n, 0);
            times_heap.resize(n, 0.0);
            (&mut perm_heap[..], &mut times_heap[..])
        };
        let found =
            assign::assign_one(a, t, (n, d), &speeds, parsed, perm, times).map_err(to_py)?;
        let out = result.call0()?;
        // The result type is a dict: its items are set as a dict's (no generic lookup).
        let dict = out.cast::<PyDict>()?;
        let mut wide = [0i64; SMALL];
        let perm = if n <= SMALL {
            wide.iter_mut()
                .zip(perm.iter())
                .for_each(|(w, &j)| *w = j as i64);
            PyArray1::from_slice(py, &wide[..n])
        } else {
            PyArray1::from_iter(py, perm.iter().map(|&j| j as i64))
        };
        dict.set_item(intern!(py, "perm"), perm)?;
        dict.set_item(intern!(py, "times"), PyArray1::from_slice(py, times))?;
        dict.set_item(intern!(py, "makespan"), found.makespan)?;
        dict.set_item(intern!(py, "total"), found.total)?;
        dict.set_item(intern!(py, "unique"), found.unique)?;
        dict.set_item(intern!(py, "objective"), objective)?;
        Ok(Some(out))
    })
}

/// Problems up to this size keep their outputs on the stack.
const SMALL: usize = 16;

/// Assignments as a dict: perm (B, N), times (B, N), makespan, total, unique (B,).
fn assignments_dict<'py>(
    py: Python<'py>,
    b: usize,
    n: usize,
    found: assign::Assignments,
) -> PyResult<Bound<'py, PyDict>> {
    // By value: the collection reuses the allocation (usize and i64 are one size).
    let perm: Vec<i64> = found.perm.into_iter().map(|j| j as i64).collect();
    let out = PyDict::new(py);
    out.set_item(
        "perm",
        Array2::from_shape_vec((b, n), perm)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    out.set_item(
        "times",
        Array2::from_shape_vec((b, n), found.times)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    out.set_item("makespan", found.makespan.into_pyarray(py))?;
    out.set_item("total", found.total.into_pyarray(py))?;
    out.set_item("unique", found.unique.into_pyarray(py))?;
    Ok(out)
}

/// Assignments for time matrices costs (B, N, N) (UAV i to slot j) and, for CAPT, squared
/// distances (B, N, N): every problem by `assign::assign_costs`, in parallel.
#[pyfunction]
#[pyo3(signature = (costs, squared, objective))]
pub(super) fn assign_cost_batch<'py>(
    py: Python<'py>,
    costs: PyReadonlyArray3<'py, f64>,
    squared: PyReadonlyArray3<'py, f64>,
    objective: &str,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("assign_cost_batch", || {
        let (b, n) = (costs.shape()[0], costs.shape()[1]);
        let objective = Objective::parse(objective).map_err(to_py)?;
        let (c, q) = (costs.as_slice()?, squared.as_slice()?);
        let parts = py
            .detach(|| {
                (0..b)
                    .into_par_iter()
                    .map(|k| {
                        let span = k * n * n..(k + 1) * n * n;
                        assign::assign_costs(n, &c[span.clone()], &q[span], objective)
                    })
                    .collect::<crate::error::Result<Vec<_>>>()
            })
            .map_err(to_py)?;
        let mut found = assign::Assignments {
            perm: Vec::with_capacity(b * n),
            times: Vec::with_capacity(b * n),
            makespan: Vec::with_capacity(b),
            total: Vec::with_capacity(b),
            unique: Vec::with_capacity(b),
        };
        for p in parts {
            found.perm.extend(p.perm);
            found.times.extend(p.times);
            found.makespan.extend(p.makespan);
            found.total.extend(p.total);
            found.unique.extend(p.unique);
        }
        assignments_dict(py, b, n, found)
    })
}
