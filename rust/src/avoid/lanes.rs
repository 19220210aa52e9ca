//! The plan that always exists under the aircraft model (docs/model.md, "Collision-free
//! reconfiguration"): five phases in lockstep, each UAV moving only along the leader's track
//! (x) or across it (y) in a phase.
//!
//! 1. Along the track to its own lane: lanes in the order of the starts along x.
//! 2. Across, in its lane, to its row: rows distinct, in the order of the starts' and
//!    targets' mean y.
//! 3. Along, in its row, to its target lane: lanes in the order of the targets along x.
//! 4. Across, in its target lane, to its target's y.
//! 5. Along, to the target.
//!
//! Moves along the track are pure speed changes at heading 0 (no turn, so the actuator delay
//! does not enter). Flown in lockstep, one speed profile scaled to each UAV's distance, every
//! UAV is at its start plus one common share of its move at any instant: two UAVs' offsets
//! along the track stay between their offsets before and after, which have one sign (lanes
//! keep the order along x), so neither distance falls below the smaller of the two ends'
//! (phases 1 and 5; the leader is a member fixed at 0). In phase 3 the rows keep every UAV
//! `limit` from every other across the track, whatever the timing. Moves across the track
//! are the aircraft's own least-time plans; they stray along the track by a few metres
//! (measured on the plan's flight), and UAVs whose moves across come near each other keep
//! lanes apart by the safety distance plus both strays, so any timing keeps them apart
//! (phases 2 and 4). A lane is shared by UAVs whose moves across stay `limit` apart, and
//! those may pass each other along the track in phases 1 and 5, kept apart by their offsets
//! across it; so may UAVs more than `limit` apart across the track that are not in one row.

use super::expand::spread;
use super::path::Path;
use super::{planned, separated, Cache, Flight};
use crate::error::Result;
use crate::flight::{Aircraft, Segment};

/// The gap is raised by this share over the least, so that the certified separation (to
/// `TOLERANCE`) is above the limit.
const ROOM: f64 = 1e-6;
/// Samples of a move across the track to measure its strays, and the margin for the motion
/// between samples (half a sample step at the path's speed bound).
const SAMPLES: usize = 64;
/// When the flights do not certify (a stray between samples), the lanes' gap is grown by
/// this factor at most this often.
const GROW: f64 = 1.5;
const TRIES: usize = 6;

/// Holding the slot state for `t` seconds (still in the leader frame).
fn hold(t: f64) -> Vec<Segment> {
    if t > 0.0 {
        vec![[0.0, 0.0, 0.0, t]]
    } else {
        Vec::new()
    }
}

/// The pieces of a move of `d` metres along the track in `t` seconds, from and to the slot
/// speed: speed up (down for `d < 0`) for the share `ramp` of `t`, hold, and back, at the
/// rate that covers `d` (an instant change of speed without an acceleration limit).
fn along(d: f64, t: f64, ramp: Option<f64>) -> Vec<Segment> {
    if d == 0.0 || t <= 0.0 {
        return hold(t);
    }
    match ramp {
        None => {
            let v = d / t;
            vec![[0.0, v, 0.0, 0.0], [0.0, 0.0, 0.0, t], [0.0, -v, 0.0, 0.0]]
        }
        Some(alpha) => {
            let tau = alpha * t;
            let u = d / (t * t * alpha * (1.0 - alpha));
            let mut out = vec![[0.0, u, 0.0, tau]];
            if t - 2.0 * tau > 0.0 {
                out.push([0.0, 0.0, 0.0, t - 2.0 * tau]);
            }
            out.push([0.0, -u, 0.0, tau]);
            out
        }
    }
}

/// The least time in which one scaled profile moves every UAV by its `d` along the track
/// within the envelope, and the profile's ramp share (None: instant speed changes).
fn along_time(ac: &Aircraft, d: &[f64]) -> (f64, Option<f64>) {
    let (leader, low, high) = ac.speeds();
    let ahead = d.iter().copied().fold(0.0, f64::max);
    let behind = d.iter().copied().fold(0.0, |m: f64, x| m.max(-x));
    // Speed margins above and below the slot speed (the leader's, as avoidance needs).
    let (up, down) = (high - leader, leader - low);
    let rate = match ac.rates() {
        (Some(a), Some(b)) => Some(a.min(b)),
        (Some(a), None) | (None, Some(a)) => Some(a),
        (None, None) => None,
    };
    let need = |alpha: f64| -> f64 {
        let mut t: f64 = 0.0;
        for (dist, margin) in [(ahead, up), (behind, down)] {
            if dist > 0.0 {
                t = t.max(dist / (margin * (1.0 - alpha)));
                if let Some(a) = rate {
                    t = t.max((dist / (a * alpha * (1.0 - alpha))).sqrt());
                }
            }
        }
        t
    };
    let Some(a) = rate else {
        return (need(0.0), None);
    };
    // At time t the ramp share must cover the distances within the speed margins,
    // alpha <= 1 - d / (margin t), and within the rate, alpha (1 - alpha) >= d / (a t^2):
    // the least share of the second is feasible when it meets the first. Bisection on t
    // between the slowest move's own least time and a time with the even ramps.
    let least = |t: f64| -> Option<f64> {
        let c = ahead.max(behind) / (a * t * t);
        if c > 0.25 {
            return None;
        }
        let alpha = 0.5 - (0.25 - c).sqrt();
        let room = [(ahead, up), (behind, down)]
            .iter()
            .filter(|x| x.0 > 0.0)
            .fold(1.0f64, |m, &(d, margin)| m.min(1.0 - d / (margin * t)));
        (alpha <= room).then_some(alpha.max(f64::MIN_POSITIVE))
    };
    let (mut lo, mut hi) = (0.0, need(0.5));
    let mut best = (hi, 0.5);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        match least(mid) {
            Some(alpha) => {
                best = (mid, alpha);
                hi = mid;
            }
            None => lo = mid,
        }
    }
    (best.0, Some(best.1))
}

/// A move across the track from the slot state: its pieces, time and word, how far it strays
/// along the track from its lane (`lo <= 0 <= hi`) and the interval of y it sweeps, each
/// widened by the motion between samples.
struct Across {
    segments: Vec<Segment>,
    time: f64,
    word: u8,
    stray: (f64, f64),
    sweep: (f64, f64),
}

fn across(ac: &Aircraft, from: f64, to: f64, cache: &Cache) -> Result<Across> {
    if to == from {
        return Ok(Across {
            segments: Vec::new(),
            time: 0.0,
            word: 0,
            stray: (0.0, 0.0),
            sweep: (from, from),
        });
    }
    let plan = planned(ac, &[0.0, to - from], cache)?;
    let path = Path::plane(
        [0.0, from, 0.0],
        &plan.segments,
        ac.speeds().0,
        ac.slot_speed(),
    );
    let step = plan.time / SAMPLES as f64;
    let pad = 0.5 * step * path.speed_bound();
    let (mut stray, mut sweep) = ((0.0f64, 0.0f64), (from.min(to), from.max(to)));
    for k in 0..=SAMPLES {
        let p = path.at(k as f64 * step);
        stray = (stray.0.min(p[0]), stray.1.max(p[0]));
        sweep = (sweep.0.min(p[1]), sweep.1.max(p[1]));
    }
    Ok(Across {
        segments: plan.segments,
        time: plan.time,
        word: plan.word,
        stray: (stray.0 - pad, stray.1 + pad),
        sweep: (sweep.0 - pad, sweep.1 + pad),
    })
}

/// A member placed by `fitted_lanes`: position, sweep across, stray along, offset across and
/// row (the leader: 0, and no row).
type Placed = (f64, (f64, f64), (f64, f64), f64, f64);

/// Lanes fitted one UAV at a time, each as near its `key` as the UAVs placed before allow
/// (by its move's time: `up` and `down` m/s of speed margin ahead and behind; with `anchor`,
/// also by the move from its anchor, the previous lane). Only what the argument needs is
/// kept: UAVs whose moves across come near each other keep their sweeps along the track `gap`
/// apart, on either side; UAVs whose offsets across (`across`: the y they move along the
/// track at) are less than `gap` apart, and UAVs of one row (`rows`: phase 3 moves them in
/// lockstep along it), also keep their order along the track. The leader, a
/// member at 0, is placed first; UAVs behind it are fitted from it backward, the others
/// forward, so that an order is always met by going on outward.
fn fitted_lanes(
    (key, across, rows): (&[f64], &[f64], &[f64]),
    moves: &[Across],
    gap: f64,
    (leader, up, down): (bool, f64, f64),
    anchor: Option<&[f64]>,
) -> Vec<f64> {
    let n = key.len();
    let cost = |x: f64, from: f64| {
        if x >= from {
            (x - from) / up
        } else {
            (from - x) / down
        }
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| key[a].total_cmp(&key[b]).then(a.cmp(&b)));
    let (behind, ahead): (Vec<usize>, Vec<usize>) = if leader {
        let split = order.partition_point(|&i| key[i] < 0.0);
        (
            order[..split].iter().rev().copied().collect(),
            order[split..].to_vec(),
        )
    } else {
        (Vec::new(), order)
    };
    let mut placed: Vec<Placed> = Vec::with_capacity(n + 1);
    if leader {
        placed.push((0.0, (0.0, 0.0), (0.0, 0.0), 0.0, f64::NAN));
    }
    let mut x = vec![0.0; n];
    for (members, sign) in [(&behind, -1.0), (&ahead, 1.0)] {
        for &i in members.iter() {
            let m = &moves[i];
            let mut zones: Vec<(f64, f64)> = Vec::new();
            // The order bound: on the outward side of every ordered member placed before.
            let mut bound = f64::NEG_INFINITY;
            for &(y, sw, st, off, row) in &placed {
                let near = m.sweep.0 - gap < sw.1 && sw.0 - gap < m.sweep.1;
                if near {
                    zones.push((y + st.0 - m.stray.1 - gap, y + st.1 - m.stray.0 + gap));
                }
                if (across[i] - off).abs() < gap || row == rows[i] {
                    let reach = if near {
                        if sign > 0.0 {
                            st.1 - m.stray.0 + gap
                        } else {
                            m.stray.1 - st.0 + gap
                        }
                    } else {
                        0.0
                    };
                    bound = bound.max(sign * y + reach);
                }
            }
            let from = key[i];
            let price = |p: f64| match anchor {
                Some(a) => cost(p, from).max(cost(p, a[i])),
                None => cost(p, from),
            };
            let free = |p: f64| sign * p >= bound && zones.iter().all(|z| p <= z.0 || p >= z.1);
            let mut candidates = vec![from, sign * bound];
            if let Some(a) = anchor {
                candidates.push(a[i]);
            }
            candidates.extend(zones.iter().flat_map(|z| [z.0, z.1]));
            let best = candidates
                .into_iter()
                .filter(|&p| p.is_finite() && free(p))
                .min_by(|&a, &b| price(a).total_cmp(&price(b)))
                .unwrap_or_else(|| {
                    // Past every zone on the outward side.
                    let end = zones.iter().fold(sign * bound, |e, z| {
                        if sign > 0.0 {
                            e.max(z.1)
                        } else {
                            e.min(z.0)
                        }
                    });
                    end
                });
            x[i] = best;
            placed.push((best, m.sweep, m.stray, across[i], rows[i]));
        }
    }
    x
}

/// Lanes for UAVs at `key` along the track about to move across by `moves`: sharing a lane
/// when `shared` and their sweeps stay `gap` apart, else each its own. The moves to the
/// lanes are balanced by their times (`up` and `down` m/s of speed margin ahead and behind).
fn lanes(
    key: &[f64],
    moves: &[Across],
    shared: bool,
    gap: f64,
    (leader, up, down): (bool, f64, f64),
) -> Vec<f64> {
    let sweeps: Vec<(f64, f64)> = moves.iter().map(|m| m.sweep).collect();
    let strays: Vec<(f64, f64)> = moves.iter().map(|m| m.stray).collect();
    let outward = spread(
        key,
        shared.then_some(&sweeps[..]),
        Some(&strays),
        gap,
        leader,
    );
    balanced(
        key,
        shared.then_some(&sweeps[..]),
        &strays,
        gap,
        (leader, up, down),
        outward,
    )
}

/// The placement with `spread`'s gaps (and its order among near members) whose slowest move is the shortest, member i
/// moving at most `h up` ahead and `h down` behind its key: bisection on `h`, each `h`
/// tested by placing the members in order as far back as they may go (the leftmost
/// placement meets every gap if any placement in that order does). The leader, with
/// `leader`, is a member fixed at 0. `feasible` is a placement that meets the gaps.
fn balanced(
    key: &[f64],
    reach: Option<&[(f64, f64)]>,
    extent: &[(f64, f64)],
    gap: f64,
    (leader, up, down): (bool, f64, f64),
    feasible: Vec<f64>,
) -> Vec<f64> {
    let n = key.len();
    // Member n is the leader; it sorts before the UAVs with key 0, as in `spread`.
    let mut order: Vec<usize> = (0..n).collect();
    if leader {
        order.push(n);
    }
    let k = |i: usize| if i == n { 0.0 } else { key[i] };
    order.sort_by(|&a, &b| {
        k(a).total_cmp(&k(b))
            .then((b == n).cmp(&(a == n)))
            .then(a.cmp(&b))
    });
    let span = |i: usize| match reach {
        _ if i == n => (0.0, 0.0),
        Some(r) => r[i],
        None => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let ext = |i: usize| if i == n { (0.0, 0.0) } else { extent[i] };
    let near = |i: usize, j: usize| {
        let (a, b) = (span(i), span(j));
        a.0 - gap < b.1 && b.0 - gap < a.1
    };
    let place = |h: f64| -> Option<Vec<f64>> {
        let mut x = vec![0.0; n + 1];
        let mut placed: Vec<usize> = Vec::with_capacity(n + 1);
        for &i in &order {
            let (lo, hi) = if i == n {
                (0.0, 0.0)
            } else {
                (key[i] - h * down, key[i] + h * up)
            };
            // Members whose moves across stay apart need no order along the track: their
            // offsets across keep them apart while they move along it.
            let mut at = lo;
            for &j in placed.iter().filter(|&&j| near(i, j)) {
                at = at.max(x[j] + ext(j).1 - ext(i).0 + gap);
            }
            if at > hi {
                return None;
            }
            x[i] = at;
            placed.push(i);
        }
        x.truncate(n);
        Some(x)
    };
    let slowest = |x: &[f64]| {
        (0..n).fold(0.0f64, |m, i| {
            let d = x[i] - key[i];
            m.max(if d >= 0.0 { d / up } else { -d / down })
        })
    };
    let (mut lo, mut hi) = (0.0, slowest(&feasible));
    let mut best = feasible;
    if !(hi > 0.0 && hi.is_finite() && up > 0.0 && down > 0.0) {
        return best;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        match place(mid) {
            Some(x) => {
                best = x;
                hi = mid;
            }
            None => lo = mid,
        }
    }
    best
}

/// The five phases' flights for lanes `first` (starts) and `second` (targets), every UAV
/// leaving at once.
fn flights(
    ac: &Aircraft,
    (start, target): (&[[f64; 3]], &[[f64; 3]]),
    (rows, first, second): (&[f64], &[f64], &[f64]),
    (out, back): (&[Across], &[Across]),
) -> Vec<(Path, Flight)> {
    let n = start.len();
    // A hair over the least time, so that rounding never takes a speed past its limit.
    let room = 1.0 + 1e-9;
    let d1: Vec<f64> = (0..n).map(|i| first[i] - start[i][0]).collect();
    let d3: Vec<f64> = (0..n).map(|i| second[i] - first[i]).collect();
    let d5: Vec<f64> = (0..n).map(|i| target[i][0] - second[i]).collect();
    let (t1, r1) = along_time(ac, &d1);
    let (t3, r3) = along_time(ac, &d3);
    let (t5, r5) = along_time(ac, &d5);
    let (t1, t3, t5) = (t1 * room, t3 * room, t5 * room);
    let t2 = out.iter().map(|m| m.time).fold(0.0, f64::max);
    let t4 = back.iter().map(|m| m.time).fold(0.0, f64::max);
    let makespan = t1 + t2 + t3 + t4 + t5;
    let (leader, _, top) = ac.speeds();
    (0..n)
        .map(|i| {
            let mut segments = along(d1[i], t1, r1);
            segments.extend(out[i].segments.iter().copied());
            segments.extend(hold(t2 - out[i].time));
            segments.extend(along(d3[i], t3, r3));
            segments.extend(back[i].segments.iter().copied());
            segments.extend(hold(t4 - back[i].time));
            segments.extend(along(d5[i], t5, r5));
            let z = start[i][2];
            let ways = [
                ([first[i], start[i][1], z], t1),
                ([first[i], rows[i], z], t2),
                ([second[i], rows[i], z], t3),
                ([second[i], target[i][1], z], t4),
                (target[i], t5),
            ];
            let route: Vec<([f64; 3], f64)> = ways.into_iter().filter(|w| w.1 > 0.0).collect();
            let path = Path::plane(start[i], &segments, leader, ac.slot_speed());
            let flight = Flight {
                delay: 0.0,
                time: makespan,
                segments,
                word: out[i].word.max(back[i].word),
                waited_for: None,
                max_speed: top,
                via: Some(ways[0].0),
                route,
            };
            (path, flight)
        })
        .collect()
}

/// The rows of phase 3: one per chain of UAVs in the same order along the track at their
/// starts and at their targets (ties by index), so that a row's UAVs, which move along it in
/// lockstep between lanes in those orders, keep their order and gaps. Patience sorting
/// gives the fewest chains (the longest run of the targets against the starts' order).
/// Rows are `gap` apart (and from the leader), each near its UAVs' mean y.
fn rows(start: &[[f64; 3]], target: &[[f64; 3]], gap: f64, leader: bool) -> Vec<f64> {
    let n = start.len();
    let by = |p: &[[f64; 3]], a: usize, b: usize| p[a][0].total_cmp(&p[b][0]).then(a.cmp(&b));
    let mut rank = vec![0usize; n];
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| by(target, a, b));
    for (r, &i) in order.iter().enumerate() {
        rank[i] = r;
    }
    order.sort_by(|&a, &b| by(start, a, b));
    // In the starts' order, each UAV ends the chain whose last target rank is the largest
    // below its own, or starts a chain.
    let mut tops: Vec<usize> = Vec::new();
    let mut chain = vec![0usize; n];
    for &i in &order {
        let fit = (0..tops.len())
            .filter(|&c| tops[c] < rank[i])
            .max_by_key(|&c| tops[c]);
        let c = fit.unwrap_or_else(|| {
            tops.push(0);
            tops.len() - 1
        });
        tops[c] = rank[i];
        chain[i] = c;
    }
    let mut mean = vec![(0.0, 0usize); tops.len()];
    for i in 0..n {
        let m = &mut mean[chain[i]];
        m.0 += 0.5 * (start[i][1] + target[i][1]);
        m.1 += 1;
    }
    let key: Vec<f64> = mean.iter().map(|m| m.0 / m.1 as f64).collect();
    let outward = spread(&key, None, None, gap, leader);
    let still = vec![(0.0, 0.0); key.len()];
    let y = balanced(&key, None, &still, gap, (leader, 1.0, 1.0), outward);
    chain.iter().map(|&c| y[c]).collect()
}

/// The earliest certified lane plan (shared lanes, then a lane each) of `start` to `target`
/// for the aircraft `ac` (matched heading: every phase ends in the slot state), keeping
/// `limit` between every pair and, with `leader`, from the leader. None for switches that
/// are not flat (the lanes are in the x-y plane).
pub(super) fn plan(
    ac: &Aircraft,
    start: &[[f64; 3]],
    target: &[[f64; 3]],
    limit: f64,
    leader: bool,
) -> Result<Option<Vec<(Path, Flight)>>> {
    use rayon::prelude::*;
    let n = start.len();
    let z = start.first().map_or(0.0, |p| p[2]);
    if n == 0 || !start.iter().chain(target).all(|p| p[2] == z) {
        return Ok(None);
    }
    let ac = ac.matched();
    let cache = Cache::default();
    let gap = limit * (1.0 + ROOM);
    let (speed, low, high) = ac.speeds();
    let (up, down) = (high - speed, speed - low);
    let rows = rows(start, target, gap, leader);
    let out: Vec<Across> = (0..n)
        .into_par_iter()
        .map(|i| across(&ac, start[i][1], rows[i], &cache))
        .collect::<Result<_>>()?;
    let back: Vec<Across> = (0..n)
        .into_par_iter()
        .map(|i| across(&ac, rows[i], target[i][1], &cache))
        .collect::<Result<_>>()?;
    let xs: Vec<f64> = start.iter().map(|p| p[0]).collect();
    let xt: Vec<f64> = target.iter().map(|p| p[0]).collect();
    let makespan = |f: &[(Path, Flight)]| f.first().map_or(0.0, |(_, x)| x.time);
    let mut best: Option<Vec<(Path, Flight)>> = None;
    let ys: Vec<f64> = start.iter().map(|p| p[1]).collect();
    let yt: Vec<f64> = target.iter().map(|p| p[1]).collect();
    for variant in 0..3 {
        let mut wide = gap;
        for _ in 0..TRIES {
            let (first, second) = if variant == 0 {
                let envelope = (leader, up, down);
                let first = fitted_lanes((&xs, &ys, &rows), &out, wide, envelope, None);
                let second = fitted_lanes((&xt, &yt, &rows), &back, wide, envelope, Some(&first));
                (first, second)
            } else {
                let shared = variant == 1;
                (
                    lanes(&xs, &out, shared, wide, (leader, up, down)),
                    lanes(&xt, &back, shared, wide, (leader, up, down)),
                )
            };
            let f = flights(
                &ac,
                (start, target),
                (&rows, &first, &second),
                (&out, &back),
            );
            if best.as_ref().is_some_and(|b| makespan(b) <= makespan(&f)) {
                break;
            }
            let paths: Vec<Path> = f.iter().map(|(p, _)| p.clone()).collect();
            if separated(&paths, leader, limit) {
                best = Some(f);
                break;
            }
            wide *= GROW;
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::avoid::least_separation;
    use crate::flight::fixed_wing;

    #[test]
    fn a_move_along_the_track_covers_its_distance_within_the_envelope() {
        let ac = fixed_wing();
        let d = [120.0, -40.0, 3.0, 0.0];
        let (t, ramp) = along_time(&ac, &d);
        for &x in &d {
            let segs = along(x, t * (1.0 + 1e-9), ramp);
            let f = crate::flight::fly_segments(&segs, 15.0, 15.0);
            assert!((f.x - x).abs() < 1e-9 && f.y == 0.0 && f.psi == 0.0);
            assert!(f.min_speed >= 12.0 - 1e-9 && f.max_speed <= 25.0 + 1e-9);
            assert!((f.speed - 15.0).abs() < 1e-12);
            let mut v: f64 = 15.0;
            for s in &segs {
                assert!(s[0] == 0.0 && s[1].abs() <= 2.0 + 1e-12);
                v += s[1] * s[3];
                assert!((12.0 - 1e-9..=25.0 + 1e-9).contains(&v), "{v}");
            }
        }
        // One ramp share for both: alone, 120 m ahead takes 17 s and 40 m behind 14.83 s.
        // Together 40 m behind sets the cruise, (1 - alpha) t = c = 40 / 3 (3 m/s margin),
        // and 120 m ahead the ramp, alpha (1 - alpha) t^2 = 120 / 2: (t - c) c = 60.
        let c = 40.0 / 3.0;
        assert!((t - (c + 60.0 / c)).abs() < 1e-6, "{t}");
        assert!(t < 18.8 && t > 17.0);
    }

    #[test]
    fn a_reversed_column_and_a_dense_exchange_get_certified_lane_plans() {
        let ac = fixed_wing();
        let column: Vec<[f64; 3]> = (0..6).map(|k| [-40.0 * (k + 1) as f64, 0.0, 0.0]).collect();
        let reversed: Vec<[f64; 3]> = column.iter().rev().copied().collect();
        let grid: Vec<[f64; 3]> = (0..16)
            .map(|k| {
                [
                    -25.0 * (1 + k / 4) as f64,
                    25.0 * (k % 4) as f64 - 40.0,
                    0.0,
                ]
            })
            .collect();
        let shuffled: Vec<[f64; 3]> = (0..16).map(|k| grid[(k * 7 + 3) % 16]).collect();
        for (s, t) in [(&column, &reversed), (&grid, &shuffled)] {
            let f = plan(&ac, s, t, 10.0, true).unwrap().expect("planned");
            let paths: Vec<Path> = f.iter().map(|(p, _)| p.clone()).collect();
            assert!(least_separation(&paths, true).0.lower >= 10.0);
            for ((p, fl), q) in f.iter().zip(t.iter()) {
                let end = p.at(p.end_time());
                assert!(
                    (0..3).all(|c| (end[c] - q[c]).abs() < 1e-6),
                    "{end:?} {q:?}"
                );
                let total: f64 = fl.segments.iter().map(|x| x[3]).sum();
                assert!((total - fl.time).abs() < 1e-9 * fl.time);
            }
        }
    }
}
