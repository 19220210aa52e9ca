//! Criterion benches of the geometric-median kernel: the batch of the performance target
//! (10^5 weighted sets of 8 points in 3-D, four in flight per thread and one at a time), single small sets, and the time-optimal standby
//! point on the same batch.
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::conic::formation_standby_conic;
use sdfast::median::{geometric_median, geometric_median_batch, Options, Sets, Weights};
use sdfast::motion::Speeds;
use sdfast::parallel::Run;
use sdfast::standby::{formation_standby, time_standby_batch};

fn random(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n).map(|_| rng.random::<f64>()).collect()
}

fn batch(c: &mut Criterion) {
    let (sets, m) = (100_000, 8);
    let opts = Options::default();
    let mut group = c.benchmark_group("median_batch");
    group.throughput(Throughput::Elements(sets as u64));
    group.sample_size(20);
    // Four sets in flight per thread (where the processor has AVX2), then one at a time; 3-D,
    // and 2-D on two threads.
    let cases = [
        ("1e5x8x3_parallel", 3, None, false),
        ("1e5x8x3_serial", 3, Some(1), false),
        ("1e5x8x3_parallel_one_set", 3, None, true),
        ("1e5x8x3_serial_one_set", 3, Some(1), true),
        ("1e5x8x2_parallel", 2, None, false),
        ("1e5x8x2_parallel_one_set", 2, None, true),
    ];
    for (name, d, workers, one_set) in cases {
        let points = random(sets * m * d, 1);
        let weights = random(sets * m, 2);
        if one_set {
            std::env::set_var("SDFAST_KERNEL", "scalar");
        } else {
            std::env::remove_var("SDFAST_KERNEL");
        }
        group.bench_function(name, |b| {
            b.iter_batched_ref(
                || (vec![0.0; sets * d], vec![0.0; sets * 2 * d]),
                |(x, seg)| {
                    geometric_median_batch(
                        Sets {
                            points: &points,
                            weights: Weights::PerSet(&weights),
                            m,
                            d,
                        },
                        &opts,
                        x,
                        seg,
                        Run::threads(workers),
                    )
                    .unwrap()
                },
                BatchSize::LargeInput,
            )
        });
    }
    std::env::remove_var("SDFAST_KERNEL");
    group.finish();
}

fn single(c: &mut Criterion) {
    let opts = Options::default();
    let mut group = c.benchmark_group("median_single");
    for (m, d) in [(4, 2), (4, 3), (8, 3)] {
        let points = random(m * d, 3);
        let weights = random(m, 4);
        group.bench_function(format!("{m}x{d}_weighted"), |b| {
            b.iter(|| geometric_median(&points, Some(&weights), d, &opts).unwrap())
        });
    }
    group.finish();
}

/// The time-optimal standby point on the same batches (3-D and 2-D).
fn standby(c: &mut Criterion) {
    let (sets, m) = (100_000, 8);
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let opts = Options::default();
    let mut group = c.benchmark_group("standby_time");
    group.throughput(Throughput::Elements(sets as u64));
    group.sample_size(10);
    for d in [3, 2] {
        let points = random(sets * m * d, 1);
        let weights = random(sets * m, 2);
        group.bench_function(format!("1e5x8x{d}_parallel"), |b| {
            b.iter_batched_ref(
                || vec![0.0; sets * d],
                |x| {
                    time_standby_batch(
                        Sets {
                            points: &points,
                            weights: Weights::PerSet(&weights),
                            m,
                            d,
                        },
                        &speeds,
                        &opts,
                        x,
                        Run::threads(None),
                    )
                    .unwrap()
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// The formation-level standby points: the conic program (Clarabel, certified) beside the
/// smoothed descent it replaces, from the slots of the first formation, at 5 x 7, 10 x 7 and
/// 50 x 20 (UAVs x formations, 2-D slots 40 m apart on average).
fn formation(c: &mut Criterion) {
    let speeds = Speeds::new(15.0, 25.0, None).unwrap();
    let mut group = c.benchmark_group("formation_standby");
    for &(n, m) in &[(5usize, 7usize), (10, 7), (50, 20)] {
        let d = 2;
        let slots: Vec<f64> = random(n * m * d, 3)
            .iter()
            .map(|v| (v - 0.5) * 40.0 * (n as f64).sqrt())
            .collect();
        let mut q = random(m, 4);
        let total: f64 = q.iter().sum();
        q.iter_mut().for_each(|w| *w /= total);
        let start: Vec<f64> = (0..n)
            .flat_map(|i| slots[i * m * d..i * m * d + d].to_vec())
            .collect();
        group.bench_function(format!("conic_{n}x{m}"), |b| {
            b.iter(|| formation_standby_conic(&slots, &q, n, m, d, &speeds).unwrap())
        });
        if n * m <= 100 {
            group.bench_function(format!("descent_{n}x{m}"), |b| {
                b.iter_batched_ref(
                    || start.clone(),
                    |x| formation_standby(&slots, &q, n, m, d, &speeds, x),
                    BatchSize::SmallInput,
                )
            });
        }
    }
    group.finish();
}

criterion_group!(benches, batch, single, standby, formation);
criterion_main!(benches);
