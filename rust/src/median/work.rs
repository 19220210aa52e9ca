//! The one-set solver: a set centred on its weighted centroid with normalized weights, the
//! vertex test, and Weiszfeld and Newton steps to a certified gap (docs/model.md, "The
//! standby point"). The lanes (`lanes`) run the common case of the same iteration four sets
//! at a time and hand this solver every other set.

use super::{
    fermat_point, quadrilateral_median, set_label, Options, Solution, Status, Vector,
    COINCIDENT_RTOL, FLAT_RTOL, GAP_FLOOR, ROUNDING_RTOL, SCREEN_MAX, TIE_TOL,
};
use crate::error::{Error, Result};
use crate::motion::safe_scale;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OMatrix, U1};

mod newton;
mod underflow;
pub(super) use underflow::wide_weights;
use underflow::{reprice, underflowed_part};

/// Per-thread scratch space: the current set, centred on its weighted centroid, with normalized weights.
pub(super) struct Work<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    pub(super) dim: D,
    pts: Vec<Vector<D>>,
    q: Vec<f64>,
    orig: Vec<usize>,
    /// Objective at each data point (screening).
    f_at: Vec<f64>,
    order: Vec<usize>,
    /// `sum_j q_j P_j`: zero up to rounding, kept for an exact dual bound.
    qp: Vector<D>,
    /// Distance below which two points are one, the stopping tolerance and its rounding floor.
    snap: f64,
    tol: f64,
    floor: f64,
    /// Largest distance from the centroid.
    scale: f64,
    /// Optional linear term of the objective, `f(x) = sum_j q_j |P_j - x| + lin . x` (weights
    /// normalized to sum 1, `|lin| < 1`): the time-optimal standby point needs it.
    pub(super) lin: Vector<D>,
    pub(super) has_lin: bool,
}

/// How a loaded set relates to the caller's: a caller's point is `(centroid + inner * u) *
/// outer` for a working point `u`. `outer` (a power of two near the largest coordinate) keeps
/// the centroid in range, `inner` (one near the centred extent) keeps squared distances in
/// range; both are 1 for coordinates and spreads within 1e-150..1e150, so ordinary data is
/// not touched, and dividing by them is exact.
pub(super) struct Frame<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    centroid: Vector<D>,
    outer: f64,
    inner: f64,
    /// The caller's total weight, to scale the objective back.
    total: f64,
}

impl<D: Dim> Frame<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// A working point in the caller's coordinates, written to `out`; returns how far
    /// rounding moved it, in working units.
    fn to_caller(&self, u: &Vector<D>, out: &mut [f64]) -> f64 {
        let mut shift = 0.0;
        for ((o, c), v) in out.iter_mut().zip(self.centroid.iter()).zip(u.iter()) {
            let local = v * self.inner;
            let x = c + local;
            shift += ((x - c) - local).powi(2);
            *o = x * self.outer;
        }
        shift.sqrt() / self.inner
    }
}

/// What the vertex test found at data point `k`.
struct VertexInfo<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// `f(P_k)`.
    f: f64,
    /// Certified gap at `P_k`: `max(0, |R_k| - eta) * max_j |P_j - P_k|`, 0 iff `P_k` passes
    /// Kuhn's test, plus twice `sum q_j |P_j - P_k|` over the points merged into `P_k`.
    gap: f64,
    /// `R_k - lin`, with `R_k = sum_{j not at k} q_j (P_j - P_k)/|P_j - P_k|`.
    r: Vector<D>,
    /// Merged weight of the points at `P_k`.
    eta: f64,
    /// `sum_{j not at k} q_j / |P_j - P_k|`.
    wsum: f64,
    /// Smallest original index among the points exactly at `P_k` (in working coordinates).
    first: usize,
}

/// Everything the iteration needs at a point, from one pass over the data.
struct Eval<D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    /// `f(x)`.
    f: f64,
    /// Gradient and Weiszfeld weight sum `sum q_j/d_j`, over the points that x is not at.
    g: Vector<D>,
    winv: f64,
    /// Lower triangle of `sum_j (q_j/d_j) u_j u_j^T`: the Hessian is `winv I` minus it.
    outer: OMatrix<f64, D, D>,
    maxd: f64,
    /// The nearest data point and its distance.
    near: usize,
    dnear: f64,
}

fn argmin(v: &[f64]) -> (usize, f64) {
    let mut best = (0, f64::INFINITY);
    for (i, &d) in v.iter().enumerate() {
        if d < best.1 {
            best = (i, d);
        }
    }
    best
}

impl<D: Dim> Work<D>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    pub(super) fn new(dim: D) -> Self {
        Work {
            dim,
            pts: Vec::new(),
            q: Vec::new(),
            orig: Vec::new(),
            f_at: Vec::new(),
            order: Vec::new(),
            qp: Vector::<D>::zeros_generic(dim, U1),
            snap: 0.0,
            tol: 0.0,
            floor: 0.0,
            scale: 0.0,
            lin: Vector::<D>::zeros_generic(dim, U1),
            has_lin: false,
        }
    }

    pub(super) fn zeros(&self) -> Vector<D> {
        Vector::<D>::zeros_generic(self.dim, U1)
    }

    /// Validate and load one set, centred on its weighted centroid and scaled (see [`Frame`]).
    pub(super) fn load(
        &mut self,
        pts: &[f64],
        w: Option<&[f64]>,
        set: Option<usize>,
    ) -> Result<Frame<D>> {
        let d = self.dim.value();
        let m = pts.len() / d;
        self.pts.clear();
        self.q.clear();
        self.orig.clear();
        // Weights relative to the largest: sums and centroids stay in range whatever their
        // scale (the median does not depend on it; the objective is scaled back at the end).
        let mut largest = 0.0f64;
        for j in 0..m {
            let qj = w.map_or(1.0, |w| w[j]);
            if !(qj.is_finite() && qj >= 0.0) {
                return Err(Error::new(
                    "weights",
                    format!(
                        "{}weight {j} is {qj}; weights must be finite and >= 0",
                        set_label(set)
                    ),
                ));
            }
            largest = largest.max(qj);
        }
        if !(largest > 0.0) {
            return Err(Error::new(
                "weights",
                format!(
                    "{}all weights are zero; at least one must be positive",
                    set_label(set)
                ),
            ));
        }
        let mut biggest = 0.0f64;
        for (j, row) in pts.chunks(d).enumerate() {
            if !row.iter().all(|v| v.is_finite()) {
                return Err(Error::new(
                    "points",
                    format!(
                        "{}point {j} has a NaN or infinite coordinate",
                        set_label(set)
                    ),
                ));
            }
            biggest = row.iter().fold(biggest, |b, v| b.max(v.abs()));
        }
        let outer = safe_scale(biggest);
        let mut total = 0.0;
        let mut centroid = self.zeros();
        for (j, row) in pts.chunks(d).enumerate() {
            let qj = w.map_or(1.0, |w| w[j]) / largest;
            if qj > 0.0 {
                let mut p = Vector::<D>::from_column_slice_generic(self.dim, U1, row);
                if outer != 1.0 {
                    p /= outer;
                }
                centroid.axpy(qj, &p, 1.0);
                total += qj;
                self.pts.push(p);
                self.q.push(qj);
                self.orig.push(j);
            }
        }
        centroid /= total;
        let mut extent = 0.0f64;
        for p in self.pts.iter_mut() {
            *p -= &centroid;
            extent = extent.max(p.amax());
        }
        let inner = safe_scale(extent);
        self.qp = self.zeros();
        for (p, qj) in self.pts.iter_mut().zip(self.q.iter_mut()) {
            if inner != 1.0 {
                *p /= inner;
            }
            *qj /= total;
            self.qp.axpy(*qj, p, 1.0);
        }
        let n = self.pts.len();
        self.f_at.resize(n, 0.0);
        Ok(Frame {
            centroid,
            outer,
            inner,
            total: total * largest,
        })
    }

    fn vertex_check(&self, k: usize) -> VertexInfo<D> {
        let pk = &self.pts[k];
        let mut r = -&self.lin;
        let (mut eta, mut wsum, mut first, mut f, mut maxd) =
            (0.0, 0.0, usize::MAX, self.lin.dot(pk), 0.0f64);
        // `sum q_j d_j` over the points merged into P_k though not at it: the test is exact
        // for the set with them moved to P_k, which is within that sum of f everywhere.
        let mut merged = 0.0;
        for ((p, &qj), &oj) in self.pts.iter().zip(&self.q).zip(&self.orig) {
            let diff = p - pk;
            let d = diff.norm();
            f += qj * d;
            maxd = maxd.max(d);
            if d <= self.snap {
                eta += qj;
                merged += qj * d;
                if d == 0.0 {
                    // The answer is a caller's point at P_k itself, where f was evaluated.
                    first = first.min(oj);
                }
            } else {
                let w = qj / d;
                r.axpy(w, &diff, 1.0);
                wsum += w;
            }
        }
        // Here r = R_k - lin: P_k is optimal iff |r| <= eta, and the smallest subgradient there
        // is -r shortened by eta.
        let rn = r.norm();
        let g = &r * -(1.0 - eta / rn).max(0.0);
        let gap = if rn <= eta {
            0.0
        } else {
            self.gap_from(&g, f, pk, maxd)
        } + 2.0 * merged;
        VertexInfo {
            f,
            gap,
            r,
            eta,
            wsum,
            first,
        }
    }

    /// Vardi–Zhang step off a non-optimal data point.
    fn step_off(&self, k: usize, v: &VertexInfo<D>) -> Vector<D> {
        let r = v.r.norm();
        &self.pts[k] + &v.r * ((r - v.eta) / (r * v.wsum))
    }

    /// Evaluate f, its gradient and Hessian at `x` in one pass; points within `snap` of `x`
    /// are left out of the derivatives (x is at that data point: see `vertex_check`).
    fn evaluate(&self, x: &Vector<D>) -> Eval<D> {
        let mut e = Eval {
            f: 0.0,
            g: self.zeros(),
            winv: 0.0,
            outer: OMatrix::<f64, D, D>::zeros_generic(self.dim, self.dim),
            maxd: 0.0,
            near: 0,
            dnear: f64::INFINITY,
        };
        for (j, (p, &qj)) in self.pts.iter().zip(&self.q).enumerate() {
            let diff = x - p;
            let d = diff.norm();
            e.f += qj * d;
            e.maxd = e.maxd.max(d);
            if d < e.dnear {
                (e.near, e.dnear) = (j, d);
            }
            if d > self.snap {
                let w = qj / d;
                e.g.axpy(w, &diff, 1.0);
                e.winv += w;
                let c = w / (d * d);
                for a in 0..diff.len() {
                    let ca = c * diff[a];
                    for b in 0..=a {
                        e.outer[(a, b)] += ca * diff[b];
                    }
                }
            }
        }
        e.f += self.lin.dot(x);
        e.g += &self.lin;
        e
    }

    /// Certified gap at a point `x` that is no data point, and its rounding noise.
    ///
    /// The gap is the smaller of the hull bound `|g| max_j d_j` and Kuhn's dual bound with
    /// `v_j = (u_j + q_j g)/s`, `s = 1 + |g|` (feasible since `|u_j + q_j g| <= q_j (1 + |g|)`),
    /// `u_j = q_j (P_j - x)/d_j`. As `sum_j u_j . P_j = f - g . x`, the dual bound
    /// `f - sum_j v_j . P_j` is `(|g| f + g . (x - sum_j q_j P_j)) / (1 + |g|)`.
    ///
    /// With a linear term the minimizer may leave the hull, so only the dual bound holds, with
    /// `v_j = lam (u_j + q_j g) + (1 - lam) q_j lin` (so `sum_j v_j = lin`) and
    /// `lam = (1 - |lin|) / (1 + |g| - |lin|)`, which keeps `|v_j| <= q_j`:
    /// the gap is `(1 - lam)(f - lin . qp) + lam g . (x - qp)`.
    fn gap_of(&self, e: &Eval<D>, x: &Vector<D>) -> (f64, f64) {
        let gap = self.gap_from(&e.g, e.f, x, e.maxd);
        // Rounding in x - P_j (about eps (|x| + scale)) turns each unit vector by that over d_j;
        // a linear term of length near 1 amplifies the gradient's share of the dual bound.
        let grad_noise = 4.0 * f64::EPSILON * (x.norm() + self.scale) * e.winv;
        let noise = if self.has_lin {
            grad_noise * (e.maxd + (x - &self.qp).norm() + e.f.abs()) / (1.0 - self.lin.norm())
        } else {
            grad_noise * e.maxd
        };
        (gap, noise)
    }

    /// The certified gap from a (sub)gradient `g` at `x`, where f is `f`.
    fn gap_from(&self, g: &Vector<D>, f: f64, x: &Vector<D>, maxd: f64) -> f64 {
        let gn = g.norm();
        let rel = x - &self.qp;
        if !self.has_lin {
            let kuhn = (gn * f + g.dot(&rel)) / (1.0 + gn);
            return (gn * maxd).min(kuhn).max(0.0);
        }
        let ln = self.lin.norm();
        let lam = (1.0 - ln) / (1.0 + gn - ln);
        ((1.0 - lam) * (f - self.lin.dot(&self.qp)) + lam * g.dot(&rel)).max(0.0)
    }

    /// The distance part of the objective at `x`, the scale of the relative tolerance.
    pub(super) fn distance_part(&self, f: f64, x: &Vector<D>) -> f64 {
        f - self.lin.dot(x)
    }

    /// The stopping rule: a gap within `tol` of the distance part of the objective
    /// (`sum_j q_j |P_j - x|`), or the rounding floor for tiny objectives.
    pub(super) fn converged(&self, gap: f64, distance: f64) -> bool {
        gap <= (self.tol * distance).max(self.floor)
    }

    /// Certified gap at any point: handles data points through the vertex test.
    /// Returns f, the gap, and the data point x is at, if any.
    fn certify(&self, x: &Vector<D>) -> (f64, f64, Option<usize>) {
        let e = self.evaluate(x);
        if e.dnear <= self.snap {
            let v = self.vertex_check(e.near);
            return (v.f, v.gap, Some(v.first));
        }
        (e.f, self.gap_of(&e, x).0, None)
    }

    /// The whole solve for one loaded set, in centred coordinates. Writes x and the segment ends.
    pub(super) fn solve(
        &mut self,
        opts: &Options,
        x_out: &mut Vector<D>,
        seg: &mut [Vector<D>; 2],
    ) -> Solution {
        let n = self.pts.len();
        let (mut far, mut scale2) = (0, 0.0f64);
        for (j, p) in self.pts.iter().enumerate() {
            let r2 = p.norm_squared();
            if r2 > scale2 {
                (far, scale2) = (j, r2);
            }
        }
        let scale = scale2.sqrt();
        self.scale = scale;
        self.snap = COINCIDENT_RTOL * scale;
        self.tol = opts.tol;
        self.floor = GAP_FLOOR * scale;
        let done = |x: &Vector<D>, seg: &mut [Vector<D>; 2]| {
            seg[0] = x.clone();
            seg[1] = x.clone();
        };

        if scale == 0.0 {
            // Every point coincides (M = 1 after merging).
            *x_out = self.zeros();
            done(x_out, seg);
            let first = *self.orig.iter().min().unwrap_or(&0) as i64;
            return Solution {
                fun: 0.0,
                gap: 0.0,
                nit: 0,
                vertex: first,
                unique: true,
                status: Status::ClosedForm,
            };
        }

        // Collinear sets (all of D = 1, and M = 2) have the 1-D weighted median as a closed form.
        let e = &self.pts[far] / scale;
        let off_line2 = self
            .pts
            .iter()
            .map(|p| (p - &e * p.dot(&e)).norm_squared())
            .fold(0.0f64, f64::max);
        if !self.has_lin && off_line2 <= (FLAT_RTOL * scale).powi(2) {
            let (a, b, unique) = self.line_median(&e);
            *x_out = (&self.pts[a] + &self.pts[b]) * 0.5;
            seg[0] = self.pts[a].clone();
            seg[1] = self.pts[b].clone();
            let (fun, gap, vertex) = self.certify(&x_out.clone());
            let vertex = if unique {
                vertex.map_or(-1, |v| v as i64)
            } else {
                -1
            };
            return Solution {
                fun,
                gap,
                nit: 0,
                vertex,
                unique,
                status: Status::Collinear,
            };
        }

        let mut start = None;
        let equal = self.q.iter().all(|&w| w == self.q[0]);
        if opts.closed_form && !self.has_lin && (n == 3 || n == 4) && equal {
            if let Some(x) = self.closed_form(&e, scale) {
                let (fun, gap, vertex) = self.certify(&x);
                if self.converged(gap, fun) {
                    *x_out = x;
                    done(x_out, seg);
                    let vertex = vertex.map_or(-1, |v| v as i64);
                    return Solution {
                        fun,
                        gap,
                        nit: 0,
                        vertex,
                        unique: true,
                        status: Status::ClosedForm,
                    };
                }
                start = Some(x);
            }
        }

        // Up-front vertex screening: an optimal data point, if any, is the data point with the least f.
        let screened = n <= SCREEN_MAX;
        if screened && start.is_none() {
            let best = self.best_data_point();
            let v = self.vertex_check(best);
            if self.converged(v.gap, self.distance_part(v.f, &self.pts[best])) {
                *x_out = self.pts[best].clone();
                done(x_out, seg);
                return Solution {
                    fun: v.f,
                    gap: v.gap,
                    nit: 0,
                    vertex: v.first as i64,
                    unique: true,
                    status: Status::Vertex,
                };
            }
            start = Some(self.step_off(best, &v));
        }

        let (x, sol) = self.iterate(
            start.unwrap_or_else(|| self.zeros()),
            screened,
            opts.max_iter,
        );
        *x_out = x;
        done(x_out, seg);
        sol
    }

    /// The data point with the least objective, from the pairwise distances (each computed once).
    fn best_data_point(&mut self) -> usize {
        let n = self.pts.len();
        let fk = &mut self.f_at;
        fk.iter_mut().for_each(|v| *v = 0.0);
        for a in 0..n {
            for b in 0..a {
                let d = (&self.pts[a] - &self.pts[b]).norm();
                fk[a] += self.q[b] * d;
                fk[b] += self.q[a] * d;
            }
        }
        if self.has_lin {
            fk.iter_mut()
                .zip(&self.pts)
                .for_each(|(f, p)| *f += self.lin.dot(p));
        }
        argmin(fk).0
    }

    /// Weiszfeld with a guarded Newton step; Vardi–Zhang off data points; lazy vertex tests when not screened.
    fn iterate(
        &mut self,
        mut x: Vector<D>,
        screened: bool,
        max_iter: u32,
    ) -> (Vector<D>, Solution) {
        let mut cur = self.evaluate(&x);
        let mut nit = 0u32;
        let mut last_tested = usize::MAX;
        let mut flat = 0;
        let mut gap;
        let mut noise;
        let status = loop {
            let near = cur.near;
            if cur.dnear <= self.snap || (!screened && near != last_tested) {
                last_tested = near;
                let v = self.vertex_check(near);
                if self.converged(v.gap, self.distance_part(v.f, &self.pts[near])) {
                    x = self.pts[near].clone();
                    let sol = Solution {
                        fun: v.f,
                        gap: v.gap,
                        nit,
                        vertex: v.first as i64,
                        unique: true,
                        status: Status::Vertex,
                    };
                    return (x, sol);
                }
                if cur.dnear <= self.snap {
                    gap = v.gap;
                    if nit >= max_iter {
                        break Status::MaxIter;
                    }
                    nit += 1;
                    x = self.step_off(near, &v);
                    cur = self.evaluate(&x);
                    continue;
                }
            }
            (gap, noise) = self.gap_of(&cur, &x);
            if self.converged(gap, self.distance_part(cur.f, &x)) {
                break Status::Converged;
            }
            if nit >= max_iter {
                break Status::MaxIter;
            }
            nit += 1;
            let g = &cur.g;
            let f = cur.f;
            let step = self.newton_step(&cur);
            let newton = step.map(|dx| {
                let xn = &x - &dx;
                let en = self.evaluate(&xn);
                (xn, en, g.dot(&dx))
            });
            // Rounding in f: relative to its terms, not to f (a linear term can cancel them).
            let slack = 8.0 * f64::EPSILON * (self.distance_part(f, &x) + self.lin.dot(&x).abs());
            let (x_new, next) = match newton {
                // Newton with an Armijo-type sufficient decrease is kept without a Weiszfeld step.
                Some((xn, en, decrement)) if en.f <= f - 0.25 * decrement + slack => (xn, en),
                newton => {
                    let xw = &x - g / cur.winv;
                    let ew = self.evaluate(&xw);
                    match newton {
                        // Otherwise Newton is kept only when it beats Weiszfeld; ties within
                        // rounding go to Newton, whose gradient is far smaller near the optimum.
                        Some((xn, en, _)) if en.f <= ew.f + slack => (xn, en),
                        _ => (xw, ew),
                    }
                }
            };
            // Near the optimum f changes below rounding while the gradient (and so the
            // certificate) still improves: accept level steps, but not a run of them.
            if !(next.f < f) {
                flat += 1;
                if flat > 2 || next.f > f + slack {
                    // Stuck at rounding: a success if the certificate is what float64 allows, which
                    // (with a linear term near 1, or an optimum near a data point) can be ~1e-9.
                    let limit = noise.max(ROUNDING_RTOL * self.distance_part(cur.f, &x));
                    break if gap <= limit {
                        Status::RoundingLimit
                    } else {
                        Status::Stalled
                    };
                }
            } else {
                flat = 0;
            }
            x = x_new;
            cur = next;
        };
        let f = cur.f;
        let sol = Solution {
            fun: f,
            gap,
            nit,
            vertex: -1,
            unique: true,
            status,
        };
        (x, sol)
    }

    /// 1-D weighted median along `e`: the indices of the two ends of the optimal segment
    /// (equal when unique) and whether it is unique.
    fn line_median(&mut self, e: &Vector<D>) -> (usize, usize, bool) {
        let snap = self.snap;
        let t: Vec<f64> = self.pts.iter().map(|p| p.dot(e)).collect();
        self.order.clear();
        self.order.extend(0..t.len());
        self.order.sort_by(|&a, &b| t[a].total_cmp(&t[b]));
        let mut cum = 0.0;
        let mut i = 0;
        while i < self.order.len() {
            let head = self.order[i];
            // The head always counts: every pass moves on, whatever the data.
            cum += self.q[head];
            let mut j = i + 1;
            while j < self.order.len() && t[self.order[j]] - t[head] <= snap {
                cum += self.q[self.order[j]];
                j += 1;
            }
            if cum >= 0.5 - TIE_TOL {
                if cum <= 0.5 + TIE_TOL && j < self.order.len() {
                    // Segment ends in the caller's order of the points.
                    let next = self.order[j];
                    let (lo, hi) = if self.orig[head] < self.orig[next] {
                        (head, next)
                    } else {
                        (next, head)
                    };
                    return (lo, hi, false);
                }
                return (head, head, true);
            }
            i = j;
        }
        let last = *self.order.last().unwrap_or(&0);
        (last, last, true)
    }

    /// Closed forms for three or four distinct equal-weight points (None when they do not apply).
    fn closed_form(&self, e1: &Vector<D>, scale: f64) -> Option<Vector<D>> {
        let snap = COINCIDENT_RTOL * scale;
        for a in 0..self.pts.len() {
            for b in 0..a {
                if (&self.pts[a] - &self.pts[b]).norm() <= snap {
                    return None;
                }
            }
        }
        if self.pts.len() == 3 {
            return Some(fermat_point(&self.pts[0], &self.pts[1], &self.pts[2]));
        }
        // Four points: plane coordinates from e1 and the largest off-e1 residual (centroid is in the plane).
        let resid: Vec<Vector<D>> = self.pts.iter().map(|p| p - e1 * p.dot(e1)).collect();
        let k = argmin(&resid.iter().map(|r| -r.norm()).collect::<Vec<_>>()).0;
        let e2 = &resid[k] / resid[k].norm();
        let plane: Vec<[f64; 2]> = self.pts.iter().map(|p| [p.dot(e1), p.dot(&e2)]).collect();
        let off_plane = self
            .pts
            .iter()
            .zip(&plane)
            .map(|(p, c)| (p - e1 * c[0] - &e2 * c[1]).norm())
            .fold(0.0f64, f64::max);
        if off_plane > FLAT_RTOL * scale {
            return None;
        }
        let (i, j, t) = quadrilateral_median(&plane);
        Some(&self.pts[i] + (&self.pts[j] - &self.pts[i]) * t)
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn solve_one<D: Dim>(
    work: &mut Work<D>,
    pts: &[f64],
    w: Option<&[f64]>,
    linear: &[f64],
    set: Option<usize>,
    opts: &Options,
    x: &mut [f64],
    segment: &mut [f64],
) -> Result<Solution>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D>,
{
    let frame = work.load(pts, w, set)?;
    work.has_lin = !linear.is_empty();
    work.lin = if work.has_lin {
        Vector::<D>::from_column_slice_generic(work.dim, U1, linear)
    } else {
        work.zeros()
    };
    let mut xc = work.zeros();
    let mut seg = [work.zeros(), work.zeros()];
    let mut sol = work.solve(opts, &mut xc, &mut seg);
    let d = work.dim.value();
    if sol.vertex >= 0 {
        // A vertex answer is the caller's data point exactly, not a round trip through the frame.
        let v = sol.vertex as usize;
        x.copy_from_slice(&pts[v * d..(v + 1) * d]);
        if sol.unique {
            segment[..d].copy_from_slice(x);
            segment[d..].copy_from_slice(&pts[v * d..(v + 1) * d]);
        }
    } else {
        // Adding the centroid back rounds x (by up to half an ulp of the centroid): the gap
        // must cover the objective at the returned point, which is Lipschitz with constant
        // 1 + |lin| per unit weight.
        let shift = frame.to_caller(&xc, x);
        sol.gap += (1.0 + work.lin.norm()) * shift;
        if sol.status == Status::Converged
            && !work.converged(sol.gap, work.distance_part(sol.fun, &xc))
        {
            sol.status = Status::RoundingLimit;
        }
    }
    if !(sol.vertex >= 0 && sol.unique) {
        frame.to_caller(&seg[0], &mut segment[..d]);
        frame.to_caller(&seg[1], &mut segment[d..]);
    }
    // Back to the caller's units: lin . x gains lin . centroid.
    // Left to right, so that no product of the factors alone overflows.
    sol.fun = (sol.fun * frame.inner + work.lin.dot(&frame.centroid)) * frame.outer * frame.total;
    sol.gap = sol.gap * frame.inner * frame.outer * frame.total;
    if let Some(w) = w {
        // Points whose weight is no float relative to the largest were left out: their part
        // of f is added to it, and bounds what leaving them out can have cost.
        let part = underflowed_part(pts, w, x);
        sol.fun += part;
        sol.gap += part;
        // Weights over many decades: the objective in the caller's units.
        if wide_weights(w) {
            reprice(pts, w, work.has_lin, x, segment, &mut sol);
        }
    }
    if !(sol.fun.is_finite() && sol.gap.is_finite() && x.iter().all(|v| v.is_finite())) {
        return Err(Error::new(
            "points",
            format!(
                "{}the objective or the point is beyond the float range (about 1.8e308) for \
                 these points and weights",
                set_label(set)
            ),
        ));
    }
    Ok(sol)
}
