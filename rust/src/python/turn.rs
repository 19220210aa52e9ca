//! Bindings of the turn-aware move times (crate::turn).

use super::median::shape;
use super::{guarded, to_py, watched};
use crate::motion::Speeds;
use crate::parallel::interrupted;
use crate::standby;
use crate::turn::{Heading, Turning};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray3, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// The validated UAV for turn-aware times: (leader_speed, max_speed), and the rest.
fn turning(speeds: (f64, f64), omega_max: f64, delay: f64, matched: bool) -> PyResult<Turning> {
    let speeds = Speeds::new(speeds.0, speeds.1, None).map_err(to_py)?;
    let heading = if matched {
        Heading::Matched
    } else {
        Heading::Free
    };
    Turning::new(speeds, omega_max, delay, heading).map_err(to_py)
}

/// Turn-aware switches for displacements (N, 2): a dict of time (N,), delay (N,) (the straight
/// flight before the first turn), turn (N, 3) (+1 left, -1 right, 0 straight), length (N, 3)
/// in metres.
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
        let turning = turning((leader_speed, max_speed), omega_max, delay, matched)?;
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
        Ok(out)
    })
}

/// Standby points for turn-aware times: slot sets points (B, M, 2) with weights (B, M), each
/// refined from start (B, 2) by [`standby::local_standby`] on the expected turn-aware time.
/// Returns a dict: x (B, 2), fun (B,) the expected time (s).
#[pyfunction]
#[pyo3(signature = (points, weights, speeds, omega_max, delay, matched, start))]
#[allow(clippy::too_many_arguments)]
pub(super) fn turn_standby_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    weights: PyReadonlyArray2<'py, f64>,
    speeds: (f64, f64),
    omega_max: f64,
    delay: f64,
    matched: bool,
    start: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("turn_standby_batch", || {
        let turning = turning((speeds.0, speeds.1), omega_max, delay, matched)?;
        let (b, m) = (points.shape()[0], points.shape()[1]);
        let (p, q, x0) = (points.as_slice()?, weights.as_slice()?, start.as_slice()?);
        // Thousands of turn-aware times per set.
        let found = watched(py, (b * m) as f64 * 1e5, |stop| {
            (0..b)
                .into_par_iter()
                .map(|i| {
                    if stop.requested() {
                        return Err(interrupted());
                    }
                    let time =
                        |d: &[f64]| turning.path([d[0], d[1]]).map_or(f64::INFINITY, |t| t.time);
                    Ok(standby::local_standby(
                        &p[i * m * 2..(i + 1) * m * 2],
                        &q[i * m..(i + 1) * m],
                        2,
                        &x0[i * 2..(i + 1) * 2],
                        &time,
                        // Turn-aware times are solved to 1e-9: finer steps would chase noise.
                        1e-6,
                    ))
                })
                .collect::<crate::error::Result<Vec<_>>>()
        })?;
        if found.iter().any(|(_, f)| !f.is_finite()) {
            return Err(to_py(crate::error::Error::new(
                "points",
                "the expected turn-aware time is beyond the float range for these slots",
            )));
        }
        standby_dict(py, &found, 2)
    })
}

/// Standby points found per set, `(x, expected time)`, as a dict: x (B, dim), fun (B,).
pub(super) fn standby_dict<'py>(
    py: Python<'py>,
    found: &[(Vec<f64>, f64)],
    dim: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let x: Vec<f64> = found.iter().flat_map(|(x, _)| x.iter().copied()).collect();
    let fun: Vec<f64> = found.iter().map(|(_, f)| *f).collect();
    out.set_item(
        "x",
        Array2::from_shape_vec((found.len(), dim), x)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    out.set_item("fun", fun.into_pyarray(py))?;
    Ok(out)
}

/// Points along turn-aware paths: for displacements (N, 2) and times (N, T) (seconds after the
/// command, each row its own), the leader-frame point relative to the start (N, T, 2); after
/// its arrival a UAV is at its slot.
#[pyfunction]
#[pyo3(signature = (displacements, times, leader_speed, max_speed, omega_max, delay, matched))]
#[allow(clippy::too_many_arguments)]
pub(super) fn turn_path_points<'py>(
    py: Python<'py>,
    displacements: PyReadonlyArray2<'py, f64>,
    times: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    omega_max: f64,
    delay: f64,
    matched: bool,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    guarded("turn_path_points", || {
        let turning = turning((leader_speed, max_speed), omega_max, delay, matched)?;
        let (n, t) = (times.shape()[0], times.shape()[1]);
        let (d, ts) = (displacements.as_slice()?, times.as_slice()?);
        let paths = watched(py, n as f64 * 1e3, |stop| turning.paths(d, stop))?;
        let mut out = vec![0.0; n * t * 2];
        for (i, path) in paths.iter().enumerate() {
            for k in 0..t {
                let p = turning.point_at(path, ts[i * t + k]);
                out[(i * t + k) * 2..(i * t + k) * 2 + 2].copy_from_slice(&p);
            }
        }
        let points = numpy::ndarray::Array3::from_shape_vec((n, t, 2), out).map_err(shape)?;
        Ok(points.into_pyarray(py))
    })
}
