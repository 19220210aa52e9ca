//! Slots drawn from a continuous set (docs/model.md, "Slot densities"): a uniform box (any D),
//! a uniform polygon (2-D), a Gaussian truncated to a box, or weighted nodes (the finite
//! case). Deterministic cubature turns a density into weighted nodes, so the existing weighted
//! solvers (median, time-optimal standby) give its standby point; levels are refined until two
//! agree.

use crate::error::{Error, Result};
use gauss_quad::legendre::GaussLegendre;
use rayon::prelude::*;

mod aircraft;
mod family;
mod savings;
mod standby;
pub use aircraft::*;
pub use family::*;
pub use savings::*;
pub use standby::*;

/// Gauss-Legendre points per cell and axis (exact for degree 5 on each cell).
const POINTS: usize = 3;
/// Most nodes a level may have: finer levels are not taken.
pub const MAX_NODES: usize = 1 << 22;

/// A probability density of one UAV's slot.
#[derive(Clone, Debug, PartialEq)]
pub enum Density {
    /// Uniform over the box `[lo, hi]` (each axis).
    Box { lo: Vec<f64>, hi: Vec<f64> },
    /// Uniform over a simple polygon (vertices in order).
    Polygon(Vec<[f64; 2]>),
    /// Independent normal axes (`mean`, `sd`) truncated to the box `[lo, hi]`.
    Gaussian {
        mean: Vec<f64>,
        sd: Vec<f64>,
        lo: Vec<f64>,
        hi: Vec<f64>,
    },
    /// Point masses: `points` (n x d) with `weights` (summing to anything positive).
    Nodes {
        points: Vec<f64>,
        weights: Vec<f64>,
        d: usize,
    },
}

fn check_box(lo: &[f64], hi: &[f64]) -> Result<()> {
    if lo.is_empty() || lo.len() != hi.len() {
        return Err(Error::new(
            "hi",
            format!(
                "expected as many upper bounds as lower bounds (at least one), got {} and {}",
                lo.len(),
                hi.len()
            ),
        ));
    }
    if lo.iter().chain(hi).any(|v| !v.is_finite()) {
        return Err(Error::new("lo", "the box's bounds must be finite"));
    }
    if lo.iter().zip(hi).any(|(a, b)| !(a < b)) {
        return Err(Error::new(
            "hi",
            "every upper bound must exceed its lower bound",
        ));
    }
    Ok(())
}

/// Twice the signed area of a polygon (shoelace).
fn twice_area(v: &[[f64; 2]]) -> f64 {
    (0..v.len())
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

fn triangle_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
}

impl Density {
    pub fn new_box(lo: Vec<f64>, hi: Vec<f64>) -> Result<Self> {
        check_box(&lo, &hi)?;
        Ok(Density::Box { lo, hi })
    }

    /// A simple polygon with at least three vertices and a positive area (self-intersecting
    /// outlines are refused: their triangles would not cover them once).
    pub fn new_polygon(vertices: Vec<[f64; 2]>) -> Result<Self> {
        if vertices.len() < 3 {
            return Err(Error::new(
                "vertices",
                format!(
                    "a polygon needs at least 3 vertices, got {}",
                    vertices.len()
                ),
            ));
        }
        if vertices.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::new(
                "vertices",
                "must be finite (NaN or infinity found)",
            ));
        }
        let area = 0.5 * twice_area(&vertices).abs();
        let tri = Density::triangles(&vertices)?;
        let covered: f64 = tri.iter().map(|t| triangle_area(t[0], t[1], t[2])).sum();
        if !(area > 0.0) || (covered - area).abs() > 1e-9 * area {
            return Err(Error::new(
                "vertices",
                "must outline a simple polygon with a positive area (no crossing edges)",
            ));
        }
        Ok(Density::Polygon(vertices))
    }

    pub fn new_gaussian(mean: Vec<f64>, sd: Vec<f64>, lo: Vec<f64>, hi: Vec<f64>) -> Result<Self> {
        check_box(&lo, &hi)?;
        if mean.len() != lo.len() || sd.len() != lo.len() {
            return Err(Error::new(
                "mean",
                format!(
                    "expected {} values for mean and sd (one per axis of the box), got {} and {}",
                    lo.len(),
                    mean.len(),
                    sd.len()
                ),
            ));
        }
        if mean.iter().any(|v| !v.is_finite()) {
            return Err(Error::new("mean", "must be finite"));
        }
        if sd.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(Error::new(
                "sd",
                "every standard deviation must be finite and > 0",
            ));
        }
        Ok(Density::Gaussian { mean, sd, lo, hi })
    }

    pub fn new_nodes(points: Vec<f64>, weights: Vec<f64>, d: usize) -> Result<Self> {
        if d == 0 || points.is_empty() || points.len() != weights.len() * d {
            return Err(Error::new(
                "weights",
                "expected one weight per point (at least one point)",
            ));
        }
        if points.iter().any(|v| !v.is_finite()) {
            return Err(Error::new(
                "points",
                "must be finite (NaN or infinity found)",
            ));
        }
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0))
            || !weights.iter().any(|&w| w > 0.0)
        {
            return Err(Error::new(
                "weights",
                "must be finite and >= 0, with at least one > 0",
            ));
        }
        Ok(Density::Nodes { points, weights, d })
    }

    /// The dimension of the slots.
    pub fn dim(&self) -> usize {
        match self {
            Density::Box { lo, .. } | Density::Gaussian { lo, .. } => lo.len(),
            Density::Polygon(_) => 2,
            Density::Nodes { d, .. } => *d,
        }
    }

    /// The largest coordinate magnitude of any slot it gives.
    fn reach(&self) -> f64 {
        let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        match self {
            Density::Box { lo, hi } | Density::Gaussian { lo, hi, .. } => {
                largest(lo).max(largest(hi))
            }
            Density::Polygon(v) => largest(v.as_flattened()),
            Density::Nodes { points, .. } => largest(points),
        }
    }

    fn triangles(vertices: &[[f64; 2]]) -> Result<Vec<[[f64; 2]; 3]>> {
        let flat: Vec<f64> = vertices.iter().flatten().copied().collect();
        let index = earcutr::earcut(&flat, &[], 2)
            .map_err(|_| Error::new("vertices", "could not be cut into triangles"))?;
        Ok(index
            .chunks_exact(3)
            .map(|t| [vertices[t[0]], vertices[t[1]], vertices[t[2]]])
            .collect())
    }

    /// Nodes (n x d, row-major) and weights summing to 1 of cubature level `level`: boxes
    /// and Gaussians split each axis into `2^level` cells with 3 Gauss-Legendre points each,
    /// polygons cut each triangle into `4^level` with 9 collapsed Gauss points each; nodes are
    /// themselves at every level.
    pub fn cubature(&self, level: u32) -> Result<(Vec<f64>, Vec<f64>)> {
        let d = self.dim();
        let too_many = |n: f64| {
            Error::new(
                "level",
                format!(
                    "level {level} needs {n:.3e} nodes, more than {MAX_NODES}: ask for less precision"
                ),
            )
        };
        let (points, mut weights) = match self {
            Density::Nodes {
                points, weights, ..
            } => (points.clone(), weights.clone()),
            Density::Box { lo, hi } => {
                let per_axis = POINTS as f64 * 2f64.powi(level as i32);
                if per_axis.powi(d as i32) > MAX_NODES as f64 {
                    return Err(too_many(per_axis.powi(d as i32)));
                }
                tensor(lo, hi, level, |_, _| 1.0)
            }
            Density::Gaussian { mean, sd, lo, hi } => {
                let per_axis = POINTS as f64 * 2f64.powi(level as i32);
                if per_axis.powi(d as i32) > MAX_NODES as f64 {
                    return Err(too_many(per_axis.powi(d as i32)));
                }
                tensor(lo, hi, level, |a, x| {
                    let z = (x - mean[a]) / sd[a];
                    (-0.5 * z * z).exp()
                })
            }
            Density::Polygon(vertices) => {
                let tri = Density::triangles(vertices)?;
                let n = tri.len() as f64 * 4f64.powi(level as i32) * (POINTS * POINTS) as f64;
                if n > MAX_NODES as f64 {
                    return Err(too_many(n));
                }
                polygon_nodes(&tri, level)
            }
        };
        let total: f64 = weights.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(Error::new(
                "density",
                "its cubature weights vanish (a Gaussian far outside its box?)",
            ));
        }
        weights.iter_mut().for_each(|w| *w /= total);
        Ok((points, weights))
    }
}

/// The Gauss-Legendre rule on `[0, 1]`: (node, weight) pairs.
fn unit_rule() -> Vec<(f64, f64)> {
    let rule = GaussLegendre::new(POINTS.try_into().expect("POINTS > 0"));
    rule.iter()
        .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
        .collect()
}

/// Tensor composite Gauss-Legendre over the box, each node weighted by `factor(axis, x)` per
/// axis (1 for a uniform box).
fn tensor(
    lo: &[f64],
    hi: &[f64],
    level: u32,
    factor: impl Fn(usize, f64) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let rule = unit_rule();
    let cells = 1usize << level;
    let axes: Vec<Vec<(f64, f64)>> = (0..lo.len())
        .map(|a| {
            let h = (hi[a] - lo[a]) / cells as f64;
            (0..cells)
                .flat_map(|c| {
                    let start = lo[a] + h * c as f64;
                    rule.iter().map(move |&(x, w)| (start + h * x, h * w))
                })
                .map(|(x, w)| (x, w * factor(a, x)))
                .collect()
        })
        .collect();
    let n: usize = axes.iter().map(Vec::len).product();
    let d = lo.len();
    let (mut points, mut weights) = (Vec::with_capacity(n * d), Vec::with_capacity(n));
    for i in 0..n {
        let (mut rest, mut w) = (i, 1.0);
        for axis in &axes {
            let (x, wa) = axis[rest % axis.len()];
            rest /= axis.len();
            points.push(x);
            w *= wa;
        }
        weights.push(w);
    }
    (points, weights)
}

/// Each triangle cut `level` times into four by its midpoints, with the collapsed (Duffy)
/// tensor rule on each: barycentric `(1 - u, u (1 - v), u v)`, Jacobian `2 A u`.
fn polygon_nodes(triangles: &[[[f64; 2]; 3]], level: u32) -> (Vec<f64>, Vec<f64>) {
    let mut tri = triangles.to_vec();
    for _ in 0..level {
        let mid = |a: [f64; 2], b: [f64; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        tri = tri
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
                [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
            })
            .collect();
    }
    let rule = unit_rule();
    let (mut points, mut weights) = (vec![], vec![]);
    for &[a, b, c] in &tri {
        let area = triangle_area(a, b, c);
        for &(u, wu) in &rule {
            for &(v, wv) in &rule {
                let (l1, l2) = (u * (1.0 - v), u * v);
                let l0 = 1.0 - u;
                points.push(l0 * a[0] + l1 * b[0] + l2 * c[0]);
                points.push(l0 * a[1] + l1 * b[1] + l2 * c[1]);
                weights.push(2.0 * area * u * wu * wv);
            }
        }
    }
    (points, weights)
}
