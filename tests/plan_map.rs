//! The plan map (`sdfast::flight::PlanMap`): the times it gives nearby switches against the
//! full planner's, on walks like an optimizer's.

use sdfast::flight::{Aircraft, PlanMap, StartState};
use sdfast::turn::Heading;

fn fixed_wing(heading: Heading) -> Aircraft {
    Aircraft::new(15.0, 25.0, Some(12.0), Some(2.0), 0.5, 0.2, None, heading).unwrap()
}

/// A deterministic generator of uniform numbers in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Compass-like walks: from random slots within 200 m, steps from 5 m down to 1 cm in
/// random directions. For every switch: the map's time over the full planner's, and the
/// map's time less the full plan's certified bound. Then the full searches made.
fn walks(ac: &Aircraft, start: StartState, seed: u64, n: usize) -> (Vec<f64>, Vec<f64>, usize) {
    let mut rng = Lcg(seed);
    let (mut ratios, mut above) = (Vec::new(), Vec::new());
    let map = PlanMap::new(*ac, start);
    for _ in 0..n {
        let r = 200.0 * rng.next().sqrt();
        let a = std::f64::consts::TAU * rng.next();
        let mut d = [r * a.cos(), r * a.sin()];
        let mut step = 5.0;
        while step > 0.01 {
            for _ in 0..6 {
                let b = std::f64::consts::TAU * rng.next();
                d = [d[0] + step * b.cos(), d[1] + step * b.sin()];
                let full = ac.plan_from(&d, &start).unwrap();
                let t = map.time(&d);
                ratios.push(t / full.time);
                above.push(t - full.bound);
            }
            step *= 0.5;
        }
    }
    (ratios, above, map.counts().0)
}

#[test]
fn map_times_match_the_full_planner_along_walks() {
    for heading in [Heading::Matched, Heading::Free] {
        let ac = fixed_wing(heading);
        // From the slot state and from a state off it (turned and slowed).
        for start in [
            ac.slot_state(),
            StartState {
                heading: 1.0,
                speed: 13.0,
            },
        ] {
            let (r, above, searches) = walks(&ac, start, 11, 30);
            let n = r.len();
            // Each time is a flyable plan's: never below the certified bound.
            assert!(
                above.iter().all(|&a| a >= -1e-9),
                "{heading:?}: a map time below the bound"
            );
            // The full planner's time on nearly every switch (measured: 98-99.6 %). They differ
            // where the full search at an anchor missed a word that it finds at the switch
            // (up to 2 % of switches from a turned, slowed start, free heading), or the other
            // way round.
            let same = r.iter().filter(|&&x| (x - 1.0).abs() <= 1e-6).count();
            assert!(
                same as f64 >= 0.97 * n as f64,
                "{heading:?}: {same} of {n} as the full planner"
            );
            let worse = r.iter().filter(|&&x| x > 1.001).count();
            assert!(
                worse as f64 <= 0.03 * n as f64,
                "{heading:?}: {worse} of {n} slower than the full planner"
            );
            // And the searches it saves: most switches re-solve an anchor's words.
            assert!(
                searches * 4 < n,
                "{heading:?}: {searches} full searches for {n} switches"
            );
        }
    }
}

#[test]
fn batch_times_do_not_depend_on_the_threads() {
    let ac = fixed_wing(Heading::Matched);
    let mut rng = Lcg(3);
    // Clusters of nearby switches, as an optimizer's calls make them.
    let mut d = Vec::new();
    for _ in 0..6 {
        let (x, y) = (300.0 * rng.next() - 150.0, 300.0 * rng.next() - 150.0);
        for _ in 0..20 {
            d.extend([x + rng.next(), y + rng.next()]);
        }
    }
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let map = PlanMap::new(ac, ac.slot_state());
            let first = map.times(&d, 2, &|| false).unwrap();
            let again = map.times(&d, 2, &|| false).unwrap();
            (first, again, map.counts().0)
        })
    };
    let (one, one_again, searches) = run(1);
    let (two, two_again, _) = run(2);
    assert_eq!(one, two);
    assert_eq!(one_again, two_again);
    // Six clusters: a few searches each, not one per switch.
    assert!(searches < d.len() / 2 / 4, "{searches} searches");
    // Each a flyable plan's time: never below the certified bound.
    for (k, t) in one.iter().enumerate() {
        let p = ac.plan(&d[2 * k..2 * k + 2]).unwrap();
        assert!(*t >= p.bound - 1e-9);
    }
}

#[test]
fn aircraft_monte_carlo_does_not_depend_on_the_threads() {
    use sdfast::density::{aircraft_monte_carlo, Density, Formations, Sampler};
    use sdfast::parallel::Stop;
    let ac = fixed_wing(Heading::Matched);
    let region = Density::new_box(vec![-60.0, 20.0], vec![60.0, 80.0]).unwrap();
    let other = Density::new_box(vec![-60.0, -80.0], vec![60.0, -20.0]).unwrap();
    let (starts, standbys) = ([0.0, 50.0, 0.0, -50.0], [0.0, 45.0, 0.0, -45.0]);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let formations = Formations::Independent(vec![
                Sampler::new(&region).unwrap(),
                Sampler::new(&other).unwrap(),
            ]);
            let map = PlanMap::new(ac, ac.slot_state());
            let r = aircraft_monte_carlo(
                &formations,
                (&starts, &standbys),
                4,
                &map,
                (300, 7),
                Stop::never(),
            )
            .unwrap();
            let pick = |s: &sdfast::density::DensitySavings| {
                [s.delta_avg, s.mc_t0_mean, s.mc_tp_mean, s.mc_t0_se]
            };
            (
                r.uavs.iter().map(pick).collect::<Vec<_>>(),
                pick(&r.formation),
                r.switches,
            )
        })
    };
    let one = run(1);
    assert_eq!(one, run(2));
    // The formation waits for its slower UAV: its times are at least each UAV's.
    let (uavs, formation, switches) = one;
    assert!(uavs
        .iter()
        .all(|u| u[1] <= formation[1] && u[2] <= formation[2]));
    assert_eq!(switches, 300 * 4 * 2 * 2);
}
