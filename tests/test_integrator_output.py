"""The integrator's output: the caller keeps every state, the last, every k-th, the states at
given times, or writes into a buffer of its own; the flight is the same whichever."""

import numpy as np
import pytest

import sdfast

DT = 0.01
MODEL = dict(dt=DT, speed=18.0, delay=0.15, omega_max=0.5, accel_max=2.0, v_min=12.0, v_max=25.0, speed0=15.0)


@pytest.fixture(scope="module")
def flights():
    rng = np.random.default_rng(7)
    u = rng.uniform(-0.6, 0.6, (5, 997))
    start = rng.uniform(-10.0, 10.0, (5, 3))
    return start, u, sdfast.integrate(start, u, **MODEL)


def test_keep_last_and_every_kth_are_rows_of_the_whole_flight(flights):
    start, u, full = flights
    np.testing.assert_array_equal(sdfast.integrate(start, u, keep="last", **MODEL), full[:, -1:])
    for k in (1, 3, 100, 997, 5000):
        np.testing.assert_array_equal(sdfast.integrate(start, u, keep=k, **MODEL), full[:, ::k])
    np.testing.assert_array_equal(sdfast.integrate(start, u, keep="all", **MODEL), full)


def test_given_times_are_flown_exactly_within_their_steps(flights):
    start, u, full = flights
    n = u.shape[1]
    # At step boundaries: the whole flight's rows.
    steps = np.array([0, 1, 250, 996, n])
    np.testing.assert_allclose(sdfast.integrate(start, u, times=steps * DT, **MODEL), full[:, steps], rtol=0, atol=1e-9)
    # Halfway through steps: the same commands held for half steps, whose odd rows are those
    # instants (the model is the same; only where its steps are cut differs).
    half = sdfast.integrate(start, np.repeat(u, 2, axis=1), **{**MODEL, "dt": DT / 2})
    mid = (np.arange(0, n, 37) + 0.5) * DT
    got = sdfast.integrate(start, u, times=mid, **MODEL)
    np.testing.assert_allclose(got, half[:, 2 * np.arange(0, n, 37) + 1], rtol=0, atol=1e-9)


def test_an_output_buffer_is_written_and_returned(flights):
    start, u, full = flights
    buffer = np.full(full.shape, np.nan)
    out = sdfast.integrate(start, u, out=buffer, **MODEL)
    assert out is buffer
    np.testing.assert_array_equal(buffer, full)
    last = np.empty((5, 1, 3))
    assert sdfast.integrate(start, u, keep="last", out=last, **MODEL) is last
    np.testing.assert_array_equal(last, full[:, -1:])


@pytest.mark.parametrize(
    ("kw", "error", "message"),
    [
        ({"keep": "some"}, sdfast.SdfastError, "^keep: expected one of all, last"),
        ({"keep": 0}, sdfast.SdfastError, "^keep: must be >= 1"),
        ({"keep": 2.5}, TypeError, "^keep: expected an integer"),
        ({"times": [0.5, 0.2]}, sdfast.SdfastError, "^times: expected finite times >= 0 in ascending order"),
        ({"times": [20.0]}, sdfast.SdfastError, r"^times: 20 s is after the flight's end, 997 steps of 0.01 s"),
        ({"out": np.empty((5, 998, 3), dtype=np.float32)}, sdfast.SdfastError, r"^out: expected a float64 array of shape \(5, 998, 3\)"),
        ({"out": np.empty((5, 3, 998)).transpose(0, 2, 1)}, sdfast.SdfastError, "^out: must be C-contiguous and writeable"),
        ({"out": [[0.0]]}, TypeError, "^out: expected a numpy array"),
    ],
)
def test_output_options_are_checked_by_name(flights, kw, error, message):
    start, u, _ = flights
    with pytest.raises(error, match=message):
        sdfast.integrate(start, u, **MODEL, **kw)
