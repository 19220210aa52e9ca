//! Bindings of the delayed unicycle integrator and the guided switch (crate::kinematics).

use super::median::shape;
use super::{guarded, watched};
use crate::kinematics::{self, Guidance, Kept, Model, State};
use numpy::ndarray::{Array2, Array3};
use numpy::{
    IntoPyArray, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadwriteArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The UAV model from Python: (dt, delay, omega_max, v_min, v_max, accel_max).
pub(super) type ModelArgs = (f64, f64, f64, f64, f64, f64);

pub(super) fn model((dt, delay, omega_max, v_min, v_max, accel_max): ModelArgs) -> Model {
    Model {
        dt,
        delay,
        omega_max,
        v_min,
        v_max,
        accel_max,
    }
}

/// Start states from Python: (B, 4) rows of (x, y, psi, v).
fn states(starts: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<State>> {
    Ok(starts
        .as_slice()?
        .chunks(4)
        .map(|r| State::new(r[0], r[1], r[2], r[3]))
        .collect())
}

/// Open-loop flights of the UAV model `uav`: starts (B, 4) as (x, y, psi, v), turn-rate commands u (B, n), speed
/// commands (B, n) or (B, 1), history (B, h). Returns states (B, n + 1, 3) as (x, y, psi).
#[pyfunction]
#[pyo3(signature = (uav, starts, u, v_cmd, history))]
pub(super) fn integrate_batch<'py>(
    py: Python<'py>,
    uav: ModelArgs,
    starts: PyReadonlyArray2<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    v_cmd: PyReadonlyArray2<'py, f64>,
    history: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    guarded("integrate_batch", || {
        let (b, n) = (starts.shape()[0], u.shape()[1]);
        let s0 = states(&starts)?;
        let (u, v, h) = (u.as_slice()?, v_cmd.as_slice()?, history.as_slice()?);
        let mut out = vec![0.0; 3 * b * (n + 1)];
        watched(py, (b * n) as f64, |stop| {
            kinematics::fly_batch(&model(uav), &s0, u, v, h, &mut out, stop)
        })?;
        // The buffer moves into numpy: no copy.
        let states = Array3::from_shape_vec((b, n + 1, 3), out).map_err(shape)?;
        Ok(states.into_pyarray(py))
    })
}

/// Open-loop flights as `integrate_batch` that keep only some states: `steps` (T,) step indices
/// and `into` (T,) seconds into those steps (ascending; see crate::kinematics::Kept), written
/// into `out` (B, T, 3), a caller's buffer (reused between calls: no pages faulted anew).
#[pyfunction]
#[pyo3(signature = (uav, starts, u, v_cmd, history, steps, into, out))]
#[allow(clippy::too_many_arguments)]
pub(super) fn integrate_kept_batch<'py>(
    py: Python<'py>,
    uav: ModelArgs,
    starts: PyReadonlyArray2<'py, f64>,
    u: PyReadonlyArray2<'py, f64>,
    v_cmd: PyReadonlyArray2<'py, f64>,
    history: PyReadonlyArray2<'py, f64>,
    steps: PyReadonlyArray1<'py, u64>,
    into: PyReadonlyArray1<'py, f64>,
    mut out: PyReadwriteArray3<'py, f64>,
) -> PyResult<()> {
    guarded("integrate_kept_batch", || {
        let n = u.shape()[1];
        let s0 = states(&starts)?;
        let (u, v, h) = (u.as_slice()?, v_cmd.as_slice()?, history.as_slice()?);
        let steps: Vec<usize> = steps.as_slice()?.iter().map(|&k| k as usize).collect();
        let kept = Kept {
            steps: &steps,
            into: into.as_slice()?,
        };
        let out = out.as_slice_mut()?;
        watched(py, (s0.len() * n) as f64, |stop| {
            kinematics::fly_kept_batch(&model(uav), &s0, u, v, h, &kept, out, stop)
        })
    })
}

/// Simulated switches between leader-frame slots: starts and targets (B, 2). Returns a dict:
/// arrived (B,), arrival_time (B,; inf when the time limit came first) and, with `record`,
/// samples: one (steps + 1, 6) array per switch of (t, x, y, psi, v, omega), Earth frame;
/// `guidance` is (leader_speed, heading_gain, speed_gain, arrival_radius, time_limit).
#[pyfunction]
#[pyo3(signature = (guidance, uav, starts, targets, record))]
pub(super) fn simulate_switch_batch<'py>(
    py: Python<'py>,
    guidance: (f64, f64, f64, f64, f64),
    uav: ModelArgs,
    starts: PyReadonlyArray2<'py, f64>,
    targets: PyReadonlyArray2<'py, f64>,
    record: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("simulate_switch_batch", || {
        let (leader_speed, heading_gain, speed_gain, arrival_radius, time_limit) = guidance;
        let guidance = Guidance {
            leader_speed,
            heading_gain,
            speed_gain,
            arrival_radius,
            time_limit,
        };
        let (a, b) = (starts.as_slice()?, targets.as_slice()?);
        let model = model(uav);
        // At most time_limit / dt steps a switch (fewer when it arrives).
        let steps = (a.len() / 2) as f64 * (guidance.time_limit / model.dt);
        let runs = watched(py, steps, |stop| {
            kinematics::simulate_switches(&model, &guidance, a, b, record, stop)
        })?;
        switches_dict(py, &runs)
    })
}

/// The result of simulated switches as a dict: arrived (N,), arrival_time (N,) (inf where
/// not), samples (a (T, 6) array per switch: t, x, y, psi, v, omega).
pub(super) fn switches_dict<'py>(
    py: Python<'py>,
    runs: &[kinematics::Switch],
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let arrived: Vec<bool> = runs.iter().map(|r| r.arrival.is_some()).collect();
    let times: Vec<f64> = runs
        .iter()
        .map(|r| r.arrival.unwrap_or(f64::INFINITY))
        .collect();
    out.set_item("arrived", arrived.into_pyarray(py))?;
    out.set_item("arrival_time", times.into_pyarray(py))?;
    let mut samples = Vec::with_capacity(runs.len());
    for r in runs {
        let flat: Vec<f64> = r
            .samples
            .iter()
            .flat_map(|s| [s.t, s.x, s.y, s.psi, s.v, s.omega])
            .collect();
        let series = Array2::from_shape_vec((r.samples.len(), 6), flat).map_err(shape)?;
        samples.push(series.into_pyarray(py));
    }
    out.set_item("samples", samples)?;
    Ok(out)
}
