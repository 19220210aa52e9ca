//! A map from switches to the words that solve them (docs/model.md, "Plans near a planned
//! switch"): optimizers ask for the times of many nearby switches, and the least-time word
//! changes only across the lines where two words tie. A full search at an *anchor* keeps
//! every word within `LEAD_SHARE` of its best time, with the unknowns it was solved at; a
//! switch within `REACH` of the anchor re-solves only those words by Newton's method from
//! there (one to a few solves instead of a few hundred), and takes the earliest. A word
//! slower by that share cannot overtake the best within the reach (plan times move by less
//! than a second per metre of the slot, measured), so the map gives the full planner's word
//! unless a word is born between the anchor and the switch; where no lead re-solves, the
//! switch becomes an anchor.

use super::aircraft::{Aircraft, StartState, ARRIVED};
use super::extremal::{extremal_code, Word};
use super::speed::Bang;
use super::word::{Problem, Shape, Solved};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::sync::RwLock;

/// Words slower than the best by more than this share are not kept at an anchor.
const LEAD_SHARE: f64 = 0.15;
/// The most words an anchor keeps.
const MAX_LEADS: usize = 8;
/// A switch re-solves an anchor's words within this share of the anchor's distance plus a
/// turning radius.
const REACH: f64 = 0.02;
/// Anchors kept before the map starts again (memory stays bounded in long searches).
const MAX_ANCHORS: usize = 4096;

/// A solved word to start Newton's method from: the problem (matched end speed or free),
/// the word's code (`Plan::word`) and its unknowns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Lead {
    Straight {
        free: bool,
    },
    Word {
        free: bool,
        code: u8,
        shape: Shape,
        bang: Bang,
        k: f64,
        x: [f64; 3],
        n: u8,
    },
    Extremal {
        free: bool,
        word: Word,
        k: f64,
        x: [f64; 4],
        n: u8,
    },
}

impl Lead {
    /// The lead of a chosen-profile word (a straight flight when it has no unknowns).
    pub(super) fn of_word(free: bool, code: u8, s: &Solved) -> Lead {
        if s.n == 0 {
            return Lead::Straight { free };
        }
        Lead::Word {
            free,
            code,
            shape: s.shape,
            bang: s.bang,
            k: s.k,
            x: s.x,
            n: s.n,
        }
    }

    /// The lead of an extremal.
    pub(super) fn of_extremal(free: bool, e: &super::extremal::Extremal) -> Lead {
        Lead::Extremal {
            free,
            word: e.word,
            k: e.k,
            x: e.x,
            n: e.n,
        }
    }
}

/// The words worth re-solving near a switch whose best time is `best`: those within
/// `LEAD_SHARE` of it, earliest first, without repeats.
pub(super) fn keep_leads(mut leads: Vec<(f64, Lead)>, best: f64) -> Vec<Lead> {
    leads.retain(|(t, _)| *t <= best * (1.0 + LEAD_SHARE));
    leads.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, Lead)> = Vec::with_capacity(MAX_LEADS);
    for (t, l) in leads {
        // The same word solved from two seeds: one root.
        let repeat = out
            .iter()
            .any(|(u, m)| same_word(m, &l) && (t - u).abs() <= 1e-9 * (1.0 + t));
        if !repeat && out.len() < MAX_LEADS {
            out.push((t, l));
        }
    }
    out.into_iter().map(|(_, l)| l).collect()
}

fn same_word(a: &Lead, b: &Lead) -> bool {
    match (a, b) {
        (Lead::Straight { free: f }, Lead::Straight { free: g }) => f == g,
        (
            Lead::Word {
                free: f,
                shape: s,
                bang: b1,
                k: k1,
                n: n1,
                ..
            },
            Lead::Word {
                free: g,
                shape: t,
                bang: b2,
                k: k2,
                n: n2,
                ..
            },
        ) => f == g && s == t && b1 == b2 && k1 == k2 && n1 == n2,
        (
            Lead::Extremal {
                free: f,
                word: w,
                k: k1,
                n: n1,
                ..
            },
            Lead::Extremal {
                free: g,
                word: v,
                k: k2,
                n: n2,
                ..
            },
        ) => f == g && w == v && k1 == k2 && n1 == n2,
        _ => false,
    }
}

impl Aircraft {
    /// The earliest of `leads` re-solved for displacement `d` from `start`: its time and
    /// word code; None when none of them solves.
    pub(super) fn resolve(
        &self,
        d: [f64; 2],
        start: &StartState,
        leads: &[Lead],
    ) -> Option<(f64, u8)> {
        let matched = self.problem(d, start, true);
        let free = self.problem(d, start, false);
        let pick = |f: bool| -> &Problem {
            if f {
                &free
            } else {
                &matched
            }
        };
        let mut best: Option<(f64, u8)> = None;
        for lead in leads {
            let found = match *lead {
                Lead::Straight { free } => self.straight(pick(free)).map(|s| (s.time, 0)),
                Lead::Word {
                    free,
                    code,
                    shape,
                    bang,
                    k,
                    x,
                    n,
                } => pick(free)
                    .solve(shape, bang, k, &x[..n as usize])
                    .map(|s| (s.time, code)),
                Lead::Extremal {
                    free,
                    word,
                    k,
                    x,
                    n,
                } => pick(free)
                    .solve_extremal(word, k, &x[..n as usize])
                    .map(|e| (e.time, extremal_code(word))),
            };
            if let Some((t, code)) = found {
                if best.is_none_or(|(b, c)| super::aircraft::prefer(t, code, b, c)) {
                    best = Some((t, code));
                }
            }
        }
        best
    }
}

struct Anchor {
    d: [f64; 2],
    reach: f64,
    leads: Vec<Lead>,
}

/// Plan times of many nearby switches from one start state, for optimizers: each time is a
/// flyable plan's (never below the least time), and the full planner's wherever a switch
/// is its own anchor. Shared by threads: a full search runs outside the lock.
pub struct PlanMap<'a> {
    aircraft: &'a Aircraft,
    start: StartState,
    anchors: RwLock<Vec<Anchor>>,
    /// Full searches and re-solved switches so far (for benches and tests).
    searches: AtomicUsize,
    resolved: AtomicUsize,
}

impl<'a> PlanMap<'a> {
    pub fn new(aircraft: &'a Aircraft, start: StartState) -> Self {
        PlanMap {
            aircraft,
            start,
            anchors: RwLock::new(Vec::new()),
            searches: AtomicUsize::new(0),
            resolved: AtomicUsize::new(0),
        }
    }

    /// Full searches and re-solved switches so far.
    pub fn counts(&self) -> (usize, usize) {
        (self.searches.load(Relaxed), self.resolved.load(Relaxed))
    }

    /// The plan time for the leader-frame displacement `d` (2 or 3 numbers); +inf where the
    /// switch has no plan.
    pub fn time(&self, d: &[f64]) -> f64 {
        self.time_word(d).0
    }

    /// [`PlanMap::time`] and the plan's word code.
    pub fn time_word(&self, d: &[f64]) -> (f64, u8) {
        let ac = self.aircraft;
        let climbs = d.len() == 3 && d[2] != 0.0 && ac.climb.is_some();
        let flat = [d[0], d[1]];
        if climbs || !d.iter().all(|v| v.is_finite()) || flat[0].hypot(flat[1]) <= ARRIVED {
            // Climbs that may outlast the switch, and the edge cases: the full planner.
            self.searches.fetch_add(1, Relaxed);
            return ac
                .plan_from(d, &self.start)
                .map_or((f64::INFINITY, 0), |p| (p.time, p.word));
        }
        // The words of every anchor in reach, the nearest anchor's first.
        let leads = {
            let anchors = self.anchors.read().unwrap_or_else(|e| e.into_inner());
            let mut near: Vec<(f64, &Anchor)> = anchors
                .iter()
                .filter_map(|a| {
                    let gap = (a.d[0] - flat[0]).hypot(a.d[1] - flat[1]);
                    (gap <= a.reach).then_some((gap, a))
                })
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut leads: Vec<Lead> = Vec::with_capacity(MAX_LEADS);
            for l in near.iter().flat_map(|(_, a)| a.leads.iter()) {
                if leads.len() < 2 * MAX_LEADS && !leads.iter().any(|m| same_word(m, l)) {
                    leads.push(*l);
                }
            }
            leads
        };
        if !leads.is_empty() {
            if let Some(found) = ac.resolve(flat, &self.start, &leads) {
                self.resolved.fetch_add(1, Relaxed);
                return found;
            }
        }
        self.searches.fetch_add(1, Relaxed);
        let Ok(h) = ac.horizontal_plan(flat, &self.start) else {
            return (f64::INFINITY, 0);
        };
        let radius = ac.max / ac.omega;
        let mut anchors = self.anchors.write().unwrap_or_else(|e| e.into_inner());
        if anchors.len() >= MAX_ANCHORS {
            anchors.clear();
        }
        anchors.push(Anchor {
            d: flat,
            reach: REACH * (flat[0].hypot(flat[1]) + radius),
            leads: h.leads,
        });
        (h.time, h.code)
    }
}
