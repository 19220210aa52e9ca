//! A UAV's flight in one switch as a function of time in the leader frame, and the certified
//! least separation of two such flights (docs/model.md, "Collision-free reconfiguration").
//!
//! A path waits at its start (flying at the leader's velocity: still in the leader frame)
//! until its departure delay, flies its pieces, then holds its end point. Between knots
//! (piece boundaries) both flights of a pair are smooth with `|r''| <= A`, so their relative
//! position `r` stays within `A w^2 / 8` of its chord over an interval of width `w`: the
//! chord's closed-form closest approach less that margin is a lower bound, and bisection
//! closes the gap to the achieved distance (branch and bound, quadratic convergence).

use crate::collision::segment_min;
use crate::flight::Segment;
use crate::kinematics::{advance, State};

/// How a piece moves.
#[derive(Clone, Copy, Debug)]
enum Motion {
    /// A piece of the aircraft model: the Earth state at the knot (relative to the flight's
    /// start, at `flown` seconds of flight) and the piece's turn rate, acceleration, climb.
    Plane {
        st: State,
        flown: f64,
        turn: f64,
        accel: f64,
        climb: f64,
    },
    /// A leader-frame straight leg (the thesis' model) from `from` along `dir`: the distance
    /// along it at the knot, its rate and its rate of change.
    Line {
        from: [f64; 3],
        dir: [f64; 3],
        s: f64,
        u: f64,
        a: f64,
    },
    /// Still in the leader frame: waiting in the slot, or holding the end point.
    Still,
}

/// A piece of a path from its start time on: how it moves, where it starts (leader frame,
/// absolute) and a bound on its acceleration.
#[derive(Clone, Copy, Debug)]
struct Knot {
    t: f64,
    at: [f64; 3],
    motion: Motion,
    accel: f64,
}

/// A UAV's leader-frame flight in one switch; see the module's comment.
#[derive(Clone, Debug)]
pub struct Path {
    start: [f64; 3],
    leader: f64,
    knots: Vec<Knot>,
    /// A bound on the leader-frame speed (m/s).
    speed: f64,
    /// A box (low, high corners) that holds every position of the flight, at any time.
    bbox: ([f64; 3], [f64; 3]),
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

impl Path {
    /// A UAV that never moves in the leader frame (the leader, or a UAV waiting at `at`).
    pub fn still(at: [f64; 3]) -> Self {
        Path {
            start: at,
            leader: 0.0,
            knots: vec![Knot {
                t: 0.0,
                at,
                motion: Motion::Still,
                accel: 0.0,
            }],
            speed: 0.0,
            bbox: (at, at),
        }
        .boxed()
    }

    /// The path with its box: each piece stays within its speed bound times its duration of
    /// where it starts.
    fn boxed(mut self) -> Self {
        let (mut lo, mut hi) = (self.start, self.start);
        for (k, kn) in self.knots.iter().enumerate() {
            let reach = match self.knots.get(k + 1) {
                Some(next) => self.speed * (next.t - kn.t),
                None => 0.0,
            };
            for c in 0..3 {
                lo[c] = lo[c].min(kn.at[c] - reach);
                hi[c] = hi[c].max(kn.at[c] + reach);
            }
        }
        self.bbox = (lo, hi);
        self
    }

    /// A lower bound on the distance between any position of `self` and any of `other`.
    pub fn apart(&self, other: &Path) -> f64 {
        let mut g2 = 0.0;
        for c in 0..3 {
            let gap = (other.bbox.0[c] - self.bbox.1[c]).max(self.bbox.0[c] - other.bbox.1[c]);
            if gap > 0.0 {
                g2 += gap * gap;
            }
        }
        g2.sqrt()
    }

    /// The flight of an aircraft plan's `segments` from `start`, leaving at once from the
    /// slot state (heading 0 at `slot_speed`, the leader at `leader` m/s).
    pub fn plane(start: [f64; 3], segments: &[Segment], leader: f64, slot_speed: f64) -> Self {
        let mut st = State::new(0.0, 0.0, 0.0, slot_speed);
        let (mut z, mut t) = (0.0, 0.0);
        let mut top = slot_speed;
        let mut knots = Vec::with_capacity(segments.len() + 1);
        let mut climb_top: f64 = 0.0;
        for &[turn, accel, climb, dur] in segments {
            if dur == 0.0 {
                // An instant change of speed or altitude (no limit on it).
                st = State::new(st.x, st.y, st.psi, st.v + accel);
                z += climb;
                top = top.max(st.v);
                continue;
            }
            let end = advance(&st, turn, accel, dur);
            let vmax = st.v.max(end.v);
            top = top.max(vmax);
            climb_top = climb_top.max(climb.abs());
            let at = add(start, [st.x - leader * t, st.y, z]);
            knots.push(Knot {
                t,
                at,
                motion: Motion::Plane {
                    st,
                    flown: t,
                    turn,
                    accel,
                    climb,
                },
                accel: accel.hypot(vmax * turn),
            });
            st = end;
            z += climb * dur;
            t += dur;
        }
        knots.push(Knot {
            t,
            at: add(start, [st.x - leader * t, st.y, z]),
            motion: Motion::Still,
            accel: 0.0,
        });
        Path {
            start,
            leader,
            knots,
            speed: (top + leader).hypot(climb_top),
            bbox: (start, start),
        }
        .boxed()
    }

    /// The thesis' straight line from `start` to `target` in `duration` seconds: at constant
    /// leader-frame speed, or with `accel` its rest-to-rest trapezoid (section 3.3).
    pub fn line(start: [f64; 3], target: [f64; 3], duration: f64, accel: Option<f64>) -> Self {
        Path::polyline(&[start, target], &[duration], accel)
    }

    /// Straight legs through `points` (at least one), leg `i` flown in `durations[i]` seconds
    /// as [`Path::line`] (with an acceleration, from rest to rest at every corner); a leg
    /// between two equal points is a hold there.
    pub fn polyline(points: &[[f64; 3]], durations: &[f64], accel: Option<f64>) -> Self {
        let mut knots = Vec::with_capacity(3 * durations.len() + 1);
        let mut t = 0.0;
        let mut top: f64 = 0.0;
        for (leg, &duration) in points.windows(2).zip(durations) {
            let (from, to) = (leg[0], leg[1]);
            let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
            let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if duration <= 0.0 {
                continue;
            }
            if dist == 0.0 {
                // A hold: still at the point for the leg's duration.
                knots.push(Knot {
                    t,
                    at: from,
                    motion: Motion::Still,
                    accel: 0.0,
                });
                t += duration;
                continue;
            }
            let dir = [d[0] / dist, d[1] / dist, d[2] / dist];
            // Pieces (duration, rate at its start, acceleration).
            let pieces: Vec<(f64, f64, f64)> = match accel {
                None => vec![(duration, dist / duration, 0.0)],
                Some(a) => {
                    // duration = dist / V + V / a (or 2 sqrt(dist / a) without a hold): the
                    // peak V solves V^2 - a T V + a dist = 0 (the smaller root).
                    let disc = (a * duration).powi(2) - 4.0 * a * dist;
                    let peak = 0.5 * (a * duration - disc.max(0.0).sqrt());
                    let ramp = peak / a;
                    let hold = (duration - 2.0 * ramp).max(0.0);
                    vec![(ramp, 0.0, a), (hold, peak, 0.0), (ramp, peak, -a)]
                }
            };
            let mut s = 0.0;
            for (dur, u, a) in pieces {
                if dur <= 0.0 {
                    continue;
                }
                knots.push(Knot {
                    t,
                    at: add(from, [dir[0] * s, dir[1] * s, dir[2] * s]),
                    motion: Motion::Line { from, dir, s, u, a },
                    accel: a.abs(),
                });
                top = top.max(u).max(u + a * dur);
                s += u * dur + 0.5 * a * dur * dur;
                t += dur;
            }
        }
        let end = *points.last().expect("a point");
        if knots.is_empty() {
            return Path::still(end);
        }
        knots.push(Knot {
            t,
            at: end,
            motion: Motion::Still,
            accel: 0.0,
        });
        Path {
            start: points[0],
            leader: 0.0,
            knots,
            speed: top,
            bbox: (points[0], points[0]),
        }
        .boxed()
    }

    /// The same flight leaving `delay` seconds after the command (waiting in its slot).
    pub fn delayed(&self, delay: f64) -> Self {
        let mut out = self.clone();
        if delay > 0.0 && !self.is_still() {
            for k in &mut out.knots {
                k.t += delay;
            }
            if matches!(self.knots[0].motion, Motion::Still) {
                // It starts with a hold: the hold grows.
                out.knots[0].t = 0.0;
                return out;
            }
            out.knots.insert(
                0,
                Knot {
                    t: 0.0,
                    at: self.start,
                    motion: Motion::Still,
                    accel: 0.0,
                },
            );
        }
        out
    }

    /// Whether it never moves in the leader frame.
    pub fn is_still(&self) -> bool {
        self.knots.len() == 1
    }

    /// When the flight ends (it holds its end point from then on).
    pub fn end_time(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k.t)
    }

    /// A bound on the leader-frame speed (m/s).
    pub fn speed_bound(&self) -> f64 {
        self.speed
    }

    /// The knot times (piece starts, and the end).
    fn times(&self) -> impl Iterator<Item = f64> + '_ {
        self.knots.iter().map(|k| k.t)
    }

    /// The piece flown at time `t` (the last one starting at or before it).
    fn piece(&self, t: f64) -> usize {
        self.knots.partition_point(|k| k.t <= t).saturating_sub(1)
    }

    /// Position at `t` by piece `k`'s formula (extended to its end: the left limit there).
    fn at_piece(&self, k: usize, t: f64) -> [f64; 3] {
        let kn = &self.knots[k];
        let h = t - kn.t;
        match kn.motion {
            Motion::Still => kn.at,
            Motion::Line { from, dir, s, u, a } => {
                let s = s + u * h + 0.5 * a * h * h;
                add(from, [dir[0] * s, dir[1] * s, dir[2] * s])
            }
            Motion::Plane {
                st,
                flown,
                turn,
                accel,
                climb,
            } => {
                let p = advance(&st, turn, accel, h);
                let z = kn.at[2] - self.start[2] + climb * h;
                add(self.start, [p.x - self.leader * (flown + h), p.y, z])
            }
        }
    }

    /// Leader-frame position at time `t` (s after the command).
    pub fn at(&self, t: f64) -> [f64; 3] {
        self.at_piece(self.piece(t), t)
    }
}

/// The least separation of a pair found by [`closest`]: `lower` is certified (no instant is
/// closer), `distance` is attained at `time`, and `distance - lower` is at most the tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closest {
    pub lower: f64,
    pub distance: f64,
    pub time: f64,
}

/// Intervals are not split below this width (s), and a search looks at no more than this
/// many: what is left then counts at its bound (still certified, only less tight).
const MIN_WIDTH: f64 = 1e-9;
const MAX_INTERVALS: usize = 100_000;

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(r: [f64; 3]) -> f64 {
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

/// The least separation of `p` and `q` over all time, to within `tol` metres; with `below`
/// set, the search stops as soon as some instant is closer than it (then `distance <
/// below`), and intervals whose bound clears it are not refined further.
pub fn closest(p: &Path, q: &Path, tol: f64, below: Option<f64>) -> Closest {
    match below {
        Some(b) => search(p, q, tol, b, b),
        None => search(p, q, tol, f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// The least separation of `p` and `q` where it is below `ceiling`: intervals whose bound
/// reaches it are not refined (a pair's search when another pair is already closer). The
/// lower bound is certified; the attained distance is the pair's least only when below
/// `ceiling`.
pub fn closest_under(p: &Path, q: &Path, tol: f64, ceiling: f64) -> Closest {
    search(p, q, tol, f64::NEG_INFINITY, ceiling)
}

/// The branch and bound of [`closest`]: it stops at an instant closer than `stop`, and does
/// not refine an interval whose bound reaches `clear`.
fn search(p: &Path, q: &Path, tol: f64, stop: f64, clear: f64) -> Closest {
    let mut cuts: Vec<f64> = p.times().chain(q.times()).collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let r_at = |kp: usize, kq: usize, t: f64| sub(q.at_piece(kq, t), p.at_piece(kp, t));
    let last = *cuts.last().unwrap_or(&0.0);
    // After the last knot both hold still.
    let r_end = sub(q.at(last), p.at(last));
    let mut best = Closest {
        lower: f64::INFINITY,
        distance: norm(r_end),
        time: last,
    };
    let mut lower = best.distance;
    let mut stack: Vec<(f64, f64, [f64; 3], [f64; 3])> = Vec::with_capacity(64);
    let mut budget = MAX_INTERVALS;
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let mid = 0.5 * (a + b);
        let (kp, kq) = (p.piece(mid), q.piece(mid));
        let accel = p.knots[kp].accel + q.knots[kq].accel;
        stack.push((a, b, r_at(kp, kq, a), r_at(kp, kq, b)));
        while let Some((a, b, ra, rb)) = stack.pop() {
            let (chord, s) = segment_min(&ra, &rb);
            let t = a + s * (b - a);
            let d = norm(r_at(kp, kq, t));
            if d < best.distance {
                best.distance = d;
                best.time = t;
                if d < stop {
                    best.lower = best.lower.min(lower).min(d);
                    return best;
                }
            }
            let bound = chord - accel * (b - a) * (b - a) / 8.0;
            budget = budget.saturating_sub(1);
            if !bound.is_finite() {
                // Beyond the float range: nothing is certified on this interval.
                lower = 0.0;
                continue;
            }
            if bound >= best.distance - tol
                || bound >= clear
                || b - a <= MIN_WIDTH * b.max(1.0)
                || budget == 0
            {
                lower = lower.min(bound.max(0.0));
                continue;
            }
            let m = 0.5 * (a + b);
            let rm = r_at(kp, kq, m);
            stack.push((m, b, rm, rb));
            stack.push((a, m, ra, rm));
        }
    }
    best.lower = lower.min(best.distance);
    best
}

/// The certified least separation over every pair of `paths` (and the leader, still at the
/// origin, as index `paths.len()`), with the pair attaining it. Pairs are searched nearest
/// boxes first, each only where it could come closer than the closest pair found so far,
/// and pairs whose boxes are farther apart than that are not searched (their boxes bound
/// them): `lower` is the least certified bound over every pair.
pub fn least_separation(paths: &[Path], leader: bool) -> (Closest, (usize, usize)) {
    let n = paths.len();
    let still = Path::still([0.0; 3]);
    let last = if leader { n + 1 } else { n };
    let path = |j: usize| if j == n { &still } else { &paths[j] };
    let mut pairs: Vec<(f64, usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..last).map(move |j| (i, j)))
        .map(|(i, j)| (paths[i].apart(path(j)), i, j))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = (
        Closest {
            lower: f64::INFINITY,
            distance: f64::INFINITY,
            time: 0.0,
        },
        (0, 0),
    );
    let mut lower = f64::INFINITY;
    for &(apart, i, j) in &pairs {
        if apart >= best.0.distance {
            lower = lower.min(apart);
            break;
        }
        let c = closest_under(&paths[i], path(j), super::TOLERANCE, best.0.distance);
        lower = lower.min(c.lower);
        if c.distance < best.0.distance {
            best = (c, (i, j));
        }
    }
    best.0.lower = lower.min(best.0.distance);
    best
}

/// Whether every pair of `paths` (and each and the leader, with `leader`) keeps `limit`,
/// certified: each pair is searched only until an instant closer than `limit` is found or
/// every interval's bound reaches it.
pub fn separated(paths: &[Path], leader: bool, limit: f64) -> bool {
    let n = paths.len();
    let still = Path::still([0.0; 3]);
    let last = if leader { n + 1 } else { n };
    (0..n).all(|i| {
        (i + 1..last).all(|j| {
            let q = if j == n { &still } else { &paths[j] };
            paths[i].apart(q) >= limit
                || closest(&paths[i], q, super::TOLERANCE, Some(limit)).lower >= limit
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_lines_meet_where_the_closed_form_says() {
        // Two straight lines crossing at the origin at the same time.
        let p = Path::line([-10.0, 0.0, 0.0], [10.0, 0.0, 0.0], 2.0, None);
        let q = Path::line([0.0, -10.0, 0.0], [0.0, 10.0, 0.0], 2.0, None);
        let c = closest(&p, &q, 1e-9, None);
        assert!(c.distance < 1e-9 && c.lower <= c.distance, "{c:?}");
        assert!((c.time - 1.0).abs() < 1e-9);
        // One second late, q waits and then passes behind: against dense sampling.
        let late = q.delayed(1.0);
        let c = closest(&p, &late, 1e-9, None);
        let sampled = (0..=40_000)
            .map(|i| {
                let t = i as f64 * 1e-4;
                norm(sub(late.at(t), p.at(t)))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            c.lower <= sampled + 1e-12 && sampled - c.lower < 1e-6,
            "{c:?} {sampled}"
        );
    }

    #[test]
    fn the_bound_holds_on_turning_flights() {
        // A left turn at 20 m/s and 0.5 rad/s against a UAV waiting nearby.
        let p = Path::plane([0.0; 3], &[[0.5, 0.0, 0.0, 6.0]], 15.0, 20.0);
        let q = Path::still([10.0, 20.0, 0.0]);
        let c = closest(&p, &q, 1e-7, None);
        let sampled = (0..=60_000)
            .map(|i| norm(sub(q.at(0.0), p.at(i as f64 * 1e-4))))
            .fold(f64::INFINITY, f64::min);
        assert!(c.lower <= sampled + 1e-12, "{c:?} {sampled}");
        assert!(
            c.distance - c.lower <= 1e-7 && c.distance >= sampled - 1e-6,
            "{c:?} {sampled}"
        );
    }

    #[test]
    fn the_trapezoid_ends_at_its_target() {
        let p = Path::line([0.0; 3], [30.0, 40.0, 0.0], 7.5, Some(2.0));
        let end = p.at(7.5);
        assert!(norm(sub(end, [30.0, 40.0, 0.0])) < 1e-9, "{end:?}");
        assert_eq!(p.at(100.0), [30.0, 40.0, 0.0]);
    }
}
