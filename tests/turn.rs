//! Turn-aware move times: the paths fly to the moving slot, bound and are bounded by the
//! straight-line time, and agree with an independent Dubins implementation (`dubins_paths`)
//! when the leader stands still.

use dubins_paths::f64::DubinsPath;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use sdfast::motion::Speeds;
use sdfast::turn::{Heading, TurnPath, Turning};
use std::f64::consts::TAU;

fn turning(vl: f64, v: f64, omega: f64, delay: f64, heading: Heading) -> Turning {
    Turning::new(Speeds::new(vl, v, None).unwrap(), omega, delay, heading).unwrap()
}

/// Fly `path` from the origin on heading 0 at `v` with turn radius `r` by the exact arc
/// formulas: the end point and heading.
fn fly(path: &TurnPath, v: f64, r: f64) -> ([f64; 2], f64) {
    let (mut x, mut y, mut h) = (v * path.delay, 0.0, 0.0f64);
    for p in &path.pieces {
        if p.turn == 0 {
            x += p.length * h.cos();
            y += p.length * h.sin();
        } else {
            let s = f64::from(p.turn);
            let h1 = h + s * p.length / r;
            x += s * r * (h1.sin() - h.sin());
            y += s * r * (h.cos() - h1.cos());
            h = h1;
        }
    }
    ([x, y], h)
}

fn random_case(rng: &mut StdRng) -> (f64, f64, f64, f64, [f64; 2]) {
    let v = rng.random_range(10.0..30.0);
    let vl = v * rng.random_range(0.0..0.9);
    let omega = rng.random_range(0.1..2.0);
    let delay = if rng.random_bool(0.5) {
        0.0
    } else {
        rng.random_range(0.0..3.0)
    };
    let scale = v / omega * rng.random_range(0.05..20.0);
    let d = [
        rng.random_range(-1.0..1.0) * scale,
        rng.random_range(-1.0..1.0) * scale,
    ];
    (vl, v, omega, delay, d)
}

#[test]
fn flown_paths_end_in_the_moving_slot() {
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..3000 {
        let (vl, v, omega, delay, d) = random_case(&mut rng);
        for heading in [Heading::Matched, Heading::Free] {
            let t = turning(vl, v, omega, delay, heading);
            let path = t.path(d).unwrap();
            let flown: f64 = path.pieces.iter().map(|p| p.length).sum::<f64>() / v + path.delay;
            assert!(
                (flown - path.time).abs() <= 1e-9 * (1.0 + path.time),
                "{path:?}"
            );
            let (end, h) = fly(&path, v, t.radius());
            let slot = [d[0] + vl * path.time, d[1]];
            let miss = (end[0] - slot[0]).hypot(end[1] - slot[1]);
            assert!(
                miss <= 1e-6 * (1.0 + v * path.time),
                "{d:?} {heading:?} {path:?}: missed by {miss}"
            );
            // point_at: the start at 0, the slot (leader frame) from the arrival on.
            let at_end = t.point_at(&path, path.time + 1.0);
            let miss = (at_end[0] - d[0]).hypot(at_end[1] - d[1]);
            assert!(
                miss <= 1e-6 * (1.0 + v * path.time),
                "point_at missed by {miss}"
            );
            assert_eq!(t.point_at(&path, 0.0), [0.0, 0.0]);
            if heading == Heading::Matched {
                let off = h.rem_euclid(TAU).min(TAU - h.rem_euclid(TAU));
                assert!(off <= 1e-7, "{d:?} {path:?}: heading {h}");
            }
        }
    }
}

#[test]
fn bounded_by_the_straight_line_and_free_below_matched() {
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..3000 {
        let (vl, v, omega, delay, d) = random_case(&mut rng);
        let tau = Speeds::new(vl, v, None).unwrap().move_time(&d);
        let free = turning(vl, v, omega, delay, Heading::Free)
            .path(d)
            .unwrap()
            .time;
        let matched = turning(vl, v, omega, delay, Heading::Matched)
            .path(d)
            .unwrap()
            .time;
        assert!(
            free >= tau - 1e-9 * (1.0 + tau),
            "{d:?}: free {free} < tau {tau}"
        );
        assert!(
            matched >= free - 1e-9 * (1.0 + free),
            "{d:?}: matched {matched} < free {free}"
        );
    }
}

#[test]
fn free_heading_finds_a_final_turn_that_arrives_first() {
    // Slots close behind a fast leader: a UAV ending on a turn (LRL, RSR) meets the slot long
    // before any turn-then-straight or two-turn path does (by 17 s at d = (-16, 18)), so the
    // free heading must search the matched words there too.
    let mut found = 0;
    for omega in [0.5, 1.0] {
        let free = turning(8.0, 10.0, omega, 0.0, Heading::Free);
        let matched = turning(8.0, 10.0, omega, 0.0, Heading::Matched);
        for x in (-40..=40).step_by(2) {
            for y in (-40..=40).step_by(2) {
                let d = [f64::from(x), f64::from(y)];
                let (f, m) = (free.path(d).unwrap(), matched.path(d).unwrap());
                assert!(
                    m.time >= f.time - 1e-9 * (1.0 + f.time),
                    "{d:?} at {omega} rad/s: matched {} < free {}",
                    m.time,
                    f.time
                );
                found += usize::from(f.pieces.iter().all(|p| p.length > 0.0) && f.time == m.time);
            }
        }
    }
    assert!(
        found > 0,
        "no case where a three-piece matched word is the free answer"
    );
}

#[test]
fn still_leader_gives_dubins_distances() {
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..3000 {
        let (_, v, omega, _, d) = random_case(&mut rng);
        let t = turning(0.0, v, omega, 0.0, Heading::Matched);
        let got = t.path(d).unwrap().time;
        let want =
            DubinsPath::shortest_from([0.0, 0.0, 0.0].into(), [d[0], d[1], 0.0].into(), t.radius())
                .unwrap()
                .length()
                / v;
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "{d:?}: {got} against dubins_paths' {want}"
        );
    }
}

#[test]
fn mirror_images_swap_left_and_right() {
    let mut rng = StdRng::seed_from_u64(4);
    for _ in 0..1000 {
        let (vl, v, omega, delay, d) = random_case(&mut rng);
        for heading in [Heading::Matched, Heading::Free] {
            let t = turning(vl, v, omega, delay, heading);
            let (a, b) = (t.path(d).unwrap(), t.path([d[0], -d[1]]).unwrap());
            assert!(
                (a.time - b.time).abs() <= 1e-9 * (1.0 + a.time),
                "{d:?} {heading:?}"
            );
        }
    }
}

#[test]
fn fast_turns_approach_the_straight_line_time() {
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    for d in [[300.0, 200.0], [-500.0, 10.0], [0.0, -400.0], [1000.0, 0.0]] {
        let tau = speeds.move_time(&d);
        for heading in [Heading::Matched, Heading::Free] {
            let t = Turning::new(speeds, 20.0 / (1e-4 * 500.0), 0.0, heading).unwrap();
            let got = t.path(d).unwrap().time;
            assert!(
                got >= tau && got <= tau * 1.01,
                "{d:?} {heading:?}: {got} against {tau}"
            );
        }
        assert_eq!(
            Turning::new(speeds, f64::INFINITY, 0.0, Heading::Matched)
                .unwrap()
                .path(d)
                .unwrap()
                .time,
            tau
        );
    }
    let t = Turning::new(speeds, 0.5, 2.0, Heading::Matched).unwrap();
    assert_eq!(t.path([0.0, 0.0]).unwrap().time, 0.0);
    // Straight ahead and caught during the delay: the straight-line time.
    assert_eq!(t.path([15.0, 0.0]).unwrap().time, 1.0);
}

#[test]
fn no_turn_then_straight_path_beats_the_free_time() {
    // A dense search over the first turn's angle: after it the UAV flies straight; its least
    // distance to the moving slot along that line is 0 only on paths the solver considers.
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..200 {
        let (vl, v, omega, _, d) = random_case(&mut rng);
        let t = turning(vl, v, omega, 0.0, Heading::Free);
        let (r, best) = (t.radius(), t.path(d).unwrap().time);
        for s in [1.0f64, -1.0] {
            for k in 0..20_000 {
                let theta = TAU * k as f64 / 20_000.0;
                let (t1, h) = (r * theta / v, s * theta);
                let p = [r * theta.sin(), s * r * (1.0 - theta.cos())];
                // Relative to the slot, which moves at vl along x: linear in time after t1.
                let q = [d[0] + vl * t1 - p[0], d[1] - p[1]];
                let w = [v * h.cos() - vl, v * h.sin()];
                let tc = ((q[0] * w[0] + q[1] * w[1]) / (w[0] * w[0] + w[1] * w[1])).max(0.0);
                let gap = (q[0] - w[0] * tc).hypot(q[1] - w[1] * tc);
                if gap <= 1e-3 * r {
                    assert!(
                        t1 + tc >= best - 2e-3 * r / (v - vl) - 1e-9,
                        "{d:?}: {} beats {best}",
                        t1 + tc
                    );
                }
            }
        }
    }
}

#[test]
fn a_uav_that_cannot_slow_down_loses_time_in_a_loop() {
    // One metre ahead of its slot, with the leader at 13 m/s and the UAV at 20: it flies a
    // full circle (2 pi r) and catches up on the leader's heading, V s = (V_l s - 1) + 2 pi r.
    // On any heading it does better, turning in on the slot.
    let t = turning(13.0, 20.0, 0.5, 0.0, Heading::Matched);
    let path = t.path([-1.0, 0.0]).unwrap();
    let want = (TAU * t.radius() - 1.0) / 7.0;
    assert!(
        (path.time - want).abs() <= 1e-9 * want,
        "{path:?} against {want}"
    );
    assert_eq!(path.pieces[0].turn.abs(), 1);
    assert!((path.pieces[0].length - TAU * t.radius()).abs() < 1e-9);
    let free = turning(13.0, 20.0, 0.5, 0.0, Heading::Free)
        .path([-1.0, 0.0])
        .unwrap();
    assert!(free.time < path.time);
}
