//! Four f64 lanes in a 256-bit register (AVX2) for the lanes kernel ([`super::lanes`]), and
//! vectors of D of them. Every operation is always inlined into the kernel's AVX2 entry point,
//! the only place they run (its caller checks the processor); each lane computes what the
//! one-set path computes for one number, to the bit.

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

pub(super) const LANES: usize = 4;

/// `[f(0), .., f(LANES - 1)]`, always inlined (so it is compiled for its caller's registers).
#[inline(always)]
pub(super) fn each<T>(mut f: impl FnMut(usize) -> T) -> [T; LANES] {
    [f(0), f(1), f(2), f(3)]
}

/// `[f(0), .., f(D - 1)]`, always inlined (`std::array::from_fn` may not be, and lane
/// operations outside the AVX2 entry point would be calls).
#[inline(always)]
pub(super) fn each_of<const D: usize, T: Copy>(fill: T, mut f: impl FnMut(usize) -> T) -> [T; D] {
    let mut out = [fill; D];
    for (c, v) in out.iter_mut().enumerate() {
        *v = f(c);
    }
    out
}

/// One value per lane: a 256-bit register. Every function here is always inlined into
/// [`run_avx2`], compiled for AVX2, the only place they run (the caller checks the processor).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct V(__m256d);

/// `new` where `m` holds, else `old`, as an instruction the compiler cannot turn into a
/// masked store (which AMD processors take about ten cycles for: refills spent most of their
/// time there).
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn blend(old: V, new: V, m: Mask) -> V {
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
pub(super) fn take_lane(to: &mut V, from: V, k: usize, into: Mask) {
    // SAFETY: reached only from `run_avx2` (AVX2).
    *to = unsafe { blend(*to, from.broadcast(k), into) };
}

/// One test per lane: all ones where it holds.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(super) struct Mask(__m256d);

// SAFETY (every `unsafe` block of V and Mask): AVX2 intrinsics on registers, reached only
// from `run_avx2`, which runs only where the processor has AVX2.
impl V {
    #[inline(always)]
    pub(super) fn splat(v: f64) -> V {
        V(unsafe { _mm256_set1_pd(v) })
    }
    /// Lane l is `v[l]`.
    #[inline(always)]
    pub(super) fn new(v: [f64; LANES]) -> V {
        V(unsafe { _mm256_set_pd(v[3], v[2], v[1], v[0]) })
    }
    #[inline(always)]
    pub(super) fn at(self, l: usize) -> f64 {
        let v: [f64; LANES] = unsafe { std::mem::transmute(self.0) };
        v[l]
    }
    #[inline(always)]
    pub(super) fn sqrt(self) -> V {
        V(unsafe { _mm256_sqrt_pd(self.0) })
    }
    /// `f64::max` in each lane, as the compiler lowers it for one number:
    /// `isnan(a) ? b : (b > a ? b : a)` (so the same bits, signed zeros included).
    #[inline(always)]
    pub(super) fn max(self, o: V) -> V {
        self.unless_nan(o, self.running_max(o))
    }
    /// `f64::min` in each lane, as [`V::max`].
    #[inline(always)]
    pub(super) fn min(self, o: V) -> V {
        self.unless_nan(o, self.running_min(o))
    }
    /// [`V::max`] where `self` is not NaN (a running maximum started from a number): the
    /// instruction alone, `o > self ? o : self`, which keeps `self` for a NaN `o` as
    /// `f64::max` does.
    #[inline(always)]
    pub(super) fn running_max(self, o: V) -> V {
        V(unsafe { _mm256_max_pd(o.0, self.0) })
    }
    /// [`V::min`] where `self` is not NaN, as [`V::running_max`]: `o < self ? o : self`.
    #[inline(always)]
    pub(super) fn running_min(self, o: V) -> V {
        V(unsafe { _mm256_min_pd(o.0, self.0) })
    }
    /// `o` where `self` is NaN, else `picked`.
    #[inline(always)]
    pub(super) fn unless_nan(self, o: V, picked: V) -> V {
        o.or(
            Mask(unsafe { _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0) }),
            picked,
        )
    }
    #[inline(always)]
    pub(super) fn abs(self) -> V {
        V(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    pub(super) fn le(self, o: V) -> Mask {
        Mask(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    pub(super) fn lt(self, o: V) -> Mask {
        Mask(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }
    /// Finite and > 0.
    #[inline(always)]
    pub(super) fn finite_positive(self) -> Mask {
        V::splat(0.0).lt(self).and(self.finite())
    }
    #[inline(always)]
    pub(super) fn finite(self) -> Mask {
        self.abs().le(V::splat(f64::MAX))
    }
    /// `self` where `m` holds, else `o`.
    #[inline(always)]
    pub(super) fn or(self, m: Mask, o: V) -> V {
        V(unsafe { _mm256_blendv_pd(o.0, self.0, m.0) })
    }
    /// Every lane holds lane `k` of `self`.
    #[inline(always)]
    pub(super) fn broadcast(self, k: usize) -> V {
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
    pub(super) fn from_bits(bits: u32) -> Mask {
        let m = &MASKS[bits as usize & ((1 << LANES) - 1)];
        Mask(unsafe { _mm256_castsi256_pd(_mm256_loadu_si256(m.as_ptr().cast())) })
    }
    /// Lane `l` alone.
    #[inline(always)]
    pub(super) fn lane(l: usize) -> Mask {
        Mask::from_bits(1 << l)
    }
    #[inline(always)]
    pub(super) fn bits(self) -> u32 {
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }
    #[inline(always)]
    pub(super) fn has(self, l: usize) -> bool {
        self.bits() >> l & 1 == 1
    }
    #[inline(always)]
    pub(super) fn and(self, o: Mask) -> Mask {
        Mask(unsafe { _mm256_and_pd(self.0, o.0) })
    }
    #[inline(always)]
    pub(super) fn either(self, o: Mask) -> Mask {
        Mask(unsafe { _mm256_or_pd(self.0, o.0) })
    }
    #[inline(always)]
    pub(super) fn not(self) -> Mask {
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

/// A point per lane: D lane-wide coordinates.
pub(super) type P<const D: usize> = [V; D];

#[inline(always)]
pub(super) fn sub<const D: usize>(a: &P<D>, b: &P<D>) -> P<D> {
    each_of(a[0], |c| a[c] - b[c])
}

/// nalgebra's dot product of small vectors: `a0 b0 + a1 b1 (+ a2 b2)`, left to right.
#[inline(always)]
pub(super) fn dot<const D: usize>(a: &P<D>, b: &P<D>) -> V {
    let mut s = a[0] * b[0];
    for c in 1..D {
        s = s + a[c] * b[c];
    }
    s
}

/// nalgebra's norm of a small vector (its squared norm is `0 + dot`, the same bits).
#[inline(always)]
pub(super) fn norm<const D: usize>(a: &P<D>) -> V {
    dot(a, a).sqrt()
}

/// `a` where `m` holds, else `b`.
#[inline(always)]
pub(super) fn select<const D: usize>(a: &P<D>, m: Mask, b: &P<D>) -> P<D> {
    each_of(a[0], |c| a[c].or(m, b[c]))
}

/// One set's point, as [`dot`] computes it for a lane.
#[inline(always)]
pub(super) fn dot1<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = a[0] * b[0];
    for c in 1..D {
        s += a[c] * b[c];
    }
    s
}
