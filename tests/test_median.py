"""sdfast.geometric_median against the NumPy reference, optimality, invariances and the thesis' cases."""

import doctest
import os

import numpy as np
import pytest
import sdfast
import sdfast.median
from hypothesis import assume, given
from hypothesis import strategies as st
from sdfast import reference as ref
from strategies import generic_sets, point_sets


def f(points, weights, x):
    w = np.ones(len(points)) if weights is None else weights
    return ref.objective(points, w, x)


def scale_of(points):
    return max(float(np.max(np.linalg.norm(points - points.mean(axis=0), axis=1))), 1e-300)


def random_rotation(rng, d):
    q, r = np.linalg.qr(rng.normal(size=(d, d)))
    return q * np.sign(np.diag(r))


# ---------------------------------------------------------------- against the reference


@given(point_sets())
def test_matches_reference_and_certificate_holds(case):
    pts, w = case
    res = sdfast.geometric_median(pts, w)
    assert res.success, res.message
    assert np.all(np.isfinite(res.x)) and np.isfinite(res.fun) and res.gap >= 0
    weights = np.ones(len(pts)) if w is None else w
    x_ref = ref.geometric_median(pts, weights, max_iter=20_000)
    f_ref = f(pts, w, x_ref)
    slack = 1e-12 * (scale_of(pts) + np.max(np.abs(pts))) * weights.sum()
    # The reported value is the objective at x, at least as good as the reference ...
    assert res.fun == pytest.approx(f(pts, w, res.x), rel=1e-12, abs=slack)
    assert res.fun <= f_ref * (1 + 1e-9) + slack
    # ... and the certificate is a valid lower bound: no point does better than fun - gap.
    assert res.fun - res.gap <= f_ref * (1 + 1e-12) + slack
    # Default tolerance: relative gap 1e-12 (plus the rounding floor of degenerate scales),
    # unless float64 cannot certify that much here (status 6, still a success).
    if res.status != 6:
        assert res.gap <= 1e-12 * res.fun + 1e-14 * scale_of(pts) * weights.sum()


def test_optimum_very_close_to_a_data_point_converges_to_the_rounding_limit():
    # Found by hypothesis: the optimum lies 7e-5 from (1, 0, 0), at scale 65.
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [65.0, 0.5, 0.0]])
    res = sdfast.geometric_median(pts)
    assert res.success and res.status in (0, 6) and res.vertex == -1
    assert res.gap <= 1e-11 * res.fun
    assert res.fun <= f(pts, None, ref.geometric_median(pts, max_iter=20_000)) * (1 + 1e-13)


@given(generic_sets())
def test_point_matches_reference_on_well_posed_sets(case):
    pts, w, _ = case
    res = sdfast.geometric_median(pts, w)
    x_ref = ref.geometric_median(pts, w)
    assert res.unique
    np.testing.assert_allclose(res.x, x_ref, rtol=0, atol=1e-6 * scale_of(pts))


@given(generic_sets(dims=(2, 3, 4)), st.integers(1, 6))
def test_optimal_against_perturbations(case, k):
    pts, w, rng = case
    res = sdfast.geometric_median(pts, w)
    s = scale_of(pts)
    for step in (1e-3, 1e-6):
        for _ in range(k):
            y = res.x + rng.normal(size=pts.shape[1]) * step * s
            assert f(pts, w, y) >= res.fun - res.gap - 1e-14 * s * w.sum()


def test_many_points_use_lazy_vertex_tests():
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(300, 3)) * 50
    w = rng.uniform(0.1, 1, size=300)
    res = sdfast.geometric_median(pts, w)
    assert res.success
    assert res.fun <= f(pts, w, ref.geometric_median(pts, w)) * (1 + 1e-12)
    w[17] = w.sum()  # now q_17 >= 1/2
    res = sdfast.geometric_median(pts, w)
    assert res.vertex == 17 and np.array_equal(res.x, pts[17])


# ---------------------------------------------------------------- batches


@given(st.integers(0, 2**32 - 1), st.sampled_from([1, 2, 3, 5]), st.integers(1, 9), st.integers(1, 40))
def test_batch_equals_one_set_at_a_time(seed, d, m, b):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(b, m, d))
    w = rng.uniform(0, 1, size=(b, m)) + 0.01
    batch = sdfast.geometric_median(pts, w)
    assert batch.x.shape == (b, d) and batch.segment.shape == (b, 2, d) and batch.fun.shape == (b,)
    for i in range(b):
        one = sdfast.geometric_median(pts[i], w[i])
        for key in ("x", "fun", "gap", "nit", "vertex", "unique", "segment", "success", "status", "message"):
            assert np.array_equal(batch[key][i], one[key]), key


def _bits(res):
    return {k: np.asarray(res[k]).tobytes() for k in ("x", "fun", "gap", "nit", "vertex", "unique", "segment", "status")}


@given(
    seed=st.integers(0, 2**32 - 1),
    m=st.sampled_from([3, 4, 5, 6, 8, 11, 16, 32, 33]),
    b=st.integers(2, 41),
    kind=st.sampled_from(["random", "vertex", "collinear", "coincident", "zero weight", "far", "tiny", "huge"]),
    tol=st.sampled_from([1e-12, 1e-3, 1e-15]),
    max_iter=st.sampled_from([1000, 1, 2, 3]),
)
def test_sets_in_flight_give_the_one_set_bits(seed, m, b, kind, tol, max_iter):
    # 3-D batches of 5 to 32 points run four sets in flight per thread (where the processor has
    # AVX2); SDFAST_KERNEL=scalar forces one at a time, the reference. Batches of every size
    # mod 8; vertex optima, collinear and coincident points, zero weights, sets far from the
    # origin (status 6), iteration caps (status 4) and loose tolerances (the first iteration).
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(b, m, 3))
    w = rng.uniform(0.01, 1.0, size=(b, m))
    pick = rng.random(b) < 0.5
    if kind == "vertex":
        w[pick, 0] = 10.0
    elif kind == "collinear":
        pts[pick] = pts[pick][:, :, :1] * np.array([1.0, 2.0, -1.0])
    elif kind == "coincident":
        pts[pick, 1] = pts[pick, 0]
    elif kind == "zero weight":
        w[pick, 0] = 0.0
    elif kind == "far":
        pts[pick] += 1e9
    elif kind == "tiny":
        pts[pick] *= 1e-200
    elif kind == "huge":
        pts[pick] *= 1e200
    run = lambda: sdfast.geometric_median(pts, w, tol=tol, max_iter=max_iter)  # noqa: E731
    in_flight = _bits(run())
    os.environ["SDFAST_KERNEL"] = "scalar"
    try:
        one_at_a_time = _bits(run())
    finally:
        del os.environ["SDFAST_KERNEL"]
    assert in_flight == one_at_a_time


def test_batch_shapes_and_broadcasting():
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(4, 5, 6, 3))
    shared = rng.uniform(0.1, 1, size=6)
    res = sdfast.geometric_median(pts, shared)
    assert res.x.shape == (4, 5, 3) and res.message.shape == (4, 5)
    np.testing.assert_array_equal(res.x[2, 3], sdfast.geometric_median(pts[2, 3], shared).x)
    # Weights with a batch shape broadcast the points.
    many = rng.uniform(0.1, 1, size=(7, 6))
    res = sdfast.geometric_median(pts[0, 0], many)
    assert res.x.shape == (7, 3)
    np.testing.assert_array_equal(res.x[5], sdfast.geometric_median(pts[0, 0], many[5]).x)
    # (1, M) weights are shared by every set.
    np.testing.assert_array_equal(sdfast.geometric_median(pts, shared[None]).x, sdfast.geometric_median(pts, shared).x)
    empty = sdfast.geometric_median(np.zeros((0, 4, 2)))
    assert empty.x.shape == (0, 2) and empty.success.shape == (0,)


def test_workers_give_identical_results():
    rng = np.random.default_rng(2)
    pts = rng.normal(size=(3000, 8, 3))
    w = rng.uniform(0.1, 1, size=(3000, 8))
    base = sdfast.geometric_median(pts, w, workers=1)
    for workers in (2, None, -1):
        other = sdfast.geometric_median(pts, w, workers=workers)
        np.testing.assert_array_equal(base.x, other.x)
        np.testing.assert_array_equal(base.nit, other.nit)


def test_large_batch_stays_in_order_across_chunks():
    rng = np.random.default_rng(3)
    pts = rng.normal(size=(70_000, 3, 2))
    res = sdfast.geometric_median(pts)
    idx = [0, 65_535, 65_536, 69_999]
    for i in idx:
        np.testing.assert_array_equal(res.x[i], sdfast.geometric_median(pts[i]).x)


# ---------------------------------------------------------------- invariances


@given(generic_sets())
def test_translation_invariance(case):
    pts, w, rng = case
    t = rng.normal(size=pts.shape[1]) * scale_of(pts) * 10
    a, b = sdfast.geometric_median(pts, w), sdfast.geometric_median(pts + t, w)
    np.testing.assert_allclose(b.x, a.x + t, atol=1e-7 * scale_of(pts) * 10)
    assert b.fun == pytest.approx(a.fun, rel=1e-9)


@given(generic_sets())
def test_rotation_invariance(case):
    pts, w, rng = case
    rot = random_rotation(rng, pts.shape[1])
    a, b = sdfast.geometric_median(pts, w), sdfast.geometric_median(pts @ rot.T, w)
    np.testing.assert_allclose(b.x, rot @ a.x, atol=1e-7 * scale_of(pts))
    assert b.fun == pytest.approx(a.fun, rel=1e-10)
    assert b.vertex == a.vertex


@given(generic_sets())
def test_permutation_invariance(case):
    pts, w, rng = case
    perm = rng.permutation(len(pts))
    a, b = sdfast.geometric_median(pts, w), sdfast.geometric_median(pts[perm], w[perm])
    np.testing.assert_allclose(b.x, a.x, atol=1e-7 * scale_of(pts))
    if a.vertex >= 0:
        assert perm[b.vertex] == a.vertex


@given(generic_sets(), st.floats(1e-3, 1e3))
def test_weight_scaling_invariance(case, c):
    pts, w, _ = case
    a, b = sdfast.geometric_median(pts, w), sdfast.geometric_median(pts, w * c)
    np.testing.assert_allclose(b.x, a.x, atol=1e-7 * scale_of(pts))
    assert b.fun == pytest.approx(a.fun * c, rel=1e-10)


@given(generic_sets(), st.floats(1e-3, 1e3))
def test_uniform_scaling(case, c):
    pts, w, _ = case
    a, b = sdfast.geometric_median(pts, w), sdfast.geometric_median(pts * c, w)
    np.testing.assert_allclose(b.x, a.x * c, atol=1e-7 * scale_of(pts) * c)
    assert b.fun == pytest.approx(a.fun * c, rel=1e-10)


# ---------------------------------------------------------------- the thesis' rules


@given(generic_sets(dims=(2, 3, 6), min_m=3), st.data())
def test_half_weight_point_is_optimal(case, data):
    """Thesis Proposition 2: a point holding at least half the weight is the median."""
    pts, w, _ = case
    i = data.draw(st.integers(0, len(pts) - 1))
    w = w.copy()
    w[i] = (w.sum() - w[i]) * data.draw(st.floats(1.0, 3.0))
    res = sdfast.geometric_median(pts, w)
    assert res.vertex == i and res.status == 1 and res.gap <= 1e-12 * res.fun
    assert np.array_equal(res.x, pts[i])


@given(st.floats(120.0, 179.0), st.floats(0.1, 10.0), st.floats(-180, 180), st.booleans())
def test_triangle_with_obtuse_angle_of_120_degrees_or_more(angle, r, turn, closed):
    th, ph = np.radians(angle), np.radians(turn)
    tri = np.array([[0.0, 0.0], [1.0, 0.0], [r * np.cos(th), r * np.sin(th)]])
    rot = np.array([[np.cos(ph), -np.sin(ph)], [np.sin(ph), np.cos(ph)]])
    res = sdfast.geometric_median(tri @ rot.T + 5.0, closed_form=closed)
    assert res.vertex == 0
    np.testing.assert_array_equal(res.x, (tri @ rot.T + 5.0)[0])


@given(generic_sets(dims=(2, 3, 4), min_m=3, max_m=3), st.booleans())
def test_torricelli_point_sees_each_side_at_120_degrees(case, closed):
    pts, _, _ = case
    res = sdfast.geometric_median(pts, closed_form=closed)
    if res.vertex >= 0:
        # Then the triangle has an angle of at least 120 degrees there.
        i = res.vertex
        u, v = pts[(i + 1) % 3] - pts[i], pts[(i + 2) % 3] - pts[i]
        assert u @ v <= -0.5 * np.linalg.norm(u) * np.linalg.norm(v) * (1 - 1e-9)
        return
    units = (pts - res.x) / np.linalg.norm(pts - res.x, axis=1)[:, None]
    for a, b in ((0, 1), (1, 2), (0, 2)):
        assert units[a] @ units[b] == pytest.approx(-0.5, abs=1e-7)
    np.testing.assert_allclose(res.x, ref.fermat_point(*pts), atol=1e-8 * scale_of(pts))


def random_quadrilateral(rng, convex):
    if convex:
        ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
        assume(np.min(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) > 0.3)
        pts = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.5, 2, size=(4, 1))
        assume(ref.quadrilateral_median(pts).tolist() not in pts.tolist())
    else:
        tri = rng.normal(size=(3, 2)) * 3
        bary = rng.dirichlet(np.ones(3))
        pts = np.vstack([tri, bary @ tri])[rng.permutation(4)]
    return pts


@given(st.integers(0, 2**32 - 1), st.booleans(), st.booleans(), st.booleans())
def test_proposition_1_four_equal_weight_points(seed, convex, in_3d, closed):
    """Thesis Proposition 1: diagonal crossing if convex, else the interior vertex."""
    rng = np.random.default_rng(seed)
    pts = random_quadrilateral(rng, convex)
    expected = ref.quadrilateral_median(pts)
    if in_3d:  # the same quadrilateral on a tilted plane in 3-D
        rot = random_rotation(rng, 3)
        pts, expected = np.c_[pts, np.zeros(4)] @ rot.T, rot @ np.r_[expected, 0.0]
    res = sdfast.geometric_median(pts, closed_form=closed)
    assert res.success
    np.testing.assert_allclose(res.x, expected, atol=1e-8)
    if closed:
        assert res.status in (1, 2)  # closed form (or the vertex test)
    if not convex:
        assert res.vertex >= 0


@given(st.integers(0, 2**32 - 1), st.sampled_from([3, 4]), st.sampled_from([2, 3, 5]))
def test_closed_forms_agree_with_the_iteration(seed, m, d):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(m, d))
    if m == 4 and d > 2:  # Proposition 1 needs coplanar points
        pts = np.c_[pts[:, :2], np.zeros((4, d - 2))] @ random_rotation(rng, d).T
    closed = sdfast.geometric_median(pts)
    iterated = sdfast.geometric_median(pts, closed_form=False)
    assert closed.status in (1, 2) and iterated.status in (0, 1)
    np.testing.assert_allclose(closed.x, iterated.x, atol=1e-7)
    assert closed.fun == pytest.approx(iterated.fun, rel=1e-12)


def test_unequal_weights_do_not_use_proposition_1():
    """With unequal weights the diagonal rule is wrong; the solver must not use it."""
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    w = np.array([1.0, 1.2, 1.0, 1.0])
    res = sdfast.geometric_median(pts, w)
    assert res.status != 2
    assert not np.allclose(res.x, ref.quadrilateral_median(pts))
    assert res.fun <= f(pts, w, ref.geometric_median(pts, w)) * (1 + 1e-12)


def test_thesis_example_3_and_4_standby_points():
    # Example 3: equal weights, three slots collinear: the middle one is the SD point.
    uav2 = np.array([[0, 1000], [1000, 1000], [-1000, 1000], [1000, 0]], dtype=float)
    uav3 = np.array([[0, -1000], [1000, -1000], [-1000, -1000], [-1000, 0]], dtype=float)
    res = sdfast.geometric_median(np.stack([uav2, uav3]))
    np.testing.assert_array_equal(res.x, [[0, 1000], [0, -1000]])
    np.testing.assert_array_equal(res.vertex, [0, 0])
    # Example 4: q = (0.5, 0.25, 0.25), so slot 1 by Proposition 2.
    q = np.bincount(np.array([1, 1, 2, 3]) - 1) / 4
    slots = np.array([[[0, 1000], [1000, 1000], [1000, 0]], [[0, -1000], [1000, -1000], [-1000, 0]]], dtype=float)
    res = sdfast.geometric_median(slots, q)
    np.testing.assert_array_equal(res.x, slots[:, 0])


# ---------------------------------------------------------------- degenerate sets


@given(st.integers(0, 2**32 - 1), st.sampled_from([1, 2, 3]), st.integers(2, 9))
def test_collinear_sets_give_the_weighted_median_on_the_line(seed, d, m):
    rng = np.random.default_rng(seed)
    t = rng.integers(-5, 6, size=m).astype(float)
    w = rng.integers(1, 4, size=m).astype(float)
    e = rng.normal(size=d)
    e /= np.linalg.norm(e)
    origin = rng.normal(size=d)
    pts = origin + np.outer(t, e)
    lo, hi = ref.weighted_median_1d(t, w)
    res = sdfast.geometric_median(pts, w)
    assert res.success and res.status in (1, 2, 3)  # vertex, all points coincide, or the line rule
    np.testing.assert_allclose(res.x, origin + 0.5 * (lo + hi) * e, atol=1e-9)
    assert res.unique == (lo == hi)
    ends = sorted([float(res.segment[0] @ e - origin @ e), float(res.segment[1] @ e - origin @ e)])
    np.testing.assert_allclose(ends, [lo, hi], atol=1e-9)
    if res.unique:
        assert res.vertex >= 0 and t[res.vertex] == lo
    else:
        assert res.vertex == -1


def test_two_points():
    a, b = [0.0, 0.0, 0.0], [3.0, 4.0, 0.0]
    tie = sdfast.geometric_median([a, b])
    assert not tie.unique and tie.vertex == -1
    np.testing.assert_array_equal(tie.x, [1.5, 2.0, 0.0])
    np.testing.assert_array_equal(tie.segment, [a, b])
    assert tie.fun == pytest.approx(5.0)
    heavy = sdfast.geometric_median([a, b], [1.0, 2.0])
    assert heavy.unique and heavy.vertex == 1 and np.array_equal(heavy.x, b)


def test_one_point_and_coincident_points():
    one = sdfast.geometric_median([[1.0, 2.0]])
    assert one.vertex == 0 and one.fun == 0 and np.array_equal(one.x, [1.0, 2.0])
    same = sdfast.geometric_median([[1.0, 2.0]] * 5)
    assert same.vertex == 0 and np.array_equal(same.x, [1.0, 2.0])


@given(generic_sets(min_m=3), st.data())
def test_coincident_points_merge_and_zero_weights_drop(case, data):
    pts, w, rng = case
    i = data.draw(st.integers(0, len(pts) - 1))
    split = data.draw(st.floats(0.1, 0.9))
    dup = np.vstack([pts, pts[i]])
    dw = np.r_[w, w[i] * (1 - split)]
    dw[i] *= split
    a, b = sdfast.geometric_median(pts, w), sdfast.geometric_median(dup, dw)
    np.testing.assert_allclose(b.x, a.x, atol=1e-7 * scale_of(pts))
    assert b.fun == pytest.approx(a.fun, rel=1e-10)
    ghost = np.vstack([pts, rng.normal(size=pts.shape[1]) * 1e3])
    c = sdfast.geometric_median(ghost, np.r_[w, 0.0])
    np.testing.assert_allclose(c.x, a.x, atol=1e-7 * scale_of(pts))


def test_iteration_limit_is_reported_not_raised():
    rng = np.random.default_rng(5)
    pts, w = rng.normal(size=(8, 3)), rng.uniform(0.5, 1, 8)
    assert sdfast.geometric_median(pts, w).vertex == -1
    res = sdfast.geometric_median(pts, w, max_iter=1)
    assert not res.success and res.status == 4 and "iteration limit" in res.message
    assert np.all(np.isfinite(res.x)) and 0 < res.gap < np.inf and res.nit == 1
    loose = sdfast.geometric_median(pts, w, tol=1e-2)
    assert loose.success and loose.gap <= 1e-2 * loose.fun and loose.nit <= res.nit + 3


def test_result_object():
    res = sdfast.geometric_median([[0, 0], [1, 0], [0, 1]])
    assert isinstance(res, sdfast.MedianResult) and isinstance(res, dict)
    assert res["x"] is res.x and "fun" in dir(res) and "message" in repr(res)
    with pytest.raises(AttributeError):
        res.nonexistent  # noqa: B018
    assert isinstance(res.fun, float) and isinstance(res.nit, int) and isinstance(res.success, bool)


def test_docstring_examples():
    assert doctest.testmod(sdfast.median).failed == 0


# ---------------------------------------------------------------- bad input


GOOD = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]


@pytest.mark.parametrize(
    ("args", "kwargs", "exc", "text"),
    [
        (([[0.0, np.nan], [1, 1]],), {}, ValueError, "points: point 0 has a NaN or infinite"),
        ((np.array([[[0.0, 0.0]], [[np.inf, 1.0]]]),), {}, ValueError, "points: set 1, point 0"),
        (([1.0, 2.0],), {}, ValueError, "points: expected shape (..., M, D)"),
        ((3.0,), {}, ValueError, "points: expected shape"),
        ((np.zeros((0, 2)),), {}, ValueError, "M = 0"),
        ((np.zeros((3, 0)),), {}, ValueError, "D = 0"),
        (([[0, 0], [1]],), {}, ValueError, "points: not a rectangular array"),
        (([["a", "b"]],), {}, TypeError, "points: expected real numbers"),
        ((np.array([[1j, 2]]),), {}, TypeError, "points: expected real numbers"),
        ((np.array([[True, False]]),), {}, TypeError, "points: expected real numbers"),
        ((GOOD, [1.0, -1.0, 1.0]), {}, ValueError, "weights: weight 1 is -1"),
        ((GOOD, [1.0, np.nan, 1.0]), {}, ValueError, "weights: weight 1 is NaN"),
        ((GOOD, [0.0, 0.0, 0.0]), {}, ValueError, "weights: all weights are zero"),
        ((GOOD, [1.0, 1.0]), {}, ValueError, "weights: shape (2,) does not broadcast"),
        ((GOOD, 1.0), {}, ValueError, "weights: expected shape (..., M)"),
        ((GOOD, ["x", "y", "z"]), {}, TypeError, "weights: expected real numbers"),
        ((GOOD,), {"tol": 0.0}, ValueError, "tol: must be finite and > 0"),
        ((GOOD,), {"tol": float("nan")}, ValueError, "tol"),
        ((GOOD,), {"tol": "1e-9"}, TypeError, "tol: expected a real number"),
        ((GOOD,), {"max_iter": 0}, ValueError, "max_iter: must be >= 1"),
        ((GOOD,), {"max_iter": 2.5}, TypeError, "max_iter: expected an integer"),
        ((GOOD,), {"workers": 0}, ValueError, "workers: must be a positive thread count"),
        ((GOOD,), {"workers": 1.5}, TypeError, "workers: expected an integer"),
        ((GOOD,), {"closed_form": "yes"}, TypeError, "closed_form: expected True or False"),
    ],
)
def test_bad_input_names_the_argument(args, kwargs, exc, text):
    with pytest.raises(exc) as info:
        sdfast.geometric_median(*args, **kwargs)
    assert text in str(info.value)


def test_bad_weights_in_a_batch_name_the_set():
    w = np.ones((4, 3))
    w[2] = 0
    with pytest.raises(ValueError, match="weights: set 2, all weights are zero"):
        sdfast.geometric_median(np.zeros((4, 3, 2)) + np.arange(3)[:, None], w)
    big = np.random.default_rng(0).normal(size=(70_000, 3, 2))
    big[66_000, 1, 0] = np.nan
    with pytest.raises(ValueError, match="points: set 66000, point 1"):
        sdfast.geometric_median(big)
    # 3-D sets of 8 points (four in flight per thread, in blocks on both threads): the
    # first bad set in order is named, whichever thread meets it first.
    pts = np.random.default_rng(1).normal(size=(10_000, 8, 3))
    pts[9_000, 2, 1] = np.inf
    pts[5_000, 4, 0] = np.nan
    pts[300, 7, 2] = np.nan
    with pytest.raises(ValueError, match="points: set 300, point 7"):
        sdfast.geometric_median(pts)
    good = np.random.default_rng(2).normal(size=(10_000, 8, 3))
    w = np.ones((10_000, 8))
    w[7_000, 3] = -1.0
    w[9_500, 0] = np.nan
    with pytest.raises(ValueError, match="weights: set 7000, weight 3"):
        sdfast.geometric_median(good, w)
