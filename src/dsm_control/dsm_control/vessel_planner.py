"""Vessel-follow planner: a surface set point that tows the riser after the vehicle while
keeping the buffer's horizontal distance to the vehicle (the span of the flexible riser) in a
band, and moves the vessel as little and as gently as that allows.

Rule (doc/control.md):
1. Span band: the span r is the horizontal distance from the buffer to the vehicle. The buffer
   is taken under the set point (or, when known, where it is measured). While
   ``min_span <= r <= max_span`` the goal is to hold station; outside the band the goal is the
   set point moved radially (along the vehicle-buffer line) until r is back on the nearer
   band edge. Below ``min_span`` the flexible riser's first sag bend reaches the seabed; above
   ``max_span`` its pull drags the buffer off station (riser.md).
2. Smooth motion: the set point chases the goal with velocity (goal - p) / approach_time,
   limited to ``max_speed``; the velocity changes at most ``max_acceleration``. The bounds
   come from the 900 m rigid riser: towed faster, or accelerated harder, the buffer trails or
   swings more than 10 m off the vessel.
3. Start: the set point starts where the vessel is (when its position is known), so the first
   set point asks for no sprint; otherwise ``(min_span + max_span) / 2`` behind the vehicle.
4. Look-ahead (``lookahead`` > 0 and a mission path given): every ``replan_period`` the goal
   becomes the buffer position nearest the present one from which the span to the vehicle
   and to every point of the next ``lookahead`` metres of its path stays in the band (least
   squares on the band violations, scipy's BFGS), so the vessel moves before a lane takes
   the vehicle out of the band instead of after.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from dsm_control.validation import ParameterError, above, check, check_choice, from_mapping

# sample spacing of the path window the look-ahead goal is placed for, m
_WINDOW_SPACING = 5.0
# where the vehicle is looked for on the path, in stations behind / ahead of the last place
_SEARCH_BEHIND, _SEARCH_AHEAD = 4, 12
# weight of the buffer's move against the band violations (m^2 per m^2): small, so that a
# goal is (nearly) in the band for the whole window, and a held station is kept when it is
_MOVE_WEIGHT = 1e-6
# hose_force plan: the force is measured in kN; a band violation of 1 m costs as 10 kN of
# force, so the band stays a hard edge (below it more hose rests on the seabed, above it
# the buffer is dragged off station)
_PULL_UNIT = 1000.0
_BAND_WEIGHT = 100.0
PLANS = ("span_band", "hose_force")


class HoseForceMap:
    """Quasi-static pull of the flexible riser on the vehicle over the buffer-vehicle offset.

    ``bearing_deg`` (direction from the vehicle to the buffer, world frame, CCW from +x),
    ``span`` (horizontal buffer-vehicle distance, m) and ``pull`` (horizontal force of the
    hose on the vehicle towards the buffer, N) are parallel 1-D arrays: for each of at least
    two distinct bearings, at least two spans. Between bearings the pull is interpolated
    linearly (periodically over 360 deg), along a bearing linearly in the span, extended
    beyond the end spans with the end slopes.
    """

    def __init__(self, bearing_deg: ArrayLike, span: ArrayLike, pull: ArrayLike) -> None:
        arrays = []
        for name, values in (("hose_map_bearing_deg", bearing_deg), ("hose_map_span", span),
                             ("hose_map_pull", pull)):
            a = np.asarray(values, dtype=float)
            if a.ndim != 1 or not np.all(np.isfinite(a)):
                raise ParameterError(f"'{name}' must be a list of finite numbers")
            arrays.append(a)
        b, r, f = arrays
        if not len(b) == len(r) == len(f):
            raise ParameterError(f"'hose_map_bearing_deg', 'hose_map_span' and "
                                 f"'hose_map_pull' must have one length, got {len(b)}, "
                                 f"{len(r)}, {len(f)}")
        self.bearings = np.unique(np.mod(b, 360.0))
        if len(self.bearings) < 2:
            raise ParameterError("'hose_map_bearing_deg' must hold at least two bearings")
        self._rows: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        for bearing in self.bearings:
            mask = np.mod(b, 360.0) == bearing
            order = np.argsort(r[mask])
            spans, pulls = r[mask][order], f[mask][order]
            if len(spans) < 2 or np.any(np.diff(spans) <= 0.0) or spans[0] <= 0.0:
                raise ParameterError(f"'hose_map_span' must hold two or more distinct "
                                     f"positive spans at bearing {bearing:g} deg")
            self._rows.append((spans, pulls))

    def _along(self, k: int, r: NDArray[np.float64]) -> NDArray[np.float64]:
        spans, pulls = self._rows[k]
        inside = np.interp(r, spans, pulls)
        low = pulls[0] + (r - spans[0]) * (pulls[1] - pulls[0]) / (spans[1] - spans[0])
        high = pulls[-1] + (r - spans[-1]) * (pulls[-1] - pulls[-2]) / (spans[-1] - spans[-2])
        return np.where(r < spans[0], low, np.where(r > spans[-1], high, inside))

    def pull(self, offset: ArrayLike) -> NDArray[np.float64]:
        """Pull (N, towards the buffer) for buffer-minus-vehicle offsets (n, 2), m."""
        d = np.atleast_2d(np.asarray(offset, dtype=float))
        r = np.hypot(d[:, 0], d[:, 1])
        theta = np.mod(np.degrees(np.arctan2(d[:, 1], d[:, 0])), 360.0)
        ext = np.append(self.bearings, self.bearings[0] + 360.0)
        upper = np.clip(np.searchsorted(ext, theta, side="right"), 1, len(ext) - 1)
        lower = upper - 1
        weight = (theta - ext[lower]) / (ext[upper] - ext[lower])
        rows = np.stack([self._along(k, r) for k in range(len(self.bearings))])
        n = len(self.bearings)
        index = np.arange(len(r))
        return (1.0 - weight) * rows[lower % n, index] + weight * rows[upper % n, index]


@dataclasses.dataclass(frozen=True)
class VesselPlannerParams:
    """min_span, max_span: band of the horizontal buffer-vehicle distance, m. max_speed (m/s),
    max_acceleration (m/s^2): set point motion bounds. approach_time: time constant of closing
    on the goal, s. lookahead: metres of the vehicle's path ahead the goal is placed for (0:
    the band rule alone); replan_period: s between look-ahead goals. plan: 'span_band' (the
    look-ahead keeps the span in the band) or 'hose_force' (it keeps the hose's pull from
    the map small, the band a penalty). hose_drag: N, the water's drag on the hose the
    vehicle drags along, expected against its direction of travel and added to the map's
    pull (0: the map alone). hose_map_bearing_deg, hose_map_span, hose_map_pull: the
    quasi-static force map (``HoseForceMap``; config/control.yaml gives its source)."""

    min_span: float = 50.0
    max_span: float = 137.5
    max_speed: float = 0.2
    max_acceleration: float = 0.003
    approach_time: float = 100.0
    lookahead: float = 250.0
    replan_period: float = 10.0
    plan: str = "span_band"
    hose_drag: float = 4000.0
    # python -m dsm_bringup.hose_map --bearings 180 0 --inward 90 65 --outward 115 140
    # (config/control.yaml: provenance)
    hose_map_bearing_deg: tuple[float, ...] = (0.0,) * 4 + (180.0,) * 4
    hose_map_span: tuple[float, ...] = (70.7, 94.5, 117.4, 139.4, 61.8, 87.9, 111.0, 133.2)
    hose_map_pull: tuple[float, ...] = (1031.4, 2175.4, 3735.3, 5743.6,
                                        667.2, 825.4, 2359.6, 4360.5)

    def __post_init__(self) -> None:
        for name in ("min_span", "max_span", "max_speed", "max_acceleration", "approach_time",
                     "replan_period"):
            check(name, getattr(self, name), above(0.0))
        check("lookahead", self.lookahead, above(0.0, inclusive=True))
        if self.min_span >= self.max_span:
            raise ParameterError(
                f"'min_span' ({self.min_span}) must be below 'max_span' ({self.max_span})")
        check_choice("plan", self.plan, PLANS)
        check("hose_drag", self.hose_drag, above(0.0, inclusive=True))
        for name in ("hose_map_bearing_deg", "hose_map_span", "hose_map_pull"):
            values = getattr(self, name)
            if not isinstance(values, list | tuple):
                raise ParameterError(f"'{name}' must be a list of numbers, got {values!r}")
            object.__setattr__(self, name, tuple(check(f"{name}[{k}]", v)
                                                 for k, v in enumerate(values)))
        if self.plan == "hose_force":
            HoseForceMap(self.hose_map_bearing_deg, self.hose_map_span, self.hose_map_pull)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> VesselPlannerParams:
        return from_mapping(cls, values)


class VesselFollowPlanner:
    """Vessel set point (x, y) from the vehicle pose and, when known, the buffer and vessel
    positions."""

    def __init__(self, params: VesselPlannerParams | None = None) -> None:
        self.params = params or VesselPlannerParams()
        p = self.params
        self.hose_map = (HoseForceMap(p.hose_map_bearing_deg, p.hose_map_span, p.hose_map_pull)
                         if p.plan == "hose_force" else None)
        self._path: NDArray[np.float64] | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the set point state (the path stays)."""
        self._time: float | None = None
        self.position = (0.0, 0.0)
        self.velocity = (0.0, 0.0)
        self.span = 0.0
        self._progress = 0
        self._next_plan: float | None = None
        self._goal_buffer: tuple[float, float] | None = None

    @property
    def wants_path(self) -> bool:
        """Whether the set point is placed for the path ahead (``lookahead`` > 0)."""
        return self.params.lookahead > 0.0

    @property
    def has_path(self) -> bool:
        return self._path is not None

    def set_path(self, points: ArrayLike) -> None:
        """The vehicle's mission path as (n, 2) points (x, y) in order, n >= 2, resampled
        every ``_WINDOW_SPACING`` metres along its length."""
        try:
            xy = np.asarray(points, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError("'path' must be (n, 2) numbers") from None
        if xy.ndim != 2 or xy.shape[1] != 2 or xy.shape[0] < 2 or not np.all(np.isfinite(xy)):
            raise ParameterError(f"'path' must be (n >= 2, 2) finite numbers, got shape "
                                 f"{xy.shape}")
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
        if arc[-1] <= 0.0:
            raise ParameterError("'path' has zero length")
        stations = np.append(np.arange(0.0, arc[-1], _WINDOW_SPACING), arc[-1])
        self._path = np.column_stack([np.interp(stations, arc, xy[:, 0]),
                                      np.interp(stations, arc, xy[:, 1])])
        self._progress = 0
        self._next_plan = None

    def update(
        self,
        t: float,
        vehicle_xy_yaw: tuple[float, float, float],
        buffer_xy: tuple[float, float] | None = None,
        vessel_xy: tuple[float, float] | None = None,
    ) -> tuple[float, float]:
        """Set point at time ``t`` (s) for the vehicle pose (x, y, yaw); ``vessel_xy`` places
        the first set point."""
        t = check("t", t)
        vx, vy, yaw = vehicle_xy_yaw
        vx, vy = check("vehicle_xy_yaw[0]", vx), check("vehicle_xy_yaw[1]", vy)
        yaw = check("vehicle_xy_yaw[2]", yaw)
        p = self.params
        if self._time is None:
            self._time = t
            if vessel_xy is not None:
                self.position = tuple(check(f"vessel_xy[{k}]", v) for k, v in enumerate(vessel_xy))
            else:
                back = 0.5 * (p.min_span + p.max_span)
                self.position = (vx - back * math.cos(yaw), vy - back * math.sin(yaw))
            self.span = math.dist(self.position, (vx, vy))
            return self.position
        dt = t - self._time
        if dt < 0.0:
            raise ParameterError(f"'t' went backwards: {t} after {self._time}")
        self._time = t
        if dt == 0.0:
            return self.position
        if buffer_xy is None:
            bx, by = self.position
        else:
            bx, by = buffer_xy
            bx, by = check("buffer_xy[0]", bx), check("buffer_xy[1]", by)
        self.span = math.hypot(bx - vx, by - vy)
        gx, gy = self.position
        if self.wants_path and self._path is not None:
            if self._next_plan is None or t >= self._next_plan:
                self._goal_buffer = self._plan((vx, vy), (bx, by))
                self._next_plan = t + p.replan_period
            gx += self._goal_buffer[0] - bx
            gy += self._goal_buffer[1] - by
        elif self.span > p.max_span or self.span < p.min_span:
            r = min(max(self.span, p.min_span), p.max_span)
            if self.span > 0.0:
                ux, uy = (bx - vx) / self.span, (by - vy) / self.span
            else:  # the buffer right over the vehicle: back off behind it
                ux, uy = -math.cos(yaw), -math.sin(yaw)
            gx += vx + r * ux - bx
            gy += vy + r * uy - by
        want = _limit(((gx - self.position[0]) / p.approach_time,
                       (gy - self.position[1]) / p.approach_time), p.max_speed)
        change = _limit((want[0] - self.velocity[0], want[1] - self.velocity[1]),
                        p.max_acceleration * dt)
        self.velocity = _limit((self.velocity[0] + change[0], self.velocity[1] + change[1]),
                               p.max_speed)
        self.position = (self.position[0] + self.velocity[0] * dt,
                         self.position[1] + self.velocity[1] * dt)
        return self.position

    def _plan(self, vehicle: tuple[float, float], buffer: tuple[float, float]
              ) -> tuple[float, float]:
        """Buffer goal for the vehicle and the next ``lookahead`` metres of its path."""
        p = self.params
        path = self._path
        # the vehicle's place on the path: the nearest station a little behind or ahead of the
        # last one (lanes lie side by side; a global search could jump to the next lane)
        lo = max(self._progress - _SEARCH_BEHIND, 0)
        hi = min(self._progress + _SEARCH_AHEAD, len(path))
        near = path[lo:hi]
        self._progress = lo + int(np.argmin(np.hypot(*(near - vehicle).T)))
        ahead = int(p.lookahead // _WINDOW_SPACING) + 1
        window = np.vstack([vehicle, path[self._progress:self._progress + ahead]])
        start = np.asarray(buffer, dtype=float)
        if self.hose_map is not None:
            return self._least_pull(window, start)

        def cost(b: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
            diff = b - window
            d = np.maximum(np.hypot(*diff.T), 1e-9)
            excess = np.maximum(d - p.max_span, 0.0) - np.maximum(p.min_span - d, 0.0)
            move = b - start
            value = float(excess @ excess) / len(window) + _MOVE_WEIGHT * float(move @ move)
            grad = 2.0 * (excess / d) @ diff / len(window) + 2.0 * _MOVE_WEIGHT * move
            return value, grad

        result = minimize(cost, start, jac=True, method="BFGS")
        return float(result.x[0]), float(result.x[1])

    def _least_pull(self, window: NDArray[np.float64], start: NDArray[np.float64]
                    ) -> tuple[float, float]:
        """Buffer goal minimising the mean square expected force (kN) of the hose on the
        vehicle over the window — the map's pull towards the buffer plus ``hose_drag``
        against the direction of travel — plus the mean square band violation (m)
        (Nelder-Mead: the map is piecewise linear)."""
        p = self.params
        hose_map = self.hose_map
        heading = np.diff(window, axis=0, append=window[-1:] + (window[-1] - window[-2]))
        heading[0] = heading[1]  # the vehicle drives along the path's first station
        norm = np.maximum(np.hypot(*heading.T), 1e-9)[:, None]
        drag = -p.hose_drag / _PULL_UNIT * heading / norm

        def cost(b: NDArray[np.float64]) -> float:
            diff = b - window
            d = np.maximum(np.hypot(*diff.T), 1e-9)
            excess = np.maximum(d - p.max_span, 0.0) - np.maximum(p.min_span - d, 0.0)
            force = (hose_map.pull(diff) / _PULL_UNIT / d)[:, None] * diff + drag
            move = b - start
            return (float(np.sum(force * force) + _BAND_WEIGHT * (excess @ excess)) / len(window)
                    + _MOVE_WEIGHT * float(move @ move))

        result = minimize(cost, start, method="Nelder-Mead",
                          options={"xatol": 0.5, "fatol": 1e-3, "initial_simplex":
                                   start + np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])})
        return float(result.x[0]), float(result.x[1])

    @property
    def in_band(self) -> bool:
        """Whether the last span was within [min_span, max_span]."""
        return self.params.min_span <= self.span <= self.params.max_span


def _limit(vector: tuple[float, float], bound: float) -> tuple[float, float]:
    norm = math.hypot(*vector)
    if norm <= bound or norm == 0.0:
        return vector
    return vector[0] * bound / norm, vector[1] * bound / norm
