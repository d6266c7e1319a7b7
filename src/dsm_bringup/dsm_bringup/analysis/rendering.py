"""The figures drawn on two cores: a forked child renders some of them while this process
renders the rest (:mod:`.two_cores`), the series (and matplotlib, imported before the fork)
inherited rather than pickled."""

from __future__ import annotations

from dsm_bringup.analysis.metrics import MissionSeries
from dsm_bringup.analysis.plots import FIGURES, render_plots
from dsm_bringup.analysis.two_cores import split

# The child's share: about half of the drawing time (each riser figure is among the slowest).
CHILD_FIGURES = ('riser_envelopes', 'fig17_buffer_modules', 'fig16_slip')


def render_figures(series: MissionSeries) -> dict[str, bytes]:
    """Every figure of ``plots.FIGURES`` as PNG bytes, by file stem and in that order."""
    pngs, theirs = split(
        lambda: render_plots(series, [name for name in FIGURES if name not in CHILD_FIGURES]),
        lambda: render_plots(series, CHILD_FIGURES))
    pngs.update(theirs)
    return {name: pngs[name] for name in FIGURES}
