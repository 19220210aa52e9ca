//! Bindings of the turn-aware move times (crate::turn).

use super::median::shape;
use super::{guarded, to_py, watched};
use crate::motion::Speeds;
use crate::turn::{Heading, Turning};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Turn-aware switches for displacements (N, 2): a dict of time (N,), delay (N,) (the straight
/// flight before the first turn), turn (N, 3) (+1 left, -1 right, 0 straight), length (N, 3)
/// in metres, and word (N strings).
#[pyfunction]
#[pyo3(signature = (displacements, leader_speed, max_speed, omega_max, delay, matched))]
pub(super) fn turn_time_batch<'py>(
    py: Python<'py>,
    displacements: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    omega_max: f64,
    delay: f64,
    matched: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("turn_time_batch", || {
        let speeds = Speeds::new(leader_speed, max_speed, None).map_err(to_py)?;
        let heading = if matched {
            Heading::Matched
        } else {
            Heading::Free
        };
        let turning = Turning::new(speeds, omega_max, delay, heading).map_err(to_py)?;
        let n = displacements.shape()[0];
        let d = displacements.as_slice()?;
        // A path costs a few thousand floating-point operations.
        let paths = watched(py, n as f64 * 1e3, |stop| turning.paths(d, stop))?;
        let out = PyDict::new(py);
        let turns: Vec<i8> = paths
            .iter()
            .flat_map(|p| p.pieces.map(|q| q.turn))
            .collect();
        let lengths: Vec<f64> = paths
            .iter()
            .flat_map(|p| p.pieces.map(|q| q.length))
            .collect();
        out.set_item(
            "time",
            paths
                .iter()
                .map(|p| p.time)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "delay",
            paths
                .iter()
                .map(|p| p.delay)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "turn",
            Array2::from_shape_vec((n, 3), turns)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item(
            "length",
            Array2::from_shape_vec((n, 3), lengths)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item("word", paths.iter().map(|p| p.word()).collect::<Vec<_>>())?;
        Ok(out)
    })
}
