//! Several 3-D sets in flight per thread, the batch's common case: four sets advance together,
//! one per SIMD lane, each stops when its own certificate says so, and its lane is refilled
//! with the next set. The one-set path is a chain of dependent steps (square root, division,
//! 3 x 3 solve, next point); four independent chains keep the processor busy.
//!
//! Every operation is the one-set path's ([`Work`]), in the same order and with nalgebra's
//! orders of addition (no fused multiply-adds), so each set gets the one-set path's bits. A set
//! that leaves the common case goes to the one-set path from scratch, which defines every
//! result: a weight that is zero or not finite, a coordinate that is not finite, a scale
//! outside 1e-150..1e150, collinear points, an iterate at a data point, a Newton system that
//! does not factor, the iteration cap, or an answer beyond the float range.

// Loops index several lane-wide arrays at once, as the one-set formulas do.
#![allow(clippy::needless_range_loop)]

use super::{
    solve_one, Options, Solution, Status, Weights, Work, COINCIDENT_RTOL, FLAT_RTOL, GAP_FLOOR,
    ROUNDING_RTOL, SCREEN_MAX,
};
use crate::error::Error;
use crate::motion::safe_scale;
use nalgebra::U3;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

const LANES: usize = 4;
/// The most points a set may have here: sets this small are screened for an optimal vertex.
const MAX_POINTS: usize = SCREEN_MAX;
/// The fewest: three and four points have closed forms.
const MIN_POINTS: usize = 5;

/// Whether a batch's sets take the lanes: a processor with AVX2, 3-D, no linear term, 5 to 32
/// points, more than one set, and not `SDFAST_KERNEL=scalar` (the reference, for benchmarks
/// and checks).
pub(super) fn applies(m: usize, d: usize, linear: &[f64], n_sets: usize) -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && d == 3
        && linear.is_empty()
        && (MIN_POINTS..=MAX_POINTS).contains(&m)
        && n_sets > 1
        && crate::scenario::Kernel::from_env() != crate::scenario::Kernel::Scalar
}

/// `[f(0), .., f(LANES - 1)]`, always inlined (so it is compiled for its caller's registers).
#[inline(always)]
fn each<T>(mut f: impl FnMut(usize) -> T) -> [T; LANES] {
    [f(0), f(1), f(2), f(3)]
}

/// `[f(0), f(1), f(2)]`, always inlined.
#[inline(always)]
fn each3<T>(mut f: impl FnMut(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// One value per lane: a 256-bit register. Every function here is always inlined into
/// [`run_avx2`], compiled for AVX2, the only place they run (the caller checks the processor).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
struct V(__m256d);

/// `new` where `m` holds, else `old`, as an instruction the compiler cannot turn into a
/// masked store (which AMD processors take about ten cycles for: refills spent most of their
/// time there).
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn blend(old: V, new: V, m: Mask) -> V {
    let out: __m256d;
    // SAFETY: registers only, no memory, no flags.
    unsafe {
        std::arch::asm!(
            "vblendvpd {out}, {old}, {new}, {m}",
            out = lateout(ymm_reg) out,
            old = in(ymm_reg) old.0,
            new = in(ymm_reg) new.0,
            m = in(ymm_reg) m.0,
            options(pure, nomem, nostack, preserves_flags),
        );
    }
    V(out)
}

/// The lanes `into` of `to` take lane `k` of `from` (a broadcast and a blend, in registers).
#[inline(always)]
fn take_lane(to: &mut V, from: V, k: usize, into: Mask) {
    // SAFETY: reached only from `run_avx2` (AVX2).
    *to = unsafe { blend(*to, from.broadcast(k), into) };
}

/// One test per lane: all ones where it holds.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
struct Mask(__m256d);

// SAFETY (every `unsafe` block of V and Mask): AVX2 intrinsics on registers, reached only
// from `run_avx2`, which runs only where the processor has AVX2.
impl V {
    #[inline(always)]
    fn splat(v: f64) -> V {
        V(unsafe { _mm256_set1_pd(v) })
    }
    /// Lane l is `v[l]`.
    #[inline(always)]
    fn new(v: [f64; LANES]) -> V {
        V(unsafe { _mm256_set_pd(v[3], v[2], v[1], v[0]) })
    }
    #[inline(always)]
    fn at(self, l: usize) -> f64 {
        let v: [f64; LANES] = unsafe { std::mem::transmute(self.0) };
        v[l]
    }
    #[inline(always)]
    fn sqrt(self) -> V {
        V(unsafe { _mm256_sqrt_pd(self.0) })
    }
    /// `f64::max` in each lane, as the compiler lowers it for one number:
    /// `isnan(a) ? b : (b > a ? b : a)` (so the same bits, signed zeros included).
    #[inline(always)]
    fn max(self, o: V) -> V {
        self.unless_nan(o, V(unsafe { _mm256_max_pd(o.0, self.0) }))
    }
    /// `f64::min` in each lane, as [`V::max`].
    #[inline(always)]
    fn min(self, o: V) -> V {
        self.unless_nan(o, V(unsafe { _mm256_min_pd(o.0, self.0) }))
    }
    /// `o` where `self` is NaN, else `picked`.
    #[inline(always)]
    fn unless_nan(self, o: V, picked: V) -> V {
        o.or(
            Mask(unsafe { _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0) }),
            picked,
        )
    }
    #[inline(always)]
    fn abs(self) -> V {
        V(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    fn le(self, o: V) -> Mask {
        Mask(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn lt(self, o: V) -> Mask {
        Mask(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }
    /// Finite and > 0.
    #[inline(always)]
    fn finite_positive(self) -> Mask {
        V::splat(0.0).lt(self).and(self.finite())
    }
    #[inline(always)]
    fn finite(self) -> Mask {
        self.abs().le(V::splat(f64::MAX))
    }
    /// `self` where `m` holds, else `o`.
    #[inline(always)]
    fn or(self, m: Mask, o: V) -> V {
        V(unsafe { _mm256_blendv_pd(o.0, self.0, m.0) })
    }
    /// Every lane holds lane `k` of `self`.
    #[inline(always)]
    fn broadcast(self, k: usize) -> V {
        unsafe {
            let pair = (2 * k) as i32;
            let idx = _mm256_setr_epi32(
                pair,
                pair + 1,
                pair,
                pair + 1,
                pair,
                pair + 1,
                pair,
                pair + 1,
            );
            V(_mm256_castps_pd(_mm256_permutevar8x32_ps(
                _mm256_castpd_ps(self.0),
                idx,
            )))
        }
    }
}

/// The mask of each set of lanes, by its bits (a load: a mask built from single-lane stores
/// would wait for them).
const MASKS: [[i64; LANES]; 1 << LANES] = {
    let mut masks = [[0; LANES]; 1 << LANES];
    let mut bits = 0;
    while bits < 1 << LANES {
        let mut l = 0;
        while l < LANES {
            masks[bits][l] = -((bits >> l & 1) as i64);
            l += 1;
        }
        bits += 1;
    }
    masks
};

impl Mask {
    /// The lanes whose bits are set.
    #[inline(always)]
    fn from_bits(bits: u32) -> Mask {
        let m = &MASKS[bits as usize & ((1 << LANES) - 1)];
        Mask(unsafe { _mm256_castsi256_pd(_mm256_loadu_si256(m.as_ptr().cast())) })
    }
    /// Lane `l` alone.
    #[inline(always)]
    fn lane(l: usize) -> Mask {
        Mask::from_bits(1 << l)
    }
    #[inline(always)]
    fn bits(self) -> u32 {
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }
    #[inline(always)]
    fn has(self, l: usize) -> bool {
        self.bits() >> l & 1 == 1
    }
    #[inline(always)]
    fn and(self, o: Mask) -> Mask {
        Mask(unsafe { _mm256_and_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn either(self, o: Mask) -> Mask {
        Mask(unsafe { _mm256_or_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn not(self) -> Mask {
        Mask(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $intrinsic:ident) => {
        impl $tr for V {
            type Output = V;
            #[inline(always)]
            fn $f(self, o: V) -> V {
                V(unsafe { $intrinsic(self.0, o.0) })
            }
        }
        impl $tr<f64> for V {
            type Output = V;
            #[inline(always)]
            fn $f(self, o: f64) -> V {
                self.$f(V::splat(o))
            }
        }
        impl $tr<V> for f64 {
            type Output = V;
            #[inline(always)]
            fn $f(self, o: V) -> V {
                V::splat(self).$f(o)
            }
        }
    };
}
lane_op!(Add, add, _mm256_add_pd);
lane_op!(Sub, sub, _mm256_sub_pd);
lane_op!(Mul, mul, _mm256_mul_pd);
lane_op!(Div, div, _mm256_div_pd);

impl Neg for V {
    type Output = V;
    #[inline(always)]
    fn neg(self) -> V {
        V(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

type P3 = [V; 3];

#[inline(always)]
fn sub3(a: &P3, b: &P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// nalgebra's dot product of 3-vectors: `(a0 b0 + a1 b1) + a2 b2`.
#[inline(always)]
fn dot3(a: &P3, b: &P3) -> V {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// nalgebra's norm of a 3-vector (its squared norm is `0 + dot`, the same bits).
#[inline(always)]
fn norm3(a: &P3) -> V {
    dot3(a, a).sqrt()
}

/// `lin . v` with the one-set path's zero linear term: a signed zero, as it computes it.
#[inline(always)]
fn zero_dot(v: &P3) -> V {
    dot3(&[V::splat(0.0); 3], v)
}

#[inline(always)]
fn select3(a: &P3, m: Mask, b: &P3) -> P3 {
    [a[0].or(m, b[0]), a[1].or(m, b[1]), a[2].or(m, b[2])]
}

/// [`Work::evaluate`] at one point per lane, over every data point: a lane whose point is
/// within `snap` of a data point (which the one-set path leaves out of the derivatives) is
/// handed to the one-set path instead.
#[derive(Clone, Copy)]
struct Eval {
    f: V,
    g: P3,
    winv: V,
    /// Lower triangle in the one-set loop's order: (0,0), (1,0), (1,1), (2,0), (2,1), (2,2).
    outer: [V; 6],
    maxd: V,
    dnear: V,
}

impl Eval {
    #[inline(always)]
    fn select(&self, m: Mask, o: &Eval) -> Eval {
        Eval {
            f: self.f.or(m, o.f),
            g: select3(&self.g, m, &o.g),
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

/// `lin . v` for one set's point, as [`zero_dot`].
fn zero_dot1(v: &[f64; 3]) -> f64 {
    0.0 * v[0] + 0.0 * v[1] + 0.0 * v[2]
}

/// Where a set in the lanes came from: the caller's frame is its centroid alone (unit scale
/// factors), and the caller's total weight; the stopping rule's rounding floor.
#[derive(Clone, Copy)]
struct Frame {
    set: usize,
    centroid: [f64; 3],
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
struct Loaded {
    pts: [P3; MAX_POINTS],
    q: [V; MAX_POINTS],
    qp: P3,
    snap: V,
    scale: V,
}

impl Loaded {
    fn new() -> Loaded {
        let zero = V::splat(0.0);
        Loaded {
            pts: [[zero; 3]; MAX_POINTS],
            q: [zero; MAX_POINTS],
            qp: [zero; 3],
            snap: zero,
            scale: zero,
        }
    }

    /// Lane `l` takes lane `k` of `from`'s first `n` points.
    #[inline(always)]
    fn take(&mut self, l: usize, from: &Loaded, k: usize, n: usize) {
        let into = Mask::lane(l);
        let take = |to: &mut V, from: V| take_lane(to, from, k, into);
        for j in 0..n {
            for c in 0..3 {
                take(&mut self.pts[j][c], from.pts[j][c]);
            }
            take(&mut self.q[j], from.q[j]);
        }
        for c in 0..3 {
            take(&mut self.qp[c], from.qp[c]);
        }
        take(&mut self.snap, from.snap);
        take(&mut self.scale, from.scale);
    }
}

/// Four sets after their set-up: what the one-set path holds when it starts to iterate
/// (the loaded sets and the point stepped off the best data point), until each ready set has
/// moved to a lane.
struct Group {
    sets: Loaded,
    start: P3,
    frame: [Frame; LANES],
    /// The group's lanes whose sets wait for a lane of their own.
    ready: Vec<usize>,
}

impl Group {
    fn new() -> Group {
        let zero = V::splat(0.0);
        let frame = Frame {
            set: 0,
            centroid: [0.0; 3],
            total: 0.0,
            floor: 0.0,
        };
        Group {
            sets: Loaded::new(),
            start: [zero; 3],
            frame: [frame; LANES],
            ready: Vec::with_capacity(LANES),
        }
    }
}

/// The batch's data and the outputs of one block of its sets.
struct Block<'a> {
    points: &'a [f64],
    weights: Weights<'a>,
    m: usize,
    opts: &'a Options,
    /// The block's first set in the batch.
    first: usize,
    x: &'a mut [f64],
    segment: &'a mut [f64],
    sols: &'a mut [Solution],
    /// The first set (in the batch) whose input is bad, and why.
    error: Option<(usize, Error)>,
    work: Work<U3>,
    /// Sets handed to the one-set path.
    handed_over: usize,
}

impl Block<'_> {
    /// Set `i` of the block by the one-set path, from scratch.
    fn one_set(&mut self, i: usize) {
        let (k, m) = (self.first + i, self.m);
        self.handed_over += 1;
        let r = solve_one(
            &mut self.work,
            &self.points[k * m * 3..(k + 1) * m * 3],
            self.weights.of(k, m),
            &[],
            Some(k),
            self.opts,
            &mut self.x[i * 3..(i + 1) * 3],
            &mut self.segment[i * 6..(i + 1) * 6],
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
    fn finish(&mut self, frame: &Frame, xc: [f64; 3], mut sol: Solution) {
        let (i, m) = (frame.set, self.m);
        let k = self.first + i;
        let mut x = [0.0; 3];
        if sol.vertex >= 0 {
            let v = sol.vertex as usize;
            x.copy_from_slice(&self.points[(k * m + v) * 3..(k * m + v + 1) * 3]);
        } else {
            let mut shift = 0.0;
            for c in 0..3 {
                x[c] = frame.centroid[c] + xc[c];
                shift += ((x[c] - frame.centroid[c]) - xc[c]).powi(2);
            }
            // The objective is Lipschitz with constant 1 + |lin| = 1 per unit weight.
            sol.gap += shift.sqrt();
            let distance = sol.fun - zero_dot1(&xc);
            if sol.status == Status::Converged
                && !(sol.gap <= (self.opts.tol * distance).max(frame.floor))
            {
                sol.status = Status::RoundingLimit;
            }
        }
        sol.fun = (sol.fun + zero_dot1(&frame.centroid)) * frame.total;
        sol.gap *= frame.total;
        if !(sol.fun.is_finite() && sol.gap.is_finite() && x.iter().all(|v| v.is_finite())) {
            // The one-set path reports it.
            return self.one_set(i);
        }
        self.x[i * 3..(i + 1) * 3].copy_from_slice(&x);
        self.segment[i * 6..i * 6 + 3].copy_from_slice(&x);
        self.segment[i * 6 + 3..(i + 1) * 6].copy_from_slice(&x);
        self.sols[i] = sol;
    }
}

/// The certified gap from a (sub)gradient `g` at `x`, without a linear term
/// ([`Work::gap_from`]).
#[inline(always)]
fn gap_from(g: &P3, f: V, x: &P3, maxd: V, qp: &P3) -> V {
    let gn = norm3(g);
    let rel = sub3(x, qp);
    let kuhn = (gn * f + dot3(g, &rel)) / (1.0 + gn);
    (gn * maxd).min(kuhn).max(V::splat(0.0))
}

/// Newton's step `H^-1 g` with nalgebra's Cholesky factorization and triangular solves of
/// `H = winv I - outer`, and where it exists (the factorization succeeded, the step is finite).
#[inline(always)]
fn newton_step(e: &Eval) -> (P3, Mask) {
    let (o, w, g) = (&e.outer, e.winv, &e.g);
    let (m00, m10, m11) = (-o[0] + w, -o[1], -o[2] + w);
    let (m20, m21, m22) = (-o[3], -o[4], -o[5] + w);
    // Column by column: (-L_jk) L_k + column j, then the root and the division.
    let l00 = m00.sqrt();
    let (l10, l20) = (m10 / l00, m20 / l00);
    let m11 = -l10 * l10 + m11;
    let l11 = m11.sqrt();
    let m21 = -l10 * l20 + m21;
    let l21 = m21 / l11;
    let m22 = -l21 * l21 + (-l20 * l20 + m22);
    let l22 = m22.sqrt();
    // L c = g: coeff = b_i / L_ii, then b_k += (-coeff) L_ki.
    let c0 = g[0] / l00;
    let b1 = -c0 * l10 + g[1];
    let b2 = -c0 * l20 + g[2];
    let c1 = b1 / l11;
    let c2 = (-c1 * l21 + b2) / l22;
    // L^T y = c, with a dynamic view's dot product: 0 + L_ki y_k in order.
    let y2 = (c2 - 0.0) / l22;
    let y1 = (c1 - (0.0 + l21 * y2)) / l11;
    let y0 = (c0 - (0.0 + l10 * y1 + l20 * y2)) / l00;
    let zero = V::splat(0.0);
    let positive = zero.lt(m00).and(zero.lt(m11)).and(zero.lt(m22));
    let ok = positive.and(y0.finite()).and(y1.finite()).and(y2.finite());
    ([y0, y1, y2], ok)
}

/// The sets in the lanes, their points lane-major.
struct Lanes {
    n: usize,
    sets: Loaded,
    floor: V,
    x: P3,
    cur: Eval,
    nit: [u32; LANES],
    flat: [u32; LANES],
    frame: [Option<Frame>; LANES],
}

impl Lanes {
    fn new(n: usize) -> Lanes {
        let zero = V::splat(0.0);
        Lanes {
            n,
            // Empty lanes compute on a harmless set: every point at 0 with weight 0.
            sets: Loaded::new(),
            floor: zero,
            x: [V::splat(1.0); 3],
            cur: Eval {
                f: zero,
                g: [zero; 3],
                winv: V::splat(1.0),
                outer: [zero; 6],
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
    fn fill(&mut self, l: usize, group: &Group, k: usize) {
        // Lane k of each group vector, broadcast, blended into lane l: all in registers.
        self.sets.take(l, &group.sets, k, self.n);
        let into = Mask::lane(l);
        let take = |to: &mut V, from: V| take_lane(to, from, k, into);
        for c in 0..3 {
            take(&mut self.x[c], group.start[c]);
        }
        take(&mut self.floor, V::splat(group.frame[k].floor));
        self.nit[l] = 0;
        self.flat[l] = 0;
        self.frame[l] = Some(group.frame[k]);
    }

    /// [`Work::evaluate`] of every lane at its point of `x`, every data point included.
    #[inline(always)]
    fn evaluate(&self, x: &P3) -> Eval {
        let zero = V::splat(0.0);
        let mut e = Eval {
            f: zero,
            g: [zero; 3],
            winv: zero,
            outer: [zero; 6],
            maxd: zero,
            dnear: V::splat(f64::INFINITY),
        };
        let sets = &self.sets;
        for (p, &q) in sets.pts[..self.n].iter().zip(&sets.q[..self.n]) {
            let diff = sub3(x, p);
            let d = norm3(&diff);
            e.f = e.f + q * d;
            e.maxd = e.maxd.max(d);
            e.dnear = d.or(d.lt(e.dnear), e.dnear);
            let w = q / d;
            for c in 0..3 {
                e.g[c] = w * diff[c] + e.g[c];
            }
            e.winv = e.winv + w;
            let cw = w / (d * d);
            let mut k = 0;
            for a in 0..3 {
                let ca = cw * diff[a];
                for b in 0..=a {
                    e.outer[k] = e.outer[k] + ca * diff[b];
                    k += 1;
                }
            }
        }
        // `f += lin . x` and `g += lin`, lin = 0.
        e.f = e.f + zero_dot(x);
        for c in 0..3 {
            e.g[c] = e.g[c] + 0.0;
        }
        e
    }
}

/// Sets `sets` of the block up in lanes: load (centred, normalized), the scale, the
/// collinearity test, the screening and the vertex test at the best data point. Each answers
/// at its vertex, goes to the one-set path, or waits in `group` for a lane.
#[inline(always)]
fn set_up(block: &mut Block, sets: std::ops::Range<usize>, group: &mut Group) {
    let (m, opts) = (block.m, block.opts);
    let real = sets.len();
    let zero = V::splat(0.0);
    let Loaded { pts, q, .. } = &mut group.sets;
    // Spare lanes repeat the group's first set.
    let sets_of: [usize; LANES] = each(|l| block.first + sets.start + if l < real { l } else { 0 });
    let p: [&[f64]; LANES] = each(|l| &block.points[sets_of[l] * m * 3..(sets_of[l] + 1) * m * 3]);
    let w: [Option<&[f64]>; LANES] = each(|l| block.weights.of(sets_of[l], m));
    // The next group's numbers are fetched while this one is set up.
    let ahead = (block.first + sets.end)..(block.first + sets.end + LANES);
    let end = (block.first + block.x.len() / 3).min(ahead.end);
    if ahead.start < end {
        prefetch(&block.points[ahead.start * m * 3..end * m * 3]);
        if let Weights::PerSet(w) = block.weights {
            prefetch(&w[ahead.start * m..end * m]);
        }
    }
    // Lane vectors built from each set's numbers, in registers (a lane-by-lane store read
    // back whole would wait for the stores); `bad` where a weight is not finite and > 0 or a
    // coordinate is not finite.
    let weight = |j: usize| V::new(each(|l| w[l].map_or(1.0, |w| w[j])));
    let (mut bad, mut largest) = (Mask::from_bits(0), zero);
    for j in 0..m {
        let qj = weight(j);
        bad = bad.either(qj.finite_positive().not());
        largest = largest.max(qj);
    }
    // Load: weights relative to the largest, the weighted centroid, centred points.
    let (mut biggest, mut centroid, mut total) = (zero, [zero; 3], zero);
    for j in 0..m {
        let qj = weight(j) / largest;
        bad = bad.either(qj.finite_positive().not());
        for c in 0..3 {
            let v = V::new(each(|l| p[l][j * 3 + c]));
            bad = bad.either(v.finite().not());
            biggest = biggest.max(v.abs());
            centroid[c] = qj * v + centroid[c];
            pts[j][c] = v;
        }
        total = total + qj;
        q[j] = qj;
    }
    let mut ok = each(|l| !bad.has(l) && safe_scale(biggest.at(l)) == 1.0);
    for c in centroid.iter_mut() {
        *c = *c / total;
    }
    let mut extent = zero;
    for p in pts[..m].iter_mut() {
        for c in 0..3 {
            p[c] = p[c] - centroid[c];
            extent = extent.max(p[c].abs());
        }
    }
    let mut qp = [zero; 3];
    for (p, qj) in pts[..m].iter().zip(q[..m].iter_mut()) {
        *qj = *qj / total;
        for c in 0..3 {
            qp[c] = *qj * p[c] + qp[c];
        }
    }
    // The scale, and the collinearity test along the farthest point.
    let mut scale2 = zero;
    let mut e = [zero; 3];
    for p in &pts[..m] {
        let farther = scale2.lt(dot3(p, p));
        scale2 = dot3(p, p).or(farther, scale2);
        e = select3(p, farther, &e);
    }
    let scale = scale2.sqrt();
    let snap = COINCIDENT_RTOL * scale;
    let floor = GAP_FLOOR * scale;
    for c in e.iter_mut() {
        *c = *c / scale;
    }
    let mut off_line2 = zero;
    for p in &pts[..m] {
        let s = dot3(p, &e);
        let r = [p[0] - e[0] * s, p[1] - e[1] * s, p[2] - e[2] * s];
        off_line2 = off_line2.max(dot3(&r, &r));
    }
    let flat = FLAT_RTOL * scale;
    let collinear = off_line2.le(flat * flat);
    for l in 0..LANES {
        ok[l] &= safe_scale(extent.at(l)) == 1.0 && extent.at(l) > 0.0 && !collinear.has(l);
    }
    // Screening: the data point with the least objective.
    let mut fk = [zero; MAX_POINTS];
    for a in 0..m {
        for b in 0..a {
            let d = norm3(&sub3(&pts[a], &pts[b]));
            fk[a] = fk[a] + q[b] * d;
            fk[b] = fk[b] + q[a] * d;
        }
    }
    // The first least, as `argmin`: the vertex test there.
    let (mut least, mut pk) = (V::splat(f64::INFINITY), pts[0]);
    for (f, p) in fk[..m].iter().zip(&pts[..m]) {
        let better = f.lt(least);
        least = f.or(better, least);
        pk = select3(p, better, &pk);
    }
    let mut r = [V::splat(-0.0); 3];
    let (mut eta, mut wsum, mut maxd) = (zero, zero, zero);
    let mut f = zero_dot(&pk);
    // The smallest index of the points at the vertex.
    let mut first = V::splat(f64::INFINITY);
    for (j, (p, &qj)) in pts[..m].iter().zip(&q[..m]).enumerate() {
        let diff = sub3(p, &pk);
        let d = norm3(&diff);
        f = f + qj * d;
        maxd = maxd.max(d);
        let at = d.le(snap);
        eta = (eta + qj).or(at, eta);
        first = first.min(V::splat(j as f64)).or(at, first);
        let w = qj / d;
        for c in 0..3 {
            r[c] = r[c].or(at, w * diff[c] + r[c]);
        }
        wsum = wsum.or(at, wsum + w);
    }
    let rn = norm3(&r);
    let shorten = -((1.0 - eta / rn).max(zero));
    let g = [r[0] * shorten, r[1] * shorten, r[2] * shorten];
    let gap = zero.or(rn.le(eta), gap_from(&g, f, &pk, maxd, &qp));
    let distance = f - zero_dot(&pk);
    let converged = gap.le((opts.tol * distance).max(floor));
    let step = (rn - eta) / (rn * wsum);
    let start = [
        pk[0] + r[0] * step,
        pk[1] + r[1] * step,
        pk[2] + r[2] * step,
    ];
    for l in 0..real {
        let i = sets.start + l;
        if !ok[l] {
            block.one_set(i);
            continue;
        }
        let frame = Frame {
            set: i,
            centroid: each3(|c| centroid[c].at(l)),
            total: total.at(l) * largest.at(l),
            floor: floor.at(l),
        };
        if converged.has(l) {
            let sol = Solution {
                fun: f.at(l),
                gap: gap.at(l),
                nit: 0,
                vertex: first.at(l) as i64,
                unique: true,
                status: Status::Vertex,
            };
            block.finish(&frame, [0.0; 3], sol);
            continue;
        }
        group.frame[l] = frame;
        group.ready.push(l);
    }
    group.sets.qp = qp;
    group.sets.snap = snap;
    group.sets.scale = scale;
    group.start = start;
}

/// What one trip of the iteration computes at the lanes' points before moving on.
struct Trip {
    x: P3,
    cur: Eval,
    gap: V,
    noise: V,
    distance: V,
    dx: P3,
}

impl Lanes {
    /// The certificate at each lane's point and Newton's step: lanes whose set converged
    /// finish, lanes that leave the common case go to the one-set path, the others go on.
    #[inline(always)]
    fn certify(&mut self, block: &mut Block) -> Trip {
        let (x, cur) = (self.x, self.cur);
        let gap = gap_from(&cur.g, cur.f, &x, cur.maxd, &self.sets.qp);
        let noise = (4.0 * f64::EPSILON) * (norm3(&x) + self.sets.scale) * cur.winv * cur.maxd;
        let distance = cur.f - zero_dot(&x);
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
                block.finish(&frame, each3(|c| x[c].at(l)), sol);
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
    fn advance(&mut self, t: &Trip, fresh: Mask, block: &mut Block) {
        let (x, cur) = (&t.x, &t.cur);
        let newton_x = select3(&self.x, fresh, &sub3(x, &t.dx));
        let en = self.evaluate(&newton_x);
        let f = cur.f;
        let slack = (8.0 * f64::EPSILON) * (t.distance + zero_dot(x).abs());
        let decrement = dot3(&cur.g, &t.dx);
        let sufficient = en.f.le(f - 0.25 * decrement + slack);
        let old = each(|l| self.frame[l].is_some() && !fresh.has(l));
        let (x_new, next) = if (0..LANES).any(|l| old[l] && !sufficient.has(l)) {
            let wx: P3 = each3(|c| x[c] - cur.g[c] / cur.winv);
            let ew = self.evaluate(&wx);
            let keep = sufficient.either(en.f.le(ew.f + slack));
            (select3(&newton_x, keep, &wx), en.select(keep, &ew))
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
                    block.finish(&frame, each3(|c| x[c].at(l)), sol);
                }
            }
        }
        self.x = select3(&newton_x, fresh, &x_new);
        self.cur = en.select(fresh, &next);
    }
}

/// The block's sets, [`LANES`] in flight: each lane iterates as [`Work::iterate`] does for a
/// screened set, and takes the next set up when its own finishes.
#[inline(always)]
fn run(block: &mut Block) {
    let count = block.x.len() / 3;
    let mut lanes = Lanes::new(block.m);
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

/// The one-set answers of the batch's sets `first..first + x.len() / 3` (see [`applies`]),
/// written to `x`, `segment` and `sols`, or the first bad set's index and error; and how many
/// sets went to the one-set path.
#[allow(clippy::too_many_arguments)]
pub(super) fn solve_block(
    points: &[f64],
    weights: Weights,
    m: usize,
    opts: &Options,
    first: usize,
    x: &mut [f64],
    segment: &mut [f64],
    sols: &mut [Solution],
) -> (std::result::Result<(), (usize, Error)>, usize) {
    assert!((MIN_POINTS..=MAX_POINTS).contains(&m) && x.len() == 3 * sols.len());
    let mut block = Block {
        points,
        weights,
        m,
        opts,
        first,
        x,
        segment,
        sols,
        error: None,
        work: Work::new(U3),
        handed_over: 0,
    };
    assert!(std::arch::is_x86_feature_detected!("avx2"));
    // SAFETY: the processor has AVX2 (asserted just above).
    unsafe { run_avx2(&mut block) };
    (block.error.map_or(Ok(()), Err), block.handed_over)
}

/// [`run`] compiled for AVX2, which every lane operation needs.
#[target_feature(enable = "avx2")]
unsafe fn run_avx2(block: &mut Block) {
    run(block)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Result;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    /// Each set by the one-set path.
    fn one_at_a_time(
        points: &[f64],
        weights: Weights,
        m: usize,
        opts: &Options,
        x: &mut [f64],
        segment: &mut [f64],
    ) -> Vec<Result<Solution>> {
        let mut work = Work::new(U3);
        (0..x.len() / 3)
            .map(|k| {
                solve_one(
                    &mut work,
                    &points[k * m * 3..(k + 1) * m * 3],
                    weights.of(k, m),
                    &[],
                    Some(k),
                    opts,
                    &mut x[k * 3..(k + 1) * 3],
                    &mut segment[k * 6..(k + 1) * 6],
                )
            })
            .collect()
    }

    fn bits(r: &Result<Solution>) -> String {
        match r {
            Ok(s) => format!(
                "{:x} {:x} {} {} {} {:?}",
                s.fun.to_bits(),
                s.gap.to_bits(),
                s.nit,
                s.vertex,
                s.unique,
                s.status
            ),
            Err(e) => format!("{e:?}"),
        }
    }

    /// A batch of `sets` sets of `m` points of one kind (see the match below).
    fn batch(rng: &mut StdRng, kind: usize, sets: usize, m: usize) -> (Vec<f64>, Vec<f64>) {
        let scale = [1.0, 1e-3, 1e4, 1e-200, 1e200, 1.0][kind % 6];
        let mut pts: Vec<f64> = (0..sets * m * 3)
            .map(|_| scale * rng.random_range(-1.0..1.0))
            .collect();
        let mut w: Vec<f64> = (0..sets * m).map(|_| rng.random_range(0.01..1.0)).collect();
        for k in 0..sets {
            let p = &mut pts[k * m * 3..(k + 1) * m * 3];
            let q = &mut w[k * m..(k + 1) * m];
            match rng.random_range(0..13) {
                // A heavy point: optimal at a vertex.
                0 => q[rng.random_range(0..m)] = 10.0,
                // Collinear, or coplanar.
                1 => p
                    .chunks_mut(3)
                    .for_each(|r| (r[1], r[2]) = (2.0 * r[0], -r[0])),
                2 => p.chunks_mut(3).for_each(|r| r[2] = 0.5),
                // Coincident points, a point at the optimum's side.
                3 => {
                    let (a, b) = p.split_at_mut(3);
                    b[..3].copy_from_slice(a);
                }
                4 => q[0] = 0.0,
                5 => q[1] = f64::NAN,
                6 => p[4] = f64::INFINITY,
                7 => q[2] = -1.0,
                8 => p.iter_mut().for_each(|v| *v = 0.25),
                9 => q[0] = 1e-320,
                // Far from the origin: adding the centroid back costs the tolerance.
                10 => p.iter_mut().for_each(|v| *v += 1e9),
                _ => {}
            }
        }
        (pts, w)
    }

    #[test]
    fn lanes_give_each_set_the_one_set_bits() {
        let mut rng = StdRng::seed_from_u64(11);
        let tols = [1e-12, 1e-3, 1e-16, 1e-8];
        let (mut total, mut total_handed) = (0, 0);
        for case in 0..400 {
            let m = MIN_POINTS + case % (MAX_POINTS - MIN_POINTS + 1);
            let sets = if case % 5 == 0 { 300 } else { 1 + case % 17 };
            let (pts, w) = batch(&mut rng, case, sets, m);
            let opts = Options {
                tol: tols[case % 4],
                max_iter: [1000, 0, 1, 3, 1000][case % 5] as u32,
                closed_form: true,
            };
            let weights = match case % 3 {
                0 => Weights::PerSet(&w),
                1 => Weights::Equal,
                _ => Weights::Shared(&w[..m]),
            };
            let (mut x1, mut s1) = (vec![0.0; sets * 3], vec![0.0; sets * 6]);
            let (mut x2, mut s2) = (x1.clone(), s1.clone());
            let mut sols = vec![Solution::UNSET; sets];
            let (first_error, handed) =
                solve_block(&pts, weights, m, &opts, 0, &mut x1, &mut s1, &mut sols);
            total_handed += handed;
            total += sets;
            let one = one_at_a_time(&pts, weights, m, &opts, &mut x2, &mut s2);
            let first_bad = one.iter().position(|r| r.is_err());
            match (&first_error, first_bad) {
                (Err((k, e)), Some(b)) => {
                    assert_eq!((*k, format!("{e:?}")), (b, bits(&one[b])), "case {case}")
                }
                (Ok(()), None) => {}
                _ => panic!("case {case}: {first_error:?} against {first_bad:?}"),
            }
            for k in 0..sets {
                if one[k].is_ok() {
                    assert_eq!(bits(&Ok(sols[k])), bits(&one[k]), "case {case}, set {k}");
                    let b = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        b(&x1[k * 3..k * 3 + 3]),
                        b(&x2[k * 3..k * 3 + 3]),
                        "case {case}, set {k}"
                    );
                    assert_eq!(
                        b(&s1[k * 6..k * 6 + 6]),
                        b(&s2[k * 6..k * 6 + 6]),
                        "case {case}, set {k}"
                    );
                }
            }
        }
        eprintln!("{total_handed} of {total} sets handed over");
    }
}
