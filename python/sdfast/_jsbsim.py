"""One JSBSim aircraft with sdfast's cascaded autopilot (docs/guides/sixdof.md): the layer
between the 6-DOF flight dynamics model and the plan tracker of :mod:`sdfast.sixdof`.

Frames: sdfast's Earth frame has x along the leader's heading and y to its left; the JSBSim
aircraft fly north, so x is north, y is west, sdfast's heading (+ left) is minus JSBSim's
true heading and its turn rate (+ left) minus the heading's rate.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import sys
from collections.abc import Iterator
from functools import cache
from pathlib import Path
from typing import Any

from .errors import SdfastError

FT = 0.3048  # m per ft
G = 9.80665  # m/s^2


def _module() -> Any:
    try:
        import jsbsim
    except ImportError:  # pragma: no cover - the extra is installed where the tests run
        raise SdfastError('flight_model: the 6-DOF model needs JSBSim: pip install "sdfast[jsbsim]"') from None
    return jsbsim


@cache
def airframes() -> tuple[str, ...]:
    """The aircraft shipped with the installed JSBSim, by name (sorted)."""
    root = Path(_module().get_default_root_dir()) / "aircraft"
    return tuple(sorted(p.name for p in root.iterdir() if (p / f"{p.name}.xml").is_file()))


def check_airframe(airframe: Any) -> str:
    """``airframe`` as a JSBSim aircraft name, or a clear error."""
    if not isinstance(airframe, str):
        raise TypeError(f"airframe: expected a JSBSim aircraft name, got {type(airframe).__name__}")
    if airframe not in airframes():
        near = [a for a in airframes() if a.lower().startswith(airframe.lower()[:2])] or list(airframes()[:8])
        raise SdfastError(f"airframe: no JSBSim aircraft {airframe!r} (some there are: {', '.join(near)})")
    return airframe


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence what JSBSim prints (its banner, trim reports) on stdout and stderr: the C++
    streams at the file descriptors, and what reaches Python's ``sys.stdout``/``sys.stderr``."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def wrap(a: float) -> float:
    """An angle in (-pi, pi]."""
    return math.remainder(a, 2.0 * math.pi)


#: Autopilot gains (SI units, radians). Lateral: bank from the commanded turn rate, PI on
#: bank with roll-rate damping, sideslip to rudder. Vertical: altitude -> flight-path angle
#: -> pitch rate (PI, elevator). Speed: throttle from the trim table, the commanded
#: acceleration and PI on the speed error.
GAINS = {
    "bank_max": math.radians(50.0),
    "k_phi": 8.0, "ki_phi": 0.05, "k_p": 1.6,
    "k_beta": 4.0, "k_r": 0.3,
    "k_h": 0.8, "gamma_max": 0.25, "k_gamma": 2.5, "k_q": 1.2, "ki_q": 4.0,
    "k_accel": 0.45, "k_v": 0.5, "ki_v": 0.05, "k_turn": 0.3,
}  # fmt: skip


#: JSBSim's steps per second (its default), and JSBSim steps per autopilot step.
RATE = 120.0
SUBSTEPS = 2


class Craft:
    """One JSBSim aircraft, trimmed straight and level at ``speed`` (m/s) on sdfast heading
    ``psi`` (rad) at Earth position ``(x, y)`` and ``altitude`` (m above sea level), flown by
    the autopilot through :meth:`step`."""

    def __init__(self, airframe: str, *, x: float, y: float, psi: float, speed: float, altitude: float) -> None:
        jsbsim = _module()
        with quiet():
            fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
            fdm.set_debug_level(0)
            if not fdm.load_model(airframe):  # pragma: no cover - check_airframe found its file
                raise SdfastError(f"airframe: JSBSim could not load {airframe!r}")
            fdm.disable_output()
            fdm.set_dt(1.0 / RATE)
            fdm["ic/h-sl-ft"] = altitude / FT
            fdm["ic/vt-fps"] = speed / FT
            fdm["ic/psi-true-deg"] = math.degrees(-psi) % 360.0
            fdm["ic/gamma-deg"] = 0.0
            fdm["propulsion/set-running"] = -1
            fdm.run_ic()
            fdm["propulsion/set-running"] = -1
            try:
                fdm.do_trim(1)
                trimmed = True
            except Exception:  # JSBSim's TrimFailureError, whose class lives in its extension
                trimmed = False
        throttle = fdm["fcs/throttle-cmd-norm"]
        if not trimmed or not 0.0 <= throttle <= 1.0 or abs(fdm["velocities/vt-fps"] * FT - speed) > 0.05 * speed:
            raise SdfastError(f"speed: the {airframe} cannot be trimmed in straight and level flight at {speed:g} m/s "
                              f"and {altitude:g} m")  # fmt: skip
        self.fdm = fdm
        self.airframe = airframe
        self.substeps = SUBSTEPS
        self.dt = SUBSTEPS / RATE
        self.x, self.y, self.h = float(x), float(y), float(altitude)
        self.h0 = float(altitude)  # the trim altitude
        self.trim_speed = speed
        self.trim_throttle = throttle
        self.trim_elevator = fdm["fcs/elevator-cmd-norm"]
        self.i_phi = 0.0
        self.i_q = 0.0
        self.i_v = 0.0
        self.throttle_slope = 0.0  # d throttle / d speed at trim, from the trim table if known
        self.read()

    @staticmethod
    def step_seconds() -> float:
        """The autopilot's step (s): :data:`SUBSTEPS` of JSBSim's default step."""
        return SUBSTEPS / RATE

    def read(self) -> None:
        """The state the autopilot and tracker use, in sdfast's units and frame."""
        f = self.fdm
        vn, ve = f["velocities/v-north-fps"] * FT, f["velocities/v-east-fps"] * FT
        self.vn, self.ve = vn, ve
        self.v = math.hypot(vn, ve)
        self.psi = math.atan2(-ve, vn)
        self.h = f["position/h-sl-ft"] * FT
        self.hdot = f["velocities/h-dot-fps"] * FT
        self.phi = f["attitude/phi-rad"]
        self.p = f["velocities/p-rad_sec"]
        self.q = f["velocities/q-rad_sec"]
        self.r = f["velocities/r-rad_sec"]
        self.beta = f["aero/beta-rad"]
        self.gamma = f["flight-path/gamma-rad"]
        self.omega = f["velocities/psidot-rad_sec"] * -1.0

    def step(self, omega: float, speed: float, accel: float, altitude: float, climb: float,
             throttle: float | None = None, bank: float | None = None) -> None:  # fmt: skip
        """One JSBSim step with the commanded turn rate (rad/s, + left), speed (m/s), its
        rate (m/s^2, feed-forward), altitude (m) and climb rate (m/s, feed-forward); or with
        the throttle and the bank (rad, + left) set directly (envelope identification)."""
        k, f, dt = GAINS, self.fdm, self.dt
        v = max(self.v, 1.0)
        # Lateral: a coordinated turn at omega needs tan(phi) = V omega / g (JSBSim: + right).
        phi_c = max(-k["bank_max"], min(k["bank_max"], -math.atan(v * omega / G))) if bank is None else -bank
        e_phi = phi_c - self.phi
        aileron = k["k_phi"] * e_phi + k["ki_phi"] * self.i_phi - k["k_p"] * self.p
        if abs(aileron) < 1.0 or aileron * e_phi < 0.0:
            self.i_phi += e_phi * dt
        f["fcs/aileron-cmd-norm"] = max(-1.0, min(1.0, aileron))
        r_turn = (G / v) * math.tan(self.phi) * math.cos(self.phi)  # body yaw rate of the turn
        f["fcs/rudder-cmd-norm"] = max(-1.0, min(1.0, -k["k_beta"] * self.beta + k["k_r"] * (self.r - r_turn)))
        # Vertical: altitude -> flight-path angle -> pitch rate (the turn's share fed forward).
        gamma_c = (climb + k["k_h"] * (altitude - self.h)) / v
        gamma_c = max(-k["gamma_max"], min(k["gamma_max"], gamma_c))
        q_turn = (G / v) * math.tan(self.phi) * math.sin(self.phi)
        e_q = k["k_gamma"] * (gamma_c - self.gamma) + q_turn - self.q
        self.i_q += e_q * dt
        elevator = self.trim_elevator - k["k_q"] * e_q - k["ki_q"] * self.i_q
        f["fcs/elevator-cmd-norm"] = max(-1.0, min(1.0, elevator))
        # Speed: throttle from trim, the commanded acceleration and the speed error.
        if throttle is not None:
            f["fcs/throttle-cmd-norm"] = throttle
        else:
            self._throttle(speed, accel)
        h = dt / self.substeps
        vn, ve = self.vn, self.ve
        for _ in range(self.substeps - 1):
            f.run()
            n, e = f["velocities/v-north-fps"] * FT, f["velocities/v-east-fps"] * FT
            self.x += 0.5 * (vn + n) * h
            self.y -= 0.5 * (ve + e) * h
            vn, ve = n, e
        f.run()
        self.read()
        self.x += 0.5 * (vn + self.vn) * h
        self.y -= 0.5 * (ve + self.ve) * h

    def _throttle(self, speed: float, accel: float) -> None:
        k, f, dt = GAINS, self.fdm, self.dt
        e_v = speed - self.v
        throttle = self.trim_throttle + k["k_turn"] * math.tan(self.phi) ** 2 + k["k_accel"] * accel + k["k_v"] * e_v + k["ki_v"] * self.i_v
        if 0.0 < throttle < 1.0 or throttle * e_v < 0.0 or (throttle >= 1.0 and e_v < 0.0):
            self.i_v += e_v * dt
        f["fcs/throttle-cmd-norm"] = max(0.0, min(1.0, throttle))
