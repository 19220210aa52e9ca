//! The tight certified lower bound (docs/model.md, "Lower bounds"): the fan test of `bound`
//! with a branch and bound over the heading at interior times.
//!
//! The fan test sees only the convex hull of what is reachable at `T`; for slots behind the
//! least-time flight is a weave, and the hull holds points no weave reaches. Pinning the
//! heading at a time `t_k` into `[a_k, b_k]` also bounds it nearby (the turn rate is at most
//! `omega_max`, after the delay), which shrinks the headings the fan may use around `t_k`.
//! A time interval is excluded when every branch of the pins is excluded (or cannot be
//! flown); a branch that is neither, once its widest pin is narrower than `MIN_PIN`, or once
//! the budget of tests is spent, leaves the interval open. Per-piece speed caps let the
//! speed jump between its ceiling and floor; along the directions closest to excluding, the
//! speed profile is solved exactly over the pieces' mean speeds (`chain`). Every step only
//! enlarges what is reachable, so the bound never exceeds the time of a flyable plan.

use super::aircraft::{Aircraft, StartState};
use super::bound::{speed_caps, Arc, Fan, DIRS};
use super::chain::Chain;
use crate::turn::Heading;
use std::f64::consts::{PI, TAU};

/// Quadrature pieces before the interval's start and on the interval.
const BEFORE: usize = 192;
const TAIL: usize = 4;
const PIECES: usize = BEFORE + TAIL;
/// Pins at `k ta / (PINS + 1)`, piece boundaries.
const PINS: usize = 7;
/// Tests of one interval, the narrowest pin split (rad), and the resolution of the search
/// (a share of the bound).
const BUDGET: usize = 1000;
const MIN_PIN: f64 = 1e-3;
const RESOLUTION: f64 = 1e-3;
/// The directions of a test that also get the exact speed profile: those the caps leave
/// closest to excluding.
const EXACT: usize = 4;

/// The pins of a branch: each pin's heading interval (unwrapped, rad).
#[derive(Clone, Copy)]
struct Pins {
    a: [f64; PINS],
    b: [f64; PINS],
}

/// What a time interval `[ta, tb]` fixes: the pieces, their speed caps and heading arcs
/// without pins, and each piece's turning-time distance to each pin.
struct Interval<'a> {
    ac: &'a Aircraft,
    fan: &'a Fan,
    matched: bool,
    psi0: f64,
    tb: f64,
    dt: [f64; PIECES],
    tail: [bool; PIECES],
    hi: [f64; PIECES],
    lo: [f64; PIECES],
    /// The start arc's half width at the piece's end, and the end arc's radius at its start.
    reach_start: [f64; PIECES],
    reach_end: [f64; PIECES],
    /// The pins' times (turning time: the delay counts as no turn) and distances.
    pin_t: [f64; PINS],
    dist: [[f64; PINS]; PIECES],
    target: [f64; DIRS],
    slack: f64,
    tests: usize,
    /// The rise and fall of the mean speed from one piece before the interval to the next
    /// (None: no rate limit, the caps are exact), each piece's best alignment with each
    /// direction, and the speed chain's work space.
    steps: Option<(f64, f64)>,
    best: Vec<[f64; DIRS]>,
    chain: Chain,
}

impl<'a> Interval<'a> {
    fn new(
        ac: &'a Aircraft,
        fan: &'a Fan,
        (d, start): ([f64; 2], &StartState),
        ta: f64,
        tb: f64,
    ) -> Self {
        let matched = ac.heading() == Heading::Matched;
        let turning = |t: f64| t.max(ac.delay);
        let mut iv = Interval {
            ac,
            fan,
            matched,
            psi0: start.heading,
            tb,
            dt: [0.0; PIECES],
            tail: [false; PIECES],
            hi: [0.0; PIECES],
            lo: [0.0; PIECES],
            reach_start: [0.0; PIECES],
            reach_end: [0.0; PIECES],
            pin_t: [0.0; PINS],
            dist: [[0.0; PINS]; PIECES],
            target: [0.0; DIRS],
            slack: 1e-9 * (d[0].abs() + d[1].abs() + ac.max * tb),
            tests: 0,
            steps: match (ac.accel, ac.decel) {
                (Some(u), Some(dn)) => Some((u * ta / BEFORE as f64, dn * ta / BEFORE as f64)),
                _ => None,
            },
            best: vec![[0.0; DIRS]; BEFORE],
            chain: Chain::default(),
        };
        for k in 0..PINS {
            iv.pin_t[k] = turning(ta * (k + 1) as f64 / (PINS + 1) as f64);
        }
        for j in 0..PIECES {
            let (s, e) = if j < BEFORE {
                (
                    ta * j as f64 / BEFORE as f64,
                    ta * (j + 1) as f64 / BEFORE as f64,
                )
            } else {
                let k = (j - BEFORE) as f64;
                let m = TAIL as f64;
                (ta + (tb - ta) * k / m, ta + (tb - ta) * (k + 1.0) / m)
            };
            iv.dt[j] = e - s;
            iv.tail[j] = j >= BEFORE;
            let (hi, lo) = speed_caps(ac, start.speed, 0.5 * (s + e), tb);
            iv.hi[j] = hi;
            iv.lo[j] = lo.max(0.0);
            iv.reach_start[j] = ac.omega * (e - ac.delay).max(0.0);
            iv.reach_end[j] = ac.omega * (tb - s);
            for k in 0..PINS {
                iv.dist[j][k] = (turning(s) - iv.pin_t[k])
                    .abs()
                    .max((turning(e) - iv.pin_t[k]).abs());
            }
        }
        for k in 0..DIRS {
            iv.target[k] = fan.cos[k] * d[0] + fan.sin[k] * d[1];
        }
        iv
    }

    /// The heading interval `[a, b]` shrunk to the hull of its meeting with the headings
    /// within `r` of a whole turn (matched: back to the leader's by the end).
    fn end_clip(a: f64, b: f64, r: f64) -> (f64, f64) {
        if r >= PI {
            return (a, b);
        }
        let first = ((a - r) / TAU).ceil();
        let last = ((b + r) / TAU).floor();
        (a.max(TAU * first - r), b.min(TAU * last + r))
    }

    /// The pins of the root (each within reach of the start, and of the end when matched),
    /// tightened by one another: None when no heading profile meets them.
    fn root(&self) -> Option<Pins> {
        let mut p = Pins {
            a: [0.0; PINS],
            b: [0.0; PINS],
        };
        for k in 0..PINS {
            let h = self.ac.omega * (self.pin_t[k] - self.ac.delay).max(0.0);
            p.a[k] = self.psi0 - h;
            p.b[k] = self.psi0 + h;
        }
        self.propagate(p)
    }

    /// Pins tightened by the turn rate between them (and the end), three rounds.
    fn propagate(&self, mut p: Pins) -> Option<Pins> {
        let w = self.ac.omega;
        for _ in 0..3 {
            for k in 0..PINS {
                for j in 0..PINS {
                    let gap = w * (self.pin_t[k] - self.pin_t[j]).abs();
                    p.a[k] = p.a[k].max(p.a[j] - gap);
                    p.b[k] = p.b[k].min(p.b[j] + gap);
                }
                if self.matched {
                    let r = w * (self.tb - self.pin_t[k]);
                    (p.a[k], p.b[k]) = Self::end_clip(p.a[k], p.b[k], r);
                }
            }
        }
        (0..PINS).all(|k| p.a[k] <= p.b[k] + 1e-12).then_some(p)
    }

    /// The largest shortfall, over the fan, of the reachable closing on the slot against the
    /// displacement (> 0: no flight ends in the interval); infinite when some piece before
    /// the interval has no heading the pins allow.
    fn margin(&mut self, pins: Option<&Pins>) -> f64 {
        self.tests += 1;
        let w = self.ac.omega;
        // The closing before the interval and on it, each direction on its own.
        let mut reach = [0.0f64; DIRS];
        let mut tail = [0.0f64; DIRS];
        for j in 0..PIECES {
            let (mut lo, mut hi) = (
                self.psi0 - self.reach_start[j],
                self.psi0 + self.reach_start[j],
            );
            if let Some(p) = pins {
                for k in 0..PINS {
                    lo = lo.max(p.a[k] - w * self.dist[j][k]);
                    hi = hi.min(p.b[k] + w * self.dist[j][k]);
                }
            }
            if lo > hi + 1e-12 {
                if self.tail[j] {
                    continue;
                }
                return f64::INFINITY;
            }
            // The headings of the piece: [lo, hi], and within the end arc of a whole turn.
            let mut arcs: [Option<Arc>; 4] = [None; 4];
            let r = self.reach_end[j];
            if !self.matched || r >= PI {
                arcs[0] = Some(arc(lo, hi));
            } else {
                let first = ((lo - r) / TAU).floor() as i64;
                let last = ((hi + r) / TAU).ceil() as i64;
                let mut m = 0;
                for n in first..=last {
                    let (l, u) = (lo.max(TAU * n as f64 - r), hi.min(TAU * n as f64 + r));
                    if l <= u && m < arcs.len() {
                        arcs[m] = Some(arc(l, u));
                        m += 1;
                    } else if l <= u {
                        // More parts than kept: their hull is still every heading allowed.
                        arcs = [Some(arc(lo, hi)), None, None, None];
                        break;
                    }
                }
                if m == 0 {
                    // No heading of the piece reaches the end: this branch cannot be flown.
                    if self.tail[j] {
                        continue;
                    }
                    return f64::INFINITY;
                }
            }
            let dt = self.dt[j];
            let (fast, slow) = (self.hi[j] * dt, self.lo[j] * dt);
            let lead = self.ac.leader * dt;
            for (k, r) in reach.iter_mut().enumerate() {
                let (c, s) = (self.fan.cos[k], self.fan.sin[k]);
                let best = arcs
                    .iter()
                    .flatten()
                    .map(|a| a.best_cos(c, s))
                    .fold(-1.0f64, f64::max);
                let rate = if best >= 0.0 {
                    fast * best
                } else {
                    slow * best
                } - lead * c;
                if self.tail[j] {
                    tail[k] += rate.max(0.0);
                } else {
                    *r += rate;
                    self.best[j][k] = best;
                }
            }
        }
        let mut margins = [0.0f64; DIRS];
        for k in 0..DIRS {
            margins[k] = self.target[k] - reach[k] - tail[k] - self.slack;
        }
        let caps = margins.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        let Some((rise, fall)) = self.steps else {
            return caps;
        };
        if caps > 0.0 {
            return caps;
        }
        // The directions closest to excluding, with the speed profile solved along each.
        let mut order: [usize; DIRS] = std::array::from_fn(|k| k);
        order.select_nth_unstable_by(EXACT - 1, |&x, &y| margins[y].total_cmp(&margins[x]));
        let mut best = caps;
        let mut weights = [0.0f64; BEFORE];
        for &k in &order[..EXACT] {
            for (j, wj) in weights.iter_mut().enumerate() {
                *wj = self.best[j][k] * self.dt[j];
            }
            let speed =
                self.chain
                    .best(&weights, &self.lo[..BEFORE], &self.hi[..BEFORE], rise, fall);
            let lead: f64 =
                self.ac.leader * self.fan.cos[k] * self.dt[..BEFORE].iter().sum::<f64>();
            best = best.max(self.target[k] - (speed - lead) - tail[k] - self.slack);
        }
        best
    }

    /// Whether no flight ends in the interval: the plain fan test, then the branches of the
    /// pins depth first (the closer call first), each split at its widest pin.
    fn excluded(&mut self) -> bool {
        if self.margin(None) > 0.0 {
            return true;
        }
        let Some(root) = self.root() else {
            return true;
        };
        let mut stack = vec![root];
        while let Some(p) = stack.pop() {
            let k = (0..PINS)
                .max_by(|&i, &j| (p.b[i] - p.a[i]).total_cmp(&(p.b[j] - p.a[j])))
                .expect("pins");
            if p.b[k] - p.a[k] < MIN_PIN {
                return false;
            }
            let mid = 0.5 * (p.a[k] + p.b[k]);
            let mut open: Vec<(f64, Pins)> = Vec::with_capacity(2);
            for half in [(p.a[k], mid), (mid, p.b[k])] {
                let mut child = p;
                (child.a[k], child.b[k]) = half;
                let Some(child) = self.propagate(child) else {
                    continue;
                };
                if self.tests >= BUDGET {
                    return false;
                }
                let m = self.margin(Some(&child));
                if m <= 0.0 {
                    open.push((m, child));
                }
            }
            // The smaller margin is popped first: a branch that stays open ends the search.
            open.sort_by(|x, y| y.0.total_cmp(&x.0));
            stack.extend(open.into_iter().map(|(_, c)| c));
        }
        true
    }
}

/// The arc of headings from `lo` to `hi`.
fn arc(lo: f64, hi: f64) -> Arc {
    let c = 0.5 * (lo + hi);
    Arc::new(c.sin_cos(), 0.5 * (hi - lo))
}

/// The tight bound of the horizontal leader-frame displacement `d` from `start`, at least
/// `from` (a certified bound: every earlier time is excluded) and at most `plan` (the time of
/// a flyable plan): end-time intervals after the last excluded one are tested, the step
/// doubled after each excluded and halved after each open one, down to `RESOLUTION` of the
/// bound.
pub fn tight_bound(ac: &Aircraft, d: [f64; 2], start: &StartState, from: f64, plan: f64) -> f64 {
    if !(plan > from && from >= 0.0) {
        return from.min(plan).max(0.0);
    }
    let fan = Fan::new();
    let mut lower = from;
    let floor = 1e-3 * plan;
    let mut step = 0.02 * lower.max(floor);
    let tol = RESOLUTION * lower.max(floor);
    while lower < plan && step >= tol {
        let end = (lower + step).min(plan);
        let mut iv = Interval::new(ac, &fan, (d, start), lower, end);
        if iv.excluded() {
            lower = end;
            step *= 2.0;
        } else {
            step *= 0.5;
        }
    }
    lower.min(plan)
}

/// The plan's bound made tight: [`tight_bound`] of its horizontal displacement, from the
/// plan's own bound (a bound of the switch, so of every time the horizontal flight can end)
/// up to its time.
pub fn tightened(ac: &Aircraft, d: &[f64], start: &StartState, plan: &super::Plan) -> f64 {
    tight_bound(ac, [d[0], d[1]], start, plan.bound, plan.time).max(plan.bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_clip_keeps_the_headings_within_reach_of_a_whole_turn() {
        // [1, 7] rad within 0.5 of a multiple of 2 pi: [2 pi - 0.5, 2 pi + 0.5].
        let (a, b) = Interval::end_clip(1.0, 7.0, 0.5);
        assert!((a - (TAU - 0.5)).abs() < 1e-12 && (b - (TAU + 0.5)).abs() < 1e-12);
        // Nothing to clip with half a turn of reach.
        assert_eq!(Interval::end_clip(1.0, 2.0, PI), (1.0, 2.0));
        // No multiple in reach: empty (a > b).
        let (a, b) = Interval::end_clip(1.0, 2.0, 0.5);
        assert!(a > b);
    }

    #[test]
    fn the_tight_bound_lies_between_the_fast_bound_and_the_plan() {
        let ac = crate::flight::fixed_wing();
        for d in [[-60.0, 0.0], [-20.0, 15.0], [30.0, -10.0]] {
            let p = ac.plan(&d).unwrap();
            let t = tightened(&ac, &d, &ac.slot_state(), &p);
            assert!(
                p.bound <= t && t <= p.time,
                "{d:?}: {} {t} {}",
                p.bound,
                p.time
            );
        }
        // Straight behind the fast bound is far below the weave; the tight one is not.
        let d = [-60.0, 0.0];
        let p = ac.plan(&d).unwrap();
        let t = tightened(&ac, &d, &ac.slot_state(), &p);
        assert!(
            t > 1.05 * p.bound && t > 0.95 * p.time,
            "{} {t} {}",
            p.bound,
            p.time
        );
    }
}
