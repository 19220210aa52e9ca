//! Slots drawn from a continuous set (docs/model.md, "Slot densities"): a uniform box (any D),
//! a uniform polygon (2-D), a Gaussian truncated to a box, or weighted nodes (the finite
//! case). Deterministic cubature turns a density into weighted nodes, so the existing weighted
//! solvers (median, time-optimal standby) give its standby point; levels are refined until two
//! agree.

use crate::error::{Error, Result};
use crate::median::{geometric_median_batch, Options, Sets, Solution, Weights};
use crate::motion::Speeds;
use crate::parallel::{interrupted, Run, Stop};
use crate::standby::time_standby_batch;
use gauss_quad::legendre::GaussLegendre;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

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

/// Draws from a density (for the Monte Carlo of mission times).
pub struct Sampler<'a> {
    density: &'a Density,
    /// Polygon triangles and their cumulative areas; node cumulative weights.
    triangles: Vec<[[f64; 2]; 3]>,
    cumulative: Vec<f64>,
}

/// Normal proposals tried per axis before a truncated Gaussian is declared unsampleable.
const MAX_TRIES: usize = 1_000_000;

impl<'a> Sampler<'a> {
    pub fn new(density: &'a Density) -> Result<Self> {
        let (mut triangles, mut cumulative) = (vec![], vec![]);
        match density {
            Density::Polygon(v) => {
                triangles = Density::triangles(v)?;
                let mut total = 0.0;
                for t in &triangles {
                    total += triangle_area(t[0], t[1], t[2]);
                    cumulative.push(total);
                }
            }
            Density::Nodes { weights, .. } => {
                let mut total = 0.0;
                for w in weights {
                    total += w;
                    cumulative.push(total);
                }
            }
            _ => {}
        }
        Ok(Sampler {
            density,
            triangles,
            cumulative,
        })
    }

    /// The index `i` with `cumulative[i - 1] <= u * total < cumulative[i]`.
    fn pick(&self, rng: &mut impl Rng) -> usize {
        let total = *self.cumulative.last().expect("at least one piece");
        let u = rng.random::<f64>() * total;
        self.cumulative
            .partition_point(|&c| c <= u)
            .min(self.cumulative.len() - 1)
    }

    /// One point into `out` (d values).
    pub fn draw(&self, rng: &mut impl Rng, out: &mut [f64]) -> Result<()> {
        match self.density {
            Density::Box { lo, hi } => {
                for (o, (a, b)) in out.iter_mut().zip(lo.iter().zip(hi)) {
                    *o = a + (b - a) * rng.random::<f64>();
                }
            }
            Density::Polygon(_) => {
                let [a, b, c] = self.triangles[self.pick(rng)];
                let (mut r1, mut r2) = (rng.random::<f64>(), rng.random::<f64>());
                if r1 + r2 > 1.0 {
                    (r1, r2) = (1.0 - r1, 1.0 - r2);
                }
                for k in 0..2 {
                    out[k] = a[k] + r1 * (b[k] - a[k]) + r2 * (c[k] - a[k]);
                }
            }
            Density::Gaussian { mean, sd, lo, hi } => {
                for (k, o) in out.iter_mut().enumerate() {
                    let normal = Normal::new(mean[k], sd[k])
                        .map_err(|_| Error::new("sd", "not a valid normal distribution"))?;
                    *o = (0..MAX_TRIES)
                        .map(|_| normal.sample(rng))
                        .find(|x| (lo[k]..=hi[k]).contains(x))
                        .ok_or_else(|| {
                            Error::new(
                                "lo",
                                format!(
                                    "the box holds too little of the Gaussian to sample it on axis {k} (under 1 in {MAX_TRIES} draws)"
                                ),
                            )
                        })?;
                }
            }
            Density::Nodes { points, d, .. } => {
                let i = self.pick(rng);
                out.copy_from_slice(&points[i * d..(i + 1) * d]);
            }
        }
        Ok(())
    }
}

/// A mission of `horizon` commands drawn independently from a density, from `start`.
#[derive(Clone, Debug)]
pub struct DensityMission<'a> {
    pub density: &'a Density,
    pub start: &'a [f64],
    pub standby: &'a [f64],
    pub horizon: usize,
    pub speeds: Speeds,
}

/// Exact expectations by cubature, and the Monte Carlo of the ratio statistics.
#[derive(Clone, Debug, Default)]
pub struct DensitySavings {
    /// `E t_0 = L E tau(X - SD)` and `E t_p = E tau(X - start) + (L - 1) E tau(X' - X)`.
    pub t0_mean: f64,
    pub tp_mean: f64,
    /// Their changes from the next coarser levels: the cubature error estimates.
    pub t0_error: f64,
    pub tp_error: f64,
    /// The cubature levels used for single and pair expectations, and the pair level's nodes.
    pub level: u32,
    pub pair_level: u32,
    /// Monte Carlo: mean Delta and its standard error, the share where Approach 2 is faster,
    /// and t_0, t_p means with standard errors.
    pub samples: u64,
    pub delta_avg: f64,
    pub delta_avg_se: f64,
    pub faster_share: f64,
    pub faster_share_se: f64,
    pub mc_t0_mean: f64,
    pub mc_t0_se: f64,
    pub mc_tp_mean: f64,
    pub mc_tp_se: f64,
    /// Scenarios with `t_p = 0` (left out of Delta).
    pub pathological: u64,
}

/// Nodes of a pair expectation: at most this many (the double sum is their square).
const PAIR_NODES: usize = 4096;
/// Monte Carlo scenarios per seeded chunk (the result does not depend on the threads).
const CHUNK: u64 = 1 << 14;

impl DensityMission<'_> {
    fn tau(&self, a: &[f64], b: &[f64], diff: &mut [f64]) -> f64 {
        switch_time(&self.speeds, a, b, diff)
    }

    /// The finest level with at most `cap` nodes (level 0 at least).
    fn nodes_within(&self, cap: usize, max_level: u32) -> Result<(u32, usize)> {
        let mut best = None;
        for level in 0..=max_level {
            match self.density.cubature(level) {
                Ok((_, w)) if w.len() <= cap || best.is_none() => {
                    best = Some((level, w.len()));
                    if matches!(self.density, Density::Nodes { .. }) {
                        break;
                    }
                }
                Ok(_) => break,
                Err(e) if best.is_some() && e.argument == "level" => break,
                Err(e) => return Err(e),
            }
        }
        Ok(best.expect("level 0"))
    }

    /// Exact expectations by cubature (single sums on up to [`MAX_NODES`] / 16 nodes, the
    /// pair sum on up to [`PAIR_NODES`]), then `samples` Monte Carlo scenarios from `seed`.
    pub fn evaluate(&self, samples: u64, seed: u64, stop: &Stop) -> Result<DensitySavings> {
        let d = self.density.dim();
        if self.start.len() != d || self.standby.len() != d {
            return Err(Error::new(
                "start",
                format!("expected {d} coordinates for start and standby (the density's dimension)"),
            ));
        }
        if self.horizon == 0 {
            return Err(Error::new("horizon", "must be at least 1 command"));
        }
        let l = self.horizon as f64;
        // (E tau(X - SD), E tau(X - start)) and E tau(X' - X) on a level's nodes.
        let singles = |level: u32| -> Result<(f64, f64)> {
            let (p, w) = self.density.cubature(level)?;
            let mut diff = vec![0.0; d];
            let mut expect = |from: &[f64]| -> f64 {
                p.chunks(d)
                    .zip(&w)
                    .map(|(x, wi)| wi * self.tau(from, x, &mut diff))
                    .sum::<f64>()
            };
            Ok((expect(self.standby), expect(self.start)))
        };
        let pairs = |level: u32| -> Result<f64> {
            let (q, v) = self.density.cubature(level)?;
            Ok(q.par_chunks(d)
                .zip(&v)
                .map(|(a, va)| {
                    let mut diff = vec![0.0; d];
                    va * q
                        .chunks(d)
                        .zip(&v)
                        .map(|(b, vb)| vb * self.tau(a, b, &mut diff))
                        .sum::<f64>()
                })
                .sum())
        };
        let (level, pair_level) = (
            self.nodes_within(MAX_NODES / 16, 12)?.0,
            self.nodes_within(PAIR_NODES, 12)?.0,
        );
        let ((e_standby, e_start), e_pair) = (singles(level)?, pairs(pair_level)?);
        let (t0_mean, tp_mean) = (l * e_standby, e_start + (l - 1.0) * e_pair);
        check_times(&[t0_mean, tp_mean])?;
        let (t0_error, tp_error) = if matches!(self.density, Density::Nodes { .. }) {
            (0.0, 0.0)
        } else {
            let ((c_standby, c_start), c_pair) = (
                singles(level.saturating_sub(1))?,
                pairs(pair_level.saturating_sub(1))?,
            );
            (
                (t0_mean - l * c_standby).abs(),
                (tp_mean - c_start - (l - 1.0) * c_pair).abs(),
            )
        };
        let mut out = DensitySavings {
            t0_mean,
            tp_mean,
            t0_error,
            tp_error,
            level,
            pair_level,
            ..DensitySavings::default()
        };
        if samples > 0 {
            self.monte_carlo(samples, seed, stop, &mut out)?;
        }
        Ok(out)
    }

    fn monte_carlo(
        &self,
        samples: u64,
        seed: u64,
        stop: &Stop,
        out: &mut DensitySavings,
    ) -> Result<()> {
        let uav = Uav {
            sampler: Sampler::new(self.density)?,
            start: self.start,
            standby: self.standby,
        };
        monte_carlo(
            &[uav],
            self.horizon,
            &self.speeds,
            (samples, seed),
            stop,
            out,
        )
    }
}

/// The straight-line time from `a` to `b`, with `diff` as scratch space for `b - a`.
fn switch_time(speeds: &Speeds, a: &[f64], b: &[f64], diff: &mut [f64]) -> f64 {
    for ((o, x), y) in diff.iter_mut().zip(b).zip(a) {
        *o = x - y;
    }
    speeds.move_time(diff)
}

/// One UAV of a Monte Carlo: where its slots come from, where it starts and where it waits.
pub struct Uav<'a> {
    pub sampler: Sampler<'a>,
    pub start: &'a [f64],
    pub standby: &'a [f64],
}

/// `samples` scenarios of `horizon` commands, each sending every UAV to a slot drawn from its
/// density; a command's time is the last UAV's (one UAV: its own). Delta, the share where
/// waiting is faster and the means of t_0 and t_p go into `out`, with standard errors. Chunks
/// of [`CHUNK`] scenarios seeded by their index: any thread count gives the same result.
pub fn monte_carlo(
    uavs: &[Uav],
    horizon: usize,
    speeds: &Speeds,
    (samples, seed): (u64, u64),
    stop: &Stop,
    out: &mut DensitySavings,
) -> Result<()> {
    let d = uavs.first().map_or(0, |u| u.start.len());
    let tau = |a: &[f64], b: &[f64], diff: &mut [f64]| switch_time(speeds, a, b, diff);
    let chunks = samples.div_ceil(CHUNK);
    // Per chunk: n, pathological, faster, sums of Delta, Delta^2, t0, t0^2, tp, tp^2.
    let parts: Vec<(u64, u64, u64, [f64; 6])> = (0..chunks)
        .into_par_iter()
        .map(|c| -> Result<(u64, u64, u64, [f64; 6])> {
            if stop.requested() {
                return Err(interrupted());
            }
            let mut rng = StdRng::seed_from_u64(seed ^ c.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let n = CHUNK.min(samples - c * CHUNK);
            let (mut x, mut diff) = (vec![0.0; d], vec![0.0; d]);
            let mut prev: Vec<f64> = uavs.iter().flat_map(|u| u.start.to_vec()).collect();
            let (mut bad, mut faster, mut s) = (0u64, 0u64, [0.0; 6]);
            for _ in 0..n {
                for (p, u) in prev.chunks_mut(d).zip(uavs) {
                    p.copy_from_slice(u.start);
                }
                let (mut t0, mut tp) = (0.0, 0.0);
                for _ in 0..horizon {
                    let (mut c0, mut cp) = (0.0f64, 0.0f64);
                    for (p, u) in prev.chunks_mut(d).zip(uavs) {
                        u.sampler.draw(&mut rng, &mut x)?;
                        c0 = c0.max(tau(u.standby, &x, &mut diff));
                        cp = cp.max(tau(p, &x, &mut diff));
                        p.copy_from_slice(&x);
                    }
                    t0 += c0;
                    tp += cp;
                }
                faster += u64::from(t0 < tp);
                s[2] += t0;
                s[3] += t0 * t0;
                s[4] += tp;
                s[5] += tp * tp;
                if tp >= f64::MIN_POSITIVE {
                    let delta = 1.0 - t0 / tp;
                    s[0] += delta;
                    s[1] += delta * delta;
                } else {
                    bad += 1;
                }
            }
            Ok((n, bad, faster, s))
        })
        .collect::<Result<_>>()?;
    let (mut n, mut bad, mut faster, mut s) = (0u64, 0u64, 0u64, [0.0; 6]);
    for (pn, pb, pf, ps) in parts {
        n += pn;
        bad += pb;
        faster += pf;
        s.iter_mut().zip(ps).for_each(|(a, b)| *a += b);
    }
    let mean_se = |sum: f64, sq: f64, k: u64| {
        let k = k as f64;
        let mean = sum / k;
        let var = (sq / k - mean * mean).max(0.0);
        (mean, (var / k).sqrt())
    };
    let regular = n - bad;
    (out.delta_avg, out.delta_avg_se) = if regular > 0 {
        mean_se(s[0], s[1], regular)
    } else {
        (f64::NAN, f64::NAN)
    };
    let share = faster as f64 / n as f64;
    out.faster_share = share;
    out.faster_share_se = (share * (1.0 - share) / n as f64).sqrt();
    (out.mc_t0_mean, out.mc_t0_se) = mean_se(s[2], s[3], n);
    (out.mc_tp_mean, out.mc_tp_se) = mean_se(s[4], s[5], n);
    out.samples = n;
    out.pathological = bad;
    check_times(&[out.mc_t0_mean, out.mc_tp_mean, out.mc_t0_se, out.mc_tp_se])
}

/// Mission times beyond the float range are refused, never reported as infinite.
fn check_times(values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::new(
            "start",
            "the mission times are beyond the float range for these points (start, standby and slots)",
        ))
    }
}
