"""The exceptions sdfast raises: bad values are :class:`SdfastError` (a ``ValueError``), bad
types a plain ``TypeError``; both messages start with the argument's name."""

from __future__ import annotations

from ._core import SdfastError


class MissionError(SdfastError):
    """A mission that cannot be built, with the field that is wrong in the message."""


__all__ = ["MissionError", "SdfastError"]
