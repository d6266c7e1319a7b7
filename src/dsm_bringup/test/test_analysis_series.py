"""The mission's series read on two processes: the same series as read in one pass, whatever
becomes of the child."""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dsm_bringup.analysis import series as series_module
from dsm_bringup.analysis import two_cores
from dsm_bringup.analysis.metrics import MissionSeries

pytestmark = pytest.mark.skipif(not two_cores.can_fork(), reason='no fork or a single core')


@pytest.fixture(scope='module')
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """20 s of the mission, every node, in process."""
    out = tmp_path_factory.mktemp('mission') / 'bag'
    result = subprocess.run(
        [str(Path(sys.executable).parent / 'dsm'), 'run', '--inprocess', '--duration', '20',
         '--out', str(out), '--no-analysis', '--quiet'],
        capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    return out


@pytest.fixture(scope='module')
def in_one_pass(bag: Path) -> tuple[MissionSeries, dict]:
    """The series read by this process alone, in one pass over the bag."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(series_module, 'can_fork', lambda: False)
        return series_module.read_series(bag)


def assert_same(a: MissionSeries, b: MissionSeries) -> None:
    for field in dataclasses.fields(MissionSeries):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape, field.name
            assert np.array_equal(x, y, equal_nan=True), field.name
        else:
            assert x == y or (x != x and y != y), field.name


def test_two_processes_read_what_one_pass_reads(bag: Path, in_one_pass: tuple) -> None:
    series, custom = series_module.read_series(bag)
    assert_same(series, in_one_pass[0])
    assert custom == in_one_pass[1]
    assert series.t_hose.size and series.t_vessel.size and series.t_riser.size
    assert multiprocessing.active_children() == []


def test_the_topics_of_a_child_that_dies_are_read_here(bag: Path, in_one_pass: tuple,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(two_cores, '_child', lambda work, sender: os._exit(3))
    assert_same(series_module.read_series(bag)[0], in_one_pass[0])


def test_an_error_reading_the_childs_topics_is_raised_here(
        bag: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fields = series_module._fields

    def broken(name: str, columns: object) -> dict:
        if name == 'markers':
            raise RuntimeError('unreadable markers')
        return fields(name, columns)

    monkeypatch.setattr(series_module, '_fields', broken)
    with pytest.raises(RuntimeError, match='unreadable markers'):
        series_module.read_series(bag)
    assert multiprocessing.active_children() == []
