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
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::sync::RwLock;

/// Words slower than the best by more than this share are not kept at an anchor.
const LEAD_SHARE: f64 = 0.15;
/// The most words an anchor keeps.
const MAX_LEADS: usize = 8;
/// A switch re-solves an anchor's words within this share of the anchor's distance plus a
/// turning radius.
pub const REACH: f64 = 0.02;
/// The reach of a map that only screens (ranks starting points of a search).
pub const SCREEN_REACH: f64 = 0.1;
/// Anchors kept before the map starts again (memory stays bounded in long searches: an
/// anchor holds at most `MAX_LEADS` words, about half a kilobyte).
const MAX_ANCHORS: usize = 1 << 16;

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
    /// A full loop (matched), turning `s1`, to heading `2 pi k`.
    Loop {
        s1: i8,
        k: f64,
    },
    /// Four pieces at the change time (matched), pattern `word`, from the first two pieces'
    /// durations `x`.
    Pinned {
        word: u8,
        k: f64,
        x: [f64; 2],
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
        (Lead::Loop { s1, k: k1 }, Lead::Loop { s1: s2, k: k2 }) => s1 == s2 && k1 == k2,
        (
            Lead::Pinned {
                word: w1, k: k1, ..
            },
            Lead::Pinned {
                word: w2, k: k2, ..
            },
        ) => w1 == w2 && k1 == k2,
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
                Lead::Straight { free } => pick(free).straight().map(|s| (s.time, 0)),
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
                Lead::Loop { s1, k } => matched
                    .full_loop(s1, k)
                    .map(|(t, _, _)| (t, super::aircraft::loop_code(s1))),
                Lead::Pinned { word, k, x } => matched
                    .solve_pinned(word, k, x)
                    .map(|f| (f.time, super::pinned::pinned_code(word))),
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

/// Disks in the plane, found by the square cells of side `cell` they overlap: a point's
/// cell lists every disk that may hold it.
struct Grid {
    cell: f64,
    cells: HashMap<(i64, i64), Vec<usize>>,
    /// Disks wider than `WIDE` cells, listed for every point (switches far out).
    wide: Vec<usize>,
}

/// Cells a disk may span per axis before it is listed for every point instead.
const WIDE: i64 = 8;

impl Grid {
    fn new(cell: f64) -> Self {
        Grid {
            cell,
            cells: HashMap::new(),
            wide: Vec::new(),
        }
    }

    fn key(&self, x: f64) -> i64 {
        // Saturating: far-out points share the outermost cells (then only more candidates).
        (x / self.cell).floor() as i64
    }

    /// Disk `id` about `p` of `radius` joins every cell its bounding box meets.
    fn insert(&mut self, p: [f64; 2], radius: f64, id: usize) {
        let (x0, x1) = (self.key(p[0] - radius), self.key(p[0] + radius));
        let (y0, y1) = (self.key(p[1] - radius), self.key(p[1] + radius));
        if x1.saturating_sub(x0) > WIDE || y1.saturating_sub(y0) > WIDE {
            self.wide.push(id);
            return;
        }
        for i in x0..=x1 {
            for j in y0..=y1 {
                self.cells.entry((i, j)).or_default().push(id);
            }
        }
    }

    /// The disks that may hold `p`, in the order they joined within its cell, then the wide.
    fn near(&self, p: [f64; 2]) -> impl Iterator<Item = usize> + '_ {
        let cell = self
            .cells
            .get(&(self.key(p[0]), self.key(p[1])))
            .map_or(&[][..], |v| v.as_slice());
        cell.iter().chain(&self.wide).copied()
    }

    fn clear(&mut self) {
        self.cells.clear();
        self.wide.clear();
    }
}

/// The anchors, and the grid that finds those within `INDEX_REACH` of a switch.
struct Anchors {
    list: Vec<Anchor>,
    grid: Grid,
}

/// The largest reach the anchors' grid answers (a wider query looks at every anchor).
fn index_reach(reach: f64) -> f64 {
    reach.max(SCREEN_REACH)
}

struct Anchor {
    d: [f64; 2],
    /// The anchor's distance plus a turning radius: its reach in units of a map's share.
    size: f64,
    leads: Vec<Lead>,
}

/// Plan times of many nearby switches from one start state, for optimizers: each time is a
/// flyable plan's (never below the least time), and the full planner's wherever a switch
/// is its own anchor. Shared by threads: a full search runs outside the lock.
pub struct PlanMap {
    aircraft: Aircraft,
    start: StartState,
    anchors: RwLock<Anchors>,
    reach: f64,
    /// Full searches and re-solved switches so far (for benches and tests).
    searches: AtomicUsize,
    resolved: AtomicUsize,
}

impl PlanMap {
    pub fn new(aircraft: Aircraft, start: StartState) -> Self {
        Self::with_reach(aircraft, start, REACH)
    }

    /// A map whose anchors reach `reach` of their distance plus a turning radius (default
    /// 0.02): a coarser map for screening.
    pub fn with_reach(aircraft: Aircraft, start: StartState, reach: f64) -> Self {
        // Cells as wide as the smallest anchor's widest reach: a few cells per anchor.
        let cell = 2.0 * index_reach(reach) * aircraft.max / aircraft.omega;
        PlanMap {
            aircraft,
            start,
            reach,
            anchors: RwLock::new(Anchors {
                list: Vec::new(),
                grid: Grid::new(cell),
            }),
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
        self.time_word(d, self.reach).0
    }

    /// [`PlanMap::time`] with anchors reaching `reach` (a share, as [`PlanMap::with_reach`]),
    /// and the plan's word code.
    pub fn time_word(&self, d: &[f64], reach: f64) -> (f64, u8) {
        match self.lookup(d, reach) {
            Ok(found) => found,
            Err(flat) => {
                let (found, anchor) = self.search(flat);
                if let Some(a) = anchor {
                    self.insert(a);
                }
                found
            }
        }
    }

    /// Plan times of the displacements `d` (N, `dim`), in parallel, the same answers
    /// whatever the threads' timing. In rounds: every switch left looks up the anchors the
    /// map has; of those that miss, the first in order that no earlier pick reaches are
    /// searched, and their anchors join in the switches' order.
    pub fn times(
        &self,
        d: &[f64],
        dim: usize,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Option<Vec<f64>> {
        use rayon::prelude::*;
        let n = d.len() / dim.max(1);
        let mut out = vec![f64::NAN; n];
        let mut left: Vec<usize> = (0..n).collect();
        while !left.is_empty() {
            let looked: Vec<(usize, std::result::Result<f64, [f64; 2]>)> = left
                .par_iter()
                .map(|&i| {
                    (!stop()).then(|| {
                        (
                            i,
                            self.lookup(&d[i * dim..(i + 1) * dim], self.reach)
                                .map(|f| f.0),
                        )
                    })
                })
                .collect::<Option<_>>()?;
            let mut picks: Vec<(usize, [f64; 2])> = Vec::new();
            let mut picked = Grid::new(self.anchors_cell());
            left.clear();
            let radius = self.aircraft.max / self.aircraft.omega;
            for (i, r) in looked {
                match r {
                    Ok(t) => out[i] = t,
                    Err(flat) => {
                        let reached = picked.near(flat).any(|k| {
                            let p = picks[k].1;
                            let size = p[0].hypot(p[1]) + radius;
                            (p[0] - flat[0]).hypot(p[1] - flat[1]) <= self.reach * size
                        });
                        if reached {
                            left.push(i);
                        } else {
                            let size = flat[0].hypot(flat[1]) + radius;
                            picked.insert(flat, self.reach * size, picks.len());
                            picks.push((i, flat));
                        }
                    }
                }
            }
            let searched: Vec<(usize, f64, Option<Anchor>)> = picks
                .into_par_iter()
                .map(|(i, flat)| {
                    (!stop()).then(|| {
                        let ((t, _), a) = self.search(flat);
                        (i, t, a)
                    })
                })
                .collect::<Option<_>>()?;
            for (i, t, a) in searched {
                out[i] = t;
                if let Some(a) = a {
                    self.insert(a);
                }
            }
        }
        Some(out)
    }

    /// The time and word from the anchors in reach (or the full planner, for climbs and
    /// edge cases), or the horizontal displacement to search.
    fn lookup(&self, d: &[f64], reach: f64) -> std::result::Result<(f64, u8), [f64; 2]> {
        let ac = &self.aircraft;
        let climbs = d.len() == 3 && d[2] != 0.0 && ac.climb.is_some();
        let flat = [d[0], d[1]];
        if climbs || !d.iter().all(|v| v.is_finite()) || flat[0].hypot(flat[1]) <= ARRIVED {
            // Climbs that may outlast the switch, and the edge cases: the full planner.
            self.searches.fetch_add(1, Relaxed);
            return Ok(ac
                .plan_from(d, &self.start)
                .map_or((f64::INFINITY, 0), |p| (p.time, p.word)));
        }
        // The words of every anchor in reach, the nearest anchor's first.
        let leads = {
            let anchors = self.anchors.read().unwrap_or_else(|e| e.into_inner());
            let within = |a: &'_ Anchor| {
                let gap = (a.d[0] - flat[0]).hypot(a.d[1] - flat[1]);
                (gap <= reach * a.size).then_some(gap)
            };
            let mut near: Vec<(f64, &Anchor)> = if reach <= index_reach(self.reach) {
                let list = &anchors.list;
                anchors
                    .grid
                    .near(flat)
                    .filter_map(|k| within(&list[k]).map(|g| (g, &list[k])))
                    .collect()
            } else {
                anchors
                    .list
                    .iter()
                    .filter_map(|a| within(a).map(|g| (g, a)))
                    .collect()
            };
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
                return Ok(found);
            }
        }
        Err(flat)
    }

    /// The full planner's time and word for `flat`, and the anchor it makes.
    fn search(&self, flat: [f64; 2]) -> ((f64, u8), Option<Anchor>) {
        let ac = &self.aircraft;
        self.searches.fetch_add(1, Relaxed);
        let Ok(h) = ac.horizontal_plan(flat, &self.start) else {
            return ((f64::INFINITY, 0), None);
        };
        let anchor = Anchor {
            d: flat,
            size: flat[0].hypot(flat[1]) + ac.max / ac.omega,
            leads: h.leads,
        };
        ((h.time, h.code), Some(anchor))
    }

    fn insert(&self, anchor: Anchor) {
        let mut anchors = self.anchors.write().unwrap_or_else(|e| e.into_inner());
        if anchors.list.len() >= MAX_ANCHORS {
            anchors.list.clear();
            anchors.grid.clear();
        }
        let id = anchors.list.len();
        let radius = index_reach(self.reach) * anchor.size;
        anchors.grid.insert(anchor.d, radius, id);
        anchors.list.push(anchor);
    }

    fn anchors_cell(&self) -> f64 {
        self.anchors
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .grid
            .cell
    }
}
