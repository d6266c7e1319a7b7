"""Which case directories count as a finished run of a case (``pipeline.finished_run``)."""

import dataclasses

from dsm_cfd.case import MESHES, CaseSpec, FlowSpec, SolverSpec, write_case
from dsm_cfd.geometry import vehicle_body
from dsm_cfd.pipeline import finished_run
from dsm_sim.vehicle_params import VehicleParams

SPEC = CaseSpec(vehicle_body(VehicleParams()), MESHES['tiny'], FlowSpec(speed=0.5),
                SolverSpec(iterations=50), 2)


def finished_case(directory):
    """The case's files and the logs of a run that ended (no OpenFOAM needed)."""
    write_case(directory, SPEC)
    (directory / 'log.blockMesh').write_text('Build  : OPENFOAM=1912 patch=200626\n')
    (directory / 'log.checkMesh').write_text('    cells:            8361\n\nMesh OK.\n\nEnd\n')
    (directory / 'log.simpleFoam').write_text('Time = 50\n\nEnd\n\nFinalising parallel run\n')
    forces = directory / 'postProcessing' / 'forces' / '0'
    forces.mkdir(parents=True)
    (forces / 'force.dat').write_text('# Force\n')
    return forces


def test_a_finished_run_of_the_same_case_is_recognised(tmp_path):
    finished_case(tmp_path)
    case, mesh, version = finished_run(tmp_path, SPEC)
    assert case.spec == SPEC and mesh.cells == 8361 and mesh.ok
    assert version == 'v1912 (OPENFOAM=1912 patch=200626)'


def test_another_case_an_unfinished_run_or_a_run_over_older_outputs_is_not(tmp_path):
    forces = finished_case(tmp_path)
    assert finished_run(tmp_path, dataclasses.replace(SPEC, solver=SolverSpec(40))) is None
    assert finished_run(tmp_path, dataclasses.replace(
        SPEC, flow=FlowSpec(speed=0.5, direction_deg=15.0))) is None
    (forces / 'force_0.dat').write_text('# Force\n')  # beside an older run's force.dat
    assert finished_run(tmp_path, SPEC) is None
    (forces / 'force_0.dat').unlink()
    (tmp_path / 'log.simpleFoam').write_text('Time = 20\n')  # stopped half way
    assert finished_run(tmp_path, SPEC) is None
