"""Surface vessel on dynamic positioning: follows a position setpoint and carries the riser top.

Horizontal motion: a critically damped second-order response a = w_n^2 (x_sp - x) - 2 w_n v,
with the acceleration bounded by ``max_acceleration`` and the speed by ``max_speed``
(semi-implicit Euler; the speed bound is a projection, so it never raises the acceleration).
Heading turns toward its setpoint at a rate w_n (heading error), bounded by ``max_yaw_rate``.

The DP keeps the riser's hang-off point (the moonpool, ``hangoff_point`` in the vessel frame
from the reference point of the RAO): its low-frequency position is the DP state. In waves the
first-order motion (dsm_sim.vessel_motion) of the reference point, translations xi_t (surge,
sway, heave) and small rotations xi_r (roll, pitch, yaw), is superposed on it: the reference
point is r_DP - R(psi) p_h + R(psi) xi_t and the hang-off r_DP + R(psi) (xi_t + xi_r x p_h)
(first order in the rotations, as the RAO is), R(psi) the rotation by the heading about z.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dsm_sim.validation import ParameterError, finite, positive
from dsm_sim.vessel_motion import WaveFrequencyMotion


@dataclass(frozen=True)
class VesselParams:
    """DP response: natural frequency (rad/s), speed (m/s), acceleration (m/s^2), yaw rate
    (rad/s) limits. hangoff_point: the riser's hang-off (x forward, y port, z up) in the
    vessel frame from the RAO's reference point, m. rao_file: the RAO table ('' = the shipped
    default). wave_motion: the first-order motion in waves on (False: the DP motion only)."""

    natural_frequency: float = 0.05
    max_speed: float = 1.0
    max_acceleration: float = 0.05
    max_yaw_rate: float = 0.01
    hangoff_point: tuple[float, float, float] = (10.0, 0.0, 0.0)
    rao_file: str = ""
    wave_motion: bool = True

    def __post_init__(self) -> None:
        for name in ("natural_frequency", "max_speed", "max_acceleration", "max_yaw_rate"):
            positive(f"vessel.{name}", getattr(self, name))
        if not isinstance(self.hangoff_point, (tuple, list)) or len(self.hangoff_point) != 3:
            raise ParameterError(
                f"parameter 'vessel.hangoff_point' must be [x, y, z], got {self.hangoff_point!r}")
        object.__setattr__(self, "hangoff_point", tuple(
            finite(f"vessel.hangoff_point[{k}]", v) for k, v in enumerate(self.hangoff_point)))
        if not isinstance(self.rao_file, str):
            raise ParameterError(
                f"parameter 'vessel.rao_file' must be a path, got {self.rao_file!r}")
        if not isinstance(self.wave_motion, bool):
            raise ParameterError(
                f"parameter 'vessel.wave_motion' must be true or false, got {self.wave_motion!r}")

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
    """State: the DP point (x, y), heading (rad from +x), horizontal velocity, and the time
    (s, from 0) the wave motion is evaluated at; ``motion`` None: no waves."""

    def __init__(self, params: VesselParams, x: float, y: float, heading: float = 0.0,
                 motion: WaveFrequencyMotion | None = None) -> None:
        if not isinstance(params, VesselParams):
            raise ParameterError(f"'params' must be VesselParams, got {type(params).__name__}")
        self.params = params
        self._x, self._y = finite("vessel x", x), finite("vessel y", y)
        self._vx = self._vy = 0.0
        self._ax = self._ay = 0.0
        self.heading = finite("vessel heading", heading)
        self.yaw_rate = 0.0
        self._setpoint = (self._x, self._y)
        self._heading_setpoint = self.heading
        self.motion = motion
        self.time = 0.0
        self._xi = np.zeros(6)
        self._xi_rate = np.zeros(6)
        self._update_points()

    def set_setpoint(self, x: float, y: float, heading: float | None = None) -> None:
        self._setpoint = (finite("setpoint x", x), finite("setpoint y", y))
        if heading is not None:
            self._heading_setpoint = finite("setpoint heading", heading)

    def step(self, dt: float) -> None:
        """Second-order approach of the set point, acceleration and speed limited (scalar
        arithmetic on the two axes; the norms by numpy's hypot); then the wave motion at the
        new time."""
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
        self.yaw_rate = rate
        self.time += dt
        self._update_points()

    def _update_points(self) -> None:
        """The reference point's low-frequency position and velocity, R(psi) p_h behind the
        DP point (turning at the yaw rate r: v - r e_z x R p_h); then, in waves, its motion
        and the hang-off's, from the vessel frame into the map with R(psi) (rates with the
        heading's turning, r e_z x). Scalar arithmetic: once per step, a few microseconds."""
        c, s, r = math.cos(self.heading), math.sin(self.heading), self.yaw_rate
        px, py, pz = self.params.hangoff_point
        lx, ly = c * px - s * py, s * px + c * py
        self._reference = (self._x - lx, self._y - ly, 0.0)
        self._reference_rate = (self._vx + r * ly, self._vy - r * lx, 0.0)
        if self.motion is None:
            return
        x0, y0, _ = self._reference
        vx0, vy0, _ = self._reference_rate
        xi, rate = self.motion.at(x0, y0, vx0, vy0, self.heading, r, self.time)
        self._xi, self._xi_rate = xi, rate
        t1, t2, t3, a1, a2, a3 = xi.tolist()
        d1, d2, d3, b1, b2, b3 = rate.tolist()
        self._reference_wave = _to_map(c, s, r, (t1, t2, t3), (d1, d2, d3))
        self._hangoff_wave = _to_map(
            c, s, r,
            (t1 + a2 * pz - a3 * py, t2 + a3 * px - a1 * pz, t3 + a1 * py - a2 * px),
            (d1 + b2 * pz - b3 * py, d2 + b3 * px - b1 * pz, d3 + b1 * py - b2 * px))

    def dp_position(self) -> np.ndarray:
        """The DP point: the hang-off's low-frequency position (x, y, hang-off z), m."""
        return np.array([self._x, self._y, self.params.hangoff_point[2]])

    def dp_velocity(self) -> np.ndarray:
        """The DP point's velocity (vx, vy, 0), m/s."""
        return np.array([self._vx, self._vy, 0.0])

    def position(self) -> np.ndarray:
        """Hang-off point, m: the DP point plus, in waves, R(psi)(xi_t + xi_r x p_h)."""
        if self.motion is None:
            return self.dp_position()
        wx, wy, wz = self._hangoff_wave[0]
        return np.array([self._x + wx, self._y + wy, self.params.hangoff_point[2] + wz])

    def velocity(self) -> np.ndarray:
        """Hang-off velocity, m/s (the time derivative of ``position``)."""
        if self.motion is None:
            return self.dp_velocity()
        wx, wy, wz = self._hangoff_wave[1]
        return np.array([self._vx + wx, self._vy + wy, 0.0 + wz])

    def acceleration(self) -> np.ndarray:
        """The DP point's acceleration over the last step (ax, ay, 0), m/s^2."""
        return np.array([self._ax, self._ay, 0.0])

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The reference point's position (map, m) and (roll, pitch, yaw) (rad, fixed-axis;
        yaw the heading plus the wave yaw)."""
        rpy = np.array([self._xi[3], self._xi[4], self.heading + self._xi[5]])
        if self.motion is None:
            return np.array(self._reference), rpy
        return _plus(self._reference, self._reference_wave[0]), rpy

    def twist(self) -> tuple[np.ndarray, np.ndarray]:
        """The reference point's velocity (map, m/s) and the rates of roll, pitch, yaw
        (rad/s): the time derivatives of ``pose``."""
        rpy_rate = np.array([self._xi_rate[3], self._xi_rate[4],
                             self.yaw_rate + self._xi_rate[5]])
        if self.motion is None:
            return np.array(self._reference_rate), rpy_rate
        return _plus(self._reference_rate, self._reference_wave[1]), rpy_rate


Vector = tuple[float, float, float]


def _to_map(c: float, s: float, r: float, u: Vector, du: Vector) -> tuple[Vector, Vector]:
    """A vessel-frame displacement u and its rate du in the map: R(psi) u and
    R(psi) du + r e_z x R(psi) u (c, s = cos, sin psi; r the yaw rate)."""
    mx, my = c * u[0] - s * u[1], s * u[0] + c * u[1]
    return (mx, my, u[2]), (c * du[0] - s * du[1] - r * my, s * du[0] + c * du[1] + r * mx,
                            du[2])


def _plus(a: Vector, b: Vector) -> np.ndarray:
    """a + b as an array (scalar arithmetic: one array built)."""
    return np.array([a[0] + b[0], a[1] + b[1], a[2] + b[2]])
