//! Extremals of the least-time problem (docs/model.md, "Least-time plans"): a heading word
//! whose speed is not a chosen profile but follows the speed costate. With the position
//! costate `-rho (cos phi, sin phi)`, the speed costate is `lambda_V(t) = rho (c + int_0^t
//! cos(psi - phi))`: the speed ramps up where it is negative, down where it is positive, and
//! holds where the envelope stops it. So a heading word, `phi` and `c` fix the whole flight,
//! with as many speed switches as the costate has zeros, and the necessary conditions become a
//! small square system solved by Newton's method:
//!
//! | word | unknowns | equations |
//! |---|---|---|
//! | matched CSC | `T, d1, c` (`phi` the straight's heading) | end position, end speed |
//! | matched CCC | `T, d1, c, phi` | end position, end speed, middle chord along `phi` |
//! | matched CC | `T, c, phi` (the turns close the heading) | end position, end speed |
//! | free CS | `T, d1` (`c` from `lambda_V(T) = 0`) | end position |
//! | free CC | `T, d1, phi` | end position, last chord along `phi` |
//! | free C | `T, phi` | end position |
//!
//! The turn costate vanishes at both ends of a turn between two others (its chord then lies
//! along `phi`) and at a free-heading end. A held extremal (matched CSC, CC) has one more
//! unknown, the costate's jump where the speed first reaches a bound, and one more equation,
//! the costate vanishing just before it (a state constraint's junction). Without an
//! acceleration limit the speed jumps to `max_speed` where `cos(psi - phi) > 0` and to
//! `min_speed` elsewhere.

use super::aircraft::Segment;
use super::word::{cos_integral, linear_solve, Problem, Shape, Solved};
use crate::kinematics::{advance, State};
use std::f64::consts::{PI, TAU};

mod seeds;
pub(super) use seeds::extremal_seeds;

/// Heading pieces `(turn rate, duration)`, the delay first.
type HeadingPieces = [(f64, f64); 5];

/// A heading word of the extremal family (turn signs +1 left, -1 right).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Word {
    /// Matched: turn, straight on `phi`, turn to heading `2 pi k`.
    Csc(i8, i8),
    /// Matched: turn, opposite turn, turn to heading `2 pi k`.
    Ccc(i8),
    /// Matched: turn, opposite turn to heading `2 pi k`; free: a turn, then the opposite turn
    /// that ends on the slot.
    Cc(i8),
    /// Free: turn, then straight to the slot.
    Cs(i8),
    /// Free: one turn after the delay, ending on the slot.
    C(i8),
    /// Matched: four alternating turns to heading `2 pi k` while the speed changes one way
    /// throughout: where the speed change alone sets the least time, the optimum turns below
    /// the full rate (a singular arc), and two free turns at the full rate take its place.
    Cccc(i8),
}

/// The most pieces an extremal flies (heading pieces split at speed switches and bounds).
pub const CAP: usize = 16;

/// A solved extremal: its time and pieces `(turn, accel, 0, dur)` in flight order.
#[derive(Clone, Debug)]
pub struct Extremal {
    pub word: Word,
    pub time: f64,
    pub pieces: Vec<Segment>,
    /// The full turns and the unknowns it was solved at (`n` of them).
    pub k: f64,
    pub x: [f64; 4],
    pub n: u8,
}

/// The unknowns of `word`: which of `d1`, `c`, `phi` join the time `T` (always first).
fn layout(word: Word, matched: bool, rated: bool) -> (bool, bool, bool) {
    let c = matched && rated;
    match word {
        Word::Csc(..) => (true, c, false),
        Word::Ccc(_) => (true, c, true),
        Word::Cc(_) => (!matched, c, true),
        Word::Cs(_) => (true, false, false),
        Word::C(_) => (false, false, true),
        // T, d1 and d2 (`decode`); `c` keeps the speed changing one way.
        Word::Cccc(_) => (true, false, false),
    }
}

/// The unknown vector of `word` from its parts (the parts the word does not use are dropped).
pub fn pack(word: Word, matched: bool, rated: bool, t: f64, d1: f64, c: f64, phi: f64) -> Vec<f64> {
    let (u1, uc, up) = layout(word, matched, rated);
    let mut x = vec![t];
    if u1 {
        x.push(d1);
    }
    if uc {
        x.push(c);
    }
    if up {
        x.push(phi);
    }
    x
}

/// An extremal's heading pieces, `phi`, `c` and the costate's jump at the first speed bound.
type Decoded = (HeadingPieces, f64, f64, Option<f64>);

/// The flight of an extremal: its end state and the Earth displacement over the heading
/// piece whose chord the word constrains.
struct Flight {
    end: State,
    chord: [f64; 2],
    /// The speed costate (before its jump) where the speed first reaches a bound.
    entry: Option<f64>,
}

impl Problem {
    /// The heading pieces (the delay first) of `word` with unknowns `t`, `d1` and `k` full
    /// turns closing a matched heading; None where a piece would be negative.
    fn heading_pieces(&self, word: Word, t: f64, d1: f64, k: f64) -> Option<HeadingPieces> {
        self.heading_pieces_with(word, t, [d1, 0.0], k)
    }

    /// `heading_pieces` with the durations `d` of the free turns (two for `Cccc`).
    fn heading_pieces_with(
        &self,
        word: Word,
        t: f64,
        d: [f64; 2],
        k: f64,
    ) -> Option<HeadingPieces> {
        let d1 = d[0];
        let w = self.omega;
        let rest = t - self.delay;
        let tol = -1e-12 * (1.0 + t);
        let sgn = |s: i8| f64::from(s) * w;
        let pieces = match word {
            Word::Csc(s1, s3) => {
                let d3 = (TAU * k - self.psi0 - sgn(s1) * d1) / sgn(s3);
                [
                    (0.0, self.delay),
                    (sgn(s1), d1),
                    (0.0, rest - d1 - d3),
                    (sgn(s3), d3),
                    (0.0, 0.0),
                ]
            }
            Word::Ccc(s1) => {
                let d2 = 0.5 * (rest + (self.psi0 - TAU * k) / sgn(s1));
                [
                    (0.0, self.delay),
                    (sgn(s1), d1),
                    (-sgn(s1), d2),
                    (sgn(s1), rest - d1 - d2),
                    (0.0, 0.0),
                ]
            }
            Word::Cc(s1) if self.v1.is_some() => {
                let d1 = 0.5 * (rest + (TAU * k - self.psi0) / sgn(s1));
                [
                    (0.0, self.delay),
                    (sgn(s1), d1),
                    (-sgn(s1), rest - d1),
                    (0.0, 0.0),
                    (0.0, 0.0),
                ]
            }
            Word::Cc(s1) => [
                (0.0, self.delay),
                (sgn(s1), d1),
                (-sgn(s1), rest - d1),
                (0.0, 0.0),
                (0.0, 0.0),
            ],
            Word::Cs(s1) => [
                (0.0, self.delay),
                (sgn(s1), d1),
                (0.0, rest - d1),
                (0.0, 0.0),
                (0.0, 0.0),
            ],
            Word::C(s1) => [
                (0.0, self.delay),
                (sgn(s1), rest),
                (0.0, 0.0),
                (0.0, 0.0),
                (0.0, 0.0),
            ],
            Word::Cccc(s1) => {
                // d3 - d4 closes the heading, d3 + d4 the time.
                let (d2, w1) = (d[1], sgn(s1));
                let gap = (TAU * k - self.psi0) / w1 - d1 + d2;
                let left = rest - d1 - d2;
                [
                    (0.0, self.delay),
                    (w1, d1),
                    (-w1, d2),
                    (w1, 0.5 * (left + gap)),
                    (-w1, 0.5 * (left - gap)),
                ]
            }
        };
        pieces
            .iter()
            .all(|p| p.1 >= tol && p.1.is_finite())
            .then(|| pieces.map(|(r, d)| (r, d.max(0.0))))
    }

    /// Flies heading pieces `turns` with the speed the costate `(phi, c)` commands, calling
    /// `emit` for each piece; the heading piece `mark` has its chord recorded. With a `jump`
    /// the costate jumps by it where the speed first reaches a bound (a held extremal). None
    /// when the flight needs more than `CAP` pieces.
    fn costate_flight(
        &self,
        turns: &HeadingPieces,
        phi: f64,
        c: f64,
        jump: Option<f64>,
        mark: usize,
        mut emit: impl FnMut(Segment),
    ) -> Option<Flight> {
        let r = &self.rates;
        let mut st = self.start();
        let mut lam = c;
        let mut count = 0usize;
        let mut chord = [0.0; 2];
        let mut entry = None;
        let mut push = |s: Segment, count: &mut usize| -> Option<()> {
            *count += 1;
            (*count <= CAP).then(|| emit(s))
        };
        let rated = r.up.is_some() && r.down.is_some();
        for (i, &(rate, dur)) in turns.iter().enumerate() {
            if dur <= 0.0 {
                continue;
            }
            let (x0, y0) = (st.x, st.y);
            let th0 = st.psi - phi;
            // The piece's integrals all start from this value (one call, not one per cut).
            let base = integral_base(th0, rate);
            let mut cuts = [0.0f64; 10];
            let mut n = if rated {
                lam_zeros(lam, th0, base, rate, dur, &mut cuts)
            } else {
                cos_zeros(th0, rate, dur, &mut cuts)
            };
            cuts[n] = dur;
            let mut from = 0.0;
            let mut i_cut = 0;
            while i_cut <= n {
                let to = cuts[i_cut];
                i_cut += 1;
                let h = to - from;
                if h <= 0.0 {
                    continue;
                }
                let mid = from + 0.5 * h;
                let th = th0 + rate * mid;
                if rated {
                    let lm = lam + integral_from(base, th0, rate, mid);
                    let a = if lm < 0.0 {
                        r.up.unwrap_or(0.0)
                    } else {
                        -r.down.unwrap_or(0.0)
                    };
                    let bound = if a > 0.0 { r.max } else { r.min };
                    let reach = if a == 0.0 {
                        0.0
                    } else {
                        ((bound - st.v) / a).max(0.0)
                    };
                    if reach >= h {
                        st = advance(&st, rate, a, h);
                        push([rate, a, 0.0, h], &mut count)?;
                    } else if let (Some(j), None) = (jump, entry) {
                        // The first bound: the costate jumps there (a state constraint's
                        // junction), and the rest of the piece is cut again.
                        if reach > 0.0 {
                            st = advance(&st, rate, a, reach);
                            push([rate, a, 0.0, reach], &mut count)?;
                        }
                        st.v = bound;
                        let at = from + reach;
                        entry = Some(
                            lm + integral_from(base, th0, rate, at)
                                - integral_from(base, th0, rate, mid),
                        );
                        lam += j;
                        n = lam_zeros(lam, th0, base, rate, dur, &mut cuts);
                        cuts[n] = dur;
                        i_cut = cuts[..n].iter().position(|&z| z > at).unwrap_or(n);
                        from = at;
                        continue;
                    } else {
                        if reach > 0.0 {
                            st = advance(&st, rate, a, reach);
                            push([rate, a, 0.0, reach], &mut count)?;
                        }
                        st.v = bound;
                        st = advance(&st, rate, 0.0, h - reach);
                        push([rate, 0.0, 0.0, h - reach], &mut count)?;
                    }
                } else {
                    let v = if th.cos() > 0.0 { r.max } else { r.min };
                    if v != st.v {
                        push([0.0, v - st.v, 0.0, 0.0], &mut count)?;
                        st.v = v;
                    }
                    st = advance(&st, rate, 0.0, h);
                    push([rate, 0.0, 0.0, h], &mut count)?;
                }
                from = to;
            }
            lam += integral_from(base, th0, rate, dur);
            if i == mark {
                chord = [st.x - x0, st.y - y0];
            }
        }
        if !rated {
            if let Some(v1) = self.v1 {
                if v1 != st.v {
                    push([0.0, v1 - st.v, 0.0, 0.0], &mut count)?;
                    st.v = v1;
                }
            }
        }
        Some(Flight {
            end: st,
            chord,
            entry,
        })
    }

    /// The heading pieces, costate direction `phi` and offset `c` of `word` at unknowns `x`
    /// (`phi` the straight's heading where the word has one; `c` from `lambda_V(T) = 0` for a
    /// free end speed), and the costate's jump at the first speed bound where `x` has one more
    /// unknown than `layout` (matched, rated: a held extremal).
    fn decode(&self, word: Word, k: f64, x: &[f64]) -> Option<Decoded> {
        let matched = self.v1.is_some();
        let rated = self.rates.up.is_some() && self.rates.down.is_some();
        let (u1, uc, up) = layout(word, matched, rated);
        if let Word::Cccc(_) = word {
            let turns = self.heading_pieces_with(word, x[0], [x[1], *x.get(2)?], k)?;
            // |c| above the time: lambda_V keeps its sign, the speed changes one way.
            let c = (2.0 * x[0] + 1.0).copysign(self.v0 - self.v1?);
            return Some((turns, 0.0, c, None));
        }
        let mut rest = x[1..].iter().copied();
        let d1 = if u1 { rest.next()? } else { 0.0 };
        let c_in = if uc { Some(rest.next()?) } else { None };
        let phi_in = if up { Some(rest.next()?) } else { None };
        let turns = self.heading_pieces(word, x[0], d1, k)?;
        let phi = match word {
            Word::Csc(..) | Word::Cs(_) => self.psi0 + turns[1].0 * turns[1].1,
            _ => phi_in?,
        };
        let c = c_in.unwrap_or_else(|| -heading_cos_integral(self.psi0, &turns, phi));
        let jump = if uc { rest.next() } else { None };
        Some((turns, phi, c, jump))
    }

    /// The residual of `word` at unknowns `x` (scaled to metres), with `k` full turns.
    fn extremal_residual(&self, word: Word, k: f64, x: &[f64]) -> Option<([f64; 4], usize)> {
        let matched = self.v1.is_some();
        let rated = self.rates.up.is_some() && self.rates.down.is_some();
        let (_, uc, _) = layout(word, matched, rated);
        let t = x[0];
        if !(t >= self.delay) || !x.iter().all(|v| v.abs() < 1e6) {
            return None;
        }
        let (turns, phi, c, jump) = self.decode(word, k, x)?;
        let mark = match word {
            Word::Ccc(_) => 2,
            Word::Cc(_) if !matched => 2,
            _ => usize::MAX,
        };
        let f = self.costate_flight(&turns, phi, c, jump, mark, |_| {})?;
        let scale = self.scale();
        let mut r = [
            f.end.x - self.d[0] - self.leader * t,
            f.end.y - self.d[1],
            0.0,
            0.0,
        ];
        let mut n = 2;
        if uc || matches!(word, Word::Cccc(_)) {
            r[n] = (f.end.v - self.v1?) * scale / self.rates.max.max(1e-300);
            n += 1;
        }
        if mark != usize::MAX {
            r[n] = -f.chord[0] * phi.sin() + f.chord[1] * phi.cos();
            n += 1;
        }
        // A held extremal: the costate vanishes where the speed reaches its first bound (the
        // Hamiltonian is continuous there); with no bound reached, its jump is zero.
        if let Some(j) = jump {
            r[n] = f.entry.unwrap_or(j) * self.rates.max;
            n += 1;
        }
        Some((r, n))
    }

    /// Newton's method (damped least squares, Jacobian by differences) on `word` from `x0`;
    /// the extremal when its residual falls below 1e-12 of the switch's scale.
    pub fn solve_extremal(&self, word: Word, k: f64, x0: &[f64]) -> Option<Extremal> {
        let n = x0.len();
        let tol = 1e-12 * self.scale();
        let f = |x: &[f64]| -> Option<[f64; 4]> {
            let (r, m) = self.extremal_residual(word, k, x)?;
            (m == n).then_some(r)
        };
        let norm = |r: &[f64; 4]| r[..n].iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut x = [0.0; 4];
        x[..n].copy_from_slice(x0);
        let mut r = f(&x[..n])?;
        let mut mu = 0.0f64;
        let mut before = norm(&r);
        for it in 0..40 {
            if norm(&r) <= tol {
                return self.extremal(word, k, &x[..n]);
            }
            // Newton converges fast near a root: a residual that has not halved in 8 steps
            // is not near one.
            if it % 8 == 7 {
                if norm(&r) > 0.5 * before {
                    return None;
                }
                before = norm(&r);
            }
            let mut jac = [[0.0; 4]; 4];
            for j in 0..n {
                let h = 1e-7 * (1.0 + x[j].abs());
                let mut xp = x;
                xp[j] += h;
                let (rp, step) = match f(&xp[..n]) {
                    Some(rp) => (rp, h),
                    None => {
                        xp[j] = x[j] - h;
                        (f(&xp[..n])?, -h)
                    }
                };
                for i in 0..n {
                    jac[i][j] = (rp[i] - r[i]) / step;
                }
            }
            let mut moved = false;
            for _ in 0..6 {
                let Some(dx) = damped_step(&jac, &r, n, mu) else {
                    mu = if mu == 0.0 { 1e-6 } else { mu * 10.0 };
                    continue;
                };
                let mut lam = 1.0;
                for _ in 0..12 {
                    let mut xn = x;
                    for j in 0..n {
                        xn[j] -= lam * dx[j];
                    }
                    if let Some(rn) = f(&xn[..n]) {
                        if norm(&rn) < norm(&r) * (1.0 - 1e-4 * lam) {
                            x = xn;
                            r = rn;
                            moved = true;
                            break;
                        }
                    }
                    lam *= 0.5;
                }
                if moved {
                    mu *= 0.1;
                    if mu < 1e-12 {
                        mu = 0.0;
                    }
                    break;
                }
                mu = if mu == 0.0 { 1e-6 } else { mu * 10.0 };
            }
            if !moved {
                return None;
            }
        }
        (norm(&r) <= tol)
            .then(|| self.extremal(word, k, &x[..n]))
            .flatten()
    }

    /// The pieces of `word` at solved unknowns `x`.
    fn extremal(&self, word: Word, k: f64, x: &[f64]) -> Option<Extremal> {
        let t = x[0];
        let (turns, phi, c, jump) = self.decode(word, k, x)?;
        let mut pieces = Vec::with_capacity(CAP);
        let tiny = 1e-14 * (1.0 + t);
        self.costate_flight(&turns, phi, c, jump, usize::MAX, |s| {
            if s[3] == 0.0 || s[3] > tiny {
                pieces.push(s);
            }
        })?;
        let mut unknowns = [0.0; 4];
        unknowns[..x.len()].copy_from_slice(x);
        Some(Extremal {
            word,
            time: t,
            pieces,
            k,
            x: unknowns,
            n: x.len() as u8,
        })
    }
}

/// `(J^T J + mu I)^{-1} J^T r` for the leading `n x n` block; None where it is singular.
fn damped_step(jac: &[[f64; 4]; 4], r: &[f64; 4], n: usize, mu: f64) -> Option<[f64; 4]> {
    let mut a = [[0.0; 4]; 4];
    let mut b = [0.0; 4];
    for i in 0..n {
        for j in 0..n {
            a[i][j] = (0..n).map(|k| jac[k][i] * jac[k][j]).sum();
        }
        a[i][i] += mu * (1.0 + a[i][i]);
        b[i] = (0..n).map(|k| jac[k][i] * r[k]).sum();
    }
    linear_solve(a, b, n, 1e-300)
}

/// `int_0^tau cos(th0 + rate s) ds`.
fn integral(th0: f64, rate: f64, tau: f64) -> f64 {
    integral_from(integral_base(th0, rate), th0, rate, tau)
}

/// The part of `integral` that does not depend on `tau`: `cos th0` on a straight, `sin th0`
/// on a turn.
fn integral_base(th0: f64, rate: f64) -> f64 {
    if rate == 0.0 {
        th0.cos()
    } else {
        th0.sin()
    }
}

/// `integral` from its `integral_base`.
fn integral_from(base: f64, th0: f64, rate: f64, tau: f64) -> f64 {
    if rate == 0.0 {
        tau * base
    } else {
        ((th0 + rate * tau).sin() - base) / rate
    }
}

/// `int_0^T cos(psi - phi)` over heading pieces flown from `psi0`.
fn heading_cos_integral(psi0: f64, turns: &HeadingPieces, phi: f64) -> f64 {
    let mut psi = psi0;
    let mut sum = 0.0;
    for &(rate, dur) in turns {
        // A piece of no duration adds nothing (and costs a sine).
        if dur != 0.0 {
            sum += integral(psi - phi, rate, dur);
        }
        psi += rate * dur;
    }
    sum
}

/// `int_0^until cos(psi - phi)` over heading pieces flown from `psi0`.
fn prefix_cos_integral(psi0: f64, turns: &HeadingPieces, phi: f64, until: f64) -> f64 {
    let (mut psi, mut at, mut sum) = (psi0, 0.0, 0.0);
    for &(rate, dur) in turns {
        if until <= at {
            break;
        }
        let h = dur.min(until - at);
        sum += integral(psi - phi, rate, h);
        psi += rate * dur;
        at += dur;
    }
    sum
}

/// The times in `(0, dur)` where `lam + int_0^tau cos(th0 + rate s) ds` vanishes, sorted into
/// `out`; their count. `base` is `integral_base(th0, rate)`.
fn lam_zeros(lam: f64, th0: f64, base: f64, rate: f64, dur: f64, out: &mut [f64; 10]) -> usize {
    let mut n = 0;
    if rate == 0.0 {
        let cs = base;
        if cs != 0.0 {
            let t = -lam / cs;
            if t > 0.0 && t < dur {
                out[0] = t;
                n = 1;
            }
        }
        return n;
    }
    // sin(th0 + rate tau) = sin(th0) - lam rate.
    let q = base - lam * rate;
    if q.abs() > 1.0 {
        return 0;
    }
    let a = q.asin();
    angle_hits(&[a, PI - a], th0, rate, dur, out)
}

/// The times in `(0, dur)` where `cos(th0 + rate tau)` changes sign (constant sign on a
/// straight).
fn cos_zeros(th0: f64, rate: f64, dur: f64, out: &mut [f64; 10]) -> usize {
    if rate == 0.0 {
        return 0;
    }
    angle_hits(&[0.5 * PI, -0.5 * PI], th0, rate, dur, out)
}

/// The times `tau` in `(0, dur)` at which `th0 + rate tau` equals a base angle plus a whole
/// number of turns, sorted into `out` (at most its length less one); their count.
fn angle_hits(bases: &[f64], th0: f64, rate: f64, dur: f64, out: &mut [f64; 10]) -> usize {
    let (lo, hi) = if rate > 0.0 {
        (th0, th0 + rate * dur)
    } else {
        (th0 + rate * dur, th0)
    };
    let mut n = 0;
    // Angles beyond a few turns of the origin are not headings any plan flies.
    if !(lo.abs() < 1e6 && hi.abs() < 1e6) {
        return 0;
    }
    for &b in bases {
        let mut m = ((lo - b) / TAU).ceil();
        for _ in 0..out.len() {
            let ang = b + TAU * m;
            if !(ang < hi) || n >= out.len() - 1 {
                break;
            }
            if ang > lo {
                out[n] = (ang - th0) / rate;
                n += 1;
            }
            m += 1.0;
        }
    }
    out[..n].sort_by(f64::total_cmp);
    n
}

/// Whether a word with a chosen profile ends at a free heading.
pub(super) fn is_free(shape: Shape) -> bool {
    matches!(shape, Shape::Cs(_) | Shape::Sc(_) | Shape::Cc(_))
}

/// The word code of an extremal (as `WORD_NAMES`).
pub(super) fn extremal_code(word: Word) -> u8 {
    let side = |s: i8| u8::from(s < 0);
    match word {
        Word::Csc(1, 1) => 1,
        Word::Csc(-1, -1) => 2,
        Word::Csc(1, -1) => 3,
        Word::Csc(..) => 4,
        Word::Ccc(s) => 5 + side(s),
        Word::Cs(s) => 7 + side(s),
        Word::Cc(s) => 11 + side(s),
        Word::C(s) => 13 + side(s),
        Word::Cccc(s) => 15 + side(s),
    }
}
