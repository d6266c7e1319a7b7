"""Tracking errors of eqs. 13-15: signs, wrap, segment switching, progress."""

import math

import numpy as np
import pytest

from dsm_control.path import ArcSegment, KeyholePath, LineSegment, PathParams
from dsm_control.tracking import PathTracker, nominal_ratio
from dsm_control.validation import ParameterError


def line_then_left_arc():
    line = LineSegment((0.0, 0.0), 0.0, 10.0)
    arc = ArcSegment((10.0, 0.0), 0.0, 5.0, 1.5 * math.pi * 5.0)  # 270 deg left turn
    tail = LineSegment(arc.point_at(arc.length), arc.heading_at(arc.length), 10.0)
    return KeyholePath([line, arc, tail])


def test_line_deviation_matches_eq_14_point_line_distance():
    # line y = -k x - C travelled towards +x (cos theta > 0): e = (k x + y + C)/sqrt(k^2+1)
    k, c = -0.5, 1.0
    heading = math.atan2(0.5, 1.0)
    start = (0.0, -c)
    tracker = PathTracker(KeyholePath([LineSegment(start, heading, 100.0)]))
    for x, y in [(3.0, 2.0), (10.0, -4.0), (0.5, -0.75)]:
        expected = (k * x + y + c) / math.sqrt(k * k + 1.0)
        assert tracker.update(x, y, heading).e == pytest.approx(expected, abs=1e-12)
    back = PathTracker(KeyholePath([LineSegment((0.0, 0.0), math.pi, 100.0)]))
    assert back.update(-5.0, 2.0, math.pi).e == pytest.approx(-2.0)  # +y is right of -x travel


def test_arc_deviation_and_heading_for_left_and_right_turns():
    left = PathTracker(KeyholePath([ArcSegment((0.0, 0.0), 0.0, 10.0, 20.0)]))
    err = left.update(0.0, 1.0, 0.0)  # 1 m inside a left turn: left of the path
    assert err.e == pytest.approx(1.0)
    assert err.alpha == pytest.approx(0.0, abs=1e-12)
    assert err.radius == 10.0 and err.segment_type == "arc"
    right = PathTracker(KeyholePath([ArcSegment((0.0, 0.0), 0.0, -10.0, 20.0)]))
    err = right.update(0.0, 1.0, 0.2)  # 1 m outside a right turn: left of the path
    assert err.e == pytest.approx(1.0)
    assert err.alpha == pytest.approx(0.2)
    # on the circle, a quarter turn on, heading along the tangent
    err = right.update(10.0, -10.0, -0.5 * math.pi)
    assert err.e == pytest.approx(0.0, abs=1e-12)
    assert err.alpha == pytest.approx(0.0, abs=1e-12)
    assert err.delta_theta == pytest.approx(-0.5 * math.pi)


def test_alpha_is_wrapped():
    tracker = PathTracker(KeyholePath([LineSegment((0.0, 0.0), math.pi, 10.0)]))
    for yaw in (-math.pi + 0.1, 3 * math.pi - 0.1, 7.0, -9.0):
        alpha = tracker.update(-1.0, 0.0, yaw).alpha
        assert -math.pi <= alpha <= math.pi
        assert math.cos(alpha) == pytest.approx(math.cos(yaw - math.pi))
        assert math.sin(alpha) == pytest.approx(math.sin(yaw - math.pi))


def test_segment_switching_and_delta_theta_beyond_pi():
    path = line_then_left_arc()
    tracker = PathTracker(path)
    arc = path.segments[1]
    seen = []
    for s in np.linspace(0.0, path.length, 2001):
        x, y = path.point_at(s)
        err = tracker.update(x, y, path.heading_at(s))
        seen.append(err.segment_index)
        assert abs(err.e) < 1e-9 and abs(err.alpha) < 1e-9
        assert err.progress == pytest.approx(s, abs=1e-9)
        if err.segment_index == 1:
            assert err.delta_theta == pytest.approx((s - 10.0) / 5.0, abs=1e-9)
            assert err.nominal_ratio == pytest.approx((5.0 + 2.0) / (5.0 - 2.0))
        else:
            assert err.delta_theta == 0.0 and err.nominal_ratio == 1.0
    assert np.all(np.diff(seen) >= 0)
    assert sorted(set(seen)) == [0, 1, 2]
    assert err.finished
    assert arc.sweep > math.pi


def test_offset_vehicle_switches_without_jumps_and_progress_is_monotone():
    path = KeyholePath.from_params(PathParams(lane_length=30.0, lane_count=3))
    tracker = PathTracker(path)
    es, progress, index = [], [], []
    for s in np.arange(0.0, path.length, 0.05):
        x, y = path.point_at(s)
        h = path.heading_at(s)
        off = 0.4 * math.sin(s / 7.0)  # wandering 0.4 m left / right of the path
        err = tracker.update(x - off * math.sin(h), y + off * math.cos(h), h + 0.05)
        es.append(err.e - off)
        progress.append(err.progress)
        index.append(err.segment_index)
    assert np.max(np.abs(es)) < 1e-9
    assert np.all(np.diff(progress) >= 0.0)
    assert np.all(np.diff(index) >= 0) and index[-1] == len(path.segments) - 1


def test_tracker_never_goes_back_a_segment():
    path = line_then_left_arc()
    tracker = PathTracker(path)
    tracker.update(12.0, 1.0, 0.3)
    assert tracker.update(12.0, 1.0, 0.3).segment_index == 1
    err = tracker.update(2.0, 0.0, 0.0)  # back on the first line's stretch
    assert err.segment_index == 1 and err.progress >= 10.0


def test_nominal_ratio_is_the_kinematic_ratio_of_the_turn():
    # a vehicle turning on radius R with gauge B has V_r / V_l = (R + B/2) / (R - B/2)
    for radius in (8.0, -8.0, 30.0):
        omega = 0.5 / radius
        assert nominal_ratio(radius, 4.0) == pytest.approx(
            (omega * (radius + 2.0)) / (omega * (radius - 2.0)))
    assert nominal_ratio(0.0, 4.0) == 1.0
    with pytest.raises(ParameterError, match="'radius'"):
        nominal_ratio(1.5, 4.0)
    with pytest.raises(ParameterError, match="'yaw'"):
        PathTracker(line_then_left_arc()).update(0.0, 0.0, float("nan"))


@pytest.mark.parametrize(("x", "preview", "expected"), [
    (9.5, 1.0, 5.0),   # 0.5 m before the arc: the preview already reads it
    (9.5, 0.3, 0.0),   # 0.2 m short of it: still the line
    (8.0, 0.0, 0.0),   # no preview: the segment the vehicle is on
    (9.99, 0.0, 0.0),
])
def test_radius_ahead_is_the_radius_preview_distance_along_the_path(x, preview, expected):
    err = PathTracker(line_then_left_arc(), preview_distance=preview).update(x, 0.3, 0.0)
    assert err.segment_index == 0 and err.radius == 0.0
    assert err.radius_ahead == expected


def drive_to(tracker, path, s_end):
    """The tracking error at path distance s_end, driven there along the path (the tracker
    only moves forward)."""
    for s in np.append(np.arange(0.0, s_end, 0.5), s_end):
        err = tracker.update(*path.point_at(s), path.heading_at(s))
    return err


def test_radius_ahead_near_the_end_of_a_segment_and_of_the_path():
    path = line_then_left_arc()
    err = drive_to(PathTracker(path, preview_distance=0.2), path, path.starts[2] - 0.5)
    assert (err.segment_index, err.radius, err.radius_ahead) == (1, 5.0, 5.0)
    err = drive_to(PathTracker(path, preview_distance=1.0), path, path.starts[2] - 0.5)
    assert (err.segment_index, err.radius, err.radius_ahead) == (1, 5.0, 0.0)
    err = drive_to(PathTracker(path, preview_distance=5.0), path, path.length - 0.2)
    assert (err.segment_index, err.radius_ahead) == (2, 0.0)  # clamped to the last segment


def test_negative_preview_is_refused_by_name():
    with pytest.raises(ParameterError, match="'preview_distance'"):
        PathTracker(line_then_left_arc(), preview_distance=-1.0)
