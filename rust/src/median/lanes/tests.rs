//! The lanes against the one-set path, bit for bit, in 2-D and 3-D, with and without a
//! linear term, over sets built to leave the common case in every way it can be left.

use super::*;
use crate::error::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Each set by the one-set path.
fn one_at_a_time<const D: usize>(
    points: &[f64],
    weights: Weights,
    linear: &[f64],
    m: usize,
    opts: &Options,
    x: &mut [f64],
    segment: &mut [f64],
) -> Vec<Result<Solution>> {
    let mut work = Work::new(Const::<D>);
    (0..x.len() / D)
        .map(|k| {
            solve_one(
                &mut work,
                &points[k * m * D..(k + 1) * m * D],
                weights.of(k, m),
                linear,
                Some(k),
                opts,
                &mut x[k * D..(k + 1) * D],
                &mut segment[k * 2 * D..(k + 1) * 2 * D],
            )
        })
        .collect()
}

fn bits(r: &Result<Solution>) -> String {
    match r {
        Ok(s) => format!(
            "{:x} {:x} {} {} {} {:?}",
            s.fun.to_bits(),
            s.gap.to_bits(),
            s.nit,
            s.vertex,
            s.unique,
            s.status
        ),
        Err(e) => format!("{e:?}"),
    }
}

/// A batch of `sets` sets of `m` points in D dimensions of one kind (see the match below).
fn batch(rng: &mut StdRng, kind: usize, sets: usize, m: usize, d: usize) -> (Vec<f64>, Vec<f64>) {
    let scale = [1.0, 1e-3, 1e4, 1e-200, 1e200, 1.0][kind % 6];
    let mut pts: Vec<f64> = (0..sets * m * d)
        .map(|_| scale * rng.random_range(-1.0..1.0))
        .collect();
    let mut w: Vec<f64> = (0..sets * m).map(|_| rng.random_range(0.01..1.0)).collect();
    for k in 0..sets {
        let p = &mut pts[k * m * d..(k + 1) * m * d];
        let q = &mut w[k * m..(k + 1) * m];
        match rng.random_range(0..13) {
            // A heavy point: optimal at a vertex.
            0 => q[rng.random_range(0..m)] = 10.0,
            // Collinear, or coplanar (3-D).
            1 => p.chunks_mut(d).for_each(|r| {
                r[1] = 2.0 * r[0];
                if d == 3 {
                    r[2] = -r[0];
                }
            }),
            2 => p.chunks_mut(d).for_each(|r| r[d - 1] = 0.5),
            // Coincident points, a point at the optimum's side.
            3 => {
                let (a, b) = p.split_at_mut(d);
                b[..d].copy_from_slice(a);
            }
            4 => q[0] = 0.0,
            5 => q[1] = f64::NAN,
            6 => p[d + 1] = f64::INFINITY,
            7 => q[2] = -1.0,
            8 => p.iter_mut().for_each(|v| *v = 0.25),
            9 => q[0] = 1e-320,
            // Far from the origin: adding the centroid back costs the tolerance.
            10 => p.iter_mut().for_each(|v| *v += 1e9),
            _ => {}
        }
    }
    (pts, w)
}

/// A linear term for case `case`: none, small, or of length near 1 (the time-optimal
/// standby point's `-V_l / V_max` along x among them).
fn linear(rng: &mut StdRng, case: usize, d: usize) -> Vec<f64> {
    match case % 4 {
        0 => vec![],
        1 => {
            let mut v = vec![0.0; d];
            v[0] = -rng.random_range(0.05..0.95);
            v
        }
        2 => (0..d).map(|_| rng.random_range(-0.5..0.5)).collect(),
        _ => {
            let v: Vec<f64> = (0..d).map(|_| rng.random_range(-1.0..1.0)).collect();
            let n = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            v.iter().map(|a| a / n * 0.999).collect()
        }
    }
}

fn lanes_match_one_set<const D: usize>(seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    let tols = [1e-12, 1e-3, 1e-16, 1e-8];
    let (mut total, mut total_handed) = (0, 0);
    for case in 0..400 {
        let m = MIN_POINTS + case % (MAX_POINTS - MIN_POINTS + 1);
        let sets = if case % 5 == 0 { 300 } else { 1 + case % 17 };
        let (pts, w) = batch(&mut rng, case, sets, m, D);
        let lin = linear(&mut rng, case / 3, D);
        let opts = Options {
            tol: tols[case % 4],
            max_iter: [1000, 0, 1, 3, 1000][case % 5] as u32,
            closed_form: true,
        };
        let weights = match case % 3 {
            0 => Weights::PerSet(&w),
            1 => Weights::Equal,
            _ => Weights::Shared(&w[..m]),
        };
        let (mut x1, mut s1) = (vec![0.0; sets * D], vec![0.0; sets * 2 * D]);
        let (mut x2, mut s2) = (x1.clone(), s1.clone());
        let mut sols = vec![Solution::UNSET; sets];
        let (first_error, handed) = solve_block::<D>(
            &pts, weights, &lin, m, &opts, 0, &mut x1, &mut s1, &mut sols,
        );
        total_handed += handed;
        total += sets;
        let one = one_at_a_time::<D>(&pts, weights, &lin, m, &opts, &mut x2, &mut s2);
        let first_bad = one.iter().position(|r| r.is_err());
        match (&first_error, first_bad) {
            (Err((k, e)), Some(b)) => {
                assert_eq!((*k, format!("{e:?}")), (b, bits(&one[b])), "case {case}")
            }
            (Ok(()), None) => {}
            _ => panic!("case {case}: {first_error:?} against {first_bad:?}"),
        }
        let b = |v: &[f64]| v.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for k in 0..sets {
            if one[k].is_ok() {
                let at = format!("D = {D}, case {case}, set {k}, linear {lin:?}");
                assert_eq!(bits(&Ok(sols[k])), bits(&one[k]), "{at}");
                assert_eq!(
                    b(&x1[k * D..(k + 1) * D]),
                    b(&x2[k * D..(k + 1) * D]),
                    "{at}"
                );
                let seg = k * 2 * D..(k + 1) * 2 * D;
                assert_eq!(b(&s1[seg.clone()]), b(&s2[seg]), "{at}");
            }
        }
    }
    assert!(total_handed < total, "every set was handed over");
    eprintln!("D = {D}: {total_handed} of {total} sets handed over");
}

#[test]
fn lanes_give_each_3d_set_the_one_set_bits() {
    lanes_match_one_set::<3>(11);
}

#[test]
fn lanes_give_each_2d_set_the_one_set_bits() {
    lanes_match_one_set::<2>(12);
}

/// Ordinary sets (random weights, no special structure) stay in the lanes, with or without a
/// linear term: otherwise the bit tests above would compare the one-set path with itself.
fn plain_sets_stay<const D: usize>() {
    let mut rng = StdRng::seed_from_u64(5);
    let (sets, m) = (2000, 8);
    let pts: Vec<f64> = (0..sets * m * D)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let w: Vec<f64> = (0..sets * m).map(|_| rng.random_range(0.0..1.0)).collect();
    for case in 0..4 {
        let lin = linear(&mut rng, case, D);
        let (mut x, mut s) = (vec![0.0; sets * D], vec![0.0; sets * 2 * D]);
        let mut sols = vec![Solution::UNSET; sets];
        let opts = Options::default();
        let (r, handed) = solve_block::<D>(
            &pts,
            Weights::PerSet(&w),
            &lin,
            m,
            &opts,
            0,
            &mut x,
            &mut s,
            &mut sols,
        );
        assert!(r.is_ok() && sols.iter().all(|s| s.status.success()));
        assert!(
            handed * 50 < sets,
            "D = {D}, linear {lin:?}: {handed} of {sets} handed over"
        );
    }
}

#[test]
fn plain_sets_stay_in_the_lanes() {
    plain_sets_stay::<2>();
    plain_sets_stay::<3>();
}
