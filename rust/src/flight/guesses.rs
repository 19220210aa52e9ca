//! First guesses for the words of the aircraft model's plans (docs/model.md, "The
//! words"): Dubins paths of each word at its profile's mean speed to where the slot is when
//! it ends, tangents for free heading, and the wiggles of small switches.

use super::aircraft::{Aircraft, SEEDS};
use super::speed::Bang;
use super::word::{secant, Problem, Shape};
use dubins_paths::f64::{Intermediate, PosRot};
use dubins_paths::PathType;
use std::f64::consts::TAU;

impl Aircraft {
    /// First guesses for a word: the times at which a constant-speed version of it (flown at
    /// the mean speed of its speed profile) ends where the slot then is. `at(t)` gives that
    /// version's time less `t`, and the unknowns and full turns it suggests. The first roots
    /// after the straight-line time are bracketed on a geometric sequence of times and
    /// refined by the secant method.
    pub(super) fn seeds(
        &self,
        p: &Problem,
        at: impl Fn(f64) -> Option<(f64, f64, [f64; 2])>,
    ) -> Vec<(f64, [f64; 2])> {
        let change = p.rates.change_time(p.v0, p.v1.unwrap_or(p.v0));
        let lo = (p.delay + p.d[0].hypot(p.d[1]) / self.max)
            .max(p.delay + change)
            .max(1e-6);
        let hi = 10.0 * (lo + TAU / self.omega);
        let mut out: Vec<(f64, [f64; 2])> = Vec::with_capacity(SEEDS);
        let mut prev: Option<(f64, f64)> = None;
        let mut closest: Option<(f64, f64, [f64; 2])> = None;
        let mut t = lo;
        // At most a few hundred steps of 1.2 (a turn rate near zero makes `hi` infinite).
        let mut steps = 0;
        while t <= hi && t.is_finite() && out.len() < SEEDS && steps < 400 {
            steps += 1;
            if let Some((g, k, x)) = at(t) {
                if closest.is_none_or(|c| g.abs() < c.0.abs()) {
                    closest = Some((g, k, x));
                }
                if let Some((t0, g0)) = prev {
                    if (g0 > 0.0) != (g > 0.0) {
                        if let Some(seed) = secant(&at, t0, g0, t, g) {
                            out.push(seed);
                        }
                    }
                }
                prev = Some((t, g));
            } else {
                prev = None;
            }
            t *= 1.2;
        }
        if out.is_empty() {
            out.extend(closest.map(|(_, k, x)| (k, x)));
        }
        out
    }

    /// Guesses for small switches, which a constant-speed version misses because they live
    /// on the speed change: the time of the straight flight that shifts as far along the
    /// leader's axis, the heading pieces in the proportions a small wiggle of the word has
    /// (CSC: the turns that give the lateral shift, CCC: quarter, half, quarter).
    pub(super) fn wiggles(&self, p: &Problem, shape: Shape) -> Vec<(f64, [f64; 2])> {
        let v1 = p.v1.unwrap_or(p.v0);
        let mut out = Vec::with_capacity(2);
        let along = p
            .rates
            .straight(p.v0, v1, p.d[0], p.leader)
            .map(|s| s.duration());
        let lo = p.delay + p.d[0].hypot(p.d[1]) / self.max;
        // A lateral shift y takes at least about 2 sqrt(y / (V omega)) of wiggling.
        let v = p.v0.max(1e-3 * self.max);
        let lateral = p.delay + 2.0 * (p.d[1].abs() / (v * self.omega)).sqrt();
        let both = along.map(|t| 1.1 * t.max(lateral));
        for t in [along, both, Some(1.5 * lo.max(p.delay + 1e-3))]
            .into_iter()
            .flatten()
        {
            let rest = t - p.delay;
            if !(rest > 0.0) {
                continue;
            }
            let x = match shape {
                Shape::Ccc(_) => [0.25 * rest, t],
                Shape::Csc(..) => {
                    // y ~ V omega d1 (rest - d1): the smaller root, at least a sliver.
                    let v = p.v0.max(1e-3 * self.max);
                    let q = (p.d[1].abs() / (v * self.omega)).min(0.25 * rest * rest);
                    let d1 = 0.5 * (rest - (rest * rest - 4.0 * q).max(0.0).sqrt());
                    [d1.max(1e-3 * rest), t + 2.0 * d1]
                }
                _ => continue,
            };
            out.push((0.0, x));
        }
        out
    }

    /// First guesses for a matched word: the Dubins path of its type (`path`) at the mean
    /// speed of the profile, to where the slot is when it ends, with the full turns `k` its
    /// closing turn needs.
    pub(super) fn matched_guesses(
        &self,
        p: &Problem,
        shape: Shape,
        path: PathType,
        bang: Bang,
    ) -> Vec<(f64, [f64; 2])> {
        let w = self.omega;
        let floor = 1e-3 * self.max.max(1e-300);
        let v1 = p.v1.unwrap_or(p.v0);
        let (c, s) = (p.psi0.cos(), p.psi0.sin());
        self.seeds(p, |t| {
            let prof = p.rates.two_phase(p.v0, v1, t, bang)?;
            let vbar = (prof.distance(p.v0) / t).max(floor);
            let r = vbar / w;
            let q0 = PosRot::from([vbar * p.delay * c, vbar * p.delay * s, p.psi0]);
            let q1 = PosRot::from([p.d[0] + p.leader * t, p.d[1], 0.0]);
            let [a, b, cc] = Intermediate::new(q0, q1, r).word(path).ok()?;
            let (k, length) = match shape {
                Shape::Csc(s1, s3) => (
                    ((p.psi0 + f64::from(s1) * a + f64::from(s3) * cc) / TAU).round(),
                    (a + cc) / w + b * r / vbar,
                ),
                Shape::Ccc(s1) => (
                    ((p.psi0 + f64::from(s1) * (a - b + cc)) / TAU).round(),
                    (a + b + cc) / w,
                ),
                _ => unreachable!("matched words only"),
            };
            let end = p.delay + length;
            Some((end - t, k, [a / w, end]))
        })
    }

    /// First guesses for a free-heading word: the tangent from the turning circle (CS) or the
    /// straight until the slot's position is on the circle (SC), at the mean speed of the
    /// profile.
    pub(super) fn free_guesses(
        &self,
        p: &Problem,
        shape: Shape,
        bang: Bang,
    ) -> Vec<(f64, [f64; 2])> {
        let w = self.omega;
        let floor = 1e-3 * self.max.max(1e-300);
        let (c, s) = (p.psi0.cos(), p.psi0.sin());
        self.seeds(p, |t| {
            let prof = p.rates.to_bound(p.v0, t, bang);
            let vbar = (prof.distance(p.v0) / t).max(floor);
            let r = vbar / w;
            let start = [vbar * p.delay * c, vbar * p.delay * s];
            let g = [p.d[0] + p.leader * t - start[0], p.d[1] - start[1]];
            let (d1, end) = match shape {
                Shape::Cs(side) => {
                    let side = f64::from(side);
                    let q = [g[0] + side * r * s, g[1] - side * r * c];
                    let dist = q[0].hypot(q[1]);
                    if dist < r {
                        return None;
                    }
                    let psi = q[1].atan2(q[0]) + (side * r / dist).asin();
                    let turn = (side * (psi - p.psi0)).rem_euclid(TAU);
                    let line = (dist * dist - r * r).max(0.0).sqrt();
                    (turn / w, p.delay + turn / w + line / vbar)
                }
                Shape::Sc(side) => {
                    let side = f64::from(side);
                    let q = [g[0] + side * r * s, g[1] - side * r * c];
                    let along = q[0] * c + q[1] * s;
                    let disc = along * along - (q[0] * q[0] + q[1] * q[1]) + r * r;
                    if disc < 0.0 {
                        return None;
                    }
                    let ds = along + disc.sqrt();
                    if ds < 0.0 {
                        return None;
                    }
                    // The angle around the circle from where the turn starts to the slot.
                    let centre = [ds * c - side * r * s, ds * s + side * r * c];
                    let from = [side * r * s, -side * r * c];
                    let to = [g[0] - centre[0], g[1] - centre[1]];
                    let ang =
                        (side * (to[1].atan2(to[0]) - from[1].atan2(from[0]))).rem_euclid(TAU);
                    (ds / vbar, p.delay + ds / vbar + ang / w)
                }
                _ => unreachable!("free words only"),
            };
            Some((end - t, 0.0, [d1, end]))
        })
    }
}
