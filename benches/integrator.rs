//! Criterion bench of the open-loop integrator: 1,000 UAVs, a 100 Hz autopilot whose turn-rate
//! command changes at every step (target: 5 x 10^7 UAV-steps per second per core).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::kinematics::{fly_batch, Model, State};
use sdfast::parallel::Stop;

fn integrator(c: &mut Criterion) {
    let (b, n) = (1000, 6000);
    let mut rng = StdRng::seed_from_u64(5);
    let u: Vec<f64> = (0..b * n).map(|_| rng.random_range(-0.3..0.3)).collect();
    let v = vec![20.0; b * n];
    let starts = vec![State::new(0.0, 0.0, 0.0, 20.0); b];
    let mut out = vec![0.0; 3 * b * (n + 1)];
    let mut group = c.benchmark_group("integrator");
    group.sample_size(10);
    group.throughput(Throughput::Elements((b * n) as u64));
    for (name, delay) in [
        ("1000uav_100hz_no_delay", 0.0),
        ("1000uav_100hz_delay_0.015s", 0.015),
    ] {
        let model = Model {
            dt: 0.01,
            delay,
            omega_max: 0.25,
            v_min: 10.0,
            v_max: 30.0,
            accel_max: 3.0,
        };
        for (label, parallel) in [("parallel", true), ("serial", false)] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(if parallel { 2 } else { 1 })
                .build()
                .unwrap();
            group.bench_function(format!("{name}_{label}"), |bch| {
                bch.iter(|| {
                    pool.install(|| {
                        fly_batch(&model, &starts, &u, &v, &[], &mut out, Stop::never()).unwrap()
                    })
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, integrator);
criterion_main!(benches);
