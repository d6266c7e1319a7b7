"""Predetermined path of Fig. 9: straight lanes joined by turning arcs (key-hole zigzag).

Frames: world ENU, headings CCW from +x. A signed radius R > 0 is a left (CCW) turn.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dsm_control.validation import (
    ParameterError,
    above,
    check,
    check_choice,
    check_int,
    from_mapping,
)

_CONTINUITY_TOL = 1e-6


@dataclasses.dataclass(frozen=True)
class LineSegment:
    """Straight segment from ``start`` along ``heading`` for ``length`` metres."""

    start: tuple[float, float]
    heading: float
    length: float

    kind = "line"
    radius = 0.0

    def point_at(self, s: float) -> tuple[float, float]:
        return (self.start[0] + s * math.cos(self.heading),
                self.start[1] + s * math.sin(self.heading))

    def heading_at(self, s: float) -> float:
        del s
        return self.heading


@dataclasses.dataclass(frozen=True)
class ArcSegment:
    """Circular arc from ``start`` (tangent ``heading``) of signed radius ``radius``
    (> 0 turns left) sweeping ``length`` metres, i.e. ``length / |radius|`` rad."""

    start: tuple[float, float]
    heading: float
    radius: float
    length: float

    kind = "arc"

    @property
    def center(self) -> tuple[float, float]:
        """Turning centre: ``radius`` to the left of the start tangent."""
        return (self.start[0] - self.radius * math.sin(self.heading),
                self.start[1] + self.radius * math.cos(self.heading))

    @property
    def sweep(self) -> float:
        """Signed turning angle of the whole arc, rad (CCW positive)."""
        return self.length / self.radius

    def point_at(self, s: float) -> tuple[float, float]:
        cx, cy = self.center
        h = self.heading_at(s)
        return (cx + self.radius * math.sin(h), cy - self.radius * math.cos(h))

    def heading_at(self, s: float) -> float:
        return self.heading + s / self.radius


Segment = LineSegment | ArcSegment


@dataclasses.dataclass(frozen=True)
class PathParams:
    """Key-hole zigzag geometry (defaults: 4 lanes of 104 m, 10 m apart, 8 m turns:
    551 m, i.e. about 1100 s at 0.5 m/s).

    lane_length: length of every straight lane, m. lane_spacing: distance between
    neighbouring lanes, m. turn_radius: minimum turning radius used by every arc, m.
    lane_count: number of lanes. start_x, start_y, start_heading: pose of the first lane's
    start (m, m, rad). first_turn: 'left' or 'right' — side of the second lane.
    """

    lane_length: float = 104.0
    lane_spacing: float = 10.0
    turn_radius: float = 8.0
    lane_count: int = 4
    start_x: float = 0.0
    start_y: float = 0.0
    start_heading: float = 0.0
    first_turn: str = "left"

    def __post_init__(self) -> None:
        check("lane_length", self.lane_length, above(0.0))
        check("lane_spacing", self.lane_spacing, above(0.0))
        check("turn_radius", self.turn_radius, above(0.0))
        check_int("lane_count", self.lane_count, 1)
        check("start_x", self.start_x)
        check("start_y", self.start_y)
        check("start_heading", self.start_heading)
        check_choice("first_turn", self.first_turn, ("left", "right"))

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> PathParams:
        return from_mapping(cls, values)


class KeyholePath:
    """A tangent-continuous chain of line and arc segments."""

    def __init__(self, segments: Sequence[Segment]) -> None:
        if not segments:
            raise ParameterError("'segments' must not be empty")
        for k, seg in enumerate(segments):
            if not seg.length > 0.0:
                raise ParameterError(f"segment {k} length must be > 0, got {seg.length!r}")
        for k in range(1, len(segments)):
            prev, seg = segments[k - 1], segments[k]
            end = prev.point_at(prev.length)
            gap = math.dist(end, seg.start)
            turn = abs(wrap_angle(prev.heading_at(prev.length) - seg.heading))
            if gap > _CONTINUITY_TOL or turn > _CONTINUITY_TOL:
                raise ParameterError(
                    f"segment {k} does not continue segment {k - 1} "
                    f"(gap {gap:.3g} m, heading jump {turn:.3g} rad)"
                )
        self.segments: tuple[Segment, ...] = tuple(segments)
        self.starts: tuple[float, ...] = tuple(
            float(v) for v in np.concatenate([[0.0], np.cumsum([s.length for s in segments])])
        )
        self.length: float = self.starts[-1]

    @classmethod
    def from_params(cls, params: PathParams) -> KeyholePath:
        """Lanes joined alternately by left and right turns. Where the lane spacing d is at
        least 2R the turn is a quarter arc, a straight of d - 2R and a quarter arc; below
        2R it is a key-hole (bulb): an arc of phi outwards, pi + 2 phi around, phi back in,
        all of radius R, with cos(phi) = (d + 2R) / (4R), so the turn closes at offset d."""
        segments: list[Segment] = []
        x, y, h = params.start_x, params.start_y, params.start_heading
        side = 1.0 if params.first_turn == "left" else -1.0
        for lane in range(params.lane_count):
            segments.append(LineSegment((x, y), h, params.lane_length))
            x, y = segments[-1].point_at(params.lane_length)
            if lane == params.lane_count - 1:
                break
            for seg in _turn(x, y, h, side, params.lane_spacing, params.turn_radius):
                segments.append(seg)
            end = segments[-1]
            x, y = end.point_at(end.length)
            h = wrap_angle(end.heading_at(end.length))
            side = -side
        return cls(segments)

    def locate(self, s: float) -> tuple[int, float]:
        """Segment index and local distance of path distance ``s`` (clamped to the path)."""
        s = min(max(s, 0.0), self.length)
        k = bisect.bisect_right(self.starts, s) - 1
        k = min(max(k, 0), len(self.segments) - 1)
        return k, s - self.starts[k]

    def point_at(self, s: float) -> tuple[float, float]:
        k, local = self.locate(s)
        return self.segments[k].point_at(local)

    def heading_at(self, s: float) -> float:
        k, local = self.locate(s)
        return wrap_angle(self.segments[k].heading_at(local))

    def sample(self, ds: float) -> NDArray[np.float64]:
        """Points every ``ds`` metres from start to end (end included): shape (N, 2)."""
        ds = check("ds", ds, above(0.0))
        n = max(math.ceil(self.length / ds), 1)
        return np.array([self.point_at(s) for s in np.linspace(0.0, self.length, n + 1)])


def _turn(x: float, y: float, h: float, side: float, d: float, r: float) -> list[Segment]:
    """Segments turning from a lane at (x, y, h) onto the parallel lane ``d`` to the
    ``side`` (+1 left, -1 right), travelled in the opposite direction."""
    if d >= 2.0 * r:
        first = ArcSegment((x, y), h, side * r, 0.5 * math.pi * r)
        pieces: list[Segment] = [first]
        if d > 2.0 * r:
            px, py = first.point_at(first.length)
            pieces.append(LineSegment((px, py), wrap_angle(h + side * 0.5 * math.pi), d - 2.0 * r))
        last = pieces[-1]
        px, py = last.point_at(last.length)
        pieces.append(ArcSegment((px, py), wrap_angle(last.heading_at(last.length)),
                                 side * r, 0.5 * math.pi * r))
        return pieces
    phi = math.acos((d + 2.0 * r) / (4.0 * r))
    out = ArcSegment((x, y), h, -side * r, phi * r)
    px, py = out.point_at(out.length)
    around = ArcSegment((px, py), wrap_angle(out.heading_at(out.length)), side * r,
                        (math.pi + 2.0 * phi) * r)
    px, py = around.point_at(around.length)
    back = ArcSegment((px, py), wrap_angle(around.heading_at(around.length)), -side * r, phi * r)
    return [out, around, back]


def wrap_angle(angle: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
