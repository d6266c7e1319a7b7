"""Steady drawbar pull of the simulated vehicle against eq. (2) integrated over the contact.

The vehicle drives both tracks at 0.5 m/s and pulls a carriage that moves at the ground
speed of the slip under test, through a spring and damper at the centre of the contact
plane (so the pull loads no track more than the other). In steady slip i the shear
displacement is j = i x along the patch (eq. 3), so each track's traction is
b tau_max int_0^L tau(i x) / tau_max dx with eq. (2) for the ratio; it is computed here by
adaptive quadrature of eq. (2) as printed, independently of the simulator's stations.
"""

import math

import pytest
from scipy.integrate import quad

from dsm_sim.sediment import SedimentParams
from dsm_sim.vehicle import TrackedVehicle
from dsm_sim.vehicle_params import VehicleParams

TRACK_SPEED = 0.5  # m/s
CARRIAGE_STIFFNESS = 1.0e7  # N/m: 3 mm of stretch for the largest pull
CARRIAGE_DAMPING = 7.3e5  # N s/m, about half of critical on the vehicle's 53 t
RUN_UP = 10.0  # s driving free before the carriage is hooked on


def eq2_ratio(j: float, k_omega: float, k_r: float) -> float:
    """tau / tau_max of eq. (2) at shear displacement j >= 0."""
    hump = 1.0 / (k_r * (1.0 - math.exp(-1.0))) - 1.0
    return k_r * (1.0 + hump * math.exp(1.0 - j / k_omega)) * (1.0 - math.exp(-j / k_omega))


def integrated_traction(slip: float, params: VehicleParams, sed: SedimentParams) -> float:
    """Both tracks' thrust: 2 b tau_max int_0^L eq2(i x) dx, tau_max = c + p tan(phi)."""
    length, width = params.contact_length, params.track_width
    pressure = params.wet_weight / (2.0 * width * length)
    tau_max = sed.c + pressure * math.tan(math.radians(sed.phi))
    integral, _ = quad(lambda x: eq2_ratio(slip * x, sed.K_omega, sed.K_r), 0.0, length,
                       limit=200)
    return 2.0 * width * tau_max * integral


@pytest.fixture
def no_drag_table(tmp_path):
    path = tmp_path / "no_drag.csv"
    path.write_text("speed,turn_rate,c_x,c_y,c_n\n0,0,0,0,0\n")
    return str(path)


@pytest.mark.parametrize("slip", [0.002, 0.005, 0.0085, 0.02, 0.05, 0.1, 0.2])
def test_steady_drawbar_pull_is_eq2_integrated_over_the_contact(slip, no_drag_table):
    params = VehicleParams(tow_point=(0.0, 0.0, 0.0), drag_source="handbook",
                           drag_table=no_drag_table)
    sed = SedimentParams()
    vehicle = TrackedVehicle(params, sed)
    vehicle.set_track_command(TRACK_SPEED, TRACK_SPEED)
    carriage_speed = TRACK_SPEED * (1.0 - slip)
    dt = 0.01
    for _ in range(round(RUN_UP / dt)):
        vehicle.step(dt)
    carriage, pull = vehicle.state.x, 0.0
    for _ in range(round(120.0 / dt)):  # 10 passes of the contact under the rearmost station
        carriage += carriage_speed * dt
        pull = (CARRIAGE_STIFFNESS * (vehicle.state.x - carriage)
                + CARRIAGE_DAMPING * (vehicle.state.u - carriage_speed))
        vehicle.step(dt, tow_force_world=[-pull, 0.0, 0.0])
    out = vehicle.outputs()
    assert out.left.slip == pytest.approx(slip, rel=0.01)
    assert out.right.slip == pytest.approx(out.left.slip, rel=1e-9)
    expected = integrated_traction(out.left.slip, params, sed)
    assert out.left.traction + out.right.traction == pytest.approx(expected, rel=0.02)
    # the drawbar pull is the thrust less the rut-making (compaction) resistance
    compaction = out.left.compaction_resistance + out.right.compaction_resistance
    assert compaction < 0.02 * expected
    assert pull == pytest.approx(expected - compaction, rel=0.02)
