//! Bindings of the aircraft model's switch plans (crate::flight).

use super::median::shape;
use super::{guarded, watched};
use crate::flight::map::{REACH, SCREEN_REACH};
use crate::flight::track::{check_tracking, track_plan, Arrival};
use crate::flight::{Aircraft, PlanMap, MAX_PIECES};
use crate::parallel::interrupted;
use crate::standby;
use crate::turn::Heading;
use numpy::ndarray::Array3;
use numpy::{
    IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// Plan `i`'s pieces from rows of `pieces` segments (N, pieces, 4), less the zero padding.
pub(super) fn plan_rows(seg: &[f64], i: usize, pieces: usize) -> Vec<[f64; 4]> {
    seg[i * pieces * 4..(i + 1) * pieces * 4]
        .chunks(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .filter(|c| c.iter().any(|&x| x != 0.0))
        .collect()
}

/// The validated aircraft: speeds (leader, max, min, acceleration), turns and climb (omega_max,
/// delay, climb_rate), and the heading at arrival.
pub(super) fn aircraft(
    (leader, max, min, accel): (f64, f64, Option<f64>, Option<f64>),
    (omega_max, delay, climb): (f64, f64, Option<f64>),
    matched: bool,
) -> PyResult<Aircraft> {
    let heading = if matched {
        Heading::Matched
    } else {
        Heading::Free
    };
    Aircraft::new(leader, max, min, accel, omega_max, delay, climb, heading).map_err(super::to_py)
}

/// Plans for leader-frame displacements (N, D), D = 2 or 3, from start headings and speeds
/// (N,) each: a dict of time (N,), bound (N,), word (N,) (codes into `flight::WORD_NAMES`),
/// segments (N, MAX_PIECES, 4) padded with zero rows, and pieces (N,) the count of rows used.
/// With `tight`, each bound is the tight bound (`flight::tight`).
#[pyfunction]
#[pyo3(signature = (displacements, start_heading, start_speed, leader_speed, max_speed, min_speed, acceleration, deceleration, omega_max, delay, climb_rate, matched, tight=false))]
#[allow(clippy::too_many_arguments)]
pub(super) fn plan_switch_batch<'py>(
    py: Python<'py>,
    displacements: PyReadonlyArray2<'py, f64>,
    start_heading: PyReadonlyArray1<'py, f64>,
    start_speed: PyReadonlyArray1<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    min_speed: Option<f64>,
    acceleration: Option<f64>,
    deceleration: Option<f64>,
    omega_max: f64,
    delay: f64,
    climb_rate: Option<f64>,
    matched: bool,
    tight: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("plan_switch_batch", || {
        let mut ac = aircraft(
            (leader_speed, max_speed, min_speed, acceleration),
            (omega_max, delay, climb_rate),
            matched,
        )?;
        if let Some(down) = deceleration {
            ac = ac.with_deceleration(down).map_err(super::to_py)?;
        }
        let (n, dim) = (displacements.shape()[0], displacements.shape()[1]);
        let d = displacements.as_slice()?;
        let (psi, v) = (start_heading.as_slice()?, start_speed.as_slice()?);
        if psi.len() != n || v.len() != n {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "start_heading, start_speed: expected {n} values each, got {} and {}",
                psi.len(),
                v.len()
            )));
        }
        // A plan costs about 10^5 floating-point operations, a tight bound about 10^7.
        let cost = if tight { 1e7 } else { 1e5 };
        let plans = watched(py, n as f64 * cost, |stop| {
            (0..n)
                .into_par_iter()
                .with_min_len(4)
                .map(|i| {
                    if stop.requested() {
                        return Err(interrupted());
                    }
                    let start = crate::flight::StartState {
                        heading: psi[i],
                        speed: v[i],
                    };
                    let di = &d[i * dim..(i + 1) * dim];
                    let mut p = ac.plan_from(di, &start)?;
                    if tight {
                        p.bound = crate::flight::tight::tightened(&ac, di, &start, &p);
                    }
                    Ok(p)
                })
                .collect::<crate::error::Result<Vec<_>>>()
        })?;
        let mut segments = vec![0.0; n * MAX_PIECES * 4];
        for (i, p) in plans.iter().enumerate() {
            for (k, s) in p.segments.iter().take(MAX_PIECES).enumerate() {
                segments[(i * MAX_PIECES + k) * 4..][..4].copy_from_slice(s);
            }
        }
        let out = PyDict::new(py);
        let column =
            |f: &dyn Fn(&crate::flight::Plan) -> f64| -> Vec<f64> { plans.iter().map(f).collect() };
        out.set_item("time", column(&|p| p.time).into_pyarray(py))?;
        out.set_item("bound", column(&|p| p.bound).into_pyarray(py))?;
        out.set_item(
            "word",
            plans
                .iter()
                .map(|p| p.word)
                .collect::<Vec<u8>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "pieces",
            plans
                .iter()
                .map(|p| p.segments.len() as u8)
                .collect::<Vec<u8>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "segments",
            Array3::from_shape_vec((n, MAX_PIECES, 4), segments)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        Ok(out)
    })
}

/// Standby points for the aircraft model: slot sets points (B, M, D) with weights (B, M),
/// each refined from start (B, D) by [`standby::local_standby`] on the expected plan time
/// (the UAV waiting there in its slot state). Returns a dict: x (B, D), fun (B,) (s).
#[pyfunction]
#[pyo3(signature = (points, weights, start, leader_speed, max_speed, min_speed, acceleration, omega_max, delay, climb_rate, matched))]
#[allow(clippy::too_many_arguments)]
pub(super) fn aircraft_standby_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'py, f64>,
    weights: PyReadonlyArray2<'py, f64>,
    start: PyReadonlyArray2<'py, f64>,
    leader_speed: f64,
    max_speed: f64,
    min_speed: Option<f64>,
    acceleration: Option<f64>,
    omega_max: f64,
    delay: f64,
    climb_rate: Option<f64>,
    matched: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("aircraft_standby_batch", || {
        let ac = aircraft(
            (leader_speed, max_speed, min_speed, acceleration),
            (omega_max, delay, climb_rate),
            matched,
        )?;
        let (b, m, dim) = (points.shape()[0], points.shape()[1], points.shape()[2]);
        let (p, q, x0) = (points.as_slice()?, weights.as_slice()?, start.as_slice()?);
        // Hundreds of plans per set.
        let found = watched(py, (b * m) as f64 * 1e7, |stop| {
            // Each candidate's many nearby switches from its own plan map (a map shared by
            // threads would answer by their timing). Screening only ranks the candidates:
            // anchors reach five times farther (measured on the fixed-wing mission: the same
            // points).
            let time = || {
                let map = PlanMap::new(ac, ac.slot_state());
                move |d: &[f64], refining: bool| {
                    map.time_word(d, if refining { REACH } else { SCREEN_REACH })
                        .0
                }
            };
            let found = standby::screened_standby_sets(
                p,
                q,
                dim,
                x0,
                &time,
                // 1e-4 of the slots' span (1.6 cm over 160 m): a plan's time has kinks in
                // the slot, and finer steps cost halvings, not precision that matters.
                1e-4,
                // The two best after screening: a full plan costs about a millisecond.
                2,
                &|| stop.requested(),
            )
            .ok_or_else(interrupted)?;
            // The points priced by the full planner, as the cost models price them.
            let full = |d: &[f64]| ac.plan(d).map_or(f64::INFINITY, |p| p.time);
            Ok(found
                .into_par_iter()
                .enumerate()
                .map(|(i, (x, _))| {
                    let fx = standby::expected(
                        &p[i * m * dim..(i + 1) * m * dim],
                        &q[i * m..(i + 1) * m],
                        &x,
                        &full,
                    );
                    (x, fx)
                })
                .collect::<Vec<_>>())
        })?;
        super::turn::standby_dict(py, &found, dim)
    })
}

/// Tracked flights of plans: starts and targets (N, 2), the plans' segments (N, S, 4), the
/// model (dt, delay, omega_max, v_min, v_max, accel_max), the leader's speed, the arrival
/// (radius, speed_tol, heading_tol, hold, matched) and a time limit per switch (N,). A dict
/// of arrived (N,), arrival_time (N,), samples (list of (T, 6) arrays when `record`).
#[pyfunction]
#[pyo3(signature = (starts, targets, segments, uav, leader_speed, arrival, time_limit, record))]
#[allow(clippy::too_many_arguments)]
pub(super) fn track_plan_batch<'py>(
    py: Python<'py>,
    starts: PyReadonlyArray2<'py, f64>,
    targets: PyReadonlyArray2<'py, f64>,
    segments: PyReadonlyArray3<'py, f64>,
    uav: super::kinematics::ModelArgs,
    leader_speed: f64,
    arrival: (f64, f64, f64, f64, bool),
    time_limit: PyReadonlyArray1<'py, f64>,
    record: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("track_plan_batch", || {
        let model = super::kinematics::model(uav);
        let (radius, speed_tol, heading_tol, hold, matched) = arrival;
        let arrival = Arrival {
            radius,
            speed_tol,
            heading_tol,
            hold,
            matched,
        };
        let (a, b, seg, limits) = (
            starts.as_slice()?,
            targets.as_slice()?,
            segments.as_slice()?,
            time_limit.as_slice()?,
        );
        let pieces = segments.shape()[1];
        let longest = limits.iter().cloned().fold(0.0, f64::max);
        check_tracking(&model, &arrival, longest, record).map_err(super::to_py)?;
        let steps = limits.iter().sum::<f64>() / model.dt;
        let runs = watched(py, steps, |stop| {
            (0..limits.len())
                .into_par_iter()
                .map(|i| {
                    let plan = plan_rows(seg, i, pieces);
                    track_plan(
                        &model,
                        leader_speed,
                        &plan,
                        [a[2 * i], a[2 * i + 1]],
                        [b[2 * i], b[2 * i + 1]],
                        &arrival,
                        limits[i],
                        record,
                        stop,
                    )
                })
                .collect::<crate::error::Result<Vec<_>>>()
        })?;
        super::kinematics::switches_dict(py, &runs)
    })
}

/// Points of plan flights: segments (N, S, 4) flown from speeds and headings (N,) with the leader at
/// `leader_speed`, at times (T,) ascending: leader-frame points relative to each start
/// (N, T, 3).
#[pyfunction]
#[pyo3(signature = (segments, speeds, headings, leader_speed, times))]
pub(super) fn plan_points_batch<'py>(
    py: Python<'py>,
    segments: PyReadonlyArray3<'py, f64>,
    speeds: PyReadonlyArray1<'py, f64>,
    headings: PyReadonlyArray1<'py, f64>,
    leader_speed: f64,
    times: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
    guarded("plan_points_batch", || {
        let (n, s) = (segments.shape()[0], segments.shape()[1]);
        let (seg, v, t) = (segments.as_slice()?, speeds.as_slice()?, times.as_slice()?);
        let psi = headings.as_slice()?;
        let points: Vec<f64> = py.detach(|| {
            (0..n)
                .into_par_iter()
                .flat_map_iter(|i| {
                    let plan = plan_rows(seg, i, s);
                    crate::flight::points_at(&plan, leader_speed, v[i], psi[i], t)
                        .into_iter()
                        .flatten()
                })
                .collect()
        });
        Ok(Array3::from_shape_vec((n, t.len(), 3), points)
            .map_err(shape)?
            .into_pyarray(py))
    })
}

/// The plan times of many nearby switches from the slot state, for optimizers
/// (`crate::flight::PlanMap`): every time a flyable plan's, the full planner's on nearly
/// every switch. One map lives as long as the object, so a search's later calls re-solve the
/// words of its earlier ones.
#[pyclass(frozen, module = "sdfast._core")]
pub(super) struct PlanTimes {
    map: PlanMap,
}

#[pymethods]
impl PlanTimes {
    #[new]
    #[pyo3(signature = (leader_speed, max_speed, min_speed, acceleration, omega_max, delay, climb_rate, matched, reach=REACH))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        leader_speed: f64,
        max_speed: f64,
        min_speed: Option<f64>,
        acceleration: Option<f64>,
        omega_max: f64,
        delay: f64,
        climb_rate: Option<f64>,
        matched: bool,
        reach: f64,
    ) -> PyResult<Self> {
        if !(reach.is_finite() && reach >= 0.0) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "reach: must be finite and >= 0, got {reach}"
            )));
        }
        let ac = aircraft(
            (leader_speed, max_speed, min_speed, acceleration),
            (omega_max, delay, climb_rate),
            matched,
        )?;
        Ok(PlanTimes {
            map: PlanMap::with_reach(ac, ac.slot_state(), reach),
        })
    }

    /// Plan times (N,) of leader-frame displacements (N, D), +inf where none: the same for
    /// the same calls in the same order, whatever the threads.
    fn times<'py>(
        &self,
        py: Python<'py>,
        displacements: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let (n, dim) = (displacements.shape()[0], displacements.shape()[1]);
        if dim != 2 && dim != 3 {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "displacements: expected shape (N, 2) or (N, 3), got (N, {dim})"
            )));
        }
        let d = displacements.as_slice()?;
        let map = &self.map;
        guarded("PlanTimes.times", || {
            let times = watched(py, n as f64 * 1e5, |stop| {
                map.times(d, dim, &|| stop.requested())
                    .ok_or_else(interrupted)
            })?;
            Ok(times.into_pyarray(py))
        })
    }
}
