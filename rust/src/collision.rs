//! Collision screening: the exact minimum separation of every pair of UAVs whose paths are
//! piecewise linear in time (straight-line switches, or sampled flights joined by segments).
//! Between two knots the relative position is linear, so its least length has a closed form:
//! no time sampling.

use crate::error::Result;
use crate::motion::safe_scale;
use crate::parallel::{interrupted, Stop};

/// Least `|r0 + (r1 - r0) s|` over `s` in `[0, 1]`: the distance and the `s` where it occurs.
/// Worked in units of a power of two near the largest component, so that neither squares nor
/// `r1 - r0` overflow (or underflow) when the distance itself is representable.
pub fn segment_min(r0: &[f64], r1: &[f64]) -> (f64, f64) {
    let scale = safe_scale(r0.iter().chain(r1).fold(0.0f64, |m, v| m.max(v.abs())));
    let inv = 1.0 / scale;
    let (mut vv, mut rv) = (0.0, 0.0);
    for (a, b) in r0.iter().zip(r1) {
        let (a, b) = (a * inv, b * inv);
        let v = b - a;
        vv += v * v;
        rv += a * v;
    }
    let s = if vv > 0.0 {
        (-rv / vv).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d2: f64 = r0
        .iter()
        .zip(r1)
        .map(|(a, b)| {
            let (a, b) = (a * inv, b * inv);
            let x = if s == 1.0 { b } else { a + (b - a) * s };
            x * x
        })
        .sum();
    let least = scale * d2.sqrt();
    if scale == 1.0 {
        return (least, s);
    }
    // In units set by the larger end, the smaller end's components can fall to subnormal
    // floats or their squares underflow: its length in its own units, where that is less.
    let (near, far) = (norm(r0), norm(r1));
    if near <= least && near <= far {
        (near, 0.0)
    } else if far < least {
        (far, 1.0)
    } else {
        (least, s)
    }
}

/// `|v|`, worked in units of a power of two near its largest component (exact scaling, no
/// overflow or underflow in the squares).
fn norm(v: &[f64]) -> f64 {
    let scale = safe_scale(v.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    let inv = 1.0 / scale;
    scale * v.iter().map(|x| (x * inv) * (x * inv)).sum::<f64>().sqrt()
}

/// Pairs `(i, j)`, `i < j`, in the order `(0, 1), (0, 2), ..., (1, 2), ...`.
pub fn pairs(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(move |i| (i + 1..n).map(move |j| (i, j)))
}

/// Minimum separation of every pair over paths given at shared knot times: `times` (T,),
/// non-decreasing; `pos` (T, N, D) row-major. Positions are linear between knots. Returns,
/// per pair in [`pairs`] order, the least distance and the time it occurs (the first such).
/// Fails with [`interrupted`] when `stop` is requested (polled once a pair).
pub fn min_separation(
    times: &[f64],
    pos: &[f64],
    n: usize,
    d: usize,
    stop: &Stop,
) -> Result<Vec<(f64, f64)>> {
    let at = |k: usize, i: usize| &pos[(k * n + i) * d..(k * n + i + 1) * d];
    let mut r0 = vec![0.0; d];
    let mut r1 = vec![0.0; d];
    pairs(n)
        .map(|(i, j)| {
            if stop.requested() {
                return Err(interrupted());
            }
            let mut best = (f64::INFINITY, times.first().copied().unwrap_or(0.0));
            for k in 0..times.len() {
                let next = (k + 1).min(times.len() - 1);
                for c in 0..d {
                    r0[c] = at(k, j)[c] - at(k, i)[c];
                    r1[c] = at(next, j)[c] - at(next, i)[c];
                }
                let (dist, s) = segment_min(&r0, &r1);
                if dist < best.0 {
                    best = (dist, times[k] + s * (times[next] - times[k]));
                }
            }
            Ok(best)
        })
        .collect()
}

/// Every UAV flies a straight line from `from[i]` to `to[i]` in `duration[i]` seconds at
/// constant speed, all starting at time 0, and stays at `to[i]` afterwards (`from`, `to`:
/// (N, D) row-major). The knots are the arrival times, where the relative motion bends.
pub fn straight_separation(
    from: &[f64],
    to: &[f64],
    duration: &[f64],
    d: usize,
    stop: &Stop,
) -> Result<Vec<(f64, f64)>> {
    let n = duration.len();
    let mut times: Vec<f64> = std::iter::once(0.0)
        .chain(duration.iter().copied())
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut pos = Vec::with_capacity(times.len() * n * d);
    for &t in &times {
        for i in 0..n {
            let s = if duration[i] > 0.0 {
                (t / duration[i]).min(1.0)
            } else {
                1.0
            };
            for c in 0..d {
                let (a, b) = (from[i * d + c], to[i * d + c]);
                pos.push(a + (b - a) * s);
            }
        }
    }
    min_separation(&times, &pos, n, d, stop)
}
