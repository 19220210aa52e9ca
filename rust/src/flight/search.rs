//! The fallback search of the aircraft planner (docs/model.md, "The aircraft model",
//! "Least-time plans"): for the switches the least-time words do not solve (small wiggles
//! whose speed profile is not two-phase), a plan of three phases, each flyable by
//! construction, from the slot state:
//! 1. straight on the leader's heading, the speed ramping at full rate from the slot speed to
//!    a turning speed `V_c` (and on at `V_c` until the delay has passed: no turn before it);
//! 2. a Dubins word flown at `V_c` on circles of radius `V_c / omega_max` to a point on the
//!    slot's line, heading 0 (matched) or to the slot itself (free heading: LS, RS);
//! 3. the least-time straight speed profile that takes up the rest of the shift.
//!
//! Speeds change at the smaller of the two rates. The search is over the turning speed and
//! the point where phase 2 ends.

use super::aircraft::{Aircraft, Segment};
use super::pieces::{split_at, Pieces};
use super::profile::{
    exact_length, free_end, least_time, round_trip, round_trip_reach, still, Profile,
};
use crate::turn::{length, word, Heading, Piece};

/// Where phase 1 ends: its ramp time, its whole duration and its length.
#[derive(Clone, Copy, Debug)]
struct Start {
    ramp: f64,
    time: f64,
    length: f64,
}

/// A horizontal candidate plan before it is written as pieces.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    time: f64,
    word: u8,
    vc: f64,
    start: Start,
    pieces: [Piece; 3],
    /// The straight before phase 2's turns (SL, SR; else empty), in relative speed.
    first: Profile,
    /// Phase 3 in relative speed `w = V - V_l` from `V_c - V_l`.
    last: Profile,
    /// Whether the plan ends at the slot speed (matched plans do; free ones end at the peak).
    slot_speed_end: bool,
}

impl Aircraft {
    /// Relative-speed bounds `[V_min - V_l, V_max - V_l]`.
    fn w_bounds(&self) -> (f64, f64) {
        (self.min - self.leader, self.max - self.leader)
    }

    /// Phase 1 for turning speed `vc`.
    fn start(&self, vc: f64) -> Start {
        let v0 = self.slot_speed();
        let ramp = self.search_accel().map_or(0.0, |a| (vc - v0).abs() / a);
        let time = ramp.max(self.delay);
        let length = 0.5 * (v0 + vc) * ramp + vc * (time - ramp);
        Start { ramp, time, length }
    }

    /// The turning speeds tried: a grid over the envelope (turning needs a speed > 0) and the
    /// slot speed.
    fn turn_speeds(&self) -> Vec<f64> {
        let lo = self.turn_floor();
        if self.max - lo <= 1e-12 * self.max {
            return vec![self.max];
        }
        let mut out: Vec<f64> = (0..SPEEDS)
            .map(|k| lo + (self.max - lo) * k as f64 / (SPEEDS - 1) as f64)
            .collect();
        let v0 = self.slot_speed();
        if v0 > lo && v0 < self.max {
            out.push(v0);
        }
        // A top speed far above the slot speed: the low speeds get a grid of their own.
        let top = self.low_top();
        if self.max > top {
            out.extend((0..SPEEDS).map(|k| lo + (top - lo) * k as f64 / (SPEEDS - 1) as f64));
        }
        out
    }

    /// The top of the low speeds' own grid (see [`Aircraft::turn_speeds`]).
    fn low_top(&self) -> f64 {
        4.0 * self.slot_speed().max(self.turn_floor())
    }

    /// How far around a coarse turning speed `v` golden sections search: one step of the
    /// grid it came from.
    fn refine_span(&self, v: f64, v_lo: f64, uniform: f64) -> f64 {
        let top = self.low_top();
        if self.max > top && v <= top {
            (top - v_lo) / (SPEEDS - 1) as f64
        } else {
            uniform
        }
    }

    /// The slowest turning speed tried: turning needs a speed above 0, and the slot speed is
    /// always among the speeds tried (a top speed far above it must not lift them all).
    fn turn_floor(&self) -> f64 {
        let slot = self.slot_speed();
        let low = 0.02 * self.max;
        self.min.max(if slot > 0.0 { low.min(slot) } else { low })
    }

    /// The least-time horizontal plan for the leader-frame displacement `d`.
    fn search_horizontal(&self, d: [f64; 2]) -> Result<Candidate, ()> {
        let matched = self.best_matched(d);
        let best = match self.heading {
            Heading::Matched => matched,
            Heading::Free => {
                let free = self.best_free(d, matched.map_or(f64::INFINITY, |c| c.time));
                match (matched, free) {
                    (Some(m), Some(f)) if prefer(&f, &m) => Some(f),
                    (m, f) => m.or(f),
                }
            }
        };
        best.ok_or(())
    }

    /// Straight ahead or behind: the speed profile alone, ending at the slot speed
    /// (`matched`) or at any speed.
    fn search_straight(&self, d: [f64; 2], matched: bool) -> Option<Candidate> {
        if d[1] != 0.0 {
            return None;
        }
        let w0 = self.slot_speed() - self.leader;
        let (lo, hi) = self.w_bounds();
        let last = if matched {
            least_time(w0, w0, d[0], lo, hi, self.search_accel())?
        } else {
            free_end(w0, d[0], lo, hi, self.search_accel())?
        };
        Some(Candidate {
            time: last.duration(),
            word: 0,
            vc: self.slot_speed(),
            start: Start {
                ramp: 0.0,
                time: 0.0,
                length: 0.0,
            },
            pieces: [Piece::default(); 3],
            first: still(self.slot_speed() - self.leader),
            last,
            slot_speed_end: matched,
        })
    }

    /// A matched candidate with word `w` (0..8 of `turn::word`) at turning speed `vc`, phase 2
    /// ending `u` metres ahead of the slot's line start (`d_x + u` in the Earth frame).
    fn matched_at(&self, d: [f64; 2], w: usize, vc: f64, st: &Start, u: f64) -> Option<Candidate> {
        let r = vc / self.omega;
        let g = [d[0] + u - st.length, d[1]];
        let pieces = word(w, g, r)?;
        let tb = length(&pieces) / vc;
        let shift = self.leader * (st.time + tb) - u;
        let w0 = vc - self.leader;
        let w1 = self.slot_speed() - self.leader;
        let (lo, hi) = self.w_bounds();
        let last = least_time(w0, w1, shift, lo, hi, self.search_accel())?;
        let time = st.time + tb + last.duration();
        time.is_finite().then_some(Candidate {
            time,
            word: w as u8 + 1,
            vc,
            start: *st,
            pieces,
            first: still(vc - self.leader),
            last,
            slot_speed_end: true,
        })
    }

    /// [`Aircraft::matched_at`] with phase 2 ending `xi` metres ahead of where phase 1 ends
    /// (a parameter that keeps its meaning as the turning speed changes).
    fn matched_xi(&self, d: [f64; 2], w: usize, vc: f64, xi: f64) -> Option<Candidate> {
        let st = self.start(vc);
        self.matched_at(d, w, vc, &st, xi + st.length - d[0])
    }

    /// Word `w` at speed `vc` on a coarse grid of end points, and the intercept of a
    /// constant-speed flight (no shift left for phase 3): the best, with its `xi`.
    fn matched_coarse(&self, d: [f64; 2], w: usize, vc: f64) -> Option<(f64, Candidate)> {
        let st = self.start(vc);
        let r = vc / self.omega;
        let span = d[0].abs() + d[1].abs() + 4.0 * r + 1.0;
        let mut best: Option<(f64, Candidate)> = None;
        let mut keep = |u: f64| {
            if let Some(c) = self.matched_at(d, w, vc, &st, u) {
                if best.is_none_or(|(_, b)| c.time < b.time) {
                    best = Some((u + d[0] - st.length, c));
                }
            }
        };
        let mut u = self.leader * st.time;
        for _ in 0..40 {
            let g = [d[0] + u - st.length, d[1]];
            let Some(p) = word(w, g, r) else { break };
            let next = self.leader * (st.time + length(&p) / vc);
            let done = (next - u).abs() <= 1e-13 * (span + next.abs());
            u = next;
            if done {
                keep(u);
                break;
            }
        }
        // From well behind the slot to where the leader is after flying the span.
        let (u_lo, u_hi) = (
            self.leader * st.time - span,
            self.leader * (st.time + 3.0 * span / vc) + span,
        );
        // At most half a turning radius apart: word lengths change shape on that scale.
        let n = ((u_hi - u_lo) / (0.5 * r))
            .ceil()
            .clamp(COARSE as f64, 4.0 * COARSE as f64) as usize;
        for k in 0..=n {
            keep(u_lo + (u_hi - u_lo) * k as f64 / n as f64);
        }
        best
    }

    /// Word `w` at speed `vc`: the coarse grid, then golden sections around its best.
    fn matched_word(&self, d: [f64; 2], w: usize, vc: f64) -> Option<Candidate> {
        let (xi, best) = self.matched_coarse(d, w, vc)?;
        let r = vc / self.omega;
        let span = d[0].abs() + d[1].abs() + 4.0 * r + 1.0;
        let n = (2.0 * span * (1.0 + 1.5 * self.leader / vc) / (0.5 * r))
            .ceil()
            .clamp(COARSE as f64, 4.0 * COARSE as f64);
        let h = 2.0 * span * (1.0 + 1.5 * self.leader / vc) / n;
        let (_, c) = golden(xi - h, xi + h, 20, |x| self.matched_xi(d, w, vc, x));
        Some(c.filter(|c| c.time < best.time).unwrap_or(best))
    }

    /// The best matched candidates of the coarse search, one per (word, turning speed), best
    /// first.
    fn matched_starts(&self, d: [f64; 2], speeds: &[f64]) -> Vec<(usize, Candidate)> {
        let mut coarse: Vec<(usize, Candidate)> = Vec::new();
        for &vc in speeds {
            for w in 0..8 {
                if let Some((_, c)) = self.matched_coarse(d, w, vc) {
                    coarse.push((w, c));
                }
            }
        }
        coarse.sort_by(|a, b| a.1.time.total_cmp(&b.1.time));
        coarse
    }

    /// The best matched plan over the words and the turning speeds: every word on the coarse
    /// grid of speeds, then golden sections on the speed from the best (word, speed) pairs.
    fn best_matched(&self, d: [f64; 2]) -> Option<Candidate> {
        let speeds = self.turn_speeds();
        let coarse = self.matched_starts(d, &speeds);
        let mut best = self.search_straight(d, true);
        let better =
            |best: &Option<Candidate>, c: &Candidate| best.as_ref().is_none_or(|b| prefer(c, b));
        let v_lo = self.turn_floor();
        // The uniform grid's step (the slot speed counted in, as it always has been).
        let n_grid = speeds.len() - if self.max > self.low_top() { SPEEDS } else { 0 };
        let uniform = (self.max - v_lo) / (n_grid.max(2) - 1) as f64;
        // The best pairs overall, and each word's best speed (a word can vanish at a grid
        // speed where a slightly different one would still fly it well).
        let mut picked: Vec<(usize, Candidate)> = coarse.iter().take(REFINED).copied().collect();
        for w in 0..8 {
            if let Some(&(_, c)) = coarse.iter().find(|(x, _)| *x == w) {
                if !picked.iter().any(|(x, p)| *x == w && p.vc == c.vc) {
                    picked.push((w, c));
                }
            }
        }
        for &(w, c) in &picked {
            let spacing = self.refine_span(c.vc, v_lo, uniform);
            let found = if spacing > 0.0 {
                let (a, b) = ((c.vc - spacing).max(v_lo), (c.vc + spacing).min(self.max));
                golden(a, b, 14, |v| self.matched_word(d, w, v)).1
            } else {
                self.matched_word(d, w, c.vc)
            };
            for c in [Some(c), self.matched_word(d, w, c.vc), found]
                .into_iter()
                .flatten()
            {
                if better(&best, &c) {
                    best = Some(c);
                }
            }
        }
        best
    }

    /// The free-heading plan LS (`side` +1) or RS (-1) at turning speed `vc` that arrives at
    /// time `t`: at that time one word reaches the slot's position (the tangent from the
    /// turning circle), and its straight is flown at a profile that takes exactly the time
    /// left, after `loops` full loops added to its turn (a loop keeps the word continuous
    /// where its turn wraps past a full turn). With it, its margin: how far the straight's
    /// length is from what such a profile can fly (m, <= 0 where it can; continuous in `t`
    /// where the word exists).
    #[allow(clippy::too_many_arguments)]
    fn free_at(
        &self,
        d: [f64; 2],
        side: f64,
        loops: f64,
        vc: f64,
        st: &Start,
        t: f64,
    ) -> (f64, Option<Candidate>) {
        let r = vc / self.omega;
        let g = [d[0] + self.leader * t - st.length, d[1]];
        let Some(mut pieces) = word(if side > 0.0 { 8 } else { 9 }, g, r) else {
            return (f64::INFINITY, None);
        };
        pieces[0].length += loops * std::f64::consts::TAU * r;
        let rest = t - st.time - pieces[0].length / vc;
        if !(rest >= 0.0) {
            return (f64::INFINITY, None);
        }
        let len = pieces[1].length;
        let reach = |edge: f64| match self.search_accel() {
            None => edge * rest,
            Some(a) => {
                let ramp = ((edge - vc).abs() / a).min(rest);
                let v_end = vc + (edge - vc).signum() * a * ramp;
                0.5 * (vc + v_end) * ramp + edge * (rest - ramp)
            }
        };
        let margin = (len - reach(self.max)).max(reach(self.min) - len);
        let Some(last) = exact_length(vc, len, rest, self.min, self.max, self.search_accel())
        else {
            return (margin.max(f64::MIN_POSITIVE), None);
        };
        let candidate = Candidate {
            time: t,
            word: side_word(side),
            vc,
            start: *st,
            pieces: [pieces[0], Piece::default(), Piece::default()],
            first: still(vc - self.leader),
            last: Profile {
                peak: last.peak - self.leader,
                ..last
            },
            slot_speed_end: false,
        };
        (margin.min(0.0), Some(candidate))
    }

    /// The earliest plan of a free-heading family before `limit`, given `at(t)`: its margin
    /// and plan arriving at `t` (see [`Aircraft::free_at`]). The first time the margin
    /// reaches 0 on a grid of times from `t0` (a dip between grid points refined by golden
    /// sections), then bisection to the start of that window (the later end always flyable).
    fn free_first(
        t0: f64,
        limit: f64,
        at: impl Fn(f64) -> (f64, Option<Candidate>),
    ) -> Option<Candidate> {
        if !(limit > t0) {
            return None;
        }
        const TIMES: usize = 64;
        let time = |k: usize| t0 + (limit - t0) * k as f64 / TIMES as f64;
        let margin = |t: f64| at(t).0;
        let m: Vec<f64> = (0..=TIMES).map(|k| margin(time(k))).collect();
        for k in 1..=TIMES {
            let dip =
                k < TIMES && m[k] > 0.0 && m[k].is_finite() && m[k] <= m[k - 1] && m[k] <= m[k + 1];
            let found = if m[k] <= 0.0 {
                Some(time(k))
            } else if dip {
                let t = golden_min(time(k - 1), time(k + 1), 40, margin);
                (margin(t) <= 0.0).then_some(t)
            } else {
                None
            };
            let Some(mut b) = found else { continue };
            let mut a = time(k - 1);
            let mut c = at(b).1?;
            for _ in 0..48 {
                let mid = 0.5 * (a + b);
                match at(mid).1 {
                    Some(found) => {
                        c = found;
                        b = mid;
                    }
                    None => a = mid,
                }
            }
            return Some(c);
        }
        None
    }

    /// The free-heading plan SL or SR (`id` 14..18 of `turn::word`: straight on until the
    /// slot's position is on the turning circle, then the turn) at turning speed `vc`
    /// arriving at `t`: the straight is flown with a speed bump or dip back to `vc` that takes
    /// the time the turn leaves. With its margin, as [`Aircraft::free_at`].
    fn free_straight_first(
        &self,
        d: [f64; 2],
        id: usize,
        vc: f64,
        st: &Start,
        t: f64,
    ) -> (f64, Option<Candidate>) {
        let r = vc / self.omega;
        let g = [d[0] + self.leader * t - st.length, d[1]];
        let Some(pieces) = word(id, g, r) else {
            return (f64::INFINITY, None);
        };
        let rest = t - st.time - pieces[1].length / vc;
        if !(rest >= 0.0) {
            return (f64::INFINITY, None);
        }
        let len = pieces[0].length;
        let (short, long) = round_trip_reach(vc, rest, self.min, self.max, self.search_accel());
        let margin = (len - long).max(short - len);
        let Some(first) = round_trip(vc, len, rest, self.min, self.max, self.search_accel()) else {
            return (margin.max(f64::MIN_POSITIVE), None);
        };
        let mut arc = pieces;
        arc[0] = pieces[1];
        arc[1] = Piece::default();
        let candidate = Candidate {
            time: t,
            word: side_word(if id < 16 { 1.0 } else { -1.0 }),
            vc,
            start: *st,
            pieces: arc,
            first: Profile {
                peak: first.peak - self.leader,
                ..first
            },
            last: still(vc - self.leader),
            slot_speed_end: false,
        };
        (margin.min(0.0), Some(candidate))
    }

    /// The best free-heading plan before `limit`: the straight flight, and LS and RS (with and
    /// without a loop), SL and SR at every turning speed (each search ending at the best
    /// found so far).
    fn best_free(&self, d: [f64; 2], limit: f64) -> Option<Candidate> {
        let mut best = self.search_straight(d, false);
        let mut limit = best.map_or(limit, |b| b.time.min(limit));
        if !limit.is_finite() {
            return best;
        }
        for vc in self.turn_speeds() {
            let st = self.start(vc);
            for family in 0..8 {
                let found = if family < 4 {
                    let (side, loops) = ([1.0, -1.0][family % 2], (family / 2) as f64);
                    Self::free_first(st.time, limit, |t| self.free_at(d, side, loops, vc, &st, t))
                } else {
                    let id = 10 + family;
                    Self::free_first(st.time, limit, |t| {
                        self.free_straight_first(d, id, vc, &st, t)
                    })
                };
                if let Some(c) = found {
                    if best.is_none_or(|b| c.time < b.time) {
                        limit = c.time;
                        best = Some(c);
                    }
                }
            }
        }
        best
    }

    /// The searched plan for the horizontal displacement `d` from the slot state: its time,
    /// word code (as `WORD_NAMES` of `aircraft`) and pieces (no climb).
    pub(super) fn searched(&self, d: [f64; 2]) -> Option<(f64, u8, Vec<Segment>)> {
        let c = self.search_horizontal(d).ok()?;
        let mut out = Pieces {
            out: Vec::with_capacity(super::aircraft::MAX_PIECES),
            speed: self.slot_speed(),
            accel: self.search_accel(),
            climb: 0.0,
        };
        let vl = self.leader;
        out.ramp(c.vc, c.start.ramp);
        out.hold(0.0, c.start.time - c.start.ramp);
        out.profile(&c.first, vl, c.vc);
        for p in &c.pieces {
            out.hold(f64::from(p.turn) * self.omega, p.length / c.vc);
        }
        let end = if c.slot_speed_end {
            self.slot_speed()
        } else {
            c.last.peak + vl
        };
        out.profile(&c.last, vl, end);
        // The search's codes: S, LSL, RSR, LSR, RSL, LRL, LRL', RLR, RLR', LS, RS.
        const CODES: [u8; 11] = [0, 1, 2, 3, 4, 5, 5, 6, 6, 7, 8];
        Some((
            c.time,
            CODES[c.word as usize],
            split_at(out.out, self.delay),
        ))
    }

    /// The one rate the search changes speed at: the smaller of the two.
    fn search_accel(&self) -> Option<f64> {
        match (self.accel, self.decel) {
            (Some(a), Some(b)) => Some(a.min(b)),
            _ => None,
        }
    }
}

/// End points on the coarse grid of a matched word, (word, speed) pairs refined, and turning
/// speeds on the coarse grid.
const COARSE: usize = 16;
const REFINED: usize = 8;
const SPEEDS: usize = 11;

/// Golden-section search of `f`'s time on `[a, b]`: the argument and candidate of the best
/// point evaluated.
fn golden(
    mut a: f64,
    mut b: f64,
    steps: usize,
    f: impl Fn(f64) -> Option<Candidate>,
) -> (f64, Option<Candidate>) {
    const G: f64 = 0.618_033_988_749_894_9;
    let time = |c: &Option<Candidate>| c.map_or(f64::INFINITY, |c| c.time);
    let (mut x1, mut x2) = (b - G * (b - a), a + G * (b - a));
    let (mut c1, mut c2) = (f(x1), f(x2));
    for _ in 0..steps {
        if time(&c1) <= time(&c2) {
            (b, x2, c2) = (x2, x1, c1);
            x1 = b - G * (b - a);
            c1 = f(x1);
        } else {
            (a, x1, c1) = (x1, x2, c2);
            x2 = a + G * (b - a);
            c2 = f(x2);
        }
    }
    if time(&c1) <= time(&c2) {
        (x1, c1)
    } else {
        (x2, c2)
    }
}

/// The argument of the least `f` found by golden sections on `[a, b]`.
fn golden_min(mut a: f64, mut b: f64, steps: usize, f: impl Fn(f64) -> f64) -> f64 {
    const G: f64 = 0.618_033_988_749_894_9;
    let (mut x1, mut x2) = (b - G * (b - a), a + G * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..steps {
        if f1 <= f2 {
            (b, x2, f2) = (x2, x1, f1);
            x1 = b - G * (b - a);
            f1 = f(x1);
        } else {
            (a, x1, f1) = (x1, x2, f2);
            x2 = a + G * (b - a);
            f2 = f(x2);
        }
    }
    if f1 <= f2 {
        x1
    } else {
        x2
    }
}

/// Plans within this share of each other's time are ties (mirror-image words, and the
/// search's own rounding): a tie goes to the lower word code (the straight flight first), so
/// that which word is chosen does not flip when a slot moves by a micrometre.
const TIE: f64 = 1e-6;

/// Whether `c` is preferred to `best`: faster beyond a tie, or tied with a lower word code.
fn prefer(c: &Candidate, best: &Candidate) -> bool {
    let tie = TIE * best.time.max(1.0);
    c.time < best.time - tie || (c.time <= best.time + tie && c.word < best.word)
}

/// The word code of LS (`side` +1) or RS (-1).
fn side_word(side: f64) -> u8 {
    if side > 0.0 {
        9
    } else {
        10
    }
}
