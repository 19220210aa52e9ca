//! The integrator on its own: closed forms and step splitting.

use sdfast::kinematics::{
    advance, fly, fly_kept_batch, simulate_switch, Guidance, Kept, Model, State,
};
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

#[test]
fn kept_states_are_the_whole_flights_rows_and_its_parts_of_steps() {
    let m = model(0.0137);
    let n = 300;
    let u: Vec<f64> = (0..2 * n)
        .map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0)
        .collect();
    let starts = [
        State::new(0.0, 0.0, 0.3, 20.0),
        State::new(5.0, -3.0, -1.0, 12.0),
    ];
    let v = [20.0, 15.0];
    let mut full = vec![0.0; 2 * 3 * (n + 1)];
    for (i, s0) in starts.iter().enumerate() {
        let rows = &mut full[i * 3 * (n + 1)..(i + 1) * 3 * (n + 1)];
        fly(
            &m,
            *s0,
            &u[i * n..(i + 1) * n],
            &v[i..i + 1],
            &[],
            rows,
            Stop::never(),
        )
        .unwrap();
    }
    // Every 7th step and the end, at step boundaries: the same bits.
    let steps: Vec<usize> = (0..=n).step_by(7).chain([n]).collect();
    let into = vec![0.0; steps.len()];
    let kept = Kept {
        steps: &steps,
        into: &into,
    };
    let mut out = vec![0.0; 2 * 3 * steps.len()];
    fly_kept_batch(&m, &starts, &u, &v, &[], &kept, &mut out, Stop::never()).unwrap();
    for i in 0..2 {
        for (j, &k) in steps.iter().enumerate() {
            let want = &full[i * 3 * (n + 1) + 3 * k..i * 3 * (n + 1) + 3 * k + 3];
            assert_eq!(
                &out[i * 3 * steps.len() + 3 * j..i * 3 * steps.len() + 3 * j + 3],
                want
            );
        }
    }
    // A part of a step, on either side of the delayed command's switch, then the rest of the
    // step: the step's end (two flights of the same model, cut in different places).
    for r in [0.002, 0.0037, 0.009] {
        let steps = [41usize];
        let into = [r];
        let kept = Kept {
            steps: &steps,
            into: &into,
        };
        let mut part = vec![0.0; 6];
        fly_kept_batch(&m, &starts, &u, &v, &[], &kept, &mut part, Stop::never()).unwrap();
        let at = State::new(full[3 * 41], full[3 * 41 + 1], full[3 * 41 + 2], 20.0);
        let mid = State::new(part[0], part[1], part[2], 20.0);
        let (early, late) = (u[41 - 2].clamp(-1.0, 1.0), u[41 - 1].clamp(-1.0, 1.0));
        // dt = 0.01, delay 0.0137: in step 41 the UAV turns at u[39] for 0.0037 s, then u[40].
        let direct = if r <= 0.0037 {
            advance(&at, early, 0.0, r)
        } else {
            advance(&advance(&at, early, 0.0, 0.0037), late, 0.0, r - 0.0037)
        };
        assert!((mid.x - direct.x).abs() < 1e-12 && (mid.y - direct.y).abs() < 1e-12);
        assert!((mid.psi - direct.psi).abs() < 1e-12);
    }
    // Out of the flight, or descending: refused by name.
    let steps = [5usize, 3];
    let into = [0.0, 0.0];
    let mut two = vec![0.0; 12];
    let err = fly_kept_batch(
        &m,
        &starts,
        &u,
        &v,
        &[],
        &Kept {
            steps: &steps,
            into: &into,
        },
        &mut two,
        Stop::never(),
    );
    assert_eq!(err.unwrap_err().argument, "keep");
}
