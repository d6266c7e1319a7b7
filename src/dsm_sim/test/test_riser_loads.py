"""Current profile, sea state, Morison drag and eq.-(10) slurry friction (the waves:
test_waves.py)."""

import math

import numpy as np
import pytest

from dsm_sim.riser.loads import (
    CurrentProfile,
    SeaState,
    morison_drag,
    slurry_friction_per_length,
)


def test_current_profile_matches_parameters_md():
    c = CurrentProfile()
    z = np.array([0.0, -200.0, -500.0, -1000.0, -1200.0])
    assert np.allclose(c.speed(z), [0.772, 0.193, 0.150, 0.150, 0.150], atol=1e-3)
    v = CurrentProfile(direction_deg=90.0).velocity(np.array([0.0]))
    assert np.allclose(v, [[0.0, 0.772, 0.0]], atol=1e-12)


def test_current_at_one_depth_is_the_profile_to_the_bit():
    rng = np.random.default_rng(3)
    depths = np.concatenate([rng.uniform(-1100.0, 50.0, 500), [0.0, -1000.0, -999.9]])
    for c in (CurrentProfile(), CurrentProfile(direction_deg=37.0, exponent=3.3)):
        for z in depths:
            assert c.velocity_at(float(z)) == tuple(c.velocity(np.array([z]))[0].tolist())


def test_sea_state_without_waves_is_the_current():
    sea = SeaState(CurrentProfile())
    v, a = sea.kinematics(np.array([[0.0, 0.0, -200.0]]), 3.0)
    assert np.allclose(v, [[0.193, 0.0, 0.0]], atol=1e-3) and np.all(a == 0.0)


def test_morison_drag_splits_normal_and_tangential_parts():
    axis = np.array([[0.0, 0.0, 1.0]])
    u = np.array([[3.0, 4.0, -2.0]])
    f = morison_drag(u, axis, np.array([2.0]), np.array([0.5]))
    assert np.allclose(f, [[2.0 * 5.0 * 3.0, 2.0 * 5.0 * 4.0, -0.5 * 2.0 * 2.0]])


def test_slurry_friction_eq_10():
    f, rho, v, d = 0.02, 1150.0, 4.0, 0.15
    expected = 1.06984 * 0.5 * (f / d) * rho * v**2 * math.pi * d**2 / 4
    assert slurry_friction_per_length(f, rho, v, d) == pytest.approx(expected)
    assert slurry_friction_per_length(f, rho, v, d) == pytest.approx(23.2, rel=1e-2)
