"""The results table of a study directory, the metric columns and the pictures."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from dsm_bringup.sweep.case import CaseResult, case_key
from dsm_bringup.sweep.plots import standardized_regression_coefficients, write_plots
from dsm_bringup.sweep.results import flatten_metrics, metric_names
from dsm_bringup.sweep.study import load_study
from dsm_bringup.sweep.table import CSV, LOG, ResultsTable

FACTORS = ('sim.sediment.K_r', 'sim.riser.modules.arc_position')


def result(k: int, status: str = 'ok', **metrics: float) -> CaseResult:
    return CaseResult(f'key{k}', k, 0, {FACTORS[0]: 0.1 * k, FACTORS[1]: [170.0 + k, 190.0]},
                      status, '' if status == 'ok' else 'why', 1.5, 'host:1', 1e9 + k,
                      {'tracking.e_abs_max_m': 0.5 + k, **metrics})


def test_metric_columns_are_every_analysis_number() -> None:
    names = metric_names()
    assert 'tracking.e_abs_max_m' in names and 'riser.vehicle_force_z_mean_N' in names
    assert not any(n.startswith(('run.', 'events')) for n in names)
    flat = flatten_metrics({'duration_s': 2.0, 'tracking': {'e_rms_m': 0.1},
                            'run': {'wall_s': 3.0}, 'events': [], 'analysis_s': 0.2})
    assert flat == {'duration_s': 2.0, 'tracking.e_rms_m': 0.1}


def test_the_table_is_read_back_and_a_torn_line_is_ignored(tmp_path: Path) -> None:
    table = ResultsTable(tmp_path, FACTORS)
    table.add(result(0, **{'slip.abs_p95': math.nan}))
    table.add(result(1, 'failed'))
    table.add(result(2, 'diverged'))
    with open(tmp_path / LOG, 'a') as log:
        log.write('{"key": "key3", "ind')  # killed mid-write
    again = ResultsTable(tmp_path, FACTORS)
    assert again.done('key0') and again.done('key2')
    assert not again.done('key1')  # a failed case is run again
    assert not again.done('key3')
    assert math.isnan(again.results['key0'].metrics['slip.abs_p95'])
    assert again.results['key0'].factors == result(0).factors


def test_the_csv_has_the_study_cases_in_order_with_every_column(tmp_path: Path) -> None:
    table = ResultsTable(tmp_path, FACTORS)
    for k in (2, 0):
        table.add(result(k))
    table.add(result(7))  # of another study in the same directory
    table.write_csv(['key0', 'key1', 'key2'])
    with open(tmp_path / CSV) as f:
        rows = list(csv.DictReader(f))
    assert [r['key'] for r in rows] == ['key0', 'key2']
    assert list(rows[0])[:5] == ['case', 'repeat', 'key', *FACTORS]
    assert set(metric_names()) <= set(rows[0])
    assert rows[1][FACTORS[1]] == '[172.0, 190.0]'
    assert float(rows[1]['tracking.e_abs_max_m']) == 2.5
    assert rows[0]['slip.abs_p95'] == 'nan' and rows[0]['status'] == 'ok'
    assert sorted(p.name for p in tmp_path.iterdir()) == [LOG, CSV]


def test_case_keys_change_with_every_input() -> None:
    config = (('a.yaml', 'x: 1'),)
    base = case_key({'sim.a': 1.0}, 10.0, 0, config, 'v1')
    assert base == case_key({'sim.a': 1.0}, 10.0, 0, config, 'v1')
    assert len({base, case_key({'sim.a': 2.0}, 10.0, 0, config, 'v1'),
                case_key({'sim.a': 1.0}, 11.0, 0, config, 'v1'),
                case_key({'sim.a': 1.0}, 10.0, 1, config, 'v1'),
                case_key({'sim.a': 1.0}, 10.0, 0, (('a.yaml', 'x: 2'),), 'v1'),
                case_key({'sim.a': 1.0}, 10.0, 0, config, 'v2')}) == 6


def test_src_recovers_the_coefficients_of_a_linear_model() -> None:
    rng = np.random.default_rng(1)
    x = rng.uniform(size=(200, 3)) * [1.0, 10.0, 1.0]
    x[:, 2] = 0.5  # a factor held constant
    y = 3.0 * x[:, 0] - 0.5 * x[:, 1] + 7.0
    src, r2 = standardized_regression_coefficients(x, y)
    expected = np.array([3.0 * x[:, 0].std(), -0.5 * x[:, 1].std(), 0.0]) / y.std()
    assert src == pytest.approx(expected, abs=1e-9)
    assert r2 == pytest.approx(1.0)
    assert abs(src[1]) > abs(src[0])  # the wider factor matters more here


@pytest.mark.parametrize(('factors', 'design', 'expected'), [
    ('{sim.sediment.K_r: [0.1, 0.2, 0.3]}', 'grid', ['metrics_vs_sim.sediment.K_r.png']),
    ('{sim.sediment.K_r: [0.1, 0.2], sim.riser.modules.arc_position: [[170.0, 190.0]]}',
     'grid', ['heatmap_tracking.e_abs_max_m.png']),
    ('{sim.sediment.K_r: {range: [0.0, 1.0]}, sim.sediment.K_omega: {range: [0.0, 1.0]}}',
     '{type: random, samples: 6, seed: 1}', ['sensitivity.png']),
])
def test_the_pictures_follow_the_design(tmp_path: Path, factors: str, design: str,
                                        expected: list[str]) -> None:
    path = tmp_path / 'study.yaml'
    path.write_text(f'factors: {factors}\ndesign: {design}\nduration: 5\n'
                    'metrics: [tracking.e_abs_max_m]\n')
    study = load_study(path)
    from dsm_bringup.sweep.design import study_cases

    rows = [CaseResult(f'k{c.index}', c.index, 0, c.factors, 'ok', '', 1.0, '', 0.0,
                       {'tracking.e_abs_max_m': float(c.index)}) for c in study_cases(study)]
    paths = write_plots(study, rows, tmp_path / 'plots')
    assert [p.name for p in paths] == expected
    assert all(p.stat().st_size > 1000 for p in paths)
