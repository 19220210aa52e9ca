//! Bindings of the geometric median (crate::median).

use super::{detached, to_py};
use crate::median::{self, Options, Solution, Status, Weights};
use numpy::ndarray::{Array2, Array3};
use numpy::{
    IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// One field of every solution, as a numpy array.
pub(super) fn column<'py, T: numpy::Element>(
    py: Python<'py>,
    sols: &[Solution],
    f: impl Fn(&Solution) -> T,
) -> Bound<'py, numpy::PyArray1<T>> {
    sols.iter().map(f).collect::<Vec<_>>().into_pyarray(py)
}

/// The solutions' fields `fun, gap, nit, vertex, unique, status`, one array each, into `out`.
pub(super) fn solution_columns(out: &Bound<'_, PyDict>, sols: &[Solution]) -> PyResult<()> {
    let py = out.py();
    out.set_item("fun", column(py, sols, |s| s.fun))?;
    out.set_item("gap", column(py, sols, |s| s.gap))?;
    out.set_item("nit", column(py, sols, |s| s.nit as i64))?;
    out.set_item("vertex", column(py, sols, |s| s.vertex))?;
    out.set_item("unique", column(py, sols, |s| s.unique))?;
    out.set_item("status", column(py, sols, |s| s.status as u8))?;
    Ok(())
}

/// Weights of a batch of `n_sets`: None (equal), (1, M) shared by every set, or (B, M).
pub(super) fn batch_weights<'a>(
    weights: Option<&'a [f64]>,
    rows: usize,
    n_sets: usize,
) -> Weights<'a> {
    Weights::from_rows(weights, rows == 1 && n_sets != 1)
}

/// Geometric median of a batch: points (B, M, D), weights None, (1, M) or (B, M). Returns a
/// dict: x (B, D), segment (B, 2, D), and fun, gap, nit, vertex, unique, status (B,).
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
) -> PyResult<Bound<'py, PyDict>> {
    let (n_sets, m, d) = (points.shape()[0], points.shape()[1], points.shape()[2]);
    let pts = points.as_slice()?;
    let rows = weights.as_ref().map_or(0, |w| w.shape()[0]);
    let wbuf = weights.as_ref().map(|w| w.as_slice()).transpose()?;
    let w = batch_weights(wbuf, rows, n_sets);
    let opts = Options {
        tol,
        max_iter,
        closed_form,
    };
    let mut x = vec![0.0; n_sets * d];
    let mut segment = vec![0.0; n_sets * 2 * d];
    let sols = detached(py, None, |progress| {
        median::geometric_median_batch(pts, w, m, d, &opts, &mut x, &mut segment, workers, progress)
    })?;
    let out = PyDict::new(py);
    out.set_item(
        "x",
        Array2::from_shape_vec((n_sets, d), x)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    let seg = Array3::from_shape_vec((n_sets, 2, d), segment).map_err(shape)?;
    out.set_item("segment", seg.into_pyarray(py))?;
    solution_columns(&out, &sols)?;
    Ok(out)
}

/// Geometric median of one set: points (M, D), weights None or (M,). Returns a dict of x (D,),
/// segment (2, D) and the scalars fun, gap, nit, vertex, unique, status. Small sets are fast
/// enough that the GIL stays held.
#[pyfunction]
#[pyo3(signature = (points, weights, tol, max_iter, closed_form))]
fn geometric_median_single<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    weights: Option<PyReadonlyArray1<'py, f64>>,
    tol: f64,
    max_iter: u32,
    closed_form: bool,
) -> PyResult<Bound<'py, PyDict>> {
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
    .map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item("x", x.into_pyarray(py))?;
    out.set_item(
        "segment",
        Array2::from_shape_vec((2, d), segment)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    out.set_item("fun", s.fun)?;
    out.set_item("gap", s.gap)?;
    out.set_item("nit", s.nit)?;
    out.set_item("vertex", s.vertex)?;
    out.set_item("unique", s.unique)?;
    out.set_item("status", s.status as u8)?;
    Ok(out)
}

pub(super) fn shape(e: impl std::fmt::Display) -> PyErr {
    to_py(crate::error::Error::new("result", e.to_string()))
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(geometric_median_batch, m)?)?;
    m.add_function(wrap_pyfunction!(geometric_median_single, m)?)?;
    let messages: Vec<&str> = Status::ALL.iter().map(|s| s.message()).collect();
    let success: Vec<bool> = Status::ALL.iter().map(|s| s.success()).collect();
    m.add("STATUS_MESSAGES", messages)?;
    m.add("STATUS_SUCCESS", success)?;
    Ok(())
}
