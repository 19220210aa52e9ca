//! Turn-aware move times (docs/model.md, "Turn-aware move times"): a fixed-wing UAV at speed
//! `V` turns on circles of radius `R = V / omega_max`, so a switch is a Dubins path flown
//! against a target that moves with the leader.
//!
//! The UAV starts at the origin of the Earth frame heading along +x (in formation); the slot
//! is at `d + V_l t e_x` at time `t`. For each word (CSC and CCC with the leader's heading at
//! the end, CS, CC and SC with any heading) the time is the smallest `s` with
//! `L_word(g(s)) = V s`, `g(s)` the target's position then: found by scanning `s` from the
//! straight-line time (a lower bound: no path is shorter than the straight line) to a time by
//! which the first word has surely arrived, and refining the first bracket where some word's
//! length falls below `V s`. A word's length is continuous in `s` except where one of its
//! turning angles wraps past a full turn; a bracket around such a jump is recognized (the
//! length does not meet `V s` there) and passed over.

use crate::error::{Error, Result};
use crate::motion::Speeds;
use crate::parallel::{interrupted, Stop};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, TAU};

/// What the UAV must match on arrival.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Heading {
    /// The target's position on the leader's heading: in formation.
    Matched,
    /// The target's position, on any heading (a lower bound of the matched time).
    Free,
}

/// One piece of a path: a left turn (+1), a right turn (-1) or a straight line (0), and its
/// length (m). An unused piece has length 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Piece {
    pub turn: i8,
    pub length: f64,
}

/// A turn-aware switch: its time (s), the straight flight of the actuator delay (s, part of
/// `time`), then up to three pieces flown at the UAV's speed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TurnPath {
    pub time: f64,
    pub delay: f64,
    pub pieces: [Piece; 3],
}

impl TurnPath {
    /// Where the UAV is `t` seconds after the command, in the leader frame relative to its
    /// start: flying the delay and the pieces at `v` on circles of radius `r` (the exact arc
    /// formulas), in the Earth frame less the leader's `v_l t`; after `time`, at the slot.
    pub fn point_at(&self, t: f64, v_l: f64, v: f64, r: f64) -> [f64; 2] {
        let t = t.clamp(0.0, self.time);
        let (mut x, mut y, mut h) = (v * self.delay.min(t), 0.0, 0.0f64);
        let mut left = t - self.delay.min(t);
        for p in &self.pieces {
            let length = (p.length / v).min(left) * v;
            left -= length / v;
            if p.turn == 0 || r == 0.0 {
                x += length * h.cos();
                y += length * h.sin();
            } else {
                let s = f64::from(p.turn);
                let h1 = h + s * length / r;
                x += s * r * (h1.sin() - h.sin());
                y += s * r * (h.cos() - h1.cos());
                h = h1;
            }
        }
        [x - v_l * t, y]
    }
}

/// The UAV and its leader for turn-aware times, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turning {
    speeds: Speeds,
    omega_max: f64,
    delay: f64,
    heading: Heading,
}

/// Turning angles this close below a full turn are no turn: rounding in `atan2` of a target
/// straight ahead must not become a loop.
const FULL_TURN_SNAP: f64 = 1e-9;
/// Grid intervals of the scan for the first bracket, and halvings of an interval where a
/// word appears, vanishes or wraps.
const SCAN: usize = 32;
const SPLITS: u32 = 24;

/// A word's `h(s) = V s - L(g(s))` and its path, where it exists.
type Gap = Option<(f64, [Piece; 3])>;

/// `a` in `[0, 2 pi)`, with angles within [`FULL_TURN_SNAP`] of a full turn taken as 0.
fn wrap(a: f64) -> f64 {
    // Sums of a few atan2 values need one or two exact steps of a full turn (Sterbenz), the
    // same as rem_euclid without its division loop.
    let r = if (-2.0 * TAU..2.0 * TAU).contains(&a) {
        let r = if a < 0.0 { a + TAU } else { a };
        let r = if r < 0.0 { r + TAU } else { r };
        if r >= TAU {
            r - TAU
        } else {
            r
        }
    } else {
        a.rem_euclid(TAU)
    } + 0.0; // + 0.0: no -0.0
    if r >= TAU - FULL_TURN_SNAP {
        0.0
    } else {
        r
    }
}

fn angle(v: [f64; 2]) -> f64 {
    v[1].atan2(v[0])
}

fn norm(v: [f64; 2]) -> f64 {
    // hypot only where squares could overflow or underflow: it costs several times more.
    let big = v[0].abs().max(v[1].abs());
    if (1e-150..1e150).contains(&big) {
        (v[0] * v[0] + v[1] * v[1]).sqrt()
    } else {
        v[0].hypot(v[1])
    }
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// The complex product `a b`: its angle is the sum of theirs (mod a full turn), one atan2
/// instead of two.
fn rotate(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// `v` turned by the angle of `b`, where `|b| = |v| = n` (divided first: no overflow); the
/// angle 0 when both are 0.
fn turned(v: [f64; 2], b: [f64; 2], n: f64) -> [f64; 2] {
    if n > 0.0 {
        rotate(v, [b[0] / n, b[1] / n])
    } else {
        [1.0, 0.0]
    }
}

/// The point `r` from `c` along the direction of `u` (of length `len`).
fn toward(c: [f64; 2], r: f64, u: [f64; 2], len: f64) -> [f64; 2] {
    let k = r / len;
    [c[0] + k * u[0], c[1] + k * u[1]]
}

/// `sqrt(d^2 - r^2)` without cancelling for `d` near `r`; None when `d < r`.
fn leg(d: f64, r: f64) -> Option<f64> {
    (d >= r).then(|| ((d - r) * (d + r)).sqrt())
}

/// Three pieces from turns (+1, -1, 0) and angles or lengths: arcs are `angle * r`.
fn pieces(turns: [i8; 3], amounts: [f64; 3], r: f64) -> [Piece; 3] {
    let mut out = [Piece::default(); 3];
    for (o, (&turn, &a)) in out.iter_mut().zip(turns.iter().zip(&amounts)) {
        *o = Piece {
            turn,
            length: if turn == 0 { a } else { a * r },
        };
    }
    out
}

/// Word ids: the matched words, then (free heading) the words to a point: first the
/// shortest paths to a point (CS, CC), then SC.
const MATCHED_WORDS: usize = 8;
const SHORTEST_TO_POINT: std::ops::Range<usize> = MATCHED_WORDS..MATCHED_WORDS + 6;
const WORDS: usize = MATCHED_WORDS + 10;
/// The words whose length changes at most as fast as the slot moves (CSC, CS, SC: the
/// derivative of the length by the end point is the direction of the last straight or
/// turn's tangent); CCC and CC have none such bound near their degenerate shapes.
const MONOTONE: [bool; WORDS] = [
    true, true, true, true, false, false, false, false, true, true, false, false, false, false,
    true, true, true, true,
];

/// The path of word `id` from the origin on heading 0 to `g`, if it exists there. Ids
/// `0..MATCHED_WORDS` are the CSC and CCC words ending on heading 0 (LSL, RSR, LSR, RSL, two
/// LRL, two RLR); the rest (free heading: a path ending on heading 0 ends on some heading
/// too) are the CS, CC and SC words ending at `g` on any heading (LS, RS, two LR, two RL, two
/// SL, two SR: a straight start loses time where a turn at once would arrive early). Left
/// circles are centred at `+r` in y of the point they start or end at, right circles at `-r`.
pub(crate) fn word(id: usize, g: [f64; 2], r: f64) -> Option<[Piece; 3]> {
    let (left0, right0) = ([0.0, r], [0.0, -r]);
    let (left1, right1) = ([g[0], g[1] + r], [g[0], g[1] - r]);
    // The two variants of CCC and CC words: the middle circle on either side.
    let side = if id.is_multiple_of(2) { 1.0 } else { -1.0 };
    match id {
        // LSL and RSR: outer tangents, parallel to the line of the centres (which is g).
        0 | 1 => {
            let turn = if id == 0 { 1.0 } else { -1.0 };
            let phi = turn * angle(g);
            let t = turn as i8;
            Some(pieces([t, 0, t], [wrap(phi), norm(g), wrap(-phi)], r))
        }
        // LSR and RSL: inner tangents, the straight line at atan2(+-2r, l) to the centres'.
        2 => {
            let v = sub(right1, left0);
            let n = norm(v);
            let l = leg(n, 2.0 * r)?;
            let psi = angle(turned(v, [l, 2.0 * r], n));
            Some(pieces([1, 0, -1], [wrap(psi), l, wrap(psi)], r))
        }
        3 => {
            let v = sub(left1, right0);
            let n = norm(v);
            let l = leg(n, 2.0 * r)?;
            let psi = angle(turned(v, [l, -2.0 * r], n));
            Some(pieces([-1, 0, 1], [wrap(-psi), l, wrap(-psi)], r))
        }
        // LRL and RLR: a middle circle touching both end circles (centres 2r apart).
        4..=7 => {
            let dist = norm(g);
            if !(dist > 0.0 && dist <= 4.0 * r) {
                return None;
            }
            // The first centre to the middle one: g turned by acos(dist / 4r) either way.
            let cos = dist / (4.0 * r);
            let to_mid = rotate(g, [cos, side * ((1.0 - cos) * (1.0 + cos)).sqrt()]);
            let (len, phi12) = (dist, angle(to_mid));
            if id < 6 {
                let mid = toward(left0, 2.0 * r, to_mid, len);
                let (psi1, psi2) = (phi12 + FRAC_PI_2, angle(sub(left1, mid)) - FRAC_PI_2);
                Some(pieces(
                    [1, -1, 1],
                    [wrap(psi1), wrap(psi1 - psi2), wrap(-psi2)],
                    r,
                ))
            } else {
                let mid = toward(right0, 2.0 * r, to_mid, len);
                let (psi1, psi2) = (phi12 - FRAC_PI_2, angle(sub(right1, mid)) + FRAC_PI_2);
                Some(pieces(
                    [-1, 1, -1],
                    [wrap(-psi1), wrap(psi2 - psi1), wrap(psi2)],
                    r,
                ))
            }
        }
        // LS and RS: the tangent from the first circle through g.
        8 => {
            let v = sub(g, left0);
            let n = norm(v);
            let l = leg(n, r)?;
            let psi = angle(turned(v, [l, r], n));
            Some(pieces([1, 0, 0], [wrap(psi), l, 0.0], r))
        }
        9 => {
            let v = sub(g, right0);
            let n = norm(v);
            let l = leg(n, r)?;
            let psi = angle(turned(v, [l, -r], n));
            Some(pieces([-1, 0, 0], [wrap(-psi), l, 0.0], r))
        }
        // LR and RL: g on a second circle whose centre is 2r from the first's.
        10..=13 => {
            let c1 = if id < 12 { left0 } else { right0 };
            let v = sub(g, c1);
            let dist = norm(v);
            if !(dist >= r && dist <= 3.0 * r && dist > 0.0) {
                return None;
            }
            // Where the circles (c1, 2r) and (g, r) cross.
            let along_v = (dist * dist + 3.0 * r * r) / (2.0 * dist);
            let across = ((2.0 * r - along_v) * (2.0 * r + along_v)).max(0.0).sqrt();
            // |(along_v, across)| = 2r: to_mid is as long as v.
            let to_mid = rotate(v, [along_v / (2.0 * r), side * across / (2.0 * r)]);
            let phi12 = angle(to_mid);
            let mid = toward(c1, 2.0 * r, to_mid, dist);
            if id < 12 {
                let (psi1, psi_end) = (phi12 + FRAC_PI_2, angle(sub(g, mid)) - FRAC_PI_2);
                Some(pieces(
                    [1, -1, 0],
                    [wrap(psi1), wrap(psi1 - psi_end), 0.0],
                    r,
                ))
            } else {
                let (psi1, psi_end) = (phi12 - FRAC_PI_2, angle(sub(mid, g)) - FRAC_PI_2);
                Some(pieces(
                    [-1, 1, 0],
                    [wrap(-psi1), wrap(psi_end - psi1), 0.0],
                    r,
                ))
            }
        }
        // SL and SR: straight on until the slot's position is on the turning circle (losing
        // time where a turn at once would arrive early), then the turn.
        14..=17 => {
            let (centre_y, turn) = if id < 16 { (r, 1i8) } else { (-r, -1i8) };
            let off = g[1] - centre_y;
            let chord = leg(r, off.abs())?;
            let straight = g[0] - side * chord;
            if !(straight >= 0.0) {
                return None;
            }
            let at = angle(sub(g, [straight, centre_y]));
            let theta = if turn == 1 {
                wrap(at + FRAC_PI_2)
            } else {
                wrap(FRAC_PI_2 - at)
            };
            Some(pieces([0, turn, 0], [straight, theta, 0.0], r))
        }
        _ => None,
    }
}

pub(crate) fn length(p: &[Piece; 3]) -> f64 {
    p.iter().map(|q| q.length).sum()
}

impl Turning {
    /// `omega_max > 0` (inf: turns on the spot), `delay >= 0` finite, and the speeds of
    /// [`Speeds::new`] without acceleration (`max_speed` is the UAV's speed `V`).
    pub fn new(speeds: Speeds, omega_max: f64, delay: f64, heading: Heading) -> Result<Self> {
        if speeds.acceleration().is_some() {
            return Err(Error::new(
                "acceleration",
                "turn-aware times fly at max_speed throughout (no acceleration profile)",
            ));
        }
        if !(omega_max > 0.0) {
            return Err(Error::new(
                "omega_max",
                format!("must be > 0 (inf for turns on the spot), got {omega_max}"),
            ));
        }
        if !(speeds.max() / omega_max).is_finite() {
            return Err(Error::new(
                "omega_max",
                format!(
                    "{omega_max} rad/s makes the turn radius max_speed / omega_max beyond the float range"
                ),
            ));
        }
        if !(delay.is_finite() && delay >= 0.0) {
            return Err(Error::new(
                "delay",
                format!("must be finite and >= 0, got {delay}"),
            ));
        }
        Ok(Turning {
            speeds,
            omega_max,
            delay,
            heading,
        })
    }

    /// [`TurnPath::point_at`] of this UAV's path.
    pub fn point_at(&self, path: &TurnPath, t: f64) -> [f64; 2] {
        path.point_at(t, self.speeds.leader(), self.speeds.max(), self.radius())
    }

    /// The turn radius `V / omega_max` (0 when the UAV turns on the spot).
    pub fn radius(&self) -> f64 {
        self.speeds.max() / self.omega_max
    }

    /// The fastest path for the leader-frame displacement `d` (slot minus UAV).
    pub fn path(&self, d: [f64; 2]) -> Result<TurnPath> {
        if !(d[0].is_finite() && d[1].is_finite()) {
            return Err(Error::new(
                "displacements",
                "must be finite (NaN or infinity found)",
            ));
        }
        if d == [0.0, 0.0] {
            return Ok(TurnPath::default());
        }
        let (vl, v) = (self.speeds.leader(), self.speeds.max());
        let tau = self.speeds.move_time(&d);
        if d[1] == 0.0 && d[0] > 0.0 && tau <= self.delay {
            // Straight ahead: caught before the UAV could have turned.
            return Ok(TurnPath {
                time: tau,
                delay: tau,
                ..TurnPath::default()
            });
        }
        // After the delay the UAV is V T_d further along x, the slot V_l T_d.
        let start = [d[0] - (v - vl) * self.delay, d[1]];
        let found = self.after_delay(start)?;
        Ok(TurnPath {
            time: self.delay + found.time,
            delay: self.delay,
            pieces: found.pieces,
        })
    }

    /// The fastest path from the origin on heading 0 to the slot at `start + V_l s e_x`.
    fn after_delay(&self, start: [f64; 2]) -> Result<TurnPath> {
        if self.heading == Heading::Matched {
            return Ok(self.scan(start, 0..MATCHED_WORDS)?.0);
        }
        // CS and CC first. They are the shortest paths to a point, so while each of them is
        // longer than V s, every word is: another word can only arrive earlier where one of
        // them has h >= 0 before their first root, and then all words are searched together.
        let (path, doubt) = self.scan(start, SHORTEST_TO_POINT)?;
        if !doubt {
            return Ok(path);
        }
        Ok(self.scan(start, 0..WORDS)?.0)
    }

    /// The first root among `words`, and whether some word had `h >= 0` at a time it was
    /// looked at before that root, or the root's interval held a word that appears,
    /// vanishes or wraps (the words then need not have been the shortest throughout).
    fn scan(&self, start: [f64; 2], words: std::ops::Range<usize>) -> Result<(TurnPath, bool)> {
        let (v, r) = (self.speeds.max(), self.radius());
        let lo = self.speeds.move_time(&start);
        // By then LSL (LS) has a continuous branch (its turning angles wrap at most once, where
        // the slot passes straight through the start) whose h has passed a full loop: a root.
        let mut hi = (norm(start) + (4.0 * TAU + 1.0) * r) / (v - self.speeds.leader());
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(Error::new(
                "displacements",
                "the switch time is beyond the float range for this displacement and turn radius",
            ));
        }
        let mut prev = self.gaps(start, lo, words.clone());
        // A word as long as the straight line (one with no turn that matters) arrives at once.
        if let Some(p) = prev.iter().flatten().find(|(h, _)| h.abs() <= self.tol(lo)) {
            return Ok((self.arrival(lo, p.1), false));
        }
        let mut a = lo;
        let mut doubt = false;
        // The scan is extended (twice as far, a few times) should rounding leave it empty.
        for _ in 0..4 {
            let step = (hi - a) / SCAN as f64;
            let first = a;
            for k in 1..=SCAN {
                let b = if k == SCAN {
                    hi
                } else {
                    first + step * k as f64
                };
                let next = self.gaps(start, b, words.clone());
                // Each word searched only up to the earliest root found so far.
                let mut best: Option<(f64, [Piece; 3])> = None;
                for w in words.clone() {
                    let before = best.map_or(b, |(time, _)| time);
                    let found =
                        self.first_root(start, w, (a, &prev[w]), (b, &next[w]), before, SPLITS);
                    if let Some(found) = found.filter(|f| best.is_none() || f.0 < before) {
                        best = Some(found);
                    }
                }
                if let Some((time, pieces)) = best {
                    let branches = words.clone().all(|w| match (prev[w], next[w]) {
                        (None, None) => true,
                        (Some((_, pa)), Some((_, pb))) => self.continuous(&pa, &pb),
                        _ => false,
                    });
                    return Ok((self.arrival(time, pieces), doubt || !branches));
                }
                doubt |= next.iter().flatten().any(|(h, _)| *h >= 0.0);
                prev = next;
                a = b;
            }
            hi = 2.0 * hi - lo;
        }
        Err(Error::new(
            "displacements",
            "no turn-aware path found (a bug: the scan should always find one)",
        ))
    }

    fn arrival(&self, time: f64, pieces: [Piece; 3]) -> TurnPath {
        TurnPath {
            time,
            delay: 0.0,
            pieces,
        }
    }

    /// Rounding allowance on `V s = L`.
    fn tol(&self, s: f64) -> f64 {
        1e-9 * (self.speeds.max() * s + self.radius())
    }

    /// `h(s) = V s - L(g(s))` and the path of each of `words` that exists at `g(s)`, by id.
    fn gaps(&self, start: [f64; 2], s: f64, words: std::ops::Range<usize>) -> [Gap; WORDS] {
        let mut out = [None; WORDS];
        for w in words {
            out[w] = self.gap(start, w, s);
        }
        out
    }

    /// `h(s)` and the path of word `w` alone.
    fn gap(&self, start: [f64; 2], w: usize, s: f64) -> Gap {
        let g = [start[0] + self.speeds.leader() * s, start[1]];
        let p = word(w, g, self.radius())?;
        Some((self.speeds.max() * s - length(&p), p))
    }

    /// The first time on `[a, b]` where word `w`'s `h` reaches a whole number of full loops
    /// `k 2 pi r` (k >= 0) from below, given `h` at both ends (None where the word does not
    /// exist): flown with k loops added to its first turn, the word then arrives exactly. A UAV
    /// that cannot slow down loses time that way when the slot is too close behind it. An
    /// interval where the word appears or vanishes, or where one of its turning angles wraps
    /// (a jump of a full turn in its length), is halved up to `depth` times, left half first,
    /// so that each root is bracketed where `h` is continuous. Roots after `before` (a time
    /// another word has arrived by) need not be found: None.
    fn first_root(
        &self,
        start: [f64; 2],
        w: usize,
        a: (f64, &Gap),
        b: (f64, &Gap),
        before: f64,
        depth: u32,
    ) -> Option<(f64, [Piece; 3])> {
        if a.0 > before {
            return None;
        }
        match (*a.1, *b.1) {
            (None, None) => None,
            (Some((ha, pa)), Some((hb, pb))) if self.continuous(&pa, &pb) => {
                let lap = TAU * self.radius();
                let loops = if ha < 0.0 {
                    0.0
                } else if lap > 0.0 {
                    (ha / lap).floor() + 1.0
                } else {
                    return None;
                };
                let (time, mut pieces) = (hb >= loops * lap)
                    .then(|| self.refine(start, w, (a.0, ha), (b.0, hb, pb), loops * lap, before))
                    .flatten()?;
                if let Some(turn) = pieces.iter_mut().find(|p| p.turn != 0) {
                    turn.length += loops * lap;
                }
                Some((time, pieces))
            }
            _ if depth == 0 => None,
            // Appearing below the level: a root inside would need h to rise and fall back.
            (None, Some((hb, _))) if hb < 0.0 => None,
            _ if MONOTONE[w] && !self.may_cross(a.0, a.1, b.0, b.1) => None,
            _ => {
                let m = 0.5 * (a.0 + b.0);
                if !(m > a.0 && m < b.0) {
                    return None;
                }
                let mid_gap = self.gap(start, w, m);
                let mid = (m, &mid_gap);
                self.first_root(start, w, a, mid, before, depth - 1)
                    .or_else(|| self.first_root(start, w, mid, b, before, depth - 1))
            }
        }
    }

    /// For a word whose `h` rises at most at `V + V_l` (its length changes at most as fast as
    /// the slot moves), whether it can reach a level on the branch it is on at `a` or on the
    /// one at `b` (an interval with one appearance, disappearance or wrap).
    fn may_cross(&self, a: f64, ga: &Gap, b: f64, gb: &Gap) -> bool {
        let reach = (self.speeds.max() + self.speeds.leader()) * (b - a) + self.tol(b);
        let level_within = |lo: f64, hi: f64| {
            let lap = TAU * self.radius();
            hi >= 0.0 && (lo <= 0.0 || (lap > 0.0 && (lo / lap).ceil() * lap <= hi))
        };
        ga.is_some_and(|(ha, _)| level_within(ha, ha + reach))
            || gb.is_some_and(|(hb, _)| level_within(hb - reach, hb))
    }

    /// Whether a word's paths at two times are on one continuous branch: no turning angle
    /// changed by a quarter turn or more (a wrap changes one by nearly a full turn).
    fn continuous(&self, a: &[Piece; 3], b: &[Piece; 3]) -> bool {
        let r = self.radius();
        a.iter()
            .zip(b)
            .all(|(p, q)| p.turn == 0 || r == 0.0 || (p.length - q.length).abs() < FRAC_PI_2 * r)
    }

    /// The root of word `w`'s `h - level` on `[a, b]`, where it goes from negative to >= 0:
    /// regula falsi with the Illinois step (superlinear; halving a stale end's value keeps
    /// the bracket shrinking from both sides), falling back to halving when an interpolated
    /// point leaves the bracket. None when the word vanishes inside or its length jumps there,
    /// or when the root is surely after `before`.
    /// `a` and `b` come with `h` there (and the path at `b`).
    fn refine(
        &self,
        start: [f64; 2],
        w: usize,
        (mut a, ha): (f64, f64),
        (mut b, hb, mut pb): (f64, f64, [Piece; 3]),
        level: f64,
        before: f64,
    ) -> Option<(f64, [Piece; 3])> {
        let mut fa = ha - level;
        // fa and fb weight the interpolation (halved when stale); at_b is h - level at b.
        let mut fb = hb - level;
        let mut at_b = fb;
        let mut kept = 0i8; // which end stayed last time: -1 a, +1 b
        for _ in 0..200 {
            if at_b <= 1e-3 * self.tol(b) {
                break;
            }
            if a > before {
                return None;
            }
            let mut m = b - fb * (b - a) / (fb - fa);
            if !(m > a && m < b) {
                m = 0.5 * (a + b);
                if !(m > a && m < b) {
                    break;
                }
            }
            let (hm, pm) = self.gap(start, w, m)?;
            let fm = hm - level;
            if fm >= 0.0 {
                (b, fb, at_b, pb) = (m, fm, fm, pm);
                if kept == -1 {
                    fa *= 0.5;
                }
                kept = -1;
            } else {
                (a, fa) = (m, fm);
                if kept == 1 {
                    fb *= 0.5;
                }
                kept = 1;
            }
        }
        (at_b <= self.tol(b)).then_some((b, pb))
    }

    /// [`Turning::path`] of each row of `d` (`n x 2`), in parallel; fails with
    /// [`interrupted`] when `stop` is requested.
    pub fn paths(&self, d: &[f64], stop: &Stop) -> Result<Vec<TurnPath>> {
        if !d.len().is_multiple_of(2) {
            return Err(Error::new("displacements", "expected rows of 2 numbers"));
        }
        d.par_chunks(2)
            .with_min_len(64)
            .map(|row| {
                if stop.requested() {
                    return Err(interrupted());
                }
                self.path([row[0], row[1]])
            })
            .collect()
    }
}
