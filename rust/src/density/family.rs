//! Formation families (docs/model.md, "Slot densities"): a base formation scaled and turned
//! about the leader, drawn whole for every command.

use crate::error::{Error, Result};
use rand::Rng;

/// A formation drawn at random: the base formation (`n` slots of `d >= 2` coordinates)
/// scaled by `s ~ U[scale]` and turned by `theta ~ U[rotation]` (radians, counter-clockwise in
/// the x-y plane) about the leader.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    base: Vec<f64>,
    /// The base formation by axis: `axes[a][i]` is axis a of slot i.
    axes: Vec<Vec<f64>>,
    pub(super) d: usize,
    scale: (f64, f64),
    rotation: (f64, f64),
}

impl Family {
    pub fn new(base: Vec<f64>, d: usize, scale: (f64, f64), rotation: (f64, f64)) -> Result<Self> {
        if d < 2 || base.is_empty() || !base.len().is_multiple_of(d) {
            return Err(Error::new(
                "base",
                format!(
                    "expected N >= 1 slots of D >= 2 coordinates, got {} numbers in dimension {d}",
                    base.len()
                ),
            ));
        }
        if base.iter().any(|v| !v.is_finite()) {
            return Err(Error::new("base", "contains NaN or infinity"));
        }
        let interval = |(lo, hi): (f64, f64), name: &str| -> Result<()> {
            if lo.is_finite() && hi.is_finite() && lo <= hi {
                Ok(())
            } else {
                Err(Error::new(
                    name,
                    "expected (low, high), finite, with low <= high",
                ))
            }
        };
        interval(scale, "scale")?;
        interval(rotation, "rotation")?;
        if scale.0 < 0.0 {
            return Err(Error::new("scale", "a scale must be >= 0"));
        }
        if rotation.1 - rotation.0 > std::f64::consts::TAU {
            return Err(Error::new(
                "rotation",
                "the range spans more than a full turn (2 pi)",
            ));
        }
        let axes = (0..d)
            .map(|a| base.iter().skip(a).step_by(d).copied().collect())
            .collect();
        Ok(Family {
            base,
            axes,
            d,
            scale,
            rotation,
        })
    }

    pub fn uavs(&self) -> usize {
        self.base.len() / self.d
    }

    /// The largest coordinate magnitude of any slot it gives (a turn keeps x^2 + y^2).
    pub(super) fn reach(&self) -> f64 {
        self.base.chunks(self.d).fold(0.0f64, |m, b| {
            let rest = b[2..].iter().fold(0.0f64, |r, z| r.max(z.abs()));
            m.max(b[0].hypot(b[1]).max(rest) * self.scale.1)
        })
    }

    /// One formation, by axis: slot i's axis a into `out[a][at + i]`.
    #[inline(always)]
    pub fn draw(&self, rng: &mut impl Rng, out: &mut [Vec<f64>], at: usize) {
        let mut uniform = |(lo, hi): (f64, f64)| {
            if lo < hi {
                lo + (hi - lo) * rng.random::<f64>()
            } else {
                lo
            }
        };
        let s = uniform(self.scale);
        let (sin, cos) = uniform(self.rotation).sin_cos();
        let n = self.uavs();
        let (xy, rest) = out.split_at_mut(2);
        let (xs, ys) = xy.split_at_mut(1);
        let (xs, ys) = (&mut xs[0][at..at + n], &mut ys[0][at..at + n]);
        for ((ox, oy), (bx, by)) in xs
            .iter_mut()
            .zip(ys)
            .zip(self.axes[0].iter().zip(&self.axes[1]))
        {
            let (x, y) = (s * bx, s * by);
            *ox = cos * x - sin * y;
            *oy = sin * x + cos * y;
        }
        for (o, b) in rest.iter_mut().zip(&self.axes[2..]) {
            for (ok, bk) in o[at..at + n].iter_mut().zip(b) {
                *ok = s * bk;
            }
        }
    }
}
