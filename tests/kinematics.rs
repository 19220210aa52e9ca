//! The integrator on its own: closed forms and step splitting.

use sdfast::kinematics::{advance, fly, simulate_switch, Guidance, Model, State};
use sdfast::parallel::Stop;

fn model(delay: f64) -> Model {
    Model {
        dt: 0.01,
        delay,
        omega_max: 1.0,
        v_min: 0.0,
        v_max: 50.0,
        accel_max: f64::INFINITY,
    }
}

#[test]
fn constant_turn_rate_is_a_circle_and_acceleration_integrates_exactly() {
    let mut s = State::new(0.0, 0.0, 0.0, 20.0);
    for _ in 0..1000 {
        s = advance(&s, 0.1, 0.0, 0.01);
    }
    assert!(((s.x).hypot(s.y - 200.0) - 200.0).abs() < 1e-9);
    // Straight line at constant acceleration: x = v t + a t^2 / 2.
    let s = advance(&State::new(0.0, 0.0, 0.0, 10.0), 0.0, 2.0, 3.0);
    assert!((s.x - (30.0 + 9.0)).abs() < 1e-12 && s.y.abs() < 1e-12 && (s.v - 16.0).abs() < 1e-12);
    // Turning while accelerating: one big step equals many small ones.
    let big = advance(&State::new(0.0, 0.0, 0.3, 10.0), 0.7, 1.5, 2.0);
    let mut small = State::new(0.0, 0.0, 0.3, 10.0);
    for _ in 0..2000 {
        small = advance(&small, 0.7, 1.5, 0.001);
    }
    assert!((big.x - small.x).abs() < 1e-9 && (big.y - small.y).abs() < 1e-9);
}

#[test]
fn fractional_delay_shifts_the_turn() {
    let u: Vec<f64> = (0..100).map(|k| if k < 50 { 0.0 } else { 0.5 }).collect();
    let v = vec![20.0; 100];
    let mut out = vec![0.0; 3 * 101];
    fly(
        &model(0.123),
        State::new(0.0, 0.0, 0.0, 20.0),
        &u,
        &v,
        &[],
        &mut out,
        Stop::never(),
    )
    .unwrap();
    for k in 0..=100 {
        let t = k as f64 * 0.01;
        let expected = (t - 0.5 - 0.123).max(0.0) * 0.5;
        assert!((out[3 * k + 2] - expected).abs() < 1e-12, "{k}");
    }
}

#[test]
fn guided_switch_arrives_near_the_straight_line_time() {
    let g = Guidance {
        leader_speed: 5.0,
        heading_gain: 100.0,
        speed_gain: 100.0,
        arrival_radius: 0.5,
        time_limit: 500.0,
    };
    let m = Model {
        dt: 0.005,
        delay: 0.0,
        omega_max: 100.0,
        v_min: 5.0,
        v_max: 20.0,
        accel_max: f64::INFINITY,
    };
    let r = simulate_switch(&m, &g, [0.0, 1000.0], [1000.0, 0.0], false, Stop::never()).unwrap();
    let t = r.arrival.unwrap();
    assert!((t - 87.5702).abs() < 0.5, "{t}");
}
