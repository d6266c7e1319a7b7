"""The paper's calm-sea mission, whole, against the metrics it gave before the sea states:
every metric of tests/data/calm_mission_metrics.json (1100 s, the shipped config/,
`dsm run --inprocess` at 485848a) within 0.5 %. The fluid loads are the handbook's, as
they were then (the shipped default is now CFD)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from dsm_bringup.sweep.results import flatten_metrics

REPO = Path(__file__).resolve().parents[1]
REFERENCE = Path(__file__).resolve().parent / 'data' / 'calm_mission_metrics.json'
TOLERANCE = 0.005


@pytest.mark.slow
def test_the_calm_default_mission_keeps_its_metrics(tmp_path: Path) -> None:
    bag = tmp_path / 'calm'
    env = dict(os.environ, DSM_RUNTIME='builtin')
    result = subprocess.run([sys.executable, '-m', 'dsm_runtime.cli.main', 'run', '--inprocess',
                             '--config', str(REPO / 'config' / 'scenarios' / 'calm.yaml'),
                             '-p', 'sim.vehicle.drag_source:=handbook',
                             '-p', 'sim.riser.module_drag.source:=handbook',
                             '--out', str(bag), '--quiet'],
                            capture_output=True, text=True, timeout=900, env=env, cwd=REPO)
    assert result.returncode == 0, result.stderr[-3000:]
    metrics = flatten_metrics(json.loads((bag / 'analysis.json').read_text()))
    reference = json.loads(REFERENCE.read_text())['metrics']
    off = {key: (value, metrics.get(key)) for key, value in reference.items()
           if key not in metrics or not math.isclose(metrics[key], value, rel_tol=TOLERANCE,
                                                     abs_tol=1e-12)}
    assert not off, f'metrics off by more than {TOLERANCE:.1%} (reference, now): {off}'
