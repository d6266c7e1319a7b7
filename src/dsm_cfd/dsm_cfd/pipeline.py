"""One run from its specification to a table record: write the case, mesh it, solve it,
read the function objects' files and reduce them; a diverged solver becomes a
non-converged record that says where it diverged. A directory that holds the same case run
to its end (the same files, a solver log that ended) is reduced again without running
anything: the same command resumes a table or a study that was stopped."""

from __future__ import annotations

import re
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .case import BODY, FORCES, SOLVER_INFO, YPLUS, Case, CaseSpec, write_case, written_case
from .errors import DivergedError, ToolError
from .reduce import (
    Coefficient,
    Convergence,
    ConvergenceLimits,
    read_forces,
    read_residuals,
    read_yplus,
    reduce,
)
from .run import (
    MeshCheck,
    check_mesh_summary,
    mesh_case,
    openfoam_version,
    require_openfoam,
    solve_case,
)
from .tables import RunRecord

# what a function object names its file when one of the plain name is there already
_RENAMED = re.compile(r'.+_\d+\.dat')


@dataclass(frozen=True)
class Outcome:
    """A finished run: the case, checkMesh's summary, the OpenFOAM version, the record for
    the table, the wall time (s), the divergence if the solver diverged, and whether it was
    a run finished before (``reused``: nothing ran)."""

    case: Case
    mesh: MeshCheck
    openfoam: str
    record: RunRecord
    seconds: float
    diverged: DivergedError | None
    reused: bool = False


def run_and_reduce(directory: Path, spec: CaseSpec, coefficients: Sequence[Coefficient],
                   limits: ConvergenceLimits, label: str) -> Outcome:
    """Write the case into ``directory`` (anything there before removed), run it, reduce it
    to ``coefficients``; or, where ``directory`` holds this case run to its end
    (``finished_run``), reduce that."""
    start = time.monotonic()
    finished = finished_run(directory, spec)
    if finished is not None:
        case, mesh, version = finished
    else:
        require_openfoam(spec.application, spec.processes)
        if directory.exists():  # an older or unfinished run of this case: its outputs would
            shutil.rmtree(directory)  # stay beside the new ones (OpenFOAM writes force_0.dat)
        case = write_case(directory, spec)
        mesh, version = mesh_case(case)
        try:
            solve_case(case, spec.processes)
        except DivergedError as err:
            verdict = Convergence(False, str(err), {}, float('nan'), float('nan'))
            record = RunRecord(label, mesh.cells, None, err.iteration, verdict, {})
            return Outcome(case, mesh, version, record, time.monotonic() - start, err)
    post = directory / 'postProcessing'
    reduction = reduce(read_forces(post / FORCES / '0'),
                       read_residuals(post / SOLVER_INFO / '0' / 'solverInfo.dat'),
                       spec.rotation_deg, coefficients, limits)
    yplus = read_yplus(post / YPLUS / '0' / 'yPlus.dat', BODY)
    record = RunRecord(label, mesh.cells, yplus, reduction.iterations, reduction.convergence,
                       reduction.coefficients)
    return Outcome(case, mesh, version, record, time.monotonic() - start, None,
                   finished is not None)


def finished_run(directory: Path, spec: CaseSpec) -> tuple[Case, MeshCheck, str] | None:
    """The case in ``directory`` with its checkMesh summary and OpenFOAM version, if it is
    this very case (``case.written_case``) and its solver's log ends as a finished run
    does (OpenFOAM's closing 'End' among its last lines); else None."""
    case = written_case(directory, spec)
    if case is None:
        return None
    try:
        solver = (directory / f'log.{spec.application}').read_text(errors='replace')
        mesh = check_mesh_summary((directory / 'log.checkMesh').read_text(errors='replace'))
        banner = (directory / 'log.blockMesh').read_text(errors='replace')
    except (OSError, ToolError):
        return None
    if 'End' not in (line.strip() for line in solver.splitlines()[-4:]):
        return None  # 'End', then in parallel 'Finalising parallel run'
    if any(_RENAMED.fullmatch(path.name) for path in (directory / 'postProcessing').rglob('*')):
        return None  # a run on top of an older one's outputs: force_0.dat beside force.dat
    return case, mesh, openfoam_version(banner)
