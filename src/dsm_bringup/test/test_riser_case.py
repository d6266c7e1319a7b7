"""The riser case (`kind: riser`): the same metrics as the full graph for the same sea and the
same vehicle motion; its parameters, motions and failures."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dsm_bringup.analysis import analyze_bag
from dsm_bringup.config_files import CONFIG_FILES, default_config_dir
from dsm_bringup.sweep.case import CaseSpec, code_version, run_case
from dsm_bringup.sweep.results import flatten_metrics, metric_names
from dsm_bringup.sweep.riser_case import run_riser_case
from dsm_bringup.sweep.riser_motion import HeldMotion, Layout, PathMotion, recorded_motion
from dsm_bringup.sweep.riser_params import RiserCaseError, case_parameters

BIN = Path(sys.executable).parent
SEA = Path(__file__).resolve().parents[3] / 'config' / 'scenarios' / 'moderate.yaml'
RAMP = {'sim.riser.ocean.waves.ramp_time': 10.0}


def files(*extra: Path) -> list[Path]:
    directory = default_config_dir()
    return [directory / name for name in CONFIG_FILES] + list(extra)


@pytest.fixture(scope='module')
def mission_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """60 s of the mission in the moderate sea (ramp 10 s), every node, in process."""
    out = tmp_path_factory.mktemp('mission') / 'bag'
    result = subprocess.run(
        [str(BIN / 'dsm'), 'run', '--inprocess', '--duration', '60', '--config', str(SEA),
         '-p', 'sim.riser.ocean.waves.ramp_time:=10.0', '--out', str(out), '--no-analysis',
         '--quiet'], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    return out


@pytest.mark.slow
@pytest.mark.parametrize(('static_method', 'tolerance'), [('relaxation', 1e-4),
                                                          ('continuation', 5e-3)])
def test_the_riser_case_gives_the_full_graphs_metrics(mission_bag: Path, static_method: str,
                                                      tolerance: float) -> None:
    """The vehicle's motion and the vessel's set points of the mission replayed: every
    buffer, riser and vessel metric of `dsm analyze` of the mission's bag, within 1e-4 from
    the mission's static solution (relaxation; the tow point moves evenly within a control
    period instead of with the vehicle's dynamics: measured 1e-5 at most) and within 0.5 %
    from the riser case's own (continuation, to a tighter residual: the hose's soft modes on
    the frictionless seabed start 2.5 cm apart, measured 5e-4, and 0.6 % on the hose's least
    effective tension, 7 N of its 1.2 kN compression, held within 1 %)."""
    full = flatten_metrics(analyze_bag(mission_bag))
    run = run_riser_case(case_parameters(files(SEA), RAMP), str(mission_bag), 0.0,
                         static_method=static_method)
    assert run.divergence is None and run.periods == 600
    case = run.metrics()
    assert set(case) == set(metric_names('riser'))
    for name in case:
        if math.isnan(full[name]):
            assert math.isnan(case[name]), name
        else:
            rel = (2 * tolerance if static_method == 'continuation'
                   and name == 'riser.effective_tension_min_N' else tolerance)
            assert case[name] == pytest.approx(full[name], rel=rel, abs=1e-9), name
    assert case['vessel.hangoff_heave_range_m'] > 0.2  # the sea does move the vessel
    assert case['riser.top_tension_dynamic_amplification'] > 1.01


def test_parameters_come_from_the_files_and_the_overrides() -> None:
    params = case_parameters(files(SEA), {'sim.riser.ocean.waves.hs': 3.0,
                                          'speed_controller.speed_max': 0.4})
    assert params.riser.ocean.waves.hs == 3.0 and params.riser.ocean.waves.tp == 9.0
    assert params.speed == 0.4 and params.control_period == 0.1
    assert params.periods(600.0) == 6600  # the 60 s ramp of the moderate sea, then 600 s
    assert case_parameters(files(), {}).periods(600.0) == 6000  # calm: no ramp


@pytest.mark.parametrize('overrides, message', [
    ({'recorder.topics': ['/x']}, "'recorder.topics': a riser case reads the parameters of"),
    ({'sim.riser.ocean.waves.hss': 3.0}, "'sim.riser.ocean.waves.hss': not a parameter"),
    ({'sim.riser.ocean.waves.hs': 'high'}, "parameter 'riser.ocean.waves.hs' of node 'sim' "
                                           'expects double'),
    ({'sim.riser.ocean.waves.hs': -1.0}, "riser.ocean.waves.hs"),
    ({'sim.control_period': 0.0}, "parameter 'control_period' must be > 0"),
])
def test_bad_parameters_are_refused_by_name(overrides: dict, message: str) -> None:
    with pytest.raises(RiserCaseError, match=message.replace('.', r'\.')):
        case_parameters(files(), overrides)


def test_a_held_vehicle_and_the_vessel_keeping_station() -> None:
    params = case_parameters(files())
    layout = Layout(params)
    held = HeldMotion(layout)
    tow, yaw = held.tow(0)
    assert np.array_equal(held.tow(500)[0], tow) and yaw == 0.0
    # the tow point of the vehicle at rest on the seabed 1000 m down (sunk by centimetres)
    tx, ty, tz = params.vehicle.tow_point
    assert tow == pytest.approx([tx, ty, -1000.0 + tz], abs=0.1)
    run = run_riser_case(params, 'held', 5.0)
    assert run.periods == 50 and run.divergence is None
    m = run.metrics()
    assert m['vessel.speed_max_mps'] < 0.05  # on station
    assert m['vessel.hangoff_heave_max_m'] < 1e-3  # calm water


def test_the_path_motion_drives_the_key_hole_path_at_the_operating_speed() -> None:
    params = case_parameters(files())
    motion = PathMotion(Layout(params))
    assert motion.vehicle(0) == pytest.approx((0.0, 0.0, 0.0))
    x, y, yaw = motion.vehicle(100)  # 10 s at 0.5 m/s along the first lane
    assert (x, y, yaw) == pytest.approx((5.0, 0.0, 0.0))
    assert motion.vehicle(10**6)[:2] == pytest.approx(motion.path.point_at(motion.path.length))
    tow, _ = motion.tow(100)
    assert tow[0] == pytest.approx(5.0 + params.vehicle.tow_point[0], abs=0.05)
    run = run_riser_case(params, 'path', 5.0)
    assert run.divergence is None
    assert run.metrics()['riser.vehicle_force_x_initial_N'] > 0.0


def test_a_bag_without_the_vessel_set_points_is_refused(tmp_path: Path) -> None:
    from dsm_runtime import messages
    from dsm_runtime.bag import BagWriter

    with BagWriter(tmp_path / 'bag') as writer:
        odom = messages.get_message('nav_msgs/msg/Odometry')()
        handle = writer.add_topic('/vehicle/odom', 'nav_msgs/msg/Odometry')
        writer.write(handle, 0, messages.serialize(odom))
    with pytest.raises(RiserCaseError, match=r"motion bag '.*bag': fewer than two"):
        recorded_motion(tmp_path / 'bag', (0.0, 0.0, 0.0))
    with pytest.raises(RiserCaseError, match=r"motion bag '.*nothing'"):
        recorded_motion(tmp_path / 'nothing', (0.0, 0.0, 0.0))


def test_a_divergence_is_a_diverged_case_with_what_ran(monkeypatch: pytest.MonkeyPatch) -> None:
    from dsm_sim.errors import PhysicsDivergenceError
    from dsm_sim.system import TowedRiser

    advance = TowedRiser.advance
    calls = [0]

    def failing(self: TowedRiser, steps: int, tow: np.ndarray) -> None:
        calls[0] += 1
        if calls[0] > 20:
            raise PhysicsDivergenceError('riser', 'non-finite position')
        advance(self, steps, tow)

    monkeypatch.setattr(TowedRiser, 'advance', failing)
    config = tuple((path.name, path.read_text()) for path in files())
    result = run_case(CaseSpec('k', 0, 0, {}, {}, 5.0, config, code_version(), kind='riser'))
    assert result.status == 'diverged', result.message
    assert result.message.startswith('riser: ') and 'non-finite position' in result.message
    assert result.metrics['riser.top_tension_max_N'] > 0.0  # of the 2 s that ran


def test_the_bag_of_a_riser_case_analyses_to_its_metrics(tmp_path: Path) -> None:
    params = case_parameters(files(SEA), RAMP)
    run = run_riser_case(params, 'held', 5.0, tmp_path / 'bag')
    metrics = flatten_metrics(analyze_bag(tmp_path / 'bag'))
    for name, value in run.metrics().items():
        if math.isnan(value):
            assert math.isnan(metrics[name]), name
        else:
            assert metrics[name] == pytest.approx(value, rel=1e-12, abs=1e-12), name
    assert metrics['duration_s'] == 0.0  # no vehicle odometry: no mission time
