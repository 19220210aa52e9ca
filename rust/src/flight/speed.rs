//! Speed profiles of the aircraft model's plans (docs/model.md, "The aircraft model",
//! "Least-time plans"): the speed is bang-bang, ramping at the full rate up (`up`) or down
//! (`down`) and holding only at `max_speed` or `min_speed`. A profile is a function of time
//! alone, so a plan's turns and its speed changes overlap freely.

/// The speed envelope: `[min, max]` and the rates of speeding up and slowing down (None: the
/// speed changes at once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    pub min: f64,
    pub max: f64,
    pub up: Option<f64>,
    pub down: Option<f64>,
}

/// A speed profile: a jump at the start (only without a rate limit), four pieces of
/// constant rate (m/s^2) with their durations, and a jump at the end.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Profile {
    pub start_jump: f64,
    pub rate: [f64; 4],
    pub dur: [f64; 4],
    pub end_jump: f64,
}

impl Profile {
    /// Holding `v` for `t`.
    pub fn hold(t: f64) -> Profile {
        Profile {
            dur: [t, 0.0, 0.0, 0.0],
            ..Profile::default()
        }
    }

    pub fn duration(&self) -> f64 {
        self.dur.iter().sum()
    }

    /// The distance flown from speed `v0` (m).
    pub fn distance(&self, v0: f64) -> f64 {
        let mut v = v0 + self.start_jump;
        let mut s = 0.0;
        for (&a, &t) in self.rate.iter().zip(&self.dur) {
            s += v * t + 0.5 * a * t * t;
            v += a * t;
        }
        s
    }

    /// The speed at the end, after the end jump.
    pub fn end_speed(&self, v0: f64) -> f64 {
        v0 + self.start_jump
            + self
                .rate
                .iter()
                .zip(&self.dur)
                .map(|(a, t)| a * t)
                .sum::<f64>()
            + self.end_jump
    }
}

/// Which way a two-phase profile goes first: up to a peak (and perhaps a hold at
/// `max_speed`) then down, or down to a dip then up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bang {
    Rise,
    Fall,
}

impl Rates {
    /// The two-phase profile from `v0` to `v1` that lasts `t` (Rise: ramp up, hold at
    /// `max` if the peak would pass it, ramp down; Fall the mirror image). None where `t` is
    /// too short to change from `v0` to `v1` this way.
    pub fn two_phase(&self, v0: f64, v1: f64, t: f64, bang: Bang) -> Option<Profile> {
        if !(t >= 0.0) {
            return None;
        }
        let (Some(up), Some(down)) = (self.up, self.down) else {
            let v = if bang == Bang::Rise {
                self.max
            } else {
                self.min
            };
            return Some(Profile {
                start_jump: v - v0,
                rate: [0.0; 4],
                dur: [t, 0.0, 0.0, 0.0],
                end_jump: v1 - v,
            });
        };
        let (iu, id) = (1.0 / up, 1.0 / down);
        match bang {
            Bang::Rise => {
                let peak = (t + v0 * iu + v1 * id) / (iu + id);
                let tol = 1e-12 * (1.0 + self.max);
                if peak < v0.max(v1) - tol {
                    return None;
                }
                let peak = peak.max(v0.max(v1));
                if peak <= self.max {
                    let t1 = ((peak - v0) * iu).max(0.0);
                    Some(Profile {
                        rate: [up, 0.0, -down, 0.0],
                        dur: [t1, 0.0, (t - t1).max(0.0), 0.0],
                        ..Profile::default()
                    })
                } else {
                    let (t1, t3) = ((self.max - v0) * iu, (self.max - v1) * id);
                    Some(Profile {
                        rate: [up, 0.0, -down, 0.0],
                        dur: [t1, (t - t1 - t3).max(0.0), t3, 0.0],
                        ..Profile::default()
                    })
                }
            }
            Bang::Fall => {
                let dip = (v0 * id + v1 * iu - t) / (iu + id);
                let tol = 1e-12 * (1.0 + self.max);
                if dip > v0.min(v1) + tol {
                    return None;
                }
                let dip = dip.min(v0.min(v1));
                if dip >= self.min {
                    let t1 = ((v0 - dip) * id).max(0.0);
                    Some(Profile {
                        rate: [-down, 0.0, up, 0.0],
                        dur: [t1, 0.0, (t - t1).max(0.0), 0.0],
                        ..Profile::default()
                    })
                } else {
                    let (t1, t3) = ((v0 - self.min) * id, (v1 - self.min) * iu);
                    Some(Profile {
                        rate: [-down, 0.0, up, 0.0],
                        dur: [t1, (t - t1 - t3).max(0.0), t3, 0.0],
                        ..Profile::default()
                    })
                }
            }
        }
    }

    /// The three-phase profile from `v0` to `v1` lasting `t` whose first phase (`bang`'s way)
    /// lasts `tau`, then the other way, then `bang`'s way again to `v1`; within the envelope
    /// without holds (None otherwise).
    pub fn three_phase(&self, v0: f64, v1: f64, t: f64, tau: f64, bang: Bang) -> Option<Profile> {
        let (Some(up), Some(down)) = (self.up, self.down) else {
            return None;
        };
        let (b, a_b, a_o) = match bang {
            Bang::Rise => (1.0, up, down),
            Bang::Fall => (-1.0, down, up),
        };
        if !(tau >= 0.0 && t >= tau) {
            return None;
        }
        let p1 = v0 + b * a_b * tau;
        // p2 from tau + b (p1 - p2) / a_o + b (v1 - p2) / a_b = t.
        let p2 = (b * (p1 / a_o + v1 / a_b) - (t - tau)) / (b * (1.0 / a_o + 1.0 / a_b));
        let inside = |v: f64| v >= self.min - 1e-12 * self.max && v <= self.max * (1.0 + 1e-12);
        if !inside(p1) {
            return None;
        }
        // The middle phase stops at the bound it reaches and holds there (slow down to turn
        // tighter, speed up to max_speed, hold, slow down to the slot speed).
        let bound = if b > 0.0 { self.min } else { self.max };
        if !inside(p2) && (p2 - bound) * b < 0.0 {
            let (t2, t4) = (b * (p1 - bound) / a_o, b * (v1 - bound) / a_b);
            let hold = t - tau - t2 - t4;
            return (t2 >= 0.0 && t4 >= 0.0 && hold >= 0.0).then_some(Profile {
                rate: [b * a_b, -b * a_o, 0.0, b * a_b],
                dur: [tau, t2, hold, t4],
                ..Profile::default()
            });
        }
        let (t2, t3) = (b * (p1 - p2) / a_o, b * (v1 - p2) / a_b);
        (t2 >= 0.0 && t3 >= 0.0 && inside(p2)).then_some(Profile {
            rate: [b * a_b, -b * a_o, b * a_b, 0.0],
            dur: [tau, t2, t3, 0.0],
            ..Profile::default()
        })
    }

    /// The one-phase profile of free end speed: from `v0` at full rate to `max` (Rise) or
    /// `min` (Fall) and held there, for `t`.
    /// The opposite of `bang` for `tau`, then `bang` to its bound and hold there, lasting `t`
    /// (a free end speed: slowing down to turn tighter, then speeding up). None without
    /// rate limits or where the dip leaves the envelope.
    pub fn dip_to_bound(&self, v0: f64, t: f64, tau: f64, bang: Bang) -> Option<Profile> {
        let (Some(up), Some(down)) = (self.up, self.down) else {
            return None;
        };
        if !(tau >= 0.0 && t >= tau) {
            return None;
        }
        let (dip, ramp_rate, target) = match bang {
            Bang::Rise => (-down, up, self.max),
            Bang::Fall => (up, -down, self.min),
        };
        let low = v0 + dip * tau;
        if !(low >= self.min - 1e-12 * self.max && low <= self.max * (1.0 + 1e-12)) {
            return None;
        }
        let ramp = ((target - low) / ramp_rate).max(0.0).min(t - tau);
        Some(Profile {
            rate: [dip, ramp_rate, 0.0, 0.0],
            dur: [tau, ramp, t - tau - ramp, 0.0],
            ..Profile::default()
        })
    }

    pub fn to_bound(&self, v0: f64, t: f64, bang: Bang) -> Profile {
        let target = if bang == Bang::Rise {
            self.max
        } else {
            self.min
        };
        let rate = match bang {
            Bang::Rise => self.up,
            Bang::Fall => self.down.map(|d| -d),
        };
        match rate {
            None => Profile {
                start_jump: target - v0,
                dur: [t, 0.0, 0.0, 0.0],
                ..Profile::default()
            },
            Some(a) => {
                let ramp = ((target - v0) / a).max(0.0).min(t);
                Profile {
                    rate: [a, 0.0, 0.0, 0.0],
                    dur: [ramp, t - ramp, 0.0, 0.0],
                    ..Profile::default()
                }
            }
        }
    }

    /// The least time to change the speed from `v0` to `v1`.
    pub fn change_time(&self, v0: f64, v1: f64) -> f64 {
        let rate = if v1 >= v0 { self.up } else { self.down };
        rate.map_or(0.0, |a| (v1 - v0).abs() / a)
    }

    /// The least-time straight profile from `v0` to `v1` whose leader-frame shift (the
    /// distance less `leader * t`) is `shift`: the earliest of the Rise and Fall families,
    /// each in closed form (the shift is quadratic in the peak or dip, then linear in the
    /// hold). None where the envelope cannot (a shift behind with `min >= leader`, say).
    pub fn straight(&self, v0: f64, v1: f64, shift: f64, leader: f64) -> Option<Profile> {
        let mut best: Option<Profile> = None;
        for bang in [Bang::Rise, Bang::Fall] {
            let Some(t) = self.straight_time(v0, v1, shift, leader, bang) else {
                continue;
            };
            if best.is_none_or(|b| t < b.duration()) {
                best = self.two_phase(v0, v1, t, bang);
            }
        }
        best
    }

    /// The least duration of a `bang` profile from `v0` to `v1` with leader-frame shift
    /// `shift`.
    fn straight_time(&self, v0: f64, v1: f64, shift: f64, leader: f64, bang: Bang) -> Option<f64> {
        let sign = if bang == Bang::Rise { 1.0 } else { -1.0 };
        let bound = if bang == Bang::Rise {
            self.max
        } else {
            self.min
        };
        let (Some(up), Some(down)) = (self.up, self.down) else {
            // At the bound throughout, jumps at both ends.
            let t = shift / (bound - leader);
            return (t >= 0.0 && t.is_finite()).then_some(t);
        };
        // Rise ramps up at `up` first and down at `down` last; Fall the other way round.
        let (i0, i1) = if bang == Bang::Rise {
            (1.0 / up, 1.0 / down)
        } else {
            (1.0 / down, 1.0 / up)
        };
        let a = 0.5 * (i0 + i1);
        // With peak (dip) p: t = sign ((p - v0) i0 + (p - v1) i1), and the shift is
        // sign (a p^2 - 2 a L p) + c.
        let c = -sign * (0.5 * (v0 * v0 * i0 + v1 * v1 * i1) - leader * (v0 * i0 + v1 * i1));
        let time = |p: f64| sign * ((p - v0) * i0 + (p - v1) * i1);
        let shift_at = |p: f64| sign * (a * p * p - 2.0 * a * leader * p) + c;
        let start = if bang == Bang::Rise {
            v0.max(v1)
        } else {
            v0.min(v1)
        };
        // Roots of a p^2 - 2 a L p + sign (c - shift) = 0, nearest the start first.
        let disc = leader * leader - sign * (c - shift) / a;
        let mut best = None;
        if disc >= 0.0 {
            let r = disc.sqrt();
            for p in [leader - sign * r, leader + sign * r] {
                let inside =
                    sign * (p - start) >= -1e-12 * (1.0 + start.abs()) && sign * (bound - p) >= 0.0;
                if inside {
                    best = Some(time(if sign * (p - start) < 0.0 { start } else { p }));
                    break;
                }
            }
        }
        if best.is_none() && bound != leader {
            let hold = (shift - shift_at(bound)) / (bound - leader);
            if hold >= 0.0 && sign * (bound - start) >= 0.0 {
                best = Some(time(bound) + hold);
            }
        }
        best.filter(|t| t.is_finite() && *t >= 0.0)
    }

    /// The least time of a `to_bound` profile from `v0` whose leader-frame shift is `shift`
    /// (free end speed, straight ahead or behind).
    pub fn reach_time(&self, v0: f64, shift: f64, leader: f64, bang: Bang) -> Option<f64> {
        let bound = if bang == Bang::Rise {
            self.max
        } else {
            self.min
        };
        let rate = match bang {
            Bang::Rise => self.up,
            Bang::Fall => self.down.map(|d| -d),
        };
        let ramp = rate.map_or(0.0, |a| ((bound - v0) / a).max(0.0));
        let w0 = v0 - leader;
        // During the ramp the shift is w0 t + a t^2 / 2.
        if let Some(a) = rate {
            let at_ramp = w0 * ramp + 0.5 * a * ramp * ramp;
            let reached = if bang == Bang::Rise {
                shift <= at_ramp
            } else {
                shift >= at_ramp
            };
            if ramp > 0.0 && reached {
                let disc = w0 * w0 + 2.0 * a * shift;
                if disc >= 0.0 {
                    let r = disc.sqrt();
                    let mut best: Option<f64> = None;
                    for t in [(-w0 + r) / a, (-w0 - r) / a] {
                        if t >= 0.0 && t <= ramp * (1.0 + 1e-12) && best.is_none_or(|b| t < b) {
                            best = Some(t);
                        }
                    }
                    if best.is_some() {
                        return best;
                    }
                }
            }
            let wb = bound - leader;
            let hold = (shift - at_ramp) / wb;
            return (hold >= 0.0 && hold.is_finite()).then_some(ramp + hold);
        }
        let t = shift / (bound - leader);
        (t >= 0.0 && t.is_finite()).then_some(t)
    }
}
