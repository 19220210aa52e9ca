//! The statistics of several cost sets at once: a scenario's K values of `t_p` share its
//! permutation, so the K columns are summed and inverted together, [`LANES`] at a time in one
//! AVX2 register. Processors without AVX2 (checked at run time: wheels run on any x86-64) use
//! the scalar path.
//!
//! Every column does exactly what [`Stats::record`] does, in the same order (no fused
//! multiply-adds, masked lanes add 0.0): the results are bit-identical to the scalar path,
//! which stays the reference and the fallback (K = 1, paired costs, `SDFAST_KERNEL=scalar`).

use super::enumerate::TailRun;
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
/// columns see `t_p = 1` and are dropped at the end).
pub(super) struct Columns<'a> {
    stats: Vec<Stats>,
    levels: &'a Levels,
    /// Per group, the fields of [`Group`] one after another, `LANES` values each.
    state: Vec<[f64; LANES]>,
    /// Histogram counts, `[column * (bins + 1) + bin]`: each column's bins, then a slot that
    /// takes the scenarios left out of the histogram (`t_p` below [`MIN_TP`]), so that every
    /// lane counts somewhere without a branch.
    hist: Vec<u64>,
    bins: usize,
    count: u64,
    /// A run's slots, per scenario and lane (see `avx2::binned`).
    slots: Vec<[i32; LANES]>,
    /// One scenario's padded values (ones past K), and a run of one tail of zeros.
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

/// Where each column's bins start in `t_p`, found once per run. A regular scenario's bin
/// never falls as its `t_p` grows, so "the bin is at least `b`" is exactly "`t_p` is at least
/// where `b` starts": comparisons replace arithmetic.
pub(super) struct Levels {
    /// Per column (whole groups), the least `t_p` whose Delta is beyond the histogram.
    over: Vec<f64>,
    /// `starts[column * row + b]`: the least `t_p` whose bin is at least `b` (infinity past
    /// the histogram); empty for histograms of more than [`MAX_LEVEL_BINS`] slots and for
    /// small runs.
    starts: Vec<f64>,
    row: usize,
}

/// The most bins (beyond its first) a group's run may span for counting by comparisons.
const MAX_SPAN: usize = 3;

/// Histograms of at most this many slots get bin starts (a bisection per bin and set).
const MAX_LEVEL_BINS: usize = 1024;

/// The most scenarios in a run (the orderings of five commands).
const MAX_RUN: usize = 120;

impl Levels {
    /// From fresh fixed-`t_0` statistics (all with the same histogram), for a run of
    /// `scenarios`: the bins' starts only for runs of at least 2^16 scenarios per bin, whose
    /// work dwarfs the bisections (64 steps per bin and set, each about as dear as ten
    /// scenarios of a set).
    pub(super) fn new(stats: &[Stats], scenarios: u128) -> Levels {
        let padded = Columns::padded(stats.len());
        let mut over = vec![f64::INFINITY; padded];
        for (o, st) in over.iter_mut().zip(stats) {
            *o = st.over_start();
        }
        let bins = stats[0].hist.len();
        let row = bins + MAX_SPAN;
        if bins > MAX_LEVEL_BINS || scenarios < (bins as u128) << 16 {
            return Levels {
                over,
                starts: vec![],
                row,
            };
        }
        let mut starts = vec![f64::INFINITY; padded * row];
        for (st, levels) in stats.iter().zip(starts.chunks_exact_mut(row)) {
            let mut from = MIN_TP;
            for (b, level) in levels[..bins].iter_mut().enumerate() {
                from = st.bin_start(b, from);
                if from == f64::INFINITY {
                    break;
                }
                *level = from;
            }
        }
        Levels { over, starts, row }
    }
}

impl<'a> Columns<'a> {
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

    /// From fresh statistics of fixed-`t_0` sets (all with the same histogram) and their
    /// levels (the run's, see [`Levels::new`]).
    pub(super) fn new(stats: Vec<Stats>, levels: &'a Levels) -> Self {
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
            levels,
            state,
            hist,
            bins,
            // Padding columns see t_p = 1: an ordinary scenario, so that a group's shortcuts
            // (see `avx2::run`) need no mask.
            slots: vec![[0; LANES]; MAX_RUN],
            vals: vec![1.0; padded],
            zeros: vec![0.0; 2 * padded],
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
        let padded = vals.len();
        let run = TailRun {
            vals: &zeros[..padded],
            ends: &zeros,
        };
        self.many_padded(&vals, run);
        (self.vals, self.zeros) = (vals, zeros);
    }

    /// Scenarios sharing the prefix time `acc` (K values), with tails of
    /// [`Columns::padded`] values each (zeros past K): `acc + tail` per scenario.
    pub(super) fn many(&mut self, acc: &[f64], run: TailRun<'_>) {
        let mut vals = std::mem::take(&mut self.vals);
        vals[..acc.len()].copy_from_slice(acc);
        self.many_padded(&vals, run);
        self.vals = vals;
    }

    fn many_padded(&mut self, acc: &[f64], run: TailRun<'_>) {
        let stride = acc.len();
        assert!(
            run.vals.len().is_multiple_of(stride)
                && run.ends.len() == 2 * stride
                && self.state.len() == stride / LANES * FIELDS
        );
        self.count += (run.vals.len() / stride) as u64;
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: `new`'s caller checked `available()` (AVX2), and every group's loads stay
            // within `acc`, the ends and each tail (asserted above: whole groups).
            unsafe { avx2::run(self, acc, run) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        unreachable!("the columns kernel needs AVX2");
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use std::arch::x86_64::*;

    /// The constants of every group.
    struct Consts {
        bin_a: __m256d,
        top: __m256d,
        hi: __m256d,
        one: __m256d,
        zero: __m256d,
        min_tp: __m256d,
        minus_one: __m256d,
        /// Per lane: where its column's slots start (as integers and as floats), and the
        /// slot after its histogram.
        base: __m128i,
        base_f: __m256d,
        slot: __m128i,
        /// Slots per column (its histogram and the pathological slot).
        row: usize,
    }

    /// A group's running state (the fields of `Columns::state`).
    struct State {
        t0: __m256d,
        bin_b: __m256d,
        sums: Sums,
        lo: __m256d,
        hi: __m256d,
        lo_pos: __m256d,
    }

    /// What every scenario adds, regular or not.
    #[derive(Clone, Copy)]
    struct Sums {
        sum: __m256d,
        sq: __m256d,
        inv_sum: __m256d,
        inv_sq: __m256d,
        faster: __m256i,
    }

    impl Sums {
        /// One regular scenario's sums; its inverse. `F`: compared with `t_0` (else the
        /// run's count is added after it).
        #[inline(always)]
        fn add<const F: bool>(&mut self, k: &Consts, t0: __m256d, tp: __m256d) -> __m256d {
            // SAFETY: the callers run with AVX2 (`run` is its only way in).
            unsafe {
                self.sum = _mm256_add_pd(self.sum, tp);
                self.sq = _mm256_add_pd(self.sq, _mm256_mul_pd(tp, tp));
                if F {
                    // Comparison masks are all ones (-1) where true: subtracting counts them.
                    let fast = _mm256_castpd_si256(_mm256_cmp_pd::<_CMP_LT_OQ>(t0, tp));
                    self.faster = _mm256_sub_epi64(self.faster, fast);
                }
                let inv = _mm256_div_pd(k.one, tp);
                self.inv_sum = _mm256_add_pd(self.inv_sum, inv);
                self.inv_sq = _mm256_add_pd(self.inv_sq, _mm256_mul_pd(inv, inv));
                inv
            }
        }
    }

    /// A group's run: the prefix time, the tails, and per lane the bin of its least `t_p`
    /// and how many bins its greatest lies beyond it.
    struct Lanes {
        a: __m256d,
        tails: *const f64,
        stride: usize,
        scenarios: usize,
        low: [i32; LANES],
        span: [i32; LANES],
        group: usize,
    }

    impl Lanes {
        /// Scenario `t`'s `t_p`.
        #[inline(always)]
        fn tp(&self, t: usize) -> __m256d {
            // SAFETY: AVX2 (as above); `t` is below `scenarios`, whose tails are in the run.
            unsafe { _mm256_add_pd(self.a, _mm256_loadu_pd(self.tails.add(t * self.stride))) }
        }
    }

    /// Every scenario `acc + tail`, group by group: a group's state stays in registers over
    /// the tails (the order of each column's additions is the scenarios' order still).
    ///
    /// A run's least and greatest `t_p` per column are `acc` plus its ends (addition rounds
    /// monotonically), and a regular scenario's bin never falls as `t_p` grows. So when a
    /// group's least `t_p` is regular in every lane, the run's extremes are known before it
    /// and no scenario needs a mask; its bins lie between those of its extremes, and when
    /// they span at most [`MAX_SPAN`] more, comparisons with the bins' starts ([`Levels`])
    /// count them. Otherwise every scenario does it all.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn run(c: &mut Columns, acc: &[f64], run: TailRun<'_>) {
        let stride = acc.len();
        let scenarios = run.vals.len() / stride;
        let (first, top, hi) = c.stats[0].hist_constants();
        let row = c.bins + 1;
        let k = Consts {
            bin_a: _mm256_set1_pd(first),
            top: _mm256_set1_pd(top),
            hi: _mm256_set1_pd(hi),
            one: _mm256_set1_pd(1.0),
            zero: _mm256_setzero_pd(),
            min_tp: _mm256_set1_pd(MIN_TP),
            minus_one: _mm256_set1_pd(-1.0),
            base: _mm_setr_epi32(0, row as i32, 2 * row as i32, 3 * row as i32),
            base_f: _mm256_cvtepi32_pd(_mm_setr_epi32(
                0,
                row as i32,
                2 * row as i32,
                3 * row as i32,
            )),
            slot: _mm_set1_epi32(c.bins as i32),
            row,
        };
        let levels = c.levels;
        for g in 0..stride / LANES {
            let st = &mut c.state[g * FIELDS..(g + 1) * FIELDS];
            let load = |f: usize| _mm256_loadu_pd(st[f].as_ptr());
            let mut s = State {
                t0: load(T0),
                bin_b: load(BIN_B),
                sums: Sums {
                    sum: load(TP_SUM),
                    sq: load(TP_SQ_SUM),
                    inv_sum: load(INV_SUM),
                    inv_sq: load(INV_SQ_SUM),
                    faster: _mm256_castpd_si256(load(FASTER)),
                },
                lo: load(TP_MIN),
                hi: load(TP_MAX),
                lo_pos: load(TP_MIN_POS),
            };
            let a = _mm256_loadu_pd(acc.as_ptr().add(g * LANES));
            let hist = &mut c.hist[g * LANES * row..(g + 1) * LANES * row];
            let at = &mut c.slots[..];
            let ends = run.ends.as_ptr().add(g * LANES);
            let least = _mm256_add_pd(a, _mm256_loadu_pd(ends));
            let most = _mm256_add_pd(a, _mm256_loadu_pd(ends.add(stride)));
            let regular = _mm256_cmp_pd::<_CMP_GE_OQ>(least, k.min_tp);
            let (mut low, mut span) = ([0i32; LANES], [0i32; LANES]);
            let low_bin = bin(&k, &s, least, regular);
            _mm_storeu_si128(low.as_mut_ptr().cast(), low_bin);
            let spans = _mm_sub_epi32(bin(&k, &s, most, regular), low_bin);
            _mm_storeu_si128(span.as_mut_ptr().cast(), spans);
            let run = Lanes {
                a,
                tails: run.vals.as_ptr().add(g * LANES),
                stride,
                scenarios,
                low,
                span,
                group: g,
            };
            if _mm256_movemask_pd(regular) != 0xF || scenarios > MAX_RUN {
                every(&k, &mut s, &run, hist);
            } else {
                // t_0 < t_p holds in all of a lane's run or in none of it (t_p only grows
                // from its least to its most) in most runs: then it is counted once.
                let fast_least = _mm256_cmp_pd::<_CMP_LT_OQ>(s.t0, least);
                let fast_most = _mm256_cmp_pd::<_CMP_LT_OQ>(s.t0, most);
                if _mm256_movemask_pd(fast_least) == _mm256_movemask_pd(fast_most) {
                    in_regular_run::<false>(&k, &mut s, &run, hist, at, levels, most);
                    let n = _mm256_set1_epi64x(scenarios as i64);
                    let fast = _mm256_and_si256(_mm256_castpd_si256(fast_least), n);
                    s.sums.faster = _mm256_add_epi64(s.sums.faster, fast);
                } else {
                    in_regular_run::<true>(&k, &mut s, &run, hist, at, levels, most);
                }
                s.lo = _mm256_min_pd(least, s.lo);
                s.hi = _mm256_max_pd(most, s.hi);
                s.lo_pos = _mm256_min_pd(least, s.lo_pos);
            }
            let store = |v: __m256d| {
                let mut out = [0.0; LANES];
                _mm256_storeu_pd(out.as_mut_ptr(), v);
                out
            };
            st[TP_SUM] = store(s.sums.sum);
            st[TP_SQ_SUM] = store(s.sums.sq);
            st[TP_MIN] = store(s.lo);
            st[TP_MAX] = store(s.hi);
            st[TP_MIN_POS] = store(s.lo_pos);
            st[INV_SUM] = store(s.sums.inv_sum);
            st[INV_SQ_SUM] = store(s.sums.inv_sq);
            st[FASTER] = store(_mm256_castsi256_pd(s.sums.faster));
        }
    }

    /// A run whose least `t_p` is regular in every lane (`most`: its greatest): counted when
    /// its bins span few, else binned with the clamps it needs. `F`: whether each scenario is
    /// compared with `t_0`.
    #[target_feature(enable = "avx2")]
    #[inline]
    #[allow(clippy::too_many_arguments)]
    unsafe fn in_regular_run<const F: bool>(
        k: &Consts,
        s: &mut State,
        run: &Lanes,
        hist: &mut [u64],
        at: &mut [[i32; LANES]],
        levels: &Levels,
        most: __m256d,
    ) {
        let (low, span) = (run.low, run.span);
        let starts = (!levels.starts.is_empty()).then_some(levels);
        match (span.into_iter().max().unwrap_or(0), starts) {
            (0, _) => counted::<0, F>(k, s, run, hist, levels),
            (1, Some(l)) => counted::<1, F>(k, s, run, hist, l),
            (2, Some(l)) => counted::<2, F>(k, s, run, hist, l),
            (3, Some(l)) => counted::<3, F>(k, s, run, hist, l),
            _ => {
                // The run's lowest and highest slots tell which clamps it needs
                // (positions only grow with t_p). A bin past 0 from the overflow
                // alone says nothing of the position, so any overflow needs both.
                let over = _mm256_loadu_pd(levels.over.as_ptr().add(run.group * LANES));
                let overflows = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(most, over));
                let top = k.row as i32 - 3;
                let low_edge = low.contains(&0) || overflows != 0;
                let high_edge = (0..LANES).any(|j| low[j] + span[j] >= top) || overflows != 0;
                match (low_edge, high_edge) {
                    (false, false) => binned::<false, false, F>(k, s, run, hist, at, levels),
                    (true, false) => binned::<true, false, F>(k, s, run, hist, at, levels),
                    (false, true) => binned::<false, true, F>(k, s, run, hist, at, levels),
                    (true, true) => binned::<true, true, F>(k, s, run, hist, at, levels),
                }
            }
        }
    }

    /// A run of regular scenarios whose bins span at most `S` beyond each lane's lowest:
    /// per scenario the sums and `S` comparisons with the starts of the next bins; the
    /// histogram after the run.
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    unsafe fn counted<const S: usize, const F: bool>(
        k: &Consts,
        s: &mut State,
        run: &Lanes,
        hist: &mut [u64],
        levels: &Levels,
    ) {
        let start = |j: usize| {
            let at = |lane: usize| {
                let column = run.group * LANES + lane;
                levels.starts[column * levels.row + (run.low[lane] as usize + 1 + j)]
            };
            _mm256_setr_pd(at(0), at(1), at(2), at(3))
        };
        let starts: [__m256d; S] = std::array::from_fn(start);
        let mut above = [_mm256_setzero_si256(); S];
        let mut sums = s.sums;
        for t in 0..run.scenarios {
            let tp = run.tp(t);
            sums.add::<F>(k, s.t0, tp);
            for j in 0..S {
                let up = _mm256_castpd_si256(_mm256_cmp_pd::<_CMP_GE_OQ>(tp, starts[j]));
                above[j] = _mm256_sub_epi64(above[j], up);
            }
        }
        s.sums = sums;
        // beyond[j]: the scenarios whose bin is past low + j.
        let mut beyond = [[0u64; LANES]; S];
        for (b, v) in beyond.iter_mut().zip(above) {
            _mm256_storeu_si256(b.as_mut_ptr().cast(), v);
        }
        for (lane, (&low, &span)) in run.low.iter().zip(&run.span).enumerate() {
            let at = lane * k.row + low as usize;
            let count = |j: usize| match j {
                0 => run.scenarios as u64,
                _ if j <= S => beyond[j - 1][lane],
                _ => 0,
            };
            // Only the bins up to the lane's greatest are touched (the rest count none).
            for j in 0..=span as usize {
                hist[at + j] += count(j) - count(j + 1);
            }
        }
    }

    /// A run of regular scenarios over many bins: each one's bin from its inverse (the
    /// overflow by a comparison with where it starts), written down, and counted after.
    /// `LOW`: some lane's run reaches the underflow bin, so positions are clamped at 0;
    /// `HIGH`: some lane's run reaches the last bin or beyond, so positions are clamped at the
    /// top and the overflow is added. Without them (bins grow with `t_p`: a run's bins lie
    /// between those of its ends) the clamps change nothing and are left out.
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    unsafe fn binned<const LOW: bool, const HIGH: bool, const F: bool>(
        k: &Consts,
        s: &mut State,
        run: &Lanes,
        hist: &mut [u64],
        at: &mut [[i32; LANES]],
        levels: &Levels,
    ) {
        let over = _mm256_loadu_pd(levels.over.as_ptr().add(run.group * LANES));
        let mut sums = s.sums;
        for (t, slots) in at.iter_mut().enumerate().take(run.scenarios) {
            let tp = run.tp(t);
            let inv = sums.add::<F>(k, s.t0, tp);
            // As `Stats::bin_of`: the clamped position truncated, plus one past the top.
            let mut pos = _mm256_sub_pd(k.bin_a, _mm256_mul_pd(s.bin_b, inv));
            if LOW {
                pos = _mm256_max_pd(pos, k.zero);
            }
            let slot = if HIGH {
                let pos = _mm256_min_pd(pos, k.top);
                let pos = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(pos);
                let up = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(tp, over), k.one);
                _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_add_pd(pos, up), k.base_f))
            } else {
                _mm_add_epi32(_mm256_cvttpd_epi32(pos), k.base)
            };
            _mm_storeu_si128(slots.as_mut_ptr().cast(), slot);
        }
        s.sums = sums;
        // A lane whose run stays in one bin (a padding column, t_0 = 0, a narrow spread) adds
        // once: one increment per scenario to the same count would be a chain through memory.
        let mut spread = [true; LANES];
        for (lane, &span) in run.span.iter().enumerate() {
            if span == 0 {
                hist[lane * k.row + run.low[lane] as usize] += run.scenarios as u64;
                spread[lane] = false;
            }
        }
        for slots in &at[..run.scenarios] {
            for (&i, &spread) in slots.iter().zip(&spread) {
                if spread {
                    // SAFETY: a bin is at most the histogram's last plus one for the overflow:
                    // within the group.
                    *hist.get_unchecked_mut(i as u32 as usize) += 1;
                }
            }
        }
    }

    /// Everything per scenario, masks included: [`Stats::record`] in each lane.
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    unsafe fn every(k: &Consts, s: &mut State, run: &Lanes, hist: &mut [u64]) {
        let mut m = s.sums;
        for t in 0..run.scenarios {
            let tp = run.tp(t);
            m.sum = _mm256_add_pd(m.sum, tp);
            m.sq = _mm256_add_pd(m.sq, _mm256_mul_pd(tp, tp));
            // min_pd(a, b) is `a < b ? a : b`, as the scalar `if`.
            s.lo = _mm256_min_pd(tp, s.lo);
            s.hi = _mm256_max_pd(tp, s.hi);
            let fast = _mm256_castpd_si256(_mm256_cmp_pd::<_CMP_LT_OQ>(s.t0, tp));
            m.faster = _mm256_sub_epi64(m.faster, fast);
            let good = _mm256_cmp_pd::<_CMP_GE_OQ>(tp, k.min_tp);
            let inv = _mm256_and_pd(_mm256_div_pd(k.one, tp), good);
            m.inv_sum = _mm256_add_pd(m.inv_sum, inv);
            m.inv_sq = _mm256_add_pd(m.inv_sq, _mm256_mul_pd(inv, inv));
            s.lo_pos = _mm256_blendv_pd(s.lo_pos, _mm256_min_pd(tp, s.lo_pos), good);
            let slot = _mm_add_epi32(k.base, bin(k, s, tp, good));
            let mut at = [0i32; LANES];
            _mm_storeu_si128(at.as_mut_ptr().cast(), slot);
            for i in at {
                // SAFETY: a bin is at most the histogram's last (pos clamped to `top`, plus
                // one for the overflow) or the slot after it: within the group.
                *hist.get_unchecked_mut(i as usize) += 1;
            }
        }
        s.sums = m;
    }

    /// Each lane's histogram slot for `t_p` (the slot after the histogram where not
    /// `regular`), as [`Stats::record`] computes it.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn bin(k: &Consts, s: &State, tp: __m256d, regular: __m256d) -> __m128i {
        let inv = _mm256_and_pd(_mm256_div_pd(k.one, tp), regular);
        let pos = _mm256_sub_pd(k.bin_a, _mm256_mul_pd(s.bin_b, inv));
        let pos = _mm256_min_pd(_mm256_max_pd(pos, k.zero), k.top);
        let delta = _mm256_sub_pd(k.one, _mm256_mul_pd(s.t0, inv));
        let over = _mm256_cmp_pd::<_CMP_GT_OQ>(delta, k.hi);
        // The 64-bit masks as 32-bit lanes: -1 where true, 0 elsewhere.
        let narrow = |m: __m256d| _mm256_cvtpd_epi32(_mm256_and_pd(m, k.minus_one));
        let bin = _mm_sub_epi32(_mm256_cvttpd_epi32(pos), narrow(over));
        _mm_blendv_epi8(k.slot, bin, narrow(regular))
    }
}
