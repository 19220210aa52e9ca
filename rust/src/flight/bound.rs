//! A certified lower bound on the least switch time of the aircraft model (docs/model.md,
//! "The aircraft model", "Lower bounds").
//!
//! At time `t` of a switch that ends at `T`, the heading is within `Psi(t)` of the leader's
//! (it starts there, turns at most at `omega_max` once the delay has passed, and for matched
//! heading must be back by `T`), and the speed within `[V_lo(t), V_hi(t)]` (the envelope, the
//! acceleration from the slot speed, and for matched heading back to it by `T`). So for every
//! unit vector `u`, `u . D(T) <= int_0^T max { u . V (cos psi, sin psi) } dt`, where `D(T)` is
//! the Earth displacement to the slot at `T`. A time interval `[T_a, T_b]` is excluded when one
//! of a fan of directions violates an upper estimate of that inequality valid for every `T` in
//! it (each quantity taken at its most permissive over the interval, the integrand over each
//! piece of a quadrature at its largest). The bound is the start of the first interval that
//! cannot be excluded, found by halving. Every relaxation only enlarges what is reachable, so
//! the bound never exceeds the time of any flyable plan, including plans of a smaller
//! envelope.

use super::aircraft::{Aircraft, StartState};
use crate::turn::Heading;
use std::f64::consts::PI;

/// Directions of the fan (angles `k pi / FAN` from the leader's heading, all the way round:
/// a start off the slot state breaks the mirror symmetry), quadrature pieces, and the
/// halvings and tests spent on one bound.
const FAN: usize = 24;
pub(super) const DIRS: usize = 2 * FAN;
const PIECES: usize = 48;
const DEPTH: u32 = 11;
const TESTS: usize = 160;

pub(super) struct Fan {
    pub(super) cos: [f64; DIRS],
    pub(super) sin: [f64; DIRS],
}

impl Fan {
    pub(super) fn new() -> Self {
        let mut f = Fan {
            cos: [0.0; DIRS],
            sin: [0.0; DIRS],
        };
        for k in 0..DIRS {
            let a = k as f64 * PI / FAN as f64;
            let (s, c) = a.sin_cos();
            f.cos[k] = c;
            f.sin[k] = s;
        }
        f
    }
}

/// The bound for the horizontal leader-frame displacement `d`, searched up to `plan` (the
/// time of a flyable plan, which it can never exceed).
pub fn lower_bound(ac: &Aircraft, d: [f64; 2], start: &StartState, plan: f64) -> f64 {
    if !(plan > 0.0) {
        return 0.0;
    }
    // No Earth velocity is faster than max_speed: the straight-line time.
    let speeds = crate::motion::Speeds::new(ac.leader, ac.max, None).expect("validated");
    let mut straight = speeds.move_time(&d);
    // A matched plan ends at the slot speed: it lasts at least the speed change.
    if ac.heading() == crate::turn::Heading::Matched {
        straight = straight.max(ac.speed_rates().change_time(start.speed, ac.slot_speed()));
    }
    let straight = straight.min(plan);
    let mut search = Search {
        ac,
        fan: Fan::new(),
        d,
        start,
        start_sin_cos: start.heading.sin_cos(),
        tests: 0,
        hint: 0,
    };
    let mut first = |a: f64, b: f64| search.first_open(a, b, DEPTH);
    // Eight intervals up to the plan, each halved while it can be excluded in part.
    let n = 8;
    let mut found = plan;
    for k in 0..n {
        let a = straight + (plan - straight) * k as f64 / n as f64;
        let b = straight + (plan - straight) * (k + 1) as f64 / n as f64;
        if let Some(t) = first(a, b) {
            found = t;
            break;
        }
    }
    if ac.heading() == Heading::Matched {
        found = found.max(dubins_bound(ac, d, start, found, plan));
    }
    found.min(plan)
}

/// The Dubins bound of a matched switch, at least `from`: every path the aircraft flies has
/// curvature at most `omega_max / min_speed` (the delay's straight included), so it is at
/// least as long as the Dubins path at that radius from the start's pose to the slot's
/// Earth pose at `T` (heading 0), `D(T)`; and it is at most as long as the farthest the
/// speed limits fly in `T` and end at the slot speed, `S(T)`. `g(T) = D(T) - S(T)` is
/// non-increasing: a straight of `V_l dt` reaches the slot's pose at `T + dt` from its pose
/// at `T`, so `D` grows by at most `V_l dt`, and `S` by at least the slot speed's `dt`, which
/// is at least `V_l`. So every `T` with `g(T) > 0` is a lower bound, and halving finds the
/// first `T` where `g` is not positive to 1e-9 of the plan.
fn dubins_bound(ac: &Aircraft, d: [f64; 2], start: &StartState, from: f64, plan: f64) -> f64 {
    let rates = ac.speed_rates();
    let (v0, v1) = (start.speed, ac.slot_speed());
    let radius = ac.min / ac.omega;
    let gap = |t: f64| -> Option<f64> {
        let reach = rates
            .two_phase(v0, v1, t, super::speed::Bang::Rise)?
            .distance(v0);
        let end = [d[0] + ac.leader * t, d[1]];
        let length = if radius > 0.0 {
            let q0 = dubins_paths::f64::PosRot::from([0.0, 0.0, start.heading]);
            let q1 = dubins_paths::f64::PosRot::from([end[0], end[1], 0.0]);
            dubins_paths::f64::DubinsPath::shortest_from(q0, q1, radius)
                .ok()?
                .length()
        } else {
            end[0].hypot(end[1])
        };
        // Rounding of the path's length: a margin of 1e-9 of the scale.
        Some(length - reach - 1e-9 * (1.0 + length + reach))
    };
    // `from` is a bound already; a gap that is not positive there adds nothing.
    if !gap(from).is_some_and(|g| g > 0.0) {
        return from;
    }
    let (mut lo, mut hi) = (from, plan);
    if gap(hi).is_some_and(|g| g > 0.0) {
        // Only rounding can put a flyable plan's time here: keep the plan's.
        return from;
    }
    while hi - lo > 1e-9 * plan {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            break;
        }
        if gap(mid).is_some_and(|g| g > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// One bound's search: the switch, the fan, and what the tests so far have learnt.
struct Search<'a> {
    ac: &'a Aircraft,
    fan: Fan,
    d: [f64; 2],
    start: &'a StartState,
    /// The start heading's sine and cosine (the centre of every piece's first arc).
    start_sin_cos: (f64, f64),
    tests: usize,
    /// The direction that excluded last: tried first, as neighbouring intervals are mostly
    /// excluded by the same one.
    hint: usize,
}

impl Search<'_> {
    /// The start of the first part of `[a, b]` that cannot be excluded (None: all of it is).
    fn first_open(&mut self, a: f64, b: f64, depth: u32) -> Option<f64> {
        if self.tests >= TESTS {
            return Some(a);
        }
        self.tests += 1;
        if self.excluded(a, b) {
            return None;
        }
        if depth == 0 {
            return Some(a);
        }
        let m = 0.5 * (a + b);
        if !(m > a && m < b) {
            return Some(a);
        }
        self.first_open(a, m, depth - 1)
            .or_else(|| self.first_open(m, b, depth - 1))
    }
}

/// An arc of headings (within `half` of a centre) in the form the fan's directions test
/// against it without a transcendental call: the centre's cosine and sine, and the half
/// width's.
#[derive(Clone, Copy)]
pub(super) struct Arc {
    centre: (f64, f64),
    half: (f64, f64),
    full: bool,
}

impl Arc {
    /// The arc of half width `half` around the heading of sine and cosine `(s, c)`.
    pub(super) fn new((s, c): (f64, f64), half: f64) -> Self {
        let full = half >= PI;
        // A full arc never looks at its width.
        let (hs, hc) = if full { (0.0, -1.0) } else { half.sin_cos() };
        Arc {
            centre: (c, s),
            half: (hc, hs),
            full,
        }
    }

    /// The cosine of the least angle between the direction `(cos, sin)` and a heading of the
    /// arc (1 inside it): with `off` the angle from the centre, `cos(|off| - half)` once
    /// `|off|` exceeds `half`, by the angle-difference formula.
    pub(super) fn best_cos(&self, cos: f64, sin: f64) -> f64 {
        if self.full {
            return 1.0;
        }
        let (cc, cs) = self.centre;
        let off_cos = cos * cc + sin * cs;
        let off_sin = (sin * cc - cos * cs).abs();
        let (hc, hs) = self.half;
        if off_cos >= hc {
            1.0
        } else {
            (off_cos * hc + off_sin * hs).max(-1.0)
        }
    }
}

/// One quadrature piece of `Search::excluded`: its speed ceiling and floor times its length,
/// its length, whether it is after `ta`, and the arcs of headings it can fly.
#[derive(Clone, Copy)]
struct Piece {
    hi: f64,
    lo: f64,
    dt: f64,
    tail: bool,
    from: Arc,
    to: Arc,
}

impl Search<'_> {
    /// Whether no switch can end at any `T` in `[ta, tb]`: along some direction `u`, the
    /// closing speed on the slot integrated up to `T` falls short of `u . d` for every such
    /// `T` (up to `ta` as it is, from `ta` to `tb` only where it is positive).
    fn excluded(&mut self, ta: f64, tb: f64) -> bool {
        let (ac, fan, d, start) = (self.ac, &self.fan, self.d, self.start);
        let matched = ac.heading == Heading::Matched;
        let v0 = start.speed;
        // Quadrature pieces: [0, ta] and [ta, tb], at least one each.
        let before = ((PIECES as f64 * ta / tb).round() as usize).clamp(1, PIECES - 1);
        let none = Arc::new((0.0, 1.0), PI);
        let mut pieces = [Piece {
            hi: 0.0,
            lo: 0.0,
            dt: 0.0,
            tail: false,
            from: none,
            to: none,
        }; PIECES];
        let mut count = 0;
        for j in 0..PIECES {
            let (s, e, tail) = if j < before {
                (
                    ta * j as f64 / before as f64,
                    ta * (j + 1) as f64 / before as f64,
                    false,
                )
            } else {
                let k = (j - before) as f64;
                let m = (PIECES - before) as f64;
                (ta + (tb - ta) * k / m, ta + (tb - ta) * (k + 1.0) / m, true)
            };
            let dt = e - s;
            if !(dt > 0.0) {
                continue;
            }
            // The largest heading error anywhere on the piece, for any T <= tb: within
            // omega (t - T_d)+ of the start's heading and (matched) omega (T - t) of the
            // slot's.
            let from_start = ac.omega * (e - ac.delay).max(0.0);
            let to_end = ac.omega * (tb - s);
            let (hi, lo) = speed_caps(ac, v0, 0.5 * (s + e), tb);
            pieces[count] = Piece {
                hi: hi * dt,
                lo: lo.max(0.0) * dt,
                dt,
                tail,
                from: Arc::new(self.start_sin_cos, from_start),
                to: Arc::new((0.0, 1.0), to_end),
            };
            count += 1;
        }
        let pieces = &pieces[..count];
        let scale = d[0].abs() + d[1].abs() + ac.max * tb;
        // Each direction on its own, from the last one that excluded round the fan: the
        // first that excludes settles it.
        for k in (0..DIRS).map(|i| (self.hint + i) % DIRS) {
            let (cos, sin) = (fan.cos[k], fan.sin[k]);
            let target = cos * d[0] + sin * d[1];
            let mut reach = 0.0;
            for p in pieces {
                // The best alignment with the direction that either arc allows (each arc
                // holds every reachable heading, so the smaller of the two is still an upper
                // estimate).
                let mut c = p.from.best_cos(cos, sin);
                if matched {
                    c = c.min(p.to.best_cos(cos, sin));
                }
                // Closing speed on the slot along the direction (the slot moves at V_l e_x).
                let rate = if c >= 0.0 { p.hi * c } else { p.lo * c } - ac.leader * cos * p.dt;
                if p.tail {
                    reach += rate.max(0.0);
                    // The tail only adds: this direction cannot exclude any more.
                    if !(reach + 1e-9 * scale < target) {
                        break;
                    }
                } else {
                    reach += rate;
                }
            }
            if reach + 1e-9 * scale < target {
                self.hint = k;
                return true;
            }
        }
        false
    }
}

/// The speed ceiling and floor at time `mid` of a switch ending by `tb`, from `v0`: the
/// envelope, the ramps from `v0` and, matched, back to the slot speed by `tb`. The ceiling
/// min(V_max, V_0 + up t, V_1 + down (T - t)) is concave and the floor convex: at a piece's
/// midpoint the rule over-estimates the integral of the one and under-estimates the other's
/// (Jensen).
pub(super) fn speed_caps(ac: &Aircraft, v0: f64, mid: f64, tb: f64) -> (f64, f64) {
    let (mut hi, mut lo) = (ac.max, ac.min);
    if let (Some(u), Some(dn)) = (ac.accel, ac.decel) {
        hi = hi.min(v0 + u * mid);
        lo = lo.max(v0 - dn * mid);
        if ac.heading == Heading::Matched {
            let v1 = ac.slot_speed();
            hi = hi.min(v1 + dn * (tb - mid));
            lo = lo.max(v1 - u * (tb - mid));
        }
    }
    (hi, lo)
}
