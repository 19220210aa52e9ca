"""Markov command models (docs/model.md, "Markov commands"): the next formation drawn from a
row of a transition matrix."""

from __future__ import annotations

import numpy as np

from . import _core
from ._validate import as_float_array, integer
from .errors import SdfastError


def check_transition(transition: object, n_formations: int | None = None) -> np.ndarray:
    """A validated row-stochastic matrix (M, M): square, of size ``n_formations`` when given,
    entries finite and >= 0, rows summing to 1; errors name the entry or row.

    Parameters
    ----------
    transition : array_like, shape (M, M)
    n_formations : int, optional

    Returns
    -------
    ndarray, shape (M, M)

    Raises
    ------
    TypeError
        Non-numeric entries.
    SdfastError (a ValueError)
        Not square, of the wrong size, negative or non-finite entries, rows not summing to 1.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.check_transition([[0.2, 0.8], [0.6, 0.4]]).tolist()
    [[0.2, 0.8], [0.6, 0.4]]
    """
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

    Raises ``SdfastError`` when it is not unique (the chain has more than one closed class).

    Parameters
    ----------
    transition : array_like, shape (M, M)
        Row-stochastic (see :func:`sdfast.check_transition`).

    Returns
    -------
    ndarray, shape (M,)

    Raises
    ------
    SdfastError (a ValueError)
        An invalid matrix, or a chain with more than one closed class.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.stationary_distribution([[0.2, 0.8], [0.6, 0.4]]).round(4).tolist()
    [0.4286, 0.5714]
    """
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


#: Largest ``steps * M`` that :func:`formation_distributions` returns (8 bytes each: 800 MB).
MAX_DISTRIBUTION_ENTRIES = 10**8


#: An integer bound no horizon reaches (the horizon's own limit is checked where it applies).
UNBOUNDED = 1 << 8192


def _chain_start(transition: object, start: object, steps: object) -> tuple[np.ndarray, int, int]:
    t = check_transition(transition)
    m = t.shape[0]
    # Horizons of any size: formation_visits sums them by doubling (and says its own limit).
    first, count = integer(start, "start"), integer(steps, "steps", low=1, high=UNBOUNDED)
    if not 1 <= first <= m:
        raise SdfastError(f"start: formation {first} does not exist (formations are numbered 1..{m})")
    return t, first, count


def formation_distributions(transition: object, start: int, steps: int) -> np.ndarray:
    """``(steps, M)``: the distribution of the current formation before each of ``steps``
    commands, from formation ``start`` (numbered from 1): ``e_start T^k``, k = 0..steps-1.
    For long horizons use :func:`formation_visits`, which needs no table.

    Parameters
    ----------
    transition : array_like, shape (M, M)
    start : int
        Formation number, from 1.
    steps : int
        Commands, >= 1 (the table has ``steps`` rows).

    Returns
    -------
    ndarray, shape (steps, M)

    Raises
    ------
    SdfastError (a ValueError)
        An invalid matrix, start or step count, or a table out of proportion.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.formation_distributions([[0.2, 0.8], [0.6, 0.4]], 1, 3).round(2).tolist()
    [[1.0, 0.0], [0.2, 0.8], [0.52, 0.48]]
    """
    t, start, steps = _chain_start(transition, start, steps)
    m = t.shape[0]
    if steps * m > MAX_DISTRIBUTION_ENTRIES:
        raise SdfastError(
            f"steps: {steps} x {m} distributions would need {steps * m * 8 / 1e9:.3g} GB; "
            f"at most {MAX_DISTRIBUTION_ENTRIES} entries (formation_visits sums them without a table)"
        )
    p = np.zeros(m)
    p[start - 1] = 1.0
    out = np.empty((steps, m))
    for k in range(steps):
        out[k] = p
        p = p @ t
    return out


def formation_visits(transition: object, start: int, steps: int) -> np.ndarray:
    """``(M,)``: the expected number of commands given in each formation over ``steps``
    commands from ``start``, ``sum_k e_start T^k`` (k = 0..steps-1): the column sums of
    :func:`formation_distributions`, in O(M^3 log steps) by doubling, for any horizon.

    Parameters
    ----------
    transition : array_like, shape (M, M)
    start : int
        Formation number, from 1.
    steps : int
        Commands, >= 1, of any size.

    Returns
    -------
    ndarray, shape (M,)

    Raises
    ------
    SdfastError (a ValueError)
        An invalid matrix, start or step count.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.formation_visits([[0.2, 0.8], [0.6, 0.4]], 1, 3).round(2).tolist()
    [1.72, 1.28]
    """
    t, start, steps = _chain_start(transition, start, steps)
    m = t.shape[0]
    if steps >= 2**1023:
        raise SdfastError("steps: at most 2^1023 commands (the visit counts are floats)")
    # (sum of T^k for k < n, T^n) for the block of n = 2^j commands, and for the r done so far.
    # Rows of T^n sum to 1 and rows of the sums to n: restoring that after every product keeps
    # rounding from growing with n (squaring alone would raise it to the power n).
    def rows(a: np.ndarray, total: float) -> np.ndarray:
        return a * (total / a.sum(axis=1, keepdims=True))

    block_sum, block_power, block_len = np.eye(m), t.copy(), 1.0
    done_sum, done_power, done_len = np.zeros((m, m)), np.eye(m), 0.0
    while steps:
        if steps & 1:
            done_len += block_len
            done_sum = rows(done_sum + done_power @ block_sum, done_len)
            done_power = rows(done_power @ block_power, 1.0)
        steps >>= 1
        if steps:
            block_len *= 2.0
            block_sum = rows(block_sum + block_power @ block_sum, block_len)
            block_power = rows(block_power @ block_power, 1.0)
    return done_sum[start - 1].copy()
