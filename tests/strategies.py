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


@st.composite
def extreme_sets(draw, dims=(1, 2, 3), max_m=6):
    """Sets near the float limit with weights of opposite extremes: coordinates of up to
    1e307 beside points hundreds of orders smaller, weights of 1e300, 1, 1e-300 and subnormal
    in one set (a far point of negligible weight sets the scale of the others)."""
    d = draw(st.sampled_from(dims))
    m = draw(st.integers(2, max_m))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    pts = rng.uniform(-1.0, 1.0, (m, d)) * 10.0 ** draw(st.floats(290.0, 307.5))
    shrunk = rng.random(m) < 0.5
    pts[shrunk] *= 10.0 ** -rng.uniform(0.0, 300.0, (int(shrunk.sum()), 1))
    exponents = draw(st.lists(st.sampled_from([-310, -300, -100, 0, 100, 300]), min_size=m, max_size=m))
    weights = 10.0 ** np.array(exponents, dtype=float) * rng.uniform(0.5, 1.0, m)
    return pts, weights
