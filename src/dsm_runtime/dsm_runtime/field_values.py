"""Message field values in the form the runtime in use takes fastest; the same values on both.

rosidl's classes (rclpy) hold a float64[] field as an ``array.array('d')``, copied as one
buffer from another one but element by element from any other sequence, a numpy array too;
the built-in classes keep a float64 numpy array as it is. rosidl's constructors take keywords
only; the built-in ones take positions too, which skips the keyword handling.
"""

from __future__ import annotations

import array
from typing import Any

import numpy as np

from dsm_runtime.ros import RUNTIME, msgs

KEYWORDS_ONLY = RUNTIME == 'rclpy'
Point = msgs.geometry_msgs.Point


def float64_sequence(values: Any) -> Any:
    """The value of a float64[] field holding ``values`` (a numpy array or a sequence)."""
    data = np.asarray(values, dtype=np.float64)
    return array.array('d', data.tobytes()) if KEYWORDS_ONLY else data


def points(xyz: Any) -> list[Any]:
    """A geometry_msgs/Point of each row of an (n, 3) array (or nested sequence)."""
    rows = np.asarray(xyz, dtype=np.float64).reshape(-1, 3).tolist()
    if KEYWORDS_ONLY:
        return [Point(x=x, y=y, z=z) for x, y, z in rows]
    return [Point(x, y, z) for x, y, z in rows]
