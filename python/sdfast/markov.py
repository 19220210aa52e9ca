"""Markov command models (docs/model.md, "Markov commands"): the next formation drawn from a
row of a transition matrix."""

from __future__ import annotations

import numpy as np

from . import _core
from ._validate import as_float_array, integer
from .errors import SdfastError


def check_transition(transition: object, n_formations: int | None = None) -> np.ndarray:
    """A validated row-stochastic matrix (M, M): square, of size ``n_formations`` when given,
    entries finite and >= 0, rows summing to 1; errors name the entry or row."""
    t = as_float_array(transition, "transition")
    if t.ndim != 2 or t.shape[0] != t.shape[1] or t.shape[0] == 0:
        raise SdfastError(f"transition: expected a square matrix, got shape {t.shape}")
    if n_formations is not None and t.shape[0] != n_formations:
        raise SdfastError(f"transition: expected {n_formations} x {n_formations} (one row per formation), got {t.shape}")
    t = np.ascontiguousarray(t)
    _core.check_transition(t)  # entries finite and >= 0, rows summing to 1 within 1e-9
    return t


def stationary_distribution(transition: object) -> np.ndarray:
    """The stationary distribution ``pi = pi T`` of a row-stochastic matrix (M,).

    Raises ``SdfastError`` when it is not unique (the chain has more than one closed class)."""
    t = check_transition(transition)
    m = t.shape[0]
    a = t.T - np.eye(m)
    if np.linalg.matrix_rank(a, tol=1e-10) < m - 1:
        raise SdfastError("transition: the chain has more than one stationary distribution (several closed classes)")
    system = np.vstack([a, np.ones((1, m))])
    rhs = np.zeros(m + 1)
    rhs[-1] = 1.0
    pi = np.linalg.lstsq(system, rhs, rcond=None)[0]
    pi = np.clip(pi, 0.0, None)
    return pi / pi.sum()


def formation_distributions(transition: object, start: int, steps: int) -> np.ndarray:
    """``(steps, M)``: the distribution of the current formation before each of ``steps``
    commands, from formation ``start`` (numbered from 1): ``e_start T^k``, k = 0..steps-1."""
    t = check_transition(transition)
    m = t.shape[0]
    start, steps = integer(start, "start"), integer(steps, "steps", low=1)
    if not 1 <= start <= m:
        raise SdfastError(f"start: formation {start} does not exist (formations are numbered 1..{m})")
    p = np.zeros(m)
    p[start - 1] = 1.0
    out = np.empty((steps, m))
    for k in range(steps):
        out[k] = p
        p = p @ t
    return out
