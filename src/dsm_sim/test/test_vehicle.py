"""Tracked vehicle on sediment: closed forms, symmetry, turning kinematics (eqs. 11-12),
force balance, step-size stability, validation and divergence reporting."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.hydrodynamics import DragTableError
from dsm_sim.sediment import SedimentParams
from dsm_sim.validation import ParameterError
from dsm_sim.vehicle import TrackedVehicle
from dsm_sim.vehicle_params import VehicleParams

RISER = np.array([-7500.0, 0.0, 20000.0])  # paper Fig. 18: initial Fx, mean Fz


def bekker_sinkage(load, params, sed):
    area = 2 * params.track_width * params.contact_length
    return (load / (area * sed.modulus(params.track_width))) ** (1.0 / sed.n)


@pytest.fixture
def no_drag_table(tmp_path):
    path = tmp_path / "no_drag.csv"
    path.write_text("speed,turn_rate,c_x,c_y,c_n\n0,0,0,0,0\n")
    return str(path)


def drive(vehicle, seconds, dt=0.01, **inputs):
    for _ in range(round(seconds / dt)):
        vehicle.step(dt, **inputs)


def test_static_sinkage_loading_and_unloading_follow_the_closed_forms():
    params = VehicleParams(track_width=0.8, track_gauge=3.6, contact_length=5.0,
                           wet_weight=80.0e3, tow_point=(0.0, 0.0, 1.5))
    sed = SedimentParams()
    vehicle = TrackedVehicle(params, sed)
    out = vehicle.outputs()
    s0 = bekker_sinkage(80.0e3, params, sed)
    for track in (out.left, out.right):
        assert track.mean_sinkage == pytest.approx(s0, rel=3e-4)
        assert track.normal_force == pytest.approx(40.0e3, rel=1e-4)
    assert abs(vehicle.state.pitch) < 1e-9 and abs(vehicle.state.roll) < 1e-9
    # Bekker compaction resistance of a level track: b k z^(n+1) / (n+1)
    k = sed.modulus(params.track_width)
    assert out.left.compaction_resistance == pytest.approx(
        params.track_width * k * s0 ** (sed.n + 1) / (sed.n + 1), rel=1e-3)
    # extra vertical load over the centre: further down the loading curve
    drive(vehicle, 0.5, tow_force_world=[0.0, 0.0, -30.0e3])
    s1 = bekker_sinkage(110.0e3, params, sed)
    assert vehicle.outputs().left.mean_sinkage == pytest.approx(s1, rel=3e-4)
    # load removed at standstill: the soil springs back only along the 1 % unloading branch
    drive(vehicle, 0.5)
    s2 = s1 * (0.99 + 0.01 * 80.0 / 110.0)
    assert vehicle.outputs().right.mean_sinkage == pytest.approx(s2, rel=1e-5)
    assert vehicle.outputs().right.mean_sinkage > 1.3 * s0


def test_moving_on_renews_the_soil_memory(no_drag_table):
    params = VehicleParams(tow_point=(0.0, 0.0, 0.0), drag_source="handbook",
                           drag_table=no_drag_table)
    sed = SedimentParams()
    vehicle = TrackedVehicle(params, sed)
    drive(vehicle, 0.5, tow_force_world=[0.0, 0.0, -40.0e3])
    drive(vehicle, 0.5)
    assert vehicle.outputs().left.mean_sinkage > 1.5 * bekker_sinkage(params.wet_weight,
                                                                       params, sed)
    vehicle.set_track_command(0.5, 0.5)
    drive(vehicle, 120.0)  # ten track lengths of fresh soil
    assert vehicle.outputs().left.mean_sinkage == pytest.approx(
        bekker_sinkage(params.wet_weight, params, sed), rel=1e-3)


@pytest.mark.parametrize("yaw", [0.0, 0.7])
# the handbook's side force and yaw moment go as v|v| and square the lateral speed's
# round-off away; the CFD table's are linear in a small drift angle (its 15 deg values) and
# leave the heading within 1e-8 rad over the 100 s
@pytest.mark.parametrize(("source", "tolerance"), [("handbook", 1e-12), ("cfd", 1e-8)])
def test_equal_track_speeds_give_no_yaw_drift(yaw, source, tolerance):
    vehicle = TrackedVehicle(VehicleParams(drag_source=source), SedimentParams(), x=3.0,
                             y=-2.0, yaw=yaw)
    vehicle.set_track_command(0.5, 0.5)
    c, s = math.cos(yaw), math.sin(yaw)
    tow = np.array([c * RISER[0], s * RISER[0], RISER[2]])
    current = np.array([0.15 * c, 0.15 * s, 0.0])
    drive(vehicle, 100.0, tow_force_world=tow, current_world=current)
    x, y, _, roll, _, yaw_end = vehicle.pose
    assert abs(yaw_end - yaw) < tolerance
    assert abs(roll) < tolerance
    cross_track = -(x - 3.0) * s + (y + 2.0) * c
    assert abs(cross_track) < 1e3 * tolerance
    assert (x - 3.0) * c + (y + 2.0) * s > 45.0  # it did drive


def fit_circle(xy):
    """Algebraic least-squares circle: x^2 + y^2 + D x + E y + F = 0."""
    a = np.column_stack([xy[:, 0], xy[:, 1], np.ones(len(xy))])
    d, e, f = np.linalg.lstsq(a, -(xy ** 2).sum(axis=1), rcond=None)[0]
    return math.sqrt(d * d / 4 + e * e / 4 - f)


@pytest.mark.parametrize("ratio", [1.2, 1.5])
def test_turn_radius_agrees_with_slip_corrected_kinematics(ratio):
    params = VehicleParams()
    vehicle = TrackedVehicle(params, SedimentParams())
    speed = 0.5
    v_right, v_left = 2 * ratio / (ratio + 1) * speed, 2 / (ratio + 1) * speed  # eq. (12)
    vehicle.set_track_command(v_left, v_right)
    drive(vehicle, 100.0)
    path = []
    for _ in range(60):
        drive(vehicle, 1.0)
        path.append(vehicle.pose[:2])
    out = vehicle.outputs()
    assert vehicle.yaw_rate > 0.0  # i = V_r / V_l > 1 turns left
    ground_l = out.left.track_speed * (1 - out.left.slip)
    ground_r = out.right.track_speed * (1 - out.right.slip)
    slip_corrected = 0.5 * params.track_gauge * (ground_r + ground_l) / (ground_r - ground_l)
    no_slip = 0.5 * params.track_gauge * (ratio + 1) / (ratio - 1)
    radius = fit_circle(np.array(path))
    # Stated tolerance 2 %: eqs. (11)-(12) with slip-corrected track speeds leave out the
    # side-slip v, which widens the path by about (v/u)^2 / 2 (0.8 % at R = 10 m).
    assert radius == pytest.approx(slip_corrected, rel=0.02)
    u, v = out.velocity_body[:2]
    assert radius == pytest.approx(math.hypot(u, v) / vehicle.yaw_rate, rel=5e-3)
    assert radius > no_slip  # skid steering: slip widens the turn


def test_traction_balances_resistance_at_steady_speed():
    vehicle = TrackedVehicle(VehicleParams(), SedimentParams())
    vehicle.set_track_command(0.5, 0.5)
    drive(vehicle, 90.0, tow_force_world=RISER, current_world=[-0.15, 0.0, 0.0])
    out = vehicle.outputs()
    traction = out.left.traction + out.right.traction
    resistance = (-out.fluid_force[0] - out.tow_force[0] + out.left.compaction_resistance
                  + out.right.compaction_resistance)
    assert resistance > 9.0e3
    assert traction == pytest.approx(resistance, rel=0.01)
    assert 0.0 < out.left.slip < 0.25


def test_shear_damping_stops_the_vehicle_and_leaves_steady_motion_unchanged():
    steady = []
    for damping in (0.0, 0.03):
        vehicle = TrackedVehicle(VehicleParams(), SedimentParams(shear_damping_time=damping))
        vehicle.set_track_command(0.5, 0.5)
        drive(vehicle, 80.0, tow_force_world=RISER)
        out = vehicle.outputs()
        steady.append((vehicle.state.u, out.left.slip, out.left.traction))
        vehicle.set_track_command(0.0, 0.0)
        drive(vehicle, 19.0, tow_force_world=RISER)
        ringing = 0.0
        for _ in range(100):  # largest speed over the 20th second
            vehicle.step(0.01, tow_force_world=RISER)
            ringing = max(ringing, abs(vehicle.state.u))
        if damping > 0.0:
            assert ringing < 1e-6  # at rest on the soil's shear stiffness
        else:
            assert ringing > 1e-3  # without it the vehicle keeps ringing
    np.testing.assert_allclose(steady[0], steady[1], rtol=1e-5)


def test_stable_and_consistent_at_10_and_20_ms():
    finals = []
    for dt in (0.01, 0.02):
        vehicle = TrackedVehicle(VehicleParams(), SedimentParams())
        vehicle.set_track_command(0.45, 0.55)
        drive(vehicle, 60.0, dt=dt, tow_force_world=RISER, current_world=[0.1, 0.05, 0.0])
        finals.append((*vehicle.pose, vehicle.outputs().left.slip))
    a, b = np.array(finals)
    np.testing.assert_allclose(a[:2], b[:2], atol=0.02)       # x, y within 2 cm
    np.testing.assert_allclose(a[5], b[5], atol=1e-3)         # heading
    np.testing.assert_allclose(a[6], b[6], atol=2e-3)         # slip


def test_tow_point_kinematics_match_finite_differences():
    vehicle = TrackedVehicle(VehicleParams(), SedimentParams(), yaw=math.pi / 2)
    assert vehicle.tow_point_world()[:2] == pytest.approx([0.0, -4.65], abs=1e-6)
    vehicle.set_track_command(0.3, 0.6)
    drive(vehicle, 20.0)
    before = vehicle.tow_point_world()
    velocity = vehicle.tow_point_velocity_world()
    vehicle.step(0.001)
    np.testing.assert_allclose((vehicle.tow_point_world() - before)[:2] / 0.001,
                               velocity[:2], rtol=2e-3, atol=1e-5)


def test_riser_force_at_the_rear_pitches_the_nose_down():
    vehicle = TrackedVehicle(VehicleParams(), SedimentParams())
    drive(vehicle, 1.0, tow_force_world=[0.0, 0.0, 20.0e3])
    assert vehicle.state.pitch > 0.0  # REP-103: positive pitch is nose down
    out = vehicle.outputs()
    assert out.soil_force[2] == pytest.approx(VehicleParams().wet_weight - 20.0e3, rel=1e-4)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"mass": -1.0}, "vehicle.mass"),
    ({"wet_weight": 0.0}, "vehicle.wet_weight"),
    ({"track_width": float("inf")}, "vehicle.track_width"),
    ({"elements_per_track": 1}, "vehicle.elements_per_track"),
    ({"elements_per_track": 20.5}, "vehicle.elements_per_track"),
    ({"track_gauge": 1.0}, "vehicle.track_gauge"),
    ({"track_gauge": 4.5}, "vehicle.track_gauge"),
    ({"contact_length": 10.0}, "vehicle.contact_length"),
    ({"cg_height": 4.0}, "vehicle.cg_height"),
    ({"drive_time_constant": 0.0}, "vehicle.drive_time_constant"),
    ({"added_mass_surge": -5.0}, "vehicle.added_mass_surge"),
    ({"tow_point": (1.0, 2.0)}, "vehicle.tow_point"),
    ({"tow_point": (1.0, "a", 2.0)}, r"vehicle.tow_point\[1\]"),
    ({"drag_table": 3}, "vehicle.drag_table"),
    ({"drag_source": "openfoam"}, r"vehicle\.drag_source' must be one of handbook, cfd"),
    ({"cfd_turning_table": 1.5}, "vehicle.cfd_turning_table"),
    ({"drag_table": "hoerner.csv"},
     r"'vehicle\.drag_table' is set but 'vehicle\.drag_source' is 'cfd', which does not"),
    ({"drag_source": "handbook", "cfd_drag_table": "cfd.csv"},
     r"'vehicle\.cfd_drag_table' is set but 'vehicle\.drag_source' is 'handbook'"),
])
def test_rejects_non_physical_parameters_naming_them(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        VehicleParams(**kwargs)


def test_from_dict_accepts_flat_nested_dotted_and_rejects_unknown():
    params = VehicleParams.from_dict({"vehicle": {"mass": 30.0e3, "tow_point": [-4.0, 0, 1]},
                                      "vehicle.track_width": 1.0, "height": 2.8})
    assert (params.mass, params.track_width, params.height) == (30.0e3, 1.0, 2.8)
    assert params.tow_point == (-4.0, 0.0, 1.0)
    assert VehicleParams.from_dict({"drag_table": ""}).drag_table is None
    assert VehicleParams.from_dict({"cfd_drag_table": ""}).cfd_drag_table is None
    with pytest.raises(ParameterError, match=r"vehicle\.wheel_radius"):
        VehicleParams.from_dict({"vehicle": {"wheel_radius": 0.4}})


def test_bad_drag_table_file_is_named(tmp_path):
    bad = tmp_path / "cfd_results.csv"
    bad.write_text("speed,turn_rate,c_x\n0,0,1\n")
    with pytest.raises(DragTableError, match=r"cfd_results\.csv"):
        TrackedVehicle(VehicleParams(drag_source="handbook", drag_table=str(bad)),
                       SedimentParams())


def test_bad_step_inputs_are_named():
    vehicle = TrackedVehicle(VehicleParams(), SedimentParams())
    for dt in (0.0, -0.01, 1.0, float("nan")):
        with pytest.raises(ParameterError, match="'dt'"):
            vehicle.step(dt)
    with pytest.raises(ParameterError, match="tow_force_world"):
        vehicle.step(0.01, tow_force_world=[1.0, 2.0])
    with pytest.raises(ParameterError, match="current_world"):
        vehicle.step(0.01, current_world=[0.0, float("nan"), 0.0])
    with pytest.raises(ParameterError, match="left track command"):
        vehicle.set_track_command(float("nan"), 0.5)


def test_lift_off_is_reported_as_divergence():
    vehicle = TrackedVehicle(VehicleParams(), SedimentParams())
    with pytest.raises(PhysicsDivergenceError) as err:
        vehicle.step(0.01, tow_force_world=[0.0, 0.0, 2.0e5])
    assert err.value.subsystem == "vehicle"
    assert "lift-off" in err.value.detail


def test_config_file_holds_the_library_defaults():
    config = Path(__file__).resolve().parents[3] / "config" / "vehicle.yaml"
    section = yaml.safe_load(config.read_text())["sim"]["ros__parameters"]
    assert VehicleParams.from_dict({"vehicle": section["vehicle"]}) == VehicleParams()
    assert SedimentParams.from_dict({"sediment": section["sediment"]}) == SedimentParams()


@pytest.mark.parametrize('compiled', [True, False])
def test_track_outputs_are_those_of_outputs(compiled):
    vehicle = TrackedVehicle(VehicleParams(), SedimentParams(), compiled=compiled)
    vehicle.set_track_command(0.6, 0.4)
    drive(vehicle, 2.0)
    out = vehicle.outputs()
    assert vehicle.track_outputs() == (out.left, out.right)
    assert out.left.traction != out.right.traction  # a turn: two different tracks


def test_a_missing_cfd_table_is_named(tmp_path):
    params = VehicleParams(drag_source="cfd", cfd_drag_table=str(tmp_path / "none.csv"))
    with pytest.raises(DragTableError, match=r"drag table '.*none\.csv': cannot read"):
        TrackedVehicle(params, SedimentParams())
