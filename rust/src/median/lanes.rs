//! Several 2-D or 3-D sets in flight per thread, the batch's common case: four sets advance
//! together, one per SIMD lane, each stops when its own certificate says so, and its lane is
//! refilled with the next set. The one-set path is a chain of dependent steps (square root,
//! division, D x D solve, next point); four independent chains keep the processor busy. The
//! batch's linear term (the time-optimal standby point's) is one vector for every set, so
//! lanes take it as they take the distance objective.
//!
//! Every operation is the one-set path's ([`Work`]), in the same order and with nalgebra's
//! orders of addition (no fused multiply-adds), so each set gets the one-set path's bits. A set
//! that leaves the common case goes to the one-set path from scratch, which defines every
//! result: a weight that is zero or not finite, a coordinate that is not finite, a scale
//! outside 1e-150..1e150, collinear points, an iterate at a data point, a Newton system that
//! does not factor, the iteration cap, or an answer beyond the float range.

// Loops index several lane-wide arrays at once, as the one-set formulas do.
#![allow(clippy::needless_range_loop)]

use super::simd::{dot, dot1, each, each_of, norm, select, sub, take_lane, Mask, LANES, P, V};
use super::{solve_one, Options, Solution, Status, Weights, Work, ROUNDING_RTOL, SCREEN_MAX};
use crate::error::Error;
use nalgebra::Const;
use std::arch::x86_64::*;

mod set_up;
use set_up::set_up;

/// The most points a set may have here: sets this small are screened for an optimal vertex.
const MAX_POINTS: usize = SCREEN_MAX;
/// The fewest: three and four points have closed forms.
const MIN_POINTS: usize = 5;
/// Entries of the lower triangle of a D x D matrix, D <= 3.
const TRIANGLE: usize = 6;

/// Whether a batch's sets take the lanes: a processor with AVX2, 2-D or 3-D, 5 to 32 points,
/// more than one set, and not `SDFAST_KERNEL=scalar` (the reference, for benchmarks and
/// checks).
pub(super) fn applies(m: usize, d: usize, n_sets: usize) -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && (d == 2 || d == 3)
        && (MIN_POINTS..=MAX_POINTS).contains(&m)
        && n_sets > 1
        && crate::scenario::Kernel::from_env() != crate::scenario::Kernel::Scalar
}

/// [`Work::evaluate`] at one point per lane, over every data point: a lane whose point is
/// within `snap` of a data point (which the one-set path leaves out of the derivatives) is
/// handed to the one-set path instead.
#[derive(Clone, Copy)]
struct Eval<const D: usize> {
    f: V,
    g: P<D>,
    winv: V,
    /// Lower triangle in the one-set loop's order: (0,0), (1,0), (1,1), (2,0), (2,1), (2,2)
    /// (the first three in 2-D).
    outer: [V; TRIANGLE],
    maxd: V,
    dnear: V,
}

impl<const D: usize> Eval<D> {
    #[inline(always)]
    fn select(&self, m: Mask, o: &Eval<D>) -> Eval<D> {
        Eval {
            f: self.f.or(m, o.f),
            g: select(&self.g, m, &o.g),
            winv: self.winv.or(m, o.winv),
            outer: {
                let mut outer = o.outer;
                for (k, v) in outer.iter_mut().enumerate() {
                    *v = self.outer[k].or(m, *v);
                }
                outer
            },
            maxd: self.maxd.or(m, o.maxd),
            dnear: self.dnear.or(m, o.dnear),
        }
    }
}

/// The batch's linear term (zero without one, as the one-set path holds it), lane-wide, and
/// what the one-set path derives from it.
#[derive(Clone, Copy)]
struct Linear<const D: usize> {
    v: [f64; D],
    lanes: P<D>,
    /// Whether the batch has one: the dual bound and the rounding noise take other forms.
    given: bool,
    /// `|lin|`, as nalgebra's norm.
    norm: f64,
}

impl<const D: usize> Linear<D> {
    fn new(linear: &[f64]) -> Linear<D> {
        let v = each_of(0.0, |c| linear.get(c).copied().unwrap_or(0.0));
        Linear {
            v,
            lanes: each_of(V::splat(0.0), |c| V::splat(v[c])),
            given: !linear.is_empty(),
            norm: dot1(&v, &v).sqrt(),
        }
    }

    /// `lin . x` in each lane.
    #[inline(always)]
    fn dot(&self, x: &P<D>) -> V {
        dot(&self.lanes, x)
    }
}

/// Where a set in the lanes came from: the caller's frame is its centroid alone (unit scale
/// factors), and the caller's total weight; the stopping rule's rounding floor.
#[derive(Clone, Copy)]
struct Frame<const D: usize> {
    set: usize,
    centroid: [f64; D],
    total: f64,
    floor: f64,
}

/// Asks for `data` in the cache (a hint: nothing is read or written).
#[inline(always)]
fn prefetch(data: &[f64]) {
    for line in data.chunks(8) {
        // SAFETY: a prefetch of an address inside `data`; it cannot fault.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(line.as_ptr().cast()) };
    }
}

/// Four loaded sets, lane-major: each lane's centred points, normalized weights, `sum_j q_j
/// P_j`, the distance below which two points are one and the set's scale.
#[derive(Clone, Copy)]
struct Loaded<const D: usize> {
    pts: [P<D>; MAX_POINTS],
    q: [V; MAX_POINTS],
    qp: P<D>,
    snap: V,
    scale: V,
}

impl<const D: usize> Loaded<D> {
    fn new() -> Loaded<D> {
        let zero = V::splat(0.0);
        Loaded {
            pts: [[zero; D]; MAX_POINTS],
            q: [zero; MAX_POINTS],
            qp: [zero; D],
            snap: zero,
            scale: zero,
        }
    }

    /// Lane `l` takes lane `k` of `from`'s first `n` points.
    #[inline(always)]
    fn take(&mut self, l: usize, from: &Loaded<D>, k: usize, n: usize) {
        let into = Mask::lane(l);
        let take = |to: &mut V, from: V| take_lane(to, from, k, into);
        for j in 0..n {
            for c in 0..D {
                take(&mut self.pts[j][c], from.pts[j][c]);
            }
            take(&mut self.q[j], from.q[j]);
        }
        for c in 0..D {
            take(&mut self.qp[c], from.qp[c]);
        }
        take(&mut self.snap, from.snap);
        take(&mut self.scale, from.scale);
    }
}

/// Four sets after their set-up: what the one-set path holds when it starts to iterate
/// (the loaded sets and the point stepped off the best data point), until each ready set has
/// moved to a lane.
struct Group<const D: usize> {
    sets: Loaded<D>,
    start: P<D>,
    frame: [Frame<D>; LANES],
    /// The group's lanes whose sets wait for a lane of their own.
    ready: Vec<usize>,
}

impl<const D: usize> Group<D> {
    fn new() -> Group<D> {
        let zero = V::splat(0.0);
        let frame = Frame {
            set: 0,
            centroid: [0.0; D],
            total: 0.0,
            floor: 0.0,
        };
        Group {
            sets: Loaded::new(),
            start: [zero; D],
            frame: [frame; LANES],
            ready: Vec::with_capacity(LANES),
        }
    }
}

/// One block of a batch's sets: their data and outputs (set `i` of the block is set
/// `first + i` of the batch, the index its messages name).
struct Block<'a, const D: usize> {
    points: &'a [f64],
    weights: Weights<'a>,
    linear: &'a [f64],
    lin: Linear<D>,
    m: usize,
    opts: &'a Options,
    /// The block's first set in the batch (for messages).
    first: usize,
    x: &'a mut [f64],
    segment: &'a mut [f64],
    sols: &'a mut [Solution],
    /// The first set (in the batch) whose input is bad, and why.
    error: Option<(usize, Error)>,
    work: Work<Const<D>>,
    /// Sets handed to the one-set path.
    handed_over: usize,
}

impl<const D: usize> Block<'_, D> {
    /// Set `i` of the block by the one-set path, from scratch.
    fn one_set(&mut self, i: usize) {
        let (k, m) = (self.first + i, self.m);
        self.handed_over += 1;
        let r = solve_one(
            &mut self.work,
            &self.points[i * m * D..(i + 1) * m * D],
            self.weights.of(i, m),
            self.linear,
            Some(k),
            self.opts,
            &mut self.x[i * D..(i + 1) * D],
            &mut self.segment[i * 2 * D..(i + 1) * 2 * D],
        );
        match r {
            Ok(sol) => self.sols[i] = sol,
            // Sets are answered out of order: keep the first bad one's error.
            Err(e) => {
                if self.error.as_ref().is_none_or(|(first, _)| k < *first) {
                    self.error = Some((k, e));
                }
            }
        }
    }

    /// A lane's answer, `xc` in working coordinates or the caller's data point
    /// `sol.vertex`, taken back to the caller's units as `solve_one` does (its unit frame's
    /// factors of 1 left out: multiplying by 1 is exact).
    fn finish(&mut self, frame: &Frame<D>, xc: [f64; D], mut sol: Solution) {
        let (i, m) = (frame.set, self.m);
        let lin = self.lin.v;
        let mut x = [0.0; D];
        if sol.vertex >= 0 {
            let v = sol.vertex as usize;
            x.copy_from_slice(&self.points[(i * m + v) * D..(i * m + v + 1) * D]);
        } else {
            let mut shift = 0.0;
            for c in 0..D {
                x[c] = frame.centroid[c] + xc[c];
                shift += ((x[c] - frame.centroid[c]) - xc[c]).powi(2);
            }
            // The objective is Lipschitz with constant 1 + |lin| per unit weight.
            sol.gap += (1.0 + self.lin.norm) * shift.sqrt();
            let distance = sol.fun - dot1(&lin, &xc);
            if sol.status == Status::Converged
                && !(sol.gap <= (self.opts.tol * distance).max(frame.floor))
            {
                sol.status = Status::RoundingLimit;
            }
        }
        sol.fun = (sol.fun + dot1(&lin, &frame.centroid)) * frame.total;
        sol.gap *= frame.total;
        if !(sol.fun.is_finite() && sol.gap.is_finite() && x.iter().all(|v| v.is_finite())) {
            // The one-set path reports it.
            return self.one_set(i);
        }
        self.x[i * D..(i + 1) * D].copy_from_slice(&x);
        self.segment[i * 2 * D..i * 2 * D + D].copy_from_slice(&x);
        self.segment[i * 2 * D + D..(i + 1) * 2 * D].copy_from_slice(&x);
        self.sols[i] = sol;
    }
}

/// The certified gap from a (sub)gradient `g` at `x` ([`Work::gap_from`]).
#[inline(always)]
fn gap_from<const D: usize>(lin: &Linear<D>, g: &P<D>, f: V, x: &P<D>, maxd: V, qp: &P<D>) -> V {
    let gn = norm(g);
    let rel = sub(x, qp);
    let zero = V::splat(0.0);
    if !lin.given {
        let kuhn = (gn * f + dot(g, &rel)) / (1.0 + gn);
        return (gn * maxd).min(kuhn).max(zero);
    }
    let ln = lin.norm;
    let lam = (1.0 - ln) / (1.0 + gn - ln);
    ((1.0 - lam) * (f - lin.dot(qp)) + lam * dot(g, &rel)).max(zero)
}

/// Newton's step `H^-1 g` of `H = winv I - outer` by its adjugate (one division, a short
/// chain of dependent steps), and where it exists (H positive definite by its leading minors,
/// the step finite): [`Work::newton_step`]'s 2-D and 3-D formulas in each lane.
#[inline(always)]
fn newton_step<const D: usize>(e: &Eval<D>) -> (P<D>, Mask) {
    let zero = V::splat(0.0);
    let o = &e.outer;
    let g = &e.g;
    let h00 = -o[0] + e.winv;
    let h10 = -o[1];
    let h11 = -o[2] + e.winv;
    let (y, positive) = if D == 2 {
        let det = h00 * h11 - h10 * h10;
        let y0 = (h11 * g[0] - h10 * g[1]) / det;
        let y1 = (h00 * g[1] - h10 * g[0]) / det;
        let mut y = [zero; D];
        y[0] = y0;
        y[1] = y1;
        (y, zero.lt(h00).and(zero.lt(det)))
    } else {
        let h20 = -o[3];
        let h21 = -o[4];
        let h22 = -o[5] + e.winv;
        let minor = h00 * h11 - h10 * h10;
        let c00 = h11 * h22 - h21 * h21;
        let c01 = h20 * h21 - h10 * h22;
        let c02 = h10 * h21 - h11 * h20;
        let c11 = h00 * h22 - h20 * h20;
        let c12 = h10 * h20 - h00 * h21;
        let det = h00 * c00 + h10 * c01 + h20 * c02;
        let mut y = [zero; D];
        y[0] = (c00 * g[0] + c01 * g[1] + c02 * g[2]) / det;
        y[1] = (c01 * g[0] + c11 * g[1] + c12 * g[2]) / det;
        y[2] = (c02 * g[0] + c12 * g[1] + minor * g[2]) / det;
        (y, zero.lt(h00).and(zero.lt(minor)).and(zero.lt(det)))
    };
    let ok = (0..D).fold(positive, |ok, i| ok.and(y[i].finite()));
    (y, ok)
}

/// The sets in the lanes, their points lane-major.
struct Lanes<const D: usize> {
    n: usize,
    lin: Linear<D>,
    sets: Loaded<D>,
    floor: V,
    x: P<D>,
    cur: Eval<D>,
    nit: [u32; LANES],
    flat: [u32; LANES],
    frame: [Option<Frame<D>>; LANES],
}

impl<const D: usize> Lanes<D> {
    fn new(n: usize, lin: Linear<D>) -> Lanes<D> {
        let zero = V::splat(0.0);
        Lanes {
            n,
            lin,
            // Empty lanes compute on a harmless set: every point at 0 with weight 0.
            sets: Loaded::new(),
            floor: zero,
            x: [V::splat(1.0); D],
            cur: Eval {
                f: zero,
                g: [zero; D],
                winv: V::splat(1.0),
                outer: [zero; TRIANGLE],
                maxd: zero,
                dnear: V::splat(1.0),
            },
            nit: [0; LANES],
            flat: [0; LANES],
            frame: [None; LANES],
        }
    }

    /// Lane `l` takes the set in lane `k` of the group.
    #[inline(always)]
    fn fill(&mut self, l: usize, group: &Group<D>, k: usize) {
        // Lane k of each group vector, broadcast, blended into lane l: all in registers.
        self.sets.take(l, &group.sets, k, self.n);
        let into = Mask::lane(l);
        let take = |to: &mut V, from: V| take_lane(to, from, k, into);
        for c in 0..D {
            take(&mut self.x[c], group.start[c]);
        }
        take(&mut self.floor, V::splat(group.frame[k].floor));
        self.nit[l] = 0;
        self.flat[l] = 0;
        self.frame[l] = Some(group.frame[k]);
    }

    /// [`Work::evaluate`] of every lane at its point of `x`, every data point included.
    #[inline(always)]
    fn evaluate(&self, x: &P<D>) -> Eval<D> {
        let zero = V::splat(0.0);
        let mut e = Eval {
            f: zero,
            g: [zero; D],
            winv: zero,
            outer: [zero; TRIANGLE],
            maxd: zero,
            dnear: V::splat(f64::INFINITY),
        };
        let sets = &self.sets;
        for (p, &q) in sets.pts[..self.n].iter().zip(&sets.q[..self.n]) {
            let diff = sub(x, p);
            let d = norm(&diff);
            e.f = e.f + q * d;
            // Running extremes from numbers: the instructions alone give the one-set bits.
            e.maxd = e.maxd.running_max(d);
            e.dnear = e.dnear.running_min(d);
            let w = q / d;
            for c in 0..D {
                e.g[c] = w * diff[c] + e.g[c];
            }
            e.winv = e.winv + w;
            let cw = w / (d * d);
            let mut k = 0;
            for a in 0..D {
                let ca = cw * diff[a];
                for b in 0..=a {
                    e.outer[k] = e.outer[k] + ca * diff[b];
                    k += 1;
                }
            }
        }
        // `f += lin . x` and `g += lin`.
        e.f = e.f + self.lin.dot(x);
        for c in 0..D {
            e.g[c] = e.g[c] + self.lin.lanes[c];
        }
        e
    }
}

/// What one trip of the iteration computes at the lanes' points before moving on.
struct Trip<const D: usize> {
    x: P<D>,
    cur: Eval<D>,
    gap: V,
    noise: V,
    distance: V,
    dx: P<D>,
}

impl<const D: usize> Lanes<D> {
    /// The certificate at each lane's point and Newton's step: lanes whose set converged
    /// finish, lanes that leave the common case go to the one-set path, the others go on.
    #[inline(always)]
    fn certify(&mut self, block: &mut Block<D>) -> Trip<D> {
        let (x, cur, lin) = (self.x, self.cur, self.lin);
        let gap = gap_from(&lin, &cur.g, cur.f, &x, cur.maxd, &self.sets.qp);
        // Rounding in x - P_j turns each unit vector ([`Work::gap_of`]).
        let grad_noise = (4.0 * f64::EPSILON) * (norm(&x) + self.sets.scale) * cur.winv;
        let noise = if lin.given {
            let spread = cur.maxd + norm(&sub(&x, &self.sets.qp)) + cur.f.abs();
            grad_noise * spread / (1.0 - lin.norm)
        } else {
            grad_noise * cur.maxd
        };
        let distance = cur.f - lin.dot(&x);
        let converged = gap.le((block.opts.tol * distance).max(self.floor));
        let (dx, newton) = newton_step(&cur);
        for l in 0..LANES {
            let Some(frame) = self.frame[l] else {
                continue;
            };
            let at_point = cur.dnear.at(l) <= self.sets.snap.at(l);
            if !at_point && converged.has(l) {
                let sol = Solution {
                    fun: cur.f.at(l),
                    gap: gap.at(l),
                    nit: self.nit[l],
                    vertex: -1,
                    unique: true,
                    status: Status::Converged,
                };
                block.finish(&frame, each_of(0.0, |c| x[c].at(l)), sol);
            } else if at_point || self.nit[l] >= block.opts.max_iter || !newton.has(l) {
                // A vertex test, the iteration cap or a Weiszfeld step alone: the one-set path.
                block.one_set(frame.set);
            } else {
                self.nit[l] += 1;
                continue;
            }
            self.frame[l] = None;
        }
        Trip {
            x,
            cur,
            gap,
            noise,
            distance,
            dx,
        }
    }

    /// The next point of each lane that goes on (Newton with a sufficient decrease, else the
    /// better of Newton and Weiszfeld), and the first evaluation of each `fresh` lane's set
    /// at its start.
    #[inline(always)]
    fn advance(&mut self, t: &Trip<D>, fresh: Mask, block: &mut Block<D>) {
        let (x, cur) = (&t.x, &t.cur);
        let newton_x = select(&self.x, fresh, &sub(x, &t.dx));
        let en = self.evaluate(&newton_x);
        let f = cur.f;
        let slack = (8.0 * f64::EPSILON) * (t.distance + self.lin.dot(x).abs());
        let decrement = dot(&cur.g, &t.dx);
        let sufficient = en.f.le(f - 0.25 * decrement + slack);
        let old = each(|l| self.frame[l].is_some() && !fresh.has(l));
        let (x_new, next) = if (0..LANES).any(|l| old[l] && !sufficient.has(l)) {
            let wx: P<D> = each_of(x[0], |c| x[c] - cur.g[c] / cur.winv);
            let ew = self.evaluate(&wx);
            let keep = sufficient.either(en.f.le(ew.f + slack));
            (select(&newton_x, keep, &wx), en.select(keep, &ew))
        } else {
            (newton_x, en)
        };
        // Level steps are accepted near the optimum, but not a run of them.
        for l in 0..LANES {
            if !old[l] {
                continue;
            }
            if next.f.at(l) < f.at(l) {
                self.flat[l] = 0;
                continue;
            }
            self.flat[l] += 1;
            if self.flat[l] > 2 || next.f.at(l) > f.at(l) + slack.at(l) {
                let limit = t.noise.at(l).max(ROUNDING_RTOL * t.distance.at(l));
                let status = if t.gap.at(l) <= limit {
                    Status::RoundingLimit
                } else {
                    Status::Stalled
                };
                let sol = Solution {
                    fun: f.at(l),
                    gap: t.gap.at(l),
                    nit: self.nit[l],
                    vertex: -1,
                    unique: true,
                    status,
                };
                if let Some(frame) = self.frame[l].take() {
                    block.finish(&frame, each_of(0.0, |c| x[c].at(l)), sol);
                }
            }
        }
        self.x = select(&newton_x, fresh, &x_new);
        self.cur = en.select(fresh, &next);
    }
}

/// The block's sets, [`LANES`] in flight: each lane iterates as [`Work::iterate`] does for a
/// screened set, and takes the next set up when its own finishes.
#[inline(always)]
fn run<const D: usize>(block: &mut Block<D>) {
    let count = block.x.len() / D;
    let mut lanes = Lanes::new(block.m, block.lin);
    let mut group = Group::new();
    let mut next = 0;
    loop {
        let trip = lanes.certify(block);
        // Empty lanes take the next sets; their first evaluation is at their start.
        let mut fresh = [false; LANES];
        for (l, is_fresh) in fresh.iter_mut().enumerate() {
            if lanes.frame[l].is_some() {
                continue;
            }
            while group.ready.is_empty() && next < count {
                let sets = next..(next + LANES).min(count);
                next = sets.end;
                set_up(block, sets, &mut group);
            }
            if let Some(k) = group.ready.pop() {
                lanes.fill(l, &group, k);
                *is_fresh = true;
            }
        }
        if lanes.frame.iter().all(Option::is_none) {
            break;
        }
        let fresh = (0..LANES).fold(0, |bits, l| bits | (fresh[l] as u32) << l);
        lanes.advance(&trip, Mask::from_bits(fresh), block);
    }
}

/// The one-set answers of the sets of `points` and `weights` (see [`applies`]), sets
/// `first..first + x.len() / D` of their batch (the indices that messages name), with the
/// batch's `linear` term (empty for none), written to `x`, `segment` and `sols`, or the first
/// bad set's index in the batch and its error; and how many sets went to the one-set path.
#[allow(clippy::too_many_arguments)]
pub(super) fn solve_block<const D: usize>(
    points: &[f64],
    weights: Weights,
    linear: &[f64],
    m: usize,
    opts: &Options,
    first: usize,
    x: &mut [f64],
    segment: &mut [f64],
    sols: &mut [Solution],
) -> (std::result::Result<(), (usize, Error)>, usize) {
    assert!(std::arch::is_x86_feature_detected!("avx2"));
    assert!((MIN_POINTS..=MAX_POINTS).contains(&m) && x.len() == D * sols.len());
    assert!((D == 2 || D == 3) && (linear.is_empty() || linear.len() == D));
    let mut block = Block {
        points,
        weights,
        linear,
        lin: Linear::new(linear),
        m,
        opts,
        first,
        x,
        segment,
        sols,
        error: None,
        work: Work::new(Const::<D>),
        handed_over: 0,
    };
    // SAFETY: the processor has AVX2 (asserted above).
    unsafe { run_avx2(&mut block) };
    (block.error.map_or(Ok(()), Err), block.handed_over)
}

/// [`run`] compiled for AVX2, which every lane operation needs.
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<const D: usize>(block: &mut Block<D>) {
    run(block)
}

#[cfg(test)]
mod tests;
