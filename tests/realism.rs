//! Power, return speeds and separations in the core.

use sdfast::collision::{min_separation, segment_min, straight_separation};
use sdfast::energy::{optimal_return_speed, Aircraft};
use sdfast::motion::Speeds;
use sdfast::parallel::Stop;

fn aircraft() -> Aircraft {
    Aircraft::new(40.0, 0.6, 1.225, 0.03, 0.9, 8.0, 0.0).unwrap()
}

#[test]
fn power_has_its_minimum_at_the_eq_5_7_speed() {
    let ac = aircraft();
    let v = ac.min_power_speed();
    for k in 1..200 {
        let u = v * (0.2 + 0.02 * k as f64);
        assert!(ac.power(u) >= ac.power(v) * (1.0 - 1e-12));
    }
    assert!(Aircraft::new(0.0, 0.6, 1.2, 0.03, 0.9, 8.0, 0.0).is_err());
    assert!(Aircraft::new(1.0, 0.6, 1.2, 0.03, 0.9, 8.0, -1.0).is_err());
    assert!(Aircraft::new(1.0, 0.6, f64::NAN, 0.03, 0.9, 8.0, 0.0).is_err());
}

#[test]
fn optimal_return_speed_arrives_in_time() {
    let ac = aircraft();
    let sp = Speeds::new(5.0, 20.0, None).unwrap();
    let d = [300.0, 400.0];
    let v = optimal_return_speed(&ac, &sp, &d, 200.0).unwrap();
    assert!(v > 5.0 && v <= 20.0);
    assert!(sp.with_max(v).unwrap().move_time(&d) <= 200.0 * (1.0 + 1e-9));
    // Too little time even at full speed: full speed.
    assert_eq!(optimal_return_speed(&ac, &sp, &d, 1.0).unwrap(), 20.0);
    assert_eq!(
        optimal_return_speed(&ac, &sp, &[0.0, 0.0], 50.0).unwrap(),
        20.0
    );
    let still = Speeds::new(0.0, 20.0, None).unwrap();
    assert!(optimal_return_speed(&ac, &still, &d, 50.0).is_err());
}

#[test]
fn separations_by_hand() {
    assert_eq!(segment_min(&[3.0, 4.0], &[3.0, 4.0]), (5.0, 0.0));
    let (d, s) = segment_min(&[-1.0, 1.0], &[1.0, 1.0]);
    assert!((d - 1.0).abs() < 1e-15 && (s - 0.5).abs() < 1e-15);
    // Swap through each other: they meet at t = 1.
    let found = straight_separation(
        &[0.0, 0.0, 10.0, 0.0],
        &[10.0, 0.0, 0.0, 0.0],
        &[2.0, 2.0],
        2,
        Stop::never(),
    )
    .unwrap();
    assert!(found[0].0 < 1e-12 && (found[0].1 - 1.0).abs() < 1e-12);
    // Three UAVs standing still: the pairs in order (0,1), (0,2), (1,2).
    let pos = [0.0, 0.0, 3.0, 0.0, 0.0, 4.0];
    let found = min_separation(&[0.0], &pos, 3, 2, Stop::never()).unwrap();
    let d: Vec<f64> = found.iter().map(|x| x.0).collect();
    assert_eq!(d, vec![3.0, 4.0, 5.0]);
}
