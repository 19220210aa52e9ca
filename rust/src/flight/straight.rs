//! Leader-frame speeds and move times (docs/model.md, "Frames, speeds and move times"): a follower flies a straight line in the
//! leader frame at Earth speed `V_max` while the leader flies along +x at `V_l`.

use crate::error::{Error, Result};
use rayon::prelude::*;

/// Leader speed, follower top speed and optional leader-frame acceleration, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Speeds {
    leader: f64,
    max: f64,
    accel: Option<f64>,
    /// The constant-speed move time's constants, from the speeds once (see
    /// [`Speeds::move_time_split`]): `r = V_l / V_max`, `k = 1 - r^2`, `1 / (V_max k)`.
    r: f64,
    k: f64,
    per_length: f64,
}

impl Speeds {
    /// [`Speeds::switch_time`] of each row of `d` (`n x dim`, row-major).
    pub fn switch_times(&self, d: &[f64], dim: usize) -> Vec<f64> {
        let mut out = vec![0.0; d.len() / dim.max(1)];
        map_rows(d, dim, &mut out, |row| self.switch_time(row));
        out
    }

    /// [`Speeds::relative_speed`] along each row of `u` (`n x dim`, row-major).
    pub fn relative_speeds(&self, u: &[f64], dim: usize) -> Vec<f64> {
        let mut out = vec![0.0; u.len() / dim.max(1)];
        map_rows(u, dim, &mut out, |row| self.relative_speed(row));
        out
    }

    /// `0 <= leader_speed < max_speed`, all finite; `acceleration > 0` when given.
    pub fn new(leader_speed: f64, max_speed: f64, acceleration: Option<f64>) -> Result<Self> {
        if !(leader_speed.is_finite() && leader_speed >= 0.0) {
            return Err(Error::new(
                "leader_speed",
                format!("must be finite and >= 0, got {leader_speed}"),
            ));
        }
        if !(max_speed.is_finite() && max_speed > 0.0) {
            return Err(Error::new(
                "max_speed",
                format!("must be finite and > 0, got {max_speed}"),
            ));
        }
        if max_speed <= leader_speed {
            return Err(Error::new(
                "max_speed",
                format!(
                    "must exceed leader_speed ({max_speed} <= {leader_speed}): directions ahead \
                 of the leader would be unreachable"
                ),
            ));
        }
        if let Some(a) = acceleration {
            if !(a.is_finite() && a > 0.0) {
                return Err(Error::new(
                    "acceleration",
                    format!("must be finite and > 0, got {a}"),
                ));
            }
        }
        let r = leader_speed / max_speed;
        let k = 1.0 - r * r;
        Ok(Speeds {
            leader: leader_speed,
            max: max_speed,
            accel: acceleration,
            r,
            k,
            per_length: 1.0 / (max_speed * k),
        })
    }

    pub fn leader(&self) -> f64 {
        self.leader
    }

    pub fn max(&self) -> f64 {
        self.max
    }

    pub fn acceleration(&self) -> Option<f64> {
        self.accel
    }

    /// The same speeds with another follower top speed (e.g. a return speed), validated again.
    pub fn with_max(&self, max_speed: f64) -> Result<Self> {
        Speeds::new(self.leader, max_speed, self.accel)
    }

    /// Leader-frame speed along direction `u` (any non-zero vector; x is along the leader's
    /// velocity): `s(u) = -V_l u_x + sqrt(V_max^2 - V_l^2 (1 - u_x^2))` for unit `u`.
    pub fn relative_speed(&self, u: &[f64]) -> f64 {
        let (dx, lateral2, _) = split(u);
        self.speed_along(dx / (dx * dx + lateral2).sqrt())
    }

    /// [`Speeds::relative_speed`] along a unit direction whose x component is `ux`.
    fn speed_along(&self, ux: f64) -> f64 {
        // sqrt(V_max^2 - V_l^2 (1 - u_x^2)) as V_max sqrt(1 - r^2 (1 - u_x^2)), r = V_l / V_max
        // < 1: no square of a speed, so no overflow at any speed.
        let (vl, vm) = (self.leader, self.max);
        let r = vl / vm;
        -vl * ux + vm * (1.0 - r * r * (1.0 - ux * ux)).sqrt()
    }

    /// Move time of displacement `d` at constant speed:
    /// `tau(d) = (V_l d_x + sqrt(V_max^2 d_x^2 + k |d_lateral|^2)) / k`, `k = V_max^2 - V_l^2`.
    pub fn move_time(&self, d: &[f64]) -> f64 {
        let (dx, lateral2, scale) = split(d);
        scale * self.move_time_split(dx, lateral2)
    }

    /// [`Speeds::move_time`] of a displacement given by its x component and the squared
    /// length of the rest.
    #[inline]
    pub fn move_time_split(&self, dx: f64, lateral2: f64) -> f64 {
        // tau = (V_l d_x + sqrt(V_max^2 d_x^2 + k |d_lat|^2)) / k divided through by V_max^2:
        // (r d_x + sqrt(d_x^2 + (1 - r^2) |d_lat|^2)) / (V_max (1 - r^2)), r = V_l / V_max, free
        // of squared speeds. Never below 0 (a zero displacement costs 0; tiny ones whose
        // squares underflow would round below), written without a branch so that loops of it
        // vectorize; NaN stays NaN.
        let root = (dx * dx + self.k * lateral2).sqrt();
        let t = (self.r * dx + root) * self.per_length;
        if t < 0.0 {
            0.0
        } else {
            t
        }
    }

    /// [`Speeds::switch_time_split`] of every pair `(dx[i], lateral2[i])`, into `out`.
    pub fn switch_times_split(&self, dx: &[f64], lateral2: &[f64], out: &mut [f64]) {
        if self.accel.is_some() {
            let pairs = out.iter_mut().zip(dx.iter().zip(lateral2));
            pairs.for_each(|(o, (&x, &l))| *o = self.switch_time_split(x, l));
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            return unsafe { self.move_times_avx2(dx, lateral2, out) };
        }
        self.move_times(dx, lateral2, out);
    }

    /// [`Speeds::move_time_split`] of every pair: a loop the compiler vectorizes.
    #[inline(always)]
    fn move_times(&self, dx: &[f64], lateral2: &[f64], out: &mut [f64]) {
        let pairs = out.iter_mut().zip(dx.iter().zip(lateral2));
        pairs.for_each(|(o, (&x, &l))| *o = self.move_time_split(x, l));
    }

    /// [`Speeds::move_times`] four at a time (no fused multiply-adds: the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn move_times_avx2(&self, dx: &[f64], lateral2: &[f64], out: &mut [f64]) {
        self.move_times(dx, lateral2, out);
    }

    /// Move time with the trapezoidal profile of thesis section 3.3 when an acceleration is set
    /// (rest to rest at leader-frame speed `V = s(u)`), else [`Speeds::move_time`].
    #[inline]
    pub fn switch_time(&self, d: &[f64]) -> f64 {
        let (dx, lateral2, scale) = split(d);
        if scale == 1.0 || self.accel.is_none() {
            return scale * self.switch_time_split(dx, lateral2);
        }
        // The trapezoidal profile is not homogeneous: scale the distance back, not the time.
        let unit = (dx * dx + lateral2).sqrt();
        self.trapezoid(scale * unit, dx / unit)
    }

    /// [`Speeds::switch_time`] of a displacement given as in [`Speeds::move_time_split`].
    pub fn switch_time_split(&self, dx: f64, lateral2: f64) -> f64 {
        if self.accel.is_none() {
            return self.move_time_split(dx, lateral2);
        }
        let dist = (dx * dx + lateral2).sqrt();
        if dist == 0.0 {
            return 0.0;
        }
        self.trapezoid(dist, dx / dist)
    }

    /// Rest to rest over `dist` along a direction whose x component is `ux`, at the
    /// acceleration (thesis section 3.3).
    fn trapezoid(&self, dist: f64, ux: f64) -> f64 {
        let a = self.accel.unwrap_or(f64::INFINITY);
        let v = self.speed_along(ux);
        // At tiny accelerations `v^2/a` and `dist/a` overflow while the time does not: the
        // rearranged forms then (the usual ones otherwise, for their bits).
        let cruise_from = match v * v / a {
            t if t.is_finite() => t,
            _ => v * (v / a),
        };
        if dist >= cruise_from {
            dist / v + v / a
        } else {
            match dist / a {
                q if q.is_finite() => 2.0 * q.sqrt(),
                _ => 2.0 * (dist.sqrt() / a.sqrt()),
            }
        }
    }
}

/// 1, or a power of two near `largest` when numbers of that size would overflow or underflow
/// in their squares (outside 1e-150..1e150): dividing by it is exact, and squares of the
/// quotients stay in range. Never a subnormal (2^-1074 would have no reciprocal).
pub fn safe_scale(largest: f64) -> f64 {
    if (1e-150..=1e150).contains(&largest) || largest == 0.0 || !largest.is_finite() {
        1.0
    } else {
        2f64.powi((largest.log2().floor() as i32).clamp(-1022, 1023))
    }
}

/// A displacement's x component and the squared length of the rest, with the factor they were
/// divided by: 1, or a power of two near the largest component when its square would overflow
/// or underflow (move times are homogeneous, `tau(c d) = c tau(d)`, so the caller multiplies
/// back; exact, since the factor is a power of two).
#[inline]
fn split(d: &[f64]) -> (f64, f64, f64) {
    let largest = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = safe_scale(largest);
    if scale == 1.0 {
        return (d[0], d[1..].iter().map(|v| v * v).sum(), 1.0);
    }
    let lateral2 = d[1..].iter().map(|v| (v / scale) * (v / scale)).sum();
    (d[0] / scale, lateral2, scale)
}

/// `f` applied to each row of `d` (rows of `dim` numbers), in parallel for large inputs.
pub fn map_rows(d: &[f64], dim: usize, out: &mut [f64], f: impl Fn(&[f64]) -> f64 + Sync) {
    if out.len() > 1 << 14 {
        out.par_iter_mut()
            .zip(d.par_chunks(dim))
            .for_each(|(o, row)| *o = f(row));
    } else {
        out.iter_mut()
            .zip(d.chunks(dim))
            .for_each(|(o, row)| *o = f(row));
    }
}
