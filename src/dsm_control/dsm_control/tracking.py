"""Motion models of eqs. 13-15: deviation of the vehicle from the current path segment.

Sign conventions (world ENU, yaw CCW positive, R > 0 for a left turn):

* e > 0 when the vehicle is LEFT of the path. On a line this is eq. 14,
  ``(k x + y + C) / sqrt(k^2 + 1) * sign(cos theta)``, i.e. the cross product of the unit
  tangent with the offset from the line. On an arc it is ``(|R| - d) * sign(R)`` with d the
  distance to the turning centre: eq. 15's ``(d - |R|) * sign(R)`` read with the paper's R
  positive for right turns (which its alpha term ``theta - pi/2 sign(R)`` also implies).
* alpha = wrap(beta - theta_path) > 0 when the vehicle points LEFT of the path tangent
  (eq. 14/15 with the opposite sign), so that de/dt = V sin(alpha).
* delta_theta = theta - theta_1 (eq. 15): polar angle swept about the turning centre since
  the arc's start, CCW positive, continuous past +-pi; 0 on lines.
* nominal ratio i0 = 1 on lines, (R + B/2) / (R - B/2) on arcs (eqs. 14-15, B track gauge).
* radius_ahead: the signed radius (0 on lines) of the segment ``preview_distance`` ahead of
  the vehicle's projection along the path (not in the paper): a curvature preview, so that
  a yaw-rate law can begin a change of curvature before the vehicle reaches it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from dsm_control.path import ArcSegment, KeyholePath, LineSegment, wrap_angle
from dsm_control.validation import ParameterError, above, check


class TrackingError(NamedTuple):
    """Deviation of the vehicle from the path at one instant (eqs. 13-15): immutable, and a
    named tuple because one is built at every control step (a frozen dataclass costs more)."""

    e: float
    alpha: float
    delta_theta: float
    segment_index: int
    segment_type: str
    radius: float
    nominal_ratio: float
    progress: float
    path_length: float
    finished: bool
    radius_ahead: float


def nominal_ratio(radius: float, track_gauge: float) -> float:
    """Track speed ratio i = V_r / V_l of a turn of signed radius R (eq. 15); 1 for R = 0."""
    if radius == 0.0:
        return 1.0
    if abs(radius) <= 0.5 * track_gauge:
        raise ParameterError(
            f"'radius' {radius!r} m must exceed half the track gauge ({0.5 * track_gauge} m)"
        )
    return (radius + 0.5 * track_gauge) / (radius - 0.5 * track_gauge)


class PathTracker:
    """Follows the vehicle along ``path``: the segment index only moves forward, one
    segment is left when the vehicle's projection passes its end, and progress is monotone.
    ``preview_distance`` (m): how far ahead along the path ``radius_ahead`` is read."""

    def __init__(self, path: KeyholePath, track_gauge: float = 4.0,
                 preview_distance: float = 1.0) -> None:
        self.path = path
        self.track_gauge = check("track_gauge", track_gauge, above(0.0))
        self.preview_distance = check("preview_distance", preview_distance,
                                      above(0.0, inclusive=True))
        self._ratios = tuple(nominal_ratio(s.radius, self.track_gauge) for s in path.segments)
        # what the projection reads at every step: a line's (cos, sin) of its heading, an
        # arc's turning centre
        self._constants = tuple(
            (math.cos(s.heading), math.sin(s.heading)) if isinstance(s, LineSegment) else s.center
            for s in path.segments)
        self.reset()

    def reset(self) -> None:
        """Start again from the first segment."""
        self.segment_index = 0
        self._swept = 0.0
        self._polar = math.nan
        self._progress = 0.0

    def update(self, x: float, y: float, yaw: float) -> TrackingError:
        """Tracking error of the vehicle at (``x``, ``y``) with heading ``yaw`` (rad)."""
        x, y, yaw = check("x", x), check("y", y), check("yaw", yaw)
        segments, starts = self.path.segments, self.path.starts
        last = len(segments) - 1
        while True:
            index = self.segment_index
            seg = segments[index]
            s_local, e, tangent, swept = self._project(seg, self._constants[index], x, y)
            if s_local < seg.length or index == last:
                break
            self.segment_index += 1
            self._polar = math.nan
        finished = index == last and s_local >= seg.length
        along = min(max(s_local, 0.0), seg.length)
        here = starts[index] + along
        self._progress = max(self._progress, here)
        ahead = index
        while ahead < last and here + self.preview_distance >= starts[ahead + 1]:
            ahead += 1
        return TrackingError(
            e=e,
            alpha=wrap_angle(yaw - tangent),
            delta_theta=swept,
            segment_index=index,
            segment_type=seg.kind,
            radius=seg.radius,
            nominal_ratio=self._ratios[index],
            progress=self._progress,
            path_length=self.path.length,
            finished=finished,
            radius_ahead=segments[ahead].radius,
        )

    def _project(
        self, seg: LineSegment | ArcSegment, constants: tuple[float, float], x: float, y: float
    ) -> tuple[float, float, float, float]:
        """Local distance along ``seg``, e, path tangent heading and swept angle (eq. 13);
        ``constants``: the segment's entry of ``_constants``."""
        if isinstance(seg, LineSegment):
            dx, dy = x - seg.start[0], y - seg.start[1]
            c, s = constants
            return dx * c + dy * s, c * dy - s * dx, seg.heading, 0.0
        cx, cy = constants
        theta = math.atan2(y - cy, x - cx)
        if math.isnan(self._polar):
            start_polar = math.atan2(seg.start[1] - cy, seg.start[0] - cx)
            swept = wrap_angle(theta - start_polar)
        else:
            swept = self._swept + wrap_angle(theta - self._polar)
        self._polar = theta
        self._swept = swept
        sign = 1.0 if seg.radius > 0.0 else -1.0
        distance = math.hypot(x - cx, y - cy)
        return (seg.radius * swept, sign * (abs(seg.radius) - distance),
                theta + sign * 0.5 * math.pi, swept)
