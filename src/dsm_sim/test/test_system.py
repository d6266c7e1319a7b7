"""The coupled vehicle-riser-vessel system."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dsm_sim.riser import RiserParams
from dsm_sim.sediment import SedimentParams
from dsm_sim.system import CouplingParams, MiningSystem
from dsm_sim.validation import ParameterError
from dsm_sim.vehicle_params import VehicleParams
from dsm_sim.vessel import VesselParams


@pytest.fixture(scope='module')
def system() -> MiningSystem:
    coupling = CouplingParams(initial_pose=(10.0, -5.0, 0.5), vessel_offset=(-120.0, 0.0))
    return MiningSystem(VehicleParams(), SedimentParams(), RiserParams(), VesselParams(),
                        coupling)


def test_initial_layout_follows_the_coupling_parameters(system: MiningSystem) -> None:
    s = system.snapshot()
    x, y, yaw = 10.0, -5.0, 0.5
    assert s.vehicle_position[:2] == pytest.approx([x, y])
    assert -1000.1 < s.vehicle_position[2] < -1000.0  # sunk a few mm into the seabed
    expected_vessel = [x - 120.0 * math.cos(yaw), y - 120.0 * math.sin(yaw)]
    assert s.vessel_position[:2] == pytest.approx(expected_vessel)
    # the riser ends at the vehicle's tow point, in the riser's world (seabed at -1000 m)
    tow = system.vehicle.tow_point_world() - [0.0, 0.0, 1000.0]
    assert np.linalg.norm(s.riser.joint_positions[-1] - tow) < 0.05


def test_body_frame_force_is_the_world_force_rotated(system: MiningSystem) -> None:
    s = system.snapshot()
    yaw = s.vehicle_rpy[2]
    f = s.riser.vehicle_force
    expected = [math.cos(yaw) * f[0] + math.sin(yaw) * f[1],
                -math.sin(yaw) * f[0] + math.cos(yaw) * f[1], f[2]]
    assert s.vehicle_force_body == pytest.approx(expected)


def test_a_towed_riser_sample_is_its_snapshot_s_numbers(system: MiningSystem) -> None:
    """``TowedRiser.sample`` records what ``snapshot`` gives: the riser's sample, the vessel's
    hang-off and attitude and the force in the vehicle's heading frame, to the bit."""
    towed = system.towed
    samples = towed.samples(2)
    towed.sample(samples, 1, 0.5)
    s = towed.snapshot(0.5)
    assert np.array_equal(samples.vehicle_force_body[1], s.vehicle_force_body)
    assert np.array_equal(samples.vessel_position[1], s.vessel_position)
    assert np.array_equal(samples.vessel_rpy[1], s.vessel_rpy)
    assert np.array_equal(samples.riser.tension[1], s.riser.tension)


def test_advance_hands_the_riser_force_to_the_vehicle(system: MiningSystem) -> None:
    system.set_commands(0.3, 0.3, *system.vessel.position()[:2])
    system.advance(1.0)
    s = system.snapshot()
    assert s.time == pytest.approx(1.0)
    assert s.vehicle_velocity_body[0] > 0.1  # driving forward
    # the vehicle's last step saw the riser force of the previous riser step; one riser
    # step later the two agree to within what 0.05 s of driving changes
    seen = system.vehicle.outputs().tow_force
    assert np.linalg.norm(seen - s.vehicle_force_body) < 0.2 * np.linalg.norm(seen) + 200.0


def test_span_must_be_whole_riser_steps(system: MiningSystem) -> None:
    with pytest.raises(ParameterError, match="'control_period'"):
        system.advance(0.07)


@pytest.mark.parametrize(('kwargs', 'name'), [
    ({'vehicle_dt': 0.02, 'riser_dt': 0.05}, 'riser_dt'),
    ({'initial_pose': (0.0, 0.0)}, 'initial_pose'),
    ({'vessel_offset': (float('nan'), 0.0)}, 'vessel_offset'),
    ({'vehicle_dt': -1.0}, 'vehicle_dt'),
])
def test_coupling_parameters_are_validated(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError, match=name):
        CouplingParams(**kwargs)


def test_towed_riser_reaches_a_far_reported_pose_without_a_jump() -> None:
    """Hardware in the loop: the tow point moved 1 m while the riser was not stepped (a late
    report); advance spreads the move over the steps and ends on the reported point."""
    from dsm_sim.system import TowedRiser

    tow = np.array([-4.65, 0.0, -998.5])
    towed = TowedRiser(RiserParams(), VesselParams(), (-124.65, 0.0, 0.0), tow, 0.05)
    moved = tow + np.array([1.0, 0.0, 0.0])
    towed.advance(40, moved)
    assert towed.time == pytest.approx(2.0)
    end = towed.riser.outputs().joint_positions[-1]
    assert np.linalg.norm(end - moved) < 0.05
    assert np.all(np.isfinite(towed.riser.vehicle_force()))
    with pytest.raises(ValueError, match='steps'):
        towed.advance(0, tow)


def test_a_layout_without_static_equilibrium_is_refused_naming_the_modules() -> None:
    """A riser whose statics fail (here: the Newton iterations cut to one) is refused at
    start with one line naming 'riser.modules' and the layout."""
    from dsm_sim.system import TowedRiser

    params = RiserParams.from_dict({"integrator": {"static_max_iterations": 1,
                                                   "static_tolerance": 1e-6}})
    tow = np.array([-4.65, 0.0, -998.5])
    with pytest.raises(ParameterError, match=r"'riser.modules' \(arc_position") as info:
        TowedRiser(params, VesselParams(), (-90.0, 0.0, 0.0), tow, 0.05)
    assert "\n" not in str(info.value)


@pytest.mark.slow
@pytest.mark.parametrize('limit, rings', [(None, False), (0.01, True)])
def test_the_hang_off_heaving_in_a_rough_sea_does_not_ring(monkeypatch, limit: float | None,
                                                           rings: bool) -> None:
    """The vessel in the rough scenario's sea (Hs 4 m, Tp 11 s, the shipped RAO) heaves the
    hang-off by about a metre: the top tension follows smoothly, by at most 15 kN from one
    0.1 s step to the next (4.6 kN with a fresh iteration matrix every step), with the
    iteration matrix refreshed once a body has turned by WAVE_ROTATION_LIMIT; at the calm
    sea's 0.01 rad the stale matrix rings (riser.md)."""
    import dataclasses

    from dsm_sim.riser import system as riser_system
    from dsm_sim.system import TowedRiser
    from dsm_sim.waves import WaveParams

    if limit is not None:
        monkeypatch.setattr(riser_system, 'WAVE_ROTATION_LIMIT', limit)
    base = RiserParams()
    sea = WaveParams(type='jonswap', hs=4.0, tp=11.0, direction_deg=165.0, spreading_s=10.0,
                     ramp_time=20.0)
    params = dataclasses.replace(base, ocean=dataclasses.replace(base.ocean, waves=sea))
    tow = np.array([-4.65, 0.0, -998.5])
    towed = TowedRiser(params, VesselParams(), (-124.65, 0.0, 0.0), tow, 0.1)
    heave, tension = [], []
    for _ in range(1500):
        towed.step(tow, np.zeros(3))
        heave.append(towed.vessel.position()[2])
        tension.append(towed.riser.outputs().top_tension)
    assert np.ptp(heave[300:]) > 1.0  # the sea does heave the hang-off
    jump = float(np.max(np.abs(np.diff(tension[300:]))))
    assert (jump > 15e3) is rings, f'largest step-to-step change {jump / 1e3:.1f} kN'
