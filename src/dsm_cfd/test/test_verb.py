"""``dsm cfd``: the help, the value lists, and bad input as one line with exit status 2
(a bad range, a non-closed STL, OpenFOAM missing, a diverged case); the mesh study's
plumbing on synthetic runs."""

import functools
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from dsm_cfd import verb
from dsm_cfd.case import SolverSpec, domain, write_case
from dsm_cfd.errors import CfdInputError
from dsm_cfd.geometry import prism
from dsm_cfd.pipeline import Outcome
from dsm_cfd.reduce import Convergence, YPlus
from dsm_cfd.run import MeshCheck
from dsm_cfd.stl import Surface, write_stl
from dsm_cfd.tables import RunRecord
from dsm_runtime.cli.main import main as dsm_main


def dsm_cfd(*args, cwd, env=None):
    return subprocess.run([sys.executable, '-m', 'dsm_runtime.cli.main', 'cfd', *args],
                          cwd=cwd, capture_output=True, text=True, timeout=120,
                          env={**os.environ, **(env or {})})


def one_line(result):
    assert result.returncode == 2, result.stderr
    assert 'Traceback' not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


def test_help_lists_the_cases(tmp_path):
    result = dsm_cfd('--help', cwd=tmp_path)
    assert result.returncode == 0
    for what in ('vehicle', 'turning', 'module', 'stl', 'mesh-study'):
        assert what in result.stdout


def test_value_lists_and_ranges():
    assert verb.parse_values(['0:180:45'], '--directions', 0, 180) == (0, 45, 90, 135, 180)
    assert verb.parse_values(['90', '0:30:15', '30'], '--d', 0, 180) == (0, 15, 30, 90)
    assert verb.parse_values(['0:1:0.1'], '--d', 0, 1)[-1] == 1.0
    with pytest.raises(CfdInputError, match="'1:0:1': STOP is below START"):
        verb.parse_values(['1:0:1'], '--d', 0, 180)
    with pytest.raises(CfdInputError, match='--speeds: 0 is not > 0'):
        verb.parse_values(['0'], '--speeds', 0, math.inf, positive=True)


@pytest.mark.parametrize('args, message', [
    (['vehicle', '--directions', '0:180:0'], "--directions: '0:180:0': the step must be > 0"),
    (['vehicle', '--directions', '200'], '--directions: 200 is not in 0..180'),
    (['vehicle', '--speeds', 'fast'], "--speeds: 'fast' is not a number or START:STOP:STEP"),
    (['turning', '--turn-rates', '-0.1'], '--turn-rates: -0.1 is not > 0 and <= inf'),
    (['vehicle', '--processes', '0'], '--processes: must be >= 1, got 0'),
    (['module', '--speed', '-1'], '--speed: must be > 0, got -1'),
    (['vehicle', '--relaxation', '0.6', 'x'], "--relaxation: 'x' is not a number"),
    (['turning', '--relaxation', '1.2', '0.5'], "--relaxation: '1.2' must be in (0, 1]"),
    (['mesh-study', '--turn-rate', '0.1', '--direction', '90'],
     '--turn-rate studies the turning case: --direction, --speed and --boundary-layer are '
     'for translation'),
])
def test_bad_values_are_one_line_and_exit_2(tmp_path, args, message):
    assert one_line(dsm_cfd(*args, cwd=tmp_path)) == f'dsm cfd: {message}'


def test_a_non_closed_stl_is_one_line_and_exit_2(tmp_path):
    block = prism('hull', np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float), 1.0)
    write_stl(tmp_path / 'hull.stl', [Surface('hull', block.vertices, block.faces[2:])])
    line = one_line(dsm_cfd('stl', 'hull.stl', cwd=tmp_path))
    assert line == "dsm cfd: 'hull.stl': not closed: 4 edges belong to one face only"
    assert not (tmp_path / 'bags').exists()


def test_missing_openfoam_is_one_line_and_exit_2(tmp_path):
    empty = tmp_path / 'bin'
    empty.mkdir()
    line = one_line(dsm_cfd('vehicle', '--mesh', 'tiny', '--directions', '0', '--speeds',
                            '0.5', cwd=tmp_path, env={'PATH': str(empty)}))
    assert line == ("dsm cfd: OpenFOAM not found (simpleFoam not on PATH): install Debian's "
                    "openfoam package: apt-get install openfoam")
    assert not (tmp_path / 'bags').exists()


def test_a_bad_parameter_file_is_one_line_and_exit_2(tmp_path):
    config = tmp_path / 'vehicle.yaml'
    config.write_text('sim:\n  ros__parameters:\n    vehicle:\n      width: -1.0\n')
    line = one_line(dsm_cfd('vehicle', '--config', str(config), cwd=tmp_path))
    assert line.startswith("dsm cfd: parameter 'vehicle.width' must be")


@pytest.mark.openfoam
@pytest.mark.slow
def test_a_diverged_case_is_reported_in_the_table_then_one_line_and_exit_2(
        tmp_path, monkeypatch, capsys):
    # over-relaxation far beyond 1 makes simpleFoam blow up within a few iterations
    monkeypatch.setattr(verb, 'SolverSpec', functools.partial(SolverSpec, relax_u=1.9,
                                                              relax_turbulence=1.9))
    table = tmp_path / 'drag.csv'
    status = dsm_main(['cfd', 'vehicle', '--mesh', 'tiny', '--directions', '0', '--speeds',
                       '0.5', '--iterations', '50', '--out', str(tmp_path / 'cases'),
                       '--table', str(table)])
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1
    assert err[0].startswith("dsm cfd: case 'speed 0.5 m/s, direction 0 deg': simpleFoam "
                             'diverged at iteration ')
    assert "log.simpleFoam')" in err[0]
    text = table.read_text()
    assert '# not converged (rows left out):' in text and 'diverged at iteration' in text
    assert text.splitlines()[-1].startswith('speed,reynolds,direction_deg,c_x')  # no rows


def test_mesh_study_runs_three_meshes_refined_by_one_and_a_half(tmp_path, monkeypatch,
                                                                capsys):
    """The runs replaced by synthetic ones whose c_x converges with order 2 in the cell
    size: the study recovers it from the cell counts."""

    def fake_run(directory, spec, coefficients, limits, label):
        case = write_case(directory, spec)
        size = spec.mesh.base_cell * spec.body.length
        cells = round(domain(spec).volume / size**3)
        h = (domain(spec).volume / cells) ** (1.0 / 3.0)
        values = {'c_x': -0.9 - 0.05 * h**2, 'c_y': 0.001 * h, 'c_n': 0.01 + 0.001 * h}
        record = RunRecord(label, cells, YPlus(30.0, 300.0, 900.0), 300,
                           Convergence(True, '', {'U': 1e-4}, 0.001, 0.01), values)
        return Outcome(case, MeshCheck(cells, ()), 'v1912', record, 0.1, None)

    monkeypatch.setattr(verb, 'run_and_reduce', fake_run)
    table = tmp_path / 'study.csv'
    status = dsm_main(['cfd', 'mesh-study', '--mesh', 'tiny', '--out', str(tmp_path / 'c'),
                       '--table', str(table)])
    assert status == 0
    out = capsys.readouterr().out
    assert 'mesh tiny/1.5' in out and 'mesh tiny/2.25' in out
    rows = {ln.split(',')[0]: ln.split(',') for ln in table.read_text().splitlines()
            if not ln.startswith('#')}
    c_x = rows['c_x']
    assert c_x[9] == 'monotonic'
    assert float(c_x[10]) == pytest.approx(2.0, rel=1e-6)
    assert float(c_x[11]) == pytest.approx(-0.9, rel=1e-6)
    assert float(c_x[5]) / float(c_x[4]) == pytest.approx(1.5, rel=0.02)
    assert len(list((tmp_path / 'c').iterdir())) == 3


def synthetic_runs(value, seen):
    """A stand-in for ``run_and_reduce``: the case written, cells from the mesh's cell size,
    every coefficient ``value(h)`` of the cell size h; each spec appended to ``seen`` with
    its coefficients' names."""

    def run(directory, spec, coefficients, limits, label):
        seen.append((spec, [c.name for c in coefficients]))
        case = write_case(directory, spec)
        cells = round(domain(spec).volume / (spec.mesh.base_cell * spec.body.length) ** 3)
        h = (domain(spec).volume / cells) ** (1.0 / 3.0)
        record = RunRecord(label, cells, YPlus(30.0, 300.0, 900.0), spec.solver.iterations,
                           Convergence(True, '', {'U': 1e-4}, 0.001, 0.01),
                           {c.name: value(h) for c in coefficients})
        return Outcome(case, MeshCheck(cells, ()), 'v1912', record, 0.1, None)

    return run


@pytest.mark.parametrize('mesh, meshes', [
    ('fine', ['coarse', 'medium', 'fine']),
    ('coarse', ['coarse', 'medium', 'fine']),
    ('finer', ['medium', 'fine', 'finer']),
])
def test_mesh_study_of_the_turning_case_on_the_preset_ladder(tmp_path, monkeypatch, mesh,
                                                             meshes):
    runs = []
    # c_n converging with order 2 in the cell size
    monkeypatch.setattr(verb, 'run_and_reduce', synthetic_runs(lambda h: 0.4 + 0.02 * h**2,
                                                               runs))
    table = tmp_path / 'study.csv'
    assert dsm_main(['cfd', 'mesh-study', '--turn-rate', '0.1', '--mesh', mesh, '--out',
                     str(tmp_path / 'c'), '--table', str(table)]) == 0
    seen = [spec for spec, _ in runs]
    assert [s.mesh.name for s in seen] == meshes
    assert all(s.flow.turn_rate == 0.1 for s in seen)
    assert all(s.solver == verb.TURNING_SOLVER for s in seen)  # the rotating frame's settings
    rows = {ln.split(',')[0]: ln.split(',') for ln in table.read_text().splitlines()
            if not ln.startswith('#')}
    assert set(rows) == {'coefficient', 'c_n'}
    assert rows['c_n'][9] == 'monotonic'
    assert float(rows['c_n'][10]) == pytest.approx(2.0, rel=1e-6)
    assert float(rows['c_n'][11]) == pytest.approx(0.4, rel=1e-6)


@pytest.mark.parametrize('args, name, direction, coefficient', [
    (['--module', '0'], 'modules[0]', 90.0, 'c_d_normal'),
    (['--module', '1', '--direction', '0'], 'modules[1]', 0.0, 'c_d_axial'),
])
def test_mesh_study_of_a_module(tmp_path, monkeypatch, args, name, direction, coefficient):
    seen = []
    monkeypatch.setattr(verb, 'run_and_reduce', synthetic_runs(lambda h: 0.5 + 0.01 * h,
                                                               seen))
    table = tmp_path / 'study.csv'
    assert dsm_main(['cfd', 'mesh-study', *args, '--out', str(tmp_path / 'c'), '--table',
                     str(table)]) == 0
    assert [s.mesh.name for s, _ in seen] == ['coarse', 'medium', 'fine']
    for spec, names in seen:
        assert (spec.body.name, spec.body.on_seabed, spec.flow.direction_deg) == (
            name, False, direction)
        assert names == [coefficient]
    assert coefficient in table.read_text()


@pytest.mark.parametrize('args, message', [
    (['--module', '2'], '--module: 2 is not in 0..1 (riser.modules has 2)'),
    (['--module', 'x'], "--module: 'x' is not a whole number"),
    (['--module', '0', '--direction', '45'],
     '--module: a module is studied broadside (--direction 90) or end-on (--direction 0), in '
     'free stream (no --boundary-layer)'),
    (['--module', '0', '--turn-rate', '0.1'], '--turn-rate and --module: a study is of one case'),
])
def test_a_bad_module_study_is_one_line(tmp_path, args, message):
    assert one_line(dsm_cfd('mesh-study', *args, cwd=tmp_path)) == f'dsm cfd: {message}'


def test_the_finer_preset_is_the_fine_mesh_refined_by_one_and_a_half():
    fine, finer = verb.MESHES['fine'], verb.MESHES['finer']
    assert fine.base_cell / finer.base_cell == pytest.approx(verb.REFINEMENT)
    assert (finer.surface_levels, finer.layers, finer.upstream) == (
        fine.surface_levels, fine.layers, fine.upstream)


@pytest.mark.parametrize('args, iterations, relax', [
    (['turning', '--turn-rates', '0.1'], 2000, (0.6, 0.5)),
    (['turning', '--turn-rates', '0.1', '--iterations', '700'], 700, (0.6, 0.5)),
    (['vehicle', '--directions', '0', '--speeds', '0.5'], 1000, (0.9, 0.7)),
    (['vehicle', '--directions', '0', '--speeds', '0.5', '--relaxation', '0.6', '0.5'], 1000,
     (0.6, 0.5)),
    (['turning', '--turn-rates', '0.1', '--relaxation', '0.3', '0.2'], 2000, (0.3, 0.2)),
])
def test_turning_runs_the_rotating_frames_solver_settings(tmp_path, monkeypatch, args,
                                                          iterations, relax):
    seen = []

    def fake_run(directory, spec, coefficients, limits, label):
        seen.append(spec.solver)
        record = RunRecord(label, 1000, YPlus(30.0, 300.0, 900.0), spec.solver.iterations,
                           Convergence(True, '', {'U': 1e-4}, 0.001, 0.01),
                           {c.name: 0.1 for c in coefficients})
        return Outcome(write_case(directory, spec), MeshCheck(1000, ()), 'v1912', record,
                       0.1, None)

    monkeypatch.setattr(verb, 'run_and_reduce', fake_run)
    assert dsm_main(['cfd', *args, '--mesh', 'tiny', '--out', str(tmp_path / 'c')]) == 0
    assert [(s.iterations, s.relax_u, s.relax_turbulence) for s in seen] == [
        (iterations, *relax)]
    table = next((tmp_path / 'c').glob('*.csv')).read_text()
    assert f'under-relaxation U {relax[0]:g}, k and omega {relax[1]:g}' in table


def test_merge_writes_one_table_and_refuses_a_missing_one_in_one_line(tmp_path):
    first, second = tmp_path / 'a.csv', tmp_path / 'b.csv'
    first.write_text('# A\nturn_rate,c_n\n0.05,0.5\n0.1,0.4\n')
    second.write_text('# B\nturn_rate,c_n\n0.1,0.6\n')
    assert dsm_main(['cfd', 'merge', str(first), str(second), '--table',
                     str(tmp_path / 'm.csv')]) == 0
    data = [ln for ln in (tmp_path / 'm.csv').read_text().splitlines() if ln[0] != '#']
    assert data == ['turn_rate,c_n', '0.05,0.5', '0.1,0.6']
    line = one_line(dsm_cfd('merge', str(first), 'none.csv', '--table', 'm.csv', cwd=tmp_path))
    assert line == "dsm cfd: table 'none.csv': cannot read (No such file or directory)"
