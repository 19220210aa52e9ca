//! Bindings of the time-optimal and formation-level standby points (crate::standby).

use super::median::{batch_weights, shape, solution_columns};
use super::{detached, to_py};
use crate::median::Options;
use crate::motion::Speeds;
use crate::standby;
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Time-optimal standby points of a batch: points (B, M, D), weights None, (1, M) or (B, M).
/// Returns a dict: x (B, D), and fun (the expected time), gap (s; NaN with acceleration), nit,
/// vertex (-1 with acceleration), unique, status (B,).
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
) -> PyResult<Bound<'py, PyDict>> {
    let (n_sets, m, d) = (points.shape()[0], points.shape()[1], points.shape()[2]);
    let pts = points.as_slice()?;
    let rows = weights.as_ref().map_or(0, |w| w.shape()[0]);
    let wbuf = weights.as_ref().map(|w| w.as_slice()).transpose()?;
    let w = batch_weights(wbuf, rows, n_sets);
    let speeds = Speeds::new(leader_speed, max_speed, acceleration).map_err(to_py)?;
    let opts = Options {
        tol,
        max_iter,
        closed_form: true,
    };
    let mut x = vec![0.0; n_sets * d];
    let sols = detached(py, None, |progress| {
        standby::time_standby_batch(pts, w, m, d, &speeds, &opts, &mut x, workers, progress)
    })?;
    let out = PyDict::new(py);
    out.set_item(
        "x",
        Array2::from_shape_vec((n_sets, d), x)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    solution_columns(&out, &sols)?;
    Ok(out)
}

/// Formation-level standby points from the start x0 (N, D): slots (N, M, D), probabilities
/// q (M,). Returns a dict: x (N, D) and fun, the expected formation switch time.
#[pyfunction]
#[pyo3(signature = (slots, q, leader_speed, max_speed, x0))]
fn standby_formation<'py>(
    py: Python<'py>,
    slots: PyReadonlyArray3<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    x0: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let speeds = Speeds::new(leader_speed, max_speed, None).map_err(to_py)?;
    let (n, m, d) = (slots.shape()[0], slots.shape()[1], slots.shape()[2]);
    let (s, qs) = (slots.as_slice()?, q.as_slice()?);
    let mut x = x0.as_slice()?.to_vec();
    let f = py.detach(|| standby::formation_standby(s, qs, n, m, d, &speeds, &mut x));
    let out = PyDict::new(py);
    out.set_item(
        "x",
        Array2::from_shape_vec((n, d), x)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    out.set_item("fun", f)?;
    Ok(out)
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
    let speeds = Speeds::new(leader_speed, max_speed, None).map_err(to_py)?;
    let (n, m, d) = (slots.shape()[0], slots.shape()[1], slots.shape()[2]);
    Ok(standby::formation_time(
        slots.as_slice()?,
        q.as_slice()?,
        x.as_slice()?,
        n,
        m,
        d,
        &speeds,
    ))
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(standby_time_batch, m)?)?;
    m.add_function(wrap_pyfunction!(standby_formation, m)?)?;
    m.add_function(wrap_pyfunction!(formation_time, m)?)?;
    Ok(())
}
