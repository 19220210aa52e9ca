//! The plan that always exists on straight lines (docs/model.md, "Collision-free
//! reconfiguration"): expand, exchange, contract. A similarity about the leader (a scale
//! `k`, with a turn in the x-y plane) multiplies every distance between two UAVs, and from a
//! UAV to the leader, by `|k|`; flights that move all UAVs by one growing similarity never
//! close in.
//!
//! 1. Expand: UAV i from `p_i` to `P_i = s p_i`, all in one time: at any instant every UAV is
//!    at `k p_i` with one `k` from 1 to `s`.
//! 2. Exchange: from `P_i` to `Q_i = s rho R(phi) q_i`, all in one time: the relative position
//!    of two UAVs runs along the segment from `s (p_i - p_j)` to `s rho R(phi) (q_i - q_j)`,
//!    whose distance from zero is `s c_ij`, `c_ij` that of the unscaled segment. So
//!    `s = limit / min c_ij` clears every pair (and the leader, likewise with `p_i` and
//!    `rho R(phi) q_i`). A swap's segment passes through zero at `phi = 0, rho = 1`; a turn
//!    or a change of scale moves it off, so some `(phi, rho)` always has `min c_ij > 0` for
//!    distinct starts and targets.
//! 3. Contract: from `Q_i` to `q_i`: UAV i is at `m q_i` with `m = (1 - t) s rho e^{i phi} + t`
//!    (complex, on x-y; z by its real scale), and `|m| >= Re m >= 1` when
//!    `s rho cos(phi) >= 1`: the targets' own distances are never undercut.
//!
//! Each leg is flown at constant leader-frame speed, so the argument is exact; with the
//! acceleration profile (rest to rest on every leg) the legs of one phase no longer keep step,
//! so the flights are certified and `s` grown until they clear.

use super::path::Path;
use super::{separated, Flight};
use crate::flight::straight::Speeds;

/// Turns tried for the exchange (radians; a share of a quarter turn each side).
const TURNS: [f64; 9] = [0.0, 0.125, -0.125, 0.25, -0.25, 0.375, -0.375, 0.45, -0.45];
/// Changes of scale tried between the expanded starts and the expanded targets.
const RATIOS: [f64; 3] = [1.0, 1.5, 2.0];
/// The scale is raised by this share over the least that clears, so that the certified
/// separation (to `TOLERANCE`) is above the limit.
const ROOM: f64 = 1e-6;
/// With the acceleration profile: the scale is grown by this factor at most this often.
const GROW: f64 = 1.5;
const TRIES: usize = 12;

/// The distance from zero to the segment from `a` to `b`.
fn segment_gap(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let t = if dd > 0.0 {
        (-(a[0] * d[0] + a[1] * d[1] + a[2] * d[2]) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let p = [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]];
    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
}

/// `k R(phi) x`: turned by `phi` in the x-y plane and scaled by `k`.
fn similar(x: [f64; 3], k: f64, phi: f64) -> [f64; 3] {
    let (s, c) = phi.sin_cos();
    [
        k * (c * x[0] - s * x[1]),
        k * (s * x[0] + c * x[1]),
        k * x[2],
    ]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The least unscaled gap of the exchange with turn `phi` and ratio `rho`: between every two
/// UAVs, and from each UAV to the leader when `leader`.
fn least_gap(p: &[[f64; 3]], q: &[[f64; 3]], phi: f64, rho: f64, leader: bool) -> f64 {
    let turned: Vec<[f64; 3]> = q.iter().map(|&x| similar(x, rho, phi)).collect();
    let mut gap = f64::INFINITY;
    for i in 0..p.len() {
        if leader {
            gap = gap.min(segment_gap(p[i], turned[i]));
        }
        for j in i + 1..p.len() {
            gap = gap.min(segment_gap(sub(p[i], p[j]), sub(turned[i], turned[j])));
        }
    }
    gap
}

/// Each UAV's route: the expanded start, the expanded target, the target, and the three
/// phases' times (each its slowest leg's).
struct Exchange {
    ways: Vec<Vec<[f64; 3]>>,
    times: Vec<f64>,
}

impl Exchange {
    fn new(
        p: &[[f64; 3]],
        q: &[[f64; 3]],
        (s, phi, rho): (f64, f64, f64),
        speeds: &Speeds,
        dim: usize,
    ) -> Self {
        let ways: Vec<Vec<[f64; 3]>> = p
            .iter()
            .zip(q)
            .map(|(&a, &b)| vec![similar(a, s, 0.0), similar(b, s * rho, phi), b])
            .collect();
        Exchange::timed(p, ways, speeds, dim)
    }

    /// Every UAV through its way points from `p`, the phases in lockstep: each phase as
    /// long as its slowest leg.
    fn timed(p: &[[f64; 3]], ways: Vec<Vec<[f64; 3]>>, speeds: &Speeds, dim: usize) -> Self {
        let phases = ways.first().map_or(0, Vec::len);
        let mut times = vec![0.0f64; phases];
        for (w, &a) in ways.iter().zip(p) {
            let mut from = a;
            for (k, &to) in w.iter().enumerate() {
                let d = sub(to, from);
                times[k] = times[k].max(speeds.switch_time(&d[..dim]));
                from = to;
            }
        }
        Exchange { ways, times }
    }

    fn makespan(&self) -> f64 {
        self.times.iter().sum()
    }
}

/// The expand-exchange-contract plan of `start` to `target` (points), keeping `limit` between
/// every pair and, with `leader`, from the leader; the turn and ratio of least makespan. None
/// only when no tried turn and ratio separates the exchange (or, with the acceleration
/// profile, no scale up to `GROW^TRIES` times the least clears), or it cannot arrive before
/// `beat`.
fn similarity_plan(
    speeds: &Speeds,
    start: &[[f64; 3]],
    target: &[[f64; 3]],
    dim: usize,
    limit: f64,
    leader: bool,
    beat: f64,
) -> Option<Vec<(Path, Flight)>> {
    let mut best: Option<(Exchange, (f64, f64, f64))> = None;
    for &rho in &RATIOS {
        for &turn in &TURNS {
            let phi = turn * std::f64::consts::FRAC_PI_2;
            let gap = least_gap(start, target, phi, rho, leader);
            if !(gap > 0.0) {
                continue;
            }
            // Cleared, and the contraction never undercuts the targets' distances.
            let s = (limit / gap * (1.0 + ROOM))
                .max(1.0 / (rho * phi.cos()))
                .max(1.0);
            let e = Exchange::new(start, target, (s, phi, rho), speeds, dim);
            let m = e.makespan();
            if m.is_finite() && best.as_ref().is_none_or(|b| m < b.0.makespan()) {
                best = Some((e, (s, phi, rho)));
            }
        }
    }
    let (mut e, (mut s, phi, rho)) = best?;
    // Growing the scale only lengthens it: a plan that cannot beat `beat` is not certified.
    if e.makespan() >= beat {
        return None;
    }
    for _ in 0..TRIES {
        if let Some(flights) = certified(&e, start, speeds, limit, leader) {
            return Some(flights);
        }
        s *= GROW;
        e = Exchange::new(start, target, (s, phi, rho), speeds, dim);
    }
    None
}

/// The flights of `e` when their certified separation keeps `limit`.
fn certified(
    e: &Exchange,
    start: &[[f64; 3]],
    speeds: &Speeds,
    limit: f64,
    leader: bool,
) -> Option<Vec<(Path, Flight)>> {
    let flights = flights_of(e, start, speeds);
    let paths: Vec<Path> = flights.iter().map(|(p, _)| p.clone()).collect();
    separated(&paths, leader, limit).then_some(flights)
}

/// The flights of an exchange: every UAV leaves at once and flies its three legs in the
/// phases' times (a leg shorter than its phase is flown slower, on the same line).
fn flights_of(e: &Exchange, start: &[[f64; 3]], speeds: &Speeds) -> Vec<(Path, Flight)> {
    let model = super::Model::Line(*speeds);
    e.ways
        .iter()
        .zip(start)
        .map(|(w, &from)| {
            let route: Vec<([f64; 3], f64)> = w
                .iter()
                .copied()
                .zip(e.times.iter().copied())
                .filter(|r| r.1 > 0.0)
                .collect();
            let path = super::build(&model, from, &route, &[]);
            let flight = Flight {
                delay: 0.0,
                time: e.makespan(),
                segments: Vec::new(),
                word: 0,
                waited_for: None,
                max_speed: speeds.max(),
                via: Some(w[0]),
                route,
            };
            (path, flight)
        })
        .collect()
}

/// Positions for members with coordinates `key`, in their order (ties by index): members
/// whose `reach` intervals come within `gap` of each other (all, without intervals) at least
/// `gap` apart, others in order; with `leader` the leader is a member fixed at 0 (its
/// interval the point 0). With `extent`, member i sweeps `[x + lo, x + hi]` about its
/// position `x` (lo <= 0 <= hi) in the moves that follow, and near members keep those
/// sweeps `gap` apart. Members only move outward from the leader (or, without one, to the
/// average of the left and right sweeps, which keeps every gap both keep), so the moves stay
/// short.
pub(super) fn spread(
    key: &[f64],
    reach: Option<&[(f64, f64)]>,
    extent: Option<&[(f64, f64)]>,
    gap: f64,
    leader: bool,
) -> Vec<f64> {
    let n = key.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| key[a].total_cmp(&key[b]).then(a.cmp(&b)));
    // Member n is the leader.
    let span = |i: usize| -> (f64, f64) {
        match reach {
            _ if i == n => (0.0, 0.0),
            Some(r) => r[i],
            None => (f64::NEG_INFINITY, f64::INFINITY),
        }
    };
    let near = |i: usize, j: usize| {
        let (a, b) = (span(i), span(j));
        a.0 - gap < b.1 && b.0 - gap < a.1
    };
    // How far member i sweeps toward smaller and larger values in the sweep's direction.
    let swept = |i: usize, sign: f64| -> (f64, f64) {
        match extent {
            Some(e) if i < n => {
                let (lo, hi) = e[i];
                if sign > 0.0 {
                    (lo, hi)
                } else {
                    (-hi, -lo)
                }
            }
            _ => (0.0, 0.0),
        }
    };
    // One sweep in `sweep` order, each member at least its key and after every earlier one
    // (by gap from those near it); `sign` -1 sweeps toward smaller values.
    let sweep = |members: &[usize], placed: &mut Vec<(usize, f64)>, sign: f64, out: &mut [f64]| {
        for &i in members {
            let mut x = sign * key[i];
            let low = swept(i, sign).0;
            for &(j, y) in placed.iter() {
                x = x.max(if near(i, j) {
                    y + swept(j, sign).1 - low + gap
                } else {
                    y
                });
            }
            out[i] = sign * x;
            placed.push((i, x));
        }
    };
    let mut out = vec![0.0; n];
    if leader {
        let split = order.partition_point(|&i| key[i] < 0.0);
        let behind: Vec<usize> = order[..split].iter().rev().copied().collect();
        sweep(&behind, &mut vec![(n, 0.0)], -1.0, &mut out);
        sweep(&order[split..], &mut vec![(n, 0.0)], 1.0, &mut out);
        return out;
    }
    let (mut left, mut right) = (vec![0.0; n], vec![0.0; n]);
    sweep(&order, &mut Vec::new(), 1.0, &mut left);
    let reversed: Vec<usize> = order.iter().rev().copied().collect();
    sweep(&reversed, &mut Vec::new(), -1.0, &mut right);
    for i in 0..n {
        out[i] = 0.5 * (left[i] + right[i]);
    }
    out
}

/// The lane plan on the x-y plane (axis `a` first, `b` the other): (1) each UAV moves along
/// `a` to its own lane, the lanes in the order of the starts along `a`; (2) along `b`, in
/// its lane, to its own row, the rows in the order of the targets along `b`; (3) along `a`,
/// in its row, to its target's `a`; (4) along `b` to the target. Steps 2 and 3 keep the
/// lanes (rows) `gap` apart whatever the timing; steps 1 and 4 move every UAV by one common
/// share of its leg at any instant (constant speeds, one phase time), so two UAVs' offsets
/// along the moving axis stay between their offsets before and after, of one sign: neither
/// distance falls below the smaller of the two ends'. The leader is a member fixed at the
/// origin (lane and row 0).
fn lanes(
    start: &[[f64; 3]],
    target: &[[f64; 3]],
    a: usize,
    (gap, leader): (f64, bool),
    (share_lanes, share_rows): (bool, bool),
) -> Vec<Vec<[f64; 3]>> {
    let b = 1 - a;
    let interval = |x: f64, y: f64| (x.min(y), x.max(y));
    let starts_a: Vec<f64> = start.iter().map(|p| p[a]).collect();
    let targets_b: Vec<f64> = target.iter().map(|q| q[b]).collect();
    let all_rows = spread(&targets_b, None, None, gap, leader);
    // Lanes shared by UAVs whose moves along b (step 2) stay apart; rows likewise for step 3.
    let lane = if share_lanes {
        let moves: Vec<(f64, f64)> = (0..start.len())
            .map(|i| interval(start[i][b], all_rows[i]))
            .collect();
        spread(&starts_a, Some(&moves), None, gap, leader)
    } else {
        spread(&starts_a, None, None, gap, leader)
    };
    let row = if share_rows {
        let moves: Vec<(f64, f64)> = (0..start.len())
            .map(|i| interval(lane[i], target[i][a]))
            .collect();
        spread(&targets_b, Some(&moves), None, gap, leader)
    } else {
        all_rows
    };
    start
        .iter()
        .zip(target)
        .enumerate()
        .map(|(i, (&p, &q))| {
            let mut w = [p; 4];
            w[0][a] = lane[i];
            w[1] = w[0];
            w[1][b] = row[i];
            w[2] = w[1];
            w[2][a] = q[a];
            w[3] = q;
            w.to_vec()
        })
        .collect()
}

/// The earliest certified plan of the lane plans (x first, y first; flat switches only) and
/// the similarity plan: the plan that always exists on straight lines (docs/model.md).
pub(super) fn plan(
    speeds: &Speeds,
    start: &[[f64; 3]],
    target: &[[f64; 3]],
    dim: usize,
    limit: f64,
    leader: bool,
) -> Option<Vec<(Path, Flight)>> {
    let makespan = |f: &[(Path, Flight)]| f.first().map_or(0.0, |(_, x)| x.time);
    let mut best: Option<Vec<(Path, Flight)>> = None;
    let flat = start.iter().chain(target).all(|p| p[2] == start[0][2]);
    if flat {
        let gap = limit * (1.0 + ROOM);
        // Distinct lanes and rows always clear; shared ones clear by the argument above
        // when both are not shared at once, and are certified like every plan.
        let shares = [(false, false), (true, false), (false, true), (true, true)];
        // Certifying is the dear part: the variants earliest first, the first that clears.
        let mut variants: Vec<Exchange> = (0..2)
            .flat_map(|a| shares.map(|s| (a, s)))
            .map(|(a, share)| {
                let ways = lanes(start, target, a, (gap, leader), share);
                Exchange::timed(start, ways, speeds, dim)
            })
            .collect();
        variants.sort_by(|x, y| x.makespan().total_cmp(&y.makespan()));
        best = variants
            .iter()
            .find_map(|e| certified(e, start, speeds, limit, leader));
    }
    let beat = best.as_ref().map_or(f64::INFINITY, |b| makespan(b));
    if let Some(f) = similarity_plan(speeds, start, target, dim, limit, leader, beat) {
        if makespan(&f) < beat {
            best = Some(f);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::avoid::least_separation;

    #[test]
    fn spread_keeps_the_order_and_the_gap_and_the_leader_at_zero() {
        let key = [-30.0, -30.0, -5.0, 0.0, 12.0, 12.5, 40.0];
        for leader in [false, true] {
            let x = spread(&key, None, None, 10.0, leader);
            let mut order: Vec<usize> = (0..key.len()).collect();
            order.sort_by(|&a, &b| key[a].total_cmp(&key[b]).then(a.cmp(&b)));
            for w in order.windows(2) {
                assert!(x[w[1]] - x[w[0]] >= 10.0 - 1e-12, "{x:?}");
            }
            if leader {
                assert!(x.iter().all(|v| v.abs() >= 10.0 - 1e-12), "{x:?}");
                // Outward only: nobody moves toward the leader.
                assert!(key.iter().zip(&x).all(|(k, v)| v.abs() >= k.abs()));
            }
        }
        // Members whose intervals stay apart may share a position (in order).
        let reach = [(0.0, 5.0), (20.0, 30.0)];
        let x = spread(&[1.0, 1.0], Some(&reach), None, 10.0, false);
        assert_eq!(x[0], x[1]);
    }

    #[test]
    fn a_swap_and_a_dense_exchange_are_planned_and_certified() {
        let speeds = Speeds::new(15.0, 25.0, None).unwrap();
        let swap = [[-40.0, 20.0, 0.0], [-40.0, -20.0, 0.0]];
        let back = [swap[1], swap[0]];
        let f = plan(&speeds, &swap, &back, 2, 10.0, true).expect("a swap is planned");
        let paths: Vec<Path> = f.iter().map(|(p, _)| p.clone()).collect();
        assert!(least_separation(&paths, true).0.lower >= 10.0);
        // The similarity plan alone clears it too (a turn moves the swap off zero).
        assert!(similarity_plan(&speeds, &swap, &back, 2, 10.0, true, f64::INFINITY).is_some());
        // A reversed column of 12 at 2.5 safety distances.
        let column: Vec<[f64; 3]> = (0..12)
            .map(|k| [-25.0 * (k + 1) as f64, 0.0, 0.0])
            .collect();
        let reversed: Vec<[f64; 3]> = column.iter().rev().copied().collect();
        let f = plan(&speeds, &column, &reversed, 2, 10.0, true).expect("planned");
        let paths: Vec<Path> = f.iter().map(|(p, _)| p.clone()).collect();
        assert!(least_separation(&paths, true).0.lower >= 10.0);
        for ((p, _), t) in f.iter().zip(&reversed) {
            let end = p.at(p.end_time());
            assert!((0..3).all(|c| (end[c] - t[c]).abs() < 1e-9));
        }
    }
}
