//! The Python bindings (`sdfast._core`): the only file that knows pyo3. It takes contiguous
//! float64 buffers that the Python layer has shaped, runs the core with the GIL released,
//! and maps core errors to `ValueError` in one place.

use crate::median::{self, MedianError, Options, Solution, Status, Weights};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Sets per chunk between checks for Ctrl-C.
const CHUNK_SETS: usize = 1 << 16;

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
        let w = match wbuf {
            None => Weights::Equal,
            Some(w) if shared => Weights::Shared(w),
            Some(w) => Weights::PerSet(&w[start * m..end * m]),
        };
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
        sols.iter()
            .map(|s| s.fun)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        sols.iter()
            .map(|s| s.gap)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        sols.iter()
            .map(|s| s.nit as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        sols.iter()
            .map(|s| s.vertex)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        sols.iter()
            .map(|s| s.unique)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        sols.iter()
            .map(|s| s.status as u8)
            .collect::<Vec<_>>()
            .into_pyarray(py),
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

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(geometric_median_batch, m)?)?;
    m.add_function(wrap_pyfunction!(geometric_median_single, m)?)?;
    let messages: Vec<&str> = Status::ALL.iter().map(|s| s.message()).collect();
    let success: Vec<bool> = Status::ALL.iter().map(|s| s.success()).collect();
    m.add("STATUS_MESSAGES", messages)?;
    m.add("STATUS_SUCCESS", success)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
