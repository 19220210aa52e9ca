//! First guesses for the extremals' Newton solves (docs/model.md, "Least-time plans"): the
//! speed reversals placed at shares of the time, and seeds from a solved chosen-profile word.

use super::*;

impl Problem {
    /// First guesses for a word whose costate direction `phi` is free, for each time in
    /// `times`. With rate limits the costate is placed by two zeros of `lambda_V` (speed
    /// reversals) at shares of the time (`REVERSAL_PAIRS`; a free end speed has its second
    /// zero at the end): the two zeros fix `phi` up to a half turn and then `c`, in closed
    /// form. Placing the reversals, rather than `phi` and `c` themselves, starts Newton in the
    /// right count of speed switches. Without rate limits, `phi` every 30 degrees and square
    /// to the heading at the middle of each turn. The first turn takes `d1_share` of the time
    /// after the delay where it is an unknown. `one_way` (free end speed, rate limits): only
    /// the guesses whose speed changes one way throughout, `phi` along the mean heading or
    /// against it. A CSC word has `phi` on its straight: `c` places one zero
    /// (`FIRST_REVERSALS`). The `keep` guesses of least residual.
    pub fn phi_seeds(
        &self,
        word: Word,
        k: f64,
        times: &[f64],
        d1_share: f64,
        one_way: bool,
        keep: usize,
    ) -> Vec<Vec<f64>> {
        let matched = self.v1.is_some();
        let rated = self.rates.up.is_some() && self.rates.down.is_some();
        let mut found: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut guesses: Vec<(f64, f64)> = Vec::with_capacity(2 * REVERSAL_PAIRS.len());
        for &t in times {
            if !(t > self.delay) {
                continue;
            }
            let d1 = d1_share * (t - self.delay);
            let Some(turns) = self.heading_pieces(word, t, d1, k) else {
                continue;
            };
            guesses.clear();
            let prefix = |phi: f64, until: f64| prefix_cos_integral(self.psi0, &turns, phi, until);
            if let Word::Csc(..) = word {
                // `phi` is the straight's heading: one zero of lambda_V placed by `c`.
                let phi = self.psi0 + turns[1].0 * turns[1].1;
                for a in FIRST_REVERSALS {
                    guesses.push((-prefix(phi, a * t), phi));
                }
            } else if rated && one_way && !matched {
                // lambda_V vanishes at the end only: int_t^T cos(psi - phi) keeps its sign.
                let mean = prefix(0.5 * PI, t).atan2(prefix(0.0, t));
                for phi in [mean, mean + PI] {
                    guesses.push((-prefix(phi, t), phi));
                }
            } else if rated {
                let pairs: &[(f64, f64)] = if matched {
                    &REVERSAL_PAIRS
                } else {
                    &END_REVERSAL_PAIRS
                };
                for &(a, b) in pairs {
                    let (t1, t2) = (a * t, b * t);
                    let along = prefix(0.0, t2) - prefix(0.0, t1);
                    let across = prefix(0.5 * PI, t2) - prefix(0.5 * PI, t1);
                    let phi0 = along.atan2(-across);
                    for phi in [phi0, phi0 + PI] {
                        guesses.push((-prefix(phi, t1), phi));
                    }
                }
            } else {
                for i in 0..12 {
                    guesses.push((0.0, self.psi0 + i as f64 * PI / 6.0));
                }
                let mut psi = self.psi0;
                for &(rate, dur) in &turns {
                    if rate != 0.0 && dur > 0.0 {
                        let mid = psi + 0.5 * rate * dur;
                        guesses.push((0.0, mid + 0.5 * PI));
                        guesses.push((0.0, mid - 0.5 * PI));
                    }
                    psi += rate * dur;
                }
            }
            for &(c, phi) in &guesses {
                let x = pack(word, matched, rated, t, d1, c, phi);
                if let Some((r, n)) = self.extremal_residual(word, k, &x) {
                    let norm = r[..n].iter().map(|v| v * v).sum::<f64>();
                    found.push((norm, x));
                }
            }
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        found.into_iter().take(keep).map(|(_, x)| x).collect()
    }

    /// First guesses for a `Cccc` word at time `t`: its first two turns at shares of the time
    /// after the delay; the `keep` of least residual.
    pub fn monotone_seeds(&self, word: Word, k: f64, t: f64, keep: usize) -> Vec<Vec<f64>> {
        let rest = t - self.delay;
        let mut found: Vec<(f64, Vec<f64>)> = Vec::new();
        for a in [0.1, 0.25, 0.4] {
            for b in [0.1, 0.25, 0.4] {
                let x = vec![t, a * rest, b * rest];
                if let Some((r, n)) = self.extremal_residual(word, k, &x) {
                    found.push((r[..n].iter().map(|v| v * v).sum::<f64>(), x));
                }
            }
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        found.into_iter().take(keep).map(|(_, x)| x).collect()
    }
}

/// Where first guesses put two reversals of the speed, as shares of the time.
const REVERSAL_PAIRS: [(f64, f64); 8] = [
    (0.05, 0.5),
    (0.15, 0.5),
    (0.3, 0.5),
    (0.1, 0.9),
    (0.3, 0.7),
    (0.5, 0.9),
    (0.7, 0.9),
    (0.4, 0.6),
];
/// Where first guesses put the first reversal of the speed of a CSC word, as shares of the
/// time.
const FIRST_REVERSALS: [f64; 6] = [0.05, 0.15, 0.3, 0.5, 0.7, 0.9];
/// The same for a free end speed, whose costate vanishes at the end.
const END_REVERSAL_PAIRS: [(f64, f64); 6] = [
    (0.05, 1.0),
    (0.15, 1.0),
    (0.3, 1.0),
    (0.5, 1.0),
    (0.7, 1.0),
    (0.9, 1.0),
];

/// The extremals a solved word of chosen profile suggests, with their first guesses: the
/// same heading word with the costate's `c` that puts the speed's first reversal where the
/// profile has it, the neighbouring words of fewer pieces, and for a weave the two-turn
/// word's best guess at the word's time and shorter ones.
pub(in crate::flight) fn extremal_seeds(
    p: &Problem,
    s: &Solved,
    rated: bool,
) -> Vec<(Word, f64, Vec<f64>)> {
    let matched = p.v1.is_some();
    let t = s.time;
    let turns = &s.turns;
    let end_heading = p.psi0 + turns.iter().map(|(r, d)| r * d).sum::<f64>();
    let k = (end_heading / TAU).round();
    // The first reversal of the speed's direction (holds skipped).
    let mut first = 0.0;
    let mut reversal = t;
    let mut at = 0.0;
    for (&a, &dur) in s.speed.rate.iter().zip(&s.speed.dur) {
        if a != 0.0 {
            if first == 0.0 {
                first = a;
            } else if (a > 0.0) != (first > 0.0) {
                reversal = at;
                break;
            }
        }
        at += dur;
    }
    let mut out = Vec::new();
    let mut add = |w: Word, d1: f64, phi: f64| {
        let c = -cos_integral(p.psi0, turns, phi, 0.0, reversal);
        out.push((w, k, pack(w, matched, rated, t, d1, c, phi)));
    };
    let (r1, d1) = turns[1];
    let (r2, d2) = turns[2];
    let phi_straight = p.psi0 + r1 * d1;
    let side = |r: f64| if r > 0.0 { 1i8 } else { -1i8 };
    let mut weave_of = None;
    match s.shape {
        Shape::Csc(s1, s3) if matched => {
            add(Word::Csc(s1, s3), d1, phi_straight);
            if s1 != s3 {
                add(Word::Cc(s1), d1, phi_straight);
                weave_of = Some(s1);
            }
        }
        Shape::Ccc(s1) if matched => {
            let phi = phi_straight + 0.5 * r2 * d2;
            add(Word::Ccc(s1), d1, phi);
            add(Word::Cc(s1), d1, phi);
            weave_of = Some(s1);
        }
        Shape::Cs(s1) if !matched => {
            add(Word::Cs(s1), d1, phi_straight);
            add(Word::Cc(s1), d1, phi_straight);
            add(Word::C(s1), d1, phi_straight);
        }
        Shape::Sc(s1) if !matched => {
            // The straight after the delay, then the turn: its mid-heading.
            add(Word::C(s1), 0.0, p.psi0 + 0.5 * r2 * d2);
        }
        Shape::Cc(s1) if !matched => {
            // The last turn's chord: the heading in its middle.
            add(Word::Cc(s1), d1, phi_straight + 0.5 * r2 * d2);
        }
        // A matched word as the seed of free-heading extremals.
        Shape::Csc(..) | Shape::Ccc(_) if !matched && r1 != 0.0 => {
            add(Word::Cs(side(r1)), d1, phi_straight);
            add(Word::Cc(side(r1)), d1, phi_straight + 0.5 * r2 * d2);
            add(Word::C(side(r1)), d1, phi_straight);
        }
        _ => {}
    }
    // The best weave guess at the word's time and shorter ones (the words of free `phi` are
    // seeded from the bound as well: measured on 9000 random switches, solving the best
    // three instead changed two plans, by under 5 %, at 1.4x the cost).
    if let Some(s1) = weave_of {
        let times = [
            t,
            p.delay + 0.85 * (t - p.delay),
            p.delay + 0.7 * (t - p.delay),
        ];
        for x in p.phi_seeds(Word::Cc(s1), k, &times, 0.5, false, 1) {
            out.push((Word::Cc(s1), k, x));
        }
    }
    out
}
