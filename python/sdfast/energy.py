"""Power required in level flight (thesis eq. 3.21; docs/model.md, "Energy") and energy-optimal
return speeds.

The thesis gives no aircraft constants, so there are no defaults: every constant is the user's.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields
from typing import Any

import numpy as np

from . import _core
from ._validate import as_float_array, real, speeds, vectors
from .errors import SdfastError


@dataclass(frozen=True)
class Aircraft:
    """The constants of eq. 3.21: weight W (N), wing area S (m^2), air density rho (kg/m^3),
    zero-lift drag coefficient C_D0, span efficiency e, aspect ratio AR, and the drag term
    linear in lift C_D0,L (usually 0). All positive but ``cd0l >= 0``.

    Parameters
    ----------
    weight, wing_area, air_density, cd0, span_efficiency, aspect_ratio : float
        Positive and finite.
    cd0l : float
        >= 0; default 0.

    Examples
    --------
    >>> import sdfast
    >>> plane = sdfast.Aircraft(weight=40.0, wing_area=0.6, air_density=1.225, cd0=0.03,
    ...                         span_efficiency=0.9, aspect_ratio=8.0)
    >>> plane.power([10.0, 20.0]).round(1).tolist(), round(plane.min_power_speed(), 2)
    ([30.3, 97.8], 8.73)
    """

    weight: float
    wing_area: float
    air_density: float
    cd0: float
    span_efficiency: float
    aspect_ratio: float
    cd0l: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, real(getattr(self, f.name), f.name, allow_inf=True))
        _core.min_power_speed(self.constants())  # validates, naming the constant

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "aircraft") -> Aircraft:
        """From a mission file's ``[aircraft]`` table; errors name ``aircraft.<key>``."""
        names = [f.name for f in fields(cls)]
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise SdfastError(f"{where}.{unknown[0]}: unknown key (expected {', '.join(names)})")
        missing = [n for n in names[:-1] if n not in data]
        if missing:
            raise SdfastError(f"{where}.{missing[0]}: missing (the thesis gives no constants; there are no defaults)")
        try:
            return cls(**data)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{where}.{exc}") from None

    def constants(self) -> tuple[float, float, float, float, float, float, float]:
        return astuple(self)  # type: ignore[return-value]

    def power(self, speed: Any) -> np.ndarray:
        """Power required (W) at each Earth speed (m/s, > 0); any shape."""
        v = as_float_array(speed, "speed")
        flat = np.ascontiguousarray(v.reshape(-1))
        watts = _core.power_required(flat, self.constants()).reshape(v.shape)
        if not np.all(np.isfinite(watts)):
            raise SdfastError("speed: the power at some speed is beyond the float range (about 1.8e308) with these aircraft constants")
        return watts

    def min_power_speed(self) -> float:
        """The speed of least power, from the lift coefficient of thesis eq. 5.7."""
        return _core.min_power_speed(self.constants())


def power_required(
    speed: Any,
    *,
    weight: float,
    wing_area: float,
    air_density: float,
    cd0: float,
    span_efficiency: float,
    aspect_ratio: float,
    cd0l: float = 0.0,
) -> np.ndarray:
    """Power required in steady level flight, thesis eq. 3.21, in watts:

        P(V) = [C_D0 rho V^3 / (2 W/S) + C_D0,L V + 2 (W/S) / (pi e AR rho V)] W

    Vectorized over ``speed`` (m/s, Earth frame, > 0). Raises ``SdfastError`` for a
    non-positive physical constant (``cd0l`` may be 0).

    Parameters
    ----------
    speed : array_like
        Earth speeds (m/s), finite and > 0.
    weight, wing_area, air_density, cd0, span_efficiency, aspect_ratio, cd0l : float, keyword-only
        As in :class:`sdfast.Aircraft`.

    Returns
    -------
    ndarray
        Watts, the shape of ``speed``.

    Raises
    ------
    TypeError
        Non-numeric input.
    SdfastError (a ValueError)
        A non-positive constant or speed, or a power beyond the float range.

    Examples
    --------
    >>> import sdfast
    >>> sdfast.power_required([10.0, 20.0], weight=40.0, wing_area=0.6, air_density=1.225, cd0=0.03,
    ...                       span_efficiency=0.9, aspect_ratio=8.0).round(1).tolist()
    [30.3, 97.8]
    """
    return Aircraft(weight, wing_area, air_density, cd0, span_efficiency, aspect_ratio, cd0l).power(speed)


def optimal_return_speed(
    displacements: Any, *, leader_speed: float, max_speed: float, idle_time: float, aircraft: Aircraft
) -> np.ndarray:
    """The Earth speed in ``(leader_speed, max_speed]`` for each return flight (leader-frame
    displacement) that spends the least energy in the idle period, ``P(V) tau_V + P(V_l)
    (T_i - tau_V)``, among the speeds that arrive within ``idle_time`` (``inf``: no limit); ``max_speed`` when
    none does (the flight then gets as far as it can) or the displacement is zero.

    Parameters
    ----------
    displacements : array_like, shape (..., D)
        Leader-frame return flights (to the SD point).
    leader_speed, max_speed : float, keyword-only
    idle_time : float, keyword-only
        Seconds before the next command (``inf``: no limit).
    aircraft : Aircraft, keyword-only

    Returns
    -------
    ndarray, shape (...)
        m/s.

    Raises
    ------
    TypeError
        Non-numeric displacements, or an aircraft that is not an :class:`sdfast.Aircraft`.
    SdfastError (a ValueError)
        Bad speeds, a non-positive idle time.

    Examples
    --------
    >>> import sdfast
    >>> plane = sdfast.Aircraft(weight=40.0, wing_area=0.6, air_density=1.225, cd0=0.03,
    ...                         span_efficiency=0.9, aspect_ratio=8.0)
    >>> sdfast.optimal_return_speed([[-500.0, 0.0], [500.0, 0.0]], leader_speed=5.0, max_speed=20.0,
    ...                             idle_time=70.0, aircraft=plane).round(2).tolist()
    [8.08, 12.14]
    """
    if not isinstance(aircraft, Aircraft):
        raise TypeError(f"aircraft: expected an sdfast.Aircraft, got {type(aircraft).__name__}")
    rows, batch = vectors(displacements, "displacements")
    vl, vm, _ = speeds(leader_speed, max_speed)
    t = real(idle_time, "idle_time", allow_inf=True)
    return _core.optimal_return_speed(rows, vl, vm, t, aircraft.constants()).reshape(batch)
