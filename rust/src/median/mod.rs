//! Weighted geometric median (Fermat–Weber point): the distance-optimal standby
//! position (docs/model.md, "The standby point"). Vertex test (Kuhn), Weiszfeld with the
//! Vardi–Zhang step and a guarded Newton step, optimality certificates, the
//! closed forms, and batches of many sets in parallel.

use crate::error::{Error, Result};
use crate::parallel::Run;
pub(crate) use answers::{Answers, BLOCK_MAX};
pub use answers::{ColumnsMut, SolutionColumns};
pub use batch::{
    check_batch, fermat_weber_batch, fermat_weber_span, geometric_median_batch,
    geometric_median_columns, unset_solutions, CHUNK_SETS,
};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};

mod answers;
mod batch;
mod work;
use work::{solve_one, wide_weights, Work};
#[cfg(target_arch = "x86_64")]
mod lanes;
#[cfg(target_arch = "x86_64")]
mod simd;

/// Two points closer than this, relative to the set's scale, are one point.
const COINCIDENT_RTOL: f64 = 1e-14;
/// Off-line (off-plane) residual, relative to the scale, below which points are collinear (coplanar).
const FLAT_RTOL: f64 = 1e-12;
/// Cumulative weight this close to 1/2 makes the 1-D median a segment.
const TIE_TOL: f64 = 1e-13;
/// Sets with at most this many points are screened for an optimal vertex up front (O(M^2)).
const SCREEN_MAX: usize = 32;
/// Largest relative gap accepted as "converged to the rounding limit" once f stops improving.
const ROUNDING_RTOL: f64 = 1e-9;
/// Rounding floor of the certificate, relative to scale * total weight.
const GAP_FLOOR: f64 = 8.0 * f64::EPSILON;

/// Solver options.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Target relative optimality gap: stop when the certified gap <= tol * f(x) (+ a rounding floor).
    pub tol: f64,
    /// Iteration cap; reaching it gives `Status::MaxIter`.
    pub max_iter: u32,
    /// Use the closed forms for three or four equal-weight points.
    pub closed_form: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tol: 1e-12,
            max_iter: 1000,
            closed_form: true,
        }
    }
}

/// How a set's answer was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Status {
    Converged = 0,
    Vertex = 1,
    ClosedForm = 2,
    Collinear = 3,
    MaxIter = 4,
    Stalled = 5,
    RoundingLimit = 6,
}

impl Status {
    /// Every status, indexed by its code.
    pub const ALL: [Status; 7] = [
        Status::Converged,
        Status::Vertex,
        Status::ClosedForm,
        Status::Collinear,
        Status::MaxIter,
        Status::Stalled,
        Status::RoundingLimit,
    ];

    pub fn success(self) -> bool {
        !matches!(self, Status::MaxIter | Status::Stalled)
    }

    pub fn message(self) -> &'static str {
        match self {
            Status::Converged => "converged: the certified optimality gap is within tolerance",
            Status::Vertex => "optimal at a data point (vertex test)",
            Status::ClosedForm => "closed form",
            Status::Collinear => "collinear points: weighted median on the line",
            Status::MaxIter => "iteration limit reached before the certificate met the tolerance",
            Status::Stalled => {
                "rounding error stopped progress before the certificate met the tolerance"
            }
            Status::RoundingLimit => {
                "converged to the rounding limit: float64 cannot certify the tolerance for this set"
            }
        }
    }
}

/// The scalar part of one set's answer; the point and the segment are written to caller buffers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution {
    /// Objective `sum_j q_j |P_j - x|` with the caller's weights.
    pub fun: f64,
    /// Certified upper bound on `fun - min f`.
    pub gap: f64,
    /// Iterations (0 for vertex, closed-form and collinear answers).
    pub nit: u32,
    /// Index of the optimal data point, or -1.
    pub vertex: i64,
    /// False when the minimizers form a segment (collinear ties).
    pub unique: bool,
    pub status: Status,
}

impl Solution {
    /// A place for an answer not written yet (batches write their answers in place).
    pub const UNSET: Solution = Solution {
        fun: f64::NAN,
        gap: f64::NAN,
        nit: 0,
        vertex: -1,
        unique: true,
        status: Status::MaxIter,
    };
}

fn set_label(set: Option<usize>) -> String {
    set.map_or(String::new(), |s| format!("set {s}, "))
}

fn no_points() -> Error {
    Error::new("points", "a set needs at least one point (M = 0)")
}

fn no_dimensions() -> Error {
    Error::new("points", "points need at least one coordinate (D = 0)")
}

/// The most coordinates a point may have: a Newton step solves a D x D system (D^3 work, D^2
/// memory), so far larger D would take minutes or all the memory.
pub const MAX_DIMENSIONS: usize = 512;

fn check_dimensions(d: usize) -> Result<()> {
    if d == 0 {
        return Err(no_dimensions());
    }
    if d > MAX_DIMENSIONS {
        return Err(Error::new(
            "points",
            format!("{d} coordinates per point is more than {MAX_DIMENSIONS} (Newton steps are cubic in D)"),
        ));
    }
    Ok(())
}

/// Weights of a batch: equal, one vector shared by every set, or one vector per set.
#[derive(Clone, Copy, Debug)]
pub enum Weights<'a> {
    Equal,
    Shared(&'a [f64]),
    PerSet(&'a [f64]),
}

impl<'a> Weights<'a> {
    /// From the bindings' buffer: None, one row shared by every set, or one row per set.
    pub fn from_rows(rows: Option<&'a [f64]>, shared: bool) -> Self {
        match rows {
            None => Weights::Equal,
            Some(w) if shared => Weights::Shared(w),
            Some(w) => Weights::PerSet(w),
        }
    }

    /// The weights of set `i` of `m` points (None: equal).
    pub fn of(&self, i: usize, m: usize) -> Option<&'a [f64]> {
        match *self {
            Weights::Equal => None,
            Weights::Shared(w) => Some(w),
            Weights::PerSet(w) => Some(&w[i * m..(i + 1) * m]),
        }
    }

    /// The weights of sets `sets` of a batch of sets of `m` points, as a batch of their own.
    pub fn span(&self, sets: std::ops::Range<usize>, m: usize) -> Weights<'a> {
        match *self {
            Weights::PerSet(w) => Weights::PerSet(&w[sets.start * m..sets.end * m]),
            other => other,
        }
    }

    /// The weights of set `i` as numbers (ones when equal).
    pub fn values(&self, i: usize, m: usize) -> Vec<f64> {
        self.of(i, m).map_or_else(|| vec![1.0; m], <[f64]>::to_vec)
    }
}

/// A batch of point sets: `points` row-major `(n_sets, m, d)`, and their weights.
#[derive(Clone, Copy, Debug)]
pub struct Sets<'a> {
    pub points: &'a [f64],
    pub weights: Weights<'a>,
    pub m: usize,
    pub d: usize,
}

type Vector<D> = OVector<f64, D>;

/// Fermat (Torricelli) point of a triangle, any dimension: the vertex whose angle is at least
/// 120 degrees, else the point seeing each side at 120 degrees, from its barycentric coordinates
/// `a / sin(A + 60°) : b / sin(B + 60°) : c / sin(C + 60°)`.
pub fn fermat_point<D: Dim>(p0: &Vector<D>, p1: &Vector<D>, p2: &Vector<D>) -> Vector<D>
where
    DefaultAllocator: Allocator<D>,
{
    let p = [p0, p1, p2];
    let mut bary = [0.0; 3];
    for i in 0..3 {
        let (u, v) = (p[(i + 1) % 3] - p[i], p[(i + 2) % 3] - p[i]);
        let (lu, lv) = (u.norm(), v.norm());
        let cos = (u.dot(&v) / (lu * lv)).clamp(-1.0, 1.0);
        if cos <= -0.5 {
            return p[i].clone();
        }
        let sin = (1.0 - cos * cos).sqrt();
        let opposite = (p[(i + 1) % 3] - p[(i + 2) % 3]).norm();
        bary[i] = opposite / (0.5 * sin + 0.5 * 3f64.sqrt() * cos);
    }
    let total: f64 = bary.iter().sum();
    (p0 * bary[0] + p1 * bary[1] + p2 * bary[2]) / total
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Thesis Proposition 1 for four coplanar equal-weight points in plane coordinates: the interior
/// vertex if one lies in the triangle of the others (boundary included), else the intersection of
/// the diagonals. Returns `(i, j, t)`: the point `P_i + t (P_j - P_i)`.
pub fn quadrilateral_median(p: &[[f64; 2]]) -> (usize, usize, f64) {
    let area = |a: usize, b: usize, c: usize| orient(p[a], p[b], p[c]);
    let span = p
        .iter()
        .flat_map(|a| p.iter().map(move |b| (a[0] - b[0]).hypot(a[1] - b[1])))
        .fold(0.0, f64::max);
    let eps = 1e-12 * span * span;
    for i in 0..4 {
        let o: Vec<usize> = (0..4).filter(|&k| k != i).collect();
        let s = [
            area(o[0], o[1], i),
            area(o[1], o[2], i),
            area(o[2], o[0], i),
        ];
        if s.iter().all(|&v| v >= -eps) || s.iter().all(|&v| v <= eps) {
            return (i, i, 0.0);
        }
    }
    // Convex: the diagonals are the pair of opposite segments that cross.
    for (a, b, c, d) in [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2)] {
        let (d1, d2) = (area(a, b, c), area(a, b, d));
        let (d3, d4) = (area(c, d, a), area(c, d, b));
        if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
            return (a, b, d3 / (d3 - d4));
        }
    }
    (0, 0, 0.0)
}

fn check_options(opts: &Options) -> Result<()> {
    if !(opts.tol.is_finite() && opts.tol > 0.0) {
        return Err(Error::new(
            "tol",
            format!("must be a finite number > 0, got {}", opts.tol),
        ));
    }
    Ok(())
}

/// Weighted geometric median of one set of `points.len() / d` points; see [`geometric_median_batch`].
pub fn geometric_median(
    points: &[f64],
    weights: Option<&[f64]>,
    d: usize,
    opts: &Options,
) -> Result<(Vec<f64>, Vec<f64>, Solution)> {
    check_dimensions(d)?;
    let m = points.len() / d;
    let mut x = vec![0.0; d];
    let mut segment = vec![0.0; 2 * d];
    let sets = Sets {
        points,
        weights: weights.map_or(Weights::Equal, Weights::Shared),
        m,
        d,
    };
    let sol = geometric_median_batch(sets, opts, &mut x, &mut segment, Run::threads(Some(1)))?;
    Ok((x, segment, sol[0]))
}
