"""Argument checks shared by the public API: every error names the argument."""

from __future__ import annotations

import math
import numbers
import operator
from typing import Any

import numpy as np


def as_float_array(value: Any, name: str) -> np.ndarray:
    """Convert array_like real numbers to float64, with a TypeError/ValueError naming ``name``."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value  # the common case, kept cheap for small calls
    if isinstance(value, np.ndarray):
        arr = value
    else:
        try:
            arr = np.asarray(value)
        except ValueError as exc:
            raise ValueError(f"{name}: not a rectangular array of numbers ({exc})") from None
    kind = arr.dtype.kind
    if kind in "fiu":
        return arr.astype(np.float64, copy=False)
    if kind == "O":
        try:
            return arr.astype(np.float64)
        except (TypeError, ValueError):
            pass
    raise TypeError(f"{name}: expected real numbers, got an array of dtype {arr.dtype}")


def positive_float(value: Any, name: str) -> float:
    """A finite real number > 0."""
    if type(value) is float and 0.0 < value < math.inf:
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got {type(value).__name__}")
    out = float(value)
    if not (math.isfinite(out) and out > 0):
        raise ValueError(f"{name}: must be finite and > 0, got {value!r}")
    return out


def positive_int(value: Any, name: str) -> int:
    """An integer >= 1."""
    if isinstance(value, bool):
        raise TypeError(f"{name}: expected an integer, got bool")
    try:
        out = operator.index(value)
    except TypeError:
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__}") from None
    if out < 1:
        raise ValueError(f"{name}: must be >= 1, got {out}")
    return out


def workers_count(value: Any) -> int | None:
    """``workers=``: None or -1 for every core, else a positive thread count."""
    if value is None:
        return None
    if isinstance(value, bool):
        raise TypeError("workers: expected an integer or None, got bool")
    try:
        n = operator.index(value)
    except TypeError:
        raise TypeError(f"workers: expected an integer or None, got {type(value).__name__}") from None
    if n == -1:
        return None
    if n < 1:
        raise ValueError(f"workers: must be a positive thread count or -1 (all cores), got {n}")
    return n


def boolean(value: Any, name: str) -> bool:
    if value is True or value is False:
        return value
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name}: expected True or False, got {type(value).__name__}")
    return bool(value)
