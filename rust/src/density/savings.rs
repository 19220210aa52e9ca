//! Savings under densities and formation families (docs/model.md, "Slot densities"): exact
//! expectations by cubature, and the seeded Monte Carlo of Delta in chunks.

use super::*;
use crate::error::{Error, Result};
use crate::motion::Speeds;
use crate::parallel::{interrupted, Stop};
use crate::scenario::Kernel;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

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
    /// Delta's histogram: [`HIST_BINS`] bins on [[`HIST_LOW`], 1], and the count below.
    pub delta_hist: Vec<u64>,
    pub delta_below: u64,
}

/// Nodes of a pair expectation: at most this many (the double sum is their square).
const PAIR_NODES: usize = 4096;
/// Monte Carlo scenarios per seeded chunk (the result does not depend on the threads).
pub(super) const CHUNK: u64 = 1 << 14;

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
            // Each node's row in parallel, then the rows summed in order: a parallel sum's
            // order would depend on the threads' timing, and so would its last bits.
            let rows: Vec<f64> = q
                .par_chunks(d)
                .zip(&v)
                .map(|(a, va)| {
                    let mut diff = vec![0.0; d];
                    va * q
                        .chunks(d)
                        .zip(&v)
                        .map(|(b, vb)| vb * self.tau(a, b, &mut diff))
                        .sum::<f64>()
                })
                .collect();
            Ok(rows.iter().sum())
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
        let formations = Formations::Independent(vec![Sampler::new(self.density)?]);
        let flights = Flights {
            starts: self.start,
            standbys: self.standby,
            horizon: self.horizon,
            speeds: &self.speeds,
        };
        monte_carlo(&formations, &flights, (samples, seed), stop, out)
    }
}

/// The straight-line time from `a` to `b`, with `diff` as scratch space for `b - a`.
fn switch_time(speeds: &Speeds, a: &[f64], b: &[f64], diff: &mut [f64]) -> f64 {
    for ((o, x), y) in diff.iter_mut().zip(b).zip(a) {
        *o = x - y;
    }
    speeds.move_time(diff)
}

/// Where a Monte Carlo's formations come from.
pub enum Formations<'a> {
    /// Each UAV's slot from its own density, independently.
    Independent(Vec<Sampler<'a>>),
    /// The whole formation at once.
    Family(&'a Family),
}

impl Formations<'_> {
    pub(super) fn uavs(&self) -> usize {
        match self {
            Formations::Independent(s) => s.len(),
            Formations::Family(f) => f.uavs(),
        }
    }

    pub(super) fn dim(&self) -> usize {
        match self {
            Formations::Independent(s) => s.first().map_or(0, |s| s.density.dim()),
            Formations::Family(f) => f.d,
        }
    }

    fn reach(&self) -> f64 {
        match self {
            Formations::Independent(s) => s.iter().fold(0.0, |m, s| m.max(s.density.reach())),
            Formations::Family(f) => f.reach(),
        }
    }

    /// One formation, by axis: UAV i's slot into `out[a][at + i]`; `point` is scratch space
    /// for one slot.
    #[inline(always)]
    pub(super) fn draw(
        &self,
        rng: &mut impl Rng,
        out: &mut [Vec<f64>],
        at: usize,
        point: &mut [f64],
    ) -> Result<()> {
        match self {
            Formations::Independent(samplers) => {
                for (i, s) in samplers.iter().enumerate() {
                    s.draw(rng, point)?;
                    for (axis, &v) in out.iter_mut().zip(point.iter()) {
                        axis[at + i] = v;
                    }
                }
            }
            Formations::Family(f) => f.draw(rng, out, at),
        }
        Ok(())
    }
}

/// The flights of a Monte Carlo: every UAV's start and standby point (n x d values each),
/// the horizon and the speeds.
pub struct Flights<'a> {
    pub starts: &'a [f64],
    pub standbys: &'a [f64],
    pub horizon: usize,
    pub speeds: &'a Speeds,
}

/// Largest coordinate magnitude a Monte Carlo takes: differences then stay within 1e150 m,
/// where move_time needs no rescaling (below that only displacements under 1e-150 m, whose
/// times are immaterial, round differently).
const MAX_REACH: f64 = 5e149;

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Commands drawn and timed together: drawing a block before timing it lets the draws of
/// one command overlap the arithmetic of another, and the flight times become loops over
/// contiguous arrays that the compiler vectorizes.
const BLOCK: usize = 32;

/// A block of commands of one scenario, by axis (structure of arrays: `slots[a][k]` is axis a
/// of slot k, slot `c * n + i` UAV i's in command c, command 0 the one before the block).
struct Block {
    n: usize,
    d: usize,
    /// Scratch space for one slot.
    point: Vec<f64>,
    slots: Vec<Vec<f64>>,
    /// The standby points repeated for every command of a block.
    standbys: Vec<Vec<f64>>,
    dx: Vec<f64>,
    lateral2: Vec<f64>,
    times: Vec<f64>,
}

impl Block {
    fn new(flights: &Flights, n: usize, d: usize) -> Self {
        let standbys = (0..d)
            .map(|a| {
                (0..BLOCK * n)
                    .map(|k| flights.standbys[(k % n) * d + a])
                    .collect()
            })
            .collect();
        let flat = vec![0.0; 2 * BLOCK * n];
        Block {
            n,
            d,
            point: vec![0.0; d],
            slots: vec![vec![0.0; (BLOCK + 1) * n]; d],
            standbys,
            dx: flat.clone(),
            lateral2: flat.clone(),
            times: flat,
        }
    }

    /// A new scenario: the UAVs at `starts` (row-major).
    fn start(&mut self, starts: &[f64]) {
        for (i, p) in starts.chunks(self.d).enumerate() {
            for (axis, &v) in self.slots.iter_mut().zip(p) {
                axis[i] = v;
            }
        }
    }

    /// Draws `commands` formations after command 0, in the scenario's order.
    #[inline(always)]
    fn draw(&mut self, formations: &Formations, rng: &mut impl Rng, commands: usize) -> Result<()> {
        for c in 1..=commands {
            formations.draw(rng, &mut self.slots, c * self.n, &mut self.point)?;
        }
        Ok(())
    }

    /// Per command of the block, the time until the last UAV arrives from its standby point
    /// and from its last slot; then the block's last command becomes command 0.
    #[inline(always)]
    fn command_times(
        &mut self,
        speeds: &Speeds,
        commands: usize,
    ) -> impl Iterator<Item = (f64, f64)> + '_ {
        let (n, m) = (self.n, commands * self.n);
        // Flight k < m goes from a standby point, flight m + k from the last slot, to slot n + k:
        // the x components, then the squares of the rest summed axis by axis (move_time's order).
        let (dx, lateral2) = (&mut self.dx[..2 * m], &mut self.lateral2[..2 * m]);
        lateral2.fill(0.0);
        for (a, (slots, standbys)) in self.slots.iter().zip(&self.standbys).enumerate() {
            let to = &slots[n..n + m];
            let out = if a == 0 { &mut *dx } else { &mut *lateral2 };
            let (from_standby, from_last) = out.split_at_mut(m);
            for (out, from) in [(from_standby, &standbys[..m]), (from_last, &slots[..m])] {
                let pairs = out.iter_mut().zip(from.iter().zip(to));
                if a == 0 {
                    pairs.for_each(|(o, (f, t))| *o = t - f);
                } else {
                    pairs.for_each(|(o, (f, t))| *o += (t - f) * (t - f));
                }
            }
        }
        let times = &mut self.times[..2 * m];
        for (t, (&x, &l)) in times.iter_mut().zip(dx.iter().zip(lateral2.iter())) {
            *t = speeds.move_time_split(x, l);
        }
        for axis in &mut self.slots {
            axis.copy_within(m..m + n, 0);
        }
        let longest = |c: &[f64]| c.iter().fold(0.0f64, |acc, &t| acc.max(t));
        let (standby, last) = times.split_at(m);
        standby
            .chunks(n)
            .zip(last.chunks(n))
            .map(move |(a, b)| (longest(a), longest(b)))
    }
}

/// Bins of the Delta histogram on [`HIST_LOW`, 1]; Delta below goes to `delta_below`.
pub const HIST_BINS: usize = 100;
pub const HIST_LOW: f64 = -1.0;

/// `samples` scenarios of `horizon` commands, each sending every UAV to a slot drawn from its
/// density; a command's time is the last UAV's (one UAV: its own). Delta, the share where
/// waiting is faster and the means of t_0 and t_p go into `out`, with standard errors. Chunks
/// of [`CHUNK`] scenarios seeded by their index: any thread count gives the same result.
pub fn monte_carlo(
    formations: &Formations,
    flights: &Flights,
    (samples, seed): (u64, u64),
    stop: &Stop,
    out: &mut DensitySavings,
) -> Result<()> {
    check_flights(
        formations,
        flights.starts,
        flights.standbys,
        flights.horizon,
    )?;
    let chunks = samples.div_ceil(CHUNK);
    let parts: Vec<Part> = (0..chunks)
        .into_par_iter()
        .map(|c| -> Result<Part> {
            if stop.requested() {
                return Err(interrupted());
            }
            run_chunk(
                formations,
                flights,
                chunk_size(samples, c),
                chunk_rng(seed, c),
            )
        })
        .collect::<Result<_>>()?;
    let mut total = Part::new(0);
    for p in &parts {
        total.merge(p);
    }
    total.finish(out)
}

/// The Monte Carlo's chunks: how many scenarios chunk `c` of `samples` holds, and the
/// generator it draws them from (seeded by its index, so the threads do not matter).
pub(super) fn chunk_size(samples: u64, c: u64) -> u64 {
    CHUNK.min(samples - c * CHUNK)
}

pub(super) fn chunk_rng(seed: u64, c: u64) -> StdRng {
    StdRng::seed_from_u64(seed ^ c.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// A Monte Carlo's flights are refused when the starts or standby points do not match the
/// formations, the horizon is empty, or points are so far out that squares would overflow.
pub(super) fn check_flights(
    formations: &Formations,
    starts: &[f64],
    standbys: &[f64],
    horizon: usize,
) -> Result<()> {
    let (n_uavs, d) = (formations.uavs(), formations.dim());
    if starts.len() != n_uavs * d || standbys.len() != n_uavs * d {
        return Err(Error::new(
            "start",
            format!("expected {n_uavs} points of {d} coordinates for the starts and the standby points (one per UAV)"),
        ));
    }
    if horizon == 0 {
        return Err(Error::new("horizon", "must be at least 1 command"));
    }
    // Flight times are computed without move_time's rescaling, so squares must not overflow.
    for (name, reach) in [
        ("density", formations.reach()),
        ("start", largest(starts)),
        ("standby", largest(standbys)),
    ] {
        if !(reach <= MAX_REACH) {
            return Err(Error::new(
                name,
                format!(
                    "points up to {} m from the leader: the Monte Carlo takes points within {} m",
                    crate::error::number(reach),
                    crate::error::number(MAX_REACH)
                ),
            ));
        }
    }
    Ok(())
}

/// `n` scenarios from `rng`: compiled twice, for AVX2 (twice the lanes for the flight
/// times, picked at run time) and for any x86-64; no FMA, so both give the same bits.
fn run_chunk(formations: &Formations, flights: &Flights, n: u64, rng: StdRng) -> Result<Part> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && Kernel::from_env() == Kernel::Columns {
        // SAFETY: the processor has AVX2 (checked just above).
        return unsafe { run_chunk_avx2(formations, flights, n, rng) };
    }
    run_chunk_portable(formations, flights, n, rng)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_chunk_avx2(
    formations: &Formations,
    flights: &Flights,
    n: u64,
    rng: StdRng,
) -> Result<Part> {
    run_chunk_portable(formations, flights, n, rng)
}

#[inline(always)]
fn run_chunk_portable(
    formations: &Formations,
    flights: &Flights,
    n: u64,
    mut rng: StdRng,
) -> Result<Part> {
    let mut part = Part::new(n);
    let mut block = Block::new(flights, formations.uavs(), formations.dim());
    for _ in 0..n {
        let (mut t0, mut tp) = (0.0, 0.0);
        let mut left = flights.horizon;
        block.start(flights.starts);
        while left > 0 {
            let commands = left.min(BLOCK);
            block.draw(formations, &mut rng, commands)?;
            for (c0, cp) in block.command_times(flights.speeds, commands) {
                t0 += c0;
                tp += cp;
            }
            left -= commands;
        }
        part.add(t0, tp);
    }
    Ok(part)
}

/// A sample's count, sum and squared deviations (Welford's updates, Chan's merge: no
/// cancellation of a sum of squares, so a constant sample has a standard error of ~0).
#[derive(Clone, Copy, Default)]
struct Moments {
    n: u64,
    sum: f64,
    mean: f64,
    m2: f64,
}

impl Moments {
    fn add(&mut self, x: f64) {
        self.n += 1;
        self.sum += x;
        let before = x - self.mean;
        self.mean += before / self.n as f64;
        self.m2 += before * (x - self.mean);
    }

    fn merge(&mut self, other: &Moments) {
        let n = self.n + other.n;
        if other.n > 0 {
            let gap = other.mean - self.mean;
            let (a, b) = (self.n as f64, other.n as f64);
            self.mean += gap * b / n as f64;
            self.m2 += other.m2 + gap * gap * a * b / n as f64;
        }
        self.n = n;
        self.sum += other.sum;
    }

    /// The mean (the sum over the count) and its standard error.
    fn mean_se(&self) -> (f64, f64) {
        let k = self.n as f64;
        (self.sum / k, (self.m2 / k / k).sqrt())
    }
}

/// One chunk's scenarios, those with t_p = 0 (pathological) and those where waiting is
/// faster; the moments of Delta, t0 and tp, and the Delta histogram.
pub(super) struct Part {
    n: u64,
    bad: u64,
    faster: u64,
    delta: Moments,
    t0: Moments,
    tp: Moments,
    hist: Vec<u64>,
    below: u64,
}

impl Part {
    pub(super) fn new(n: u64) -> Self {
        Part {
            n,
            bad: 0,
            faster: 0,
            delta: Moments::default(),
            t0: Moments::default(),
            tp: Moments::default(),
            hist: vec![0; HIST_BINS],
            below: 0,
        }
    }

    pub(super) fn add(&mut self, t0: f64, tp: f64) {
        self.faster += u64::from(t0 < tp);
        self.t0.add(t0);
        self.tp.add(tp);
        if tp >= f64::MIN_POSITIVE {
            let delta = 1.0 - t0 / tp;
            self.delta.add(delta);
            if delta < HIST_LOW {
                self.below += 1;
            } else {
                let bin = (delta - HIST_LOW) / (1.0 - HIST_LOW) * HIST_BINS as f64;
                self.hist[(bin as usize).min(HIST_BINS - 1)] += 1;
            }
        } else {
            self.bad += 1;
        }
    }

    /// Folded in chunk order, so the results do not depend on the threads.
    pub(super) fn merge(&mut self, other: &Part) {
        self.n += other.n;
        self.bad += other.bad;
        self.faster += other.faster;
        self.delta.merge(&other.delta);
        self.t0.merge(&other.t0);
        self.tp.merge(&other.tp);
        self.hist
            .iter_mut()
            .zip(&other.hist)
            .for_each(|(a, b)| *a += b);
        self.below += other.below;
    }

    /// The Monte Carlo fields of `out` from the merged parts: Delta's mean over the
    /// scenarios with `t_p > 0`, the share where waiting is faster, the means of t_0 and
    /// t_p, with standard errors, and the histogram.
    pub(super) fn finish(&self, out: &mut DensitySavings) -> Result<()> {
        let (n, bad, faster) = (self.n, self.bad, self.faster);
        (out.delta_avg, out.delta_avg_se) = if n > bad {
            self.delta.mean_se()
        } else {
            (f64::NAN, f64::NAN)
        };
        let share = faster as f64 / n as f64;
        out.faster_share = share;
        out.faster_share_se = (share * (1.0 - share) / n as f64).sqrt();
        (out.mc_t0_mean, out.mc_t0_se) = self.t0.mean_se();
        (out.mc_tp_mean, out.mc_tp_se) = self.tp.mean_se();
        out.samples = n;
        out.pathological = bad;
        out.delta_hist = self.hist.clone();
        out.delta_below = self.below;
        check_times(&[out.mc_t0_mean, out.mc_tp_mean, out.mc_t0_se, out.mc_tp_se])
    }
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

#[cfg(test)]
#[path = "savings_tests.rs"]
mod tests;
