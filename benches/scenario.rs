//! Criterion bench of the exhaustive scenario engine on its performance target:
//! H = (1,1,2,2,3,3,4,4,5,5,6,6,7) with 7 starts, 681,080,400 scenarios, one cost set; with a
//! standby vector (the long-idle case) and with a transition matrix for Approach 2 (finite
//! idle time, energy: t_0 and Delta per scenario); and 11 cost sets (10 UAVs and the formation)
//! on H = (1,1,2,2,3,3,4,4,5,6,7) with the scalar kernel and the columns kernel side by side.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sdfast::parallel::Run;
use sdfast::scenario::{
    evaluate, evaluate_tasks_with, plan_tasks, Costs, HistSpec, Kernel, Problem,
};

fn engine(c: &mut Criterion) {
    let m = 7;
    let commands = [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6];
    let starts: Vec<usize> = (0..m).collect();
    let p = Problem::new(m, &commands, &starts).unwrap();
    let trans: Vec<f64> = (0..m * m)
        .map(|i| {
            if i % (m + 1) == 0 {
                0.0
            } else {
                10.0 + (i * 37 % 11) as f64
            }
        })
        .collect();
    let standby: Vec<f64> = (0..m).map(|b| 8.0 + b as f64).collect();
    let costs = Costs::new(1, m, &trans, &standby).unwrap();
    let standby_trans: Vec<f64> = (0..m * m).map(|i| 6.0 + (i * 13 % 7) as f64).collect();
    let paired = Costs::paired(1, m, &trans, &standby_trans).unwrap();
    let hist = HistSpec {
        lo: -1.0,
        hi: 1.0,
        bins: 50,
    };
    let mut group = c.benchmark_group("scenario_engine");
    group.sample_size(10);
    group.throughput(Throughput::Elements(p.count().unwrap() as u64));
    group.bench_function("H13_7starts_exhaustive", |b| {
        b.iter(|| evaluate(&p, &costs, &hist, Run::threads(None)).unwrap())
    });
    group.bench_function("H13_7starts_exhaustive_approach2_matrix", |b| {
        b.iter(|| evaluate(&p, &paired, &hist, Run::threads(None)).unwrap())
    });
    group.finish();

    // K = 11 random cost sets on a smaller H (17,463,600 scenarios).
    let (k, commands) = (11, [0, 0, 1, 1, 2, 2, 3, 3, 4, 5, 6]);
    let p = Problem::new(m, &commands, &starts).unwrap();
    let mut seed = 1u64;
    let mut next = move || {
        // A small LCG: the bench needs varied costs, not statistical quality.
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        10.0 + 90.0 * (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let trans: Vec<f64> = (0..k * m * m)
        .map(|i| {
            if i % (m * m) % (m + 1) == 0 {
                0.0
            } else {
                next()
            }
        })
        .collect();
    let standby: Vec<f64> = (0..k * m).map(|_| next()).collect();
    let costs = Costs::new(k, m, &trans, &standby).unwrap();
    let tasks = plan_tasks(&p);
    let mut group = c.benchmark_group("scenario_engine_K11");
    group.sample_size(10);
    group.throughput(Throughput::Elements(p.count().unwrap() as u64));
    for (name, kernel) in [("scalar", Kernel::Scalar), ("columns", Kernel::Columns)] {
        group.bench_function(format!("H11_7starts_{name}"), |b| {
            b.iter(|| evaluate_tasks_with(&p, &costs, &tasks, &hist, kernel).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, engine);
criterion_main!(benches);
