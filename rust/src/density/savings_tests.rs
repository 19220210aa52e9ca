//! Tests of the density Monte Carlo against plain computations.
use super::*;

/// One chunk's scenarios the plain way: row-major slots, one `move_time` per flight.
fn plain_means(formations: &Formations, flights: &Flights, samples: u64, seed: u64) -> (f64, f64) {
    let (n, d) = (formations.uavs(), formations.dim());
    let mut rng = StdRng::seed_from_u64(seed);
    let mut axes = vec![vec![0.0; n]; d];
    let mut point = vec![0.0; d];
    let (mut s0, mut sp) = (0.0, 0.0);
    for _ in 0..samples {
        let mut prev = flights.starts.to_vec();
        let (mut t0, mut tp) = (0.0, 0.0);
        for _ in 0..flights.horizon {
            formations.draw(&mut rng, &mut axes, 0, &mut point).unwrap();
            let (mut c0, mut cp) = (0.0f64, 0.0f64);
            for i in 0..n {
                let slot: Vec<f64> = (0..d).map(|a| axes[a][i]).collect();
                let time = |from: &[f64]| {
                    let diff: Vec<f64> = slot.iter().zip(from).map(|(s, f)| s - f).collect();
                    flights.speeds.move_time(&diff)
                };
                c0 = c0.max(time(&flights.standbys[i * d..(i + 1) * d]));
                cp = cp.max(time(&prev[i * d..(i + 1) * d]));
                prev[i * d..(i + 1) * d].copy_from_slice(&slot);
            }
            t0 += c0;
            tp += cp;
        }
        s0 += t0;
        sp += tp;
    }
    (s0 / samples as f64, sp / samples as f64)
}

#[test]
fn blocks_give_the_bits_of_the_plain_loop() {
    let speeds = Speeds::new(5.0, 20.0, None).unwrap();
    let family = Family::new(
        vec![0.0, 0.0, 1.0, -40.0, 30.0, 0.0, -40.0, -30.0, 5.0],
        3,
        (0.5, 2.0),
        (-0.4, 0.9),
    )
    .unwrap();
    let (boxed, polygon) = (
        Density::new_box(vec![-10.0, 0.0], vec![30.0, 80.0]).unwrap(),
        Density::new_polygon(vec![[0.0, 0.0], [100.0, -20.0], [60.0, 50.0]]).unwrap(),
    );
    let independent = Formations::Independent(vec![
        Sampler::new(&boxed).unwrap(),
        Sampler::new(&polygon).unwrap(),
    ]);
    let cases: [(Formations, Vec<f64>, Vec<f64>); 2] = [
        (
            Formations::Family(&family),
            vec![1.0, 2.0, 3.0, -30.0, 20.0, 0.0, -50.0, -20.0, 0.0],
            vec![0.0, 0.0, 0.0, -35.0, 10.0, 1.0, -35.0, -10.0, 2.0],
        ),
        (
            independent,
            vec![0.0, 0.0, 50.0, 10.0],
            vec![10.0, 40.0, 55.0, 12.0],
        ),
    ];
    for (formations, starts, standbys) in &cases {
        // 70 commands: two full blocks and a partial one.
        for horizon in [1, BLOCK, 70] {
            let flights = Flights {
                starts,
                standbys,
                horizon,
                speeds: &speeds,
            };
            let mut out = DensitySavings::default();
            monte_carlo(formations, &flights, (50, 7), Stop::never(), &mut out).unwrap();
            let (t0, tp) = plain_means(formations, &flights, 50, 7);
            assert_eq!(out.mc_t0_mean.to_bits(), t0.to_bits(), "horizon {horizon}");
            assert_eq!(out.mc_tp_mean.to_bits(), tp.to_bits(), "horizon {horizon}");
            let binned: u64 = out.delta_hist.iter().sum();
            assert_eq!(binned + out.delta_below, 50 - out.pathological);
        }
    }
}

#[test]
fn the_closed_form_polygon_moments_match_fine_cubature_and_their_own_gradient() {
    // A non-convex hexagon, clockwise, and points inside, outside, on a vertex and an edge.
    let vertices = vec![
        [0.0, 0.0],
        [-20.0, 150.0],
        [120.0, 90.0],
        [60.0, 40.0],
        [200.0, 10.0],
        [150.0, -60.0],
    ];
    let density = Density::new_polygon(vertices.clone()).unwrap();
    let (points, weights) = density.cubature(6).unwrap();
    let area = twice_area(&vertices).abs() / 2.0;
    for x in [
        [50.0, 20.0],
        [-100.0, 300.0],
        [0.0, 0.0],
        [100.0, -30.0],
        [80.0, 60.0],
    ] {
        let (dist, unit) = polygon_moments(&vertices, x);
        let (dist, unit) = (-dist / area, [-unit[0] / area, -unit[1] / area]); // clockwise
        let (mut want, mut want_unit) = (0.0, [0.0; 2]);
        for (p, w) in points.chunks(2).zip(&weights) {
            let r = (p[0] - x[0]).hypot(p[1] - x[1]);
            want += w * r;
            if r > 0.0 {
                want_unit[0] += w * (p[0] - x[0]) / r;
                want_unit[1] += w * (p[1] - x[1]) / r;
            }
        }
        assert!((dist - want).abs() < 1e-6 * want, "{x:?}: {dist} vs {want}");
        for c in 0..2 {
            assert!(
                (unit[c] - want_unit[c]).abs() < 1e-5,
                "{x:?}: {unit:?} vs {want_unit:?}"
            );
            // The gradient of the mean distance is minus the mean unit vector.
            let step = 1e-4;
            let (mut up, mut down) = (x, x);
            up[c] += step;
            down[c] -= step;
            let slope = (polygon_moments(&vertices, up).0 - polygon_moments(&vertices, down).0)
                / (-area * 2.0 * step);
            assert!(
                (slope + unit[c]).abs() < 1e-6,
                "{x:?}: {slope} vs {}",
                -unit[c]
            );
        }
    }
}

#[test]
fn the_polygon_median_is_certified_and_beats_its_neighbours() {
    let vertices = vec![
        [0.0, 0.0],
        [300.0, -80.0],
        [420.0, 40.0],
        [250.0, 160.0],
        [60.0, 90.0],
    ];
    let found = polygon_median(&vertices, 1e-12).unwrap();
    assert!(found.converged && found.gap < 1e-9 * found.fun);
    let area = twice_area(&vertices) / 2.0;
    let f = |x: [f64; 2]| polygon_moments(&vertices, x).0 / area;
    let x = [found.x[0], found.x[1]];
    for (dx, dy) in [(1e-3, 0.0), (-1e-3, 0.0), (0.0, 1e-3), (0.0, -1e-3)] {
        assert!(f([x[0] + dx, x[1] + dy]) > found.fun);
    }
}
