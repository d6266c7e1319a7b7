"""The mission summary: each metric beside what the paper reports (Section V)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Target:
    """An acceptance band for one metric and the paper's own figure; ``limit``: a physical
    limit instead (the paper has no figure), not checked where the bag lacks the metric."""

    key: str
    low: float
    high: float
    paper: str
    limit: bool = False


TARGETS = (
    Target('tracking.e_abs_max_m', 0.0, 0.7, 'about 0.7 m, at straight/arc switches'),
    Target('tracking.e_abs_p95_m', 0.0, 0.5, 'within 0.5 m most of the run'),
    Target('tracking.path_fraction', 0.95, 1.0, 'the key-hole path in about 1100 s'),
    Target('slip.abs_p95', 0.0, 0.25, 'within 25 %'),
    Target('buffer.offset_max_m', 0.0, 10.0, 'under 10 m'),
    Target('riser.rigid_angle_max_deg', 0.0, 2.0, 'under 2 deg'),
    Target('vessel.speed_max_mps', 0.0, 0.5, 'tows the riser after the vehicle'),
    Target('riser.vehicle_force_z_mean_N', 15e3, 25e3, 'around 20 kN'),
    Target('riser.vehicle_force_y_p95_N', 0.0, 6e3, 'grows to about 5 kN'),
    Target('riser.vehicle_force_x_final_N', 0.5e3, 5e3, 'settles about 2 kN'),
    Target('riser.vehicle_force_y_final_N', 1e3, 10e3, 'about 5 kN'),
    Target('riser.von_mises_utilisation_max', 0.0, 1.0,
           'limit: von Mises within the API RP 2RD allowable', limit=True),
    Target('riser.hose_bend_radius_min_to_mbr', 1.0, math.inf,
           "limit: the hose's minimum bend radius", limit=True),
    Target('riser.effective_tension_min_rigid_N', 0.0, math.inf,
           'limit: the steel pipe in tension', limit=True),
)


@dataclass(frozen=True)
class Reported:
    """A metric shown beside the paper's figure without a band: the project explains and
    accepts the difference where ``explained`` says."""

    key: str
    paper: str
    explained: str


REPORTED = (
    Reported('riser.vehicle_force_x_p95_N', 'settles about 2 kN (from 7.5 kN)',
             "the water's drag on the hose the vehicle sweeps along and the hose's statics "
             '(README, Longitudinal force; control.md, Vessel-follow planner)'),
    Reported('riser.hose_clearance_min_m', 'saddle shape, off the seabed',
             "the sag bend rests on the seabed by design: the paper's load needs the "
             'touchdown (riser.md, Module positions)'),
    Reported('riser.compression_events', 'none given',
             "the hose's lazy-wave shape, under a module and at the touchdown, in every sea; "
             'the steel pipe stays in tension (riser.md, Stresses)'),
)
"""The slip means are reported without a band: with eq. (2) and the companion soil the tracks
reach peak traction at 0.85 % slip (vehicle.md), so the paper's ~10 % mean is not a target."""


def lookup(metrics: dict[str, Any], dotted: str) -> Any:
    """``lookup(m, 'tracking.e_abs_max_m')`` -> ``m['tracking']['e_abs_max_m']``."""
    value: Any = metrics
    for part in dotted.split('.'):
        value = value[part]
    return value


def check_targets(metrics: dict[str, Any]) -> list[tuple[Target, float, bool]]:
    """Each target with the measured value and whether it lies inside the band (limits the
    metrics lack, from an older bag, left out)."""
    rows = []
    for target in TARGETS:
        value = float(lookup(metrics, target.key))
        if target.limit and math.isnan(value):
            continue
        ok = _in_band(target, value)
        rows.append((target, value, ok))
    return rows


def reported_values(metrics: dict[str, Any]) -> list[tuple[Reported, float]]:
    """Each reported metric with its value (those the metrics lack, from an older bag,
    left out)."""
    rows = []
    for row in REPORTED:
        try:
            rows.append((row, float(lookup(metrics, row.key))))
        except KeyError:
            continue
    return rows


def _in_band(target: Target, value: float) -> bool:
    """A finite value in the band; a limit's may be infinite (a hose without a bend)."""
    usable = not math.isnan(value) if target.limit else math.isfinite(value)
    return usable and target.low <= value <= target.high


def lines_are_better(metrics: dict[str, Any]) -> bool:
    """The paper's qualitative finding: straight lanes are tracked better than arcs."""
    t = metrics['tracking']
    return bool(t['e_abs_mean_line_m'] < t['e_abs_mean_arc_m'])


def format_summary(metrics: dict[str, Any]) -> str:
    """A plain-text table of the metrics against the paper."""
    run = metrics.get('run', {})
    lines = [
        f"mission: {metrics['duration_s']:.1f} s simulated"
        + (f", {run['wall_s']:.1f} s wall, real-time factor {run['rtf']:.1f}"
           if 'wall_s' in run and 'rtf' in run else '')
        + (f", runtime {run['runtime']}, transport {run['transport']}"
           if 'runtime' in run and 'transport' in run else ''),
        f"{'metric':34s} {'value':>12s}  {'band':>17s}  ok   paper",
    ]
    for target, value, ok in check_targets(metrics):
        band = _band(target)
        lines.append(
            f'{target.key:34s} {value:12.4g}  {band:>17s}  {"yes" if ok else "NO ":3s}  '
            f'{target.paper}'
        )
    for row, value in reported_values(metrics):
        lines.append(f"{row.key:34s} {value:12.4g}  {'reported':>17s}  -    {row.paper}; "
                     f"{row.explained}")
    slip = metrics.get('slip', {})
    lines.append(f"{'slip.left_mean / right_mean':34s} "
                 f"{slip.get('left_mean', math.nan):.4g} / {slip.get('right_mean', math.nan):.4g}"
                 "  (no band: eq. 2 peaks at 0.85 % slip)  paper: about 10 %")
    resting = metrics.get('riser', {}).get('hose_seabed_length_max_m', math.nan)
    lines.append(f"{'riser.hose_seabed_length_max_m':34s} {resting:12.4g}  "
                 "(m of the sag bend on the seabed: the paper's load with a small pull needs "
                 "a touchdown, riser.md)")
    better = lines_are_better(metrics)
    lines.append(f"{'lines tracked better than arcs':34s} {better!s:>12s}")
    errors = [e for e in metrics.get('events', []) if e.get('level', 0) >= 2]
    for event in errors:
        lines.append(f"error event at t={event['t']:.2f} s from {event['source']}: {event['text']}")
    return '\n'.join(lines)


def _band(target: Target) -> str:
    if math.isinf(target.high):
        return f'>= {target.low:g}'
    return f'[{target.low:g}, {target.high:g}]'


def format_comparison(runs: list[tuple[str, dict[str, Any]]]) -> str:
    """Several missions side by side (one column each), with each band and the paper."""
    width = max([12] + [len(label) for label, _ in runs])
    head = f"{'metric':34s} " + ' '.join(f'{label:>{width}s}' for label, _ in runs)
    lines = [head + f"  {'band':>17s}  paper"]
    for target in TARGETS:
        cells = []
        for _, metrics in runs:
            value = float(lookup(metrics, target.key))
            if target.limit and math.isnan(value):
                cells.append(f"{'n/a':>{width - 1}s} ")
                continue
            ok = _in_band(target, value)
            cells.append(f"{value:{width - 1}.4g}{' ' if ok else '*'}")
        lines.append(f'{target.key:34s} ' + ' '.join(cells)
                     + f'  {_band(target):>17s}  {target.paper}')
    for row in REPORTED:
        values = [float(lookup(metrics, row.key)) for _, metrics in runs]
        cells = [f"{'n/a':>{width - 1}s} " if math.isnan(v) else f"{v:{width - 1}.4g} "
                 for v in values]
        lines.append(f'{row.key:34s} ' + ' '.join(cells) + f"  {'reported':>17s}  {row.paper}")
    lines.append('(* outside the band)')
    return '\n'.join(lines)
