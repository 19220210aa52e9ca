//! The aircraft model's switch plans (docs/model.md, "The aircraft model"): Earth speed in
//! `[min_speed, max_speed]` changing at most at `acceleration` (up) and `deceleration`
//! (down), turn rate at most `omega_max` commanded through the actuator delay, climb rate at
//! most `climb_rate`.
//!
//! A plan is a word of the least-time structure (docs/model.md, "Least-time plans"): turns at
//! the full rate and straights, flown while the speed follows a bang-bang profile, solved
//! from closed-form pieces by Newton's method (`word`). Every word is flyable by
//! construction; the plan is the earliest word that solves.

use super::extremal::{extremal_code, extremal_seeds, is_free, Extremal, Word};
use super::map::{keep_leads, Lead};
use super::pinned::pinned_code;
use super::speed::{Bang, Profile, Rates};
use super::word::{fly, Problem, Shape, Solved};
use crate::error::{Error, Result};
use crate::turn::Heading;
use dubins_paths::PathType;
use std::f64::consts::TAU;

/// Word codes of a plan (`Plan::word`): speed only, the matched words, the free-heading words.
pub const WORD_NAMES: [&str; 17] = [
    "S", "LSL", "RSR", "LSR", "RSL", "LRL", "RLR", "LS", "RS", "SL", "SR", "LR", "RL", "L", "R",
    "LRLR", "RLRL",
];
/// The most pieces a plan has: a jump, the delay and three heading pieces overlapping a
/// speed profile of three pieces, a jump, and a final hold.
pub const MAX_PIECES: usize = super::extremal::CAP;
/// The longest actuator delay a plan takes (s, about 30 years).
pub const MAX_DELAY: f64 = 1e9;
/// A slot within this distance (m) is reached: a plan ends this close to it.
pub const ARRIVED: f64 = 1e-6;

/// One piece of a plan: turn rate (rad/s, + left), rate of change of the speed (m/s^2),
/// climb rate (m/s), duration (s). A piece of zero duration is an instant change (only
/// without an acceleration or a climb limit): its speed column is then the jump in speed
/// (m/s), its climb column the jump in altitude (m).
pub type Segment = [f64; 4];

/// A switch plan: its time, a certified lower bound on the least time of the model, the
/// word, and its pieces in flight order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub time: f64,
    pub bound: f64,
    pub word: u8,
    pub segments: Vec<Segment>,
}

/// Where a plan starts: the heading (rad, from the leader's) and the Earth speed. The slot
/// state is heading 0 at the slot speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartState {
    pub heading: f64,
    pub speed: f64,
}

/// A horizontal plan: its time, word code, pieces (no climb), lower bound, and the words
/// worth re-solving for a nearby switch (`map`).
pub(super) struct Horizontal {
    pub time: f64,
    pub code: u8,
    pub pieces: Vec<Segment>,
    pub bound: f64,
    pub leads: Vec<Lead>,
}

/// The aircraft and its leader, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aircraft {
    pub(super) leader: f64,
    pub(super) max: f64,
    pub(super) min: f64,
    pub(super) accel: Option<f64>,
    pub(super) decel: Option<f64>,
    pub(super) omega: f64,
    pub(super) delay: f64,
    pub(super) climb: Option<f64>,
    pub(super) heading: Heading,
}

fn positive_or_none(name: &str, v: Option<f64>) -> Result<()> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(Error::new(
            name,
            format!("must be finite and > 0 (or None for no limit), got {x}"),
        )),
        _ => Ok(()),
    }
}

/// The matched words in code order (codes 1..=6), with their Dubins types for first guesses.
const MATCHED: [(Shape, PathType); 6] = [
    (Shape::Csc(1, 1), PathType::LSL),
    (Shape::Csc(-1, -1), PathType::RSR),
    (Shape::Csc(1, -1), PathType::LSR),
    (Shape::Csc(-1, 1), PathType::RSL),
    (Shape::Ccc(1), PathType::LRL),
    (Shape::Ccc(-1), PathType::RLR),
];

impl Aircraft {
    /// `0 <= leader_speed < max_speed`, `0 <= min_speed <= max_speed` (default: the leader's
    /// speed, clamped into the envelope), `omega_max` finite and at least 2 pi / 1e9, `0 <= delay <= 1e9`,
    /// `acceleration` and `climb_rate` finite and `> 0` when given. Slowing down is as fast
    /// as speeding up unless [`Aircraft::with_deceleration`] says otherwise.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        leader_speed: f64,
        max_speed: f64,
        min_speed: Option<f64>,
        acceleration: Option<f64>,
        omega_max: f64,
        delay: f64,
        climb_rate: Option<f64>,
        heading: Heading,
    ) -> Result<Self> {
        // The same checks and messages as the straight-line model's.
        crate::motion::Speeds::new(leader_speed, max_speed, None)?;
        let min = min_speed.unwrap_or(leader_speed.min(max_speed));
        if !(min.is_finite() && min >= 0.0 && min <= max_speed) {
            return Err(Error::new(
                "min_speed",
                format!("must be finite, >= 0 and <= max_speed ({max_speed}), got {min}"),
            ));
        }
        positive_or_none("acceleration", acceleration)?;
        positive_or_none("climb_rate", climb_rate)?;
        if !(omega_max.is_finite() && omega_max > 0.0) {
            return Err(Error::new(
                "omega_max",
                format!("must be finite and > 0 for the aircraft model, got {omega_max}"),
            ));
        }
        // A full turn within the longest delay: plans keep their times in the float range.
        if omega_max < TAU / MAX_DELAY {
            return Err(Error::new(
                "omega_max",
                format!(
                    "must be at least {:e} rad/s for the aircraft model (a full turn within \
                     {MAX_DELAY:e} s), got {omega_max:e}",
                    TAU / MAX_DELAY
                ),
            ));
        }
        if !(delay.is_finite() && delay >= 0.0) {
            return Err(Error::new(
                "delay",
                format!("must be finite and >= 0, got {delay}"),
            ));
        }
        // Every plan lasts at least its delay; beyond this its times lose their digits.
        if delay > MAX_DELAY {
            return Err(Error::new(
                "delay",
                format!("must be at most {MAX_DELAY:e} s for the aircraft model, got {delay:e}"),
            ));
        }
        Ok(Aircraft {
            leader: leader_speed,
            max: max_speed,
            min,
            accel: acceleration,
            decel: acceleration,
            omega: omega_max,
            delay,
            climb: climb_rate,
            heading,
        })
    }

    /// The same aircraft slowing down at most at `deceleration` (m/s^2, finite and > 0); it
    /// needs an acceleration limit (a pair of rates, or none).
    pub fn with_deceleration(self, deceleration: f64) -> Result<Self> {
        positive_or_none("acceleration", Some(deceleration))?;
        if self.accel.is_none() {
            return Err(Error::new(
                "acceleration",
                "a rate of slowing down needs a rate of speeding up too (give a pair)",
            ));
        }
        Ok(Aircraft {
            decel: Some(deceleration),
            ..self
        })
    }

    /// The speed of a UAV in its slot: the leader's, clamped into the envelope.
    pub fn slot_speed(&self) -> f64 {
        self.leader.clamp(self.min, self.max)
    }

    /// The slot state: heading 0 at the slot speed.
    pub fn slot_state(&self) -> StartState {
        StartState {
            heading: 0.0,
            speed: self.slot_speed(),
        }
    }

    pub fn heading(&self) -> Heading {
        self.heading
    }

    /// `(leader_speed, min_speed, max_speed)`.
    pub fn speeds(&self) -> (f64, f64, f64) {
        (self.leader, self.min, self.max)
    }

    /// The greatest climb rate (None: altitude changes at once).
    pub fn climb_rate(&self) -> Option<f64> {
        self.climb
    }

    /// The rates of speeding up and slowing down (None: at once).
    pub fn rates(&self) -> (Option<f64>, Option<f64>) {
        (self.accel, self.decel)
    }

    /// The same aircraft planning to the slot state (matched heading): a plan another plan
    /// or a hold in the slot follows.
    pub fn matched(&self) -> Aircraft {
        Aircraft {
            heading: Heading::Matched,
            ..*self
        }
    }

    /// The same aircraft with its top speed capped at `top` (within `[min_speed, max_speed]`).
    pub fn capped(&self, top: f64) -> Aircraft {
        Aircraft {
            max: top.clamp(self.min, self.max),
            ..*self
        }
    }

    pub(super) fn speed_rates(&self) -> Rates {
        Rates {
            min: self.min,
            max: self.max,
            up: self.accel,
            down: self.decel,
        }
    }

    /// Checks a start state against the envelope.
    fn check_start(&self, s: &StartState) -> Result<()> {
        if !s.heading.is_finite() {
            return Err(Error::new(
                "start_heading",
                format!("must be finite, got {}", s.heading),
            ));
        }
        let tol = 1e-12 * self.max;
        if !(s.speed >= self.min - tol && s.speed <= self.max + tol) {
            return Err(Error::new(
                "start_speed",
                format!(
                    "must be in [min_speed, max_speed] = [{}, {}], got {}",
                    self.min, self.max, s.speed
                ),
            ));
        }
        Ok(())
    }

    /// The problem of a horizontal switch by `d` from `start`, ending at the slot speed
    /// (`matched`) or at any speed.
    pub(super) fn problem(&self, d: [f64; 2], start: &StartState, matched: bool) -> Problem {
        Problem {
            d,
            leader: self.leader,
            psi0: start.heading,
            v0: start.speed.clamp(self.min, self.max),
            v1: matched.then(|| self.slot_speed()),
            omega: self.omega,
            delay: self.delay,
            rates: self.speed_rates(),
            sin_cos0: start.heading.sin_cos(),
        }
    }

    /// The earliest plan of the least-time structure for the leader-frame displacement `d`:
    /// its time, word code, pieces (no climb) and lower bound. The words with a chosen speed profile (`word`) are
    /// solved first; each solution then seeds the extremals of its family (`extremal`), whose
    /// speed follows the costate, and the earliest of all is kept.
    pub(super) fn horizontal_plan(&self, d: [f64; 2], start: &StartState) -> Result<Horizontal> {
        let mut best: Option<(u8, f64, Vec<Segment>)> = None;
        // (code, solved on the free problem, solution)
        let mut found: Vec<(u8, bool, Solved)> = Vec::new();
        // Free-heading words solved from the other speed family's guesses, and the free
        // turn-turn words: extra roots, which seed extremals beside the others' earliest.
        let mut crossed: Vec<(u8, bool, Solved)> = Vec::new();
        let mut leads: Vec<(f64, Lead)> = Vec::new();
        let matched = self.problem(d, start, true);
        if let Some(s) = matched.straight() {
            found.push((0, false, s));
        }
        // A matched plan is also a free-heading plan.
        for (code, &(shape, path)) in MATCHED.iter().enumerate() {
            // The same for both speed families.
            let wiggles = self.wiggles(&matched, shape);
            for bang in [Bang::Rise, Bang::Fall] {
                let mut guesses = self.matched_guesses(&matched, shape, path, bang);
                let dubins = guesses.len();
                guesses.extend_from_slice(&wiggles);
                for &(k, x0) in &guesses {
                    if let Some(s) = matched.solve(shape, bang, k, &x0) {
                        found.push((code as u8 + 1, false, s));
                    }
                }
                // Three speed phases: the first switch a third unknown (CSC words, where the
                // straight gives the costate's direction). From a start turned away from the
                // slot, the first switch early in the first turn (slow down to turn tighter)
                // from the Dubins guesses too.
                if matches!(shape, Shape::Csc(..)) && self.accel.is_some() {
                    let away = (start.heading.rem_euclid(TAU) - std::f64::consts::PI).abs()
                        < 0.5 * std::f64::consts::PI;
                    for (i, &(k, x0)) in guesses.iter().enumerate() {
                        let shares: &[f64] = match (i < dubins, away) {
                            (false, _) => &[0.25],
                            (true, true) => &[0.1, 0.3, 0.7],
                            (true, false) => &[],
                        };
                        for &share in shares {
                            let x = [x0[0], x0[1], share * x0[0]];
                            let x = if i < dubins {
                                x
                            } else {
                                [x0[0], x0[1], 0.25 * x0[1]]
                            };
                            if let Some(s) = matched.solve(shape, bang, k, &x) {
                                found.push((code as u8 + 1, false, s));
                            }
                        }
                    }
                }
            }
        }
        let free = self.problem(d, start, false);
        let rated = self.accel.is_some() && self.decel.is_some();
        if self.heading == Heading::Free {
            if let Some(s) = free.straight() {
                found.push((0, true, s));
            }
            for (code, shape) in [Shape::Cs(1), Shape::Cs(-1), Shape::Sc(1), Shape::Sc(-1)]
                .into_iter()
                .enumerate()
            {
                for bang in [Bang::Rise, Bang::Fall] {
                    for (k, x0) in self.free_guesses(&free, shape, bang) {
                        if let Some(s) = free.solve(shape, bang, k, &x0) {
                            found.push((code as u8 + 7, true, s));
                        }
                        // A dip first (rate limits, turn then straight): slowing down turns
                        // tighter, and the speed then ramps to its bound.
                        if rated && matches!(shape, Shape::Cs(_)) {
                            for share in [0.2, 0.5] {
                                let x = [x0[0], x0[1], share * x0[0]];
                                if let Some(s) = free.solve(shape, bang, k, &x) {
                                    found.push((code as u8 + 7, true, s));
                                }
                            }
                        }
                        // Each family's guesses seed the other family too: a guess made at
                        // one profile's mean speed can miss the small turn that the other's
                        // finds (a tangent on the far side of a larger circle), measured on
                        // random states.
                        let other = if bang == Bang::Rise {
                            Bang::Fall
                        } else {
                            Bang::Rise
                        };
                        if let Some(s) = free.solve(shape, other, k, &x0) {
                            crossed.push((code as u8 + 7, true, s));
                        }
                    }
                }
            }
            // Turn, then the opposite turn (slowing to the limit and holding while it
            // turns, say): from a few shares of a few times, as no tangent seeds it.
            let lo = free.delay + d[0].hypot(d[1]) / self.max;
            for s1 in [1i8, -1] {
                for bang in [Bang::Rise, Bang::Fall] {
                    for grow in [1.3, 1.8, 2.6] {
                        let t = lo.max(free.delay + 1e-3) * grow;
                        for share in [0.1, 0.35] {
                            let x0 = [share * (t - free.delay), t];
                            if let Some(s) = free.solve(Shape::Cc(s1), bang, 0.0, &x0) {
                                crossed.push((if s1 > 0 { 11 } else { 12 }, true, s));
                            }
                        }
                    }
                }
            }
        }
        // What the crossed guesses add: only roots the own guesses did not find.
        let same = |a: &Solved, b: &Solved| {
            a.shape == b.shape
                && a.bang == b.bang
                && a.k == b.k
                && (a.time - b.time).abs() <= 1e-9 * (1.0 + b.time)
        };
        crossed.retain(|c| !found.iter().any(|f| same(&f.2, &c.2)));
        crossed.sort_by(|a, b| a.2.time.total_cmp(&b.2.time));
        crossed.dedup_by(|a, b| same(&a.2, &b.2));
        for (code, free, s) in found.iter().chain(&crossed) {
            offer(&mut best, *code, s.time, self.pieces(s, start));
            leads.push((s.time, Lead::of_word(*free, *code, s)));
        }
        // A plan this close to the bound is kept as it is.
        let mut lb = 0.0;
        if let Some(top) = best.as_ref().map(|b| b.1) {
            lb = super::bound::lower_bound(self, d, start, top);
            if top <= lb * AT_BOUND {
                found.clear();
                crossed.clear();
            }
        }
        // The earliest solutions seed the extremals (later ones, measured, never gave the
        // plan).
        found.sort_by(|a, b| a.2.time.total_cmp(&b.2.time));
        // One seed per root: a word solved from two guesses is the same solution.
        found.dedup_by(|a, b| same(&a.2, &b.2));
        // The crossed roots seed extremals beside the own guesses' earliest (not instead).
        let seeds: Vec<&(u8, bool, Solved)> = found
            .iter()
            .take(SEEDED)
            .chain(crossed.iter().take(SEEDED_CROSSED))
            .collect();
        // Matched extremals holding a speed bound, whose held versions are solved last (so
        // that the plans they find move no time the other guesses are placed at).
        let mut held: Vec<(f64, Word, f64, Vec<f64>)> = Vec::new();
        let holds = |e: &Extremal| {
            rated
                && matches!(e.word, Word::Csc(..) | Word::Cc(_))
                && e.n < 4
                && e.pieces.iter().any(|p| p[1] == 0.0 && p[3] > 0.0)
        };
        let mut extremal = |best: &mut Option<(u8, f64, Vec<Segment>)>, free: bool, e: Extremal| {
            leads.push((e.time, Lead::of_extremal(free, &e)));
            offer(best, extremal_code(e.word), e.time, e.pieces);
        };
        for (_, _, s) in seeds {
            let on_free =
                s.speed.end_jump == 0.0 && self.heading == Heading::Free && is_free(s.shape);
            let p = if on_free { &free } else { &matched };
            for (word, k, x0) in extremal_seeds(p, s, rated) {
                if let Some(e) = p.solve_extremal(word, k, &x0) {
                    if !on_free && holds(&e) {
                        held.push((e.time, word, k, e.x[..e.n as usize].to_vec()));
                    }
                    extremal(&mut best, on_free, e);
                }
            }
            if self.heading == Heading::Free && !is_free(s.shape) {
                for (word, k, x0) in extremal_seeds(&free, s, rated) {
                    if let Some(e) = free.solve_extremal(word, k, &x0) {
                        extremal(&mut best, true, e);
                    }
                }
            }
        }
        // The words whose costate direction is free, seeded at times from the bound up to
        // the best plan so far.
        if let Some(top) = best.as_ref().map(|b| b.1) {
            // A matched plan lasts at least its speed change.
            let change = self
                .speed_rates()
                .change_time(start.speed, self.slot_speed());
            let mut times: Vec<f64> = Vec::with_capacity(6);
            for t in [
                lb,
                1.1 * lb,
                1.25 * lb,
                1.45 * lb,
                1.7 * lb,
                1.05 * change,
                0.9 * top,
            ] {
                if t > lb * (1.0 - 1e-12)
                    && t < top
                    && times.iter().all(|u| (t - u).abs() > 0.03 * u)
                {
                    times.push(t);
                }
            }
            // Already at the bound: nothing to gain.
            if top <= lb * AT_BOUND {
                times.clear();
            }
            let k0 = (start.heading / TAU).round();
            // (problem, word, full turns, share of the first turn, speed one way)
            let mut tries: Vec<(&Problem, Word, f64, f64, bool)> = Vec::new();
            for s1 in [1i8, -1] {
                tries.push((&matched, Word::Cc(s1), k0, 0.5, false));
                tries.push((&matched, Word::Ccc(s1), k0, 0.25, false));
                // A loop: far behind, a full turn can beat the weave; or a loop with a short
                // straight, where the full turn alone falls short.
                tries.push((&matched, Word::Cc(s1), k0 + f64::from(s1), 0.5, false));
                let loop_straight = Word::Csc(s1, s1);
                tries.push((&matched, loop_straight, k0 + f64::from(s1), 0.8, false));
                if self.heading == Heading::Free {
                    tries.push((&free, Word::Cc(s1), k0, 0.5, false));
                    // A fast start close to the slot: a short turn, then a long opposite
                    // one, slowing down all the way.
                    if rated {
                        tries.push((&free, Word::Cc(s1), k0, 0.2, true));
                    }
                    tries.push((&free, Word::C(s1), k0, 0.0, false));
                }
            }
            for (p, word, k, share, one_way) in tries {
                // Matched weaves keep twice the guesses: one weave far behind and beside
                // was found only by its fourth to sixth (measured on the reference cases).
                let keep = if matches!(word, Word::Cc(_)) && p.v1.is_some() {
                    6
                } else {
                    3
                };
                for x0 in p.phi_seeds(word, k, &times, share, one_way, keep) {
                    if let Some(e) = p.solve_extremal(word, k, &x0) {
                        if p.v1.is_some() && holds(&e) {
                            held.push((e.time, word, k, e.x[..e.n as usize].to_vec()));
                        }
                        extremal(&mut best, p.v1.is_none(), e);
                    }
                }
            }
            // The speed change alone sets the time (matched, the bound at the change time):
            // four turns while the speed changes one way.
            let near = best.as_ref().is_some_and(|b| b.1 <= change * AT_BOUND);
            if rated && start.speed != self.slot_speed() && change >= 0.98 * lb && !near {
                for s1 in [1i8, -1] {
                    let word = Word::Cccc(s1);
                    for x0 in matched.monotone_seeds(word, k0, change, 3) {
                        if let Some(e) = matched.solve_extremal(word, k0, &x0) {
                            extremal(&mut best, false, e);
                        }
                    }
                }
                // Where those seeds miss: four pieces at the change time from a grid of
                // guesses, every heading multiple they can close.
                let near = best.as_ref().is_some_and(|b| b.1 <= change * AT_BOUND);
                if !near {
                    if let Some(f) = self.pinned(&matched) {
                        leads.push((
                            f.time,
                            Lead::Pinned {
                                word: f.word,
                                k: f.k,
                                x: f.x,
                            },
                        ));
                        let pieces = self.flown_pieces(f.time, &f.turns, &f.speed, start);
                        offer(&mut best, pinned_code(f.word), f.time, pieces);
                    }
                }
            }
        }
        // Full loops, where their fixed time beats every plan so far (far behind the slot).
        if rated {
            let k0 = (start.heading / TAU).round();
            for s1 in [1i8, -1] {
                for k in [k0 - 1.0, k0, k0 + 1.0] {
                    let turn = (TAU * k - start.heading) / (f64::from(s1) * self.omega);
                    let beaten = best.as_ref().is_some_and(|b| self.delay + turn >= b.1);
                    if !(turn > 0.0) || beaten {
                        continue;
                    }
                    if let Some((t, turns, speed)) = matched.full_loop(s1, k) {
                        let code = loop_code(s1);
                        leads.push((t, Lead::Loop { s1, k }));
                        offer(
                            &mut best,
                            code,
                            t,
                            self.flown_pieces(t, &turns, &speed, start),
                        );
                    }
                }
            }
        }
        // Held extremals: the speed costate jumps where the speed first reaches a bound (the
        // junction of a state constraint), from the guesses of their continuous versions.
        if best.as_ref().is_some_and(|b| b.1 <= lb * AT_BOUND) {
            held.clear();
        }
        held.sort_by(|a, b| a.0.total_cmp(&b.0));
        held.dedup_by(|a, b| a.1 == b.1 && (a.0 - b.0).abs() <= 1e-9 * (1.0 + b.0));
        for (_, word, k, x0) in held.into_iter().take(HELD) {
            let x = [x0.as_slice(), &[0.0]].concat();
            if let Some(e) = matched.solve_extremal(word, k, &x) {
                leads.push((e.time, Lead::of_extremal(false, &e)));
                offer(&mut best, extremal_code(e.word), e.time, e.pieces);
            }
        }
        let (code, time, pieces) = best.ok_or_else(|| {
            Error::new(
                "target",
                "no plan found for this displacement (a bug: please report the input)",
            )
        })?;
        Ok(Horizontal {
            time,
            code,
            pieces,
            bound: lb.min(time),
            leads: keep_leads(leads, time),
        })
    }

    /// The plan for the leader-frame displacement `d` (slot minus UAV, 2 or 3 numbers) from
    /// the slot state.
    pub fn plan(&self, d: &[f64]) -> Result<Plan> {
        self.plan_from(d, &self.slot_state())
    }

    /// The plan for the leader-frame displacement `d` from `start` (heading and speed).
    pub fn plan_from(&self, d: &[f64], start: &StartState) -> Result<Plan> {
        if !d.iter().all(|x| x.is_finite()) {
            return Err(Error::new(
                "target",
                "must be finite (NaN or infinity found)",
            ));
        }
        self.check_start(start)?;
        let dz = if d.len() == 3 { d[2] } else { 0.0 };
        let at_slot = start.heading.rem_euclid(TAU) == 0.0 && start.speed == self.slot_speed();
        // A UAV this close to its slot, in the slot state, is in it: plans reach the slot to
        // this tolerance.
        let flat = if d[0].hypot(d[1]) <= ARRIVED && at_slot {
            [0.0, 0.0]
        } else {
            [d[0], d[1]]
        };
        let climb_time = match self.climb {
            Some(c) => dz.abs() / c,
            None => 0.0,
        };
        let mut cand = if flat == [0.0, 0.0] {
            None
        } else {
            Some(self.horizontal_plan(flat, start)?)
        };
        let mut time = cand.as_ref().map_or(0.0, |c| c.time);
        // A climb that outlasts the horizontal plan: the UAV holds its slot speed at the end
        // of a matched plan (zero leader-frame shift) until it has climbed.
        let mut extra = 0.0;
        if climb_time > time {
            if self.slot_speed() != self.leader {
                return Err(Error::new(
                    "target",
                    "a climb longer than the horizontal switch needs the UAV to hold its slot \
                     speed, and the leader's speed is outside [min_speed, max_speed]",
                ));
            }
            let ends_in_slot_state = |c: &Horizontal| {
                let f = super::fly::fly_segments_from(
                    &c.pieces,
                    self.leader,
                    start.speed,
                    start.heading,
                );
                f.speed == self.slot_speed()
            };
            if cand.as_ref().is_some_and(|c| !ends_in_slot_state(c)) {
                cand = Some(
                    Aircraft {
                        heading: Heading::Matched,
                        ..*self
                    }
                    .horizontal_plan(flat, start)?,
                );
            }
            let flat_time = cand.as_ref().map_or(0.0, |c| c.time);
            time = climb_time.max(flat_time);
            extra = time - flat_time;
        }
        // The horizontal bound holds for any longer plan too; a climb that outlasts the
        // horizontal plan is its own bound.
        let bound = cand.as_ref().map_or(0.0, |c| c.bound).max(climb_time);
        let climb = if time > 0.0 { dz / time } else { 0.0 };
        let (word, mut segments) = cand.map_or((0, Vec::new()), |c| (c.code, c.pieces));
        for s in segments.iter_mut() {
            if s[3] > 0.0 {
                s[2] = climb;
            }
        }
        if extra > 0.0 {
            segments.push([0.0, 0.0, climb, extra]);
        }
        if self.climb.is_none() && time == 0.0 && dz != 0.0 {
            segments.push([0.0, 0.0, dz, 0.0]);
        }
        Ok(Plan {
            time,
            bound: bound.min(time),
            word,
            segments,
        })
    }

    /// The pieces of a solved word in flight order (no climb).
    fn pieces(&self, c: &Solved, start: &StartState) -> Vec<Segment> {
        self.flown_pieces(c.time, &c.turns, &c.speed, start)
    }

    /// The pieces of heading pieces `turns` flown with `speed`, lasting `time`.
    pub(super) fn flown_pieces(
        &self,
        time: f64,
        turns: &[(f64, f64)],
        speed: &Profile,
        start: &StartState,
    ) -> Vec<Segment> {
        let mut out = Vec::with_capacity(MAX_PIECES);
        // Pieces of a rounding's length are left out (the end moves by less than 1e-12 m).
        let tiny = 1e-14 * (1.0 + time);
        fly(
            crate::kinematics::State::new(0.0, 0.0, start.heading, start.speed),
            turns,
            speed,
            |turn, accel, dur| {
                if dur == 0.0 || dur > tiny {
                    out.push([turn, accel, 0.0, dur]);
                }
            },
        );
        out
    }
}

/// The word code of a full loop turning `s1` (`WORD_NAMES`: "L", "R").
pub(super) fn loop_code(s1: i8) -> u8 {
    if s1 > 0 {
        13
    } else {
        14
    }
}

/// A plan within this factor of its bound is not improved on.
const AT_BOUND: f64 = 1.002;

/// Solutions of the chosen-profile words that seed extremals, earliest first, and of those
/// solved from the other speed family's guesses.
const SEEDED: usize = 6;
const SEEDED_CROSSED: usize = 3;
/// The earliest extremals holding a speed bound whose held versions are solved.
const HELD: usize = 2;

/// Seeds per word: the first roots of its constant-speed version.
pub(super) const SEEDS: usize = 3;

/// Plans within this share of each other's time are ties (mirror-image words, and Newton's
/// own rounding): a tie goes to the lower word code (the straight flight first), so that
/// which word is chosen does not flip when a slot moves by a micrometre.
const TIE: f64 = 1e-9;

/// Whether a plan of time `t` and word `code` is preferred to one of `best` and `best_code`.
pub(super) fn prefer(t: f64, code: u8, best: f64, best_code: u8) -> bool {
    let tie = TIE * best.max(1.0);
    t < best - tie || (t <= best + tie && code < best_code)
}

/// Keeps the plan `(code, time, pieces)` in `best` when it is preferred.
fn offer(best: &mut Option<(u8, f64, Vec<Segment>)>, code: u8, time: f64, pieces: Vec<Segment>) {
    if best
        .as_ref()
        .is_none_or(|(c, b, _)| prefer(time, code, *b, *c))
    {
        *best = Some((code, time, pieces));
    }
}
