//! Collision-free reconfiguration: the certified closest approach never exceeds what a dense
//! sampling of the flights finds, and the planner's flights keep the safety distance when
//! sampled independently of the branch and bound.

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sdfast::avoid::{closest, deconflict, Model, Path};
use sdfast::flight::{points_at, Aircraft};
use sdfast::motion::Speeds;
use sdfast::turn::Heading;

fn fixed_wing() -> Aircraft {
    Aircraft::new(
        15.0,
        25.0,
        Some(12.0),
        Some(2.0),
        0.5,
        0.2,
        None,
        Heading::Matched,
    )
    .unwrap()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The least distance over samples every `dt` s up to `horizon` (an upper bound on the least
/// separation, within the chord error of it).
fn sampled(p: &Path, q: &Path, horizon: f64, dt: f64) -> f64 {
    (0..=(horizon / dt) as usize)
        .map(|k| dist(p.at(k as f64 * dt), q.at(k as f64 * dt)))
        .fold(f64::INFINITY, f64::min)
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 60,
        rng_seed: RngSeed::Fixed(28),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_certified_bound_is_never_above_a_sampled_distance(
        a in (-150.0f64..20.0, -150.0f64..150.0), b in (-150.0f64..20.0, -150.0f64..150.0),
        c in (-150.0f64..20.0, -150.0f64..150.0), e in (-150.0f64..20.0, -150.0f64..150.0),
        wait in 0.0f64..5.0,
    ) {
        let ac = fixed_wing();
        let p1 = ac.plan(&[b.0 - a.0, b.1 - a.1]).unwrap();
        let p2 = ac.plan(&[e.0 - c.0, e.1 - c.1]).unwrap();
        let p = Path::plane([a.0, a.1, 0.0], &p1.segments, 15.0, 15.0);
        let q = Path::plane([c.0, c.1, 0.0], &p2.segments, 15.0, 15.0).delayed(wait);
        let got = closest(&p, &q, 1e-6, None);
        let horizon = p.end_time().max(q.end_time()) + 1.0;
        let s = sampled(&p, &q, horizon, 1e-3);
        prop_assert!(got.lower <= s + 1e-9, "{got:?} {s}");
        prop_assert!(got.distance - got.lower <= 1e-6 + 1e-12 * got.distance);
        // The attained distance is a real one: at its time the flights are that far apart.
        prop_assert!((dist(p.at(got.time), q.at(got.time)) - got.distance).abs() < 1e-9);
    }

    #[test]
    fn path_positions_are_the_flight_of_the_pieces(
        a in (-150.0f64..20.0, -150.0f64..150.0), b in (-150.0f64..20.0, -150.0f64..150.0),
        wait in 0.0f64..5.0,
    ) {
        let plan = fixed_wing().plan(&[b.0 - a.0, b.1 - a.1]).unwrap();
        let p = Path::plane([a.0, a.1, 0.0], &plan.segments, 15.0, 15.0).delayed(wait);
        let times: Vec<f64> = (0..200).map(|k| k as f64 * 0.1).collect();
        let flown: Vec<f64> = times.iter().map(|t| (t - wait).max(0.0)).collect();
        let want = points_at(&plan.segments, 15.0, 15.0, 0.0, &flown);
        for (t, w) in times.iter().zip(want) {
            let got = p.at(*t);
            prop_assert!(dist(got, [a.0 + w[0], a.1 + w[1], w[2]]) < 1e-6, "{got:?} {w:?} at {t}");
        }
    }

    #[test]
    fn safe_switches_keep_the_distance_when_sampled(seed in 0u64..1_000_000) {
        // Three UAVs on a 40 m grid behind the leader, shuffled.
        let cells: Vec<[f64; 2]> = (1..4).flat_map(|i| (-2..3).map(move |j| [-40.0 * i as f64, 40.0 * j as f64])).collect();
        let pick = |k: u64| cells[(seed / 7u64.pow(k as u32) % cells.len() as u64) as usize];
        let mut start: Vec<[f64; 2]> = Vec::new();
        let mut target: Vec<[f64; 2]> = Vec::new();
        for k in 0..6 {
            let c = pick(k);
            let list = if k % 2 == 0 { &mut start } else { &mut target };
            if !list.contains(&c) {
                list.push(c);
            }
        }
        let n = start.len().min(target.len());
        prop_assume!(n >= 2);
        let flat = |v: &[[f64; 2]]| v[..n].iter().flatten().copied().collect::<Vec<f64>>();
        for model in [Model::Aircraft(fixed_wing()), Model::Line(Speeds::new(15.0, 25.0, Some(2.0)).unwrap())] {
            let Ok(r) = deconflict(&model, &flat(&start), &flat(&target), 2, 10.0, true, None) else {
                continue;
            };
            prop_assert!(r.closest.lower >= 10.0 && r.makespan >= r.free_makespan - 1e-9);
            let paths: Vec<Path> = (0..n)
                .map(|i| {
                    let s = [start[i][0], start[i][1], 0.0];
                    let f = &r.flights[i];
                    match model {
                        Model::Aircraft(_) => Path::plane(s, &f.segments, 15.0, 15.0),
                        Model::Line(_) => {
                            // The route's legs and holds, each leg rest to rest.
                            let mut points = vec![s];
                            points.extend(f.route.iter().map(|r| r.0));
                            let legs: Vec<f64> = f.route.iter().map(|r| r.1).collect();
                            Path::polyline(&points, &legs, Some(2.0))
                        }
                    }
                    .delayed(f.delay)
                })
                .collect();
            let leader = Path::still([0.0; 3]);
            for i in 0..n {
                for j in i + 1..=n {
                    let q = if j == n { &leader } else { &paths[j] };
                    let s = sampled(&paths[i], q, r.makespan + 1.0, 5e-3);
                    prop_assert!(s >= 10.0 - 1e-6, "UAVs {i}, {j}: {s}");
                }
            }
        }
    }
}
