//! Collision-free reconfiguration (docs/model.md, "Collision-free reconfiguration"):
//! prioritized planning in space-time. UAVs are planned one at a time in priority order; each
//! takes its least-time plan and the earliest departure delay (waiting in its slot, still in
//! the leader frame) at which it keeps `safety_distance` from the flights already planned,
//! from the UAVs not yet planned (waiting at their starts) and from the leader. When no wait
//! clears it, slower envelopes of the same aircraft are tried (other paths in space), then
//! detours. Switches no wait clears (a target on another UAV's start) are planned with side
//! steps to holding points (`holding`), and the plan that arrives first is kept.
//!
//! Guarantee (revised prioritized planning): when starts and targets are pairwise at least
//! `safety_distance` apart and from the leader, and each UAV's path keeps that distance from
//! the starts of the UAVs after it and the targets of the UAVs before it, every UAV finds a
//! delay: once the flights planned before it have ended, everything it must avoid is still,
//! and its path clears all of it. The check of the starts and targets is made first; a switch
//! no plan of the search clears is reported by name.

mod expand;
mod holding;
mod lanes;
mod levels;
pub mod path;

use crate::error::{Error, Result};
use crate::flight::{Aircraft, Plan, Segment};
use crate::motion::Speeds;
pub use path::{closest, least_separation, separated, Closest, Path};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Mutex;

/// Who flies the switch: the aircraft model's plans, or the thesis' straight lines.
#[derive(Clone, Copy, Debug)]
pub enum Model {
    Aircraft(Aircraft),
    Line(Speeds),
}

impl Model {
    /// The model for a flight another flight or a hold follows: aircraft plans end in the
    /// slot state (matched heading), where the next starts.
    fn matched(&self) -> Model {
        match self {
            Model::Aircraft(a) => Model::Aircraft(a.matched()),
            Model::Line(_) => *self,
        }
    }
}

/// One UAV's safe flight: its departure delay, its flight time after the delay, its pieces
/// (aircraft model; none for straight lines), its plan's word, and the UAV (index; `n` for the
/// leader) whose conflict set its delay last, if it waited.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    pub delay: f64,
    pub time: f64,
    pub segments: Vec<Segment>,
    pub word: u8,
    pub waited_for: Option<usize>,
    /// The top speed of the envelope the plan was made in (below `max_speed` when a slower
    /// plan was needed to clear a start or a target).
    pub max_speed: f64,
    /// The point a detour passes through (the flight is then two plans, or two legs), or
    /// the holding point of a side step.
    pub via: Option<[f64; 3]>,
    /// After the delay: each leg's end point and duration (s) in flight order; a hold
    /// repeats its point. Durations sum to `time`.
    pub route: Vec<([f64; 3], f64)>,
}

/// A switch planned without collisions.
#[derive(Clone, Debug, PartialEq)]
pub struct Deconflicted {
    pub flights: Vec<Flight>,
    /// When the last UAV arrives, with avoidance and without (every UAV leaving at once).
    pub makespan: f64,
    pub free_makespan: f64,
    /// The least separation of any pair (the leader counted as UAV `n`), certified.
    pub closest: Closest,
    pub pair: (usize, usize),
}

/// Departure delays are searched in steps no finer than this (s): the earliest clear delay
/// is found to within it.
pub const DELAY_STEP: f64 = 0.02;
/// Closest approaches are certified to this many metres.
pub const TOLERANCE: f64 = 1e-6;
/// Shares of the speed range above the leader's tried, in order, when the
/// least-time plan cannot clear the others' starts or targets by waiting.
const SLOWER: [f64; 4] = [1.0, 0.75, 0.5, 0.25];

fn point(rows: &[f64], dim: usize, i: usize) -> [f64; 3] {
    let r = &rows[i * dim..(i + 1) * dim];
    [r[0], r[1], if dim == 3 { r[2] } else { 0.0 }]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The name of UAV `i` of `n` in messages (`n` is the leader): numbered from 1, as mission
/// files name them (row 0 is "UAV 1").
fn who(i: usize, n: usize) -> String {
    if i == n {
        "the leader".to_string()
    } else {
        format!("UAV {}", i + 1)
    }
}

/// A UAV's candidate flight leaving at once, with its plan's details.
#[derive(Clone)]
pub(crate) struct Candidate {
    path: Path,
    time: f64,
    segments: Vec<Segment>,
    word: u8,
    max_speed: f64,
    via: Option<[f64; 3]>,
    /// Each leg's end point and duration, in flight order (a hold repeats its point).
    route: Vec<([f64; 3], f64)>,
}

impl Candidate {
    /// The flight of this candidate leaving after `delay`, its wait set by `waited_for`.
    fn flight(self, delay: f64, waited_for: Option<usize>) -> (Path, Flight) {
        let flight = Flight {
            delay,
            time: self.time,
            segments: self.segments,
            word: self.word,
            waited_for,
            max_speed: self.max_speed,
            via: self.via,
            route: self.route,
        };
        (self.path, flight)
    }

    /// This flight, then a hold of `hold` seconds at its end, then `next` (which starts
    /// there): one flight from this one's start.
    fn then(&self, model: &Model, from: [f64; 3], hold: f64, next: &Candidate) -> Candidate {
        let end = self.route.last().map_or(from, |r| r.0);
        let mut route = self.route.clone();
        let mut segments = self.segments.clone();
        if hold > 0.0 {
            route.push((end, hold));
            if !segments.is_empty() || !next.segments.is_empty() {
                segments.push([0.0, 0.0, 0.0, hold]);
            }
        }
        route.extend(next.route.iter().copied());
        segments.extend(next.segments.iter().copied());
        Candidate {
            path: build(model, from, &route, &segments),
            time: self.time + hold + next.time,
            segments,
            word: self.word,
            max_speed: self.max_speed.max(next.max_speed),
            via: self.via.or(Some(end)),
            route,
        }
    }
}

/// The leader-frame flight from `from` along `route` (straight legs and holds) or, for the
/// aircraft model, of its `segments` flown from the slot state.
fn build(model: &Model, from: [f64; 3], route: &[([f64; 3], f64)], segments: &[Segment]) -> Path {
    match model {
        Model::Line(speeds) => {
            let mut points = vec![from];
            points.extend(route.iter().map(|r| r.0));
            let legs: Vec<f64> = route.iter().map(|r| r.1).collect();
            Path::polyline(&points, &legs, speeds.acceleration())
        }
        Model::Aircraft(a) => Path::plane(from, segments, a.speeds().0, a.slot_speed()),
    }
}

/// The aircraft plans made in one switch, by displacement and top speed: a plan depends on
/// nothing else, and the search asks for the same legs many times.
pub(crate) type Cache = Mutex<HashMap<[u64; 5], Plan>>;

/// The plan of `aircraft` for the displacement `d`, made once per switch.
fn planned(aircraft: &Aircraft, d: &[f64], cache: &Cache) -> Result<Plan> {
    let top = aircraft.speeds().2;
    let key = [
        d[0].to_bits(),
        d[1].to_bits(),
        d.get(2).copied().unwrap_or(0.0).to_bits(),
        top.to_bits(),
        u64::from(aircraft.heading() == crate::turn::Heading::Matched),
    ];
    if let Some(p) = cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
        return Ok(p);
    }
    let p = aircraft.plan(d)?;
    if let Ok(mut c) = cache.lock() {
        c.insert(key, p.clone());
    }
    Ok(p)
}

/// A UAV's flight through `points` (start, any waypoints, end) leaving at once: the
/// aircraft's plans with their top speed `share` of the way above the leader's (each plan
/// ends in the slot state, where the next starts), or straight legs.
pub(crate) fn candidate(
    model: &Model,
    points: &[[f64; 3]],
    dim: usize,
    share: f64,
    cache: &Cache,
) -> Result<Candidate> {
    let disp = |p: [f64; 3], q: [f64; 3]| -> Vec<f64> { (0..dim).map(|c| q[c] - p[c]).collect() };
    let mut route = Vec::with_capacity(points.len());
    let mut segments = Vec::new();
    let mut word = None;
    let top = match model {
        Model::Line(speeds) => {
            for w in points.windows(2) {
                route.push((w[1], speeds.switch_time(&disp(w[0], w[1]))));
            }
            speeds.max()
        }
        Model::Aircraft(a) => {
            let (leader, _, high) = a.speeds();
            let top = leader + share * (high - leader);
            let slower = a.capped(top);
            let legs = points.len() - 1;
            for (k, w) in points.windows(2).enumerate() {
                // A leg another leg follows ends in the slot state, where the next starts.
                let leg = if k + 1 < legs {
                    slower.matched()
                } else {
                    slower
                };
                let plan = planned(&leg, &disp(w[0], w[1]), cache)?;
                word.get_or_insert(plan.word);
                route.push((w[1], plan.time));
                segments.extend(plan.segments);
            }
            top
        }
    };
    let time: f64 = route.iter().map(|r| r.1).sum();
    if !time.is_finite() {
        return Err(Error::new(
            "max_speed",
            "a flight time beyond the float range for these speeds and distances",
        ));
    }
    Ok(Candidate {
        path: build(model, points[0], &route, &segments),
        time,
        segments,
        word: word.unwrap_or(0),
        max_speed: top,
        via: (points.len() > 2).then(|| points[1]),
        route,
    })
}

/// Detour points around an obstacle at `c` that the straight flight from `from` to `to`
/// cannot clear: beside it, away from the path first, at growing multiples of the safety
/// distance; in 3-D also above and below it (altitude layers).
fn detours(from: [f64; 3], to: [f64; 3], c: [f64; 3], limit: f64, dim: usize) -> Vec<[f64; 3]> {
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let len = dx.hypot(dy);
    let n = if len > 0.0 {
        [-dy / len, dx / len]
    } else {
        [0.0, 1.0]
    };
    let side = (c[0] - from[0]) * n[0] + (c[1] - from[1]) * n[1];
    // Around the side of the path the obstacle is not on (either when it is on the path).
    let first = if side > 0.0 { -1.0 } else { 1.0 };
    let mut out = Vec::new();
    for k in DETOURS {
        for s in [first, -first] {
            out.push([
                c[0] + s * k * limit * n[0],
                c[1] + s * k * limit * n[1],
                c[2],
            ]);
        }
        if dim == 3 {
            for s in [1.0, -1.0] {
                out.push([c[0], c[1], c[2] + s * k * limit]);
            }
        }
    }
    out
}

/// Detour distances from an obstacle, in safety distances.
const DETOURS: [f64; 3] = [1.5, 2.5, 4.0];

/// The first obstacle (in order) that `path` comes closer than `limit` to, with the distance
/// attained there.
fn first_conflict(path: &Path, obstacles: &[(usize, Path)], limit: f64) -> Option<(usize, f64)> {
    obstacles.iter().enumerate().find_map(|(k, (_, o))| {
        if path.apart(o) >= limit {
            return None;
        }
        let c = closest(path, o, TOLERANCE, Some(limit));
        (c.distance < limit || c.lower < limit).then_some((k, c.distance))
    })
}

/// The earliest delay at which `base` clears every obstacle, the obstacle it last waited
/// for, or the obstacle that no wait clears.
fn earliest(
    base: &Path,
    obstacles: &[(usize, Path)],
    limit: f64,
    still_from: f64,
) -> std::result::Result<(f64, Option<usize>), usize> {
    let speed = base.speed_bound();
    earliest_by(
        |tau| base.delayed(tau),
        0.0,
        speed,
        obstacles,
        limit,
        still_from,
    )
}

/// The earliest departure `tau >= from` at which the flight `make(tau)` clears every
/// obstacle, the obstacle it last waited for, or the obstacle that no wait clears. From
/// `still_from` on every obstacle is still, so a conflict then is final. A later departure
/// by `delta` moves each point of the flight by at most `speed * delta`, so a conflict at
/// distance `m` persists for departures within `(limit - m) / speed`: those are skipped.
fn earliest_by(
    make: impl Fn(f64) -> Path,
    from: f64,
    speed: f64,
    obstacles: &[(usize, Path)],
    limit: f64,
    still_from: f64,
) -> std::result::Result<(f64, Option<usize>), usize> {
    let mut tau = from;
    let mut waited = None;
    let speed = speed.max(f64::MIN_POSITIVE);
    for _ in 0..MAX_WAIT_STEPS {
        let path = make(tau);
        match first_conflict(&path, obstacles, limit) {
            None => return Ok((tau, waited)),
            Some((k, m)) => {
                let (j, o) = &obstacles[k];
                // A still obstacle is in the way at every delay.
                if tau >= still_from || o.is_still() {
                    return Err(*j);
                }
                waited = Some(*j);
                // The deepest point of the conflict sets how far it certainly persists.
                let deepest = closest(&path, o, 1e-3 * limit, None).distance.min(m);
                let step = ((limit - deepest) / speed).max(DELAY_STEP);
                tau = (tau + step).min(still_from);
            }
        }
    }
    // No clear delay within the steps searched: counted as blocked by the last conflict.
    Err(waited.unwrap_or(obstacles.len()))
}

/// The most delays tried for one flight.
const MAX_WAIT_STEPS: usize = 20_000;
/// Coordinates beyond this (m) are refused: the certified search works to 1e-6 m.
pub const MAX_COORDINATE: f64 = 1e9;

/// Check the precondition: starts, targets pairwise and from the leader at least `limit`.
fn check_ends(
    start: &[f64],
    target: &[f64],
    dim: usize,
    n: usize,
    limit: f64,
    leader: bool,
) -> Result<()> {
    for (rows, name, verb) in [(start, "start", "start"), (target, "target", "end")] {
        let pts: Vec<[f64; 3]> = (0..n).map(|i| point(rows, dim, i)).collect();
        for i in 0..n {
            let mut others: Vec<(usize, [f64; 3])> = (i + 1..n).map(|j| (j, pts[j])).collect();
            if leader {
                others.push((n, [0.0; 3]));
            }
            for (j, q) in others {
                let d = dist(pts[i], q);
                if d < limit {
                    return Err(Error::new(
                        name,
                        format!(
                            "{} and {} {verb} {d:.6} m apart, closer than safety_distance \
                             ({limit} m): prioritized planning needs starts and targets at least \
                             safety_distance apart (and from the leader)",
                            who(i, n),
                            who(j, n)
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Plan one switch of `n` UAVs from `start` to `target` (leader frame, rows of `dim` = 2 or 3
/// numbers) keeping `limit` metres between every pair and, with `leader`, from the leader at
/// the origin. `order` lists the UAVs by priority (default: by index).
pub fn deconflict(
    model: &Model,
    start: &[f64],
    target: &[f64],
    dim: usize,
    limit: f64,
    leader: bool,
    order: Option<&[usize]>,
) -> Result<Deconflicted> {
    if !(limit.is_finite() && limit > 0.0) {
        return Err(Error::new(
            "safety_distance",
            format!("must be finite and > 0, got {limit}"),
        ));
    }
    if let Model::Aircraft(a) = model {
        if a.slot_speed() != a.speeds().0 {
            return Err(Error::new(
                "min_speed",
                "waiting in the slot means flying at the leader's velocity: the leader's speed \
                 must be within [min_speed, max_speed]",
            ));
        }
    }
    let n = start.len() / dim;
    for (rows, name) in [(start, "start"), (target, "target")] {
        if let Some(x) = rows.iter().find(|x| !(x.abs() <= MAX_COORDINATE)) {
            return Err(Error::new(
                name,
                format!("coordinates must be finite and within {MAX_COORDINATE:e} m of the leader, got {x}"),
            ));
        }
    }
    check_ends(start, target, dim, n, limit, leader)?;
    let shares: &[f64] = match model {
        Model::Aircraft(_) => &SLOWER,
        Model::Line(_) => &SLOWER[..1],
    };
    let cache = Cache::default();
    // Plans do not depend on the order: each UAV's least-time plan is made once, in parallel,
    // and slower ones only when needed.
    let fastest: Vec<Candidate> = (0..n)
        .into_par_iter()
        .map(|k| {
            candidate(
                model,
                &[point(start, dim, k), point(target, dim, k)],
                dim,
                1.0,
                &cache,
            )
        })
        .collect::<Result<_>>()?;
    let free_makespan = fastest.iter().map(|c| c.time).fold(0.0, f64::max);
    let mut plans: Vec<Vec<Candidate>> = fastest.into_iter().map(|c| vec![c]).collect();
    let order: Vec<usize> = match order {
        Some(o) => o.to_vec(),
        None => (0..n).collect(),
    };
    let direct = direct(
        model,
        &order,
        &mut plans,
        shares,
        (start, target, dim),
        (limit, leader),
        &cache,
    )?;
    // The earliest of the direct plan and every family of side steps.
    let makespan_of =
        |p: &[(Path, Flight)]| p.iter().map(|(_, f)| f.delay + f.time).fold(0.0, f64::max);
    let (mut best, blocked) = match direct {
        Ok(p) => (Some(p), None),
        Err(b) => (None, Some(b)),
    };
    // Nothing arrives before the lower bound: a plan that reaches it is the earliest.
    let lower_bound = free_makespan;
    let direct_found = best.is_some();
    // On straight lines the lane plan (expand, exchange, contract) always exists; it sets
    // the time the side steps must beat.
    // Under the aircraft model the lane plan (five phases along and across the track) does,
    // for flat switches.
    if !direct_found {
        let s: Vec<[f64; 3]> = (0..n).map(|k| point(start, dim, k)).collect();
        let t: Vec<[f64; 3]> = (0..n).map(|k| point(target, dim, k)).collect();
        best = match model {
            Model::Line(speeds) => expand::plan(speeds, &s, &t, dim, limit, leader),
            Model::Aircraft(a) => {
                // Flat switches have the lane plan; with a climb rate (or out of the
                // plane) also the level plan, and the earlier is kept.
                let flat = s.iter().chain(&t).all(|p| p[2] == s[0][2]);
                let (lanes, levels) = rayon::join(
                    || lanes::plan(a, &s, &t, limit, leader),
                    || match !flat || a.climb_rate().is_some() {
                        true => levels::plan(a, &s, &t, limit, leader),
                        false => Ok(None),
                    },
                );
                let (lanes, levels) = (lanes?, levels?);
                match (lanes, levels) {
                    (Some(l), Some(v)) if makespan_of(&v) < makespan_of(&l) - EARLIER => Some(v),
                    (l, v) => l.or(v),
                }
            }
        };
    }
    // The side steps' budget: fewer priority orders per family for larger switches.
    let orders = (ORDER_BUDGET / n.max(1)).clamp(MIN_ORDERS, MAX_ORDERS);
    for family in holding::FAMILIES {
        // With a direct plan, only the families that step out of cycles are tried (the
        // search budget: stepping every UAV aside rarely beats a plan that needs no step).
        if direct_found && family.all {
            continue;
        }
        let beat = best
            .as_ref()
            .map_or(f64::INFINITY, |b| makespan_of(b) - EARLIER);
        let too_many = matches!(model, Model::Aircraft(_)) && n > MAX_SIDE_STEP_UAVS;
        if beat <= lower_bound || too_many {
            break;
        }
        let p = holding::plan(
            model,
            family,
            (start, target, dim),
            (limit, leader),
            (&order, orders),
            beat,
            &cache,
        )?;
        if p.is_some() {
            best = p;
        }
    }
    let Some(done) = best else {
        let b = blocked.expect("a failed direct plan says why");
        return Err(b.error(limit, n));
    };
    let makespan = makespan_of(&done);
    let paths: Vec<Path> = done.iter().map(|(p, _)| p.clone()).collect();
    let (closest_pair, pair) = least_separation(&paths, leader);
    Ok(Deconflicted {
        flights: done.into_iter().map(|(_, f)| f).collect(),
        makespan,
        free_makespan,
        closest: closest_pair,
        pair,
    })
}

/// The direct plan (no side steps): stages, each with priority rearrangement: waiting
/// alone; then slower plans; then detours. What costs no time is tried first.
fn direct(
    model: &Model,
    order: &[usize],
    plans: &mut [Vec<Candidate>],
    shares: &[f64],
    ends: Ends<'_>,
    (limit, leader): (f64, bool),
    cache: &Cache,
) -> Result<std::result::Result<Vec<(Path, Flight)>, Blocked>> {
    let n = order.len();
    let first = order.to_vec();
    let mut order = first.clone();
    let mut tried = vec![order.clone()];
    let mut stage = 0;
    loop {
        let speeds = if stage == 0 { &shares[..1] } else { shares };
        match in_order(
            model,
            &order,
            plans,
            speeds,
            ends,
            (limit, leader, stage == 2),
            cache,
        )? {
            Ok(done) => return Ok(Ok(done)),
            Err(blocked) => {
                // Priority rearrangement: a UAV whose path crosses another's start flies after
                // it; one whose path crosses an earlier UAV's target flies before it.
                match blocked.rearranged(&order, n) {
                    Some(o) if !tried.contains(&o) && tried.len() < MAX_ORDERS => {
                        tried.push(o.clone());
                        order = o;
                    }
                    _ if stage < 2 => {
                        stage += 1;
                        order = first.clone();
                        tried = vec![order.clone()];
                    }
                    _ => return Ok(Err(blocked)),
                }
            }
        }
    }
}

/// A plan replaces the best so far only when it arrives this much earlier (s).
const EARLIER: f64 = 1e-9;
/// Under the aircraft model side steps are searched for switches of at most this many UAVs;
/// larger ones take the lane or level plan. On random dense exchanges of 25 to 50 UAVs the
/// side steps never arrived earlier (measured on 28 switches, with and without a climb
/// rate), at 20 they often do.
const MAX_SIDE_STEP_UAVS: usize = 24;
/// Priority orders tried before a switch is given up.
const MAX_ORDERS: usize = 64;
/// Priority orders times UAVs each family of side steps may try (64 orders up to 20 UAVs),
/// and the fewest orders it always tries.
const ORDER_BUDGET: usize = 1280;
const MIN_ORDERS: usize = 8;

/// Why an order failed: UAV `uav`'s path passes `blocker`'s start (not yet planned) or
/// target (planned before it), or the leader (`blocker == n`), whatever the wait.
struct Blocked {
    uav: usize,
    blocker: usize,
    start: bool,
}

impl Blocked {
    /// The order to try next, or None when none helps (the leader is in the way).
    fn rearranged(&self, order: &[usize], n: usize) -> Option<Vec<usize>> {
        if self.blocker == n {
            return None;
        }
        let (mover, before) = if self.start {
            (self.blocker, self.uav)
        } else {
            (self.uav, self.blocker)
        };
        let mut o: Vec<usize> = order.iter().copied().filter(|&j| j != mover).collect();
        let at = o.iter().position(|&j| j == before)?;
        o.insert(at, mover);
        Some(o)
    }

    fn error(&self, limit: f64, n: usize) -> Error {
        let what = if self.blocker == n {
            "the leader".to_string()
        } else if self.start {
            format!("{}'s start", who(self.blocker, n))
        } else {
            format!("{}'s target", who(self.blocker, n))
        };
        Error::new(
            "safety_distance",
            format!(
                "{}'s path passes within {limit} m of {what} in every plan searched (waits, \
                 slower plans, detours, side steps to holding points, up to {MAX_ORDERS} \
                 priority orders each): no plan found within the search budget",
                who(self.uav, n)
            ),
        )
    }
}

type Ends<'a> = (&'a [f64], &'a [f64], usize);

/// Plan the UAVs in `order`: each UAV's path and flight (by UAV), or where it got stuck.
/// `plans[k]` holds UAV k's candidates made so far (slower ones are added as needed); with
/// `detours_allowed`, a UAV that no wait and no slower plan clears tries detours.
fn in_order(
    model: &Model,
    order: &[usize],
    plans: &mut [Vec<Candidate>],
    shares: &[f64],
    (start, target, dim): Ends<'_>,
    (limit, leader, detours_allowed): (f64, bool, bool),
    cache: &Cache,
) -> Result<std::result::Result<Vec<(Path, Flight)>, Blocked>> {
    let n = order.len();
    let mut planned: Vec<Option<(Path, Flight)>> = vec![None; n];
    for (rank, &k) in order.iter().enumerate() {
        // What k must avoid: the flights planned before it, the UAVs waiting to be planned,
        // the leader.
        let mut obstacles: Vec<(usize, Path)> = Vec::with_capacity(n + 1);
        let mut still_from: f64 = 0.0;
        for &j in &order[..rank] {
            if let Some((p, _)) = &planned[j] {
                still_from = still_from.max(p.end_time());
                obstacles.push((j, p.clone()));
            }
        }
        obstacles.extend(
            order[rank + 1..]
                .iter()
                .map(|&j| (j, Path::still(point(start, dim, j)))),
        );
        if leader {
            obstacles.push((n, Path::still([0.0; 3])));
        }
        let mut found = None;
        let mut blocker = n;
        for (s, &share) in shares.iter().enumerate() {
            if plans[k].len() <= s {
                let c = candidate(
                    model,
                    &[point(start, dim, k), point(target, dim, k)],
                    dim,
                    share,
                    cache,
                )?;
                plans[k].push(c);
            }
            let c = &plans[k][s];
            match earliest(&c.path, &obstacles, limit, still_from) {
                Ok((delay, waited_for)) => {
                    found = Some((s, delay, waited_for));
                    break;
                }
                Err(j) => blocker = j,
            }
        }
        let blocked_start = order[rank + 1..].contains(&blocker);
        let mut detour = None;
        if found.is_none() && detours_allowed {
            // Around what is in the way: a detour through a point beside it.
            let (from, to) = (point(start, dim, k), point(target, dim, k));
            let c = if blocker == n {
                [0.0; 3]
            } else if blocked_start {
                point(start, dim, blocker)
            } else {
                point(target, dim, blocker)
            };
            for via in detours(from, to, c, limit, dim) {
                let cand = candidate(model, &[from, via, to], dim, 1.0, cache)?;
                if let Ok((delay, waited_for)) = earliest(&cand.path, &obstacles, limit, still_from)
                {
                    detour = Some((cand, delay, waited_for));
                    break;
                }
            }
        }
        let (c, delay, waited_for) = match (found, detour) {
            (Some((s, delay, waited_for)), _) => (plans[k][s].clone(), delay, waited_for),
            (None, Some(d)) => d,
            (None, None) => {
                return Ok(Err(Blocked {
                    uav: k,
                    blocker,
                    start: blocked_start,
                }))
            }
        };
        let (path, flight) = c.flight(delay, waited_for);
        planned[k] = Some((path.delayed(delay), flight));
    }
    Ok(Ok(planned
        .into_iter()
        .map(|p| p.expect("every UAV planned"))
        .collect()))
}
