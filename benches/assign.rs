//! Criterion benches of slot assignment: one 8 x 8 and one 64 x 64 problem (bottleneck and
//! sum), and the batch of the performance target (10^5 8 x 8 bottleneck problems).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::assign::{assign_batch, Objective};
use sdfast::motion::Speeds;
use sdfast::parallel::Run;

fn points(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n).map(|_| rng.random_range(-500.0..500.0)).collect()
}

fn single(c: &mut Criterion) {
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let mut group = c.benchmark_group("assign_single");
    for n in [8, 64] {
        let (a, b) = (points(n * 2, 1), points(n * 2, 2));
        for (name, objective) in [
            ("bottleneck", Objective::Bottleneck),
            ("sum", Objective::Sum),
        ] {
            group.bench_function(format!("{n}x{n}_{name}"), |bench| {
                bench.iter(|| {
                    assign_batch(&a, &b, (n, 2), &speeds, objective, Run::threads(Some(1))).unwrap()
                })
            });
        }
    }
    group.finish();
}

fn batch(c: &mut Criterion) {
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let (problems, n) = (100_000, 8);
    let (a, b) = (points(problems * n * 2, 3), points(problems * n * 2, 4));
    let mut group = c.benchmark_group("assign_batch");
    group.throughput(Throughput::Elements(problems as u64));
    group.sample_size(10);
    for (name, workers) in [("1e5x8x8_parallel", None), ("1e5x8x8_serial", Some(1))] {
        group.bench_function(name, |bench| {
            bench.iter(|| {
                assign_batch(
                    &a,
                    &b,
                    (n, 2),
                    &speeds,
                    Objective::Bottleneck,
                    Run::threads(workers),
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, single, batch);
criterion_main!(benches);
