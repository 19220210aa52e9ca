//! The conic formation standby: its certificate checked from the solver's variables alone
//! (primal and dual feasibility, the gap), and never worse than the smoothed descent.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::conic::{formation_standby_conic, program};
use sdfast::motion::Speeds;
use sdfast::standby::{formation_standby, formation_time};

/// Distance of `v` outside the second-order cone `{(t, u) : t >= |u|}` (0 inside).
fn cone_violation(v: &[f64]) -> f64 {
    let norm = v[1..].iter().map(|x| x * x).sum::<f64>().sqrt();
    (norm - v[0]).max(0.0)
}

fn random_problem(
    rng: &mut StdRng,
    n: usize,
    m: usize,
    d: usize,
    scale: f64,
) -> (Vec<f64>, Vec<f64>) {
    let slots: Vec<f64> = (0..n * m * d)
        .map(|_| rng.random_range(-1.0..1.0) * scale)
        .collect();
    let mut q: Vec<f64> = (0..m).map(|_| rng.random_range(0.1..1.0)).collect();
    let total: f64 = q.iter().sum();
    q.iter_mut().for_each(|w| *w /= total);
    (slots, q)
}

#[test]
fn the_certificate_holds_from_the_solvers_variables_alone() {
    let mut rng = StdRng::seed_from_u64(7);
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    for &(n, m, d, scale) in &[
        (2, 3, 2, 1000.0),
        (5, 7, 2, 40.0),
        (10, 7, 3, 1e4),
        (4, 5, 2, 1e-3),
    ] {
        let (slots, q) = random_problem(&mut rng, n, m, d, scale);
        let sol = formation_standby_conic(&slots, &q, n, m, d, &speeds).unwrap();
        assert!(sol.solved, "{}", sol.status);
        let p = program(&slots, &q, n, m, d, &speeds).unwrap();
        let rows = p.b.len();
        // Primal: s = b - A z in the cones.
        let mut az = vec![0.0; rows];
        for col in 0..p.a.n {
            for k in p.a.colptr[col]..p.a.colptr[col + 1] {
                az[p.a.rowval[k]] += p.a.nzval[k] * sol.z[col];
            }
        }
        let slack: Vec<f64> = p.b.iter().zip(&az).map(|(b, a)| b - a).collect();
        // Dual: y in the (self-dual) cones and A'y + q = 0.
        let mut aty = p.q.clone();
        for (col, out) in aty.iter_mut().enumerate() {
            for k in p.a.colptr[col]..p.a.colptr[col + 1] {
                *out += p.a.nzval[k] * sol.y[p.a.rowval[k]];
            }
        }
        let dual_residual = aty.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = (0.0f64, 0.0f64);
        for c in 0..p.cones {
            let r = c * p.cone_dim..(c + 1) * p.cone_dim;
            worst.0 = worst.0.max(cone_violation(&slack[r.clone()]));
            worst.1 = worst.1.max(cone_violation(&sol.y[r]));
        }
        assert!(
            worst.0 <= 1e-8 && worst.1 <= 1e-8 && dual_residual <= 1e-8,
            "{worst:?} {dual_residual}"
        );
        // The gap from the variables: q'z + b'y (Clarabel's dual objective is -b'y).
        let primal: f64 = p.q.iter().zip(&sol.z).map(|(a, b)| a * b).sum();
        let dual: f64 = -p.b.iter().zip(&sol.y).map(|(a, b)| a * b).sum::<f64>();
        let seconds = p.length / speeds.max();
        assert!(
            (primal - dual).abs() <= 1e-8 * primal.abs().max(1.0),
            "{primal} {dual}"
        );
        // The reported bound is the duals' objective less their residual's worth: below the
        // solver's dual value, below the time at the returned points, and close to both.
        assert!(sol.dual <= dual * seconds + 1e-12 * sol.time.abs() && sol.dual <= sol.time);
        assert!(
            sol.gap == sol.time - sol.dual && sol.gap <= 1e-7 * sol.time.max(1e-300) + 1e-12,
            "{}",
            sol.gap
        );
        // The exact objective at the returned points is the primal value, to the tolerance.
        assert!(
            (sol.time - primal * seconds).abs() <= 1e-7 * sol.time,
            "{} {}",
            sol.time,
            primal * seconds
        );
    }
}

#[test]
fn never_worse_than_the_smoothed_descent() {
    let mut rng = StdRng::seed_from_u64(11);
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    for trial in 0..30 {
        let (n, m, d) = (
            rng.random_range(1..8),
            rng.random_range(1..8),
            rng.random_range(2..4),
        );
        let (slots, q) = random_problem(&mut rng, n, m, d, 500.0);
        let conic = formation_standby_conic(&slots, &q, n, m, d, &speeds).unwrap();
        // The descent from the slots of the first formation.
        let mut x: Vec<f64> = (0..n)
            .flat_map(|i| slots[i * m * d..i * m * d + d].to_vec())
            .collect();
        let descent = formation_standby(&slots, &q, n, m, d, &speeds, &mut x);
        assert!(conic.solved);
        // The solver's tolerance: relative 1e-9 of the scaled objective, whose unit is the
        // time of the slots' spread at top speed (here about 500 m / 20 m/s).
        let tolerance = 1e-7 * descent + 1e-8 * 500.0 / speeds.max();
        assert!(
            conic.time <= descent + tolerance,
            "trial {trial}: conic {} > descent {descent}",
            conic.time
        );
        // The lower bound holds without any tolerance: no points do better than it.
        assert!(
            conic.dual <= descent && conic.dual <= conic.time,
            "trial {trial}: bound {} above {descent}",
            conic.dual
        );
        assert_eq!(
            conic.time,
            formation_time(&slots, &q, &conic.x, n, m, d, &speeds)
        );
    }
}
