//! Criterion benches of the aircraft model's plans: one plan (matched and free) of the
//! fixed-wing envelope at formation scale, and a batch of 256 in parallel (plans per second).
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

criterion_group!(benches, plans);
criterion_main!(benches);
