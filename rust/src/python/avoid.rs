//! Bindings of collision-free reconfiguration (crate::avoid).

use super::median::shape;
use super::{guarded, watched};
use crate::avoid::{deconflict, Deconflicted, Model, Path};
use crate::motion::Speeds;
use crate::parallel::interrupted;
use numpy::ndarray::{Array2, Array3, Array4};
use numpy::{
    IntoPyArray, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// Safe plans of B switches of N UAVs: start and target (B, N, D) in the leader frame. The
/// aircraft model with `omega_max`, else the thesis' straight lines. Returns a dict of
/// delay, time, max_speed (B, N), via (B, N, 3; NaN without a detour), waited_for (B, N; -1: no wait, N: the leader), word (B, N),
/// segments (B, N, S, 4) (the plan's pieces after the delay, zero-padded to the longest), route (B, N,
/// L, 4: each leg's end point and duration, NaN-padded to the longest), makespan,
/// free_makespan, min_separation (certified), closest (attained), closest_time (B,), pair
/// (B, 2), and error (B strings, empty when the switch was planned).
#[pyfunction]
#[pyo3(signature = (start, target, safety_distance, leader, order, leader_speed, max_speed, min_speed, acceleration, omega_max, delay, climb_rate, matched))]
#[allow(clippy::too_many_arguments)]
pub(super) fn deconflict_batch<'py>(
    py: Python<'py>,
    start: PyReadonlyArray3<'py, f64>,
    target: PyReadonlyArray3<'py, f64>,
    safety_distance: f64,
    leader: bool,
    order: Option<Vec<usize>>,
    leader_speed: f64,
    max_speed: f64,
    min_speed: Option<f64>,
    acceleration: Option<f64>,
    omega_max: Option<f64>,
    delay: f64,
    climb_rate: Option<f64>,
    matched: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("deconflict_batch", || {
        let model = match omega_max {
            Some(w) => Model::Aircraft(super::flight::aircraft(
                (leader_speed, max_speed, min_speed, acceleration),
                (w, delay, climb_rate),
                matched,
            )?),
            None => Model::Line(
                Speeds::new(leader_speed, max_speed, acceleration).map_err(super::to_py)?,
            ),
        };
        let sh = start.shape();
        let (b, n, dim) = (sh[0], sh[1], sh[2]);
        let (s, t) = (start.as_slice()?, target.as_slice()?);
        let per = n * dim;
        // A switch costs about N^2 closest-approach searches of ~10^3 operations, and N plans.
        let steps = b as f64 * (n * n) as f64 * 1e4;
        let runs: Vec<Result<Deconflicted, String>> = watched(py, steps, |stop| {
            (0..b)
                .into_par_iter()
                .map(|k| {
                    if stop.requested() {
                        return Err(interrupted());
                    }
                    let (a, z) = (&s[k * per..(k + 1) * per], &t[k * per..(k + 1) * per]);
                    Ok(
                        deconflict(&model, a, z, dim, safety_distance, leader, order.as_deref())
                            .map_err(|e| e.to_string()),
                    )
                })
                .collect::<crate::error::Result<Vec<_>>>()
        })?;
        let nan = f64::NAN;
        let (mut delay_, mut time, mut top) =
            (vec![nan; b * n], vec![nan; b * n], vec![nan; b * n]);
        let (mut waited, mut word) = (vec![-1i64; b * n], vec![0u8; b * n]);
        let mut via = vec![nan; b * n * 3];
        // As many rows as the longest flight has pieces and legs (never cut short).
        let flights = || {
            runs.iter()
                .filter_map(|r| r.as_ref().ok())
                .flat_map(|r| &r.flights)
        };
        let rows = flights()
            .map(|f| f.segments.len())
            .max()
            .unwrap_or(0)
            .max(1);
        let legs = flights().map(|f| f.route.len()).max().unwrap_or(0).max(1);
        let mut route = vec![nan; b * n * legs * 4];
        let mut segments = vec![0.0; b * n * rows * 4];
        let (mut makespan, mut free) = (vec![nan; b], vec![nan; b]);
        let (mut lower, mut attained, mut when) = (vec![nan; b], vec![nan; b], vec![nan; b]);
        let mut pair = vec![-1i64; b * 2];
        let mut errors = Vec::with_capacity(b);
        for (k, run) in runs.iter().enumerate() {
            match run {
                Err(e) => errors.push(e.clone()),
                Ok(r) => {
                    errors.push(String::new());
                    for (i, f) in r.flights.iter().enumerate() {
                        let at = k * n + i;
                        delay_[at] = f.delay;
                        time[at] = f.time;
                        top[at] = f.max_speed;
                        word[at] = f.word;
                        waited[at] = f.waited_for.map_or(-1, |j| j as i64);
                        if let Some(v) = f.via {
                            via[at * 3..at * 3 + 3].copy_from_slice(&v);
                        }
                        for (row, (p, d)) in f.route.iter().enumerate() {
                            let r = &mut route[(at * legs + row) * 4..][..4];
                            r[..3].copy_from_slice(p);
                            r[3] = *d;
                        }
                        for (row, seg) in f.segments.iter().enumerate() {
                            segments[(at * rows + row) * 4..][..4].copy_from_slice(seg);
                        }
                    }
                    makespan[k] = r.makespan;
                    free[k] = r.free_makespan;
                    lower[k] = r.closest.lower;
                    attained[k] = r.closest.distance;
                    when[k] = r.closest.time;
                    pair[2 * k] = r.pair.0 as i64;
                    pair[2 * k + 1] = r.pair.1 as i64;
                }
            }
        }
        let out = PyDict::new(py);
        let grid = |v: Vec<f64>| Array2::from_shape_vec((b, n), v).map_err(shape);
        out.set_item("delay", grid(delay_)?.into_pyarray(py))?;
        out.set_item("time", grid(time)?.into_pyarray(py))?;
        out.set_item("max_speed", grid(top)?.into_pyarray(py))?;
        out.set_item(
            "waited_for",
            Array2::from_shape_vec((b, n), waited)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item(
            "word",
            Array2::from_shape_vec((b, n), word)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item(
            "segments",
            Array4::from_shape_vec((b, n, rows, 4), segments)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item(
            "via",
            Array3::from_shape_vec((b, n, 3), via)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item(
            "route",
            Array4::from_shape_vec((b, n, legs, 4), route)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item("makespan", makespan.into_pyarray(py))?;
        out.set_item("free_makespan", free.into_pyarray(py))?;
        out.set_item("min_separation", lower.into_pyarray(py))?;
        out.set_item("closest", attained.into_pyarray(py))?;
        out.set_item("closest_time", when.into_pyarray(py))?;
        out.set_item(
            "pair",
            Array2::from_shape_vec((b, 2), pair)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item("error", errors)?;
        Ok(out)
    })
}

/// Leader-frame points (B, T, 3) of flights given by their start (B, 3), route (B, W, 4:
/// each leg's end point and duration, NaN rows ignored), departure delay (B,) and pieces
/// (B, S, 4) (zero rows ignored) flown from the slot speed, at `times` (T,): the paths the
/// separations were certified on. With `lines` the route's straight legs and holds (the
/// thesis' model, rest to rest with `acceleration`), else the pieces.
#[pyfunction]
#[pyo3(signature = (start, route, delay, segments, leader_speed, slot_speed, acceleration, lines, times))]
#[allow(clippy::too_many_arguments)]
pub(super) fn safe_path_points<'py>(
    py: Python<'py>,
    start: PyReadonlyArray2<'py, f64>,
    route: PyReadonlyArray3<'py, f64>,
    delay: PyReadonlyArray1<'py, f64>,
    segments: PyReadonlyArray3<'py, f64>,
    leader_speed: f64,
    slot_speed: f64,
    acceleration: Option<f64>,
    lines: bool,
    times: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    guarded("safe_path_points", || {
        let (a, legs) = (start.as_slice()?, route.as_slice()?);
        let (wait, seg, ts) = (delay.as_slice()?, segments.as_slice()?, times.as_slice()?);
        let b = wait.len();
        let rows = segments.shape()[1];
        let w = route.shape()[1];
        let mut out = vec![0.0; b * ts.len() * 3];
        for i in 0..b {
            let p0 = [a[3 * i], a[3 * i + 1], a[3 * i + 2]];
            let path = if lines {
                let mut points = vec![p0];
                let mut durations = Vec::with_capacity(w);
                for r in legs[i * w * 4..(i + 1) * w * 4].chunks_exact(4) {
                    if r.iter().all(|x| x.is_finite()) {
                        points.push([r[0], r[1], r[2]]);
                        durations.push(r[3]);
                    }
                }
                Path::polyline(&points, &durations, acceleration)
            } else {
                let pieces = super::flight::plan_rows(seg, i, rows);
                Path::plane(p0, &pieces, leader_speed, slot_speed)
            }
            .delayed(wait[i]);
            for (k, &t) in ts.iter().enumerate() {
                out[(i * ts.len() + k) * 3..][..3].copy_from_slice(&path.at(t));
            }
        }
        Ok(Array3::from_shape_vec((b, ts.len(), 3), out)
            .map_err(shape)?
            .into_pyarray(py))
    })
}
