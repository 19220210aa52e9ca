//! The plan that always exists under the aircraft model in three dimensions (docs/model.md,
//! "Collision-free reconfiguration"): each UAV changes altitude to a level, flies its own
//! least-time plan there, and changes altitude to its target's.
//!
//! 1. Up or down, at its start, to its level.
//! 2. At its level, to its target's position in the plane: its own least-time plan.
//! 3. Up or down, at its target, to the target's altitude.
//!
//! Levels are multiples of `R` (the leader a member at level 0). UAVs whose flights in the
//! plane (sampled, and widened by the motion between samples) come within `R` of each other
//! take different levels, so phase 2 keeps every pair apart whatever the timing; the others
//! may share one. A UAV climbing at the slot state (heading 0, the leader's speed) stays
//! still in the plane. Altitude changes are flown in lockstep: each UAV at its own constant
//! rate, all in the same time, so two UAVs' altitude difference moves linearly between its
//! values before and after. When those have one sign it never falls below the smaller of
//! the two, and neither does their distance; so levels keep the order of the altitudes of
//! the pairs less than `R` apart in the plane at the starts and at the targets (pairs
//! farther apart in the plane need no order: they stay still in it while they climb).
//!
//! When no levels keep both orders, the UAVs change levels halfway, at points `R` apart in the
//! plane (and from the leader; a UAV's start or target where the others allow, else a point
//! of a grid): they fly there at levels in the starts' order, change to levels in the
//! targets' order, and fly on to the targets' positions.

use super::path::Path;
use super::{planned, separated, Cache, Flight};
use crate::error::Result;
use crate::flight::{Aircraft, Segment};

/// The gap is raised by this share over the least, so that the certified separation (to
/// `TOLERANCE`) is above the limit.
const ROOM: f64 = 1e-6;
/// When the flights do not certify (rounding), the gap is grown by this factor at most
/// this often.
const GROW: f64 = 1.5;
const TRIES: usize = 4;
/// Samples of a flight in the plane, and the margin for the motion between samples (half a
/// sample step at the path's speed bound).
const SAMPLES: usize = 64;

fn plane_distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Where a flight in the plane may be: its samples, each widened by `pad`, and their box.
struct Corridor {
    samples: Vec<[f64; 2]>,
    pad: f64,
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Corridor {
    fn of(path: &Path, time: f64) -> Self {
        let step = time / SAMPLES as f64;
        let count = if time > 0.0 { SAMPLES } else { 0 };
        let samples: Vec<[f64; 2]> = (0..=count)
            .map(|k| {
                let p = path.at(k as f64 * step);
                [p[0], p[1]]
            })
            .collect();
        let pad = 0.5 * step * path.speed_bound();
        let (mut lo, mut hi) = (samples[0], samples[0]);
        for p in &samples {
            for c in 0..2 {
                lo[c] = lo[c].min(p[c] - pad);
                hi[c] = hi[c].max(p[c] + pad);
            }
        }
        Corridor {
            samples,
            pad,
            lo,
            hi,
        }
    }

    /// Whether any point of it may come within `gap` of any point of `other`.
    fn near(&self, other: &Corridor, gap: f64) -> bool {
        let apart =
            (0..2).any(|c| self.lo[c] - other.hi[c] >= gap || other.lo[c] - self.hi[c] >= gap);
        if apart {
            return false;
        }
        let reach = gap + self.pad + other.pad;
        self.samples.iter().any(|a| {
            other
                .samples
                .iter()
                .any(|b| (a[0] - b[0]).hypot(a[1] - b[1]) < reach)
        })
    }

    /// Whether it may come within `gap` of the leader (the origin of the plane).
    fn near_leader(&self, gap: f64) -> bool {
        let still = Corridor {
            samples: vec![[0.0, 0.0]],
            pad: 0.0,
            lo: [0.0, 0.0],
            hi: [0.0, 0.0],
        };
        self.near(&still, gap)
    }
}

/// Points whose altitudes the levels must keep in order, for pairs less than `gap` apart in
/// the plane (and the leader, at the origin).
type Ends<'a> = &'a [[f64; 3]];

/// Levels (multiples of `gap`, the leader's 0) for UAVs at altitudes `key`: different for
/// UAVs whose corridors are `near`, in the order of the altitudes at every one of `ends`
/// for pairs less than `gap` apart in the plane there, each as near its key as that allows.
/// UAVs are placed outward from the leader's altitude (below it downward, the others
/// upward), so that an order met so far is met by going on outward; None when the orders
/// of two ends contradict each other.
fn levels(
    key: &[f64],
    ends: &[Ends<'_>],
    corridors: &[Corridor],
    gap: f64,
    leader: bool,
) -> Option<Vec<f64>> {
    let n = key.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| key[a].total_cmp(&key[b]).then(a.cmp(&b)));
    let split = order.partition_point(|&i| key[i] < 0.0);
    let outward: Vec<usize> = order[..split]
        .iter()
        .rev()
        .chain(&order[split..])
        .copied()
        .collect();
    // Level indices; bounds beyond any level a switch can use.
    const FAR: i64 = 1 << 40;
    let mut m: Vec<Option<i64>> = vec![None; n];
    for &i in &outward {
        let (mut lo, mut hi) = (-FAR, FAR);
        // At one altitude two ends keep the distance in the plane (they keep it in space),
        // which the climbs do not change: no order is needed.
        let mut bound = |mine: f64, other: f64, level: i64| {
            if mine > other {
                lo = lo.max(level);
            } else if mine < other {
                hi = hi.min(level);
            }
        };
        for pts in ends {
            if leader && plane_distance(pts[i], [0.0; 3]) < gap {
                bound(pts[i][2], 0.0, 0);
            }
            for j in 0..n {
                let Some(mj) = m[j] else { continue };
                if plane_distance(pts[i], pts[j]) < gap {
                    bound(pts[i][2], pts[j][2], mj);
                }
            }
        }
        let mut taken: Vec<i64> = (0..n)
            .filter_map(|j| m[j].filter(|_| corridors[i].near(&corridors[j], gap)))
            .collect();
        if leader && corridors[i].near_leader(gap) {
            taken.push(0);
        }
        // Within `taken.len() + 1` allowed levels on either side of the nearest one there
        // is a free one.
        let want = (key[i] / gap)
            .round()
            .clamp((-FAR + 1) as f64, (FAR - 1) as f64) as i64;
        let centre = want.clamp(lo + 1, (hi - 1).max(lo + 1));
        let width = taken.len() as i64 + 1;
        let best = (centre - width..=centre + width)
            .filter(|&c| c > lo && c < hi && !taken.contains(&c))
            .min_by(|&a, &b| {
                let cost = |c: i64| (c as f64 * gap - key[i]).abs();
                cost(a).total_cmp(&cost(b)).then(a.abs().cmp(&b.abs()))
            })?;
        m[i] = Some(best);
    }
    Some(
        m.into_iter()
            .map(|c| c.expect("placed") as f64 * gap)
            .collect(),
    )
}

/// Points `gap` apart in the plane (and `gap` from the leader), one per UAV, where the levels
/// change: its start if the UAVs before it allow, else its target, else the point of a square
/// grid `gap` apart nearest the middle of the two.
fn halfway(start: &[[f64; 3]], target: &[[f64; 3]], gap: f64, leader: bool) -> Vec<[f64; 2]> {
    let n = start.len();
    let c = start.iter().chain(target).fold([0.0, 0.0], |c, p| {
        [c[0] + p[0] / (2 * n) as f64, c[1] + p[1] / (2 * n) as f64]
    });
    // Enough points for every UAV after leaving out those near the leader or taken.
    let side = (n as f64).sqrt().ceil() as i64 + 3;
    let mut grid: Vec<[f64; 2]> = Vec::with_capacity(((2 * side + 1) * (2 * side + 1)) as usize);
    for i in -side..=side {
        for j in -side..=side {
            grid.push([
                (c[0] / gap).round() * gap + i as f64 * gap,
                (c[1] / gap).round() * gap + j as f64 * gap,
            ]);
        }
    }
    let mut chosen: Vec<[f64; 2]> = Vec::with_capacity(n);
    for i in 0..n {
        let mid = [
            0.5 * (start[i][0] + target[i][0]),
            0.5 * (start[i][1] + target[i][1]),
        ];
        let free = |p: &[f64; 2]| {
            (!leader || p[0].hypot(p[1]) >= gap)
                && chosen
                    .iter()
                    .all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= gap)
        };
        let ends = [[start[i][0], start[i][1]], [target[i][0], target[i][1]]];
        let p = ends.into_iter().find(|p| free(p)).unwrap_or_else(|| {
            *grid
                .iter()
                .filter(|p| free(p))
                .min_by(|a, b| {
                    let d = |p: &[f64; 2]| (p[0] - mid[0]).hypot(p[1] - mid[1]);
                    d(a).total_cmp(&d(b))
                })
                .expect("the grid has more points than UAVs")
        });
        chosen.push(p);
    }
    chosen
}

/// Holding the slot state for `t` seconds (still in the leader frame).
fn hold(t: f64) -> Option<Segment> {
    (t > 0.0).then_some([0.0, 0.0, 0.0, t])
}

/// One phase of every UAV's flight: its pieces, and its duration (the slowest UAV's).
struct Phase {
    pieces: Vec<Vec<Segment>>,
    time: f64,
}

/// Lockstep altitude changes `dz` at the slot state: each UAV at its own constant rate, all
/// in the time the largest needs at the climb rate (at once without one).
fn vertical(dz: &[f64], climb: Option<f64>) -> Phase {
    let top = dz.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let time = match climb {
        // A hair over the least time, so that rounding never takes a rate past its limit.
        Some(c) => top / c * (1.0 + 1e-9),
        None => 0.0,
    };
    let pieces = dz
        .iter()
        .map(|&d| match (d == 0.0, time > 0.0) {
            (true, _) => hold(time).into_iter().collect(),
            (false, true) => vec![[0.0, 0.0, d / time, time]],
            // An instant change of altitude.
            (false, false) => vec![[0.0, 0.0, d, 0.0]],
        })
        .collect();
    Phase { pieces, time }
}

/// Each UAV's own least-time plan (to the slot state) from `from` to `to` in the plane, held
/// at its end until the slowest has arrived; the plans' words and corridors.
fn across(
    ac: &Aircraft,
    from: &[[f64; 2]],
    to: &[[f64; 2]],
    cache: &Cache,
) -> Result<(Phase, Vec<u8>, Vec<Corridor>)> {
    use rayon::prelude::*;
    let plans = from
        .par_iter()
        .zip(to)
        .map(|(a, b)| {
            if a == b {
                return Ok(None);
            }
            planned(ac, &[b[0] - a[0], b[1] - a[1]], cache).map(Some)
        })
        .collect::<Result<Vec<_>>>()?;
    let time = plans.iter().flatten().map(|p| p.time).fold(0.0, f64::max);
    let words = plans
        .iter()
        .map(|p| p.as_ref().map_or(0, |p| p.word))
        .collect();
    let (leader, _, _) = ac.speeds();
    let corridors = from
        .iter()
        .zip(&plans)
        .map(|(a, p)| {
            let (segments, t) = p
                .as_ref()
                .map_or((&[][..], 0.0), |p| (&p.segments[..], p.time));
            Corridor::of(
                &Path::plane([a[0], a[1], 0.0], segments, leader, ac.slot_speed()),
                t,
            )
        })
        .collect();
    let pieces = plans
        .into_iter()
        .map(|p| {
            let (mut s, t) = p.map_or((Vec::new(), 0.0), |p| (p.segments, p.time));
            s.extend(hold(time - t));
            s
        })
        .collect();
    Ok((Phase { pieces, time }, words, corridors))
}

/// The phases' flights for levels `gap` apart; see the module's comment. None when the
/// levels cannot be placed (not expected: the levels halfway always can).
fn flights(
    ac: &Aircraft,
    (start, target): (&[[f64; 3]], &[[f64; 3]]),
    gap: f64,
    leader: bool,
    cache: &Cache,
) -> Result<Option<Vec<(Path, Flight)>>> {
    let n = start.len();
    let zs: Vec<f64> = start.iter().map(|p| p[2]).collect();
    let zt: Vec<f64> = target.iter().map(|p| p[2]).collect();
    let flat = |p: &[[f64; 3]]| -> Vec<[f64; 2]> { p.iter().map(|q| [q[0], q[1]]).collect() };
    let (s2, t2) = (flat(start), flat(target));
    let climb = ac.climb_rate();
    let minus =
        |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x - y).collect() };
    let at = |xy: &[[f64; 2]], z: &[f64]| -> Vec<[f64; 3]> {
        (0..n).map(|i| [xy[i][0], xy[i][1], z[i]]).collect()
    };
    // Each phase with every UAV's way point at its end (x, y, altitude), and the words.
    let mut phases: Vec<(Phase, Vec<[f64; 3]>)> = Vec::with_capacity(5);
    let mut words = vec![0u8; n];
    let (direct, w, corridors) = across(ac, &s2, &t2, cache)?;
    if let Some(level) = levels(&zs, &[start, target], &corridors, gap, leader) {
        words = w;
        phases.push((vertical(&minus(&level, &zs), climb), at(&s2, &level)));
        phases.push((direct, at(&t2, &level)));
        phases.push((vertical(&minus(&zt, &level), climb), target.to_vec()));
    } else {
        let via = halfway(start, target, gap, leader);
        let (out, w1, c1) = across(ac, &s2, &via, cache)?;
        let (back, w2, c2) = across(ac, &via, &t2, cache)?;
        let (Some(first), Some(second)) = (
            levels(&zs, &[start], &c1, gap, leader),
            levels(&zt, &[target], &c2, gap, leader),
        ) else {
            return Ok(None);
        };
        for i in 0..n {
            words[i] = w1[i].max(w2[i]);
        }
        phases.push((vertical(&minus(&first, &zs), climb), at(&s2, &first)));
        phases.push((out, at(&via, &first)));
        phases.push((vertical(&minus(&second, &first), climb), at(&via, &second)));
        phases.push((back, at(&t2, &second)));
        phases.push((vertical(&minus(&zt, &second), climb), target.to_vec()));
    }
    let makespan: f64 = phases.iter().map(|(p, _)| p.time).sum();
    let (leader_speed, _, top) = ac.speeds();
    Ok(Some(
        (0..n)
            .map(|i| {
                let segments: Vec<Segment> = phases
                    .iter()
                    .flat_map(|(p, _)| p.pieces[i].iter().copied())
                    .collect();
                // Legs that take time, and instant changes of altitude.
                let mut route: Vec<([f64; 3], f64)> = Vec::with_capacity(phases.len());
                let mut last = start[i];
                for (p, ways) in &phases {
                    if p.time > 0.0 || ways[i] != last {
                        route.push((ways[i], p.time));
                        last = ways[i];
                    }
                }
                let path = Path::plane(start[i], &segments, leader_speed, ac.slot_speed());
                let flight = Flight {
                    delay: 0.0,
                    time: makespan,
                    segments,
                    word: words[i],
                    waited_for: None,
                    max_speed: top,
                    // The first point on the way that is not the start.
                    via: route.iter().map(|w| w.0).find(|p| *p != start[i]),
                    route,
                };
                (path, flight)
            })
            .collect(),
    ))
}

/// The certified level plan of `start` to `target` for the aircraft `ac` (matched heading:
/// every phase ends in the slot state), keeping `limit` between every pair and, with
/// `leader`, from the leader.
pub(super) fn plan(
    ac: &Aircraft,
    start: &[[f64; 3]],
    target: &[[f64; 3]],
    limit: f64,
    leader: bool,
) -> Result<Option<Vec<(Path, Flight)>>> {
    if start.is_empty() {
        return Ok(None);
    }
    let ac = ac.matched();
    let cache = Cache::default();
    let mut gap = limit * (1.0 + ROOM);
    for _ in 0..TRIES {
        let Some(f) = flights(&ac, (start, target), gap, leader, &cache)? else {
            return Ok(None);
        };
        let paths: Vec<Path> = f.iter().map(|(p, _)| p.clone()).collect();
        if separated(&paths, leader, limit) {
            return Ok(Some(f));
        }
        gap *= GROW;
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::avoid::least_separation;
    use crate::flight::{fixed_wing, fixed_wing_climbing};

    fn climbing() -> Aircraft {
        fixed_wing_climbing(Some(3.0))
    }

    #[test]
    fn a_reversed_stack_changes_levels_halfway_and_keeps_its_distance() {
        // Four UAVs stacked 15 m apart at one point of the plane, the stack reversed: no
        // order of levels serves both ends.
        let start: Vec<[f64; 3]> = (0..4).map(|k| [-40.0, 0.0, 15.0 * k as f64]).collect();
        let target: Vec<[f64; 3]> = start.iter().rev().copied().collect();
        let gap = 10.0 * (1.0 + ROOM);
        // The levels change at points apart in the plane and from the leader.
        let via = halfway(&start, &target, gap, true);
        for (i, a) in via.iter().enumerate() {
            assert!(a[0].hypot(a[1]) >= gap);
            assert!(via[..i]
                .iter()
                .all(|b| (a[0] - b[0]).hypot(a[1] - b[1]) >= gap * (1.0 - 1e-12)));
        }
        for ac in [climbing(), fixed_wing()] {
            let f = plan(&ac, &start, &target, 10.0, true).unwrap().unwrap();
            let paths: Vec<Path> = f.iter().map(|(p, _)| p.clone()).collect();
            let (closest, _) = least_separation(&paths, true);
            assert!(closest.lower >= 10.0, "{closest:?}");
            for (i, (p, fl)) in f.iter().enumerate() {
                // After the last instant change of altitude (it holds its end from then on).
                let end = p.at(fl.time + 1.0);
                let miss = (0..3)
                    .map(|c| (end[c] - target[i][c]).abs())
                    .fold(0.0, f64::max);
                assert!(miss < 1e-6, "UAV {i} ends {miss} m off");
            }
        }
    }

    #[test]
    fn ends_at_one_altitude_a_hair_over_the_limit_apart_need_no_order() {
        // B keeps the limit from A in the plane, less than the planned gap, at A's altitude.
        let start = [
            [-40.0, 0.0, 0.0],
            [-40.0, 0.0, 15.0],
            [-40.0, 10.000004, 0.0],
        ];
        let target = [start[1], start[0], start[2]];
        let f = plan(&climbing(), &start, &target, 10.0, true).unwrap();
        let paths: Vec<Path> = f.unwrap().iter().map(|(p, _)| p.clone()).collect();
        assert!(least_separation(&paths, true).0.lower >= 10.0);
    }

    #[test]
    fn a_reversed_column_takes_the_levels_nearest_its_altitude() {
        // The flights pass the others' starts: levels as near altitude 0 as they can be, and
        // one order serves both ends (no change of levels halfway).
        let start: Vec<[f64; 3]> = (0..3).map(|k| [-30.0 * (k + 1) as f64, 0.0, 0.0]).collect();
        let target: Vec<[f64; 3]> = start.iter().rev().copied().collect();
        let f = plan(&climbing(), &start, &target, 10.0, true)
            .unwrap()
            .unwrap();
        let gap = 10.0 * (1.0 + ROOM);
        let paths: Vec<Path> = f.iter().map(|(p, _)| p.clone()).collect();
        assert!(least_separation(&paths, true).0.lower >= 10.0);
        for (i, (p, fl)) in f.iter().enumerate() {
            // A level next to the leader's: the nearest that three UAVs need at most.
            let level = fl.route[0].0[2];
            assert!([-gap, 0.0, gap].contains(&level), "{level}");
            assert_eq!(fl.route.len(), 3, "{:?}", fl.route);
            let end = p.at(fl.time);
            assert!(
                (0..3).all(|c| (end[c] - target[i][c]).abs() < 1e-6),
                "{end:?}"
            );
        }
    }
}
