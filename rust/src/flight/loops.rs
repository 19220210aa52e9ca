//! Full loops (docs/model.md, "Least-time plans"): a matched plan that turns at the full rate
//! all the way round, from the start's heading to the next whole turn. Its time is fixed by
//! the heading alone (`delay + |2 pi k - psi0| / omega_max`), so the position costate
//! vanishes (the degenerate case of the conditions) and any speed profile that puts the UAV
//! on the slot at the slot speed is optimal. Far behind the slot, where a weave would cost
//! more, a loop is the least time; the speed profile is found as four bang-bang pieces whose
//! three switch times meet the two position equations and the end speed.

use super::speed::Profile;
use super::word::{fly, linear_solve, Problem};
use std::f64::consts::TAU;

/// A solved loop: its time, heading pieces (the delay first) and speed profile.
pub(super) type Loop = (f64, [(f64, f64); 4], Profile);

impl Problem {
    /// The loop turning `s1` (+1 left) that ends at heading `2 pi k`, when its speed profile
    /// reaches the slot: its time, heading pieces and profile.
    pub(super) fn full_loop(&self, s1: i8, k: f64) -> Option<Loop> {
        let v1 = self.v1?;
        let (up, down) = (self.rates.up?, self.rates.down?);
        let w = f64::from(s1) * self.omega;
        let turn = (TAU * k - self.psi0) / w;
        if !(turn > 0.0 && turn.is_finite()) {
            return None;
        }
        let t = self.delay + turn;
        let turns = [(0.0, self.delay), (w, turn), (0.0, 0.0), (0.0, 0.0)];
        let tol = 1e-10 * self.scale();
        // Pieces up, down, up, down (or the mirror image) with switch times `x`.
        for first in [1.0, -1.0] {
            let rates = if first > 0.0 {
                [up, -down, up, -down]
            } else {
                [-down, up, -down, up]
            };
            let residual = |x: &[f64; 3]| -> Option<([f64; 3], Profile)> {
                let last = t - x[0] - x[1] - x[2];
                if x.iter().any(|&d| d < 0.0) || last < 0.0 {
                    return None;
                }
                let speed = Profile {
                    rate: rates,
                    dur: [x[0], x[1], x[2], last],
                    ..Profile::default()
                };
                // Within the envelope at every switch (the speed is linear between them).
                let mut v = self.v0;
                for (a, d) in rates.iter().zip(&speed.dur) {
                    v += a * d;
                    if v < self.rates.min - 1e-9 || v > self.rates.max + 1e-9 {
                        return None;
                    }
                }
                let end = fly(self.start(), &turns, &speed, |_, _, _| {});
                let scale = self.scale() / self.rates.max.max(1e-300);
                Some((
                    [
                        end.x - self.d[0] - self.leader * t,
                        end.y - self.d[1],
                        (end.v - v1) * scale,
                    ],
                    speed,
                ))
            };
            for share in [[0.2, 0.3, 0.3], [0.1, 0.4, 0.4], [0.3, 0.3, 0.2]] {
                let mut x = share.map(|s| s * t);
                let Some((mut r, mut speed)) = residual(&x) else {
                    continue;
                };
                let norm = |r: &[f64; 3]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
                for _ in 0..30 {
                    if norm(&r) <= tol {
                        return Some((t, turns, speed));
                    }
                    let mut jac = [[0.0; 3]; 3];
                    for j in 0..3 {
                        let h = 1e-7 * (1.0 + x[j]);
                        let mut xp = x;
                        xp[j] += h;
                        let (rp, step) = match residual(&xp) {
                            Some((rp, _)) => (rp, h),
                            None => {
                                xp[j] = x[j] - h;
                                (residual(&xp).map(|p| p.0).unwrap_or([f64::NAN; 3]), -h)
                            }
                        };
                        for i in 0..3 {
                            jac[i][j] = (rp[i] - r[i]) / step;
                        }
                    }
                    let Some(dx) = linear_solve(jac, r, 3, 0.0) else {
                        break;
                    };
                    let mut lam = 1.0;
                    let mut moved = false;
                    for _ in 0..20 {
                        let xn = [x[0] - lam * dx[0], x[1] - lam * dx[1], x[2] - lam * dx[2]];
                        if let Some((rn, sn)) = residual(&xn) {
                            if norm(&rn) < norm(&r) {
                                (x, r, speed) = (xn, rn, sn);
                                moved = true;
                                break;
                            }
                        }
                        lam *= 0.5;
                    }
                    if !moved {
                        break;
                    }
                }
                if norm(&r) <= tol {
                    return Some((t, turns, speed));
                }
            }
        }
        None
    }
}
