"""The delayed unicycle integrator against closed forms and the NumPy brute force."""

import numpy as np
import pytest
import sdfast
from hypothesis import given
from hypothesis import strategies as st
from sdfast import reference as ref


@given(st.floats(-1.0, 1.0).filter(lambda w: abs(w) > 1e-3), st.floats(1.0, 40.0), st.floats(-3.0, 3.0))
def test_constant_turn_rate_flies_a_circle(w, v, psi0):
    s = sdfast.integrate([10.0, -5.0, psi0], np.full(500, w), dt=0.02, speed=v)
    r = v / w
    centre = np.array([10.0 - r * np.sin(psi0), -5.0 + r * np.cos(psi0)])
    np.testing.assert_allclose(np.hypot(*(s[:, :2] - centre).T), abs(r), rtol=1e-11)
    np.testing.assert_allclose(s[:, 2], psi0 + w * 0.02 * np.arange(501), atol=1e-12)


def test_zero_turn_rate_flies_straight():
    s = sdfast.integrate([0.0, 0.0, 0.5], np.zeros(100), dt=0.1, speed=12.0)
    t = 0.1 * np.arange(101)
    np.testing.assert_allclose(s[:, 0], 12 * t * np.cos(0.5), atol=1e-10)
    np.testing.assert_allclose(s[:, 1], 12 * t * np.sin(0.5), atol=1e-10)


@given(st.integers(0, 2**32 - 1), st.integers(0, 7))
def test_whole_step_delay_shifts_the_commands(seed, steps):
    rng = np.random.default_rng(seed)
    u = rng.uniform(-0.5, 0.5, 60)
    delayed = sdfast.integrate([0, 0, 0], u, dt=0.05, speed=15.0, delay=steps * 0.05)
    shifted = sdfast.integrate([0, 0, 0], np.r_[np.zeros(steps), u][:60], dt=0.05, speed=15.0)
    np.testing.assert_allclose(delayed, shifted, atol=1e-9)


def test_step_in_u_acts_exactly_delay_later():
    u = np.r_[np.zeros(50), np.full(50, 0.3)]
    for delay in (0.0, 0.37, 1.0):
        s = sdfast.integrate([0, 0, 0], u, dt=0.1, speed=10.0, delay=delay)
        t = 0.1 * np.arange(101)
        expected = np.clip(t - (5.0 + delay), 0, None) * 0.3
        np.testing.assert_allclose(s[:, 2], expected, atol=1e-12)


@given(st.integers(0, 2**32 - 1), st.floats(0.0, 0.5))
def test_splitting_the_step_gives_the_same_path(seed, delay):
    rng = np.random.default_rng(seed)
    u = rng.uniform(-0.6, 0.6, 40)
    v = rng.uniform(5, 25, 40)
    kw = {"delay": delay, "omega_max": 0.4, "accel_max": 3.0, "speed0": 15.0}
    coarse = sdfast.integrate([0, 0, 0.2], u, dt=0.1, speed=v, **kw)
    fine = sdfast.integrate([0, 0, 0.2], np.repeat(u, 4), dt=0.025, speed=np.repeat(v, 4), **kw)
    np.testing.assert_allclose(fine[::4], coarse, atol=1e-9)


@given(st.integers(0, 2**32 - 1), st.floats(0.0, 0.3))
def test_matches_the_brute_force_reference(seed, delay):
    rng = np.random.default_rng(seed)
    u = rng.uniform(-0.8, 0.8, 12)
    v = rng.uniform(8, 22, 12)
    kw = {"delay": delay, "omega_max": 0.5, "v_min": 10.0, "v_max": 20.0, "accel_max": 4.0, "speed0": 14.0}
    s = sdfast.integrate([1.0, 2.0, 0.3], u, dt=0.1, speed=v, **kw)
    r = ref.integrate(np.array([1.0, 2.0, 0.3]), u, 0.1, v, **kw)
    np.testing.assert_allclose(s, r, atol=2e-6)


def test_batches_and_history():
    rng = np.random.default_rng(1)
    u = rng.uniform(-0.3, 0.3, (5, 30))
    s = sdfast.integrate(np.zeros(3), u, dt=0.1, speed=np.linspace(10, 20, 5)[:, None] * np.ones(30), delay=0.2)
    assert s.shape == (5, 31, 3)
    one = sdfast.integrate(np.zeros(3), u[3], dt=0.1, speed=np.linspace(10, 20, 5)[3], delay=0.2)
    np.testing.assert_array_equal(s[3], one)
    # History supplies the commands before t = 0.
    with_hist = sdfast.integrate(np.zeros(3), np.zeros(5), dt=0.1, speed=10.0, delay=0.2, history=[0.5, 0.5])
    np.testing.assert_allclose(with_hist[-1, 2], 0.5 * 0.2)


@pytest.mark.parametrize(
    ("kwargs", "exc", "text"),
    [
        ({"dt": 0.0}, ValueError, "dt: must be finite and > 0"),
        ({"dt": -1.0}, ValueError, "dt"),
        ({"delay": -0.1}, ValueError, "delay: must be finite and >= 0"),
        ({"omega_max": 0.0}, ValueError, "omega_max"),
        ({"v_min": 30.0, "v_max": 20.0}, ValueError, "v_max: must be >= v_min"),
        ({"dt": float("nan")}, ValueError, "dt: must be a finite number"),
        ({"speed": np.nan}, ValueError, "speed: contains NaN"),
        ({"speed": -1.0}, ValueError, "speeds must be >= 0"),
        ({"dt": "0.1"}, TypeError, "dt: expected a real number"),
    ],
)
def test_bad_input(kwargs, exc, text):
    args = {"dt": 0.1, "speed": 10.0, **kwargs}
    with pytest.raises(exc, match=text):
        sdfast.integrate([0.0, 0.0, 0.0], np.zeros(5), **args)
    with pytest.raises(ValueError, match="state0: expected shape"):
        sdfast.integrate([0.0, 0.0], np.zeros(5), dt=0.1, speed=10.0)
    with pytest.raises(ValueError, match="u: contains NaN"):
        sdfast.integrate([0.0, 0.0, 0.0], [np.nan], dt=0.1, speed=10.0)


# ---------------------------------------------------------------- closed loop


switches = st.tuples(
    st.tuples(st.floats(-1000, 1000), st.floats(-1000, 1000)),
    st.tuples(st.floats(-1000, 1000), st.floats(-1000, 1000)),
).filter(lambda ab: np.hypot(ab[0][0] - ab[1][0], ab[0][1] - ab[1][1]) > 50)


@given(switches, st.floats(0.2, 2.0), st.floats(0.0, 0.5), st.floats(1.0, 10.0))
def test_no_simulated_switch_beats_the_straight_line(ab, omega_max, delay, radius):
    (a, b), vl, vm = ab, 5.0, 20.0
    r = sdfast.simulate_switch(a, b, leader_speed=vl, max_speed=vm, omega_max=omega_max, delay=delay,
                               dt=0.05, arrival_radius=radius, accel_max=4.0)
    ideal = float(sdfast.move_time(np.subtract(b, a), leader_speed=vl, max_speed=vm))
    assert r["ideal_time"] == pytest.approx(ideal)
    if r["arrived"]:
        # tau is (1 / (V_max - V_l))-Lipschitz: the arrival ball saves at most radius / (V_max - V_l).
        assert r["arrival_time"] >= ideal - radius / (vm - vl) - 1e-9
        assert np.hypot(*(r["leader"][-1] - np.asarray(b))) <= radius + vm * 0.05
    else:
        assert r["arrival_time"] == np.inf


@given(switches)
def test_agile_undelayed_switches_approach_the_straight_line(ab):
    a, b = ab
    r = sdfast.simulate_switch(a, b, leader_speed=5.0, max_speed=20.0, omega_max=100.0, dt=0.005,
                               arrival_radius=0.5, heading_gain=100.0, speed_gain=100.0)
    ideal = float(sdfast.move_time(np.subtract(b, a), leader_speed=5.0, max_speed=20.0))
    assert r["arrived"]
    assert r["arrival_time"] == pytest.approx(ideal, rel=0.01, abs=0.1)


def test_switch_series_and_batches():
    r = sdfast.simulate_switch([0, 1000], [1000, 0], leader_speed=5.0, max_speed=20.0, omega_max=0.5)
    n = len(r["t"])
    assert r["earth"].shape == (n, 2) and r["leader"].shape == (n, 2) and r["speed"].shape == (n,)
    np.testing.assert_allclose(r["leader"][:, 0], r["earth"][:, 0] - 5.0 * r["t"])
    assert np.all(np.abs(r["turn_rate"]) <= 0.5 + 1e-12) and np.all(r["speed"] <= 20.0 + 1e-9)
    batch = sdfast.simulate_switch([[0, 1000], [1000, 1000]], [[1000, 0], [0, 1000]], leader_speed=5.0,
                                   max_speed=20.0, omega_max=0.5)
    assert batch["arrival_time"][0] == r["arrival_time"] and batch["arrived"].all()


def test_unreachable_within_the_time_limit_is_reported():
    r = sdfast.simulate_switch([0, 0], [3000, 0], leader_speed=5.0, max_speed=20.0, omega_max=0.5, time_limit=20.0)
    assert not r["arrived"] and r["arrival_time"] == np.inf


@pytest.mark.parametrize(
    ("kwargs", "text"),
    [
        ({"arrival_radius": 0.0}, "arrival_radius: must be finite and > 0"),
        ({"time_limit": -1.0}, "time_limit: must be finite and > 0"),
        ({"dt": 0.0}, "dt: must be finite and > 0"),
        ({"delay": -1.0}, "delay"),
        ({"omega_max": -1.0}, "omega_max"),
    ],
)
def test_bad_switch_input(kwargs, text):
    args = {"leader_speed": 5.0, "max_speed": 20.0, "omega_max": 0.5, **kwargs}
    with pytest.raises(ValueError, match=text):
        sdfast.simulate_switch([0.0, 0.0], [100.0, 0.0], **args)
    with pytest.raises(ValueError, match="start, target: expected shape"):
        sdfast.simulate_switch([0.0, 0.0, 0.0], [100.0, 0.0], leader_speed=5.0, max_speed=20.0, omega_max=0.5)


def test_scenario_simulation_of_both_approaches():
    from importlib import resources

    with resources.as_file(resources.files("sdfast").joinpath("data", "example4.toml")) as p:
        m = sdfast.load_mission(p)
    reports = sdfast.simulate_scenario(m, 1, [1, 3, 2, 1], omega_max=0.5)
    assert len(reports) == 2 * 4 * 3  # UAVs x commands x (A1, return to SD, A2)
    for uav, tp_ideal in (("UAV 2", 179.21), ("UAV 3", 246.08)):
        mine = [r for r in reports if r.uav == uav]
        tp = sum(r.ideal for r in mine if r.approach == 1)
        assert tp == pytest.approx(tp_ideal, abs=0.01)  # Tables 3.2 and 3.3
        for r in mine:
            assert r.arrived and r.simulated >= r.ideal - 5.0 / 15.0 - 1e-9
        assert sum(not r.counts for r in mine) == 4  # the idle-time returns are not counted
