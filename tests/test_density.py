"""Slot densities: standby points of continuous sets of slots by cubature."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sdfast
from hypothesis import given
from hypothesis import strategies as st
from sdfast import reference as ref

SPEEDS = {"leader_speed": 5.0, "max_speed": 20.0}
# A non-symmetric pentagon (a sector-like search area), metres.
PENTAGON = np.array([[0.0, 0.0], [300.0, -80.0], [420.0, 40.0], [250.0, 160.0], [60.0, 90.0]])


@given(st.integers(1, 8), st.integers(0, 2**32 - 1))
def test_nodes_are_the_finite_model(n, seed):
    rng = np.random.default_rng(seed)
    pts, w = rng.normal(size=(n, 2)) * 50, rng.uniform(0.1, 1.0, n)
    sd = sdfast.standby_for(sdfast.density.nodes(pts, w))
    med = sdfast.geometric_median(pts, w)
    assert np.allclose(sd.x, med.x, atol=1e-6 * (1 + np.abs(pts).max()))
    assert math.isclose(sd.fun, med.fun / w.sum(), rel_tol=1e-9, abs_tol=1e-12)
    assert sd.cubature_error == 0.0 and sd.converged and sd.level == 0


def test_square_median_is_its_centre_with_the_closed_form_mean_distance():
    sd = sdfast.standby_for(sdfast.density.box([-1.0, -1.0], [1.0, 1.0]), tol=1e-8)
    exact = (math.sqrt(2) + math.asinh(1)) / 3  # E|X| over the square of side 2
    assert np.allclose(sd.x, 0.0, atol=1e-9)
    assert sd.converged
    assert abs(sd.fun - exact) <= 10 * sd.cubature_error + 1e-12


def test_a_disk_like_polygon_has_its_median_at_the_centre():
    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    disk = sdfast.density.polygon(np.column_stack([3 + 10 * np.cos(t), -2 + 10 * np.sin(t)]))
    sd = sdfast.standby_for(disk)
    assert np.allclose(sd.x, [3.0, -2.0], atol=1e-4)


def test_mirror_images_give_mirrored_points_and_symmetric_shapes_points_on_their_axis():
    a = sdfast.standby_for(sdfast.density.polygon(PENTAGON))
    b = sdfast.standby_for(sdfast.density.polygon(PENTAGON * [1, -1]))
    assert np.allclose(a.x, b.x * [1, -1], atol=1e-3)
    kite = sdfast.density.polygon([[0, 0], [200, -60], [300, 0], [200, 60]])
    # The cubature is not symmetric itself: the point is on the axis to its accuracy.
    assert abs(sdfast.standby_for(kite, tol=1e-8).x[1]) < 1e-3


def test_a_still_leader_makes_time_and_distance_the_same_point():
    density = sdfast.density.polygon(PENTAGON)
    d = sdfast.standby_for(density)
    t = sdfast.standby_for(density, objective="time", leader_speed=0.0, max_speed=20.0)
    assert np.allclose(d.x, t.x, atol=1e-3)
    assert math.isclose(t.fun, d.fun / 20.0, rel_tol=1e-6)


def test_a_moving_leader_moves_the_time_point_forward():
    density = sdfast.density.box([0.0, -100.0], [400.0, 100.0])
    d = sdfast.standby_for(density)
    t = sdfast.standby_for(density, objective="time", **SPEEDS)
    # Slots ahead are slow to reach (V - V_l), behind fast (V + V_l): wait further ahead.
    assert t.x[0] > d.x[0] + 1.0
    assert abs(t.x[1]) < 1e-6


def test_a_non_symmetric_polygon_against_a_fine_grid():
    sd = sdfast.standby_for(sdfast.density.polygon(PENTAGON), tol=1e-8)
    samples = ref.polygon_grid(PENTAGON, 400)
    best, f_best = ref.grid_minimum(samples, sd.x, 2.0, 21)
    f_sd = float(np.mean(np.linalg.norm(samples - sd.x, axis=1)))
    # The grid's own error (cells of about 1 m) dominates the comparison.
    print(f"grid objective at the SD point {f_sd:.6f}, grid best {f_best:.6f} at {best}, cubature {sd.fun:.6f}")
    assert f_sd <= f_best + 1e-3
    assert abs(f_sd - sd.fun) < 2e-3 * sd.fun


def test_levels_converge_and_weights_sum_to_one():
    density = sdfast.density.polygon(PENTAGON)
    x = np.array([200.0, 40.0])
    values = []
    for level in range(5):
        p, w = density.cubature(level)
        assert math.isclose(w.sum(), 1.0, rel_tol=1e-12)
        values.append(float(np.sum(w * np.linalg.norm(p - x, axis=1))))
    steps = np.abs(np.diff(values))
    assert steps[-1] < steps[0] / 20


def test_a_symmetric_gaussian_has_its_median_at_its_mean():
    g = sdfast.density.gaussian([10.0, -5.0], [30.0, 20.0], lo=[-80.0, -95.0], hi=[100.0, 85.0])
    sd = sdfast.standby_for(g)
    assert np.allclose(sd.x, [10.0, -5.0], atol=1e-6)
    # Truncated far out, it is a (nearly) plain normal: E|X - mean| is known in 1-D.
    line = sdfast.density.gaussian([0.0], [1.0], lo=[-12.0], hi=[12.0])
    assert math.isclose(sdfast.standby_for(line, tol=1e-10).fun, math.sqrt(2 / math.pi), rel_tol=1e-7)


def test_boxes_in_three_dimensions():
    sd = sdfast.standby_for(sdfast.density.box([0.0, 0.0, 0.0], [1.0, 2.0, 3.0]), tol=1e-5)
    assert np.allclose(sd.x, [0.5, 1.0, 1.5], atol=1e-6)


@pytest.mark.parametrize(
    "make, text",
    [
        (lambda: sdfast.density.polygon([[0, 0], [1, 1], [1, 0], [0, 1]]), "vertices: must outline a simple polygon"),
        (lambda: sdfast.density.polygon([[0, 0], [1, 1]]), "vertices: a polygon needs at least 3"),
        (lambda: sdfast.density.polygon([[0, 0], [1, 1], [2, 2]]), "vertices: must outline"),
        (lambda: sdfast.density.box([0, 0], [1, 0]), "hi: every upper bound must exceed"),
        (lambda: sdfast.density.box([0, 0], [1]), "hi: expected as many"),
        (lambda: sdfast.density.gaussian([0], [0.0], lo=[-1], hi=[1]), "sd: every standard deviation"),
        (lambda: sdfast.density.gaussian([0, 0], [1], lo=[-1, -1], hi=[1, 1]), "mean: expected 2 values"),
        (lambda: sdfast.density.nodes([[0, 0]], [-1.0]), "weights: must be finite and >= 0"),
        (lambda: sdfast.density.nodes([[0, 0]], [1.0, 2.0]), "weights: expected shape (1,)"),
        (lambda: sdfast.density.box([0, np.nan], [1, 1]), "lo: "),
        (lambda: sdfast.standby_for(sdfast.density.box([0], [1]), objective="time"), "leader_speed: objective 'time' needs"),
        (lambda: sdfast.standby_for(sdfast.density.box([0], [1]), objective="energy"), "objective: "),
        (lambda: sdfast.standby_for(sdfast.density.box([0], [1]), tol=0.0), "tol: "),
        (lambda: sdfast.density.box([0, 0, 0], [1, 1, 1]).cubature(9), "level: level 9 needs"),
        (lambda: sdfast.standby_for(sdfast.density.box([0], [1]), max_level=0), "max_level: must be >= 1"),
        (lambda: sdfast.standby_for(sdfast.density.box([0.0] * 12, [1.0] * 12)), "density: its cubature needs more than"),
        (lambda: sdfast.standby_for(sdfast.density.box([0], [1]), objective="time", leader_speed=30.0, max_speed=20.0), "max_speed"),
    ],
)
def test_bad_input_is_a_clear_error(make, text):
    with pytest.raises(sdfast.SdfastError, match=text.replace("(", r"\(").replace(")", r"\)")):
        make()


def test_not_a_density_is_a_type_error():
    with pytest.raises(TypeError, match="density: expected an sdfast.density.Density"):
        sdfast.standby_for([[0, 0], [1, 1]])


def test_the_finest_level_stops_at_the_node_cap():
    # A 4-D box cannot reach tol 1e-15 within the cap: the best level is returned, not converged.
    sd = sdfast.standby_for(sdfast.density.box([0.0] * 4, [1.0] * 4), tol=1e-15)
    assert not sd.converged and sd.nodes <= 2**22 and sd.level >= 3


def _enumerate(points, q, start, sd, horizon):
    """Every sequence of node indices with its probability: exact E t0, E tp, E Delta and the
    share where Approach 2 is faster."""
    import itertools

    tau = lambda a, b: ref.move_time(np.asarray(b) - np.asarray(a), **SPEEDS)  # noqa: E731
    e_t0 = e_tp = e_delta = e_fast = 0.0
    for seq in itertools.product(range(len(points)), repeat=horizon):
        prob = float(np.prod(q[list(seq)]))
        t0 = sum(tau(sd, points[i]) for i in seq)
        tp, prev = 0.0, start
        for i in seq:
            tp += tau(prev, points[i])
            prev = points[i]
        e_t0, e_tp = e_t0 + prob * t0, e_tp + prob * tp
        e_delta += prob * (1 - t0 / tp)
        e_fast += prob * (t0 < tp)
    return e_t0, e_tp, e_delta, e_fast


def test_nodes_give_the_finite_model_of_commands():
    points = np.array([[0.0, 0.0], [300.0, 50.0], [-100.0, 200.0]])
    q = np.array([0.5, 0.3, 0.2])
    start, horizon = np.array([50.0, -40.0]), 4
    r = sdfast.evaluate_density(sdfast.density.nodes(points, q * 7), start=start, horizon=horizon, samples=200_000, **SPEEDS)
    e_t0, e_tp, e_delta, e_fast = _enumerate(points, q, start, r.standby, horizon)
    assert math.isclose(r.t0_mean, e_t0, rel_tol=1e-12) and math.isclose(r.tp_mean, e_tp, rel_tol=1e-12)
    assert r.t0_error == 0.0 and r.tp_error == 0.0
    assert abs(r.delta_avg - e_delta) < 5 * r.delta_avg_se
    assert abs(r.faster_share - e_fast) < 5 * r.faster_share_se
    # The same expectation from the project's Markov chain with identical rows (i.i.d.
    # commands) from the start formation.
    # No formation sits at the start point: it is formation 1, never commanded.
    m = len(points)
    pts = np.vstack([start, points])
    t = np.zeros((m + 1, m + 1))
    t[:, 1:] = q
    c = np.array([[ref.move_time(pts[b] - pts[a], **SPEEDS) for b in range(m + 1)] for a in range(m + 1)])
    dist = sdfast.formation_distributions(t, start=1, steps=horizon)
    assert math.isclose(float(np.sum(dist @ (t * c))), r.tp_mean, rel_tol=1e-12)


def test_monte_carlo_agrees_with_the_cubature_and_is_reproducible():
    sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
    args = dict(start=[200.0, 0.0], horizon=6, samples=50_000, seed=3, **SPEEDS)
    r = sdfast.evaluate_density(sector, **args)
    assert abs(r.mc_t0_mean - r.t0_mean) < 5 * r.mc_t0_se + r.t0_error
    assert abs(r.mc_tp_mean - r.tp_mean) < 5 * r.mc_tp_se + r.tp_error
    assert r.tp_error < 1e-3 * r.tp_mean
    again = sdfast.evaluate_density(sector, **args)
    assert all(np.array_equal(again[k], r[k]) for k in r)
    other = sdfast.evaluate_density(sector, **{**args, "seed": 4})
    assert other.delta_avg != r.delta_avg


def test_the_standby_point_of_a_density_saves_time_on_a_long_horizon():
    box = sdfast.density.box([-200.0, -200.0], [200.0, 200.0])
    r = sdfast.evaluate_density(box, start=[0.0, 0.0], horizon=20, samples=20_000, **SPEEDS)
    # Waiting near the middle beats flying slot to slot: E t0 < E tp and Delta > 0.
    assert r.t0_mean < r.tp_mean and r.delta_avg > 0 and r.faster_share > 0.5


@pytest.mark.parametrize(
    "kwargs, text",
    [
        ({"start": [0.0]}, "start: expected 2 coordinates"),
        ({"horizon": 0}, "horizon: must be >= 1"),
        ({"standby": [1.0, 2.0, 3.0]}, "standby: expected 2 coordinates"),
        ({"samples": -1}, "samples: must be >= 0"),
        ({"samples": 10**12}, "samples: .* more than max_draws"),
        ({"max_speed": 4.0}, "max_speed"),
    ],
)
def test_bad_savings_input_is_a_clear_error(kwargs, text):
    args = {"start": [0.0, 0.0], "horizon": 3, "samples": 10, **SPEEDS, **kwargs}
    with pytest.raises(sdfast.SdfastError, match=text):
        sdfast.evaluate_density(sdfast.density.box([0.0, 0.0], [1.0, 1.0]), **args)


V_FORMATION = np.array([[0.0, 0.0], [-30.0, 30.0], [-30.0, -30.0], [-60.0, 60.0], [-60.0, -60.0]])


def test_a_fixed_family_is_its_base_formation():
    r = sdfast.standby_for_family(sdfast.family(V_FORMATION), samples=50)
    assert np.allclose(r.x, V_FORMATION, atol=1e-9) and np.allclose(r.fun, 0.0, atol=1e-9)


def test_a_family_and_its_sampler_give_the_same_points():
    fam = sdfast.family(V_FORMATION, scale=(0.5, 2.0), rotation=(-0.3, 0.3))
    a = sdfast.standby_for_family(fam, samples=2000, seed=5)
    b = sdfast.standby_for_family(fam.sample, samples=2000, seed=5)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.fun_se, b.fun_se)


def test_an_annulus_of_slots_has_its_median_at_the_leader_and_the_error_bar_shrinks():
    annulus = sdfast.family([[100.0, 0.0]], scale=(0.2, 1.0), rotation=(-np.pi, np.pi))
    small, big = (sdfast.standby_for_family(annulus, samples=n, seed=1) for n in (10_000, 100_000))
    assert np.linalg.norm(big.x[0]) < 2.0 and math.isclose(big.fun[0], 60.0, rel_tol=1e-2)
    ratio = small.fun_se[0] / big.fun_se[0]
    assert 0.8 * math.sqrt(10) < ratio < 1.25 * math.sqrt(10)


def test_formation_standby_points_of_a_family_are_no_slower_than_the_per_uav_ones():
    fam = sdfast.family(V_FORMATION, scale=(0.5, 2.0), rotation=(-0.3, 0.3))
    r = sdfast.standby_for_family(fam, objective="time", samples=20_000, formation_samples=100, **SPEEDS)
    drawn = np.transpose(fam.sample(np.random.default_rng(0), 20_000), (1, 0, 2))
    per_uav = sdfast.move_time(drawn - r.x[:, None, :], **SPEEDS).max(axis=0).mean()
    assert r.formation_time <= per_uav + 3 * r.formation_time_se


@pytest.mark.parametrize(
    "call, error, text",
    [
        (lambda: sdfast.standby_for_family(lambda rng, n: np.zeros((n, 2)), samples=10), sdfast.SdfastError, "formations: the sampler must return"),
        (lambda: sdfast.standby_for_family([[0, 0]], samples=10), TypeError, "formations: expected"),
        (lambda: sdfast.standby_for_family(lambda rng, n: np.full((n, 2, 2), np.nan), samples=10), sdfast.SdfastError, "formations: "),
        (lambda: sdfast.standby_for_family(sdfast.family(V_FORMATION), formation_samples=5), sdfast.SdfastError, "leader_speed: formation standby"),
        (lambda: sdfast.family(V_FORMATION, scale=(2.0, 1.0)), sdfast.SdfastError, "scale: expected \\(low, high\\)"),
        (lambda: sdfast.family([[0.0], [1.0]]), sdfast.SdfastError, "base: expected shape"),
    ],
)
def test_bad_family_input_is_a_clear_error(call, error, text):
    with pytest.raises(error, match=text):
        call()


def test_one_uav_formation_is_the_uav_and_the_last_uav_sets_the_pace():
    sector = sdfast.density.polygon([[0, 0], [400, -100], [400, 100]])
    args = dict(horizon=5, samples=30_000, seed=2, **SPEEDS)
    alone = sdfast.evaluate_density(sector, start=[200.0, 0.0], **args)
    one = sdfast.evaluate_formation_density([sector], start=[[200.0, 0.0]], **args)
    assert one.delta_avg == alone.delta_avg and one.tp_mean == alone.mc_tp_mean
    other = sdfast.density.box([-300.0, 50.0], [-100.0, 250.0])
    two = sdfast.evaluate_formation_density([sector, other], start=[[200.0, 0.0], [-200.0, 150.0]], **args)
    # Each command waits for the slower UAV: at least the first UAV's own times.
    assert two.t0_mean >= alone.mc_t0_mean - 5 * alone.mc_t0_se
    assert two.tp_mean >= alone.mc_tp_mean - 5 * alone.mc_tp_se


def test_formation_nodes_against_enumeration():
    import itertools

    a = np.array([[0.0, 0.0], [200.0, 50.0]])
    b = np.array([[-100.0, 100.0], [-50.0, -120.0], [30.0, 30.0]])
    qa, qb = np.array([0.6, 0.4]), np.array([0.2, 0.5, 0.3])
    start, sd, horizon = np.array([[10.0, 0.0], [-20.0, 0.0]]), np.array([[100.0, 20.0], [-40.0, 0.0]]), 2
    tau = lambda p, q: ref.move_time(np.asarray(q) - np.asarray(p), **SPEEDS)  # noqa: E731
    e_delta = e_t0 = 0.0
    for seq_a in itertools.product(range(2), repeat=horizon):
        for seq_b in itertools.product(range(3), repeat=horizon):
            prob = float(np.prod(qa[list(seq_a)]) * np.prod(qb[list(seq_b)]))
            t0 = sum(max(tau(sd[0], a[i]), tau(sd[1], b[j])) for i, j in zip(seq_a, seq_b))
            tp, pa, pb = 0.0, start[0], start[1]
            for i, j in zip(seq_a, seq_b):
                tp += max(tau(pa, a[i]), tau(pb, b[j]))
                pa, pb = a[i], b[j]
            e_delta += prob * (1 - t0 / tp)
            e_t0 += prob * t0
    r = sdfast.evaluate_formation_density(
        [sdfast.density.nodes(a, qa), sdfast.density.nodes(b, qb)], start=start, standby=sd, horizon=horizon, samples=200_000, **SPEEDS
    )
    assert abs(r.delta_avg - e_delta) < 5 * r.delta_avg_se
    assert abs(r.t0_mean - e_t0) < 5 * r.t0_se


def test_bad_formation_density_input():
    box = sdfast.density.box([0.0, 0.0], [1.0, 1.0])
    with pytest.raises(sdfast.SdfastError, match="start: points up to 1e\\+308 m from the leader: the Monte Carlo takes points within 5e\\+149 m"):
        sdfast.evaluate_formation_density([box, box], start=[[1e308, -1e308], [0, 0]], horizon=2, samples=1000, **SPEEDS)
    far = sdfast.density.box([0.0, 0.0], [1e200, 1.0])
    with pytest.raises(sdfast.SdfastError, match="density: points up to 1e\\+200 m"):
        sdfast.evaluate_formation_density([box, far], start=[[0, 0], [0, 0]], horizon=2, samples=1000, **SPEEDS)
    with pytest.raises(sdfast.SdfastError, match="start: points up to 1e\\+308 m"):
        sdfast.evaluate_density(box, start=[1e308, -1e308], horizon=2, samples=1000, **SPEEDS)
    with pytest.raises(TypeError, match="densities: expected a non-empty list"):
        sdfast.evaluate_formation_density(box, start=[[0, 0]], horizon=2, **SPEEDS)
    with pytest.raises(sdfast.SdfastError, match="start: expected shape \\(2, 2\\)"):
        sdfast.evaluate_formation_density([box, box], start=[[0, 0]], horizon=2, **SPEEDS)
    with pytest.raises(sdfast.SdfastError, match="densities: every UAV's density needs the same dimension"):
        sdfast.evaluate_formation_density([box, sdfast.density.box([0.0], [1.0])], start=[[0, 0], [0, 0]], horizon=2, **SPEEDS)


def test_a_family_mission_against_numpy():
    fam = sdfast.family(V_FORMATION, scale=(0.5, 2.0), rotation=(-0.6, 0.4))
    start = V_FORMATION * 1.2
    sd = sdfast.standby_for_family(fam, objective="time", samples=20_000, **SPEEDS).x
    r = sdfast.evaluate_family(fam, horizon=6, start=start, standby=sd, samples=100_000, seed=3, **SPEEDS)
    t0, tp = ref.family_mission_times(V_FORMATION, fam.scale, fam.rotation, start, sd, 6, 100_000, np.random.default_rng(9), **SPEEDS)
    delta = 1 - t0 / tp
    for ours, se, theirs in [(r.t0_mean, r.t0_se, t0), (r.tp_mean, r.tp_se, tp), (r.delta_avg, r.delta_avg_se, delta)]:
        both = math.hypot(se, theirs.std() / math.sqrt(theirs.size))
        assert abs(ours - theirs.mean()) < 5 * both
    assert abs(r.faster_share - (t0 < tp).mean()) < 5 * math.hypot(r.faster_share_se, 0.5 / math.sqrt(t0.size))
    # The histogram holds every scenario, and its mean is Delta's within half a bin.
    assert r.delta_hist.sum() + r.delta_below == r.samples - r.pathological
    centres = (r.delta_edges[1:] + r.delta_edges[:-1]) / 2
    if r.delta_below == 0:
        assert abs((r.delta_hist * centres).sum() / r.delta_hist.sum() - r.delta_avg) <= (r.delta_edges[1] - r.delta_edges[0]) / 2


def test_a_fixed_family_mission_is_exact():
    fam = sdfast.family(V_FORMATION, scale=(1.5, 1.5), rotation=(0.3, 0.3))
    slots = fam.sample(np.random.default_rng(0), 1)[0]
    start = np.zeros_like(V_FORMATION)
    sd = V_FORMATION + 7.0
    r = sdfast.evaluate_family(fam, horizon=4, start=start, standby=sd, samples=1000, **SPEEDS)
    t0 = 4 * sdfast.move_time(slots - sd, **SPEEDS).max()
    tp = sdfast.move_time(slots - start, **SPEEDS).max()
    assert math.isclose(r.t0_mean, t0, rel_tol=1e-12) and math.isclose(r.tp_mean, tp, rel_tol=1e-12)
    assert r.t0_se < 1e-9 * t0 and r.tp_se < 1e-9 * tp


def test_the_family_default_standby_points_are_its_time_optimal_ones():
    fam = sdfast.family(V_FORMATION, scale=(0.5, 2.0), rotation=(-0.3, 0.3))
    r = sdfast.evaluate_family(fam, horizon=3, samples=2000, **SPEEDS)
    sd = sdfast.standby_for_family(fam, objective="time", samples=2000, **SPEEDS).x
    assert np.array_equal(r.standby, sd)
    assert np.array_equal(sdfast.evaluate_family(fam, horizon=3, samples=2000, standby=sd, start=V_FORMATION, **SPEEDS).delta_hist, r.delta_hist)


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        ({"formations": "V"}, TypeError, "formations: expected an sdfast.density.Family"),
        ({"start": [[0, 0]]}, sdfast.SdfastError, "start: expected shape \\(5, 2\\)"),
        ({"standby": np.zeros((5, 3))}, sdfast.SdfastError, "standby: expected shape \\(5, 2\\)"),
        ({"samples": 10**8}, sdfast.SdfastError, "samples: .* more than max_draws"),
        ({"horizon": 0}, sdfast.SdfastError, "horizon"),
    ],
)
def test_bad_family_mission_input_is_a_clear_error(kwargs, error, text):
    args = {"formations": sdfast.family(V_FORMATION, scale=(0.5, 2.0)), "horizon": 3, "samples": 100, **SPEEDS, **kwargs}
    with pytest.raises(error, match=text):
        sdfast.evaluate_family(**args)


@pytest.mark.parametrize(
    "kwargs, text",
    [({"scale": (-1.0, 1.0)}, "scale: a scale must be >= 0"), ({"rotation": (-4.0, 3.0)}, "rotation: the range spans more than a full turn")],
)
def test_negative_scales_and_rotations_beyond_a_turn_are_refused(kwargs, text):
    with pytest.raises(sdfast.SdfastError, match=text):
        sdfast.family(V_FORMATION, **kwargs)


def test_the_avx2_and_portable_monte_carlo_give_the_same_bits():
    import os
    import subprocess
    import sys

    code = (
        "import sdfast; f = sdfast.family([[0, 0], [-30, 30], [-30, -30]], scale=(0.5, 2), rotation=(-0.3, 0.3)); "
        "r = sdfast.evaluate_family(f, horizon=40, samples=3000, seed=5, leader_speed=5, max_speed=20); "
        "print(r.t0_mean.hex(), r.tp_mean.hex(), r.delta_avg.hex(), r.delta_avg_se.hex())"
    )
    outs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env={**os.environ, **env}).stdout
        for env in ({}, {"SDFAST_KERNEL": "scalar"})
    ]
    assert outs[0] == outs[1] and outs[0].strip()


def test_families_take_the_formation_standby_choice():
    base = [[0.0, 40.0], [0.0, -40.0], [-40.0, 0.0]]
    fam = sdfast.family(base, scale=(0.5, 1.5), rotation=(-0.3, 0.3))
    results = {}
    for choice in ("time", "formation"):
        m = sdfast.ContinuousMission(leader_speed=15.0, max_speed=25.0, horizon=5, start=base, family=fam, samples=20000, standby=choice)
        results[choice] = sdfast.evaluate_continuous(m)
    # The same seeded scenarios: waiting for the whole formation is no slower for it.
    time_t0, formation_t0 = results["time"].formation.t0_mean, results["formation"].formation.t0_mean
    assert formation_t0 <= time_t0 + 3 * results["formation"].formation.t0_error
    assert results["formation"].standby_objective == "formation"
    region = sdfast.density.box([0.0, 0.0], [10.0, 10.0])
    with pytest.raises(sdfast.MissionError, match='^standby: "formation" needs a family'):
        sdfast.ContinuousMission(leader_speed=15.0, max_speed=25.0, horizon=2, start=[[0.0, 0.0]], regions=[region], standby="formation")
