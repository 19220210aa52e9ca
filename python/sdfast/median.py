"""The weighted geometric median: the distance-optimal standby (SD) position (docs/model.md,
"The standby point")."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._result import MedianResult
from ._validate import (
    as_float_array,
    boolean,
    MAX_COUNT32,
    integer,
    positive_float,
    workers_count,
)
from .errors import SdfastError


def batch_shape(pts: np.ndarray, w: np.ndarray | None) -> tuple[int, ...]:
    """The batch shape of point sets ``pts`` (..., M, D) with weights ``w`` (..., M) or None
    broadcast against them; a clear error when they do not broadcast."""
    batch: tuple[int, ...] = pts.shape[:-2]
    if w is None:
        return batch
    if w.ndim == 0:
        raise SdfastError("weights: expected shape (..., M), got a scalar")
    try:
        batch = np.broadcast_shapes(batch, w.shape[:-1])
        if w.shape[-1] not in (1, pts.shape[-2]):
            raise ValueError
    except ValueError:
        raise SdfastError(
            f"weights: shape {w.shape} does not broadcast against points' (..., M) = {pts.shape[:-1]}"
        ) from None
    return batch


def core_sets(pts: np.ndarray, w: np.ndarray | None, batch: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray | None]:
    """The core's form of a batch of shape ``batch``: points (B, M, D) and weights None, (1, M)
    when one vector serves every set, or (B, M)."""
    m, d = pts.shape[-2:]
    n_sets = int(np.prod(batch))
    p3 = np.ascontiguousarray(np.broadcast_to(pts, batch + (m, d))).reshape(n_sets, m, d)
    if w is None:
        return p3, None
    if all(s == 1 for s in w.shape[:-1]):
        return p3, np.ascontiguousarray(np.broadcast_to(w.reshape(-1), (m,))).reshape(1, m)
    return p3, np.ascontiguousarray(np.broadcast_to(w, batch + (m,))).reshape(n_sets, m)


def geometric_median(
    points: Any,
    weights: Any = None,
    *,
    tol: float = 1e-12,
    max_iter: int = 1000,
    workers: int | None = None,
    closed_form: bool = True,
) -> MedianResult:
    """Weighted geometric median (Fermat–Weber point) of one or many point sets.

    Minimizes ``f(x) = sum_j w_j |P_j - x|``. A data point is tested for optimality first
    (Kuhn's vertex test); otherwise Weiszfeld's iteration runs with the Vardi–Zhang step off
    data points and a Newton step kept only when it beats the Weiszfeld step, until a certified
    optimality gap meets the tolerance. Coincident points are merged; collinear sets get the
    exact weighted median on their line.

    Parameters
    ----------
    points : array_like, shape (..., M, D)
        M points in D dimensions (any D >= 1). Leading dimensions are a batch of sets.
    weights : array_like, shape (..., M), optional
        Non-negative weights, not all zero in any set, broadcast against ``points[..., 0]``.
        Default: equal weights.
    tol : float, keyword-only
        Target relative gap: stop when the certified gap is at most ``tol * fun`` (plus a
        rounding floor of about ``1e-15 * scale * sum(w)``).
    max_iter : int, keyword-only
        Iteration cap per set; a set that reaches it has ``success=False``.
    workers : int, optional, keyword-only
        Threads for a batch: None or -1 uses every core, 1 runs in the calling thread.
    closed_form : bool, keyword-only
        Use the closed forms for three or four equal-weight points (Torricelli; thesis
        Proposition 1). Turn off to force the iteration.

    Returns
    -------
    MedianResult
        ``x``, ``fun``, ``gap``, ``nit``, ``vertex``, ``unique``, ``segment``, ``success``,
        ``status``, ``message``: scalars for one set, arrays of the batch's shape otherwise.

    Raises
    ------
    TypeError
        Non-numeric points or weights, or options of the wrong type.
    SdfastError (a ValueError)
        NaN or infinite values, wrong shapes, M = 0 or D = 0, negative or all-zero weights,
        non-positive ``tol`` or ``max_iter``.

    Examples
    --------
    >>> import sdfast
    >>> res = sdfast.geometric_median([[0, 1000], [1000, 1000], [1000, 0]], [0.5, 0.25, 0.25])
    >>> res.x, res.vertex
    (array([   0., 1000.]), 0)
    """
    pts = as_float_array(points, "points")
    if pts.ndim < 2:
        raise SdfastError(f"points: expected shape (..., M, D), got an array of shape {pts.shape}")
    m, d = pts.shape[-2:]  # the core refuses M = 0 and D = 0
    tol = positive_float(tol, "tol")
    max_iter = integer(max_iter, "max_iter", low=1, high=MAX_COUNT32)
    n_workers = workers_count(workers)
    closed_form = boolean(closed_form, "closed_form")
    w = None if weights is None else as_float_array(weights, "weights")

    if pts.ndim == 2 and (w is None or w.shape == (m,)):
        # One set: the common small call, kept free of broadcasting overhead.
        r = _core.geometric_median_single(
            np.ascontiguousarray(pts), None if w is None else np.ascontiguousarray(w), (tol, max_iter, closed_form)
        )
        status = r["status"]
        return MedianResult(
            x=r["x"],
            fun=r["fun"],
            gap=r["gap"],
            nit=r["nit"],
            vertex=r["vertex"],
            unique=r["unique"],
            segment=r["segment"],
            success=_core.STATUS_SUCCESS[status],
            status=status,
            message=_core.STATUS_MESSAGES[status],
        )

    batch = batch_shape(pts, w)
    if not batch and w is not None:  # one set, weights of shape (1, ..., 1, M) or (1,)
        return geometric_median(
            pts, np.broadcast_to(w, (m,)), tol=tol, max_iter=max_iter, workers=workers, closed_form=closed_form
        )

    pts3, w2 = core_sets(pts, w, batch)
    r = result_arrays(pts3.shape[0], d)
    out = (r["x"], r["segment"], tuple(r[k] for k in PER_SET_FIELDS))
    _core.geometric_median_batch(pts3, w2, (tol, max_iter, closed_form), n_workers, out)
    return MedianResult(
        x=r["x"].reshape(batch + (d,)),
        segment=r["segment"].reshape(batch + (2, d)),
        **batch_fields(r, batch),
    )


# A batch's result fields: name, dtype, shape after the batch's length (-1 stands for the
# dimension D).
_FIELDS: tuple[tuple[str, type, tuple[int, ...]], ...] = (
    ("x", np.float64, (-1,)),
    ("segment", np.float64, (2, -1)),
    ("fun", np.float64, ()),
    ("gap", np.float64, ()),
    ("nit", np.int64, ()),
    ("vertex", np.int64, ()),
    ("unique", np.bool_, ()),
    ("status", np.uint8, ()),
)


# The per-set fields of a batch's result, in the order the core takes them, and all of a
# median batch's.
PER_SET_FIELDS = ("fun", "gap", "nit", "vertex", "unique", "status")
MEDIAN_FIELDS = ("x", "segment") + PER_SET_FIELDS


def result_arrays(n_sets: int, d: int, names: tuple[str, ...] = MEDIAN_FIELDS) -> dict[str, np.ndarray]:
    """Empty arrays for a batch's result fields ``names``, for the core to write: views of one
    buffer, each contiguous and 64-byte aligned. One large buffer gets huge pages from numpy
    (Linux), so the solving threads' first writes fault far fewer pages than eight arrays
    would. Every field starts at its own address, an empty one (D = 0 or no sets) too: the
    core takes views that share an address for overlapping buffers."""
    fields = [(name, dt, tail) for name, dt, tail in _FIELDS if name in names]
    shapes: dict[str, tuple[int, ...]] = {
        name: (n_sets,) + tuple(d if s < 0 else s for s in tail) for name, _, tail in fields
    }
    if n_sets == 0 or d == 0:  # numpy gives empty views one address: each its own array
        return {name: own_array(shapes[name], dt) for name, dt, _ in fields}
    sizes = {name: int(np.prod(shapes[name])) * np.dtype(dt).itemsize for name, dt, _ in fields}
    offsets, total = {}, 0
    for name, _, _ in fields:
        offsets[name] = total
        total += -(-sizes[name] // 64) * 64
    buf = np.empty(total + 64, dtype=np.uint8)
    start = -buf.ctypes.data % 64
    return {
        name: buf[start + offsets[name] : start + offsets[name] + sizes[name]].view(dt).reshape(shapes[name])
        for name, dt, _ in fields
    }


def own_array(shape: tuple[int, ...], dtype: type) -> np.ndarray:
    """An array of ``shape`` at an address of its own even when empty: a view of a buffer
    with one element along each empty axis."""
    full: np.ndarray = np.empty(tuple(max(n, 1) for n in shape), dtype=dtype)
    return full[tuple(slice(0, n) for n in shape)]


def batch_fields(r: dict[str, np.ndarray], batch: tuple[int, ...]) -> dict[str, np.ndarray]:
    """The per-set fields of a batch result from the core, shaped like the batch, with the
    status's ``success`` and ``message``."""
    status = r["status"]
    out = {k: r[k].reshape(batch) for k in ("fun", "gap", "nit", "vertex", "unique", "status")}
    success, message = _core.status_fields(status.reshape(-1))
    out.update(success=success.reshape(batch), message=message.reshape(batch))
    return out
