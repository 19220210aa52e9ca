//! Bindings of leader-frame speeds and move times (crate::motion).

use super::to_py;
use crate::motion::Speeds;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Leader-frame speed along each direction: directions (N, D) -> (N,).
#[pyfunction]
#[pyo3(signature = (directions, leader_speed, max_speed))]
pub(super) fn relative_speed<'py>(
    py: Python<'py>,
    directions: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let speeds = Speeds::new(leader_speed, max_speed, None).map_err(to_py)?;
    let (u, d) = (directions.as_slice()?, directions.shape()[1]);
    Ok(py.detach(|| speeds.relative_speeds(u, d)).into_pyarray(py))
}

/// Move time of each displacement: displacements (N, D) -> (N,); trapezoidal with an acceleration.
#[pyfunction]
#[pyo3(signature = (displacements, leader_speed, max_speed, acceleration))]
pub(super) fn move_time<'py>(
    py: Python<'py>,
    displacements: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    acceleration: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let speeds = Speeds::new(leader_speed, max_speed, acceleration).map_err(to_py)?;
    let (x, d) = (displacements.as_slice()?, displacements.shape()[1]);
    Ok(py.detach(|| speeds.switch_times(x, d)).into_pyarray(py))
}
