"""Time-optimal and formation-level standby points against the NumPy reference and
brute-force grids."""

import dataclasses
from importlib import resources

import numpy as np
import pytest
import sdfast
from hypothesis import given
from hypothesis import strategies as st
from sdfast import reference as ref


@st.composite
def slot_sets(draw, dims=(2, 3), min_m=2, max_m=7):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    d, m = draw(st.sampled_from(dims)), draw(st.integers(min_m, max_m))
    vl = draw(st.floats(0.0, 15.0))
    vm = vl + draw(st.floats(1.0, 30.0))
    return rng.normal(size=(m, d)) * 500, rng.uniform(0.1, 1.0, size=m), vl, vm, rng


def grid_times(pts, w, xs, vl, vm, a=None):
    """Expected switch time at many points xs (G, D), vectorized from the definition
    |d| / s(d/|d|) (and the trapezoidal profile), independently of sdfast."""
    d = pts[None, :, :] - xs[:, None, :]
    dist = np.linalg.norm(d, axis=-1)
    ux = np.where(dist > 0, d[..., 0] / np.where(dist > 0, dist, 1.0), 0.0)
    s = -vl * ux + np.sqrt(vm**2 - vl**2 * (1 - ux**2))
    t = dist / s
    if a is not None:
        t = np.where(dist >= s * s / a, dist / s + s / a, 2 * np.sqrt(dist / a))
    return (t * w).sum(axis=1) / w.sum()


def grid_min(pts, w, vl, vm, centre, half, n=61, a=None):
    axes = [np.linspace(c - half, c + half, n) for c in centre]
    grid = np.stack(np.meshgrid(*axes), axis=-1).reshape(-1, len(centre))
    return float(grid_times(pts, w, grid, vl, vm, a).min())


@given(slot_sets())
def test_time_optimum_is_never_worse_than_the_median_and_matches_the_reference(case):
    pts, w, vl, vm, _ = case
    t = sdfast.standby_point(pts, w, leader_speed=vl, max_speed=vm, objective="time")
    dist = sdfast.standby_point(pts, w, leader_speed=vl, max_speed=vm)
    assert t.success
    # Converged to tol, or to the rounding limit (status 6: a fast leader amplifies rounding).
    assert t.gap <= (1e-9 if t.status != 6 else 1e-6) * t.time
    assert t.time <= dist.time * (1 + 1e-12)
    assert t.time == pytest.approx(ref.expected_time(pts, w, t.x, vl, vm), rel=1e-12)
    x_ref = ref.time_standby(pts, w, vl, vm, max_iter=20_000)
    assert t.time <= ref.expected_time(pts, w, x_ref, vl, vm) * (1 + 1e-10)
    # The certificate: no point does better than time - gap.
    assert ref.expected_time(pts, w, x_ref, vl, vm) >= t.time - t.gap - 1e-12 * t.time


@given(slot_sets(dims=(2,), max_m=5))
def test_time_optimum_against_a_grid(case):
    pts, w, vl, vm, _ = case
    t = sdfast.standby_point(pts, w, leader_speed=vl, max_speed=vm, objective="time")
    span = np.ptp(pts, axis=0).max()
    coarse = grid_min(pts, w, vl, vm, pts.mean(axis=0), span, n=201)
    fine = grid_min(pts, w, vl, vm, t.x, span / 100)
    assert t.time <= min(coarse, fine) * (1 + 1e-12)
    assert fine >= t.time - t.gap - 1e-12 * t.time


@given(slot_sets())
def test_no_leader_speed_gives_the_geometric_median(case):
    pts, w, _, vm, _ = case
    t = sdfast.standby_point(pts, w, leader_speed=0.0, max_speed=vm, objective="time")
    med = sdfast.geometric_median(pts, w)
    np.testing.assert_allclose(t.x, med.x, atol=1e-6 * np.ptp(pts))
    assert t.vertex == med.vertex


@given(slot_sets(dims=(2,)), st.data())
def test_vertex_test_agrees_with_the_grid(case, data):
    pts, w, vl, vm, _ = case
    i = data.draw(st.integers(0, len(pts) - 1))
    w = w.copy()
    w[i] *= data.draw(st.floats(0.5, 20.0))
    t = sdfast.standby_point(pts, w, leader_speed=vl, max_speed=vm, objective="time")
    fun = lambda x: ref.expected_time(pts, w, x, vl, vm)
    near = grid_min(pts, w, vl, vm, pts[i], np.ptp(pts) / 50, n=41)
    if t.vertex >= 0:
        assert np.array_equal(t.x, pts[t.vertex]) and t.gap == 0
        assert near >= t.time * (1 - 1e-12)  # no point near the vertex does better
    else:
        assert fun(pts[i]) >= t.time * (1 - 1e-12)


def test_fast_leader_converges_to_the_rounding_limit():
    # Found by hypothesis: V_l / V_max = 0.9 makes the linear term amplify rounding.
    pts = np.array([[1020.4595606925913, -1277.8325156570909], [209.04942336288943, -283.8848030639649],
                    [-226.32464605522293, -107.79858154488295]])  # fmt: skip
    w = np.array([0.5311461683267507, 0.24376502317337073, 0.761119436268293])
    t = sdfast.standby_point(pts, w, leader_speed=8.708984375, max_speed=9.708984375, objective="time")
    assert t.success and t.status in (0, 6) and t.gap <= 1e-9 * t.time
    x_ref = ref.time_standby(pts, w, 8.708984375, 9.708984375, max_iter=20_000)
    assert t.time <= ref.expected_time(pts, w, x_ref, 8.708984375, 9.708984375) * (1 + 1e-12)


def test_rounding_of_cancelling_terms_does_not_stall_the_iteration():
    # Found by hypothesis: the linear term cancels most of f, so f's rounding is relative to
    # its terms, not to f; the last Newton step must not be mistaken for a stall.
    pts = np.array([[281.87799205117614, -660.2921203887134, 279.2898605970392],
                    [-1045.149985532729, -368.31884712753725, 184.58066364488153],
                    [210.5146689134727, 139.76470782173737, -390.1465294686485],
                    [-37.06710266995763, 882.786121940569, -215.44641626456038]])  # fmt: skip
    w = np.array([0.7101129356977891, 0.4028175560518533, 0.815926825477833, 0.6999678820780507])
    t = sdfast.standby_point(pts, w, leader_speed=13.643175416609717, max_speed=15.643185416609716, objective="time")
    assert t.success and t.status == 0 and t.gap <= 1e-12 * t.time


def test_time_vertex_test_uses_the_pull_of_the_leader():
    # Two slots on the x axis with equal weights: distance ties along the segment, but time
    # prefers the slot ahead (flying back is fast): the vertex test moves by beta e_x.
    pts = np.array([[0.0, 0.0], [1000.0, 0.0]])
    t = sdfast.standby_point(pts, leader_speed=5.0, max_speed=20.0, objective="time")
    assert t.vertex == 1 and np.array_equal(t.x, pts[1])
    assert not sdfast.geometric_median(pts).unique


def test_batches_and_example_4():
    slots = np.array([[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]], dtype=float)
    q = np.array([0.5, 0.25, 0.25])
    t = sdfast.standby_point(slots, q, leader_speed=5.0, max_speed=20.0, objective="time")
    assert t.x.shape == (2, 2) and t.time.shape == (2,)
    for i in range(2):
        one = sdfast.standby_point(slots[i], q, leader_speed=5.0, max_speed=20.0, objective="time")
        np.testing.assert_array_equal(one.x, t.x[i])
    d = sdfast.standby_point(slots, q, leader_speed=5.0, max_speed=20.0)
    assert np.all(t.time <= d.time) and t.time[0] < d.time[0] * 0.9  # UAV 2 gains, UAV 3 stays at slot 1
    np.testing.assert_array_equal(t.x[1], slots[1, 0])


@given(slot_sets(max_m=9), st.sampled_from([None, 0.5, 4.0]), st.sampled_from(["per set", "shared", "equal"]))
def test_distance_standby_times_match_the_reference(case, a, weights):
    """The distance objective's reported times (the core's batch of expected times) against the
    reference's expected time at each returned point, for per-set, shared and equal weights."""
    pts, w, vl, vm, rng = case
    sets = np.stack([pts, pts[::-1] * 0.5, pts + 100.0])
    q = {"per set": np.stack([w, w[::-1], np.ones_like(w)]), "shared": w, "equal": None}[weights]
    r = sdfast.standby_point(sets, q, leader_speed=vl, max_speed=vm, acceleration=a)
    for i in range(len(sets)):
        qi = np.ones(len(w)) if q is None else (q if q.ndim == 1 else q[i])
        want = ref.expected_time(sets[i], qi, r.x[i], vl, vm, a)
        assert r.time[i] == pytest.approx(want, rel=1e-12, abs=1e-300)


@given(slot_sets(dims=(2,), max_m=5), st.floats(0.5, 10.0))
def test_acceleration_gives_a_local_optimum_among_the_candidates(case, a):
    pts, w, vl, vm, _ = case
    t = sdfast.standby_point(pts, w, leader_speed=vl, max_speed=vm, objective="time", acceleration=a)
    assert t.gap is None and t.vertex == -1
    fun = lambda x: ref.expected_time(pts, w, x, vl, vm, a)
    assert t.time == pytest.approx(fun(t.x), rel=1e-12)
    convex = sdfast.standby_point(pts, w, leader_speed=vl, max_speed=vm, objective="time").x
    for cand in [*pts, convex]:
        assert t.time <= fun(cand) * (1 + 1e-12)
    assert t.time <= grid_min(pts, w, vl, vm, t.x, np.ptp(pts) / 200, n=21, a=a) * (1 + 1e-9)  # locally optimal


@st.composite
def formations(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n, m = draw(st.integers(1, 4)), draw(st.integers(2, 5))
    return rng.normal(size=(n, m, 2)) * 500, rng.dirichlet(np.ones(m)), draw(st.floats(0.0, 10.0))


@given(formations())
def test_formation_standby_is_never_worse_than_per_uav_choices(case):
    slots, q, vl = case
    speeds = {"leader_speed": vl, "max_speed": vl + 15.0}
    r = sdfast.formation_standby(slots, q, **speeds)
    x, value = r.x, r.time
    assert value == pytest.approx(sdfast.formation_time(slots, q, x, **speeds), rel=1e-12)
    assert r.success and r.gap >= 0.0
    for objective in ("distance", "time"):
        per_uav = sdfast.standby_point(slots, q, objective=objective, **speeds).x
        other = sdfast.formation_time(slots, q, per_uav, **speeds)
        # The dual bound holds for every point, whatever the duals' residual; the result is
        # optimal to the solver's tolerance (1e-9 of the scaled problem, whose unit is the
        # slots' spread at top speed).
        mid = (slots.max(axis=(0, 1)) + slots.min(axis=(0, 1))) / 2
        slack = 1e-8 * np.abs(slots - mid).max() / speeds["max_speed"] + 1e-12 * other
        assert r.lower_bound <= other * (1 + 1e-12) and value <= other + slack


def test_formation_standby_improves_example_4():
    slots = np.array([[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]], dtype=float)
    q = np.array([0.5, 0.25, 0.25])
    speeds = {"leader_speed": 5.0, "max_speed": 20.0}
    r = sdfast.formation_standby(slots, q, **speeds)
    x, value = r.x, r.time
    best_per_uav = min(
        sdfast.formation_time(slots, q, sdfast.standby_point(slots, q, objective=o, **speeds).x, **speeds)
        for o in ("distance", "time")
    )
    assert value < 0.95 * best_per_uav
    # A perturbation of the returned points does not do better (it is convex: a local check).
    rng = np.random.default_rng(0)
    for _ in range(50):
        y = x + rng.normal(size=x.shape) * 5.0
        assert sdfast.formation_time(slots, q, y, **speeds) >= value * (1 - 1e-6)


def test_mission_standby_choices():
    with resources.as_file(resources.files("sdfast").joinpath("data", "example4.toml")) as p:
        m = sdfast.load_mission(p)
    res = {c: sdfast.evaluate(dataclasses.replace(m, standby=c)) for c in ("distance", "time", "formation")}
    for i in range(m.n_uavs):
        assert res["time"].uavs[i].stats.t0 <= res["distance"].uavs[i].stats.t0 + 1e-9
    assert res["formation"].formation.t0 <= min(r.formation.t0 for r in res.values()) + 1e-9
    assert res["time"].as_dict()["standby"] == "time"


@pytest.mark.parametrize(
    ("kwargs", "exc", "text"),
    [
        ({"objective": "fastest"}, ValueError, "objective: expected one of distance, time"),
        ({"max_speed": 5.0}, ValueError, "max_speed: must exceed leader_speed"),
        ({"acceleration": -1.0}, ValueError, "acceleration"),
        ({"leader_speed": "5"}, TypeError, "leader_speed: expected a real number"),
    ],
)
def test_bad_standby_input(kwargs, exc, text):
    args = {"leader_speed": 5.0, "max_speed": 20.0, "objective": "time", **kwargs}
    with pytest.raises(exc, match=text):
        sdfast.standby_point([[0.0, 0.0], [1.0, 1.0]], **args)
    with pytest.raises(ValueError, match="weights: expected 3 finite weights"):
        sdfast.formation_standby(np.zeros((2, 3, 2)), [1.0, -1.0, 1.0], leader_speed=5.0, max_speed=20.0)
