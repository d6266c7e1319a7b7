"""Field values in each runtime's form: the same values, the same serialised message."""

from __future__ import annotations

import array

import numpy as np
import pytest

from dsm_runtime import field_values
from dsm_runtime.geometry import floats, set_point
from dsm_runtime.messages import get_message, serialize

Point = get_message('geometry_msgs/msg/Point')
RiserState = get_message('dsm_interfaces/msg/RiserState')
XYZ = np.array([[1.5, -2.25, 3.0], [0.1, 0.2, 0.3]])


@pytest.fixture(params=[False, True], ids=['positional', 'keywords'])
def keywords_only(request, monkeypatch) -> bool:
    """Both forms on the built-in classes: rclpy's (keywords, array.array) and theirs."""
    monkeypatch.setattr(field_values, 'KEYWORDS_ONLY', request.param)
    return request.param


def test_floats_of_an_array_and_of_a_sequence() -> None:
    assert floats(np.array([1.0, 2.5])) == [1.0, 2.5]
    values = floats((np.float64(0.1), 2, np.float32(0.5)))
    assert values == [0.1, 2.0, 0.5] and all(type(v) is float for v in values)
    p = Point()
    set_point(p, np.array([4.0, 5.0, 6.0]))
    assert (p.x, p.y, p.z) == (4.0, 5.0, 6.0) and type(p.x) is float
    with pytest.raises(ValueError):
        set_point(p, (1.0, 2.0))


def test_float64_sequence_keeps_every_value(keywords_only: bool) -> None:
    values = np.array([0.1, -1e300, 5.0, np.inf])
    converted = field_values.float64_sequence(values)
    assert isinstance(converted, array.array if keywords_only else np.ndarray)
    assert list(converted) == values.tolist()
    if not keywords_only:
        assert converted is values  # stored as is, no copy
    assert list(field_values.float64_sequence([1, 2.5])) == [1.0, 2.5]
    assert list(field_values.float64_sequence(np.arange(3, dtype=np.float32))) == [0, 1, 2]


def test_points_of_the_rows(keywords_only: bool) -> None:
    points = field_values.points(XYZ)
    assert [(p.x, p.y, p.z) for p in points] == [tuple(row) for row in XYZ.tolist()]
    assert all(type(p.x) is float for p in points)
    assert field_values.points(np.zeros((0, 3))) == []
    assert field_values.points([(1.0, 2.0, 3.0)]) == [Point(x=1.0, y=2.0, z=3.0)]


def test_a_message_serialises_the_same_in_either_form(monkeypatch) -> None:
    def message(keywords: bool) -> bytes:
        monkeypatch.setattr(field_values, 'KEYWORDS_ONLY', keywords)
        msg = RiserState()
        msg.tension = field_values.float64_sequence(np.array([1.0, 2.0, 3.5]))
        msg.module_positions = field_values.points(XYZ)
        return serialize(msg)

    assert message(True) == message(False)
