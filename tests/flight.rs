//! The aircraft model's plans: flown by the kinematic model's closed form, they reach the
//! moving slot; their bounds hold across envelopes; closed forms and Dubins agree.

use dubins_paths::f64::DubinsPath;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sdfast::flight::speed::Rates;
use sdfast::flight::{fly_segments, fly_segments_from, Aircraft, Plan, StartState};
use sdfast::turn::Heading;

#[derive(Clone, Copy, Debug)]
struct Env {
    vl: f64,
    vmax: f64,
    vmin: f64,
    accel: Option<f64>,
    omega: f64,
    delay: f64,
    climb: Option<f64>,
}

impl Env {
    fn aircraft(&self, heading: Heading) -> Aircraft {
        Aircraft::new(
            self.vl,
            self.vmax,
            Some(self.vmin),
            self.accel,
            self.omega,
            self.delay,
            self.climb,
            heading,
        )
        .unwrap()
    }
}

/// The least-time straight profile's duration for a leader-frame `shift` from and to the
/// leader's speed.
fn straight_time(env: &Env, shift: f64) -> f64 {
    let rates = Rates {
        min: env.vmin,
        max: env.vmax,
        up: env.accel,
        down: env.accel,
    };
    rates
        .straight(env.vl, env.vl, shift, env.vl)
        .unwrap()
        .duration()
}

const FIXED_WING: Env = Env {
    vl: 15.0,
    vmax: 25.0,
    vmin: 12.0,
    accel: Some(2.0),
    omega: 0.5,
    delay: 0.2,
    climb: Some(3.0),
};

/// Fly the plan and check it: in the envelope, no turn before the delay, at the slot.
fn check_flight(env: &Env, ac: &Aircraft, heading: Heading, d: &[f64], plan: &Plan) {
    let v0 = ac.slot_speed();
    let f = fly_segments(&plan.segments, env.vl, v0);
    let total: f64 = plan.segments.iter().map(|s| s[3]).sum();
    let scale = 1.0 + d.iter().map(|x| x.abs()).sum::<f64>();
    assert!(
        (total - plan.time).abs() <= 1e-9 * (1.0 + plan.time),
        "{d:?}: {total} vs {}",
        plan.time
    );
    assert!(
        (f.x - d[0]).abs() <= 1e-6 * scale,
        "{d:?}: x {} {plan:?}",
        f.x
    );
    assert!(
        (f.y - d[1]).abs() <= 1e-6 * scale,
        "{d:?}: y {} {plan:?}",
        f.y
    );
    if d.len() == 3 {
        assert!((f.z - d[2]).abs() <= 1e-6 * scale, "{d:?}: z {}", f.z);
    }
    assert!(
        f.min_speed >= env.vmin - 1e-9 && f.max_speed <= env.vmax + 1e-9,
        "{d:?}: speeds {f:?}"
    );
    assert!(f.max_turn <= env.omega * (1.0 + 1e-12), "{d:?}");
    if let Some(c) = env.climb {
        assert!(f.max_climb <= c * (1.0 + 1e-12), "{d:?}");
    }
    assert!(
        f.first_turn >= env.delay * (1.0 - 1e-12),
        "{d:?}: turned at {}",
        f.first_turn
    );
    assert!(
        plan.segments.len() <= sdfast::flight::MAX_PIECES,
        "{d:?}: {plan:?}"
    );
    for s in &plan.segments {
        // Zero-duration pieces are jumps, only where the model has no limit.
        if s[3] == 0.0 {
            assert!(
                (s[1] == 0.0 || env.accel.is_none()) && (s[2] == 0.0 || env.climb.is_none()),
                "{d:?}: {s:?}"
            );
            assert!(s[0] == 0.0, "{d:?}: {s:?}");
        }
        if let Some(a) = env.accel {
            assert!(
                s[1].abs() <= a * (1.0 + 1e-12) || s[3] == 0.0,
                "{d:?}: {s:?}"
            );
        }
    }
    if heading == Heading::Matched {
        let turns = (f.psi / std::f64::consts::TAU).round();
        assert!(
            (f.psi - turns * std::f64::consts::TAU).abs() <= 1e-9,
            "{d:?}: heading {}",
            f.psi
        );
        assert!(
            (f.speed - v0).abs() <= 1e-9 * v0.max(1.0),
            "{d:?}: speed {}",
            f.speed
        );
    }
    assert!(plan.bound <= plan.time && plan.bound >= 0.0);
}

fn env_strategy() -> impl Strategy<Value = Env> {
    (
        0.0..20.0f64,
        1.05..2.0f64,
        0.3..1.0f64,
        prop::option::of(0.5..5.0f64),
        0.1..1.5f64,
        0.0..0.5f64,
        prop::option::of(0.5..5.0f64),
        any::<bool>(),
    )
        .prop_map(|(vl, kmax, kmin, accel, omega, delay, climb, hold)| {
            let vmax = (vl + 1.0) * kmax + 1.0;
            // Half of the envelopes let the UAV hold its slot (min_speed <= V_l).
            let vmin = if hold {
                (vl * kmin).min(vmax)
            } else {
                vl.min(vmax) * kmin.sqrt()
            };
            Env {
                vl,
                vmax,
                vmin,
                accel,
                omega,
                delay,
                climb,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, rng_seed: RngSeed::Fixed(27), ..ProptestConfig::default() })]

    #[test]
    fn every_plan_flies(env in env_strategy(), x in -120.0..120.0f64, y in -120.0..120.0f64,
                        z in -30.0..30.0f64, three in any::<bool>(), matched in any::<bool>()) {
        let heading = if matched { Heading::Matched } else { Heading::Free };
        let ac = env.aircraft(heading);
        let d: Vec<f64> = if three { vec![x, y, z] } else { vec![x, y] };
        match ac.plan(&d) {
            Ok(plan) => check_flight(&env, &ac, heading, &d, &plan),
            // The one refusal: a climb outlasting the switch with the leader outside the
            // envelope (no state that holds the slot).
            Err(e) => prop_assert!(three && env.vl < env.vmin, "{e}"),
        }
    }

    #[test]
    fn a_bigger_envelope_never_costs_time(env in env_strategy(), x in -80.0..80.0f64,
                                          y in -80.0..80.0f64, matched in any::<bool>()) {
        // Every plan of the smaller envelope is flyable in the bigger one: the bigger one's
        // bound must not exceed it.
        let heading = if matched { Heading::Matched } else { Heading::Free };
        let small = env.aircraft(heading);
        let big = Env {
            vmax: env.vmax * 1.2,
            vmin: env.vmin * 0.8,
            accel: env.accel.map(|a| a * 1.5),
            omega: env.omega * 1.3,
            delay: env.delay * 0.5,
            ..env
        }
        .aircraft(heading);
        let p_small = small.plan(&[x, y]).unwrap();
        let p_big = big.plan(&[x, y]).unwrap();
        prop_assert!(p_big.bound <= p_small.time * (1.0 + 1e-9), "{} > {}", p_big.bound, p_small.time);
        prop_assert!(p_small.bound <= p_small.time);
    }

    #[test]
    fn straight_ahead_is_the_bang_bang_profile(d in 0.1..60.0f64, a in 0.5..4.0f64) {
        let env = Env { accel: Some(a), ..FIXED_WING };
        let plan = env.aircraft(Heading::Matched).plan(&[d, 0.0]).unwrap();
        // 2 sqrt(d / a) while the peak speed stays below max_speed, else with a cruise.
        let w = (a * d).sqrt();
        let expect = if w <= env.vmax - env.vl {
            2.0 * (d / a).sqrt()
        } else {
            let top = env.vmax - env.vl;
            2.0 * top / a + (d - top * top / a) / top
        };
        prop_assert!((plan.time - expect).abs() <= 1e-9 * expect, "{} vs {expect}", plan.time);
        // Nothing reaches a slot straight ahead faster: the bound is the same profile.
        prop_assert!(plan.bound >= expect * (1.0 - 0.02), "{} vs {expect}", plan.bound);
    }

    #[test]
    fn a_slot_behind_is_never_worse_than_slowing_down(d in 0.1..60.0f64, y in -1.0..1.0f64) {
        let env = FIXED_WING;
        let plan = env.aircraft(Heading::Matched).plan(&[-d, 0.0]).unwrap();
        let slow = straight_time(&env, -d);
        prop_assert!(plan.time <= slow * (1.0 + 1e-12));
        // and a small lateral offset does not make it jump
        let near = env.aircraft(Heading::Matched).plan(&[-d, y]).unwrap();
        prop_assert!((near.time - plan.time).abs() <= 1.0, "{} vs {}", near.time, plan.time);
    }

    #[test]
    fn no_jumps(x in -160.0..160.0f64, y in -160.0..160.0f64, dx in -0.5..0.5f64, dy in -0.5..0.5f64,
                matched in any::<bool>()) {
        // Free heading is continuous within two turning radii (50 m here); beyond, its plans
        // still jump by up to about 3 s (docs/model.md, "The aircraft model", limits).
        let heading = if matched { Heading::Matched } else { Heading::Free };
        let (x, y) = if matched { (x, y) } else { (x * 100.0 / 160.0 / 1.5, y * 100.0 / 160.0 / 1.5) };
        let ac = FIXED_WING.aircraft(heading);
        let a = ac.plan(&[x, y]).unwrap().time;
        let b = ac.plan(&[x + dx, y + dy]).unwrap().time;
        prop_assert!((a - b).abs() <= 1.0, "{a} vs {b} at ({x}, {y})");
    }

    #[test]
    fn classic_dubins(x in -100.0..100.0f64, y in -100.0..100.0f64, v in 5.0..30.0f64, omega in 0.1..1.0f64) {
        let env = Env { vl: 0.0, vmax: v, vmin: v, accel: None, omega, delay: 0.0, climb: None };
        let plan = env.aircraft(Heading::Matched).plan(&[x, y]).unwrap();
        let r = v / omega;
        let path = DubinsPath::shortest_from([0.0, 0.0, 0.0].into(), [x, y, 0.0].into(), r).unwrap();
        let expect = path.length() / v;
        prop_assert!((plan.time - expect).abs() <= 1e-9 * (1.0 + expect), "{} vs {expect}", plan.time);
    }
}

#[test]
fn fixed_wing_cases() {
    // The cases a fixed-wing team meets: a slot 5 m behind costs slowing 15 -> 12 -> 15 m/s,
    // one 5 m ahead the bang-bang profile, and 0.6 m to the side changes almost nothing.
    let ac = FIXED_WING.aircraft(Heading::Matched);
    let behind = ac.plan(&[-5.0, 0.0]).unwrap();
    let slow = straight_time(&FIXED_WING, -5.0);
    assert!(behind.time <= slow + 1e-12);
    let ahead = ac.plan(&[5.0, 0.0]).unwrap();
    assert!((ahead.time - 2.0 * 2.5f64.sqrt()).abs() < 1e-12);
    let side = ac.plan(&[5.0, 0.6]).unwrap();
    assert!(
        side.time - ahead.time < 0.5,
        "{} vs {}",
        side.time,
        ahead.time
    );
    for d in [
        [-5.0, 0.0],
        [5.0, 0.0],
        [5.0, 0.6],
        [0.0, 40.0],
        [-40.0, 40.0],
    ] {
        check_flight(
            &FIXED_WING,
            &ac,
            Heading::Matched,
            &d,
            &ac.plan(&d).unwrap(),
        );
    }
}

#[test]
fn a_zero_displacement_costs_nothing() {
    let p = FIXED_WING
        .aircraft(Heading::Matched)
        .plan(&[0.0, 0.0])
        .unwrap();
    assert_eq!((p.time, p.bound), (0.0, 0.0));
    assert!(p.segments.is_empty());
}

#[test]
fn bad_envelopes_are_refused_by_name() {
    let e = Aircraft::new(
        15.0,
        25.0,
        Some(30.0),
        None,
        0.5,
        0.0,
        None,
        Heading::Matched,
    )
    .unwrap_err();
    assert_eq!(e.argument, "min_speed");
    let e = Aircraft::new(
        15.0,
        25.0,
        None,
        None,
        f64::INFINITY,
        0.0,
        None,
        Heading::Matched,
    )
    .unwrap_err();
    assert_eq!(e.argument, "omega_max");
    let e = Aircraft::new(
        15.0,
        25.0,
        None,
        Some(-1.0),
        0.5,
        0.0,
        None,
        Heading::Matched,
    )
    .unwrap_err();
    assert_eq!(e.argument, "acceleration");
    let e = FIXED_WING
        .aircraft(Heading::Matched)
        .plan(&[f64::NAN, 0.0])
        .unwrap_err();
    assert_eq!(e.argument, "target");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, rng_seed: RngSeed::Fixed(41), ..ProptestConfig::default() })]

    #[test]
    fn plans_from_any_state_fly(env in env_strategy(), x in -120.0..120.0f64, y in -120.0..120.0f64,
                                psi in -3.2..3.2f64, frac in 0.0..1.0f64, matched in any::<bool>(),
                                slower in 0.4..1.0f64) {
        // Any heading and speed in the envelope, and slowing down slower than speeding up.
        let heading = if matched { Heading::Matched } else { Heading::Free };
        let mut ac = env.aircraft(heading);
        if let Some(a) = env.accel {
            ac = ac.with_deceleration(a * slower).unwrap();
        }
        let speed = env.vmin + frac * (env.vmax - env.vmin);
        let start = StartState { heading: psi, speed };
        let plan = ac.plan_from(&[x, y], &start).unwrap();
        let f = fly_segments_from(&plan.segments, env.vl, speed, psi);
        let scale = 1.0 + x.abs() + y.abs();
        prop_assert!((f.x - x).abs() <= 1e-6 * scale && (f.y - y).abs() <= 1e-6 * scale, "{f:?} {plan:?}");
        prop_assert!(f.min_speed >= env.vmin - 1e-9 && f.max_speed <= env.vmax + 1e-9, "{f:?}");
        prop_assert!(f.max_turn <= env.omega * (1.0 + 1e-12));
        prop_assert!(f.first_turn >= env.delay * (1.0 - 1e-12));
        let (up, down) = ac.rates();
        for s in plan.segments.iter().filter(|s| s[3] > 0.0) {
            prop_assert!(s[1] <= up.unwrap_or(0.0) * (1.0 + 1e-12) && -s[1] <= down.unwrap_or(0.0) * (1.0 + 1e-12), "{s:?}");
        }
        if matched {
            let turns = (f.psi / std::f64::consts::TAU).round();
            prop_assert!((f.psi - turns * std::f64::consts::TAU).abs() <= 1e-9, "{}", f.psi);
            prop_assert!((f.speed - ac.slot_speed()).abs() <= 1e-9 * ac.slot_speed().max(1.0));
        }
        prop_assert!(plan.bound <= plan.time && plan.bound >= 0.0);
    }
}
