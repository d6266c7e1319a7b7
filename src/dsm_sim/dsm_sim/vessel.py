"""Surface vessel on dynamic positioning: follows a position setpoint and carries the riser top.

Horizontal motion: a critically damped second-order response a = w_n^2 (x_sp - x) - 2 w_n v,
with the acceleration bounded by ``max_acceleration`` and the speed by ``max_speed``
(semi-implicit Euler; the speed bound is a projection, so it never raises the acceleration).
Heading turns toward its setpoint at a rate w_n (heading error), bounded by ``max_yaw_rate``.
The hang-off point is the vessel's reference point at height ``hangoff_z``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dsm_sim.validation import ParameterError, finite, positive


@dataclass(frozen=True)
class VesselParams:
    """DP response: natural frequency (rad/s), speed (m/s), acceleration (m/s^2), yaw rate
    (rad/s) limits, hang-off height (m, world z)."""

    natural_frequency: float = 0.05
    max_speed: float = 1.0
    max_acceleration: float = 0.05
    max_yaw_rate: float = 0.01
    hangoff_z: float = 0.0

    def __post_init__(self) -> None:
        for name in ("natural_frequency", "max_speed", "max_acceleration", "max_yaw_rate"):
            positive(f"vessel.{name}", getattr(self, name))
        finite("vessel.hangoff_z", self.hangoff_z)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> VesselParams:
        """Defaults overridden by ``data``; unknown keys are rejected by name."""
        if not isinstance(data, dict):
            raise ParameterError(f"parameter 'vessel' must be a mapping, got {data!r}")
        names = {f.name for f in dataclasses.fields(cls)}
        for key in data:
            if key not in names:
                raise ParameterError(f"unknown parameter 'vessel.{key}'")
        return cls(**data)


class Vessel:
    """State: position (x, y), heading (rad from +x), horizontal velocity."""

    def __init__(self, params: VesselParams, x: float, y: float, heading: float = 0.0) -> None:
        if not isinstance(params, VesselParams):
            raise ParameterError(f"'params' must be VesselParams, got {type(params).__name__}")
        self.params = params
        self._x, self._y = finite("vessel x", x), finite("vessel y", y)
        self._vx = self._vy = 0.0
        self._ax = self._ay = 0.0
        self.heading = finite("vessel heading", heading)
        self._setpoint = (self._x, self._y)
        self._heading_setpoint = self.heading

    def set_setpoint(self, x: float, y: float, heading: float | None = None) -> None:
        self._setpoint = (finite("setpoint x", x), finite("setpoint y", y))
        if heading is not None:
            self._heading_setpoint = finite("setpoint heading", heading)

    def step(self, dt: float) -> None:
        """Second-order approach of the set point, acceleration and speed limited (scalar
        arithmetic on the two axes; the norms by numpy's hypot)."""
        p = self.params
        positive("dt", dt)
        wn = p.natural_frequency
        ax = wn * wn * (self._setpoint[0] - self._x) - 2.0 * wn * self._vx
        ay = wn * wn * (self._setpoint[1] - self._y) - 2.0 * wn * self._vy
        a_norm = float(np.hypot(ax, ay))
        if a_norm > p.max_acceleration:
            scale = p.max_acceleration / a_norm
            ax, ay = ax * scale, ay * scale
        vx, vy = self._vx + ax * dt, self._vy + ay * dt
        v_norm = float(np.hypot(vx, vy))
        if v_norm > p.max_speed:
            scale = p.max_speed / v_norm
            vx, vy = vx * scale, vy * scale
        self._ax, self._ay = (vx - self._vx) / dt, (vy - self._vy) / dt
        self._vx, self._vy = vx, vy
        self._x, self._y = self._x + vx * dt, self._y + vy * dt
        error = math.remainder(self._heading_setpoint - self.heading, 2.0 * math.pi)
        rate = max(-p.max_yaw_rate, min(p.max_yaw_rate, wn * error))
        self.heading = math.remainder(self.heading + rate * dt, 2.0 * math.pi)

    def position(self) -> np.ndarray:
        """Hang-off point (x, y, hangoff_z), m."""
        return np.array([self._x, self._y, self.params.hangoff_z])

    def velocity(self) -> np.ndarray:
        """Hang-off velocity (vx, vy, 0), m/s."""
        return np.array([self._vx, self._vy, 0.0])

    def acceleration(self) -> np.ndarray:
        """Acceleration over the last step (ax, ay, 0), m/s^2."""
        return np.array([self._ax, self._ay, 0.0])
