"""Argument checks for the whole public API, each written once: a wrong type raises
``TypeError``, a wrong value :class:`~sdfast.SdfastError` (a ``ValueError``), both naming the
argument. NumPy scalars are accepted wherever Python numbers are."""

from __future__ import annotations

import math
import numbers
import operator
import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np

from .errors import SdfastError


def _type_name(value: Any) -> str:
    return type(value).__name__


def as_float_array(value: Any, name: str) -> np.ndarray:
    """Array_like real numbers as float64."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value  # the common case, kept cheap for small calls
    if isinstance(value, np.ndarray):
        arr = value
    else:
        try:
            arr = np.asarray(value)
        except ValueError as exc:
            raise SdfastError(f"{name}: not a rectangular array of numbers ({exc})") from None
    kind = arr.dtype.kind
    if kind in "fiu":
        return arr.astype(np.float64, copy=False)
    if kind == "O":
        try:
            return arr.astype(np.float64)
        except OverflowError:
            raise SdfastError(f"{name}: a number is beyond the float range (about 1.8e308)") from None
        except (TypeError, ValueError):
            pass
    raise TypeError(f"{name}: expected real numbers, got an array of dtype {arr.dtype}")


def finite_array(value: Any, name: str) -> np.ndarray:
    """:func:`as_float_array` with every entry finite."""
    arr = as_float_array(value, name)
    if not np.all(np.isfinite(arr)):
        raise SdfastError(f"{name}: contains NaN or infinity")
    return arr


def vectors(values: Any, name: str) -> tuple[np.ndarray, tuple[int, ...]]:
    """Finite vectors ``(..., D)``, D >= 1, as contiguous rows (n, D) and the batch shape."""
    arr = finite_array(values, name)
    if arr.ndim < 1 or arr.shape[-1] < 1:
        raise SdfastError(f"{name}: expected shape (..., D) with D >= 1, got {arr.shape}")
    return np.ascontiguousarray(arr.reshape(-1, arr.shape[-1])), arr.shape[:-1]


def real(
    value: Any,
    name: str,
    *,
    low: float | None = None,
    strict: bool = False,
    allow_inf: bool = False,
) -> float:
    """A real number (bool refused), finite unless ``allow_inf``, and ``>= low`` (``> low``
    with ``strict``) when ``low`` is given."""
    if type(value) is float and low is None and (allow_inf or math.isfinite(value)) and value == value:
        return value  # the common case, kept cheap for small calls
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a real number, got {_type_name(value)}")
    try:
        out = float(value)
    except OverflowError:
        shown = short_integer(value) if isinstance(value, int) else repr(value)
        raise SdfastError(f"{name}: {shown} is beyond the float range") from None
    if math.isnan(out) or (math.isinf(out) and not allow_inf):
        raise SdfastError(f"{name}: must be a finite number, got {value!r}")
    if low is not None and (out <= low if strict else out < low):
        shown = short_integer(value) if isinstance(value, int) else repr(value)
        raise SdfastError(f"{name}: must be finite and {'>' if strict else '>='} {low:g}, got {shown}")
    return out


def positive_float(value: Any, name: str, *, allow_inf: bool = False) -> float:
    """A real number > 0, finite unless ``allow_inf``."""
    if type(value) is float and 0.0 < value < math.inf:
        return value
    return real(value, name, low=0.0, strict=True, allow_inf=allow_inf)


def optional_real(value: Any, name: str, **limits: Any) -> float | None:
    """None, or :func:`real` with the same limits."""
    return None if value is None else real(value, name, **limits)


#: The largest integer any parameter takes: what the core counts in (64-bit signed); and
#: the largest iteration or level count (the core's 32-bit counters).
MAX_INTEGER = 2**63 - 1
MAX_COUNT32 = 2**32 - 1


def integer(value: Any, name: str, *, low: int | None = None, high: int = MAX_INTEGER) -> int:
    """An integer (bool refused; NumPy integers and Python ints of any size accepted),
    ``>= low`` (default -2^63) and ``<= high`` (default 2^63 - 1: the core's 64-bit
    counters)."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name}: expected an integer, got bool")
    try:
        out = operator.index(value)
    except TypeError:
        raise TypeError(f"{name}: expected an integer, got {_type_name(value)}") from None
    floor = -MAX_INTEGER - 1 if low is None else low
    if out < floor:
        raise SdfastError(f"{name}: must be >= {floor}, got {short_integer(out)}")
    if out > high:
        raise SdfastError(f"{name}: must be <= {high}, got {short_integer(out)}")
    return out


def short_integer(n: int) -> str:
    """An integer for a message: in full up to 30 digits, else its size."""
    digits = len(str(abs(n))) if abs(n) < 10**4000 else None
    if digits is not None and digits <= 30:
        return str(n)
    return f"{'a negative' if n < 0 else 'an'} integer of {digits or 'over 4000'} digits"


def positive_int(value: Any, name: str) -> int:
    """An integer >= 1."""
    return integer(value, name, low=1)


#: More threads than this are refused: each is an operating-system thread with its own stack.
MAX_WORKERS = 1024


def workers_count(value: Any) -> int | None:
    """``workers=``: None or -1 for every core, else a positive thread count."""
    if value is None:
        return None
    n = integer(value, "workers")
    if n == -1:
        return None
    if n < 1:
        raise SdfastError(f"workers: must be a positive thread count or -1 (all cores), got {n}")
    if n > MAX_WORKERS:
        raise SdfastError(f"workers: {n} threads is more than {MAX_WORKERS}; this machine has {os.cpu_count()} cores")
    return n


def callback(value: Any, name: str) -> Any:
    """None, or a callable (a progress callback)."""
    if value is not None and not callable(value):
        raise TypeError(f"{name}: expected a callable {name}(done, total), got {_type_name(value)}")
    return value


def boolean(value: Any, name: str) -> bool:
    """True or False (NumPy booleans accepted)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name}: expected True or False, got {_type_name(value)}")
    return bool(value)


def choice(value: Any, name: str, options: Sequence[str]) -> str:
    """One of ``options``."""
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected one of {', '.join(options)}, got {_type_name(value)}")
    if value not in options:
        raise SdfastError(f"{name}: expected one of {', '.join(options)}, got {value!r}")
    return value


def formations(values: Any, name: str, m: int | None) -> list[int]:
    """A non-empty sequence of formation numbers (from 1) as 0-based ints, below M when known."""
    if isinstance(values, np.ndarray) and values.ndim != 1:
        raise TypeError(f"{name}: expected a sequence of formation numbers, got an array of shape {values.shape}")
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence | np.ndarray):
        raise TypeError(f"{name}: expected a sequence of formation numbers, got {_type_name(values)}")
    out = []
    for i, v in enumerate(values):
        n = integer(v, f"{name}[{i}]")
        if n < 1 or (m is not None and n > m):
            limit = f"1..{m}" if m is not None else ">= 1"
            raise SdfastError(f"{name}[{i}]: formation {n} does not exist (formations are numbered {limit})")
        out.append(n - 1)
    if not out:
        raise SdfastError(f"{name}: at least one formation is needed")
    return out


def speeds(leader_speed: Any, max_speed: Any, acceleration: Any = None) -> tuple[float, float, float | None]:
    """Leader and follower speeds and an optional acceleration, as floats; the core checks
    their values (``0 <= leader_speed < max_speed``, ``acceleration > 0``)."""
    if type(leader_speed) is float and type(max_speed) is float and acceleration is None:
        return leader_speed, max_speed, None  # the common case, kept cheap for small calls
    vl = real(leader_speed, "leader_speed", allow_inf=True)
    vm = real(max_speed, "max_speed", allow_inf=True)
    a = optional_real(acceleration, "acceleration", allow_inf=True)
    return vl, vm, a


def json_value(v: Any) -> Any:
    """A number as JSON holds it: None for NaN and infinities (JSON has neither), an int
    exactly (as a string when it has more digits than Python converts by default, 4300)."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) >= 10**4000:
        import sys

        limit = sys.get_int_max_str_digits()
        sys.set_int_max_str_digits(0)
        try:
            return str(v)
        finally:
            sys.set_int_max_str_digits(limit)
    return v


def representable(result: np.ndarray, name: str, what: str) -> np.ndarray:
    """A result computed from finite input, refused when some value is beyond the float range
    (an infinity or NaN is never passed off as an answer)."""
    if not np.all(np.isfinite(result)):
        raise SdfastError(f"{name}: a {what} beyond the float range (about 1.8e308) for this input")
    return result


@contextmanager
def renamed(**names: str) -> Iterator[None]:
    """Errors naming an internal argument (a key of ``names``) name the user's instead."""
    try:
        yield
    except SdfastError as exc:
        head, _, rest = str(exc).partition(": ")
        if head not in names:
            raise
        raise type(exc)(f"{names[head]}: {rest}") from None
