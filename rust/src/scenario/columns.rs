//! The statistics of several cost sets at once: a scenario's K values of `t_p` share its
//! permutation, so the K columns are summed and inverted together, [`LANES`] at a time in one
//! AVX2 register. Processors without AVX2 (checked at run time: wheels run on any x86-64) use
//! the scalar path.
//!
//! Every column does exactly what [`Stats::record`] does, in the same order (no fused
//! multiply-adds, masked lanes add 0.0): the results are bit-identical to the scalar path,
//! which stays the reference and the fallback (K = 1, paired costs, `SDFAST_KERNEL=scalar`).

use super::stats::{Stats, MIN_TP};

/// Columns per group: one 256-bit register of f64.
pub(super) const LANES: usize = 4;

/// Which statistics kernel an enumeration uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// One cost set at a time ([`Stats::record`]): the reference.
    Scalar,
    /// [`LANES`] cost sets at a time where there are several (fixed `t_0`).
    Columns,
}

impl Kernel {
    /// `SDFAST_KERNEL=scalar` selects the reference (for benchmarks and checks); otherwise
    /// the columns. Read on every run, so a process can compare both.
    pub fn from_env() -> Kernel {
        match std::env::var("SDFAST_KERNEL").as_deref() {
            Ok("scalar") => Kernel::Scalar,
            _ => Kernel::Columns,
        }
    }
}

/// Fixed-`t_0` statistics of K cost sets, padded to whole groups of [`LANES`] (padding
/// columns see `t_p = 0` and are dropped at the end).
pub(super) struct Columns {
    stats: Vec<Stats>,
    /// Per group, the fields of [`Group`] one after another, `LANES` values each.
    state: Vec<[f64; LANES]>,
    /// Histogram counts, `[column * (bins + 1) + bin]`: each column's bins, then a slot that
    /// takes the scenarios left out of the histogram (`t_p` below [`MIN_TP`]), so that every
    /// lane counts somewhere without a branch.
    hist: Vec<u64>,
    bins: usize,
    count: u64,
    /// One scenario's padded values, and a tail of zeros.
    vals: Vec<f64>,
    zeros: Vec<f64>,
}

/// The fields of a group's state, in order (see [`Stats`]); the count is kept as integer
/// bits. The pathological scenarios are those in the slot after the histogram.
const T0: usize = 0;
const BIN_B: usize = 1;
const TP_SUM: usize = 2;
const TP_SQ_SUM: usize = 3;
const TP_MIN: usize = 4;
const TP_MAX: usize = 5;
const TP_MIN_POS: usize = 6;
const INV_SUM: usize = 7;
const INV_SQ_SUM: usize = 8;
const FASTER: usize = 9;
const FIELDS: usize = 10;

impl Columns {
    /// Whether this processor runs the kernel.
    pub(super) fn available() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// From fresh statistics of fixed-`t_0` sets (all with the same histogram).
    pub(super) fn new(stats: Vec<Stats>) -> Self {
        let padded = Self::padded(stats.len());
        let bins = stats[0].hist.len();
        let mut state = vec![[0.0; LANES]; padded / LANES * FIELDS];
        for g in 0..padded / LANES {
            let field = |f: &dyn Fn(&Stats) -> f64, pad: f64| -> [f64; LANES] {
                std::array::from_fn(|j| stats.get(g * LANES + j).map_or(pad, f))
            };
            let count = |f: &dyn Fn(&Stats) -> u64| -> [f64; LANES] {
                std::array::from_fn(|j| f64::from_bits(stats.get(g * LANES + j).map_or(0, f)))
            };
            let fields = &mut state[g * FIELDS..(g + 1) * FIELDS];
            fields[T0] = field(&|s| s.t0, 0.0);
            fields[BIN_B] = field(&|s| s.bin_b(), 0.0);
            fields[TP_SUM] = field(&|s| s.tp_sum, 0.0);
            fields[TP_SQ_SUM] = field(&|s| s.tp_sq_sum, 0.0);
            fields[TP_MIN] = field(&|s| s.tp_min, f64::INFINITY);
            fields[TP_MAX] = field(&|s| s.tp_max, f64::NEG_INFINITY);
            fields[TP_MIN_POS] = field(&|s| s.tp_min_pos, f64::INFINITY);
            fields[INV_SUM] = field(&|s| s.inv_sum, 0.0);
            fields[INV_SQ_SUM] = field(&|s| s.inv_sq_sum, 0.0);
            fields[FASTER] = count(&|s| s.faster);
        }
        let mut hist = vec![0; padded * (bins + 1)];
        for (s, st) in stats.iter().enumerate() {
            hist[s * (bins + 1)..(s + 1) * (bins + 1) - 1].copy_from_slice(&st.hist);
            hist[(s + 1) * (bins + 1) - 1] = st.pathological;
        }
        Columns {
            count: stats[0].count,
            stats,
            state,
            hist,
            bins,
            vals: vec![0.0; padded],
            zeros: vec![0.0; padded],
        }
    }

    /// K rounded up to whole groups: the stride of values this kernel reads.
    pub(super) fn padded(k: usize) -> usize {
        k.div_ceil(LANES) * LANES
    }

    /// The statistics, one per cost set.
    pub(super) fn into_stats(self) -> Vec<Stats> {
        let mut stats = self.stats;
        for (s, st) in stats.iter_mut().enumerate() {
            let (g, j) = (s / LANES, s % LANES);
            let field = |f: usize| self.state[g * FIELDS + f][j];
            st.count = self.count;
            st.tp_sum = field(TP_SUM);
            st.tp_sq_sum = field(TP_SQ_SUM);
            st.tp_min = field(TP_MIN);
            st.tp_max = field(TP_MAX);
            st.tp_min_pos = field(TP_MIN_POS);
            st.inv_sum = field(INV_SUM);
            st.inv_sq_sum = field(INV_SQ_SUM);
            st.faster = field(FASTER).to_bits();
            let column = &self.hist[s * (self.bins + 1)..(s + 1) * (self.bins + 1)];
            st.hist.copy_from_slice(&column[..self.bins]);
            st.pathological = column[self.bins];
        }
        stats
    }

    /// One scenario: `t_p` per cost set (K values).
    pub(super) fn one(&mut self, tp: &[f64]) {
        let mut vals = std::mem::take(&mut self.vals);
        vals[..tp.len()].copy_from_slice(tp);
        let zeros = std::mem::take(&mut self.zeros);
        self.many_padded(&vals, &zeros);
        (self.vals, self.zeros) = (vals, zeros);
    }

    /// Scenarios sharing the prefix time `acc` (K values), with tails of
    /// [`Columns::padded`] values each (zeros past K): `acc + tail` per scenario.
    pub(super) fn many(&mut self, acc: &[f64], tails: &[f64]) {
        let mut vals = std::mem::take(&mut self.vals);
        vals[..acc.len()].copy_from_slice(acc);
        self.many_padded(&vals, tails);
        self.vals = vals;
    }

    fn many_padded(&mut self, acc: &[f64], tails: &[f64]) {
        let stride = acc.len();
        assert!(tails.len().is_multiple_of(stride) && self.state.len() == stride / LANES * FIELDS);
        self.count += (tails.len() / stride) as u64;
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: `new`'s caller checked `available()` (AVX2), and every group's loads stay
            // within `acc` and each tail (asserted above: whole groups).
            unsafe { avx2::run(self, acc, tails) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        unreachable!("the columns kernel needs AVX2");
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use std::arch::x86_64::*;

    /// Every scenario `acc + tail`, group by group: a group's state stays in registers over
    /// the tails (the order of each column's additions is the scenarios' order still).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run(c: &mut Columns, acc: &[f64], tails: &[f64]) {
        let stride = acc.len();
        let scenarios = tails.len() / stride;
        let (first, top, hi) = c.stats[0].hist_constants();
        let (bin_a, top, hi) = (
            _mm256_set1_pd(first),
            _mm256_set1_pd(top),
            _mm256_set1_pd(hi),
        );
        let (one, zero, min_tp) = (
            _mm256_set1_pd(1.0),
            _mm256_setzero_pd(),
            _mm256_set1_pd(MIN_TP),
        );
        let minus_one = _mm256_set1_pd(-1.0);
        let row = c.bins + 1;
        // Per lane: where its column's slots start, and the slot after its histogram.
        let (base, slot) = (
            _mm_setr_epi32(0, row as i32, 2 * row as i32, 3 * row as i32),
            _mm_set1_epi32(c.bins as i32),
        );
        for g in 0..stride / LANES {
            let st = &mut c.state[g * FIELDS..(g + 1) * FIELDS];
            let load = |f: usize| _mm256_loadu_pd(st[f].as_ptr());
            let (t0, bin_b) = (load(T0), load(BIN_B));
            let (mut sum, mut sq, mut lo, mut hi_tp) =
                (load(TP_SUM), load(TP_SQ_SUM), load(TP_MIN), load(TP_MAX));
            let (mut lo_pos, mut inv_sum, mut inv_sq) =
                (load(TP_MIN_POS), load(INV_SUM), load(INV_SQ_SUM));
            let mut faster = _mm256_castpd_si256(load(FASTER));
            let a = _mm256_loadu_pd(acc.as_ptr().add(g * LANES));
            let hist = &mut c.hist[g * LANES * row..(g + 1) * LANES * row];
            // Indices, not chunks_exact: its count is an integer division per group.
            for t in 0..scenarios {
                let tail = tails.as_ptr().add(t * stride + g * LANES);
                let tp = _mm256_add_pd(a, _mm256_loadu_pd(tail));
                sum = _mm256_add_pd(sum, tp);
                sq = _mm256_add_pd(sq, _mm256_mul_pd(tp, tp));
                // min_pd(a, b) is `a < b ? a : b`, as the scalar `if`.
                lo = _mm256_min_pd(tp, lo);
                hi_tp = _mm256_max_pd(tp, hi_tp);
                // Comparison masks are all ones (-1) where true: subtracting counts them.
                let fast = _mm256_castpd_si256(_mm256_cmp_pd::<_CMP_LT_OQ>(t0, tp));
                faster = _mm256_sub_epi64(faster, fast);
                let good = _mm256_cmp_pd::<_CMP_GE_OQ>(tp, min_tp);
                let inv = _mm256_and_pd(_mm256_div_pd(one, tp), good);
                inv_sum = _mm256_add_pd(inv_sum, inv);
                inv_sq = _mm256_add_pd(inv_sq, _mm256_mul_pd(inv, inv));
                lo_pos = _mm256_blendv_pd(lo_pos, _mm256_min_pd(tp, lo_pos), good);
                let pos = _mm256_sub_pd(bin_a, _mm256_mul_pd(bin_b, inv));
                let pos = _mm256_min_pd(_mm256_max_pd(pos, zero), top);
                let delta = _mm256_sub_pd(one, _mm256_mul_pd(t0, inv));
                let over = _mm256_cmp_pd::<_CMP_GT_OQ>(delta, hi);
                // The 64-bit masks as 32-bit lanes: -1 where true, 0 elsewhere.
                let narrow = |m: __m256d| _mm256_cvtpd_epi32(_mm256_and_pd(m, minus_one));
                let bin = _mm_sub_epi32(_mm256_cvttpd_epi32(pos), narrow(over));
                let bin = _mm_blendv_epi8(slot, bin, narrow(good));
                let mut at = [0i32; LANES];
                _mm_storeu_si128(at.as_mut_ptr().cast(), _mm_add_epi32(base, bin));
                for i in at {
                    // SAFETY: a bin is at most the histogram's last (pos clamped to `top`,
                    // plus one for the overflow) or the slot after it: within the group.
                    *hist.get_unchecked_mut(i as usize) += 1;
                }
            }
            let store = |v: __m256d| {
                let mut out = [0.0; LANES];
                _mm256_storeu_pd(out.as_mut_ptr(), v);
                out
            };
            st[TP_SUM] = store(sum);
            st[TP_SQ_SUM] = store(sq);
            st[TP_MIN] = store(lo);
            st[TP_MAX] = store(hi_tp);
            st[TP_MIN_POS] = store(lo_pos);
            st[INV_SUM] = store(inv_sum);
            st[INV_SQ_SUM] = store(inv_sq);
            st[FASTER] = store(_mm256_castsi256_pd(faster));
        }
    }
}
