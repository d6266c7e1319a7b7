"""The figures drawn on two cores: a forked child renders some of them while this process
renders the rest, the series (and matplotlib, imported before the fork) inherited rather than
pickled."""

from __future__ import annotations

import multiprocessing
import os
import threading
from multiprocessing.connection import Connection

from dsm_bringup.analysis.metrics import MissionSeries
from dsm_bringup.analysis.plots import FIGURES, render_plots

# The child's share: about half of the drawing time (each riser figure is among the slowest).
CHILD_FIGURES = ('riser_envelopes', 'fig17_buffer_modules', 'fig16_slip')


def _cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def can_fork() -> bool:
    """Whether a forked child can draw beside this process: fork exists, a second core is
    there, no other thread runs (whose locks the child would inherit held) and this process
    may have children (a daemonic one may not)."""
    return ('fork' in multiprocessing.get_all_start_methods() and _cores() > 1
            and threading.active_count() == 1 and not multiprocessing.current_process().daemon)


def _render_child(series: MissionSeries, sender: Connection) -> None:
    sender.send(render_plots(series, CHILD_FIGURES))
    sender.close()


def render_figures(series: MissionSeries) -> dict[str, bytes]:
    """Every figure of ``plots.FIGURES`` as PNG bytes, by file stem and in that order."""
    if not can_fork():
        return render_plots(series)
    context = multiprocessing.get_context('fork')
    receiver, sender = context.Pipe(duplex=False)
    child = context.Process(target=_render_child, args=(series, sender), daemon=True)
    child.start()
    sender.close()
    try:
        pngs = render_plots(series, [name for name in FIGURES if name not in CHILD_FIGURES])
        try:
            pngs.update(receiver.recv())
        except EOFError:  # the child died: its figures drawn here (and any error raised here)
            pngs.update(render_plots(series, CHILD_FIGURES))
    except BaseException:
        child.terminate()
        raise
    finally:
        receiver.close()
        child.join()
    return {name: pngs[name] for name in FIGURES}
