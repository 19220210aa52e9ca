//! The median core on its own (cargo test): rules, certificates, closed forms, errors, batches.

use nalgebra::Vector2;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::median::{
    fermat_point, geometric_median, geometric_median_batch, geometric_median_columns,
    quadrilateral_median, unset_solutions, Options, Sets, Solution, SolutionColumns, Status,
    Weights,
};
use sdfast::parallel::Run;

fn objective(points: &[f64], weights: Option<&[f64]>, d: usize, x: &[f64]) -> f64 {
    points
        .chunks(d)
        .enumerate()
        .map(|(j, p)| {
            let dist: f64 = p
                .iter()
                .zip(x)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            weights.map_or(1.0, |w| w[j]) * dist
        })
        .sum()
}

fn random_set(rng: &mut StdRng, m: usize, d: usize) -> (Vec<f64>, Vec<f64>) {
    let pts = (0..m * d).map(|_| rng.random_range(-10.0..10.0)).collect();
    let w = (0..m).map(|_| rng.random_range(0.1..1.0)).collect();
    (pts, w)
}

#[test]
fn certificate_bounds_every_nearby_point() {
    let mut rng = StdRng::seed_from_u64(11);
    for d in [1, 2, 3, 4, 7] {
        for m in 1..12 {
            let (pts, w) = random_set(&mut rng, m, d);
            let (x, _, sol) = geometric_median(&pts, Some(&w), d, &Options::default()).unwrap();
            assert!(sol.status.success(), "{:?}", sol);
            assert!(sol.gap <= 1e-12 * sol.fun + 1e-13, "{:?}", sol);
            assert!((objective(&pts, Some(&w), d, &x) - sol.fun).abs() <= 1e-12 * sol.fun.max(1.0));
            for step in [1e-2, 1e-5] {
                for _ in 0..20 {
                    let y: Vec<f64> = x
                        .iter()
                        .map(|v| v + rng.random_range(-step..step))
                        .collect();
                    assert!(objective(&pts, Some(&w), d, &y) >= sol.fun - sol.gap - 1e-12);
                }
            }
        }
    }
}

#[test]
fn heavy_point_is_the_vertex() {
    let mut rng = StdRng::seed_from_u64(12);
    for m in [3, 8, 40, 100] {
        let (pts, mut w) = random_set(&mut rng, m, 3);
        let rest: f64 = w.iter().sum::<f64>() - w[m / 2];
        w[m / 2] = rest * 1.01;
        let (x, _, sol) = geometric_median(&pts, Some(&w), 3, &Options::default()).unwrap();
        assert_eq!(sol.vertex, (m / 2) as i64);
        assert_eq!(sol.status, Status::Vertex);
        assert_eq!(&x[..], &pts[3 * (m / 2)..3 * (m / 2) + 3]);
    }
}

#[test]
fn closed_forms_agree_with_the_iteration() {
    let mut rng = StdRng::seed_from_u64(13);
    let iterate = Options {
        closed_form: false,
        ..Options::default()
    };
    for _ in 0..200 {
        for (m, d) in [(3, 2), (3, 3), (4, 2)] {
            let (pts, _) = random_set(&mut rng, m, d);
            let (xc, _, c) = geometric_median(&pts, None, d, &Options::default()).unwrap();
            let (xi, _, i) = geometric_median(&pts, None, d, &iterate).unwrap();
            assert!(matches!(c.status, Status::ClosedForm | Status::Vertex));
            assert!(matches!(i.status, Status::Converged | Status::Vertex));
            assert!((c.fun - i.fun).abs() <= 1e-12 * i.fun);
            for (a, b) in xc.iter().zip(&xi) {
                assert!((a - b).abs() <= 1e-6, "{xc:?} {xi:?}");
            }
        }
    }
}

#[test]
fn fermat_point_rules() {
    let (a, b) = (Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0));
    // An angle of 120 degrees or more at a: a is the point.
    let c = Vector2::new(-0.5, 0.5);
    assert_eq!(fermat_point(&a, &b, &c), a);
    // Equilateral: the centre.
    let c = Vector2::new(0.5, 3f64.sqrt() / 2.0);
    let x = fermat_point(&a, &b, &c);
    assert!((x - (a + b + c) / 3.0).norm() < 1e-12);
}

#[test]
fn quadrilateral_rules() {
    // Convex: the crossing of the diagonals, here (1, 1) for this kite.
    let kite = [[0.0, 1.0], [1.0, 0.0], [3.0, 1.0], [1.0, 2.0]];
    let (i, j, t) = quadrilateral_median(&kite);
    let x = [
        kite[i][0] + t * (kite[j][0] - kite[i][0]),
        kite[i][1] + t * (kite[j][1] - kite[i][1]),
    ];
    assert!((x[0] - 1.0).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12);
    // Non-convex: the point inside the others' triangle.
    let dart = [[0.0, 0.0], [4.0, 0.0], [1.0, 1.0], [0.0, 4.0]];
    assert_eq!(quadrilateral_median(&dart), (2, 2, 0.0));
}

#[test]
fn thesis_example_3_vertex() {
    let uav2 = [0.0, 1000.0, 1000.0, 1000.0, -1000.0, 1000.0, 1000.0, 0.0];
    let (x, _, sol) = geometric_median(&uav2, None, 2, &Options::default()).unwrap();
    assert_eq!(x, vec![0.0, 1000.0]);
    assert_eq!(sol.vertex, 0);
}

#[test]
fn collinear_ties_give_a_segment() {
    // Points on the line through (1, 1, 1) along (1, 2, 2)/3 at t = -3, 0, 3, 6.
    let e = [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0];
    let pts: Vec<f64> = [-3.0, 0.0, 3.0, 6.0]
        .iter()
        .flat_map(|t| e.map(|c| 1.0 + t * c))
        .collect();
    let (x, seg, sol) = geometric_median(&pts, None, 3, &Options::default()).unwrap();
    assert!(!sol.unique && sol.vertex == -1 && sol.status == Status::Collinear);
    for k in 0..3 {
        assert!((x[k] - (1.0 + 1.5 * e[k])).abs() < 1e-12);
        assert!((seg[k] - pts[3 + k]).abs() < 1e-12 && (seg[3 + k] - pts[6 + k]).abs() < 1e-12);
    }
    let w = [1.0, 1.0, 3.0, 1.0];
    let (x, _, sol) = geometric_median(&pts, Some(&w), 3, &Options::default()).unwrap();
    assert!(sol.unique && sol.vertex == 2);
    assert_eq!(&x[..], &pts[6..9]);
}

#[test]
fn parallel_batch_equals_serial() {
    let mut rng = StdRng::seed_from_u64(14);
    let (sets, m, d) = (5000, 6, 3);
    let pts: Vec<f64> = (0..sets * m * d).map(|_| rng.random::<f64>()).collect();
    let w: Vec<f64> = (0..sets * m).map(|_| rng.random::<f64>() + 0.01).collect();
    let opts = Options::default();
    let run = |workers| {
        let (mut x, mut seg) = (vec![0.0; sets * d], vec![0.0; sets * 2 * d]);
        let sols = geometric_median_batch(
            Sets {
                points: &pts,
                weights: Weights::PerSet(&w),
                m,
                d,
            },
            &opts,
            &mut x,
            &mut seg,
            Run::threads(workers),
        )
        .unwrap();
        (x, sols)
    };
    assert_eq!(run(None), run(Some(1)));
    assert_eq!(run(None), run(Some(3)));
}

#[test]
fn columns_hold_each_solutions_fields() {
    // Several tasks' worth of sets: vertex answers, collinear sets and iterated ones.
    let mut rng = StdRng::seed_from_u64(15);
    let (sets, m, d) = (9000, 5, 2);
    let mut pts: Vec<f64> = (0..sets * m * d).map(|_| rng.random::<f64>()).collect();
    // Some sets collinear, some with a heavy point (vertex answers).
    for i in (0..sets).step_by(7) {
        for j in 0..m {
            pts[(i * m + j) * d + 1] = 0.0;
        }
    }
    let w: Vec<f64> = (0..sets * m)
        .map(|k| {
            if k % 55 == 0 {
                50.0
            } else {
                rng.random::<f64>() + 0.01
            }
        })
        .collect();
    let (mut x, mut seg) = (vec![0.0; sets * d], vec![0.0; sets * 2 * d]);
    let sets_of = Sets {
        points: &pts,
        weights: Weights::PerSet(&w),
        m,
        d,
    };
    let opts = Options::default();
    let sols =
        geometric_median_batch(sets_of, &opts, &mut x, &mut seg, Run::threads(None)).unwrap();
    assert!(sols.iter().any(|s| s.vertex >= 0) && sols.iter().any(|s| s.vertex < 0));
    for workers in [Some(1), None, Some(3)] {
        let c = Run::threads(workers)
            .install(|| SolutionColumns::of(&sols))
            .unwrap();
        assert_eq!(c.fun.len(), sets);
        for (k, s) in sols.iter().enumerate() {
            assert_eq!(c.fun[k].to_bits(), s.fun.to_bits());
            assert_eq!(c.gap[k].to_bits(), s.gap.to_bits());
            assert_eq!(c.nit[k], s.nit as i64);
            assert_eq!(c.vertex[k], s.vertex);
            assert_eq!(c.unique[k], s.unique);
            assert_eq!(c.status[k], s.status as u8);
        }
    }
    // Written in place by the solving threads: the same bits for x, segment and every field,
    // on the lanes (2-D, 3-D) and the one-set path (4-D), on any number of threads.
    for d in [2, 3, 4] {
        let m = 8;
        let pts: Vec<f64> = (0..sets * m * d).map(|_| rng.random::<f64>()).collect();
        let w: Vec<f64> = (0..sets * m).map(|_| rng.random::<f64>() + 0.01).collect();
        let of = Sets {
            points: &pts,
            weights: Weights::PerSet(&w),
            m,
            d,
        };
        let (mut x, mut seg) = (vec![0.0; sets * d], vec![0.0; sets * 2 * d]);
        let sols = geometric_median_batch(of, &opts, &mut x, &mut seg, Run::threads(Some(1)));
        let sols = sols.unwrap();
        let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
        for workers in [Some(1), None, Some(3)] {
            let (mut xc, mut segc) = (vec![0.0; sets * d], vec![0.0; sets * 2 * d]);
            let mut c = SolutionColumns::zeroed(sets);
            let run = Run::threads(workers);
            geometric_median_columns(of, &opts, &mut xc, &mut segc, c.columns(), run).unwrap();
            assert_eq!((bits(&xc), bits(&segc)), (bits(&x), bits(&seg)));
            let of_sols = SolutionColumns::of(&sols);
            assert_eq!(
                (bits(&c.fun), bits(&c.gap)),
                (bits(&of_sols.fun), bits(&of_sols.gap))
            );
            assert_eq!((&c.nit, &c.vertex), (&of_sols.nit, &of_sols.vertex));
            assert_eq!((&c.unique, &c.status), (&of_sols.unique, &of_sols.status));
        }
        // Columns of another length are refused, naming them.
        let mut short = SolutionColumns::zeroed(sets - 1);
        let (mut xc, mut segc) = (vec![0.0; sets * d], vec![0.0; sets * 2 * d]);
        let run = Run::threads(Some(1));
        let e = geometric_median_columns(of, &opts, &mut xc, &mut segc, short.columns(), run);
        assert!(e.unwrap_err().to_string().starts_with("columns:"));
    }
    // Unset solutions are unset on one thread and on several.
    for workers in [Some(1), Some(2)] {
        let unset = unset_solutions(sets, &Run::threads(workers)).unwrap();
        assert_eq!(unset.len(), sets);
        let u = Solution::UNSET;
        assert!(unset.iter().all(|s| s.fun.is_nan()
            && s.gap.is_nan()
            && (s.nit, s.vertex, s.unique, s.status) == (u.nit, u.vertex, u.unique, u.status)));
    }
}

#[test]
fn iteration_limit_is_a_status() {
    let mut rng = StdRng::seed_from_u64(15);
    let (pts, w) = random_set(&mut rng, 8, 3);
    let opts = Options {
        max_iter: 1,
        ..Options::default()
    };
    let (x, _, sol) = geometric_median(&pts, Some(&w), 3, &opts).unwrap();
    assert_eq!(sol.status, Status::MaxIter);
    assert!(!sol.status.success() && x.iter().all(|v| v.is_finite()) && sol.gap.is_finite());
}

#[test]
fn errors_name_the_argument() {
    let opts = Options::default();
    let err = |pts: &[f64], w: Option<&[f64]>, d| geometric_median(pts, w, d, &opts).unwrap_err();
    assert_eq!(
        err(&[0.0, f64::NAN], None, 2).to_string(),
        "points: point 0 has a NaN or infinite coordinate"
    );
    assert!(err(&[0.0, 1.0], Some(&[-1.0]), 2)
        .to_string()
        .starts_with("weights: weight 0 is -1"));
    assert!(err(&[0.0, 1.0, 2.0, 3.0], Some(&[0.0, 0.0]), 2)
        .to_string()
        .contains("all weights are zero"));
    assert_eq!(err(&[], None, 2).argument, "points");
    assert!(err(&[], None, 2).message.contains("M = 0"));
    assert!(err(&[1.0], None, 0).message.contains("D = 0"));
    assert!(err(&[1.0, 2.0, 3.0], None, 2)
        .to_string()
        .starts_with("points: buffer sizes"));
    let bad_tol = Options { tol: 0.0, ..opts };
    assert!(geometric_median(&[1.0, 2.0], None, 2, &bad_tol)
        .unwrap_err()
        .to_string()
        .starts_with("tol:"));
}

#[test]
fn the_crate_example_holds() {
    // The example of rust/src/lib.rs, word for word: UAV 2 of the thesis' Example 4.
    let slots = [0.0, 1000.0, 1000.0, 1000.0, 1000.0, 0.0];
    let weights = [0.5, 0.25, 0.25];
    let (x, _segment, solution) =
        geometric_median(&slots, Some(&weights), 2, &Options::default()).unwrap();
    assert_eq!(x, vec![0.0, 1000.0]);
    assert_eq!(solution.vertex, 0);
    assert_eq!(solution.gap, 0.0);
}
