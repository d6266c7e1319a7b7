"""The figures drawn on two processes: the same PNG bytes as drawn in one, in the same order,
whatever becomes of the child."""

from __future__ import annotations

import multiprocessing
import os

import numpy as np
import pytest

from dsm_bringup.analysis import plots, rendering, two_cores
from dsm_bringup.analysis.metrics import MissionSeries

pytestmark = pytest.mark.skipif(not two_cores.can_fork(), reason='no fork or a single core')


def series() -> MissionSeries:
    """A 60 s synthetic mission with a riser of five joints (three steel, two hose)."""
    t = np.arange(0.0, 60.05, 0.5)
    n = t.size
    xy = np.column_stack([0.5 * t, np.sin(t / 10.0)])
    tension = 1e5 + 1e3 * np.outer(np.cos(t / 7.0), np.arange(5.0))
    return MissionSeries(
        t_tracking=t, e=0.2 * np.sin(t / 5.0), segment_type=(t > 30).astype(int),
        t_odom=t, vehicle_xy=xy, path_xy=xy + 0.1, t_slip=t,
        slip=np.column_stack([0.01 * np.sin(t), 0.02 * np.cos(t)]),
        track_speed=np.full((n, 2), 0.5), t_riser=t, rigid_angle=np.full(n, 0.01),
        top_tension=tension[:, 0], buffer_xyz=np.column_stack([xy, np.full(n, -905.0)]),
        modules_xyz=np.stack([np.column_stack([xy, np.full(n, -950.0 + 10 * k)])
                              for k in range(2)], axis=1),
        t_vessel=t, vessel_xy=xy + 2.0, t_wrench=t,
        force_body=np.column_stack([np.full(n, -2e3), 3e3 * np.sin(t), np.full(n, 15e3)]),
        riser_arc=np.linspace(0.0, 1200.0, 5), effective_tension=tension,
        bending_moment=tension / 10.0, utilisation=tension[:, :3] / 2e5,
        hose_bend_radius=np.full((n, 2), 50.0))


@pytest.fixture(scope='module')
def drawn() -> dict[str, bytes]:
    """The figures drawn in this process alone."""
    return plots.render_plots(series())


def test_two_processes_draw_what_one_draws(drawn: dict[str, bytes]) -> None:
    pngs = rendering.render_figures(series())
    assert list(pngs) == list(plots.FIGURES)
    assert pngs == drawn
    assert multiprocessing.active_children() == []


def test_figures_of_a_child_that_dies_are_drawn_here(drawn: dict[str, bytes],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(two_cores, '_child', lambda work, sender: os._exit(3))
    assert rendering.render_figures(series()) == drawn


def test_an_error_drawing_here_is_raised_and_leaves_no_child(
        monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(s: MissionSeries) -> bytes:
        raise RuntimeError('no ink')

    monkeypatch.setitem(plots.FIGURES, 'fig15_trajectory', broken)
    with pytest.raises(RuntimeError, match='no ink'):
        rendering.render_figures(series())
    assert multiprocessing.active_children() == []


def test_with_another_thread_running_nothing_is_forked(drawn: dict[str, bytes],
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(two_cores.threading, 'active_count', lambda: 2)
    assert not two_cores.can_fork()
    monkeypatch.setattr(two_cores, '_child', lambda work, sender: os._exit(3))
    forks = []
    monkeypatch.setattr(multiprocessing.get_context('fork'), 'Process',
                        lambda *a, **k: forks.append(a))
    assert rendering.render_figures(series()) == drawn
    assert forks == []
