//! Bindings of the power model and the energy-optimal return speed (crate::energy).

use super::{guarded, to_py};
use crate::energy::{self, Aircraft};
use crate::motion::Speeds;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// Eq. 3.21's constants, in the order of `Aircraft::new`.
type AircraftArgs = (f64, f64, f64, f64, f64, f64, f64);

fn aircraft(a: AircraftArgs) -> PyResult<Aircraft> {
    Aircraft::new(a.0, a.1, a.2, a.3, a.4, a.5, a.6).map_err(to_py)
}

/// Power required (W) at each Earth speed (N,) -> (N,).
#[pyfunction]
#[pyo3(signature = (speed, constants))]
pub(super) fn power_required<'py>(
    py: Python<'py>,
    speed: PyReadonlyArray1<'py, f64>,
    constants: AircraftArgs,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guarded("power_required", || {
        let power = aircraft(constants)?
            .power_at(speed.as_slice()?)
            .map_err(to_py)?;
        Ok(power.into_pyarray(py))
    })
}

/// The speed of least power (thesis eq. 5.7).
#[pyfunction]
#[pyo3(signature = (constants,))]
pub(super) fn min_power_speed(constants: AircraftArgs) -> PyResult<f64> {
    guarded("min_power_speed", || {
        Ok(aircraft(constants)?.min_power_speed())
    })
}

/// Energy-optimal Earth speed of each return flight: displacements (N, D) -> (N,).
#[pyfunction]
#[pyo3(signature = (displacements, leader_speed, max_speed, idle_time, constants))]
pub(super) fn optimal_return_speed<'py>(
    py: Python<'py>,
    displacements: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    idle_time: f64,
    constants: AircraftArgs,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guarded("optimal_return_speed", || {
        let ac = aircraft(constants)?;
        let speeds = Speeds::new(leader_speed, max_speed, None).map_err(to_py)?;
        let (x, d) = (displacements.as_slice()?, displacements.shape()[1]);
        let out = py.detach(|| energy::optimal_return_speeds(&ac, &speeds, x, d, idle_time));
        Ok(out.map_err(to_py)?.into_pyarray(py))
    })
}
