//! The words of least-time plans (docs/model.md, "The aircraft model", "Least-time plans"):
//! a heading word (the delay flown straight, then turns at the full rate and straights) and a
//! bang-bang speed profile, both functions of time, flown together in closed form
//! (`kinematics::advance` is exact for a turn while the speed ramps). Each word has two
//! unknowns (the first turn's duration and the total time); the end conditions the word does
//! not meet by construction are two position equations, solved by Newton's method.

use super::speed::{Bang, Profile, Rates};
use crate::kinematics::{advance, State};
use std::f64::consts::TAU;

/// A heading word: up to three pieces after the delay, each a turn sign (+1 left, -1 right)
/// or 0 for a straight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Turn, straight, turn to heading 0 (matched).
    Csc(i8, i8),
    /// Turn, opposite turn, turn to heading 0 (matched).
    Ccc(i8),
    /// Turn, then straight to the slot's position (free heading).
    Cs(i8),
    /// Straight, then a turn that ends on the slot's position (free heading).
    Sc(i8),
    /// Turn, then the opposite turn to the slot's position (free heading).
    Cc(i8),
}

/// One switch to solve: the start (heading, speed), where the slot is in the Earth frame at
/// time `t` (`d + (leader t, 0)`), the speed the plan ends at (None: any), and the model.
#[derive(Clone, Copy, Debug)]
pub struct Problem {
    pub d: [f64; 2],
    pub leader: f64,
    pub psi0: f64,
    pub v0: f64,
    pub v1: Option<f64>,
    pub omega: f64,
    pub delay: f64,
    pub rates: Rates,
    /// `psi0.sin_cos()`: every flight of the problem starts on that heading.
    pub sin_cos0: (f64, f64),
}

/// A solved word: its shape and speed family, the heading pieces `(turn rate, duration)`
/// (the delay first), the speed profile, and its time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solved {
    pub shape: Shape,
    pub bang: Bang,
    /// Whether the speed profile has three phases (its first switch an unknown).
    pub three: bool,
    pub turns: [(f64, f64); 4],
    pub speed: Profile,
    pub time: f64,
    /// The full turns of the closing turn and the unknowns it was solved at (`n` of them;
    /// none for a straight flight): where a nearby switch starts Newton's method.
    pub k: f64,
    pub x: [f64; 3],
    pub n: u8,
}

impl Problem {
    /// The straight flight (speed changes only), where the slot is dead ahead or behind on
    /// the start's heading 0.
    pub(super) fn straight(&self) -> Option<Solved> {
        if self.d[1] != 0.0 || self.psi0 != 0.0 {
            return None;
        }
        let (speed, bang) = match self.v1 {
            Some(v1) => {
                let prof = self.rates.straight(self.v0, v1, self.d[0], self.leader)?;
                (prof, prof_bang(&prof))
            }
            None => {
                let mut best: Option<(Profile, Bang)> = None;
                for bang in [Bang::Rise, Bang::Fall] {
                    if let Some(t) = self.rates.reach_time(self.v0, self.d[0], self.leader, bang) {
                        if best.is_none_or(|(b, _)| t < b.duration()) {
                            best = Some((self.rates.to_bound(self.v0, t, bang), bang));
                        }
                    }
                }
                best?
            }
        };
        // The delay changes nothing here: there is no turn.
        let time = speed.duration();
        Some(Solved {
            shape: Shape::Cs(1),
            bang,
            three: false,
            turns: [(0.0, time), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0)],
            speed,
            time,
            k: 0.0,
            x: [0.0; 3],
            n: 0,
        })
    }

    /// The scale of lengths in this problem: what "zero" is measured against.
    pub fn scale(&self) -> f64 {
        1.0 + self.d[0].abs() + self.d[1].abs() + self.rates.max * self.delay
    }

    /// The start of every flight: the origin, heading `psi0`, speed `v0`.
    pub fn start(&self) -> State {
        State::with_sin_cos(0.0, 0.0, self.psi0, self.v0, self.sin_cos0)
    }

    /// The speed profile of family `bang` lasting `t`.
    fn profile(&self, t: f64, bang: Bang) -> Option<Profile> {
        match self.v1 {
            Some(v1) => self.rates.two_phase(self.v0, v1, t, bang),
            None => (t >= 0.0).then(|| self.rates.to_bound(self.v0, t, bang)),
        }
    }

    /// The heading pieces of `shape` with first turn `d1` and total time `t`, `k` full turns
    /// chosen for the closing turn (matched words). None where a piece would be negative.
    fn turns(&self, shape: Shape, d1: f64, t: f64, k: f64) -> Option<[(f64, f64); 4]> {
        let w = self.omega;
        let rest = t - self.delay;
        let ok = |x: f64| x >= -1e-12 * (1.0 + t);
        let turns = match shape {
            Shape::Csc(s1, s3) => {
                let (s1, s3) = (f64::from(s1), f64::from(s3));
                let psi1 = self.psi0 + s1 * w * d1;
                // Heading 2 pi k at the end.
                let d3 = (TAU * k - psi1) / (s3 * w);
                let d2 = rest - d1 - d3;
                [(0.0, self.delay), (s1 * w, d1), (0.0, d2), (s3 * w, d3)]
            }
            Shape::Ccc(s1) => {
                let s1 = f64::from(s1);
                let d2 = 0.5 * (rest + (self.psi0 - TAU * k) / (s1 * w));
                let d3 = rest - d1 - d2;
                [(0.0, self.delay), (s1 * w, d1), (-s1 * w, d2), (s1 * w, d3)]
            }
            Shape::Cs(s1) => [
                (0.0, self.delay),
                (f64::from(s1) * w, d1),
                (0.0, rest - d1),
                (0.0, 0.0),
            ],
            Shape::Sc(s1) => [
                (0.0, self.delay + d1),
                (f64::from(s1) * w, rest - d1),
                (0.0, 0.0),
                (0.0, 0.0),
            ],
            Shape::Cc(s1) => [
                (0.0, self.delay),
                (f64::from(s1) * w, d1),
                (-f64::from(s1) * w, rest - d1),
                (0.0, 0.0),
            ],
        };
        turns
            .iter()
            .all(|p| ok(p.1))
            .then(|| turns.map(|(r, d)| (r, d.max(0.0))))
    }

    /// Where word `(shape, bang)` with unknowns `x = (d1, t[, tau])` ends, less where the
    /// slot is then (Earth frame); with its pieces. With three unknowns the speed profile has
    /// three phases, and the third equation is the speed's switching condition: the costate
    /// of the speed vanishes at both switches, so `cos(psi - phi)` integrates to zero between
    /// them (`phi` the heading of the straight, the direction of the position costate).
    fn residual(&self, shape: Shape, bang: Bang, k: f64, x: &[f64]) -> Option<([f64; 3], Solved)> {
        let (d1, t) = (x[0], x[1]);
        if !(t >= self.delay && d1 >= -1e-12 * (1.0 + t)) {
            return None;
        }
        let turns = self.turns(shape, d1.max(0.0), t, k)?;
        let three = x.len() == 3;
        let speed = if three {
            match self.v1 {
                Some(v1) => self.rates.three_phase(self.v0, v1, t, x[2], bang)?,
                None => self.rates.dip_to_bound(self.v0, t, x[2], bang)?,
            }
        } else {
            self.profile(t, bang)?
        };
        let finite = |d: &f64| d.is_finite();
        if !(turns.iter().map(|p| &p.1).all(finite) && speed.dur.iter().all(finite)) {
            return None;
        }
        let end = fly(self.start(), &turns, &speed, |_, _, _| {});
        let mut r = [end.x - self.d[0] - self.leader * t, end.y - self.d[1], 0.0];
        if three {
            let phi = self.psi0 + turns[1].0 * turns[1].1;
            let (a, b) = (speed.dur[0], speed.dur[0] + speed.dur[1]);
            r[2] = self.scale() * cos_integral(self.psi0, &turns, phi, a, b);
        }
        Some((
            r,
            Solved {
                shape,
                bang,
                three,
                turns,
                speed,
                time: t,
                k,
                x: [x[0], x[1], x.get(2).copied().unwrap_or(0.0)],
                n: x.len() as u8,
            },
        ))
    }

    /// Newton's method on word `(shape, bang)` from `x0` (2 unknowns, or 3 for a three-phase
    /// speed profile); the solved word when its end is within `tol` of the slot.
    pub fn solve(&self, shape: Shape, bang: Bang, k: f64, x0: &[f64]) -> Option<Solved> {
        let n = x0.len();
        let tol = 1e-10 * self.scale();
        let f = |x: &[f64]| self.residual(shape, bang, k, x);
        let mut x = [0.0; 3];
        x[..n].copy_from_slice(x0);
        let (mut r, mut sol) = f(&x[..n])?;
        let norm = |r: &[f64; 3]| r[..n].iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut before = norm(&r);
        for it in 0..40 {
            if norm(&r) <= tol {
                return Some(sol);
            }
            // Newton converges fast near a root: a residual that has not halved in 8 steps
            // is not near one.
            if it % 8 == 7 {
                if norm(&r) > 0.5 * before {
                    return None;
                }
                before = norm(&r);
            }
            // The Jacobian by one-sided differences (the side that stays feasible).
            let mut jac = [[0.0; 3]; 3];
            for j in 0..n {
                let h = 1e-7 * (1.0 + x[j].abs());
                let mut xp = x;
                xp[j] += h;
                let (rp, step) = match f(&xp[..n]) {
                    Some((rp, _)) => (rp, h),
                    None => {
                        xp[j] = x[j] - h;
                        (f(&xp[..n])?.0, -h)
                    }
                };
                for i in 0..n {
                    jac[i][j] = (rp[i] - r[i]) / step;
                }
            }
            let dx = linear_solve(jac, r, n, 0.0)?;
            // Backtracking: the first step length that lowers the residual.
            let mut lam = 1.0;
            let mut moved = false;
            for _ in 0..30 {
                let mut xn = x;
                for j in 0..n {
                    xn[j] -= lam * dx[j];
                }
                if let Some((rn, sn)) = f(&xn[..n]) {
                    if norm(&rn) < norm(&r) * (1.0 - 1e-4 * lam) || norm(&rn) <= tol {
                        x = xn;
                        r = rn;
                        sol = sn;
                        moved = true;
                        break;
                    }
                }
                lam *= 0.5;
            }
            if !moved {
                return None;
            }
        }
        (norm(&r) <= tol).then_some(sol)
    }
}

/// `J^{-1} r` for the leading `n x n` block (Gaussian elimination with partial pivoting);
/// None where a pivot is not above `tiny` in size (`J` singular).
pub(super) fn linear_solve<const N: usize>(
    mut a: [[f64; N]; N],
    mut b: [f64; N],
    n: usize,
    tiny: f64,
) -> Option<[f64; N]> {
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if !(a[p][c].abs() > tiny && a[p][c].is_finite()) {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for i in c + 1..n {
            let m = a[i][c] / a[c][c];
            let pivot = a[c];
            for (aij, pj) in a[i][c..n].iter_mut().zip(&pivot[c..n]) {
                *aij -= m * pj;
            }
            b[i] -= m * b[c];
        }
    }
    let mut x = [0.0; N];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i][j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    x[..n].iter().all(|v| v.is_finite()).then_some(x)
}

/// `int_a^b cos(psi(t) - phi) dt` along heading pieces `turns` flown from heading `psi0`.
pub(super) fn cos_integral(psi0: f64, turns: &[(f64, f64)], phi: f64, a: f64, b: f64) -> f64 {
    let (mut t, mut psi, mut sum) = (0.0f64, psi0, 0.0);
    for &(rate, dur) in turns {
        let (s, e) = (t.max(a), (t + dur).min(b));
        if e > s {
            let h0 = psi + rate * (s - t) - phi;
            sum += if rate == 0.0 {
                (e - s) * h0.cos()
            } else {
                ((h0 + rate * (e - s)).sin() - h0.sin()) / rate
            };
        }
        t += dur;
        psi += rate * dur;
    }
    sum
}

/// Fly heading pieces `turns` and speed profile `speed` together from `start` (Earth frame),
/// calling `emit(turn, accel, dur)` for each piece of constant turn rate and rate of speed
/// (a jump: `dur` 0, `accel` the jump).
pub fn fly(
    start: State,
    turns: &[(f64, f64)],
    speed: &Profile,
    mut emit: impl FnMut(f64, f64, f64),
) -> State {
    let mut st = start;
    st.v += speed.start_jump;
    if speed.start_jump != 0.0 {
        emit(0.0, speed.start_jump, 0.0);
    }
    let (mut i, mut j) = (0usize, 0usize);
    let (mut ti, mut tj) = (turns.first().map_or(0.0, |p| p.1), speed.dur[0]);
    while i < turns.len() && j < speed.dur.len() {
        // Durations beyond the float range (an absurd delay) are NaN here: no flight.
        if !(ti.is_finite() && tj.is_finite()) {
            break;
        }
        let h = ti.min(tj);
        if h > 0.0 {
            st = advance(&st, turns[i].0, speed.rate[j], h);
            emit(turns[i].0, speed.rate[j], h);
        }
        ti -= h;
        tj -= h;
        if ti <= 0.0 {
            i += 1;
            ti = turns.get(i).map_or(0.0, |p| p.1);
        }
        if tj <= 0.0 {
            j += 1;
            tj = speed.dur.get(j).copied().unwrap_or(0.0);
        }
    }
    // Whatever heading time is left is flown at the speed reached (the profile's last hold).
    while i < turns.len() {
        if ti > 0.0 {
            st = advance(&st, turns[i].0, 0.0, ti);
            emit(turns[i].0, 0.0, ti);
        }
        i += 1;
        ti = turns.get(i).map_or(0.0, |p| p.1);
    }
    if speed.end_jump != 0.0 {
        st.v += speed.end_jump;
        emit(0.0, speed.end_jump, 0.0);
    }
    st
}

/// The root of `at`'s first number between `t0` and `t1` (values `g0`, `g1` of opposite
/// signs) by the secant method kept inside the bracket, with the guess it gives there.
pub(super) fn secant(
    at: &impl Fn(f64) -> Option<(f64, f64, [f64; 2])>,
    mut t0: f64,
    mut g0: f64,
    mut t1: f64,
    mut g1: f64,
) -> Option<(f64, [f64; 2])> {
    let mut best = None;
    for _ in 0..12 {
        let mut t = t1 - g1 * (t1 - t0) / (g1 - g0);
        if !(t > t0.min(t1) && t < t0.max(t1)) {
            t = 0.5 * (t0 + t1);
        }
        let (g, k, x) = at(t)?;
        best = Some((k, x));
        if g.abs() <= 1e-9 * t {
            break;
        }
        if (g > 0.0) == (g1 > 0.0) {
            (t1, g1) = (t, g);
            g0 *= 0.5;
        } else {
            (t0, g0) = (t1, g1);
            (t1, g1) = (t, g);
        }
    }
    best
}

/// The family of a two-phase profile: Rise when it first speeds up (or holds at the top).
fn prof_bang(p: &Profile) -> Bang {
    if p.rate[0] < 0.0 || p.start_jump < 0.0 {
        Bang::Fall
    } else {
        Bang::Rise
    }
}
