//! The scenario engine on its own: counts, task plans, tail tables and Monte Carlo.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::motion::Speeds;
use sdfast::parallel::Run;
use sdfast::scenario::{
    evaluate, evaluate_tasks, evaluate_tasks_with, markov_monte_carlo, monte_carlo, plan,
    plan_tasks, scenario_rows, Chain, Costs, Draws, HistSpec, Kernel, Problem, Stats,
};

fn setup(m: usize, commands: &[usize]) -> (Problem, Costs) {
    let starts: Vec<usize> = (0..m).collect();
    let p = Problem::new(m, commands, &starts).unwrap();
    // Two cost sets: distinct costs, and one with zeros (pathological scenarios).
    let a: Vec<f64> = (0..m * m).map(|i| ((i * 7919) % 13) as f64 + 1.0).collect();
    let b: Vec<f64> = (0..m * m)
        .map(|i| if i % 3 == 0 { 0.0 } else { (i % 5) as f64 })
        .collect();
    let c0: Vec<f64> = (0..2 * m).map(|i| (i % 4) as f64 + 0.5).collect();
    let costs = Costs::new(2, m, &[a, b].concat(), &c0).unwrap();
    (p, costs)
}

const HIST: HistSpec = HistSpec {
    lo: -2.0,
    hi: 1.0,
    bins: 30,
};

#[test]
fn counts_are_exact() {
    let p = Problem::new(
        7,
        &[0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6],
        &[0, 1, 2, 3, 4, 5, 6],
    )
    .unwrap();
    assert_eq!(p.count(), Some(681_080_400));
    let p = Problem::new(3, &[0, 1, 2], &[0, 1, 2]).unwrap();
    assert_eq!(p.count(), Some(18));
    let big: Vec<usize> = (0..40).collect();
    assert_eq!(Problem::new(40, &big, &[0]).unwrap().count(), None); // 40! overflows u128
}

#[test]
fn every_plan_gives_the_same_statistics_as_the_rows() {
    let (p, c) = setup(5, &[0, 0, 1, 2, 2, 3, 4, 4]);
    let (starts, _, tps) = scenario_rows(&p, &c);
    assert_eq!(starts.len() as u128, p.count().unwrap());
    let one = evaluate_tasks(&p, &c, &plan(&p, 1), &HIST).unwrap();
    for min_tasks in [7, 100, 10_000] {
        let other = evaluate_tasks(&p, &c, &plan(&p, min_tasks), &HIST).unwrap();
        for (a, b) in one.iter().zip(&other) {
            assert_eq!(a.count, b.count);
            assert_eq!(a.pathological, b.pathological);
            assert_eq!(a.hist, b.hist);
            assert!((a.tp_sum - b.tp_sum).abs() <= 1e-9 * a.tp_sum);
        }
    }
    for (k, st) in one.iter().enumerate() {
        let tp: Vec<f64> = tps.chunks(2).map(|r| r[k]).collect();
        let sum: f64 = tp.iter().sum();
        assert!((st.tp_sum - sum).abs() <= 1e-9 * sum);
        assert_eq!(st.tp_min, tp.iter().cloned().fold(f64::INFINITY, f64::min));
        assert_eq!(
            st.pathological,
            tp.iter().filter(|&&t| t == 0.0).count() as u64
        );
        assert_eq!(st.hist.iter().sum::<u64>(), st.count - st.pathological);
    }
}

#[test]
fn monte_carlo_is_reproducible_and_close() {
    let (p, c) = setup(4, &[0, 1, 1, 2, 3, 3]);
    let exact = evaluate_tasks(&p, &c, &plan(&p, 1), &HIST).unwrap();
    let draws = Draws {
        samples: 100_000,
        seed: 42,
    };
    let a = monte_carlo(&p, &c, &HIST, draws, Run::threads(None)).unwrap();
    assert_eq!(
        a,
        monte_carlo(&p, &c, &HIST, draws, Run::threads(Some(1))).unwrap()
    );
    let mean = |s: &sdfast::scenario::Stats| s.tp_sum / s.count as f64;
    assert!((mean(&a[0]) - mean(&exact[0])).abs() < 0.05 * mean(&exact[0]));
    let m = c.mean_tp(&p);
    assert!((m[0] - mean(&exact[0])).abs() <= 1e-9 * m[0]);
}

#[test]
fn bad_problems_are_errors() {
    assert!(Problem::new(2, &[0, 2], &[0])
        .unwrap_err()
        .to_string()
        .contains("commands: formation 3"));
    assert!(Problem::new(2, &[], &[0]).is_err());
    assert!(Costs::new(1, 2, &[1.0, -1.0, 0.0, 0.0], &[0.0, 0.0])
        .unwrap_err()
        .to_string()
        .contains("costs"));
    assert!(Speeds::new(20.0, 20.0, None)
        .unwrap_err()
        .to_string()
        .starts_with("max_speed"));
    assert!(Speeds::new(5.0, 20.0, Some(0.0))
        .unwrap_err()
        .to_string()
        .starts_with("acceleration"));
    let s = Speeds::new(5.0, 20.0, None).unwrap();
    assert_eq!(s.move_time(&[0.0, 0.0]), 0.0);
    assert!((s.move_time(&[150.0, 0.0]) - 10.0).abs() < 1e-12);
}

/// Approach 2 as a matrix whose rows all equal the standby vector is the vector case; the
/// exhaustive run goes through the tail tables (L = 7) and agrees with the row-by-row sums.
#[test]
fn paired_costs_reduce_to_the_vector_case() {
    let m = 4;
    let commands = [0, 0, 1, 2, 3, 3, 1];
    let starts: Vec<usize> = (0..m).collect();
    let p = Problem::new(m, &commands, &starts).unwrap();
    let trans: Vec<f64> = (0..m * m).map(|i| ((i * 31) % 11) as f64 + 0.5).collect();
    let c0: Vec<f64> = (0..m).map(|b| b as f64 + 1.0).collect();
    let rows: Vec<f64> = (0..m).flat_map(|_| c0.clone()).collect();
    let vector = Costs::new(1, m, &trans, &c0).unwrap();
    let paired = Costs::paired(1, m, &trans, &rows).unwrap();
    assert!(paired.is_paired() && paired.width() == 2 && paired.k() == 1);
    let tasks = plan(&p, 8);
    let a = &evaluate_tasks(&p, &vector, &tasks, &HIST).unwrap()[0];
    let b = &evaluate_tasks(&p, &paired, &tasks, &HIST).unwrap()[0];
    assert_eq!(a.count, b.count);
    assert!((a.t0_mean() - b.t0_mean()).abs() < 1e-9 && b.t0_min == b.t0_max);
    assert!((a.delta_sum() - b.delta_sum()).abs() < 1e-9 * a.count as f64);
    assert!((a.delta_min() - b.delta_min()).abs() < 1e-12);
    assert!((a.delta_max() - b.delta_max()).abs() < 1e-12);
    assert_eq!(a.hist, b.hist);
    assert_eq!(a.faster, b.faster);
    // Rows: t_p then t_0 per scenario; means match the transition-count formula.
    let (_, _, vals) = scenario_rows(&p, &paired);
    let n = vals.len() / 2;
    let mean_t0 = vals.chunks(2).map(|r| r[1]).sum::<f64>() / n as f64;
    let means = paired.mean_tp(&p);
    assert!((means[1] - mean_t0).abs() < 1e-9 && (means[1] - a.t0).abs() < 1e-9);
    assert!(Costs::paired(1, m, &trans, &c0).is_err());
}

#[test]
fn markov_monte_carlo_is_reproducible_and_checks_its_input() {
    let m = 3;
    let t = [0.2, 0.5, 0.3, 0.5, 0.2, 0.3, 0.4, 0.4, 0.2];
    let trans: Vec<f64> = (0..m * m).map(|i| (i % 4) as f64).collect();
    let c = Costs::paired(1, m, &trans, &vec![1.0; m * m]).unwrap();
    let chains = |c: &Costs, transition: &[f64], start, steps, samples, seed| {
        let chain = Chain {
            transition,
            start,
            steps,
        };
        let draws = Draws { samples, seed };
        markov_monte_carlo(c, &chain, &HIST, draws, Run::threads(None))
    };
    let a = chains(&c, &t, 0, 5, 40_000, 9).unwrap();
    assert_eq!(a, chains(&c, &t, 0, 5, 40_000, 9).unwrap());
    assert_eq!(a[0].count, 40_000);
    // Approach 2 costs 1 per command: t_0 = 5 in every chain.
    assert!(a[0].t0_min == 5.0 && a[0].t0_max == 5.0);
    let bad_row = [0.2, 0.5, 0.4, 0.5, 0.2, 0.3, 0.4, 0.4, 0.2];
    assert!(chains(&c, &bad_row, 0, 5, 10, 0).is_err());
    assert!(chains(&c, &t, 3, 5, 10, 0).is_err());
    assert!(chains(&c, &t, 0, 0, 10, 0).is_err());
    let vector = Costs::new(1, m, &trans, &[1.0; 3]).unwrap();
    assert!(chains(&vector, &t, 0, 5, 10, 0).is_err());
    // A zero-probability formation is never drawn: from 0 only 1 follows, from 1 only 0.
    let flip = [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let s = chains(&c, &flip, 0, 4, 1000, 1).unwrap();
    let expected = trans[1] + trans[3] + trans[1] + trans[3];
    assert!(s[0].tp_min == expected && s[0].tp_max == expected);
}

#[test]
fn results_do_not_depend_on_threads_or_chunks() {
    // Over 10^7 scenarios: the run goes in chunks, the plan has thousands of tasks.
    let (p, c) = setup(6, &[0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 4, 5]);
    assert!(p.count().unwrap() > 10_000_000);
    let serial = evaluate(&p, &c, &HIST, Run::threads(Some(1))).unwrap();
    assert_eq!(serial, evaluate(&p, &c, &HIST, Run::threads(None)).unwrap());
    assert_eq!(
        serial,
        evaluate(&p, &c, &HIST, Run::threads(Some(3))).unwrap()
    );
    assert_eq!(
        serial,
        evaluate_tasks(&p, &c, &plan_tasks(&p), &HIST).unwrap()
    );
    // Monte Carlo above one progress step (2^22 draws).
    let samples = (1 << 22) + 12_345;
    let a = monte_carlo(
        &p,
        &c,
        &HIST,
        Draws { samples, seed: 3 },
        Run::threads(Some(1)),
    )
    .unwrap();
    assert_eq!(
        a,
        monte_carlo(
            &p,
            &c,
            &HIST,
            Draws { samples, seed: 3 },
            Run::threads(Some(2))
        )
        .unwrap()
    );
    assert_eq!(a[0].count, samples);
}

#[test]
fn progress_sees_every_chunk_and_can_stop_the_run() {
    let (p, c) = setup(6, &[0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 4, 5]);
    let total = p.count().unwrap() as u64;
    let mut seen = vec![];
    let mut record = |done: u64, all: u64| {
        seen.push((done, all));
        true
    };
    evaluate(&p, &c, &HIST, Run::with_progress(None, &mut record)).unwrap();
    assert!(seen.len() > 10 && seen.iter().all(|&(_, a)| a == total));
    assert!(seen.windows(2).all(|w| w[0].0 < w[1].0));
    assert_eq!(seen.last(), Some(&(total, total)));
    let err = evaluate(&p, &c, &HIST, Run::with_progress(None, &mut |_, _| false)).unwrap_err();
    assert_eq!(err.argument, "progress");
}

#[test]
fn pieces_folded_in_order_equal_the_whole_run_and_survive_encoding() {
    use sdfast::scenario::{fold_pieces, plan_pieces, run_piece, Mode, Stats};
    let p = Problem::new(4, &[0, 0, 1, 2, 3, 3, 1, 2], &[0, 1, 2, 3]).unwrap();
    let k = 3;
    let trans: Vec<f64> = (0..k * 16).map(|i| ((i * 37) % 11) as f64 + 0.5).collect();
    let standby: Vec<f64> = (0..k * 4).map(|i| ((i * 13) % 7) as f64 + 0.25).collect();
    let c = Costs::new(k, 4, &trans, &standby).unwrap();
    let draws = Draws {
        samples: 100_000,
        seed: 9,
    };
    for mode in [Mode::Exhaustive, Mode::Sampled(draws)] {
        let whole = match mode {
            Mode::Exhaustive => evaluate(&p, &c, &HIST, Run::threads(None)).unwrap(),
            Mode::Sampled(d) => monte_carlo(&p, &c, &HIST, d, Run::threads(None)).unwrap(),
        };
        // The local run is one piece here; many small pieces keep every count exact.
        let pieces = plan_pieces(&p, mode, 1_000).unwrap();
        assert!(pieces.len() > 3, "{}", pieces.len());
        let parts: Vec<Vec<Stats>> = pieces
            .iter()
            .map(|&piece| {
                let s = run_piece(&p, &c, &HIST, mode, piece, Run::threads(Some(1))).unwrap();
                Stats::decode(&Stats::encode(&s), &HIST).unwrap()
            })
            .collect();
        let merged = fold_pieces(&parts).unwrap();
        for (a, b) in merged.iter().zip(&whole) {
            assert_eq!(a.count, b.count);
            assert_eq!(a.hist, b.hist);
            assert_eq!((a.tp_min, a.tp_max), (b.tp_min, b.tp_max));
            assert!((a.tp_sum - b.tp_sum).abs() <= 1e-12 * b.tp_sum);
        }
        let one = plan_pieces(&p, mode, u64::MAX).unwrap();
        assert_eq!(one.len(), 1);
        let s = run_piece(&p, &c, &HIST, mode, one[0], Run::threads(None)).unwrap();
        assert_eq!(fold_pieces(&[s]).unwrap(), whole);
    }
    assert!(Stats::decode(b"SDFS1junk", &HIST).is_err());
    assert!(plan_pieces(&p, Mode::Exhaustive, 0).is_err());
}

/// The columns kernel gives the scalar kernel's bits on every task of the plan; the scalar
/// statistics.
fn kernels_agree(p: &Problem, c: &Costs, h: &HistSpec, case: &str) -> Vec<Stats> {
    let tasks = plan_tasks(p);
    let scalar = evaluate_tasks_with(p, c, &tasks, h, Kernel::Scalar).unwrap();
    let columns = evaluate_tasks_with(p, c, &tasks, h, Kernel::Columns).unwrap();
    assert_eq!(Stats::encode(&scalar), Stats::encode(&columns), "{case}");
    scalar
}

#[test]
fn columns_kernel_shortcuts_give_the_scalar_bits() {
    // Runs of tails whose bins span none
    // to many (from one bin to 2000, more than get bin starts), reach the underflow, the last
    // bin and the overflow or stay inside, with scales up to 1e15 per unit of Delta (positions
    // a fraction of a bin off); sets with t_0 = 0 (Delta = 1), and costs spread narrowly
    // (runs in one bin) or widely.
    let mut rng = StdRng::seed_from_u64(29);
    // Bins' starts (the counted runs) are found for runs of 2^16 scenarios per bin: the
    // coarse histograms take that path here.
    let windows = [
        (-1.0, 1.0, 1),
        (-1.0, 1.0, 4),
        (0.2, 0.8, 6),
        (-1.0, 1.0, 20),
        (-1.0, 1.0, 40),
        (-3.0, 0.5, 40),
        (0.0, 0.9, 2000),
        (0.3, 0.3 + 1e-12, 1000),
        (-0.5, 0.5, 100),
    ];
    // Four commands left (runs of up to 24), and five for the larger problem (up to 120).
    let problems = [
        (7, vec![0, 0, 1, 1, 2, 3, 4, 5, 6]),
        (5, vec![0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4]),
    ];
    for (case, &(lo, hi, bins)) in windows.iter().enumerate() {
        for (spread, (m, commands)) in [0.01, 1.0, 20.0].into_iter().zip(problems.iter().cycle()) {
            let m = *m;
            let starts: Vec<usize> = (0..m).collect();
            let p = Problem::new(m, commands, &starts).unwrap();
            let k = rng.random_range(2..=12);
            let mut cost = || 10.0 + spread * rng.random_range(0.0..1.0);
            let trans: Vec<f64> = (0..k * m * m).map(|_| cost()).collect();
            // Set 0 has t_0 = 0 (Delta = 1); the others a Delta near 1/2, or below the
            // histogram (standby costs far above the moves) for one set in three.
            let standby: Vec<f64> = (0..k * m)
                .map(|i| match (i / m) % 3 {
                    _ if i < m => 0.0,
                    1 => 60.0 + spread * rng.random_range(0.0..3.0),
                    _ => 0.5 * (10.0 + spread * rng.random_range(0.0..1.0)),
                })
                .collect();
            let c = Costs::new(k, m, &trans, &standby).unwrap();
            let h = HistSpec { lo, hi, bins };
            kernels_agree(
                &p,
                &c,
                &h,
                &format!("case {case}, spread {spread}, K = {k}"),
            );
        }
    }
}

#[test]
fn columns_kernel_gives_the_scalar_bits() {
    // K = 1..12 (whole groups of four and remainders), 17 and 20 (no tail table), M = 24 (no
    // tail table either), sets with zero costs (pathological scenarios), histograms that
    // scenarios under- and overflow, and one whose bins are 1e-9 wide.
    let mut rng = StdRng::seed_from_u64(17);
    let ks = (1..=12).chain([17, 20]);
    for (case, k) in ks.chain([3, 5, 9]).enumerate() {
        let m = if case >= 14 {
            24
        } else {
            rng.random_range(2..=5)
        };
        let len = if m == 24 { 4 } else { rng.random_range(2..=8) };
        let commands: Vec<usize> = (0..len).map(|i| i % m).collect();
        let starts: Vec<usize> = (0..m).collect();
        let p = Problem::new(m, &commands, &starts).unwrap();
        let mut cost = |zero: bool| {
            if zero || rng.random_bool(0.1) {
                0.0
            } else {
                rng.random_range(0.0..100.0)
            }
        };
        let trans: Vec<f64> = (0..k * m * m).map(|i| cost(i / (m * m) == 1)).collect();
        let standby: Vec<f64> = (0..k * m).map(|_| cost(false)).collect();
        let c = Costs::new(k, m, &trans, &standby).unwrap();
        let h = match case % 3 {
            0 => HistSpec {
                lo: -1.0,
                hi: 1.0,
                bins: 40,
            },
            1 => HistSpec {
                lo: -0.2,
                hi: 0.3,
                bins: 7,
            },
            _ => HistSpec {
                lo: 0.1,
                hi: 0.1 + 1e-7,
                bins: 100,
            },
        };
        let scalar = kernels_agree(&p, &c, &h, &format!("K = {k}, M = {m}, H = {commands:?}"));
        assert!(scalar.iter().all(|s| s.count == p.count().unwrap() as u64));
    }
}

#[test]
fn sampled_pieces_cover_every_chunk_in_order_without_listing_them() {
    use sdfast::scenario::{plan_pieces, Mode};
    let p = Problem::new(4, &[0, 0, 1, 2, 3, 3, 1, 2], &[0, 1, 2, 3]).unwrap();
    let chunk = 1u64 << 14;
    for (samples, per_piece) in [
        (1, 1),
        (chunk, 1),
        (chunk + 1, chunk),
        (10 * chunk - 3, 3 * chunk + 1),
        (100_000, 1_000),
        (1 << 40, 1 << 30),
    ] {
        let mode = Mode::Sampled(Draws { samples, seed: 1 });
        let pieces = plan_pieces(&p, mode, per_piece).unwrap();
        let chunks = samples.div_ceil(chunk) as usize;
        assert_eq!(pieces[0].first, 0);
        assert_eq!(pieces.last().unwrap().last, chunks);
        for w in pieces.windows(2) {
            assert_eq!(w[0].last, w[1].first);
            // Every piece but the last holds at least `per_piece` draws, and one chunk less
            // would not.
            let full = (w[0].last - w[0].first) as u64;
            assert!(full * chunk >= per_piece && (full - 1) * chunk < per_piece);
        }
    }
    // 10^14 draws in pieces of 10^8: a million pieces, planned at once (no list of chunks).
    let huge = Mode::Sampled(Draws {
        samples: 100_000_000_000_000,
        seed: 1,
    });
    let pieces = plan_pieces(&p, huge, 100_000_000).unwrap();
    let per = 100_000_000u64.div_ceil(chunk);
    assert_eq!(
        pieces.len() as u64,
        100_000_000_000_000u64.div_ceil(chunk).div_ceil(per)
    );
    assert!(pieces.len() > 900_000);
    let err = plan_pieces(&p, huge, 1).unwrap_err();
    assert_eq!(err.argument, "tasks");
}
