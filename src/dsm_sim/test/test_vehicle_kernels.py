"""The compiled vehicle kernels against the numpy reference: the same drive, step by step."""

import numpy as np

from dsm_sim.sediment import SedimentParams
from dsm_sim.vehicle import TrackedVehicle
from dsm_sim.vehicle_params import VehicleParams


def test_compiled_vehicle_steps_like_the_numpy_reference():
    """Straight, a turn, a reversal and a lifting riser force: pose, velocities, shear
    displacements, soil memory and every output agree to round-off."""
    vehicles = [TrackedVehicle(VehicleParams(), SedimentParams(), compiled=c)
                for c in (False, True)]
    current = np.array([0.15, 0.05, 0.0])
    for k in range(1500):
        t = 0.01 * k
        left, right = (0.5, 0.5) if t < 5.0 else (0.35, 0.6) if t < 10.0 else (-0.3, -0.2)
        force = np.array([-7500.0 + 300.0 * np.sin(t), 2000.0 * np.cos(0.5 * t),
                          15000.0 + 8000.0 * np.sin(0.3 * t)])
        for vehicle in vehicles:
            vehicle.set_track_command(left, right)
            vehicle.step(0.01, tow_force_world=force, current_world=current)
    ref, new = vehicles
    assert np.allclose(ref.pose, new.pose, rtol=1e-9, atol=1e-9)
    for name in ("u", "v", "r"):
        assert abs(getattr(ref.state, name) - getattr(new.state, name)) < 1e-9
    assert np.allclose(ref.state.j, new.state.j, rtol=1e-7, atol=1e-10)
    assert np.allclose(ref.state.z_max, new.state.z_max, rtol=1e-9, atol=1e-12)
    a, b = ref.outputs(), new.outputs()
    for name in ("soil_force", "fluid_force", "tow_force", "sinkage", "normal_force",
                 "shear_force_long", "shear_force_lat"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.allclose(x, y, rtol=1e-6, atol=1e-6 * np.abs(x).max()), name
    for side in ("left", "right"):
        ta, tb = getattr(a, side), getattr(b, side)
        assert abs(ta.compaction_resistance - tb.compaction_resistance) < 1e-6 * abs(
            ta.compaction_resistance) + 1e-9
        assert abs(ta.traction - tb.traction) < 1e-6 * abs(ta.normal_force)
