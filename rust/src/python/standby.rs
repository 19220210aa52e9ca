//! Bindings of the time-optimal and formation-level standby points (crate::standby).

use super::median::{field_columns, sets, shape, solver_options, FieldArrays, OptionArgs};
use super::{detached, guarded, to_py};
use crate::motion::Speeds;
use crate::standby;
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyReadwriteArray2,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Time-optimal standby points of a batch: points (B, M, D), weights None, (1, M) or (B, M),
/// written into the caller's arrays `out`: x (B, D) and the per-set fields ([`FieldArrays`]:
/// fun the expected time, gap in s (NaN with acceleration), nit, vertex (-1 with
/// acceleration), unique, status), contiguous and of the batch's length.
#[pyfunction]
#[pyo3(signature = (points, weights, speeds, options, workers, out))]
pub(super) fn standby_time_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    weights: Option<PyReadonlyArray2<'py, f64>>,
    speeds: (f64, f64, Option<f64>),
    options: OptionArgs,
    workers: Option<usize>,
    out: (PyReadwriteArray2<'py, f64>, FieldArrays<'py>),
) -> PyResult<()> {
    guarded("standby_time_batch", || {
        let batch = sets(&points, &weights)?;
        let speeds = Speeds::new(speeds.0, speeds.1, speeds.2).map_err(to_py)?;
        let opts = solver_options(options);
        let (mut x, mut fields) = out;
        let columns = field_columns(&mut fields)?;
        let x = x.as_slice_mut()?;
        detached(py, workers, None, |run| {
            standby::time_standby_columns(batch, &speeds, &opts, x, columns, run)
        })
    })
}

/// The expected switch time of each set of a batch from its standby point: points (B, M, D),
/// weights None, (1, M) or (B, M), x (B, D). Returns the times (B,).
#[pyfunction]
#[pyo3(signature = (points, weights, x, speeds, workers))]
pub(super) fn expected_time_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    weights: Option<PyReadonlyArray2<'py, f64>>,
    x: PyReadonlyArray2<'py, f64>,
    speeds: (f64, f64, Option<f64>),
    workers: Option<usize>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    guarded("expected_time_batch", || {
        let batch = sets(&points, &weights)?;
        let speeds = Speeds::new(speeds.0, speeds.1, speeds.2).map_err(to_py)?;
        let x = x.as_slice()?;
        let t = detached(py, workers, None, |run| {
            standby::expected_time_batch(batch, x, &speeds, run)
        })?;
        Ok(t.into_pyarray(py))
    })
}

/// The formation-level objective at the standby points x (N, D) of slots (N, M, D) with
/// probabilities q (M,), or with `descend` minimized from there. Returns a dict: x (N, D)
/// and fun, the expected formation switch time.
#[pyfunction]
#[pyo3(signature = (slots, q, speeds, x, descend))]
pub(super) fn standby_formation<'py>(
    py: Python<'py>,
    slots: PyReadonlyArray3<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    speeds: (f64, f64),
    x: PyReadonlyArray2<'py, f64>,
    descend: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("standby_formation", || {
        let speeds = Speeds::new(speeds.0, speeds.1, None).map_err(to_py)?;
        let (n, m, d) = (slots.shape()[0], slots.shape()[1], slots.shape()[2]);
        let (s, qs) = (slots.as_slice()?, q.as_slice()?);
        let mut x = x.as_slice()?.to_vec();
        let f = if descend {
            py.detach(|| standby::formation_standby(s, qs, n, m, d, &speeds, &mut x))
        } else {
            standby::formation_time(s, qs, &x, n, m, d, &speeds)
        };
        let out = PyDict::new(py);
        let x = Array2::from_shape_vec((n, d), x).map_err(shape)?;
        out.set_item("x", x.into_pyarray(py))?;
        out.set_item("fun", f)?;
        Ok(out)
    })
}

/// Formation-level standby points of slots (N, M, D) with probabilities q (M,) by the conic
/// program (crate::conic). Returns a dict: x (N, D), fun (the exact objective at x, s), gap,
/// primal and dual (s), status (words), solved, iterations.
#[pyfunction]
#[pyo3(signature = (slots, q, speeds))]
pub(super) fn standby_formation_conic<'py>(
    py: Python<'py>,
    slots: PyReadonlyArray3<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    speeds: (f64, f64),
) -> PyResult<Bound<'py, PyDict>> {
    guarded("standby_formation_conic", || {
        let speeds = Speeds::new(speeds.0, speeds.1, None).map_err(to_py)?;
        let (n, m, d) = (slots.shape()[0], slots.shape()[1], slots.shape()[2]);
        let (s, qs) = (slots.as_slice()?, q.as_slice()?);
        let sol = py
            .detach(|| crate::conic::formation_standby_conic(s, qs, n, m, d, &speeds))
            .map_err(to_py)?;
        let out = PyDict::new(py);
        let x = Array2::from_shape_vec((n, d), sol.x).map_err(shape)?;
        out.set_item("x", x.into_pyarray(py))?;
        out.set_item("fun", sol.time)?;
        out.set_item("gap", sol.gap)?;
        out.set_item("primal", sol.primal)?;
        out.set_item("dual", sol.dual)?;
        out.set_item("status", sol.status)?;
        out.set_item("solved", sol.solved)?;
        out.set_item("iterations", sol.iterations)?;
        Ok(out)
    })
}
