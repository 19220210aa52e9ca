//! Power required in level flight (thesis eq. 3.21; docs/model.md, "Energy") and the return flights to standby
//! that idle time allows ("Finite idle time").

use crate::error::{Error, Result};
use crate::motion::Speeds;

/// Airframe constants of eq. 3.21, validated: all positive but `cd0l >= 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aircraft {
    /// Weight W (N).
    pub weight: f64,
    /// Wing area S (m^2).
    pub wing_area: f64,
    /// Air density rho (kg/m^3).
    pub air_density: f64,
    /// Zero-lift drag coefficient C_D0.
    pub cd0: f64,
    /// Span efficiency e.
    pub span_efficiency: f64,
    /// Aspect ratio AR.
    pub aspect_ratio: f64,
    /// Drag coefficient linear in lift, C_D0,L (usually 0).
    pub cd0l: f64,
}

impl Aircraft {
    pub fn new(
        weight: f64,
        wing_area: f64,
        air_density: f64,
        cd0: f64,
        span_efficiency: f64,
        aspect_ratio: f64,
        cd0l: f64,
    ) -> Result<Self> {
        for (name, v) in [
            ("weight", weight),
            ("wing_area", wing_area),
            ("air_density", air_density),
            ("cd0", cd0),
            ("span_efficiency", span_efficiency),
            ("aspect_ratio", aspect_ratio),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::new(name, format!("must be finite and > 0, got {v}")));
            }
        }
        if !(cd0l.is_finite() && cd0l >= 0.0) {
            return Err(Error::new(
                "cd0l",
                format!("must be finite and >= 0, got {cd0l}"),
            ));
        }
        Ok(Aircraft {
            weight,
            wing_area,
            air_density,
            cd0,
            span_efficiency,
            aspect_ratio,
            cd0l,
        })
    }

    /// `P(V) = [C_D0 rho V^3 / (2 W/S) + C_D0,L V + 2 (W/S) / (pi e AR rho V)] W`, watts, V > 0,
    /// as its three terms `C_D0 rho V^3 S / 2 + C_D0,L V W + 2 W^2 / (S pi e AR rho V)`, each a
    /// product of the constants' mantissas and a sum of their exponents: no intermediate
    /// overflows or underflows (a weight of 5e-324 or a wing area of 1e300 is priced to the
    /// last bits), only the result can.
    pub fn power(&self, v: f64) -> f64 {
        let induced = std::f64::consts::PI * self.span_efficiency * self.aspect_ratio;
        let (w, s, rho) = (self.weight, self.wing_area, self.air_density);
        let parasitic = product(&[self.cd0, rho, v, v, v, s, 0.5], &[]);
        let linear = product(&[self.cd0l, v, w], &[]);
        let lift = product(&[2.0, w, w], &[s, induced, rho, v]);
        parasitic + linear + lift
    }

    /// [`Aircraft::power`] at each speed; every speed must be finite and > 0.
    pub fn power_at(&self, speeds: &[f64]) -> Result<Vec<f64>> {
        if let Some(bad) = speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(Error::new(
                "speed",
                format!("must be finite and > 0, got {bad}"),
            ));
        }
        Ok(speeds.iter().map(|&v| self.power(v)).collect())
    }

    /// The speed of least power, from the lift coefficient of thesis eq. 5.7:
    /// `C_L = (pi e AR / 2) [C_D0,L + sqrt(C_D0,L^2 + 12 C_D0 / (pi e AR))]`, `V = sqrt(2 (W/S) / (rho C_L))`.
    pub fn min_power_speed(&self) -> f64 {
        let induced = std::f64::consts::PI * self.span_efficiency * self.aspect_ratio;
        let cl = induced / 2.0
            * (self.cd0l + (self.cd0l * self.cd0l + 12.0 * self.cd0 / induced).sqrt());
        (2.0 * self.weight / self.wing_area / (self.air_density * cl)).sqrt()
    }
}

/// `x = m 2^e` with `m` in [1, 2) (exactly: a power of two scales without rounding).
fn mantissa(x: f64) -> (f64, i32) {
    if x == 0.0 || !x.is_finite() {
        return (x, 0);
    }
    let e = (x.abs().log2().floor() as i32).clamp(-1074, 1023);
    (times_power_of_two(x, -e), e)
}

/// `x 2^e` in two steps, so that neither power of two leaves the float range.
fn times_power_of_two(x: f64, e: i32) -> f64 {
    let half = e / 2;
    x * 2f64.powi(half) * 2f64.powi(e - half)
}

/// `prod(up) / prod(down)` from the factors' mantissas and exponents: rounded as the direct
/// products are (scaling by powers of two is exact) but free of intermediate overflow and
/// underflow.
fn product(up: &[f64], down: &[f64]) -> f64 {
    let (mut m, mut e) = (1.0f64, 0i32);
    for (&x, divide) in up
        .iter()
        .map(|x| (x, false))
        .chain(down.iter().map(|x| (x, true)))
    {
        let (mx, ex) = mantissa(x);
        if divide {
            (m, e) = (m / mx, e - ex);
        } else {
            (m, e) = (m * mx, e + ex);
        }
        if m == 0.0 || !m.is_finite() {
            return m;
        }
    }
    // Beyond the float range either way, the steps below give 0 or inf as they should.
    times_power_of_two(m, e.clamp(-2200, 2200))
}

/// Time of a return flight of displacement `d` at Earth speed `speed` (leader-frame straight
/// line), for `speeds.leader() < speed`.
fn return_time(speeds: &Speeds, d: &[f64], speed: f64) -> Result<f64> {
    Ok(speeds.with_max(speed)?.move_time(d))
}

/// The Earth speed in `(V_l, V_max]` for the return flight `d` whose energy beyond holding
/// station, `(P(V) - P(V_l)) tau_V(d)`, is least, among the speeds that arrive within `idle`
/// seconds (the idle period's energy is `P(V) tau + P(V_l) (idle - tau)`). If even `V_max`
/// arrives late, `V_max`: the flight gets as far as it can. The energy need not be unimodal
/// in V, so a scan of the feasible interval comes before a golden-section refinement.
pub fn optimal_return_speed(
    aircraft: &Aircraft,
    speeds: &Speeds,
    d: &[f64],
    idle: f64,
) -> Result<f64> {
    let (vl, vm) = (speeds.leader(), speeds.max());
    if !(vl > 0.0) {
        return Err(Error::new(
            "leader_speed",
            "the power model needs a positive speed (P(V) grows without bound as V -> 0)",
        ));
    }
    if d.iter().all(|&v| v == 0.0) || return_time(speeds, d, vm)? >= idle {
        return Ok(vm);
    }
    // Slowest speed that arrives in time (the time falls as the speed grows).
    let mut lo = vl + 1e-9 * vm;
    if return_time(speeds, d, lo)? > idle {
        let mut hi = vm;
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if return_time(speeds, d, mid)? > idle {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo = hi;
    }
    let p_hold = aircraft.power(vl);
    let energy =
        |v: f64| -> Result<f64> { Ok((aircraft.power(v) - p_hold) * return_time(speeds, d, v)?) };
    const SCAN: usize = 256;
    let at = |i: usize| lo + (vm - lo) * i as f64 / SCAN as f64;
    let mut best = (0, f64::INFINITY);
    for i in 0..=SCAN {
        let e = energy(at(i))?;
        if e < best.1 {
            best = (i, e);
        }
    }
    let (mut a, mut b) = (at(best.0.saturating_sub(1)), at((best.0 + 1).min(SCAN)));
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - phi * (b - a), a + phi * (b - a));
    let (mut e1, mut e2) = (energy(x1)?, energy(x2)?);
    for _ in 0..80 {
        if e1 <= e2 {
            (b, x2, e2) = (x2, x1, e1);
            x1 = b - phi * (b - a);
            e1 = energy(x1)?;
        } else {
            (a, x1, e1) = (x1, x2, e2);
            x2 = a + phi * (b - a);
            e2 = energy(x2)?;
        }
    }
    let refined = if e1 <= e2 { (x1, e1) } else { (x2, e2) };
    Ok(if refined.1 <= best.1 {
        refined.0
    } else {
        at(best.0)
    })
}

/// [`optimal_return_speed`] for each row of `displacements` (`n x d`, row-major); `idle` is
/// the idle time (>= 0; infinite for no limit).
pub fn optimal_return_speeds(
    aircraft: &Aircraft,
    speeds: &Speeds,
    displacements: &[f64],
    d: usize,
    idle: f64,
) -> Result<Vec<f64>> {
    if !(idle >= 0.0) {
        return Err(Error::new(
            "idle_time",
            format!("must be >= 0 (inf: no limit), got {idle}"),
        ));
    }
    displacements
        .chunks(d.max(1))
        .map(|row| optimal_return_speed(aircraft, speeds, row, idle))
        .collect()
}
