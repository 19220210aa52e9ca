//! The standby batches' shortcuts against the general paths, bit for bit.

use super::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The small sets' path gives the general path's bits, and leaves the sets it cannot
/// take to it (scaled displacements, NaN, too many points or coordinates).
#[test]
fn small_sets_give_the_general_bits() {
    let mut rng = StdRng::seed_from_u64(3);
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let (mut taken, mut left) = (0, 0);
    for case in 0..4000 {
        let d = 1 + case % 5;
        let m = 1 + case % 37;
        let scale = [1.0, 1e-3, 1e6, 1e-160, 1e160, 1.0][case % 6];
        let mut points: Vec<f64> = (0..m * d)
            .map(|_| scale * rng.random_range(-1.0..1.0))
            .collect();
        let q: Vec<f64> = (0..m).map(|_| rng.random_range(0.0..1.0)).collect();
        let mut x: Vec<f64> = (0..d)
            .map(|_| scale * rng.random_range(-1.0..1.0))
            .collect();
        match case % 7 {
            0 => x.copy_from_slice(&points[..d]),
            1 => points[0] = f64::NAN,
            2 => x[0] += 1e-155,
            _ => {}
        }
        let general = weighted_sum(&points, &q, &x, |v| speeds.switch_time(v));
        match small_expected_time(&points, &q, &x, &speeds) {
            Some(t) => {
                taken += 1;
                assert_eq!(
                    t.to_bits(),
                    general.to_bits(),
                    "case {case}: {t} against {general}"
                );
            }
            None => left += 1,
        }
    }
    assert!(taken > 1000 && left > 100, "{taken} taken, {left} left");
}

/// The batch's expected times (a piece's move times in one loop) are [`expected_time`]'s
/// bits at each returned point, in 2-D and 3-D, for sets of 3 to 40 points, at scales
/// whose displacements need scaling and whose do not.
#[test]
fn batch_times_are_the_expected_time_at_each_point() {
    let mut rng = StdRng::seed_from_u64(4);
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    for case in 0..24 {
        let (d, m, sets) = (2 + case % 2, [3, 8, 40][case % 3], 300);
        let scale = [1.0, 1e-155, 1e3, 1e155][case % 4];
        let points: Vec<f64> = (0..sets * m * d)
            .map(|_| scale * rng.random_range(-1.0..1.0))
            .collect();
        let w: Vec<f64> = (0..sets * m).map(|_| rng.random_range(0.0..1.0)).collect();
        let mut x = vec![0.0; sets * d];
        let batch = Sets {
            points: &points,
            weights: crate::median::Weights::PerSet(&w),
            m,
            d,
        };
        let sols = time_standby_batch(
            batch,
            &speeds,
            &Options::default(),
            &mut x,
            Run::threads(Some(2)),
        )
        .unwrap();
        for (k, sol) in sols.iter().enumerate() {
            let want = expected_time(
                &points[k * m * d..(k + 1) * m * d],
                &w[k * m..(k + 1) * m],
                &x[k * d..(k + 1) * d],
                &speeds,
            );
            assert_eq!(sol.fun.to_bits(), want.to_bits(), "case {case}, set {k}");
        }
    }
}

/// The screened multi-start is never worse than any of its candidates (the start and the
/// data points), and on a convex time (constant speed: one optimum) reaches the full
/// multi-start's value.
#[test]
fn screened_standby_keeps_the_best_candidate_and_the_convex_optimum() {
    let mut rng = StdRng::seed_from_u64(11);
    let accelerating = Speeds::new(5.0, 20.0, Some(2.0)).unwrap();
    let constant = Speeds::new(5.0, 20.0, None).unwrap();
    for case in 0..200 {
        let m = 2 + case % 6;
        let points: Vec<f64> = (0..m * 2)
            .map(|_| rng.random_range(-100.0..100.0))
            .collect();
        let q: Vec<f64> = (0..m).map(|_| rng.random_range(0.1..1.0)).collect();
        let start: Vec<f64> = (0..2).map(|_| rng.random_range(-50.0..50.0)).collect();
        let time = |v: &[f64]| accelerating.switch_time(v);
        let (x, fx) = screened_standby(&points, &q, 2, &start, &time, 1e-8, 2);
        assert_eq!(fx, expected(&points, &q, &x, &time), "case {case}");
        let candidates = std::iter::once(&start[..]).chain(points.chunks(2));
        for c in candidates {
            assert!(fx <= expected(&points, &q, c, &time), "case {case}: {fx}");
        }
        let time = |v: &[f64]| constant.switch_time(v);
        let (_, screened) = screened_standby(&points, &q, 2, &start, &time, 1e-10, 2);
        let (_, full) = local_standby(&points, &q, 2, &start, &time, 1e-10);
        assert!(
            (screened - full).abs() <= 1e-7 * full,
            "case {case}: {screened} against {full}"
        );
    }
}
