//! Bindings of leader-frame speeds and move times (crate::motion).

use super::{guarded, to_py};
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
    guarded("relative_speed", || {
        let speeds = Speeds::new(leader_speed, max_speed, None).map_err(to_py)?;
        let (u, d) = (directions.as_slice()?, directions.shape()[1]);
        at_least_one_coordinate("directions", d)?;
        Ok(py.detach(|| speeds.relative_speeds(u, d)).into_pyarray(py))
    })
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
    guarded("move_time", || {
        let speeds = Speeds::new(leader_speed, max_speed, acceleration).map_err(to_py)?;
        let (x, d) = (displacements.as_slice()?, displacements.shape()[1]);
        at_least_one_coordinate("displacements", d)?;
        Ok(py.detach(|| speeds.switch_times(x, d)).into_pyarray(py))
    })
}

fn at_least_one_coordinate(name: &str, d: usize) -> PyResult<()> {
    if d == 0 {
        return Err(to_py(crate::error::Error::new(
            name,
            "vectors need at least one coordinate (D = 0)",
        )));
    }
    Ok(())
}
