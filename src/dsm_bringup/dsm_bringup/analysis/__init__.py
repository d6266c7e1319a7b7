"""Mission analysis from a bag alone: metrics (JSON) and the paper's Figs. 15-18 (PNG)."""

from __future__ import annotations

import importlib
import json
import math
import time
from pathlib import Path
from typing import Any

from dsm_bringup.analysis.metrics import mission_metrics
from dsm_bringup.analysis.series import read_series

RUN_KEYS = ('wall_s', 'rtf', 'runtime', 'transport')


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def run_info(custom_data: dict[str, str]) -> dict[str, Any]:
    """The ``run`` block from the bag's custom metadata written by ``dsm run``."""
    info: dict[str, Any] = {}
    for key in RUN_KEYS:
        raw = custom_data.get(f'dsm.run.{key}')
        if raw is None:
            continue
        try:
            info[key] = float(raw)
        except ValueError:
            info[key] = raw
    return info


def analyze_bag(bag: Path, json_path: Path | None = None, plots_dir: Path | None = None,
                html_path: Path | None = None) -> dict[str, Any]:
    """Compute the mission metrics of ``bag``; write the JSON, the plots and the HTML page
    if asked."""
    start = time.perf_counter()
    figures = plots_dir is not None or html_path is not None
    series, custom = read_series(bag, meanwhile=_import_figures if figures else None)
    metrics = mission_metrics(series, run_info(custom))
    metrics['analysis_s'] = time.perf_counter() - start
    metrics['bag_warnings'] = series.bag_warnings
    if figures:
        from dsm_bringup.analysis.plots import write_plots
        from dsm_bringup.analysis.rendering import render_figures

        pngs = render_figures(series)
        if plots_dir is not None:
            metrics['plots'] = [str(p) for p in write_plots(pngs, plots_dir)]
        if html_path is not None:
            write_html(bag, html_path, metrics, custom, pngs)
    if json_path is not None:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(_json_safe(metrics), indent=2) + '\n')
    return metrics


def _import_figures() -> None:
    """Import the figures' modules (matplotlib), while the bag is read."""
    importlib.import_module('dsm_bringup.analysis.rendering')


def write_html(bag: Path, path: Path, metrics: dict[str, Any], custom: dict[str, str],
               pngs: dict[str, bytes]) -> None:
    """The report page of ``bag``, configuration compared with the shipped config/."""
    from dsm_bringup.analysis.html import default_parameters, report_html
    from dsm_bringup.config_files import CONFIG_FILES, MissionError, default_config_dir

    try:
        config_dir = default_config_dir()
    except MissionError:  # an install without the shipped config: nothing to compare with
        defaults: dict[str, Any] = {}
    else:
        defaults = default_parameters([config_dir / name for name in CONFIG_FILES])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(report_html(bag, metrics, custom, pngs, defaults))
