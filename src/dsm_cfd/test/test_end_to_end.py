"""One tiny vehicle case end to end through ``dsm cfd vehicle``: one direction, 300
iterations on 2 MPI ranks; a table row or a reported non-convergence, c_x finite and < 0."""

import os
import re
import subprocess
import sys
import time

import pytest

pytestmark = [pytest.mark.slow, pytest.mark.openfoam]


def test_tiny_vehicle_case_end_to_end(tmp_path):
    table = tmp_path / 'vehicle_drag_cfd.csv'
    start = time.monotonic()
    result = subprocess.run(
        [sys.executable, '-m', 'dsm_runtime.cli.main', 'cfd', 'vehicle', '--mesh', 'tiny',
         '--directions', '0', '--speeds', '0.5', '--iterations', '300', '--processes', '2',
         '--out', str(tmp_path / 'cases'), '--table', str(table)],
        capture_output=True, text=True, timeout=600, env=dict(os.environ))
    seconds = time.monotonic() - start
    print(f'\nend to end: {seconds:.1f} s wall\n{result.stdout}')
    assert result.returncode == 0, result.stderr
    progress = result.stdout.splitlines()[0]
    c_x = float(re.search(r'c_x (\S+),', progress).group(1))
    assert -5.0 < c_x < 0.0
    text = table.read_text()
    data = [ln for ln in text.splitlines() if not ln.startswith('#')]
    if len(data) == 2:
        row = dict(zip(data[0].split(','), data[1].split(','), strict=True))
        assert float(row['c_x']) == pytest.approx(c_x, rel=1e-3)
        assert float(row['direction_deg']) == 0.0 and int(row['iterations']) <= 300
        assert 0.0 < float(row['yplus_min']) <= float(row['yplus_mean']) \
            <= float(row['yplus_max'])
        assert int(row['cells']) > 1000
    else:
        assert '# not converged (rows left out):' in text
    case = tmp_path / 'cases' / 'vehicle_v0.5_d0'
    for tool in ('blockMesh', 'surfaceFeatureExtract', 'snappyHexMesh', 'checkMesh',
                 'decomposePar', 'simpleFoam'):
        assert (case / f'log.{tool}').is_file()
    assert (case / 'processor1').is_dir()


def test_the_same_command_reuses_a_finished_run_and_a_changed_one_runs_again(tmp_path,
                                                                             monkeypatch,
                                                                             capsys):
    """A table or study stopped half way resumes: a case directory that holds the same case
    run to its end is reduced again without OpenFOAM; one whose settings changed is run."""
    from dsm_cfd import pipeline
    from dsm_runtime.cli.main import main as dsm_main

    args = ['cfd', 'vehicle', '--mesh', 'tiny', '--directions', '0', '--speeds', '0.5',
            '--iterations', '120', '--window', '60', '--processes', '2',
            '--out', str(tmp_path / 'cases')]
    assert dsm_main([*args, '--table', str(tmp_path / 'first.csv')]) == 0
    first = capsys.readouterr().out.splitlines()[0]

    def refuse(*_args: object, **_kwargs: object) -> None:
        raise AssertionError('OpenFOAM ran for a finished case')

    with monkeypatch.context() as patch:
        patch.setattr(pipeline, 'mesh_case', refuse)
        patch.setattr(pipeline, 'solve_case', refuse)
        assert dsm_main([*args, '--table', str(tmp_path / 'again.csv')]) == 0
    again = capsys.readouterr().out.splitlines()[0]
    assert 'finished before, reused' in again
    assert again.split(';')[0] == first.split(';')[0]  # the same cells and coefficients

    def rows(name: str) -> list[str]:
        return [ln for ln in (tmp_path / name).read_text().splitlines()
                if not ln.startswith('#')]

    assert rows('again.csv') == rows('first.csv')
    changed = [('100' if a == '120' else a) for a in args]  # fewer iterations: another case
    changed += ['--table', str(tmp_path / 'changed.csv')]
    assert dsm_main(changed) == 0
    rerun = capsys.readouterr().out.splitlines()[0]
    assert 'reused' not in rerun and ', 100 iterations,' in rerun
    # the older run's outputs went with it (OpenFOAM would have written force_0.dat beside)
    forces = tmp_path / 'cases' / 'vehicle_v0.5_d0' / 'postProcessing' / 'forces' / '0'
    assert sorted(p.name for p in forces.iterdir()) == ['force.dat', 'moment.dat']
