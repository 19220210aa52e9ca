//! Criterion benches of the aircraft model's plans: one plan (matched and free) of the
//! fixed-wing envelope at formation scale, and a batch of 256 in parallel (plans per second);
//! and collision-free switches of 5 and 10 UAVs (straight lines and aircraft plans).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use sdfast::flight::Aircraft;
use sdfast::turn::Heading;

fn fixed_wing(heading: Heading) -> Aircraft {
    Aircraft::new(15.0, 25.0, Some(12.0), Some(2.0), 0.5, 0.2, None, heading).unwrap()
}

/// Displacements within 4 turning radii (200 m), uniform in the disc.
fn targets(n: usize) -> Vec<[f64; 2]> {
    let mut rng = StdRng::seed_from_u64(7);
    (0..n)
        .map(|_| {
            let (r, a) = (
                200.0 * rng.random::<f64>().sqrt(),
                rng.random_range(0.0..std::f64::consts::TAU),
            );
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

fn plans(c: &mut Criterion) {
    let d = targets(256);
    let mut group = c.benchmark_group("plan_switch");
    group.sample_size(10);
    for (name, heading) in [("matched", Heading::Matched), ("free", Heading::Free)] {
        let ac = fixed_wing(heading);
        group.throughput(Throughput::Elements(1));
        group.bench_function(format!("one_{name}"), |b| {
            b.iter(|| ac.plan(&[-40.0, 40.0]).unwrap())
        });
        group.throughput(Throughput::Elements(d.len() as u64));
        group.bench_function(format!("batch256_{name}"), |b| {
            b.iter(|| d.par_iter().map(|x| ac.plan(x).unwrap().time).sum::<f64>())
        });
    }
    group.finish();
}

/// `n` distinct slots on a 40 m grid behind and beside the leader, shuffled by `seed`.
fn grid(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let side = (n as f64).sqrt().ceil() as i64 + 2;
    let mut cells: Vec<[f64; 2]> = (0..side)
        .flat_map(|i| (-side..=side).map(move |j| [-40.0 * i as f64, 40.0 * j as f64]))
        .filter(|c| *c != [0.0, 0.0])
        .collect();
    for k in (1..cells.len()).rev() {
        cells.swap(k, rng.random_range(0..=k));
    }
    cells[..n].iter().flatten().copied().collect()
}

fn deconflict(c: &mut Criterion) {
    use sdfast::avoid::{deconflict, Model};
    let mut group = c.benchmark_group("deconflict");
    group.sample_size(10);
    let lines = Model::Line(sdfast::motion::Speeds::new(15.0, 25.0, None).unwrap());
    let aircraft = Model::Aircraft(fixed_wing(Heading::Matched));
    for n in [5, 10] {
        let (a, b) = (grid(n, 1), grid(n, 2));
        for (name, model) in [("lines", &lines), ("aircraft", &aircraft)] {
            group.bench_function(format!("{name}_{n}"), |bench| {
                bench.iter(|| deconflict(model, &a, &b, 2, 10.0, true, None).map(|r| r.makespan))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, plans, deconflict);
criterion_main!(benches);
