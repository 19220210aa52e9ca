//! Side steps (docs/model.md, "Collision-free reconfiguration"): switches that no wait clears
//! (swaps, rotations of a ring, reversals, mirrors: a target on another UAV's start, a path
//! through it) are planned in two stages. First some UAVs step aside, perpendicular to their
//! own path, to a holding point in the leader frame (prioritized planning, everyone else
//! waiting in the slot). Then every UAV flies on to its target from its holding point (or
//! its start), in priority order, avoiding the flights planned before it and the UAVs not
//! yet planned (after their side step, still at their holding points).
//!
//! The guarantee is revised prioritized planning's, stage by stage: when each side step
//! keeps the safety distance from the other UAVs' starts and holding points, and each flight
//! on from the holding point keeps it from the holding points of the UAVs after it and the
//! targets of the UAVs before it, every UAV finds a departure (once the flights planned before
//! it have ended, all it must avoid is still, and its path clears it).

use super::{candidate, detours, earliest_by, point, Blocked, Cache, Candidate, Flight, Model};
use crate::avoid::Path;
use crate::error::Result;

/// A way of stepping aside: who steps (every UAV that moves, or one per cycle of UAVs whose
/// targets are on each other's starts), to which side of its own path (+1 left, -1 right),
/// whether the flight on follows a lane (the own path offset by the side step, then a step
/// in to the target) or goes straight to the target, and whether the holding point is the
/// first free point around the start (see [`free_offset`]) rather than the perpendicular one.
#[derive(Clone, Copy, Debug)]
pub(super) struct Family {
    pub(super) all: bool,
    side: f64,
    lanes: bool,
    free: bool,
}

/// The side steps tried, fewest steppers first; those to free points last.
pub(super) const FAMILIES: [Family; 12] = [
    Family {
        all: false,
        side: 1.0,
        lanes: false,
        free: false,
    },
    Family {
        all: false,
        side: -1.0,
        lanes: false,
        free: false,
    },
    Family {
        all: true,
        side: 1.0,
        lanes: false,
        free: false,
    },
    Family {
        all: true,
        side: -1.0,
        lanes: false,
        free: false,
    },
    Family {
        all: false,
        side: 1.0,
        lanes: true,
        free: false,
    },
    Family {
        all: false,
        side: -1.0,
        lanes: true,
        free: false,
    },
    Family {
        all: true,
        side: 1.0,
        lanes: true,
        free: false,
    },
    Family {
        all: true,
        side: -1.0,
        lanes: true,
        free: false,
    },
    Family {
        all: false,
        side: 1.0,
        lanes: false,
        free: true,
    },
    Family {
        all: false,
        side: -1.0,
        lanes: false,
        free: true,
    },
    Family {
        all: true,
        side: 1.0,
        lanes: false,
        free: true,
    },
    Family {
        all: true,
        side: -1.0,
        lanes: false,
        free: true,
    },
];

/// A side step's length, in safety distances.
pub(super) const STEP: f64 = 1.5;

/// The side step of a UAV flying from `s` to `t`: `STEP` safety distances perpendicular to
/// its path in the horizontal plane, on `side`; None when it moves only vertically or not.
fn offset(s: [f64; 3], t: [f64; 3], side: f64, limit: f64) -> Option<[f64; 3]> {
    let (dx, dy) = (t[0] - s[0], t[1] - s[1]);
    let len = dx.hypot(dy);
    (len > 0.0).then(|| {
        let k = side * STEP * limit / len;
        [-dy * k, dx * k, 0.0]
    })
}

/// Directions tried for a free holding point, from the UAV's own path (rad, times `side`
/// for the sign), and its distances from the start, in safety distances.
const AROUND: [f64; 8] = [
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
    3.0 * std::f64::consts::FRAC_PI_4,
    -std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_4,
    -3.0 * std::f64::consts::FRAC_PI_4,
    0.0,
    std::f64::consts::PI,
];
const REACH: [f64; 3] = [1.5, 2.0, 2.5];
/// How far a free holding point keeps from the other UAVs' starts, targets and holding
/// points and from the leader, in safety distances.
const CLEAR: f64 = 1.25;

/// UAV `k`'s first free holding point around its start: in the directions of `AROUND` (from
/// its own path, mirrored with `side`) at the distances of `REACH`, the first that keeps
/// `CLEAR` safety distances from every other UAV's start, target and holding point chosen so
/// far (`offsets`) and, with `leader`, from the leader. None when it moves only vertically
/// or no point is free.
fn free_offset(
    k: usize,
    s: &[[f64; 3]],
    t: &[[f64; 3]],
    offsets: &[Option<[f64; 3]>],
    side: f64,
    limit: f64,
    leader: bool,
) -> Option<[f64; 3]> {
    let (dx, dy) = (t[k][0] - s[k][0], t[k][1] - s[k][1]);
    let len = dx.hypot(dy);
    if len == 0.0 {
        return None;
    }
    let (ux, uy) = (dx / len, dy / len);
    let far = |p: [f64; 3]| {
        let mut ok = (0..s.len()).filter(|&j| j != k).all(|j| {
            let h = offsets[j].map(|o| [s[j][0] + o[0], s[j][1] + o[1], s[j][2] + o[2]]);
            [Some(s[j]), Some(t[j]), h]
                .into_iter()
                .flatten()
                .all(|q| super::dist(p, q) >= CLEAR * limit)
        });
        if leader {
            ok &= super::dist(p, [0.0; 3]) >= CLEAR * limit;
        }
        ok
    };
    for r in REACH {
        for a in AROUND {
            let (c, sn) = ((side * a).cos(), (side * a).sin());
            let o = [
                r * limit * (c * ux - sn * uy),
                r * limit * (sn * ux + c * uy),
                0.0,
            ];
            if far([s[k][0] + o[0], s[k][1] + o[1], s[k][2]]) {
                return Some(o);
            }
        }
    }
    None
}

/// Who steps aside: with `all` every UAV that moves horizontally; else, for every cycle of
/// UAVs each of whose targets is within `limit` of the next one's start, its first member.
fn steppers(all: bool, start: &[[f64; 3]], target: &[[f64; 3]], limit: f64) -> Vec<bool> {
    let n = start.len();
    if all {
        return (0..n).map(|k| start[k][..2] != target[k][..2]).collect();
    }
    let dist = |a: [f64; 3], b: [f64; 3]| super::dist(a, b);
    let next: Vec<Option<usize>> = (0..n)
        .map(|k| {
            (0..n)
                .filter(|&j| j != k)
                .map(|j| (dist(target[k], start[j]), j))
                .filter(|&(d, _)| d < limit)
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, j)| j)
        })
        .collect();
    let mut out = vec![false; n];
    let mut seen = vec![false; n];
    for k in 0..n {
        let mut walk = Vec::new();
        let mut at = Some(k);
        while let Some(j) = at {
            if seen[j] {
                if let Some(p) = walk.iter().position(|&w| w == j) {
                    let first = walk[p..].iter().copied().min().unwrap_or(j);
                    out[first] = true;
                }
                break;
            }
            seen[j] = true;
            walk.push(j);
            at = next[j];
        }
    }
    out
}

/// The switch planned with `family`'s side steps in priority `order` (rearranged as the
/// direct planner does, at most `max_orders` orders): each UAV's path and flight, or None
/// when some UAV finds no departure or the plan cannot arrive before `beat` (branch and
/// bound: a UAV's arrival is at least its own flying time, and only grows with each UAV
/// planned).
pub(super) fn plan(
    model: &Model,
    family: Family,
    (start, target, dim): (&[f64], &[f64], usize),
    (limit, leader): (f64, bool),
    (order, max_orders): (&[usize], usize),
    beat: f64,
    cache: &Cache,
) -> Result<Option<Vec<(Path, Flight)>>> {
    let n = order.len();
    let s: Vec<[f64; 3]> = (0..n).map(|k| point(start, dim, k)).collect();
    let t: Vec<[f64; 3]> = (0..n).map(|k| point(target, dim, k)).collect();
    let stepping = steppers(family.all, &s, &t, limit);
    let mut offsets: Vec<Option<[f64; 3]>> = vec![None; n];
    for k in 0..n {
        if stepping[k] {
            offsets[k] = if family.free {
                free_offset(k, &s, &t, &offsets, family.side, limit, leader)
            } else {
                offset(s[k], t[k], family.side, limit)
            };
        }
    }
    if offsets.iter().all(Option::is_none) {
        return Ok(None);
    }
    let shift = |p: [f64; 3], o: [f64; 3]| [p[0] + o[0], p[1] + o[1], p[2] + o[2]];
    let hold: Vec<[f64; 3]> = (0..n)
        .map(|k| offsets[k].map_or(s[k], |o| shift(s[k], o)))
        .collect();
    let still = |p: [f64; 3]| Path::still(p);
    // Stage 1: the side steps, everyone else waiting in the slot.
    let mut steps: Vec<Option<(Candidate, f64)>> = vec![None; n];
    let mut first: Vec<Path> = s.iter().map(|&p| still(p)).collect();
    let mut arrival = vec![0.0; n];
    let mut done: Vec<usize> = Vec::new();
    for &k in order {
        if offsets[k].is_none() {
            continue;
        }
        // The flight on follows from the holding point: the step ends in the slot state.
        let leg = candidate(&model.matched(), &[s[k], hold[k]], dim, 1.0, cache)?;
        let mut obstacles: Vec<(usize, Path)> = (0..n)
            .filter(|&j| j != k)
            .map(|j| (j, first[j].clone()))
            .collect();
        if leader {
            obstacles.push((n, still([0.0; 3])));
        }
        let still_from = done
            .iter()
            .map(|&j| first[j].end_time())
            .fold(0.0, f64::max);
        let speed = leg.path.speed_bound();
        let Ok((delay, _)) = earliest_by(
            |tau| leg.path.delayed(tau),
            0.0,
            speed,
            &obstacles,
            limit,
            still_from,
        ) else {
            return Ok(None);
        };
        first[k] = leg.path.delayed(delay);
        arrival[k] = delay + leg.time;
        steps[k] = Some((leg, delay));
        done.push(k);
    }
    // Stage 2: on to the targets, in priority order.
    let mut on: Vec<Candidate> = Vec::with_capacity(n);
    for k in 0..n {
        let points = match offsets[k] {
            Some(o) if family.lanes => vec![hold[k], shift(t[k], o), t[k]],
            _ => vec![hold[k], t[k]],
        };
        on.push(candidate(model, &points, dim, 1.0, cache)?);
    }
    // No UAV arrives before its side step, then its flight on.
    let own = (0..n).map(|k| arrival[k] + on[k].time).fold(0.0, f64::max);
    if own >= beat {
        return Ok(None);
    }
    let mut order = order.to_vec();
    let mut tried = vec![order.clone()];
    let ends = (
        s.as_slice(),
        first.as_slice(),
        steps.as_slice(),
        arrival.as_slice(),
    );
    loop {
        match stage_two(
            model,
            &order,
            ends,
            &on,
            (&hold, &t, dim, cache),
            (limit, leader, beat),
        ) {
            Ok(flights) => return Ok(Some(flights)),
            Err(None) => return Ok(None),
            Err(Some(blocked)) => match blocked.rearranged(&order, n) {
                Some(o) if !tried.contains(&o) && tried.len() < max_orders => {
                    tried.push(o.clone());
                    order = o;
                }
                _ => return Ok(None),
            },
        }
    }
}

/// Where stage 2 starts: the starts, the side steps' flights (a UAV that does not step:
/// still at its start), the side steps and their delays, and the arrivals at the holding
/// points.
type StageOne<'a> = (
    &'a [[f64; 3]],
    &'a [Path],
    &'a [Option<(Candidate, f64)>],
    &'a [f64],
);
/// The holding points and the targets, the dimension, and the plans made so far.
type Ways<'a> = (&'a [[f64; 3]], &'a [[f64; 3]], usize, &'a Cache);

/// Stage 2 in `order`: each UAV avoids the whole flights planned before it and the side
/// steps of the UAVs after it (still at their holding points from then on); when no wait
/// clears its flight on, detours around what is in the way are tried (as the direct
/// planner's). Fails with where it got stuck, or with None once an arrival reaches `beat`.
fn stage_two(
    model: &Model,
    order: &[usize],
    (s, first, steps, arrival): StageOne<'_>,
    on: &[Candidate],
    (hold, target, dim, cache): Ways<'_>,
    (limit, leader, beat): (f64, bool, f64),
) -> std::result::Result<Vec<(Path, Flight)>, Option<Blocked>> {
    let n = order.len();
    let mut planned: Vec<Option<(Path, Flight)>> = vec![None; n];
    for (rank, &k) in order.iter().enumerate() {
        let mut obstacles: Vec<(usize, Path)> = Vec::with_capacity(n + 1);
        for &j in &order[..rank] {
            if let Some((p, _)) = &planned[j] {
                obstacles.push((j, p.clone()));
            }
        }
        obstacles.extend(order[rank + 1..].iter().map(|&j| (j, first[j].clone())));
        if leader {
            obstacles.push((n, Path::still([0.0; 3])));
        }
        let still_from = obstacles
            .iter()
            .map(|(_, p)| p.end_time())
            .fold(0.0, f64::max);
        let whole = |tau: f64, on_k: &Candidate| -> Candidate {
            match &steps[k] {
                Some((leg, delay)) => {
                    let mut c = leg.then(model, s[k], tau - arrival[k], on_k);
                    c.path = c.path.delayed(*delay);
                    c
                }
                None => {
                    let mut c = on_k.clone();
                    c.path = c.path.delayed(tau);
                    c
                }
            }
        };
        let attempt = |on_k: &Candidate| {
            let speed = whole(arrival[k], on_k).path.speed_bound();
            earliest_by(
                |tau| whole(tau, on_k).path,
                arrival[k],
                speed,
                &obstacles,
                limit,
                still_from,
            )
        };
        let mut chosen = on[k].clone();
        let mut found = attempt(&chosen);
        if let Err(j) = found {
            // Around what is in the way (a holding point, a target or the leader): the flight
            // on through a point beside it.
            let c = if j == n {
                [0.0; 3]
            } else if order[rank + 1..].contains(&j) {
                hold[j]
            } else {
                target[j]
            };
            for via in detours(hold[k], target[k], c, limit, dim) {
                let Ok(alt) = candidate(model, &[hold[k], via, target[k]], dim, 1.0, cache) else {
                    continue;
                };
                if let Ok(f) = attempt(&alt) {
                    chosen = alt;
                    found = Ok(f);
                    break;
                }
            }
        }
        let (tau, waited_for) = match found {
            Ok(f) => f,
            Err(j) => {
                return Err(Some(Blocked {
                    uav: k,
                    blocker: j,
                    start: order[rank + 1..].contains(&j),
                }))
            }
        };
        let c = whole(tau, &chosen);
        let delay = steps[k].as_ref().map_or(tau, |(_, d)| *d);
        if delay + c.time >= beat {
            return Err(None);
        }
        planned[k] = Some(c.flight(delay, waited_for));
    }
    Ok(planned
        .into_iter()
        .map(|p| p.expect("every UAV planned"))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(n: usize, radius: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [-100.0 + radius * a.cos(), radius * a.sin(), 0.0]
            })
            .collect()
    }

    #[test]
    fn one_uav_steps_out_of_each_cycle() {
        // A ring rotated by one slot is one cycle; a column reversed is two swaps.
        let s = ring(6, 40.0);
        let mut t = s.clone();
        t.rotate_left(1);
        let who = steppers(false, &s, &t, 10.0);
        assert_eq!(who.iter().filter(|&&w| w).count(), 1, "{who:?}");
        let s: Vec<[f64; 3]> = (0..4).map(|i| [-40.0 * (i + 1) as f64, 0.0, 0.0]).collect();
        let t: Vec<[f64; 3]> = s.iter().rev().copied().collect();
        assert_eq!(
            steppers(false, &s, &t, 10.0),
            vec![true, true, false, false]
        );
        // Every UAV that moves, with `all`.
        assert_eq!(steppers(true, &s, &t, 10.0), vec![true; 4]);
    }

    #[test]
    fn side_steps_are_perpendicular_and_free_points_keep_clear() {
        let o = offset([0.0; 3], [40.0, 0.0, 0.0], 1.0, 10.0).expect("a move");
        assert!(
            o[0].abs() < 1e-12 && (o[1] - STEP * 10.0).abs() < 1e-12,
            "{o:?}"
        );
        assert!(offset([0.0; 3], [0.0, 0.0, 5.0], 1.0, 10.0).is_none());
        // A grid of 2.5 safety distances: the free point clears every other slot.
        let limit = 10.0;
        let s: Vec<[f64; 3]> = (0..9)
            .map(|k| [-25.0 * (1 + k / 3) as f64, 25.0 * (k % 3) as f64, 0.0])
            .collect();
        let t: Vec<[f64; 3]> = s.iter().rev().copied().collect();
        let mut offsets = vec![None; 9];
        for k in 0..9 {
            offsets[k] = free_offset(k, &s, &t, &offsets, 1.0, limit, true);
        }
        for k in (0..9).filter(|&k| offsets[k].is_some()) {
            let o = offsets[k].unwrap();
            let h = [s[k][0] + o[0], s[k][1] + o[1], 0.0];
            for j in (0..9).filter(|&j| j != k) {
                assert!(super::super::dist(h, s[j]) >= CLEAR * limit);
                assert!(super::super::dist(h, t[j]) >= CLEAR * limit);
            }
        }
        // The middle UAV does not move (its target is its start): it never steps; every
        // other finds a free point (the middle of a cell is 1.77 safety distances from its
        // corners).
        assert!(offsets[4].is_none());
        assert!(
            (0..9).filter(|&k| k != 4).all(|k| offsets[k].is_some()),
            "{offsets:?}"
        );
    }
}
