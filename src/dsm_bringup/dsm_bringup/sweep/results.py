"""The `dsm analyze` metrics as flat table columns (``tracking.e_abs_max_m`` ...)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from dsm_bringup.analysis.metrics import MissionSeries, mission_metrics

DEFAULT_PLOT_METRICS = ('tracking.e_abs_max_m', 'slip.abs_p95', 'buffer.offset_max_m',
                        'riser.vehicle_force_z_mean_N')
NOT_METRICS = ('run', 'events', 'bag_warnings', 'plots', 'analysis_s')


def flatten_metrics(metrics: dict[str, Any]) -> dict[str, float]:
    """The numbers of a `dsm analyze` result, nested keys joined by dots."""
    flat: dict[str, float] = {}
    for key, value in metrics.items():
        if key in NOT_METRICS:
            continue
        if isinstance(value, dict):
            for name, number in flatten_metrics(value).items():
                flat[f'{key}.{name}'] = number
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            flat[key] = float(value)
    return flat


def metric_names() -> tuple[str, ...]:
    """Every metric `dsm analyze` computes, from the metrics of an empty mission."""
    empty = {f.name: np.zeros((0, 3)) for f in dataclasses.fields(MissionSeries)
             if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
    return tuple(flatten_metrics(mission_metrics(MissionSeries(**empty), {})))
