"""Running the tools: the one-line errors (OpenFOAM missing, a tool failing, a diverged
solver) and the parsing of checkMesh's summary, the iterations and the version banner."""


import pytest

from dsm_cfd.errors import DivergedError, OpenFoamMissingError, ToolError
from dsm_cfd.run import (
    check_divergence,
    check_mesh_summary,
    last_error_line,
    openfoam_version,
    require_openfoam,
    run_tool,
    solver_iterations,
)

BANNER = '''/*---------------------------------------------------------------------------*\\
| =========                 |                                                 |
| \\\\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox           |
|  \\\\    /   O peration     | Version:                                        |
\\*---------------------------------------------------------------------------*/
Build  : OPENFOAM=1912 patch=200626
Arch   : "LSB;label=32;scalar=64"
Exec   : simpleFoam
trapFpe: Floating point exception trapping enabled (FOAM_SIGFPE).
'''


def iteration(n, ux=0.01, p=0.003):
    return (f'Time = {n}\n\n'
            f'smoothSolver:  Solving for Ux, Initial residual = {ux}, Final residual = '
            f'0.0001, No Iterations 3\n'
            f'GAMG:  Solving for p, Initial residual = {p}, Final residual = 1e-05, No '
            f'Iterations 4\nExecutionTime = 1.6 s  ClockTime = 2 s\n\n')


def test_a_healthy_log_is_not_diverged_and_counts_its_iterations():
    log = BANNER + ''.join(iteration(n) for n in range(1, 51)) + 'End\n'
    check_divergence('simpleFoam', log)  # the banner's trapFpe line is not an exception
    assert solver_iterations(log) == 50
    assert openfoam_version(log) == 'v1912 (OPENFOAM=1912 patch=200626)'
    assert openfoam_version('no banner') == 'unknown'


@pytest.mark.parametrize('bad, message', [
    (iteration(7, ux='nan'), 'diverged at iteration 7: Ux residual is not a number'),
    (iteration(7, p='-nan'), 'diverged at iteration 7: p residual is not a number'),
    (iteration(7, p=3.2e5), 'diverged at iteration 7: p initial residual 3.2e+05'),
    ('Time = 7\n\n#0  Foam::error::printStack(Foam::Ostream&) at ??:?\n'
     '#1  Foam::sigFpe::sigHandler(int) at ??:?\n',
     'diverged at iteration 7: floating point exception'),
])
def test_a_diverged_log_says_at_which_iteration(bad, message):
    log = BANNER + ''.join(iteration(n) for n in range(1, 7)) + bad
    with pytest.raises(DivergedError) as err:
        check_divergence('simpleFoam', log)
    assert str(err.value) == f'simpleFoam {message}'
    assert err.value.iteration == 7


def test_check_mesh_summary():
    ok = 'Mesh stats\n    points:           10597\n    cells:            8361\n\nMesh OK.\n'
    assert check_mesh_summary(ok).cells == 8361 and check_mesh_summary(ok).ok
    failed = ('    cells:            120\n'
              ' ***Number of edges not aligned with or perpendicular to non-empty directions'
              ': 4\n  ***High aspect ratio cells found, Max aspect ratio: 1200\n\n'
              'Failed 2 mesh checks.\n')
    check = check_mesh_summary(failed)
    assert not check.ok and check.cells == 120
    assert check.failed == ('Number of edges not aligned with or perpendicular to non-empty '
                            'directions: 4', 'High aspect ratio cells found, Max aspect '
                                             'ratio: 1200')
    with pytest.raises(ToolError, match="no 'cells:' line"):
        check_mesh_summary('nothing')


def test_last_error_line_is_the_fatal_errors_message():
    log = ('Create time\n\n--> FOAM FATAL IO ERROR: \nCannot find file "points" in '
           'directory "polyMesh"\n\nfile: /case/constant/polyMesh/points at line 0.\n\n'
           '    From function virtual Foam::autoPtr<Foam::ISstream> ...\n'
           '    in file global/fileOperations/uncollatedFileOperation.C at line 542.\n\n'
           'FOAM exiting\n')
    assert last_error_line(log) == 'Cannot find file "points" in directory "polyMesh"'
    assert last_error_line('a\nlast words\n\n') == 'last words'


def test_missing_openfoam_is_one_line_with_the_install_hint(monkeypatch, tmp_path):
    monkeypatch.setenv('PATH', str(tmp_path))
    with pytest.raises(OpenFoamMissingError) as err:
        require_openfoam('simpleFoam', 1)
    assert str(err.value) == ("OpenFOAM not found (simpleFoam not on PATH): install Debian's "
                              "openfoam package: apt-get install openfoam")


@pytest.mark.openfoam
def test_a_failing_tool_names_itself_its_log_and_the_error(tmp_path):
    (tmp_path / 'system').mkdir()
    with pytest.raises(ToolError) as err:
        run_tool(tmp_path, 'blockMesh')
    message = str(err.value)
    assert message.startswith('blockMesh failed (exit status 1), log ')
    assert f"'{tmp_path / 'log.blockMesh'}'" in message
    assert 'controlDict' in message and '\n' not in message
