"""Rotation algebra: quaternions of rotation matrices."""

import math

import numpy as np
import pytest

from dsm_sim.riser.rotation import exp_so3, quaternion_xyzw


@pytest.mark.parametrize('angle', [0.0, 0.3, 1.5, 3.0])
def test_quaternion_of_a_turn_about_z_is_the_half_angle(angle: float) -> None:
    c, s = math.cos(angle), math.sin(angle)
    r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    expected = [0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2)]
    assert quaternion_xyzw(r) == pytest.approx(expected, abs=1e-12)
    assert quaternion_xyzw(r[None])[0] == pytest.approx(expected, abs=1e-12)


def test_one_matrix_gives_what_the_stack_gives() -> None:
    rng = np.random.default_rng(7)
    stack = np.array([exp_so3(2.0 * rng.normal(size=3)) for _ in range(500)])
    one_by_one = np.array([quaternion_xyzw(r) for r in stack])
    assert np.array_equal(one_by_one, quaternion_xyzw(stack))
    assert np.allclose(np.linalg.norm(one_by_one, axis=1), 1.0)
    assert np.all(one_by_one[:, 3] >= 0.0)
