//! Slot assignment against brute force over every permutation, without Python.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::assign::{assign_batch, assign_costs, Objective};
use sdfast::motion::Speeds;
use sdfast::parallel::Run;

/// Every permutation of 0..n (Heap's algorithm).
fn permutations(n: usize) -> Vec<Vec<usize>> {
    fn heap(k: usize, p: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if k <= 1 {
            out.push(p.clone());
            return;
        }
        for i in 0..k {
            heap(k - 1, p, out);
            let j = if k.is_multiple_of(2) { i } else { 0 };
            p.swap(j, k - 1);
        }
    }
    let mut out = Vec::new();
    heap(n, &mut (0..n).collect(), &mut out);
    out
}

/// (makespan, sum) of every permutation of the `n x n` matrix.
fn all_values(n: usize, cost: &[f64]) -> Vec<(f64, f64)> {
    permutations(n)
        .iter()
        .map(|p| {
            let times: Vec<f64> = p
                .iter()
                .enumerate()
                .map(|(i, &j)| cost[i * n + j])
                .collect();
            (
                times.iter().fold(0.0f64, |a, &t| a.max(t)),
                times.iter().sum(),
            )
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn every_objective_matches_brute_force_on_random_and_tied_matrices() {
    let mut rng = StdRng::seed_from_u64(7);
    for case in 0..400 {
        let n = 1 + case % 7;
        // Every third matrix draws from a few integers: many ties.
        let cost: Vec<f64> = (0..n * n)
            .map(|_| {
                if case % 3 == 0 {
                    rng.random_range(0..4) as f64
                } else {
                    rng.random_range(0.0..100.0)
                }
            })
            .collect();
        let values = all_values(n, &cost);
        let makespan = values.iter().fold(f64::INFINITY, |a, v| a.min(v.0));
        let lex_sum = values
            .iter()
            .filter(|v| v.0 == makespan)
            .fold(f64::INFINITY, |a, v| a.min(v.1));
        let least_sum = values.iter().fold(f64::INFINITY, |a, v| a.min(v.1));
        let b = assign_costs(n, &cost, &[], Objective::Bottleneck).unwrap();
        assert_eq!(b.makespan[0], makespan, "case {case}: {cost:?}");
        assert!(close(b.total[0], lex_sum), "case {case}");
        let same = values
            .iter()
            .filter(|v| v.0 == makespan && close(v.1, lex_sum))
            .count();
        assert_eq!(b.unique[0], same == 1, "case {case}: {cost:?}");
        let s = assign_costs(n, &cost, &[], Objective::Sum).unwrap();
        assert!(close(s.total[0], least_sum), "case {case}");
        // Among the least-sum assignments, the least makespan.
        let tie = values
            .iter()
            .filter(|v| close(v.1, least_sum))
            .fold(f64::INFINITY, |a, v| a.min(v.0));
        assert_eq!(s.makespan[0], tie, "case {case}");
        let mut seen = s.perm.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..n).collect::<Vec<_>>());
    }
}

#[test]
fn a_batch_equals_its_problems_one_by_one_on_any_thread_count() {
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let (problems, n, d) = (700, 6, 2);
    let mut rng = StdRng::seed_from_u64(3);
    let mut points = || -> Vec<f64> {
        (0..problems * n * d)
            .map(|_| rng.random_range(-50.0..50.0))
            .collect()
    };
    let (a, b) = (points(), points());
    for objective in [Objective::Bottleneck, Objective::Sum, Objective::Capt] {
        let all = assign_batch(&a, &b, (n, d), &speeds, objective, Run::threads(None)).unwrap();
        let serial =
            assign_batch(&a, &b, (n, d), &speeds, objective, Run::threads(Some(1))).unwrap();
        assert_eq!(all, serial);
        for k in [0, 255, 256, 699] {
            let span = k * n * d..(k + 1) * n * d;
            let one = assign_batch(
                &a[span.clone()],
                &b[span],
                (n, d),
                &speeds,
                objective,
                Run::threads(Some(1)),
            )
            .unwrap();
            assert_eq!(one.perm, all.perm[k * n..(k + 1) * n]);
            assert_eq!(one.makespan[0], all.makespan[k]);
        }
    }
}

#[test]
fn bad_input_is_an_error_naming_the_argument() {
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let run = || Run::threads(Some(1));
    let e = assign_batch(&[], &[], (0, 2), &speeds, Objective::Sum, run()).unwrap_err();
    assert_eq!(e.argument, "start");
    let e = assign_batch(
        &[0.0, f64::NAN],
        &[0.0, 0.0],
        (1, 2),
        &speeds,
        Objective::Sum,
        run(),
    )
    .unwrap_err();
    assert_eq!(e.argument, "start");
    let e = assign_batch(&[0.0; 4], &[0.0; 2], (1, 2), &speeds, Objective::Sum, run()).unwrap_err();
    assert_eq!(e.argument, "target");
    // Points whose squared distances overflow: no infinite time passed off as an answer.
    let e = assign_batch(
        &[0.0, 0.0],
        &[1e300, 0.0],
        (1, 2),
        &speeds,
        Objective::Capt,
        run(),
    )
    .unwrap_err();
    assert_eq!(e.argument, "target");
}

#[test]
fn switch_times_in_a_loop_give_each_move_times_bits() {
    // The loop is compiled for AVX2 too (picked at run time); without fused multiply-adds
    // every element has the bits of one move_time_split call, including 0, tiny and huge
    // displacements, and with an acceleration.
    let mut rng = StdRng::seed_from_u64(5);
    let mut dx: Vec<f64> = (0..203).map(|_| rng.random_range(-1e3..1e3)).collect();
    let mut lateral2: Vec<f64> = (0..203).map(|_| rng.random_range(0.0..1e6)).collect();
    dx.extend([0.0, -0.0, 1e-300, -1e-300, 1e150, -1e150]);
    lateral2.extend([0.0, 0.0, 1e-300, 0.0, 1e300, 0.0]);
    for accel in [None, Some(2.5)] {
        let speeds = Speeds::new(5.0, 20.0, accel).unwrap();
        let mut out = vec![0.0; dx.len()];
        speeds.switch_times_split(&dx, &lateral2, &mut out);
        for ((&x, &l), &t) in dx.iter().zip(&lateral2).zip(&out) {
            assert_eq!(
                t.to_bits(),
                speeds.switch_time_split(x, l).to_bits(),
                "{x} {l}"
            );
        }
    }
}
