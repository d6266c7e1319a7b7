"""The start-up cache in the libraries: a result read back equals the one computed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dsm_control.ratio import FuzzyAdaptivePidRatioController, RatioControllerParams
from dsm_control.speed import FuzzySpeedController, SpeedControllerParams
from dsm_runtime.startup_cache import memo
from dsm_sim.riser import RiserParams
from dsm_sim.sediment import SedimentParams
from dsm_sim.system import CouplingParams, MiningSystem
from dsm_sim.vehicle_params import VehicleParams
from dsm_sim.vessel import VesselParams


@pytest.fixture
def cache(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setenv('DSM_CACHE_DIR', str(tmp_path / 'cache'))
    return tmp_path / 'cache'


def entries(cache: Path) -> int:
    return sum(1 for _ in cache.rglob('output.pkl'))


def test_control_surfaces_read_back_equal(cache: Path) -> None:
    speed = SpeedControllerParams(surface_resolution=61)
    ratio = RatioControllerParams(surface_resolution=61)
    plain = (FuzzySpeedController(speed), FuzzyAdaptivePidRatioController(ratio))
    for _ in range(2):  # computed, then read back
        cached = (FuzzySpeedController(speed, memo()),
                  FuzzyAdaptivePidRatioController(ratio, memo()))
        for a, b in zip(plain, cached, strict=True):
            assert np.array_equal(a.surface.values, b.surface.values)
        assert entries(cache) == 2
    FuzzySpeedController(SpeedControllerParams(surface_resolution=61, speed_max=0.4), memo())
    assert entries(cache) == 3  # another rule base, another table


def test_the_riser_statics_read_back_equal(cache: Path) -> None:
    args = (VehicleParams(elements_per_track=10), SedimentParams(), RiserParams(),
            VesselParams(), CouplingParams())
    plain = MiningSystem(*args)
    for _ in range(2):
        cached = MiningSystem(*args, memo=memo())
        for name in ('position', 'rotation', 'velocity', 'angular_velocity'):
            assert np.array_equal(getattr(plain.riser.state, name),
                                  getattr(cached.riser.state, name)), name
        assert cached.riser.static_iterations == plain.riser.static_iterations
        assert entries(cache) == 1
