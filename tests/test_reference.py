"""The NumPy reference's own closed forms, checked by their defining properties."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from sdfast import reference as ref


@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 3]))
def test_fermat_point_by_construction_sees_sides_at_120_degrees(seed, d):
    rng = np.random.default_rng(seed)
    tri = rng.normal(size=(3, d))
    x = ref.fermat_point(*tri)
    if any(np.array_equal(x, v) for v in tri):
        return
    u = (tri - x) / np.linalg.norm(tri - x, axis=1)[:, None]
    assert u[0] @ u[1] == pytest.approx(-0.5, abs=1e-9)
    assert u[1] @ u[2] == pytest.approx(-0.5, abs=1e-9)


def test_weighted_median_1d():
    assert ref.weighted_median_1d(np.array([3.0, 1.0, 2.0]), np.ones(3)) == (2.0, 2.0)
    assert ref.weighted_median_1d(np.array([0.0, 4.0]), np.ones(2)) == (0.0, 4.0)
    assert ref.weighted_median_1d(np.array([0.0, 4.0, 9.0]), np.array([1.0, 3.0, 1.0])) == (4.0, 4.0)


def test_reference_median_is_stationary():
    rng = np.random.default_rng(0)
    pts, w = rng.normal(size=(9, 3)), rng.uniform(0.1, 1, 9)
    x = ref.geometric_median(pts, w)
    u = (x - pts) / np.linalg.norm(x - pts, axis=1)[:, None]
    assert np.linalg.norm(w @ u) < 1e-10
