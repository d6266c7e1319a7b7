"""Running a written case with OpenFOAM's tools: blockMesh, surfaceFeatureExtract,
snappyHexMesh -overwrite, checkMesh, then the solver (serial, or decomposePar and
``mpirun -np N ... -parallel``). Each tool writes ``log.<tool>`` in the case directory; a
failure is one line naming the tool, its log and the log's last error line; a diverged
solver (NaN, floating point exception, residual blow-up) says at which iteration."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .case import Case
from .errors import DivergedError, OpenFoamMissingError, ToolError

INSTALL_HINT = "install Debian's openfoam package: apt-get install openfoam"
# CI runs as root and the cores are shared; the ranks talk through shared memory and
# mpirun's daemons over loopback only (no socket on another interface)
MPI_FLAGS = ('--allow-run-as-root', '--oversubscribe', '--mca', 'btl', 'self,vader',
             '--mca', 'oob_tcp_if_include', 'lo')
RESIDUAL_BLOWUP = 1e2  # an initial residual above this is a diverged solution
_TIME = re.compile(r'^Time = (\S+)\s*$', re.MULTILINE)
_RESIDUAL = re.compile(r'Solving for (\w+), Initial residual = (\S+), Final residual = (\S+)')
# a crash, not the banner's 'trapFpe: Floating point exception trapping enabled'
_FPE = re.compile(r'sigFpe::sigHandler|signal 8 \(Floating point exception\)')
_CELLS = re.compile(r'^\s*cells:\s+(\d+)\s*$', re.MULTILINE)
_FAILED = re.compile(r'^\s*\*{3}\s*(.*?)\s*$', re.MULTILINE)
_BUILD = re.compile(r'^Build\s*:\s*(.+?)\s*$', re.MULTILINE)
_API = re.compile(r'OPENFOAM=(\d+)')


@dataclass(frozen=True)
class MeshCheck:
    """checkMesh's summary: the cell count and the failed checks (empty: ``Mesh OK``)."""

    cells: int
    failed: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return not self.failed


def require_openfoam(solver: str, processes: int) -> None:
    """Refuse to start when the solver (or mpirun for a parallel run) is not on PATH."""
    if shutil.which(solver) is None:
        raise OpenFoamMissingError(f'OpenFOAM not found ({solver} not on PATH): {INSTALL_HINT}')
    if processes > 1 and shutil.which('mpirun') is None:
        raise OpenFoamMissingError('mpirun not found (a parallel run needs it): install '
                                   "Debian's openmpi-bin package: apt-get install openmpi-bin")


def run_tool(directory: Path, tool: str, arguments: Sequence[str] = (),
             processes: int = 1) -> str:
    """Run ``tool`` in the case ``directory`` (through mpirun on ``processes`` ranks when
    > 1), its output in log.<tool>; the log's text, or a ToolError naming the last error."""
    command = [tool, *arguments]
    if processes > 1:
        command = ['mpirun', '-np', str(processes), *MPI_FLAGS, *command, '-parallel']
    log = directory / f'log.{tool}'
    with log.open('w', encoding='utf-8') as out:
        status = subprocess.run(command, cwd=directory, stdout=out, stderr=subprocess.STDOUT,
                                env=openfoam_environment(tool, directory), check=False).returncode
    text = log.read_text(encoding='utf-8', errors='replace')
    if status != 0:
        raise ToolError(f"{tool} failed (exit status {status}), log '{log}': "
                        f'{last_error_line(text)}')
    return text


def last_error_line(text: str) -> str:
    """The message of the log's last FOAM FATAL ERROR, else its last non-blank line."""
    lines = [line.strip() for line in text.splitlines()]
    fatal = [n for n, line in enumerate(lines) if 'FOAM FATAL' in line]
    if fatal:
        after = [line for line in lines[fatal[-1] + 1:] if line]
        message = [line for line in after if not line.startswith(('From ', 'in file', '-->'))]
        if message:
            return message[0]
    rest = [line for line in lines if line]
    return rest[-1] if rest else '(empty log)'


def check_mesh_summary(text: str) -> MeshCheck:
    """The cell count and failed checks ('***' lines) of a checkMesh log."""
    cells = _CELLS.findall(text)
    if not cells:
        raise ToolError("checkMesh: no 'cells:' line in its log")
    failed = tuple(_FAILED.findall(text)) if 'Mesh OK.' not in text else ()
    return MeshCheck(int(cells[-1]), failed)


def solver_iterations(text: str) -> int:
    """The last 'Time = N' of a steady solver's log (iterations run)."""
    times = _TIME.findall(text)
    return int(float(times[-1])) if times else 0


def check_divergence(solver: str, text: str) -> None:
    """A DivergedError when the log shows a NaN or infinite residual, a floating point
    exception, or an initial residual above RESIDUAL_BLOWUP; at the iteration it shows."""
    iteration = 0
    for block in re.split(r'^(?=Time = )', text, flags=re.MULTILINE):
        found = _TIME.match(block)
        if found:
            iteration = int(float(found.group(1)))
        for field, initial, final in _RESIDUAL.findall(block):
            values = [_number(initial.rstrip(',')), _number(final.rstrip(','))]
            if not all(math.isfinite(v) for v in values):
                raise DivergedError(f'{solver} diverged at iteration {iteration}: {field} '
                                    f'residual is not a number', iteration)
            if values[0] > RESIDUAL_BLOWUP:
                raise DivergedError(f'{solver} diverged at iteration {iteration}: {field} '
                                    f'initial residual {values[0]:.3g}', iteration)
        if _FPE.search(block):
            raise DivergedError(f'{solver} diverged at iteration {iteration}: floating point '
                                f'exception', iteration)


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def openfoam_version(text: str) -> str:
    """'v1912 (OPENFOAM=1912 patch=200626)' from a log banner's Build line (v1912's
    'Version:' line is blank), or 'unknown'."""
    build = _BUILD.search(text)
    if build is None:
        return 'unknown'
    api = _API.search(build.group(1))
    return f'v{api.group(1)} ({build.group(1)})' if api else build.group(1)


def openfoam_environment(tool: str, directory: Path) -> dict[str, str]:
    """The environment for a tool run in ``directory``: this process's, with PWD the
    directory (else OpenFOAM warns 'PWD is not the cwd()') and WM_PROJECT_DIR pointed at
    <prefix>/share/openfoam when unset and that holds etc/controlDict (Debian's v1912
    executables in /usr/bin find their etc/ files only through WM_PROJECT_DIR)."""
    environment = dict(os.environ)
    environment['PWD'] = str(directory.resolve())
    executable = shutil.which(tool)
    if 'WM_PROJECT_DIR' not in environment and executable is not None:
        project = Path(executable).resolve().parent.parent / 'share' / 'openfoam'
        if (project / 'etc' / 'controlDict').is_file():
            environment['WM_PROJECT_DIR'] = str(project)
    return environment


def mesh_case(case: Case) -> tuple[MeshCheck, str]:
    """blockMesh, surfaceFeatureExtract, snappyHexMesh -overwrite, checkMesh; then the
    initial fields 0.orig copied to 0. checkMesh's summary and the OpenFOAM version."""
    directory = case.directory
    banner = run_tool(directory, 'blockMesh')
    run_tool(directory, 'surfaceFeatureExtract')
    run_tool(directory, 'snappyHexMesh', ['-overwrite'])
    check = check_mesh_summary(run_tool(directory, 'checkMesh'))
    zero = directory / '0'
    if zero.exists():
        shutil.rmtree(zero)
    shutil.copytree(directory / '0.orig', zero)
    return check, openfoam_version(banner)


def solve_case(case: Case, processes: int) -> int:
    """The solver (in parallel after decomposePar when ``processes`` > 1); the iterations
    it ran. A diverged solver raises DivergedError even when it crashed."""
    directory, solver = case.directory, case.spec.application
    if processes > 1:
        run_tool(directory, 'decomposePar', ['-force'])
    try:
        text = run_tool(directory, solver, processes=processes)
    except ToolError:
        check_divergence(solver, (directory / f'log.{solver}').read_text(errors='replace'))
        raise
    check_divergence(solver, text)
    return solver_iterations(text)
