//! The core never panics, whatever finite or non-finite numbers it is given: every call ends
//! in a result or an error (proptest, without Python).

use proptest::prelude::*;
use sdfast::assign::{assign_batch, Objective};
use sdfast::kinematics::{fly_batch, simulate_switches, Guidance, Model, State};
use sdfast::median::{geometric_median_batch, Options, Sets, Weights};
use sdfast::motion::Speeds;
use sdfast::parallel::{Run, Stop};
use sdfast::scenario::{evaluate, Costs, HistSpec, Problem};

/// Any f64: ordinary numbers, and the edges drawn often.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1e3..1e3f64,
        1 => prop::num::f64::ANY,
        1 => prop::sample::select(vec![
            0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE, 5e-324,
            1e300, -1e300, f64::MAX, 1e154, 1e-154,
        ]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn median_batches(m in 1usize..6, d in 1usize..4, sets in 1usize..3, seed in prop::collection::vec(any_f64(), 80)) {
        let points: Vec<f64> = seed.iter().cycle().take(sets * m * d).copied().collect();
        let weights: Vec<f64> = seed.iter().rev().cycle().take(sets * m).copied().collect();
        let (mut x, mut seg) = (vec![0.0; sets * d], vec![0.0; sets * 2 * d]);
        let sets_ = Sets { points: &points, weights: Weights::PerSet(&weights), m, d };
        let _ = geometric_median_batch(sets_, &Options { tol: 1e-10, max_iter: 200, closed_form: true }, &mut x, &mut seg, Run::threads(Some(1)));
    }

    #[test]
    fn the_engine(m in 1usize..4, commands in prop::collection::vec(0usize..4, 1..7), costs in prop::collection::vec(any_f64(), 32)) {
        if let Ok(p) = Problem::new(m, &commands, &(0..m).collect::<Vec<_>>()) {
            let trans: Vec<f64> = costs.iter().cycle().take(m * m).copied().collect();
            let standby: Vec<f64> = costs.iter().rev().cycle().take(m).copied().collect();
            if let Ok(c) = Costs::new(1, m, &trans, &standby) {
                let _ = evaluate(&p, &c, &HistSpec { lo: -1.0, hi: 1.0, bins: 8 }, Run::threads(Some(1)));
            }
        }
    }

    #[test]
    fn the_integrator(dt in any_f64(), delay in any_f64(), omega in any_f64(), v in any_f64(), u in prop::collection::vec(any_f64(), 0..20)) {
        let model = Model { dt, delay, omega_max: omega, v_min: 0.0, v_max: f64::INFINITY, accel_max: f64::INFINITY };
        let n = u.len();
        let mut out = vec![0.0; 3 * (n + 1)];
        let _ = fly_batch(&model, &[State::new(0.0, 0.0, 0.0, v)], &u, &[v], &[], &mut out, Stop::never());
    }

    #[test]
    fn simulated_switches(dt in 0.01..1.0f64, delay in any_f64(), omega in any_f64(), limit in any_f64(), target in prop::collection::vec(any_f64(), 2)) {
        let model = Model { dt, delay, omega_max: omega, v_min: 0.0, v_max: 30.0, accel_max: f64::INFINITY };
        let g = Guidance { leader_speed: 5.0, heading_gain: 1.0, speed_gain: 0.1, arrival_radius: 1.0, time_limit: limit.abs().min(50.0) };
        let _ = simulate_switches(&model, &g, &[0.0, 0.0], &target, false, Stop::never());
    }

    #[test]
    fn assignments(n in 1usize..6, pts in prop::collection::vec(any_f64(), 24), vl in any_f64(), vm in any_f64()) {
        if let Ok(speeds) = Speeds::new(vl, vm, None) {
            let a: Vec<f64> = pts.iter().cycle().take(2 * n).copied().collect();
            let b: Vec<f64> = pts.iter().rev().cycle().take(2 * n).copied().collect();
            for objective in [Objective::Bottleneck, Objective::Sum, Objective::Capt] {
                let _ = assign_batch(&a, &b, (n, 2), &speeds, objective, Run::threads(Some(1)));
            }
        }
    }
}
