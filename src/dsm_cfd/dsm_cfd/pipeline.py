"""One run from its specification to a table record: write the case, mesh it, solve it,
read the function objects' files and reduce them; a diverged solver becomes a
non-converged record that says where it diverged."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .case import BODY, FORCES, SOLVER_INFO, YPLUS, Case, CaseSpec, write_case
from .errors import DivergedError
from .reduce import (
    Coefficient,
    Convergence,
    ConvergenceLimits,
    read_forces,
    read_residuals,
    read_yplus,
    reduce,
)
from .run import MeshCheck, mesh_case, require_openfoam, solve_case
from .tables import RunRecord


@dataclass(frozen=True)
class Outcome:
    """A finished run: the case, checkMesh's summary, the OpenFOAM version, the record for
    the table, the wall time (s), and the divergence if the solver diverged."""

    case: Case
    mesh: MeshCheck
    openfoam: str
    record: RunRecord
    seconds: float
    diverged: DivergedError | None


def run_and_reduce(directory: Path, spec: CaseSpec, coefficients: Sequence[Coefficient],
                   limits: ConvergenceLimits, label: str) -> Outcome:
    """Write the case into ``directory``, run it, reduce it to ``coefficients``."""
    require_openfoam(spec.application, spec.processes)
    start = time.monotonic()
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
    return Outcome(case, mesh, version, record, time.monotonic() - start, None)
