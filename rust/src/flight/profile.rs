//! Least-time speed profiles along a straight line (docs/model.md, "The aircraft model"):
//! the relative speed `w = V - V_l` goes from `w0` to `w1` at a rate of at most `a`, stays in
//! `[lo, hi]`, and its integral (the leader-frame shift) must be `shift`. This is the
//! time-optimal double integrator with a bounded velocity: the optimum ramps at full rate to a
//! peak (or a dip), holds there only where the peak would leave the envelope, and ramps to
//! `w1`.

/// A speed profile in three pieces: ramp from `w0` to `peak` (`t1` s), hold `peak` (`hold` s),
/// ramp to `w1` (`t2` s). With no acceleration limit the ramps take no time (speed jumps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    pub t1: f64,
    pub peak: f64,
    pub hold: f64,
    pub t2: f64,
}

impl Profile {
    pub fn duration(&self) -> f64 {
        self.t1 + self.hold + self.t2
    }
}

/// The least-time profile, or None when no profile in the envelope reaches `shift` (for
/// example a shift behind when `lo >= 0`). `accel` None: speed changes at once.
pub fn least_time(
    w0: f64,
    w1: f64,
    shift: f64,
    lo: f64,
    hi: f64,
    accel: Option<f64>,
) -> Option<Profile> {
    let Some(a) = accel else {
        // Jump to the extreme that moves toward the shift, hold, jump to w1.
        return if shift == 0.0 {
            Some(Profile {
                t1: 0.0,
                peak: w1,
                hold: 0.0,
                t2: 0.0,
            })
        } else {
            let peak = if shift > 0.0 { hi } else { lo };
            let hold = shift / peak;
            (peak != 0.0 && hold >= 0.0 && hold.is_finite()).then_some(Profile {
                t1: 0.0,
                peak,
                hold,
                t2: 0.0,
            })
        };
    };
    let base = 0.5 * (w0 * w0 + w1 * w1);
    let mut best: Option<Profile> = None;
    let mut offer = |p: Profile| {
        if p.t1 >= 0.0 && p.t2 >= 0.0 && p.hold >= 0.0 && p.duration().is_finite() {
            let better = best.is_none_or(|b| p.duration() < b.duration());
            if better {
                best = Some(p);
            }
        }
    };
    // A bump: ramp up to `peak >= max(w0, w1)`, shift (2 peak^2 - w0^2 - w1^2) / 2a.
    let top = w0.max(w1);
    let s = a * shift + base;
    if s >= 0.0 {
        for peak in [s.sqrt(), -s.sqrt()] {
            if peak >= top && peak <= hi {
                offer(Profile {
                    t1: (peak - w0) / a,
                    peak,
                    hold: 0.0,
                    t2: (peak - w1) / a,
                });
            }
        }
    }
    if hi > 0.0 && hi >= top {
        let hold = (shift - (hi * hi - base) / a) / hi;
        offer(Profile {
            t1: (hi - w0) / a,
            peak: hi,
            hold,
            t2: (hi - w1) / a,
        });
    }
    // A dip: ramp down to `peak <= min(w0, w1)`, shift (w0^2 + w1^2 - 2 peak^2) / 2a.
    let bottom = w0.min(w1);
    let s = base - a * shift;
    if s >= 0.0 {
        for peak in [-s.sqrt(), s.sqrt()] {
            if peak <= bottom && peak >= lo {
                offer(Profile {
                    t1: (w0 - peak) / a,
                    peak,
                    hold: 0.0,
                    t2: (w1 - peak) / a,
                });
            }
        }
    }
    if lo < 0.0 && lo <= bottom {
        let hold = (shift - (base - lo * lo) / a) / lo;
        offer(Profile {
            t1: (w0 - lo) / a,
            peak: lo,
            hold,
            t2: (w1 - lo) / a,
        });
    }
    best
}

/// Free end speed along a straight: the least time for a leader-frame shift from relative
/// speed `w0`, ramping at full rate toward the extreme and holding there.
pub fn free_end(w0: f64, shift: f64, lo: f64, hi: f64, accel: Option<f64>) -> Option<Profile> {
    if shift == 0.0 {
        return Some(Profile {
            t1: 0.0,
            peak: w0,
            hold: 0.0,
            t2: 0.0,
        });
    }
    let (edge, dir) = if shift > 0.0 { (hi, 1.0) } else { (lo, -1.0) };
    let Some(a) = accel else {
        let hold = shift / edge;
        return (edge != 0.0 && hold >= 0.0).then_some(Profile {
            t1: 0.0,
            peak: edge,
            hold,
            t2: 0.0,
        });
    };
    // w(t) = w0 + dir a t: shift w0 t + dir a t^2 / 2.
    let disc = w0 * w0 + 2.0 * a * shift * dir;
    if disc >= 0.0 {
        let t = (-dir * w0 + disc.sqrt()) / a;
        let peak = w0 + dir * a * t;
        if t >= 0.0 && (peak - edge) * dir <= 0.0 {
            return Some(Profile {
                t1: t,
                peak,
                hold: 0.0,
                t2: 0.0,
            });
        }
    }
    let t1 = (edge - w0) * dir / a;
    let hold = (shift - (edge * edge - w0 * w0) * dir / (2.0 * a)) / edge;
    (t1 >= 0.0 && edge != 0.0 && hold >= 0.0).then_some(Profile {
        t1,
        peak: edge,
        hold,
        t2: 0.0,
    })
}

/// Without an acceleration limit: `len` metres in `dur` seconds at the one speed `len / dur`
/// (jumped to and held), when it is in `[lo, hi]`.
fn steady(len: f64, dur: f64, lo: f64, hi: f64) -> Option<Profile> {
    let peak = len / dur;
    (peak >= lo && peak <= hi).then_some(Profile {
        t1: 0.0,
        peak,
        hold: dur,
        t2: 0.0,
    })
}

/// A straight of `len` metres flown in exactly `dur` seconds from Earth speed `v`: ramp at
/// full rate to a speed in `[lo, hi]` and hold it (any end speed). None when out of reach.
pub fn exact_length(
    v: f64,
    len: f64,
    dur: f64,
    lo: f64,
    hi: f64,
    accel: Option<f64>,
) -> Option<Profile> {
    if dur == 0.0 {
        return (len == 0.0).then_some(Profile {
            t1: 0.0,
            peak: v,
            hold: 0.0,
            t2: 0.0,
        });
    }
    let excess = len - v * dur;
    let Some(a) = accel else {
        return steady(len, dur, lo, hi);
    };
    // Ramp for t1, hold the rest: excess = dir a t1 (dur - t1/2).
    let dir = if excess >= 0.0 { 1.0 } else { -1.0 };
    let disc = dur * dur - 2.0 * excess.abs() / a;
    if disc < 0.0 {
        return None;
    }
    let t1 = dur - disc.sqrt();
    let peak = v + dir * a * t1;
    (peak >= lo && peak <= hi).then_some(Profile {
        t1,
        peak,
        hold: dur - t1,
        t2: 0.0,
    })
}

/// The shortest and the longest straight flown in `dur` seconds from Earth speed `v` back to
/// `v`, the speed in `[lo, hi]`: a dip or a bump at full rate.
pub fn round_trip_reach(v: f64, dur: f64, lo: f64, hi: f64, accel: Option<f64>) -> (f64, f64) {
    match accel {
        None => (lo * dur, hi * dur),
        Some(a) => {
            let area = |room: f64| {
                let delta = room.min(0.5 * a * dur).max(0.0);
                delta * (dur - delta / a)
            };
            (v * dur - area(v - lo), v * dur + area(hi - v))
        }
    }
}

/// A straight of `len` metres flown in exactly `dur` seconds from Earth speed `v` back to
/// `v`: a bump (or dip) at full rate to a speed in `[lo, hi]`, held, and back. None when out
/// of reach.
pub fn round_trip(
    v: f64,
    len: f64,
    dur: f64,
    lo: f64,
    hi: f64,
    accel: Option<f64>,
) -> Option<Profile> {
    if dur == 0.0 {
        return (len == 0.0).then_some(still(v));
    }
    let Some(a) = accel else {
        return steady(len, dur, lo, hi);
    };
    // The area between the profile and v: delta (dur - delta / a) = |len - v dur|.
    let excess = len - v * dur;
    let disc = a * a * dur * dur - 4.0 * a * excess.abs();
    if disc < 0.0 {
        return None;
    }
    let delta = 0.5 * (a * dur - disc.sqrt());
    let peak = v + delta.copysign(excess);
    let ramp = delta / a;
    (peak >= lo && peak <= hi).then_some(Profile {
        t1: ramp,
        peak,
        hold: (dur - 2.0 * ramp).max(0.0),
        t2: ramp,
    })
}

/// No profile: staying at relative speed `w`.
pub fn still(w: f64) -> Profile {
    Profile {
        t1: 0.0,
        peak: w,
        hold: 0.0,
        t2: 0.0,
    }
}

#[cfg(test)]
mod tests {
    /// The shift of a profile: `int w dt` (ramps are linear in time).
    fn shift_of(w0: f64, w1: f64, p: &Profile) -> f64 {
        0.5 * (w0 + p.peak) * p.t1 + p.peak * p.hold + 0.5 * (p.peak + w1) * p.t2
    }

    use super::*;

    #[test]
    fn bang_bang_ahead_is_two_sqrt_d_over_a() {
        let p = least_time(0.0, 0.0, 8.0, -3.0, 10.0, Some(2.0)).unwrap();
        assert!((p.duration() - 2.0 * (8.0f64 / 2.0).sqrt()).abs() < 1e-12);
        assert!((shift_of(0.0, 0.0, &p) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn saturated_dip_holds_at_the_floor() {
        // 40 m behind at 2 m/s^2 with the speed at most 3 m/s below the leader's.
        let p = least_time(0.0, 0.0, -40.0, -3.0, 10.0, Some(2.0)).unwrap();
        assert_eq!(p.peak, -3.0);
        assert!((shift_of(0.0, 0.0, &p) + 40.0).abs() < 1e-12);
        // ramps of 1.5 s each cover 4.5 m, the rest at 3 m/s
        assert!((p.duration() - (3.0 + 35.5 / 3.0)).abs() < 1e-12);
    }

    #[test]
    fn no_shift_behind_without_room_below() {
        assert!(least_time(0.0, 0.0, -1.0, 0.0, 10.0, Some(2.0)).is_none());
        assert!(least_time(0.0, 0.0, -1.0, 0.0, 10.0, None).is_none());
    }
}
