"""The exceptions sdfast raises: bad values are :class:`SdfastError` (a ``ValueError``), bad
types a plain ``TypeError``; both messages start with the argument's name. A panic of the
Rust core (a bug, whatever the input) is an :class:`InternalError` (a ``RuntimeError``)
naming the core function, never an unwinding into Python."""

from __future__ import annotations

from ._core import InternalError, SdfastError

# The core's exception types, documented here (the stub _core.pyi carries the same text for
# the API reference).
SdfastError.__doc__ = """A value that sdfast cannot work with (a ``ValueError``); the message starts
with the argument's name (``name:``, ``name[3]:``).

Attributes
----------
args : tuple
    The message, as for any exception.

Examples
--------
>>> import sdfast
>>> try:
...     sdfast.geometric_median([[0.0, float("nan")]])
... except sdfast.SdfastError as exc:
...     print(exc)
points: point 0 has a NaN or infinite coordinate
"""

InternalError.__doc__ = """A bug in sdfast (a panic of its core, whatever the input), named by the
function it happened in (a ``RuntimeError``); it never unwinds into Python. Please report it
with the call that raised it.

Attributes
----------
args : tuple
    The message: the core function and the panic's text.

Examples
--------
>>> import sdfast
>>> issubclass(sdfast.InternalError, RuntimeError)
True
"""


class MissionError(SdfastError):
    """A mission that cannot be built, with the field that is wrong in the message (a
    subclass of :class:`SdfastError`).

    Attributes
    ----------
    args : tuple
        The message, which names the field with its array positions from 0.

    Examples
    --------
    >>> import sdfast
    >>> try:
    ...     sdfast.Mission(slots=[[[0, 0], [1, 1]]], commands=[1, 3], leader_speed=5.0, max_speed=20.0)
    ... except sdfast.MissionError as exc:
    ...     print(exc)
    commands[1]: formation 3 does not exist (the UAVs have 2 slots each: 1..2)
    """


__all__ = ["InternalError", "MissionError", "SdfastError"]
