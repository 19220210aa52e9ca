//! The speed's share of the tight bound (docs/model.md, "The tight bound"): along one
//! direction of the fan, the most any speed profile can close when the heading on each piece
//! is at its best.
//!
//! A speed is never negative, so the best heading of a piece does not depend on it: the
//! closing over pieces of length `h` is `sum_j w_j m_j`, `w_j = c_j h` with `c_j` the piece's
//! best alignment and `m_j` the profile's mean speed on it. Every flyable profile's means lie
//! in the polytope `lo_j <= m_j <= hi_j` (the speed caps at the midpoints, by Jensen) and
//! `-down h <= m_{j+1} - m_j <= up h` (each instant of piece `j + 1` is `h` after one of piece
//! `j`, and the speed changes by at most the rates in `h`). The most of `sum w_j m_j` over it,
//! a linear programme along a chain, is solved exactly by a forward dynamic programme: the
//! best sum so far as a function of the last mean is concave and piecewise linear; the rate
//! window widens its peak into a flat, the caps clip its domain, and the next weight adds a
//! linear term. Each step adds one segment, so a chain of `n` pieces costs O(n) amortized.

use std::collections::VecDeque;

/// The best sum so far as a concave piecewise-linear function of the last mean: its peak
/// (position and value) and the segments on either side, nearest the peak first, each a
/// length and a slope less `shift` (a linear term adds to every slope at once).
#[derive(Default)]
pub(super) struct Chain {
    left: VecDeque<(f64, f64)>,
    right: VecDeque<(f64, f64)>,
    peak: f64,
    value: f64,
    shift: f64,
    span_left: f64,
    span_right: f64,
}

impl Chain {
    /// The most of `sum w_j m_j` over means in `[lo_j, hi_j]` whose steps lie in
    /// `[-fall, rise]`; minus infinity when no means meet the caps and steps. The caps are
    /// widened by 1e-9 of the largest, which only enlarges the polytope, so that rounding
    /// never empties it.
    pub(super) fn best(&mut self, w: &[f64], lo: &[f64], hi: &[f64], rise: f64, fall: f64) -> f64 {
        let top = hi.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let tol = 1e-9 * top;
        self.left.clear();
        self.right.clear();
        self.shift = 0.0;
        self.value = 0.0;
        self.span_left = 0.0;
        self.span_right = 0.0;
        for j in 0..w.len() {
            let (l, u) = (lo[j] - tol, hi[j] + tol);
            if j == 0 {
                if !(u >= l) {
                    return f64::NEG_INFINITY;
                }
                self.peak = l;
                self.right.push_back((u - l, 0.0));
                self.span_right = u - l;
            } else {
                self.peak -= fall;
                self.right.push_front((rise + fall, -self.shift));
                self.span_right += rise + fall;
                if !self.clip(l, u) {
                    return f64::NEG_INFINITY;
                }
            }
            self.add(w[j]);
        }
        self.value
    }

    /// Adds `c m`: every slope grows by `c`, and the peak moves across the segments whose
    /// slope changes sign.
    fn add(&mut self, c: f64) {
        self.value += c * self.peak;
        self.shift += c;
        while let Some(&(len, s)) = self.right.front() {
            if s + self.shift <= 0.0 {
                break;
            }
            self.right.pop_front();
            self.span_right -= len;
            self.peak += len;
            self.value += len * (s + self.shift);
            self.left.push_front((len, s));
            self.span_left += len;
        }
        while let Some(&(len, s)) = self.left.front() {
            if s + self.shift >= 0.0 {
                break;
            }
            self.left.pop_front();
            self.span_left -= len;
            self.peak -= len;
            self.value -= len * (s + self.shift);
            self.right.push_front((len, s));
            self.span_right += len;
        }
    }

    /// Restricts the domain to `[l, u]` (false: nothing is left).
    fn clip(&mut self, l: f64, u: f64) -> bool {
        if l > self.peak {
            // The peak is below the floor: the best left is at the floor.
            self.left.clear();
            self.span_left = 0.0;
            let mut need = l - self.peak;
            while need > 0.0 {
                let Some(front) = self.right.front_mut() else {
                    return false;
                };
                let (len, s) = *front;
                let step = len.min(need);
                self.value += step * (s + self.shift);
                need -= step;
                if step >= len {
                    self.right.pop_front();
                    self.span_right -= len;
                } else {
                    front.0 -= step;
                    self.span_right -= step;
                }
            }
            self.peak = l;
        } else {
            let mut excess = l - (self.peak - self.span_left);
            while excess > 0.0 {
                let Some(back) = self.left.back_mut() else {
                    break;
                };
                if back.0 <= excess {
                    excess -= back.0;
                    self.span_left -= back.0;
                    self.left.pop_back();
                } else {
                    back.0 -= excess;
                    self.span_left -= excess;
                    excess = 0.0;
                }
            }
        }
        if u < self.peak {
            self.right.clear();
            self.span_right = 0.0;
            let mut need = self.peak - u;
            while need > 0.0 {
                let Some(front) = self.left.front_mut() else {
                    return false;
                };
                let (len, s) = *front;
                let step = len.min(need);
                self.value -= step * (s + self.shift);
                need -= step;
                if step >= len {
                    self.left.pop_front();
                    self.span_left -= len;
                } else {
                    front.0 -= step;
                    self.span_left -= step;
                }
            }
            self.peak = u;
        } else {
            let mut excess = (self.peak + self.span_right) - u;
            while excess > 0.0 {
                let Some(back) = self.right.back_mut() else {
                    break;
                };
                if back.0 <= excess {
                    excess -= back.0;
                    self.span_right -= back.0;
                    self.right.pop_back();
                } else {
                    back.0 -= excess;
                    self.span_right -= excess;
                    excess = 0.0;
                }
            }
        }
        if self.left.is_empty() {
            self.span_left = 0.0;
        }
        if self.right.is_empty() {
            self.span_right = 0.0;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::speed::{Bang, Rates};
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
    use rand::{Rng, SeedableRng};

    /// The same linear programme by Clarabel: max w.m, lo <= m <= hi, -fall <= m_{j+1} - m_j
    /// <= rise.
    fn by_clarabel(w: &[f64], lo: &[f64], hi: &[f64], rise: f64, fall: f64) -> f64 {
        let n = w.len();
        // Rows: m_j <= hi_j, -m_j <= -lo_j, m_{j+1} - m_j <= rise, m_j - m_{j+1} <= fall.
        let mut dense = vec![vec![0.0; n]; 2 * n + 2 * (n - 1)];
        let mut b = Vec::new();
        for j in 0..n {
            dense[2 * j][j] = 1.0;
            dense[2 * j + 1][j] = -1.0;
            b.extend([hi[j], -lo[j]]);
        }
        for j in 0..n - 1 {
            let r = 2 * n + 2 * j;
            dense[r][j + 1] = 1.0;
            dense[r][j] = -1.0;
            dense[r + 1][j] = 1.0;
            dense[r + 1][j + 1] = -1.0;
            b.extend([rise, fall]);
        }
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        for c in 0..n {
            for (r, row) in dense.iter().enumerate() {
                if row[c] != 0.0 {
                    rowval.push(r);
                    nzval.push(row[c]);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(dense.len(), n, colptr, rowval, nzval);
        let q: Vec<f64> = w.iter().map(|x| -x).collect();
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-10)
            .build()
            .unwrap();
        let cones = [SupportedConeT::NonnegativeConeT(b.len())];
        let mut solver =
            DefaultSolver::new(&CscMatrix::zeros((n, n)), &q, &a, &b, &cones, settings).unwrap();
        solver.solve();
        -solver.solution.obj_val
    }

    #[test]
    fn the_chain_agrees_with_clarabel_on_random_programmes() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut chain = Chain::default();
        for _ in 0..200 {
            let n = rng.random_range(1..12);
            let (rise, fall) = (rng.random_range(0.05..2.0), rng.random_range(0.05..2.0));
            let w: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let lo: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..5.0)).collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + rng.random_range(0.0..5.0)).collect();
            let ours = chain.best(&w, &lo, &hi, rise, fall);
            // Never more than the caps alone (each mean at its own best cap, the caps widened
            // as the chain widens them).
            let tol = 1e-9 * hi.iter().fold(0.0f64, |a, &b| a.max(b));
            let caps: f64 = (0..n)
                .map(|j| (w[j] * (lo[j] - tol)).max(w[j] * (hi[j] + tol)))
                .sum();
            assert!(ours <= caps + 1e-12 * (1.0 + caps.abs()), "{ours} {caps}");
            // A chain that the steps cannot thread is empty: Clarabel reports no optimum.
            let feasible = {
                let (mut a, mut b) = (lo[0], hi[0]);
                (1..n).all(|j| {
                    (a, b) = ((a - fall).max(lo[j]), (b + rise).min(hi[j]));
                    a <= b
                })
            };
            if !feasible {
                assert_eq!(ours, f64::NEG_INFINITY);
                continue;
            }
            let lp = by_clarabel(&w, &lo, &hi, rise, fall);
            let scale = 1.0 + lp.abs();
            assert!((ours - lp).abs() < 1e-6 * scale, "{ours} {lp}");
        }
    }

    #[test]
    fn flyable_profiles_never_close_more_than_the_chain() {
        // Two-phase profiles of speed.rs: their piece means lie in the polytope, so the chain's
        // best is at least their closing.
        let rates = Rates {
            min: 12.0,
            max: 25.0,
            up: Some(2.0),
            down: Some(1.2),
        };
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut chain = Chain::default();
        let n = 64;
        for _ in 0..200 {
            let (v0, v1) = (rng.random_range(12.0..25.0), rng.random_range(12.0..25.0));
            let t = rng.random_range(8.0..30.0);
            let bang = if rng.random_bool(0.5) {
                Bang::Rise
            } else {
                Bang::Fall
            };
            let Some(p) = rates.two_phase(v0, v1, t, bang) else {
                continue;
            };
            let h = t / n as f64;
            // The speed at time s, and each piece's mean by a fine midpoint rule.
            let speed = |s: f64| {
                let mut v = v0 + p.start_jump;
                let mut left = s;
                for (&a, &d) in p.rate.iter().zip(&p.dur) {
                    let step = left.min(d);
                    v += a * step;
                    left -= step;
                }
                v
            };
            let means: Vec<f64> = (0..n)
                .map(|j| {
                    (0..200)
                        .map(|i| speed(h * (j as f64 + (i as f64 + 0.5) / 200.0)))
                        .sum::<f64>()
                        / 200.0
                })
                .collect();
            let w: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0) * h).collect();
            let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
            for j in 0..n {
                let mid = h * (j as f64 + 0.5);
                let (a, b) = (rates.up.unwrap(), rates.down.unwrap());
                hi[j] = rates.max.min(v0 + a * mid).min(v1 + b * (t - mid));
                lo[j] = rates.min.max(v0 - b * mid).max(v1 - a * (t - mid));
            }
            let closing: f64 = w.iter().zip(&means).map(|(a, b)| a * b).sum();
            let best = chain.best(&w, &lo, &hi, 2.0 * h, 1.2 * h);
            assert!(
                closing <= best + 1e-9 * (1.0 + best.abs()),
                "{closing} {best}"
            );
        }
    }
}
