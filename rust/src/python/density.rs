//! Bindings of the slot densities (crate::density).

use super::median::shape;
use super::{guarded, to_py, watched};
use crate::density::{
    aircraft_monte_carlo, monte_carlo, standby_for, Density, DensityMission, DensitySavings,
    Family, Flights, Formations, Objective, Sampler, HIST_BINS, HIST_LOW,
};
use crate::flight::PlanMap;
use crate::motion::Speeds;
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A density from its kind and flat parts: box (lo, hi), polygon (vertices x, y, ...),
/// gaussian (mean, sd, lo, hi), nodes (points, weights) in dimension `dim`.
fn density(kind: &str, parts: Vec<Vec<f64>>, dim: usize) -> PyResult<Density> {
    let mut parts = parts.into_iter();
    let mut next = || parts.next().unwrap_or_default();
    let made = match kind {
        "box" => Density::new_box(next(), next()),
        "polygon" => Density::new_polygon(next().chunks(2).map(|v| [v[0], v[1]]).collect()),
        "gaussian" => Density::new_gaussian(next(), next(), next(), next()),
        "nodes" => Density::new_nodes(next(), next(), dim),
        _ => Err(crate::error::Error::new(
            "density",
            format!("unknown kind {kind:?}"),
        )),
    };
    made.map_err(to_py)
}

/// Cubature nodes (n, d) and weights (n,) summing to 1 of a density at `level`.
#[pyfunction]
#[pyo3(signature = (kind, parts, dim, level))]
pub(super) fn density_cubature<'py>(
    py: Python<'py>,
    kind: &str,
    parts: Vec<Vec<f64>>,
    dim: usize,
    level: u32,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("density_cubature", || {
        let density = density(kind, parts, dim)?;
        let d = density.dim();
        let (points, weights) = py.detach(|| density.cubature(level)).map_err(to_py)?;
        let out = PyDict::new(py);
        let n = weights.len();
        out.set_item(
            "points",
            Array2::from_shape_vec((n, d), points)
                .map_err(shape)?
                .into_pyarray(py),
        )?;
        out.set_item("weights", weights.into_pyarray(py))?;
        Ok(out)
    })
}

/// A density's standby point: objective "distance" or "time" (with speeds (V_l, V_max)).
/// Returns a dict: x (d,), fun, gap, cubature_error, level, nodes, converged.
#[pyfunction]
#[pyo3(signature = (kind, parts, dim, objective, speeds, tol, max_level))]
#[allow(clippy::too_many_arguments)]
pub(super) fn density_standby<'py>(
    py: Python<'py>,
    kind: &str,
    parts: Vec<Vec<f64>>,
    dim: usize,
    objective: &str,
    speeds: Option<(f64, f64)>,
    tol: f64,
    max_level: u32,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("density_standby", || {
        let density = density(kind, parts, dim)?;
        let objective = match (objective, speeds) {
            ("time", Some((vl, vm))) => Objective::Time(Speeds::new(vl, vm, None).map_err(to_py)?),
            _ => Objective::Distance,
        };
        let found = py
            .detach(|| standby_for(&density, objective, tol, max_level))
            .map_err(to_py)?;
        let out = PyDict::new(py);
        out.set_item("x", found.x.into_pyarray(py))?;
        out.set_item("fun", found.fun)?;
        out.set_item("gap", found.gap)?;
        out.set_item("cubature_error", found.cubature_error)?;
        out.set_item("level", found.level)?;
        out.set_item("nodes", found.nodes)?;
        out.set_item("converged", found.converged)?;
        Ok(out)
    })
}

/// Expected mission times under a density (cubature) and the Monte Carlo of Delta: `horizon`
/// commands drawn independently, from `start`, Approach 2 waiting at `standby`. Returns a
/// dict of [`crate::density::DensitySavings`]'s fields.
#[pyfunction]
#[pyo3(signature = (kind, parts, dim, start, standby, horizon, speeds, samples, seed))]
#[allow(clippy::too_many_arguments)]
pub(super) fn density_savings<'py>(
    py: Python<'py>,
    kind: &str,
    parts: Vec<Vec<f64>>,
    dim: usize,
    start: Vec<f64>,
    standby: Vec<f64>,
    horizon: usize,
    speeds: (f64, f64),
    samples: u64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("density_savings", || {
        let density = density(kind, parts, dim)?;
        let speeds = Speeds::new(speeds.0, speeds.1, None).map_err(to_py)?;
        let mission = DensityMission {
            density: &density,
            start: &start,
            standby: &standby,
            horizon,
            speeds,
        };
        let steps = samples as f64 * horizon as f64 * 2.0 + 1.7e7;
        let r = watched(py, steps, |stop| mission.evaluate(samples, seed, stop))?;
        let out = PyDict::new(py);
        for (key, value) in [
            ("t0_mean", r.t0_mean),
            ("tp_mean", r.tp_mean),
            ("t0_error", r.t0_error),
            ("tp_error", r.tp_error),
            ("delta_avg", r.delta_avg),
            ("delta_avg_se", r.delta_avg_se),
            ("faster_share", r.faster_share),
            ("faster_share_se", r.faster_share_se),
            ("mc_t0_mean", r.mc_t0_mean),
            ("mc_t0_se", r.mc_t0_se),
            ("mc_tp_mean", r.mc_tp_mean),
            ("mc_tp_se", r.mc_tp_se),
        ] {
            out.set_item(key, value)?;
        }
        out.set_item("level", r.level)?;
        out.set_item("pair_level", r.pair_level)?;
        set_histogram(&out, r)?;
        Ok(out)
    })
}

/// The Monte Carlo fields of [`DensitySavings`] as a dict, with Delta's histogram.
fn monte_carlo_dict<'py>(py: Python<'py>, r: DensitySavings) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (key, value) in [
        ("delta_avg", r.delta_avg),
        ("delta_avg_se", r.delta_avg_se),
        ("faster_share", r.faster_share),
        ("faster_share_se", r.faster_share_se),
        ("t0_mean", r.mc_t0_mean),
        ("t0_se", r.mc_t0_se),
        ("tp_mean", r.mc_tp_mean),
        ("tp_se", r.mc_tp_se),
    ] {
        out.set_item(key, value)?;
    }
    set_histogram(&out, r)?;
    Ok(out)
}

/// `samples`, `pathological` and Delta's histogram: `delta_hist` counts on `delta_edges`,
/// `delta_below` the count under the first edge.
fn set_histogram(out: &Bound<'_, PyDict>, r: DensitySavings) -> PyResult<()> {
    let py = out.py();
    out.set_item("samples", r.samples)?;
    out.set_item("pathological", r.pathological)?;
    out.set_item("delta_hist", r.delta_hist.into_pyarray(py))?;
    out.set_item("delta_below", r.delta_below)?;
    let edges: Vec<f64> = (0..=HIST_BINS)
        .map(|k| HIST_LOW + (1.0 - HIST_LOW) * k as f64 / HIST_BINS as f64)
        .collect();
    out.set_item("delta_edges", edges.into_pyarray(py))?;
    Ok(())
}

/// Runs a formation Monte Carlo with the GIL released and Ctrl-C watched: every UAV from
/// its start (`starts`, row-major), Approach 2 waiting at `standbys`.
fn formation_run<'py>(
    py: Python<'py>,
    formations: &Formations,
    (starts, standbys): (&[f64], &[f64]),
    (horizon, speeds): (usize, (f64, f64)),
    (samples, seed): (u64, u64),
) -> PyResult<Bound<'py, PyDict>> {
    let speeds = Speeds::new(speeds.0, speeds.1, None).map_err(to_py)?;
    let flights = &Flights {
        starts,
        standbys,
        horizon,
        speeds: &speeds,
    };
    let steps = samples as f64 * (flights.horizon * flights.starts.len()) as f64;
    let mut r = DensitySavings::default();
    watched(py, steps, |stop| {
        monte_carlo(formations, flights, (samples, seed), stop, &mut r)
    })?;
    monte_carlo_dict(py, r)
}

/// The formation's Monte Carlo under per-UAV densities: `uavs` of (kind, parts, dim), each
/// with its start and standby point; a command's time is the last UAV's. Returns a dict of
/// the Monte Carlo fields of [`DensitySavings`].
#[pyfunction]
#[pyo3(signature = (uavs, starts, standbys, horizon, speeds, samples, seed))]
#[allow(clippy::too_many_arguments)]
pub(super) fn density_formation<'py>(
    py: Python<'py>,
    uavs: Vec<(String, Vec<Vec<f64>>, usize)>,
    starts: Vec<f64>,
    standbys: Vec<f64>,
    horizon: usize,
    speeds: (f64, f64),
    samples: u64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("density_formation", || {
        let densities = uavs
            .into_iter()
            .map(|(kind, parts, dim)| density(&kind, parts, dim))
            .collect::<PyResult<Vec<_>>>()?;
        let samplers = densities
            .iter()
            .map(Sampler::new)
            .collect::<crate::error::Result<Vec<_>>>()
            .map_err(to_py)?;
        let formations = Formations::Independent(samplers);
        formation_run(
            py,
            &formations,
            (&starts, &standbys),
            (horizon, speeds),
            (samples, seed),
        )
    })
}

/// The formation's Monte Carlo under a family: `base` (n x d, flat) scaled within `scale`
/// and turned within `rotation` once per command; as [`density_formation`] otherwise.
#[pyfunction]
#[pyo3(signature = (base, dim, scale, rotation, starts, standbys, horizon, speeds, samples, seed))]
#[allow(clippy::too_many_arguments)]
pub(super) fn density_family<'py>(
    py: Python<'py>,
    base: Vec<f64>,
    dim: usize,
    scale: (f64, f64),
    rotation: (f64, f64),
    starts: Vec<f64>,
    standbys: Vec<f64>,
    horizon: usize,
    speeds: (f64, f64),
    samples: u64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("density_family", || {
        let family = Family::new(base, dim, scale, rotation).map_err(to_py)?;
        let formations = Formations::Family(&family);
        formation_run(
            py,
            &formations,
            (&starts, &standbys),
            (horizon, speeds),
            (samples, seed),
        )
    })
}

/// The savings Monte Carlo under the aircraft model: the formations of `uavs` (densities,
/// as [`density_formation`]) or of `family` (base, dim, scale, rotation), every flight a
/// plan from the slot state to the slot state of the envelope `model` (leader, max, min,
/// acceleration; omega_max, delay, climb; matched). Returns a dict: `uavs`, a list of dicts
/// of the Monte Carlo fields per UAV, `formation`, the same for the formation, and
/// `switches`, the distinct switches planned.
#[pyfunction]
#[pyo3(signature = (uavs, family, starts, standbys, horizon, model, samples, seed))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(super) fn density_aircraft_savings<'py>(
    py: Python<'py>,
    uavs: Vec<(String, Vec<Vec<f64>>, usize)>,
    family: Option<(Vec<f64>, usize, (f64, f64), (f64, f64))>,
    starts: Vec<f64>,
    standbys: Vec<f64>,
    horizon: usize,
    model: (
        (f64, f64, Option<f64>, Option<f64>),
        (f64, f64, Option<f64>),
        bool,
    ),
    samples: u64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    guarded("density_aircraft_savings", || {
        let ac = super::flight::aircraft(model.0, model.1, model.2)?;
        let map = PlanMap::new(ac, ac.slot_state());
        let densities = uavs
            .into_iter()
            .map(|(kind, parts, dim)| density(&kind, parts, dim))
            .collect::<PyResult<Vec<_>>>()?;
        let fam = family
            .map(|(base, dim, scale, rotation)| Family::new(base, dim, scale, rotation))
            .transpose()
            .map_err(to_py)?;
        let formations = match &fam {
            Some(f) => Formations::Family(f),
            None => Formations::Independent(
                densities
                    .iter()
                    .map(Sampler::new)
                    .collect::<crate::error::Result<Vec<_>>>()
                    .map_err(to_py)?,
            ),
        };
        // About a re-solved plan (tens of microseconds) per switch.
        let steps = samples as f64 * (horizon * starts.len()) as f64 * 50.0;
        let r = watched(py, steps, |stop| {
            aircraft_monte_carlo(
                &formations,
                (&starts, &standbys),
                horizon,
                &map,
                (samples, seed),
                stop,
            )
        })?;
        let out = PyDict::new(py);
        let per_uav = r
            .uavs
            .into_iter()
            .map(|u| monte_carlo_dict(py, u))
            .collect::<PyResult<Vec<_>>>()?;
        out.set_item("uavs", per_uav)?;
        out.set_item("formation", monte_carlo_dict(py, r.formation)?)?;
        out.set_item("switches", r.switches)?;
        Ok(out)
    })
}
