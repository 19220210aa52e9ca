"""The delayed unicycle integrator against closed forms and the NumPy brute force."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sdfast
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
