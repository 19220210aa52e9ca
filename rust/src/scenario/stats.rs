//! Streaming statistics of the scenarios of one cost set, and their histogram.

use crate::error::{fail, Result};

/// Below this `t_p` counts as 0 (pathological): `1/t_p` of a subnormal overflows.
pub(super) const MIN_TP: f64 = f64::MIN_POSITIVE;

/// Histogram of `Delta_time` on `[lo, hi)` with `bins` equal bins plus an underflow and an
/// overflow bin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistSpec {
    pub lo: f64,
    pub hi: f64,
    pub bins: usize,
}

impl From<(f64, f64, usize)> for HistSpec {
    fn from((lo, hi, bins): (f64, f64, usize)) -> Self {
        HistSpec { lo, hi, bins }
    }
}

/// Widen `[lo, hi]` to hold `v`. Plain comparisons (costs are never NaN): new extremes are
/// rare, so these branches are cheap, cheaper here than `f64::min`'s dependency chain.
#[inline(always)]
fn widen(lo: &mut f64, hi: &mut f64, v: f64) {
    if v < *lo {
        *lo = v;
    }
    if v > *hi {
        *hi = v;
    }
}

/// Streaming statistics of one cost set over scenarios. With `t_0` fixed, per scenario only
/// sums of `t_p` and of `1/t_p` are kept (and the histogram): `Delta = 1 - t_0/t_p` gives the
/// Delta statistics from them, and Delta grows with `t_p`, so its extremes come from those of
/// `t_p`. With `t_0` varying (paired costs), `t_0` and Delta get sums and extremes of their own.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    /// Approach 2's time when fixed; 0 when it varies (see `t0_sum`).
    pub t0: f64,
    pub varying: bool,
    pub t0_sum: f64,
    pub t0_min: f64,
    pub t0_max: f64,
    d_sum: f64,
    d_sq_sum: f64,
    d_min: f64,
    d_max: f64,
    pub count: u64,
    /// Scenarios with `t_p = 0`: no command moves the UAV; left out of the Delta statistics.
    pub pathological: u64,
    pub tp_sum: f64,
    pub tp_sq_sum: f64,
    pub tp_min: f64,
    pub tp_max: f64,
    /// Smallest positive `t_p`.
    pub tp_min_pos: f64,
    pub inv_sum: f64,
    pub inv_sq_sum: f64,
    /// Scenarios where Approach 2 is faster (`t_0 < t_p`).
    pub faster: u64,
    /// Histogram of Delta: `[underflow, bins..., overflow]`.
    pub hist: Vec<u64>,
    bin_a: f64,
    bin_b: f64,
    bin_scale: f64,
    hist_top: f64,
    hist_hi: f64,
}

impl Stats {
    pub fn new(t0: f64, h: &HistSpec) -> Self {
        let bin_scale = h.bins as f64 / (h.hi - h.lo);
        Stats {
            t0,
            varying: false,
            t0_sum: 0.0,
            t0_min: t0,
            t0_max: t0,
            d_sum: 0.0,
            d_sq_sum: 0.0,
            d_min: f64::INFINITY,
            d_max: f64::NEG_INFINITY,
            count: 0,
            pathological: 0,
            tp_sum: 0.0,
            tp_sq_sum: 0.0,
            tp_min: f64::INFINITY,
            tp_max: f64::NEG_INFINITY,
            tp_min_pos: f64::INFINITY,
            inv_sum: 0.0,
            inv_sq_sum: 0.0,
            faster: 0,
            hist: vec![0; h.bins + 2],
            bin_a: 1.0 + (1.0 - h.lo) * bin_scale,
            bin_b: t0 * bin_scale,
            bin_scale,
            hist_top: h.bins as f64,
            hist_hi: h.hi,
        }
    }

    /// The histogram's constants shared by every set with the same histogram: the bin
    /// offset, the last bin and the upper edge.
    pub(super) fn hist_constants(&self) -> (f64, f64, f64) {
        (self.bin_a, self.hist_top, self.hist_hi)
    }

    /// `t_0` times the bin scale.
    pub(super) fn bin_b(&self) -> f64 {
        self.bin_b
    }

    /// Statistics for scenarios whose `t_0` varies (paired costs).
    pub fn new_paired(h: &HistSpec) -> Self {
        Stats {
            varying: true,
            t0_min: f64::INFINITY,
            t0_max: f64::NEG_INFINITY,
            ..Stats::new(0.0, h)
        }
    }

    /// The sums and extremes of `t_p`.
    #[inline(always)]
    fn add_tp(&mut self, tp: f64) {
        self.tp_sum += tp;
        self.tp_sq_sum += tp * tp;
        widen(&mut self.tp_min, &mut self.tp_max, tp);
    }

    /// One scenario with its own `t_0`.
    #[inline(always)]
    pub(super) fn record_pair(&mut self, tp: f64, t0: f64) {
        self.count += 1;
        self.add_tp(tp);
        self.t0_sum += t0;
        widen(&mut self.t0_min, &mut self.t0_max, t0);
        self.faster += (t0 < tp) as u64;
        if tp >= MIN_TP {
            let inv = 1.0 / tp;
            let d = 1.0 - t0 * inv;
            if tp < self.tp_min_pos {
                self.tp_min_pos = tp;
            }
            self.d_sum += d;
            self.d_sq_sum += d * d;
            widen(&mut self.d_min, &mut self.d_max, d);
            let pos = (self.bin_a - self.bin_scale * t0 * inv)
                .max(0.0)
                .min(self.hist_top);
            let over = (d > self.hist_hi) as usize;
            self.hist[pos as i64 as usize + over] += 1;
        } else {
            self.pathological += 1;
        }
    }

    #[inline(always)]
    pub(super) fn record(&mut self, tp: f64) {
        self.count += 1;
        self.record_uncounted(tp);
    }

    /// `record` without the count, for runs whose length is added at once.
    #[inline(always)]
    pub(super) fn record_uncounted(&mut self, tp: f64) {
        self.add_tp(tp);
        self.faster += (self.t0 < tp) as u64;
        if tp >= MIN_TP {
            let inv = 1.0 / tp;
            self.inv_sum += inv;
            self.inv_sq_sum += inv * inv;
            if tp < self.tp_min_pos {
                self.tp_min_pos = tp;
            }
            let bin = self.bin_of(inv);
            self.hist[bin] += 1;
        } else {
            self.pathological += 1;
        }
    }

    /// The histogram bin of a regular scenario (`t_p >= MIN_TP`) from `inv = 1/t_p` (fixed
    /// `t_0`): 1 + (Delta - lo) * scale with Delta = 1 - t_0/t_p, clamped, no branches. Bin 0
    /// is the underflow (Delta < lo), the last bin is closed (Delta = hi counts in it, as in
    /// numpy) and the one after it is the overflow (Delta > hi). Every step rounds
    /// monotonically, so the bin never falls as `t_p` grows.
    #[inline(always)]
    pub(super) fn bin_of(&self, inv: f64) -> usize {
        let pos = (self.bin_a - self.bin_b * inv).max(0.0).min(self.hist_top);
        pos as i64 as usize + self.is_over(inv) as usize
    }

    /// Whether a regular scenario's Delta is beyond the histogram (`inv = 1/t_p`).
    #[inline(always)]
    fn is_over(&self, inv: f64) -> bool {
        1.0 - self.t0 * inv > self.hist_hi
    }

    /// The least regular `t_p` whose bin is at least `bin`, from `from` on (see
    /// [`first_tp`]).
    pub(super) fn bin_start(&self, bin: usize, from: f64) -> f64 {
        first_tp(from, |inv| self.bin_of(inv) >= bin)
    }

    /// The least regular `t_p` whose Delta is beyond the histogram (see [`first_tp`]).
    pub(super) fn over_start(&self) -> f64 {
        first_tp(MIN_TP, |inv| self.is_over(inv))
    }

    pub fn merge(&mut self, o: &Stats) {
        self.t0_sum += o.t0_sum;
        self.t0_min = self.t0_min.min(o.t0_min);
        self.t0_max = self.t0_max.max(o.t0_max);
        self.d_sum += o.d_sum;
        self.d_sq_sum += o.d_sq_sum;
        self.d_min = self.d_min.min(o.d_min);
        self.d_max = self.d_max.max(o.d_max);
        self.count += o.count;
        self.pathological += o.pathological;
        self.tp_sum += o.tp_sum;
        self.tp_sq_sum += o.tp_sq_sum;
        self.tp_min = self.tp_min.min(o.tp_min);
        self.tp_max = self.tp_max.max(o.tp_max);
        self.tp_min_pos = self.tp_min_pos.min(o.tp_min_pos);
        self.inv_sum += o.inv_sum;
        self.inv_sq_sum += o.inv_sq_sum;
        self.faster += o.faster;
        self.hist.iter_mut().zip(&o.hist).for_each(|(a, b)| *a += b);
    }

    /// Scenarios in the Delta statistics (all but the pathological ones).
    pub fn regular(&self) -> u64 {
        self.count - self.pathological
    }

    /// `sum Delta = n - t_0 sum 1/t_p` (fixed `t_0`).
    pub fn delta_sum(&self) -> f64 {
        if self.varying {
            return self.d_sum;
        }
        self.regular() as f64 - self.t0 * self.inv_sum
    }

    /// `sum Delta^2 = n - 2 t_0 sum 1/t_p + t_0^2 sum 1/t_p^2` (fixed `t_0`).
    pub fn delta_sq_sum(&self) -> f64 {
        if self.varying {
            return self.d_sq_sum;
        }
        self.regular() as f64 - 2.0 * self.t0 * self.inv_sum + self.t0 * self.t0 * self.inv_sq_sum
    }

    pub fn delta_min(&self) -> f64 {
        if self.varying {
            return self.d_min;
        }
        1.0 - self.t0 / self.tp_min_pos
    }

    pub fn delta_max(&self) -> f64 {
        if self.varying {
            return self.d_max;
        }
        1.0 - self.t0 / self.tp_max
    }

    /// Mean of Approach 2's time over the scenarios.
    pub fn t0_mean(&self) -> f64 {
        if self.varying {
            self.t0_sum / self.count as f64
        } else {
            self.t0
        }
    }
}

/// The layout's first bytes: a name and a version.
const MAGIC: &[u8; 5] = b"SDFS1";

impl Stats {
    /// Statistics of K cost sets as bytes (every field, little-endian), for pieces of a run
    /// that travel between processes; [`Stats::decode`] reads them back exactly.
    pub fn encode(stats: &[Stats]) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        let bins = stats.first().map_or(0, |s| s.hist.len());
        out.extend((stats.len() as u64).to_le_bytes());
        out.extend((bins as u64).to_le_bytes());
        for s in stats {
            out.push(s.varying as u8);
            for v in s.clone().float_fields() {
                out.extend(v.to_le_bytes());
            }
            for v in [s.count, s.pathological, s.faster].iter().chain(&s.hist) {
                out.extend(v.to_le_bytes());
            }
        }
        out
    }

    /// [`Stats::encode`]'s bytes back, for histogram `h`; an error for anything else.
    pub fn decode(bytes: &[u8], h: &HistSpec) -> Result<Vec<Stats>> {
        let bad = || fail("partials", "not the statistics of a piece of this run");
        let Some(rest) = bytes.strip_prefix(MAGIC.as_slice()) else {
            return bad();
        };
        let mut words = rest.chunks_exact(8).map(|w| {
            let mut b = [0u8; 8];
            b.copy_from_slice(w);
            u64::from_le_bytes(b)
        });
        let (Some(k), Some(bins)) = (words.next(), words.next()) else {
            return bad();
        };
        if bins != h.bins as u64 + 2 {
            return bad();
        }
        // Per set: a flag byte breaks the 8-byte rhythm, so read the sets by offsets.
        let per_set = 1 + 8 * (15 + 3 + bins as usize);
        let body = &rest[16..];
        if k > 1 << 20 || body.len() != per_set * k as usize {
            return bad();
        }
        let mut out = Vec::with_capacity(k as usize);
        for set in body.chunks_exact(per_set) {
            let varying = match set[0] {
                0 => false,
                1 => true,
                _ => return bad(),
            };
            let mut w = set[1..].chunks_exact(8).map(|w| {
                let mut b = [0u8; 8];
                b.copy_from_slice(w);
                u64::from_le_bytes(b)
            });
            let mut f = [0.0; 15];
            f.iter_mut()
                .for_each(|v| *v = f64::from_bits(w.next().unwrap_or(0)));
            let mut s = if varying {
                Stats::new_paired(h)
            } else {
                Stats::new(f[0], h)
            };
            s.float_fields()
                .into_iter()
                .zip(f)
                .for_each(|(v, x)| *v = x);
            (s.count, s.pathological, s.faster) = (
                w.next().unwrap_or(0),
                w.next().unwrap_or(0),
                w.next().unwrap_or(0),
            );
            s.hist.iter_mut().for_each(|v| *v = w.next().unwrap_or(0));
            out.push(s);
        }
        Ok(out)
    }

    /// The float fields, in the layout's order.
    fn float_fields(&mut self) -> [&mut f64; 15] {
        [
            &mut self.t0,
            &mut self.t0_sum,
            &mut self.t0_min,
            &mut self.t0_max,
            &mut self.d_sum,
            &mut self.d_sq_sum,
            &mut self.d_min,
            &mut self.d_max,
            &mut self.tp_sum,
            &mut self.tp_sq_sum,
            &mut self.tp_min,
            &mut self.tp_max,
            &mut self.tp_min_pos,
            &mut self.inv_sum,
            &mut self.inv_sq_sum,
        ]
    }
}

pub(super) fn check_hist(h: &HistSpec) -> Result<()> {
    // The bin scale bins / (hi - lo) must be finite too (a width beyond the float range, or
    // a subnormal one, would make every bin index NaN or infinite).
    let scale = h.bins as f64 / (h.hi - h.lo);
    if !(h.lo.is_finite() && h.hi.is_finite() && h.lo < h.hi && scale.is_finite()) || h.bins == 0 {
        return fail(
            "histogram",
            format!(
                "needs finite lo < hi, a finite width and at least one bin, got [{}, {}) with {} bins",
                h.lo, h.hi, h.bins
            ),
        );
    }
    Ok(())
}

/// The least `t_p >= from` (a regular one) for which `holds(1/t_p)`, a test that never turns
/// false as `t_p` grows, or infinity if none: a bisection over the floats' bits (positive
/// floats are ordered as their bits), exact, so `holds(1/t_p)` is `t_p >= first_tp(..)`.
pub(super) fn first_tp(from: f64, holds: impl Fn(f64) -> bool) -> f64 {
    let at = |bits: u64| holds(1.0 / f64::from_bits(bits));
    let (mut lo, mut hi) = (from.to_bits(), f64::MAX.to_bits());
    if at(lo) {
        return from;
    }
    if !at(hi) {
        return f64::INFINITY;
    }
    // The least that holds is in (lo, hi].
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if at(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    f64::from_bits(hi)
}

/// Statistics per cost set.
pub(super) struct StatsSink(pub(super) Vec<Stats>);

impl StatsSink {
    /// One scenario's values: `t_p` per set, then `t_0` per set when they vary.
    #[inline]
    pub(super) fn record(&mut self, vals: &[f64]) {
        let k = self.0.len();
        if vals.len() > k {
            for (s, st) in self.0.iter_mut().enumerate() {
                st.record_pair(vals[s], vals[k + s]);
            }
        } else {
            self.0
                .iter_mut()
                .zip(vals)
                .for_each(|(st, &t)| st.record(t));
        }
    }
}
