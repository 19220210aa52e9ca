//! Bindings of the slot densities (crate::density).

use super::median::shape;
use super::{guarded, to_py};
use crate::density::{standby_for, Density, Objective};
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
