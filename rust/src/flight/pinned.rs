//! Matched plans at the least time the speed change allows (docs/model.md, "The words"):
//! when the start is much faster or slower than the slot and the rates are low, no plan ends
//! before `T0 = |v0 - v1| / a`, and a plan of time `T0` has one speed profile (a ramp all the
//! way). The heading then has slack: the three-piece words, whose time is an unknown, cannot
//! also meet `T0`, but four pieces after the delay can (four turns LRLR, or turns and
//! straights alternating, as CSCS and SCSC): with the time fixed and the heading closed, two
//! of the four durations are free for the two position equations. Such a plan is optimal
//! (nothing is earlier than `T0`).

use super::aircraft::Aircraft;
use super::speed::{Bang, Profile};
use super::word::{fly, linear_solve, Problem};
use std::f64::consts::TAU;

/// Shares of the time after the delay tried as first guesses for the first two pieces.
const GUESSES: [f64; 3] = [0.1, 0.25, 0.4];

/// The four-piece words, by turn sign of each piece (0 straight): the last two differ, so
/// the heading and the time fix their durations. Their code is the four-turn word's when
/// all four turn, else the word of the turns ("LSRS" is "LSR" and so on, to `WORD_NAMES`).
pub(super) const PATTERNS: [[i8; 4]; 10] = [
    [1, -1, 1, -1],
    [-1, 1, -1, 1],
    [1, 0, -1, 0],
    [-1, 0, 1, 0],
    [1, 0, 1, 0],
    [-1, 0, -1, 0],
    [0, 1, 0, -1],
    [0, -1, 0, 1],
    [0, 1, 0, 1],
    [0, -1, 0, -1],
];

/// The heading pieces of a pinned plan: the delay, then the four pieces.
type Pieces = [(f64, f64); 5];

/// A solved pinned plan: its heading pieces (the delay first), the ramp, and the unknowns.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pinned {
    /// Which of `PATTERNS`.
    pub word: u8,
    pub turns: Pieces,
    pub speed: Profile,
    pub time: f64,
    pub k: f64,
    pub x: [f64; 2],
}

impl Problem {
    /// The least time the speed change allows, and its ramp; None for free heading or when
    /// the ramp is shorter than the delay.
    fn ramp(&self) -> Option<(f64, Profile)> {
        let v1 = self.v1?;
        let t = self.rates.change_time(self.v0, v1);
        if !(t > self.delay) {
            return None;
        }
        let bang = if v1 >= self.v0 {
            Bang::Rise
        } else {
            Bang::Fall
        };
        Some((t, self.rates.two_phase(self.v0, v1, t, bang)?))
    }

    /// The pieces of pattern `word` with the first two lasting `x`, the last two closing
    /// the heading to `2 pi k` within the time `t`.
    fn four_pieces(&self, word: u8, k: f64, x: [f64; 2], t: f64) -> Option<Pieces> {
        let r = PATTERNS[word as usize].map(|s| f64::from(s) * self.omega);
        let rest = t - self.delay;
        // r1 d1 + r2 d2 + r3 d3 + r4 d4 = 2 pi k - psi0 and d1 + d2 + d3 + d4 = rest.
        let h = TAU * k - self.psi0 - r[0] * x[0] - r[1] * x[1];
        let m = rest - x[0] - x[1];
        let d3 = (h - r[3] * m) / (r[2] - r[3]);
        let d4 = m - d3;
        let tol = -1e-12 * (1.0 + t);
        ([x[0], x[1], d3, d4].iter().all(|&d| d >= tol)).then(|| {
            [
                (0.0, self.delay),
                (r[0], x[0].max(0.0)),
                (r[1], x[1].max(0.0)),
                (r[2], d3.max(0.0)),
                (r[3], d4.max(0.0)),
            ]
        })
    }

    /// The plan of pattern `word` at the pinned time from guess `x0`, by Newton's method on
    /// the two position equations.
    pub(super) fn solve_pinned(&self, word: u8, k: f64, x0: [f64; 2]) -> Option<Pinned> {
        let (t, speed) = self.ramp()?;
        let tol = 1e-10 * self.scale();
        let f = |x: [f64; 2]| -> Option<([f64; 2], Pieces)> {
            let turns = self.four_pieces(word, k, x, t)?;
            let end = fly(self.start(), &turns, &speed, |_, _, _| {});
            Some((
                [end.x - self.d[0] - self.leader * t, end.y - self.d[1]],
                turns,
            ))
        };
        let norm = |r: [f64; 2]| r[0].hypot(r[1]);
        let (mut x, (mut r, mut turns)) = (x0, f(x0)?);
        for _ in 0..30 {
            if norm(r) <= tol {
                return Some(Pinned {
                    word,
                    turns,
                    speed,
                    time: t,
                    k,
                    x,
                });
            }
            let mut jac = [[0.0; 2]; 2];
            for j in 0..2 {
                let h = 1e-7 * (1.0 + x[j].abs());
                let mut xp = x;
                xp[j] += h;
                let (rp, step) = match f(xp) {
                    Some((rp, _)) => (rp, h),
                    None => {
                        xp[j] = x[j] - h;
                        (f(xp)?.0, -h)
                    }
                };
                for i in 0..2 {
                    jac[i][j] = (rp[i] - r[i]) / step;
                }
            }
            let dx = linear_solve(jac, r, 2, 0.0)?;
            let mut lam = 1.0;
            let mut moved = false;
            for _ in 0..30 {
                let xn = [x[0] - lam * dx[0], x[1] - lam * dx[1]];
                if let Some((rn, tn)) = f(xn) {
                    if norm(rn) < norm(r) * (1.0 - 1e-4 * lam) {
                        (x, r, turns, moved) = (xn, rn, tn, true);
                        break;
                    }
                }
                lam *= 0.5;
            }
            if !moved {
                return None;
            }
        }
        (norm(r) <= tol).then_some(Pinned {
            word,
            turns,
            speed,
            time: t,
            k,
            x,
        })
    }
}

impl Aircraft {
    /// The four-piece plans at the pinned time from a grid of guesses, for every heading
    /// multiple the turns can close: the first found (all share the least time).
    pub(super) fn pinned(&self, p: &Problem) -> Option<Pinned> {
        let (t, _) = p.ramp()?;
        let rest = t - p.delay;
        let reach = p.omega * rest;
        let lo = ((p.psi0 - reach) / TAU).ceil() as i64;
        let hi = ((p.psi0 + reach) / TAU).floor() as i64;
        for k in lo..=hi.min(lo + 4) {
            for word in 0..PATTERNS.len() as u8 {
                for a in GUESSES {
                    for b in GUESSES {
                        if let Some(found) = p.solve_pinned(word, k as f64, [a * rest, b * rest]) {
                            return Some(found);
                        }
                    }
                }
            }
        }
        None
    }
}

/// The word code of a pinned plan (`WORD_NAMES`): its turns, straights left out.
pub(super) fn pinned_code(word: u8) -> u8 {
    match PATTERNS[word as usize] {
        [1, -1, 1, -1] => 15,
        [-1, 1, -1, 1] => 16,
        [1, 0, -1, 0] => 3,  // LSR
        [-1, 0, 1, 0] => 4,  // RSL
        [1, 0, 1, 0] => 1,   // LSL
        [-1, 0, -1, 0] => 2, // RSR
        [0, 1, 0, -1] => 11, // LR after a straight
        [0, -1, 0, 1] => 12, // RL
        [0, 1, 0, 1] => 5,   // two lefts: LRL's code is the closest turning word
        _ => 6,
    }
}
