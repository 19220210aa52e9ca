"""The exceptions sdfast raises: bad values are :class:`SdfastError` (a ``ValueError``), bad
types a plain ``TypeError``; both messages start with the argument's name. A panic of the
Rust core (a bug, whatever the input) is an :class:`InternalError` (a ``RuntimeError``)
naming the core function, never an unwinding into Python."""

from __future__ import annotations

from ._core import InternalError, SdfastError


class MissionError(SdfastError):
    """A mission that cannot be built, with the field that is wrong in the message."""


__all__ = ["InternalError", "MissionError", "SdfastError"]
