//! Cost sets: per UAV (or the formation) the transition costs of Approach 1 and the standby
//! costs (or transition costs) of Approach 2, interleaved for the enumeration.

use super::problem::Problem;
use super::stats::{HistSpec, Stats};
use crate::error::{fail, Result};

/// K cost sets over M formations. Approach 1 always has a transition matrix; Approach 2 has a
/// standby-cost vector (`c0[b]`: from the standby point to b, the long-idle case) or,
/// "paired", a transition matrix of its own (`C0[a][b]`: after formation a, to b; finite idle
/// time, energy). Paired sets ride through the enumeration as K more columns: every scenario
/// then carries its `t_p` and its `t_0`.
/// Layout: `trans[(a * m + b) * width + s]` (s < K: Approach 1; s >= K: Approach 2 when
/// paired), `standby[b * K + s]`.
#[derive(Clone, Debug)]
pub struct Costs {
    pub(super) sets: usize,
    pub(super) width: usize,
    pub(super) m: usize,
    pub(super) trans: Vec<f64>,
    pub(super) standby: Vec<f64>,
}

fn check_costs(values: &[f64], argument: &str) -> Result<()> {
    if values.iter().all(|c| c.is_finite() && *c >= 0.0) {
        Ok(())
    } else {
        fail(argument, "every cost must be finite and >= 0")
    }
}

impl Costs {
    /// From `(K, M, M)` transition costs and `(K, M)` standby costs, row-major.
    pub fn new(k: usize, m: usize, trans: &[f64], standby: &[f64]) -> Result<Self> {
        if k == 0 || trans.len() != k * m * m || standby.len() != k * m {
            return fail(
                "costs",
                format!("expected {k} sets of ({m}, {m}) transition and ({m},) standby costs"),
            );
        }
        check_costs(trans, "transition_costs")?;
        check_costs(standby, "standby_costs")?;
        let mut c0 = vec![0.0; k * m];
        for s in 0..k {
            for b in 0..m {
                c0[b * k + s] = standby[s * m + b];
            }
        }
        Ok(Costs {
            sets: k,
            width: k,
            m,
            trans: interleave(&[trans], k, m),
            standby: c0,
        })
    }

    /// From `(K, M, M)` transition costs for each approach, row-major: Approach 2's cost of a
    /// command depends on the formation before it.
    pub fn paired(k: usize, m: usize, trans: &[f64], standby_trans: &[f64]) -> Result<Self> {
        if k == 0 || trans.len() != k * m * m || standby_trans.len() != k * m * m {
            return fail(
                "costs",
                format!("expected {k} sets of ({m}, {m}) transition costs for each approach"),
            );
        }
        check_costs(trans, "transition_costs")?;
        check_costs(standby_trans, "standby_costs")?;
        Ok(Costs {
            sets: k,
            width: 2 * k,
            m,
            trans: interleave(&[trans, standby_trans], k, m),
            standby: vec![0.0; k * m],
        })
    }

    /// Whether Approach 2 has transition costs (t_0 varies by scenario).
    pub fn is_paired(&self) -> bool {
        self.width > self.sets
    }

    /// Values per scenario: K, or 2K when paired (`t_p` then `t_0` per set).
    pub fn width(&self) -> usize {
        self.width
    }

    /// The number of cost sets K.
    pub fn k(&self) -> usize {
        self.sets
    }

    #[inline]
    pub(super) fn tr(&self, a: u8, b: u8) -> &[f64] {
        let i = (a as usize * self.m + b as usize) * self.width;
        &self.trans[i..i + self.width]
    }

    /// Approach 2's mission time per cost set with a standby vector: `t_0 = sum_k c0[h_k]`
    /// (independent of the order; zeros when paired, where it varies).
    pub fn t0(&self, p: &Problem) -> Vec<f64> {
        let k = self.sets;
        let mut t0 = vec![0.0; k];
        for (b, &n) in p.counts.iter().enumerate() {
            let row = &self.standby[b * k..(b + 1) * k];
            t0.iter_mut().zip(row).for_each(|(t, c)| *t += n as f64 * c);
        }
        t0
    }

    /// Fresh statistics, one per cost set.
    pub(super) fn fresh_stats(&self, p: &Problem, h: &HistSpec) -> Vec<Stats> {
        if self.is_paired() {
            (0..self.sets).map(|_| Stats::new_paired(h)).collect()
        } else {
            self.t0(p).iter().map(|&t0| Stats::new(t0, h)).collect()
        }
    }

    /// Exact mean of `t_p` over all scenarios (docs/model.md, "Scenarios"): a uniform shuffle of H is uniform over
    /// the distinct scenarios, so only the expected transition counts matter. Paired: `width`
    /// values, the means of `t_p` then of `t_0`.
    pub fn mean_tp(&self, p: &Problem) -> Vec<f64> {
        let l = p.len() as f64;
        let ms = p.starts.len() as f64;
        let mut mean = vec![0.0; self.width];
        for &s in &p.starts {
            for (a, &na) in p.counts.iter().enumerate() {
                for (k, c) in self.tr(s, a as u8).iter().enumerate() {
                    mean[k] += na as f64 / l / ms * c;
                }
            }
        }
        for (a, &na) in p.counts.iter().enumerate() {
            for (b, &nb) in p.counts.iter().enumerate() {
                let pairs = na as f64 * (nb as f64 - if a == b { 1.0 } else { 0.0 });
                for (k, c) in self.tr(a as u8, b as u8).iter().enumerate() {
                    mean[k] += pairs / l * c;
                }
            }
        }
        mean
    }
}

/// Matrices `(K, M, M)` row-major, one after another, as `[(a * m + b) * width + column]`.
fn interleave(parts: &[&[f64]], k: usize, m: usize) -> Vec<f64> {
    let width = k * parts.len();
    let mut t = vec![0.0; width * m * m];
    for (p, part) in parts.iter().enumerate() {
        for s in 0..k {
            for ab in 0..m * m {
                t[ab * width + p * k + s] = part[s * m * m + ab];
            }
        }
    }
    t
}
