//! The standby point of a density (docs/model.md, "Slot densities"): cubature levels refined
//! until two agree, and a uniform polygon's exact spatial median.

use super::*;
use crate::error::{Error, Result};
use crate::median::{geometric_median_batch, Options, Sets, Solution, Weights};
use crate::motion::Speeds;
use crate::parallel::Run;
use crate::standby::time_standby_batch;

/// What a standby point minimizes over the density.
#[derive(Clone, Copy, Debug)]
pub enum Objective {
    /// `E |X - x|`: the spatial median of the density.
    Distance,
    /// `E tau(X - x)`: the expected straight-line switch time.
    Time(Speeds),
}

/// A density's standby point and how well it is known.
#[derive(Clone, Debug)]
pub struct DensityStandby {
    pub x: Vec<f64>,
    /// The objective at `x` on the finest level's nodes (m or s).
    pub fun: f64,
    /// The solver's certified gap on those nodes (the discrete problem).
    pub gap: f64,
    /// `|fun - fun of the level before|`: the cubature's error estimate (0 for nodes).
    pub cubature_error: f64,
    /// The finest level taken, and its number of nodes.
    pub level: u32,
    pub nodes: usize,
    /// Whether two levels agreed to `tol` (relative) before `max_level` or the node cap.
    pub converged: bool,
}

fn solve(
    points: &[f64],
    weights: &[f64],
    d: usize,
    objective: Objective,
    x: &mut [f64],
) -> Result<Solution> {
    let sets = Sets {
        points,
        weights: Weights::Shared(weights),
        m: weights.len(),
        d,
    };
    let opts = Options {
        tol: 1e-10,
        ..Options::default()
    };
    let run = Run::threads(None);
    let sol = match objective {
        Objective::Distance => {
            let mut segment = vec![0.0; 2 * d];
            geometric_median_batch(sets, &opts, x, &mut segment, run)?
        }
        Objective::Time(speeds) => time_standby_batch(sets, &speeds, &opts, x, run)?,
    };
    Ok(sol[0])
}

/// The standby point of `density` for `objective`: levels 0, 1, ... until the objective of two
/// levels in a row agrees to `tol` (relative), or `max_level`, or the node cap.
pub fn standby_for(
    density: &Density,
    objective: Objective,
    tol: f64,
    max_level: u32,
) -> Result<DensityStandby> {
    if !(tol.is_finite() && tol > 0.0) {
        return Err(Error::new(
            "tol",
            format!("must be finite and > 0, got {tol}"),
        ));
    }
    if let (Density::Polygon(vertices), Objective::Distance) = (density, objective) {
        return polygon_median(vertices, tol);
    }
    let d = density.dim();
    let mut best: Option<DensityStandby> = None;
    // Two levels at least: their difference is the error estimate.
    for level in 0..=max_level.max(1) {
        let (points, weights) = match density.cubature(level) {
            Ok(nodes) => nodes,
            Err(e) if level > 0 && e.argument == "level" => break,
            Err(e) => return Err(e),
        };
        let mut x = vec![0.0; d];
        let sol = solve(&points, &weights, d, objective, &mut x)?;
        let error = best
            .as_ref()
            .map_or(f64::INFINITY, |b| (sol.fun - b.fun).abs());
        let exact = matches!(density, Density::Nodes { .. });
        let found = DensityStandby {
            x,
            fun: sol.fun,
            gap: sol.gap,
            cubature_error: if exact { 0.0 } else { error },
            level,
            nodes: weights.len(),
            converged: exact || error <= tol * sol.fun.abs(),
        };
        let done = found.converged;
        best = Some(found);
        if done {
            break;
        }
    }
    let best = best.expect("level 0 is always solved");
    if best.cubature_error.is_infinite() {
        return Err(Error::new(
            "density",
            format!(
                "its cubature needs more than {MAX_NODES} nodes at level 1 in {d} dimensions, so its error cannot be estimated: give nodes instead"
            ),
        ));
    }
    Ok(best)
}

/// `(integral of |y - x| dA, integral of (y - x) / |y - x| dA)` over a simple polygon, in
/// closed form: the polygon is the signed sum of the triangles (x, v_i, v_i+1), and over a
/// triangle with its apex at x, in polar coordinates about x with the far edge on the line at
/// distance h, `int r dA = [h rho s / 6 + h^3 asinh(s / h) / 6]` and
/// `int u dA = [h^2 asinh(s / h) / 2] n + [h rho / 2] e` between the edge's ends, where s is
/// the position along the edge (direction e) from the foot of the perpendicular (direction
/// n), and rho the distance from x.
pub(super) fn polygon_moments(vertices: &[[f64; 2]], x: [f64; 2]) -> (f64, [f64; 2]) {
    let (mut dist, mut unit) = (0.0, [0.0; 2]);
    for (k, &a) in vertices.iter().enumerate() {
        let b = vertices[(k + 1) % vertices.len()];
        let (pa, pb) = ([a[0] - x[0], a[1] - x[1]], [b[0] - x[0], b[1] - x[1]]);
        let edge = [pb[0] - pa[0], pb[1] - pa[1]];
        let length = edge[0].hypot(edge[1]);
        let cross = pa[0] * pb[1] - pa[1] * pb[0];
        if length == 0.0 || cross == 0.0 {
            continue; // a degenerate triangle: nothing to add
        }
        let e = [edge[0] / length, edge[1] / length];
        let sign = cross.signum();
        let h = cross.abs() / length;
        // The foot of the perpendicular is at pa - (pa . e) e; n points from x to it.
        let sa = pa[0] * e[0] + pa[1] * e[1];
        let n = [(pa[0] - sa * e[0]) / h, (pa[1] - sa * e[1]) / h];
        let sb = sa + length;
        let (ra, rb) = (pa[0].hypot(pa[1]), pb[0].hypot(pb[1]));
        let (asa, asb) = ((sa / h).asinh(), (sb / h).asinh());
        dist += sign * (h * (rb * sb - ra * sa) / 6.0 + h * h * h * (asb - asa) / 6.0);
        let (along_n, along_e) = (h * h * (asb - asa) / 2.0, h * (rb - ra) / 2.0);
        for c in 0..2 {
            unit[c] += sign * (along_n * n[c] + along_e * e[c]);
        }
    }
    (dist, unit)
}

/// The spatial median of a uniform polygon by Newton's method on the closed-form expected
/// distance (its gradient exact, its Hessian by central differences of the gradient), with
/// a backtracking line search. The certified gap is `|grad f| max_v |v - x|`: f is convex and
/// the median lies in the polygon's convex hull.
pub(super) fn polygon_median(vertices: &[[f64; 2]], tol: f64) -> Result<DensityStandby> {
    // Signed, as the moments are: either orientation gives the same positive ratios.
    let area = twice_area(vertices) / 2.0;
    let f = |x: [f64; 2]| polygon_moments(vertices, x).0 / area;
    let grad = |x: [f64; 2]| {
        let u = polygon_moments(vertices, x).1;
        [-u[0] / area, -u[1] / area]
    };
    let reach = |x: [f64; 2]| {
        vertices
            .iter()
            .fold(0.0f64, |m, v| m.max((v[0] - x[0]).hypot(v[1] - x[1])))
    };
    let n = vertices.len() as f64;
    let mut x = vertices
        .iter()
        .fold([0.0; 2], |c, v| [c[0] + v[0] / n, c[1] + v[1] / n]);
    let size = reach(x);
    let mut fx = f(x);
    for _ in 0..100 {
        let g = grad(x);
        let step = 1e-6 * size;
        let mut hess = [[0.0; 2]; 2];
        for c in 0..2 {
            let (mut up, mut down) = (x, x);
            up[c] += step;
            down[c] -= step;
            let (gu, gd) = (grad(up), grad(down));
            for r in 0..2 {
                hess[r][c] = (gu[r] - gd[r]) / (2.0 * step);
            }
        }
        let det = hess[0][0] * hess[1][1] - hess[0][1] * hess[1][0];
        let mut dx = if det > 0.0 && hess[0][0] > 0.0 {
            [
                -(hess[1][1] * g[0] - hess[0][1] * g[1]) / det,
                -(hess[0][0] * g[1] - hess[1][0] * g[0]) / det,
            ]
        } else {
            [-g[0] * size, -g[1] * size] // steepest descent where the Hessian is not usable
        };
        let mut moved = false;
        for _ in 0..60 {
            let trial = [x[0] + dx[0], x[1] + dx[1]];
            let ft = f(trial);
            if ft <= fx {
                moved = ft < fx || trial != x;
                (x, fx) = (trial, ft);
                break;
            }
            dx = [dx[0] / 2.0, dx[1] / 2.0];
        }
        if !moved || dx[0].hypot(dx[1]) <= 1e-14 * size {
            break;
        }
    }
    let g = grad(x);
    let gap = g[0].hypot(g[1]) * reach(x);
    Ok(DensityStandby {
        x: x.to_vec(),
        fun: fx,
        gap,
        cubature_error: 0.0,
        level: 0,
        nodes: 0,
        converged: gap <= tol * fx.abs(),
    })
}
