//! The Fermat–Weber core with a linear term, and the time-optimal standby point on its own.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::median::{fermat_weber_batch, Options, Sets, SolutionColumns, Status, Weights};
use sdfast::motion::Speeds;
use sdfast::parallel::Run;
use sdfast::standby::{expected_time, time_standby_batch, time_standby_columns};

#[test]
fn linear_term_moves_the_optimum_and_keeps_the_certificate() {
    // Three points, a pull along +x: the optimum satisfies sum_j q u_j = lin (zero gradient).
    let pts = [0.0, 0.0, 4.0, 0.0, 0.0, 3.0];
    let lin = [-0.3, 0.0];
    let (mut x, mut seg) = (vec![0.0; 2], vec![0.0; 4]);
    let sol = fermat_weber_batch(
        Sets {
            points: &pts,
            weights: Weights::Equal,
            m: 3,
            d: 2,
        },
        &lin,
        &Options::default(),
        &mut x,
        &mut seg,
        Run::threads(Some(1)),
    )
    .unwrap();
    assert!(sol[0].status.success());
    let mut g = [lin[0], lin[1]];
    for p in pts.chunks(2) {
        let (dx, dy) = (x[0] - p[0], x[1] - p[1]);
        let d = (dx * dx + dy * dy).sqrt();
        g[0] += dx / d / 3.0;
        g[1] += dy / d / 3.0;
    }
    assert!(g[0].hypot(g[1]) < 1e-9, "{g:?}");
    assert!(fermat_weber_batch(
        Sets {
            points: &pts,
            weights: Weights::Equal,
            m: 3,
            d: 2
        },
        &[1.0, 0.0],
        &Options::default(),
        &mut x,
        &mut seg,
        Run::threads(Some(1))
    )
    .unwrap_err()
    .to_string()
    .starts_with("linear:"));
}

#[test]
fn time_standby_prefers_the_slot_ahead() {
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let pts = [0.0, 0.0, 1000.0, 0.0];
    let mut x = vec![0.0; 2];
    let sol = time_standby_batch(
        Sets {
            points: &pts,
            weights: Weights::Equal,
            m: 2,
            d: 2,
        },
        &speeds,
        &Options::default(),
        &mut x,
        Run::threads(Some(1)),
    )
    .unwrap();
    assert_eq!(sol[0].status, Status::Vertex);
    assert_eq!(x, vec![1000.0, 0.0]);
    assert!((sol[0].fun - expected_time(&pts, &[1.0, 1.0], &x, &speeds)).abs() < 1e-12);
}

#[test]
fn time_standby_columns_hold_the_batchs_answers() {
    // Several pieces and chunks' worth of sets, with and without an acceleration: the answers
    // written in place are the batch's, bit for bit, on any number of threads.
    let mut rng = StdRng::seed_from_u64(21);
    let (sets, m) = (70_000, 6);
    for d in [2, 3] {
        let pts: Vec<f64> = (0..sets * m * d)
            .map(|_| rng.random_range(-50.0..50.0))
            .collect();
        let of = Sets {
            points: &pts,
            weights: Weights::Equal,
            m,
            d,
        };
        for accel in [None, Some(2.0)] {
            let speeds = Speeds::new(15.0, 25.0, accel).unwrap();
            let n = if accel.is_some() { 600 } else { sets };
            let of = Sets {
                points: &of.points[..n * m * d],
                ..of
            };
            let opts = Options::default();
            let mut x = vec![0.0; n * d];
            let sols = time_standby_batch(of, &speeds, &opts, &mut x, Run::threads(Some(1)));
            let expected = SolutionColumns::of(&sols.unwrap());
            let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
            for workers in [Some(1), None] {
                let mut xc = vec![0.0; n * d];
                let mut c = SolutionColumns::zeroed(n);
                let run = Run::threads(workers);
                time_standby_columns(of, &speeds, &opts, &mut xc, c.columns(), run).unwrap();
                assert_eq!(bits(&xc), bits(&x));
                assert_eq!(
                    (bits(&c.fun), bits(&c.gap)),
                    (bits(&expected.fun), bits(&expected.gap))
                );
                assert_eq!((&c.nit, &c.vertex), (&expected.nit, &expected.vertex));
                assert_eq!((&c.unique, &c.status), (&expected.unique, &expected.status));
            }
        }
    }
}
