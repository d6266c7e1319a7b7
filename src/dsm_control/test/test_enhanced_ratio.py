"""Enhanced ratio controller (curvature feed-forward yaw-rate law): the kinematics of its
track speeds against an independent computation, the closed loop on the kinematic vehicle,
and the mode parameter."""

import math

import numpy as np
import pytest

from dsm_control.kinematic import (
    KinematicTrackedVehicle,
    KinematicVehicleParams,
    KinematicVehicleState,
)
from dsm_control.path import KeyholePath, PathParams
from dsm_control.ratio import CurvatureFeedforwardRatioController, RatioControllerParams
from dsm_control.speed import FuzzySpeedController
from dsm_control.tracking import PathTracker
from dsm_control.validation import ParameterError

ENHANCED = RatioControllerParams(controller_mode="enhanced")


@pytest.mark.parametrize(("e", "alpha", "speed", "radius"), [
    (0.0, 0.0, 0.5, 0.0), (0.3, -0.1, 0.5, 8.0), (-0.2, 0.05, 0.4, -8.0),
    (0.05, 0.02, 0.5, 0.0), (0.0, 0.0, 0.5, 12.0),
])
def test_track_speeds_turn_at_the_commanded_yaw_rate(e, alpha, speed, radius):
    p = ENHANCED
    dt = 0.1
    controller = CurvatureFeedforwardRatioController(p)
    ratio = controller.update(e, alpha, dt, speed, radius)
    left, right = controller.track_speeds(speed, ratio)
    # independently: the rigid-body kinematics of two tracks B apart
    kappa = 0.0 if radius == 0.0 else 1.0 / radius
    omega = speed * (kappa - p.enhanced_lateral_gain * e
                     - p.enhanced_heading_gain * math.sin(alpha)
                     - p.enhanced_integral_gain * e * dt)
    assert (right - left) / p.track_gauge == pytest.approx(omega, abs=1e-12)
    assert 0.5 * (left + right) == pytest.approx(speed, abs=1e-12)


def test_on_an_arc_without_error_the_ratio_is_the_nominal_one():
    controller = CurvatureFeedforwardRatioController(ENHANCED)
    ratio = controller.update(0.0, 0.0, 0.1, 0.5, 8.0)
    assert ratio == pytest.approx((8.0 + 2.0) / (8.0 - 2.0))  # eq. 15's (R + B/2)/(R - B/2)


def test_integral_is_bounded():
    controller = CurvatureFeedforwardRatioController(ENHANCED)
    for _ in range(10000):
        controller.update(1.0, 0.0, 0.1, 0.5, 0.0)
    p = ENHANCED
    assert p.enhanced_integral_gain * controller.integral == pytest.approx(
        p.enhanced_integral_limit)


def test_ratio_stays_within_the_turn_radius_bounds():
    controller = CurvatureFeedforwardRatioController(ENHANCED)
    ratio = controller.update(-5.0, 0.5, 0.1, 0.5, 4.5)
    assert ratio == pytest.approx(controller.ratio_max)
    assert controller.update(5.0, -0.5, 0.1, 0.5, -4.5) == pytest.approx(controller.ratio_min)


def test_unknown_mode_is_refused_by_name():
    with pytest.raises(ParameterError, match="'controller_mode'"):
        RatioControllerParams(controller_mode="mpc")


@pytest.mark.parametrize("seed, mean_slip", [(1, (0.12, 0.06)), (2, (0.06, 0.13))])
def test_closed_loop_over_the_keyhole_path(seed, mean_slip):
    """The conditions of test_closed_loop.py (slip 5-15 %, heading disturbance, 0.6 m and
    0.15 rad off at the start): after the first 20 m the deviation stays under 0.1 m. The
    curvature preview is the distance this vehicle covers in its drive lag (0.5 s at
    0.5 m/s); the simulated vehicle's yaw lags for longer (1 m, doc/control.md)."""
    speed_ctl = FuzzySpeedController()
    controller = CurvatureFeedforwardRatioController(ENHANCED)
    path = KeyholePath.from_params(PathParams())
    tracker = PathTracker(path, track_gauge=4.0, preview_distance=0.25)
    vehicle = KinematicTrackedVehicle(KinematicVehicleParams(drive_time_constant=0.5),
                                      KinematicVehicleState(x=0.0, y=-0.6, yaw=0.15))
    rng = np.random.default_rng(seed)
    slip = np.array(mean_slip)
    errors, progress = [], []
    t, dt = 0.0, 0.1
    while t < 2000.0:
        st = vehicle.state
        err = tracker.update(st.x, st.y, st.yaw)
        if err.finished:
            break
        speed = speed_ctl.compute(err.e, err.alpha)
        ratio = controller.update(err.e, err.alpha, dt, speed, err.radius_ahead)
        left, right = controller.track_speeds(speed, ratio)
        slip = np.clip(slip + 0.1 * (np.array(mean_slip) - slip)
                       + 0.01 * rng.standard_normal(2), 0.05, 0.15)
        disturbance = 0.004 * math.sin(2.0 * math.pi * t / 90.0) + 0.002 * rng.standard_normal()
        vehicle.step(left, right, dt, slip[0], slip[1], disturbance)
        errors.append(err.e)
        progress.append(err.progress)
        t += dt
    assert err.finished
    errors, progress = np.abs(errors), np.array(progress)
    assert errors[progress > 20.0].max() < 0.1
    assert errors.max() < 1.0
