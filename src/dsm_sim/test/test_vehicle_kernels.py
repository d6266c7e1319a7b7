"""The compiled vehicle step against the numpy reference: the same drive, step by step,
and the same errors."""

import math
import re

import numpy as np
import pytest

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.sediment import SedimentParams
from dsm_sim.vehicle import TrackedVehicle
from dsm_sim.vehicle_params import VehicleParams


def both(params=None, cls=TrackedVehicle):
    """The numpy reference and the compiled vehicle, side by side."""
    return [cls(params or VehicleParams(), SedimentParams(), compiled=c) for c in (False, True)]


def assert_same_state_and_outputs(ref, new):
    assert np.allclose(ref.pose, new.pose, rtol=1e-9, atol=1e-9)
    for name in ("u", "v", "r", "time"):
        assert abs(getattr(ref.state, name) - getattr(new.state, name)) < 1e-9
    assert np.allclose(ref.state.track_speed, new.state.track_speed, rtol=0.0, atol=1e-12)
    assert np.allclose(ref.state.j, new.state.j, rtol=1e-7, atol=1e-10)
    assert np.allclose(ref.state.z_max, new.state.z_max, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(ref.tow_point_world(), new.tow_point_world(), atol=1e-9)
    np.testing.assert_allclose(ref.tow_point_velocity_world(), new.tow_point_velocity_world(),
                               atol=1e-9)
    a, b = ref.outputs(), new.outputs()
    for name in ("soil_force", "fluid_force", "tow_force", "sinkage", "normal_force",
                 "shear_force_long", "shear_force_lat"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.allclose(x, y, rtol=1e-6, atol=1e-6 * np.abs(x).max()), name
    for name in ("soil_yaw_moment", "fluid_yaw_torque", "tow_yaw_moment"):
        x, y = getattr(a, name), getattr(b, name)
        assert abs(x - y) <= 1e-6 * abs(x) + 1e-6, name
    for side in ("left", "right"):
        ta, tb = getattr(a, side), getattr(b, side)
        assert abs(ta.compaction_resistance - tb.compaction_resistance) < 1e-6 * abs(
            ta.compaction_resistance) + 1e-9
        assert abs(ta.traction - tb.traction) < 1e-6 * abs(ta.normal_force)
        assert abs(ta.slip - tb.slip) < 1e-9
        assert abs(ta.mean_sinkage - tb.mean_sinkage) < 1e-9


def cfd_tables(tmp_path):
    """Directional CFD tables (``DirectionalDragTable``) that vary with speed, direction
    and turn rate, so that every branch of the compiled lookup is exercised."""
    rows = [f"{v},{b},{-1.1 + 0.012 * b - 0.1 * v},{0.9 * math.sin(math.radians(b))},"
            f"{0.05 * math.sin(math.radians(2 * b)) * (1 + v)}"
            for v in (0.2, 0.6) for b in range(0, 181, 15)]
    drag = tmp_path / "cfd.csv"
    drag.write_text("speed,direction_deg,c_x,c_y,c_n\n" + "\n".join(rows) + "\n")
    turning = tmp_path / "turn.csv"
    turning.write_text("turn_rate,c_n\n0.0,0.2\n0.05,0.15\n0.3,0.12\n")
    return {"drag_source": "cfd", "cfd_drag_table": str(drag),
            "cfd_turning_table": str(turning)}


@pytest.mark.parametrize("source", ["handbook", "cfd"])
def test_compiled_vehicle_steps_like_the_numpy_reference(source, tmp_path):
    """Straight, a turn, a reversal and a lifting riser force, with either kind of drag
    table: pose, velocities, shear displacements, soil memory and every output agree to
    round-off."""
    vehicles = both(VehicleParams(**cfd_tables(tmp_path)) if source == "cfd" else None)
    assert_same_state_and_outputs(*vehicles)  # the initial settling
    current = np.array([0.15, 0.05, 0.0])
    for k in range(1500):
        t = 0.01 * k
        left, right = (0.5, 0.5) if t < 5.0 else (0.35, 0.6) if t < 10.0 else (-0.3, -0.2)
        force = np.array([-7500.0 + 300.0 * np.sin(t), 2000.0 * np.cos(0.5 * t),
                          15000.0 + 8000.0 * np.sin(0.3 * t)])
        for vehicle in vehicles:
            vehicle.set_track_command(left, right)
            vehicle.step(0.01, tow_force_world=force, current_world=current)
    assert_same_state_and_outputs(*vehicles)


def test_compiled_step_follows_the_numpy_reference_through_a_long_turn():
    """2000 steps (20 s) of a turn from rest under a swinging riser force and a cross
    current, given as lists one step and arrays the next: the state agrees at every
    100th step, and is published as Python floats."""
    vehicles = both()
    for k in range(2000):
        t = 0.01 * k
        force = [-7500.0 + 1500.0 * np.sin(0.7 * t), 3000.0 * np.sin(0.4 * t),
                 20000.0 + 5000.0 * np.cos(0.2 * t)]
        current = (0.1, -0.12, 0.01)
        if k % 2:
            force, current = np.array(force), np.array(current)
        for vehicle in vehicles:
            vehicle.set_track_command(0.4, 0.6)
            vehicle.step(0.01, tow_force_world=force, current_world=current)
        if k % 100 == 99:
            assert_same_state_and_outputs(*vehicles)
    new = vehicles[1]
    assert abs(new.state.yaw) > 0.5  # it did turn
    for name in ("x", "y", "z", "roll", "pitch", "yaw", "u", "v", "r", "time"):
        assert type(getattr(new.state, name)) is float, name
    assert all(type(speed) is float for speed in new.state.track_speed)


class OneIteration(TrackedVehicle):
    NEWTON_ITERATIONS = 1


class TiltIntolerant(TrackedVehicle):
    MAX_TILT = 1e-3


@pytest.mark.parametrize(("cls", "params", "force", "detail"), [
    (TrackedVehicle, {}, [0.0, 0.0, 2.0e5], r"lift-off at t=0\.000 s: net downward load"),
    # a lateral pull well past the last one with an equilibrium: at 150 kN, near that edge,
    # the numpy reference ended on one CPU with no contact and on another still iterating
    (TrackedVehicle, {}, [0.0, 3.0e5, 0.0], r"vertical equilibrium singular at t=0\.000 s"),
    (OneIteration, {}, [0.0, 0.0, 5.0e4], r"no vertical equilibrium at t=0\.000 s \(force "
     r"residual 1\.27e\+04 N after 1 iterations\)"),
    (TiltIntolerant, {}, [0.0, 0.0, 2.0e4], r"tipped over at t=0\.010 s: pitch=0\.00134 rad"),
    (TrackedVehicle, {"tow_point": (0.0, 0.0, 0.0), "drag_source": "handbook",
                      "drag_table": "NO_DRAG"},
     [5.0e6, 0.0, 0.0], r"runaway at t=0\.470 s: u=20\.1 m/s"),
])
def test_compiled_step_fails_with_the_numpy_reference_error(cls, params, force, detail,
                                                             tmp_path):
    if params.get("drag_table") == "NO_DRAG":
        path = tmp_path / "no_drag.csv"
        path.write_text("speed,turn_rate,c_x,c_y,c_n\n0,0,0,0,0\n")
        params = dict(params, drag_table=str(path))
    failures = []
    for vehicle in both(VehicleParams(**params), cls):
        vehicle.set_track_command(0.3, 0.5)
        with pytest.raises(PhysicsDivergenceError) as err:
            for _ in range(100):
                vehicle.step(0.01, tow_force_world=force)
        assert err.value.subsystem == "vehicle"
        assert re.match(detail, err.value.detail), err.value.detail
        failures.append((vehicle.state.time, err.value.detail.split(", roll")[0]))
    assert failures[0] == failures[1]


def lagged_steps(vehicle: TrackedVehicle, steps: int, target: np.ndarray, relax: float,
                 tow: np.ndarray) -> None:
    """What ``TrackedVehicle.advance`` stands for: the lag, then a step, ``steps`` times."""
    for _ in range(steps):
        tow += relax * (target - tow)
        vehicle.step(0.01, tow_force_world=tow, current_world=[0.1, 0.05, 0.0])


@pytest.mark.parametrize("compiled", [False, True])
def test_advance_is_its_loop_of_steps(compiled):
    looped, advanced = (TrackedVehicle(VehicleParams(), SedimentParams(), compiled=compiled)
                        for _ in range(2))
    tow_looped, tow_advanced = np.array([-3000.0, 500.0, 8000.0]), np.array(
        [-3000.0, 500.0, 8000.0])
    for k in range(30):
        target = np.array([-6000.0 + 100.0 * k, 2000.0 * math.sin(k), 9000.0])
        for vehicle in (looped, advanced):
            vehicle.set_track_command(0.45, 0.55 + 0.01 * k)
        lagged_steps(looped, 10, target, 0.1, tow_looped)
        advanced.advance(10, 0.01, tow_force_world=tow_advanced, tow_force_target=target,
                         relax=0.1, current_world=[0.1, 0.05, 0.0])
        assert tow_advanced.tolist() == tow_looped.tolist()
        assert advanced.pose == looped.pose and advanced.state.time == looped.state.time
        assert advanced.state.track_speed == looped.state.track_speed
        np.testing.assert_array_equal(advanced.state.z_max, looped.state.z_max)
    assert advanced.state.time == pytest.approx(3.0)


@pytest.mark.parametrize("compiled", [False, True])
def test_advance_fails_at_the_step_its_loop_fails(compiled):
    details = []
    for run in ("loop", "advance"):
        vehicle = TrackedVehicle(VehicleParams(), SedimentParams(), compiled=compiled)
        vehicle.set_track_command(0.3, 0.5)
        tow, target = np.zeros(3), np.array([0.0, 0.0, 2.0e5])  # lifts it in the lag
        with pytest.raises(PhysicsDivergenceError) as err:
            if run == "loop":
                lagged_steps(vehicle, 50, target, 0.05, tow)
            else:
                vehicle.advance(50, 0.01, tow_force_world=tow, tow_force_target=target,
                                relax=0.05, current_world=[0.1, 0.05, 0.0])
        details.append((err.value.detail, tow.tolist()))
    assert details[0] == details[1]  # the same error, the same force at the failed step
    assert 0.0 < details[0][1][2] < 0.5 * target[2]  # some steps into the lag
