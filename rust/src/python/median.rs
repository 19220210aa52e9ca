//! Bindings of the geometric median (crate::median).

use super::{detached, guarded, to_py};
use crate::median::{self, ColumnsMut, Options, Sets, Status, Weights};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyReadwriteArray1,
    PyReadwriteArray2, PyReadwriteArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// The solver's options from Python: (tol, max_iter, closed_form).
pub(super) type OptionArgs = (f64, u32, bool);

pub(super) fn solver_options((tol, max_iter, closed_form): OptionArgs) -> Options {
    Options {
        tol,
        max_iter,
        closed_form,
    }
}

/// Point sets (B, M, D) with weights None (equal), (1, M) (shared by every set) or (B, M).
pub(super) fn sets<'a>(
    points: &'a PyReadonlyArray3<'_, f64>,
    weights: &'a Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Sets<'a>> {
    let (n_sets, m, d) = (points.shape()[0], points.shape()[1], points.shape()[2]);
    let shared = weights.as_ref().is_some_and(|w| w.shape()[0] == 1) && n_sets != 1;
    let rows = weights.as_ref().map(|w| w.as_slice()).transpose()?;
    Ok(Sets {
        points: points.as_slice()?,
        weights: Weights::from_rows(rows, shared),
        m,
        d,
    })
}

/// A batch's per-set result arrays, written in place: fun, gap, nit, vertex, unique, status
/// (B,).
pub(super) type FieldArrays<'py> = (
    PyReadwriteArray1<'py, f64>,
    PyReadwriteArray1<'py, f64>,
    PyReadwriteArray1<'py, i64>,
    PyReadwriteArray1<'py, i64>,
    PyReadwriteArray1<'py, bool>,
    PyReadwriteArray1<'py, u8>,
);

/// The columns of `fields` to write (each contiguous).
pub(super) fn field_columns<'a>(fields: &'a mut FieldArrays<'_>) -> PyResult<ColumnsMut<'a>> {
    let (fun, gap, nit, vertex, unique, status) = fields;
    Ok(ColumnsMut {
        fun: fun.as_slice_mut()?,
        gap: gap.as_slice_mut()?,
        nit: nit.as_slice_mut()?,
        vertex: vertex.as_slice_mut()?,
        unique: unique.as_slice_mut()?,
        status: status.as_slice_mut()?,
    })
}

/// Geometric median of a batch: points (B, M, D), weights None, (1, M) or (B, M), written
/// into the caller's arrays `out`: x (B, D), segment (B, 2, D) and the per-set fields
/// ([`FieldArrays`]), contiguous and of the batch's length, by the threads that solve the
/// sets.
#[pyfunction]
#[pyo3(signature = (points, weights, options, workers, out))]
pub(super) fn geometric_median_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    weights: Option<PyReadonlyArray2<'py, f64>>,
    options: OptionArgs,
    workers: Option<usize>,
    out: (
        PyReadwriteArray2<'py, f64>,
        PyReadwriteArray3<'py, f64>,
        FieldArrays<'py>,
    ),
) -> PyResult<()> {
    guarded("geometric_median_batch", || {
        let batch = sets(&points, &weights)?;
        let opts = solver_options(options);
        let (mut x, mut segment, mut fields) = out;
        let columns = field_columns(&mut fields)?;
        let (x, segment) = (x.as_slice_mut()?, segment.as_slice_mut()?);
        detached(py, workers, None, |run| {
            median::geometric_median_columns(batch, &opts, x, segment, columns, run)
        })
    })
}

/// A batch's `success` (bool) and `message` (object) arrays.
type StatusArrays<'py> = (Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<Py<PyAny>>>);

/// The `success` (bool) and `message` (object) arrays of a batch's status codes (B,): one
/// pass each, the messages shared by reference (a numpy lookup of an object array takes
/// several times as long).
#[pyfunction]
pub(super) fn status_fields<'py>(
    py: Python<'py>,
    status: PyReadonlyArray1<'py, u8>,
) -> PyResult<StatusArrays<'py>> {
    let codes = status.as_slice()?;
    if let Some(bad) = codes.iter().find(|&&k| usize::from(k) >= Status::ALL.len()) {
        return Err(to_py(crate::error::Error::new(
            "status",
            format!("no status has the code {bad}"),
        )));
    }
    let names: Vec<Py<PyAny>> = Status::ALL
        .iter()
        .map(|s| PyString::new(py, s.message()).into_any().unbind())
        .collect();
    let success: Vec<bool> = codes
        .iter()
        .map(|&k| Status::ALL[usize::from(k)].success())
        .collect();
    let message: Vec<Py<PyAny>> = codes
        .iter()
        .map(|&k| names[usize::from(k)].clone_ref(py))
        .collect();
    Ok((success.into_pyarray(py), PyArray1::from_vec(py, message)))
}

/// Geometric median of one set: points (M, D), weights None or (M,). Returns a dict of x (D,),
/// segment (2, D) and the scalars fun, gap, nit, vertex, unique, status. Small sets are fast
/// enough that the GIL stays held.
#[pyfunction]
#[pyo3(signature = (points, weights, options))]
pub(super) fn geometric_median_single<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    weights: Option<PyReadonlyArray1<'py, f64>>,
    options: OptionArgs,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("geometric_median_single", || {
        let (d, pts) = (points.shape()[1], points.as_slice()?);
        let w = weights.as_ref().map(|w| w.as_slice()).transpose()?;
        let opts = solver_options(options);
        let run = || median::geometric_median(pts, w, d, &opts);
        let (x, segment, s) = if pts.len() > 4096 {
            py.detach(run)
        } else {
            run()
        }
        .map_err(to_py)?;
        let segment = Array2::from_shape_vec((2, d), segment).map_err(shape)?;
        let items: [(&str, Bound<'py, PyAny>); 8] = [
            ("x", x.into_pyarray(py).into_any()),
            ("segment", segment.into_pyarray(py).into_any()),
            ("fun", s.fun.into_pyobject(py)?.into_any()),
            ("gap", s.gap.into_pyobject(py)?.into_any()),
            ("nit", s.nit.into_pyobject(py)?.into_any()),
            ("vertex", s.vertex.into_pyobject(py)?.into_any()),
            ("unique", s.unique.into_pyobject(py)?.to_owned().into_any()),
            ("status", (s.status as u8).into_pyobject(py)?.into_any()),
        ];
        let out = PyDict::new(py);
        for (key, value) in items {
            out.set_item(key, value)?;
        }
        Ok(out)
    })
}

/// A shape mismatch between the core's output and the array it fills (a bug, not bad input).
pub(super) fn shape(e: impl std::fmt::Display) -> PyErr {
    to_py(crate::error::Error::new("result", e.to_string()))
}
