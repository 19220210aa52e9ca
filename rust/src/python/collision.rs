//! Bindings of the exact least separations (crate::collision).

use super::{guarded, watched};
use crate::collision;
use numpy::{
    IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Pairs (0, 1), (0, 2), ...: a dict of `distance` and `time` (P,).
fn separations(py: Python<'_>, found: Vec<(f64, f64)>) -> PyResult<Bound<'_, PyDict>> {
    let (dist, time): (Vec<f64>, Vec<f64>) = found.into_iter().unzip();
    let out = PyDict::new(py);
    out.set_item("distance", dist.into_pyarray(py))?;
    out.set_item("time", time.into_pyarray(py))?;
    Ok(out)
}

/// Least distance and its time for every pair of piecewise-linear paths: times (T,),
/// positions (T, N, D).
#[pyfunction]
#[pyo3(signature = (times, positions))]
pub(super) fn min_separation<'py>(
    py: Python<'py>,
    times: PyReadonlyArray1<'py, f64>,
    positions: PyReadonlyArray3<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("min_separation", || {
        let (n, d) = (positions.shape()[1], positions.shape()[2]);
        let (t, p) = (times.as_slice()?, positions.as_slice()?);
        let steps = (n * n.saturating_sub(1) / 2) as f64 * t.len() as f64;
        let found = watched(py, steps, |stop| {
            collision::min_separation(t, p, n, d, stop)
        })?;
        separations(py, found)
    })
}

/// The same for straight-line flights from (N, D) to (N, D) in durations (N,), all from time 0.
#[pyfunction]
#[pyo3(signature = (start, end, duration))]
pub(super) fn straight_separation<'py>(
    py: Python<'py>,
    start: PyReadonlyArray2<'py, f64>,
    end: PyReadonlyArray2<'py, f64>,
    duration: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("straight_separation", || {
        let d = start.shape()[1];
        let (a, b, t) = (start.as_slice()?, end.as_slice()?, duration.as_slice()?);
        let n = t.len() as f64;
        let steps = n * n * (n + 1.0) / 2.0;
        let found = watched(py, steps, |stop| {
            collision::straight_separation(a, b, t, d, stop)
        })?;
        separations(py, found)
    })
}
