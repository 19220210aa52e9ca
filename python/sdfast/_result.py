"""Result objects in the style of ``scipy.optimize.OptimizeResult``."""

from __future__ import annotations

from typing import Any


class OptimizeResult(dict):  # type: ignore[type-arg]
    """A dict whose keys are also attributes, like scipy's ``OptimizeResult``: the results of
    the optimizers (:class:`MedianResult`, :class:`StandbyResult`, ...) are these.

    Attributes
    ----------
    x, fun, success, status, message : Any
        The usual keys of an optimizer's result (each optimizer documents its own); every
        key is also an attribute.

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.geometric_median([[0, 0], [2, 0]])
    >>> r.x.tolist() == r["x"].tolist(), isinstance(r, dict)
    (True, True)
    """

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    __setattr__ = dict.__setitem__  # type: ignore[assignment]
    __delattr__ = dict.__delitem__  # type: ignore[assignment]

    def __dir__(self) -> list[str]:
        return list(self.keys())

    def __repr__(self) -> str:
        if not self:
            return f"{type(self).__name__}()"
        width = max(map(len, self.keys())) + 1
        lines = [f"{k.rjust(width)}: {v!r}".replace("\n", "\n" + " " * (width + 2)) for k, v in self.items()]
        return "\n".join(lines)


class MedianResult(OptimizeResult):
    """Result of :func:`sdfast.geometric_median`.

    Attributes
    ----------
    x : ndarray, shape (..., D)
        The minimizer (the midpoint of the segment when it is not unique).
    fun : float or ndarray
        The objective ``sum_j w_j |P_j - x|`` with the caller's weights.
    gap : float or ndarray
        A certified upper bound on ``fun - min f`` (the smaller of the hull bound and Kuhn's
        dual bound; 0 at an optimal data point).
    nit : int or ndarray
        Iterations taken (0 for vertex, closed-form and collinear answers).
    vertex : int or ndarray
        Index of the optimal data point, or -1.
    unique : bool or ndarray
        False when the minimizers form a segment (collinear points with a weight tie).
    segment : ndarray, shape (..., 2, D)
        The ends of the set of minimizers (both equal to ``x`` when unique).
    success : bool or ndarray
        Whether the certificate met the tolerance (or an exact rule applied).
    status : int or ndarray
        0 converged, 1 vertex, 2 closed form, 3 collinear, 4 iteration limit, 5 stalled by
        rounding (failure), 6 converged to the rounding limit (success: the requested `tol` is
        below what float64 can certify for this set, as when the optimum is very close to a
        data point).
    message : str or ndarray of str
        The status in words.

    Examples
    --------
    >>> import sdfast
    >>> r = sdfast.geometric_median([[0, 0], [2, 0], [1, 3]])   # three points: Torricelli
    >>> r.success, r.status, r.message
    (True, 2, 'closed form')
    >>> r = sdfast.geometric_median([[0, 0], [2, 0], [1, 3], [5, 5], [4, -1]])  # Weiszfeld
    >>> r.success, r.status, r.gap <= 1e-12 * r.fun
    (True, 0, True)
    """
