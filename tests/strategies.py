"""Hypothesis strategies for point sets."""

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

# Magnitudes below 1e-6 become 0: squared distances of 1e-160 underflow in any norm.
coords = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False).map(lambda v: 0.0 if abs(v) < 1e-6 else v)
positive = st.floats(0.01, 100.0)


@st.composite
def point_sets(draw, dims=(1, 2, 3, 4, 6), min_m=1, max_m=10, weighted=None):
    """Arbitrary (often degenerate) sets: duplicates, zeros, collinear points all occur."""
    d = draw(st.sampled_from(dims))
    m = draw(st.integers(min_m, max_m))
    pts = draw(hnp.arrays(np.float64, (m, d), elements=coords))
    use_weights = draw(st.booleans()) if weighted is None else weighted
    w = draw(hnp.arrays(np.float64, (m,), elements=positive)) if use_weights else None
    return pts, w


@st.composite
def generic_sets(draw, dims=(2, 3, 5), min_m=3, max_m=12):
    """Well-spread random sets (normal coordinates, weights bounded away from 0): well posed."""
    seed = draw(st.integers(0, 2**32 - 1))
    d = draw(st.sampled_from(dims))
    m = draw(st.integers(min_m, max_m))
    rng = np.random.default_rng(seed)
    scale = 10.0 ** draw(st.integers(-3, 4))
    return rng.normal(size=(m, d)) * scale, rng.uniform(0.2, 1.0, size=m), rng
