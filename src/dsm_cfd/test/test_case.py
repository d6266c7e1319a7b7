"""Case directories: every file, the boundary conditions of each kind of case, the domain,
the log-law inlet; where OpenFOAM is installed, foamDictionary parses every dictionary and
blockMesh + snappyHexMesh + checkMesh mesh a tiny vehicle case to 'Mesh OK'."""

import dataclasses
import math
import subprocess

import numpy as np
import pytest

from dsm_cfd.case import (
    MESHES,
    REFINEMENT,
    CaseSpec,
    FlowSpec,
    LogLayer,
    SolverSpec,
    domain,
    write_case,
)
from dsm_cfd.errors import CfdInputError
from dsm_cfd.geometry import module_body, vehicle_body
from dsm_cfd.run import mesh_case, openfoam_environment, solve_case
from dsm_cfd.stl import read_stl
from dsm_sim.riser.params import ModuleParams
from dsm_sim.vehicle_params import VehicleParams

VEHICLE = vehicle_body(VehicleParams())
MODULE = module_body(ModuleParams(buoyancy=1.0, arc_position=0.0, mass_in_air=1.0,
                                  diameter=1.33, length=3.0))
COMMON = ['system/controlDict', 'system/blockMeshDict', 'system/surfaceFeatureExtractDict',
          'system/snappyHexMeshDict', 'system/meshQualityDict', 'system/fvSchemes',
          'system/fvSolution', 'system/decomposeParDict', 'constant/transportProperties',
          'constant/turbulenceProperties', 'constant/triSurface/body.stl', '0.orig/p',
          '0.orig/k', '0.orig/omega', '0.orig/nut']


def files_of(directory):
    return sorted(str(p.relative_to(directory)) for p in directory.rglob('*') if p.is_file())


def test_vehicle_case_has_every_file_and_the_seabed_conditions(tmp_path):
    spec = CaseSpec(VEHICLE, MESHES['tiny'], FlowSpec(speed=0.5), SolverSpec(iterations=7))
    write_case(tmp_path, spec)
    assert files_of(tmp_path) == sorted([*COMMON, '0.orig/U'])
    u = (tmp_path / '0.orig/U').read_text()
    assert 'inlet\n    {\n        type            fixedValue;\n        value           ' \
           'uniform (0.5 0 0);' in u
    assert 'seabed\n    {\n        type            noSlip;' in u
    assert 'top\n    {\n        type            slip;' in u
    nut = (tmp_path / '0.orig/nut').read_text()
    assert nut.count('nutkWallFunction') == 2  # body and seabed
    control = (tmp_path / 'system/controlDict').read_text()
    assert 'application     simpleFoam;' in control and 'endTime         7;' in control
    assert 'CofR            (0 0 0);' in control and 'patches         (body);' in control
    assert 'rhoInf          1025;' in control
    assert '"(body|seabed)"' in (tmp_path / 'system/snappyHexMeshDict').read_text()
    blocks = (tmp_path / 'system/blockMeshDict').read_text()
    assert 'seabed\n    {\n        type            wall;' in blocks


def test_the_body_faces_the_water_coming_from_the_direction_of_motion(tmp_path):
    """The body-frame point furthest along the motion lands furthest upstream (-x): bow to
    the inlet at beta = 0, port side at beta = 90 (an off-centre body tells the senses
    apart)."""
    body = dataclasses.replace(VEHICLE, surface=VEHICLE.surface.translated((1.0, 2.0, 0.0)))
    for direction in (0.0, 45.0, 90.0, 180.0):
        spec = CaseSpec(body, MESHES['tiny'], FlowSpec(direction_deg=direction))
        write_case(tmp_path / str(direction), spec)
        (placed,) = read_stl(tmp_path / str(direction) / 'constant/triSurface/body.stl')
        beta = math.radians(direction)
        ahead = body.surface.vertices[:, :2] @ np.array([math.cos(beta), math.sin(beta)])
        assert -placed.vertices[:, 0].min() == pytest.approx(ahead.max())


def test_turning_case_rotates_the_frame_and_keeps_seabed_and_far_field_at_rest(tmp_path):
    spec = CaseSpec(VEHICLE, MESHES['tiny'], FlowSpec(turn_rate=0.1))
    write_case(tmp_path, spec)
    assert files_of(tmp_path) == sorted([*COMMON, '0.orig/Urel', 'constant/SRFProperties'])
    srf = (tmp_path / 'constant/SRFProperties').read_text()
    rpm = float(srf.split('rpm ')[-1].split(';')[0])
    assert rpm == pytest.approx(0.1 * 60 / (2 * math.pi))
    assert 'axis            (0 0 1);' in srf and 'origin          (0 0 0);' in srf
    u = (tmp_path / '0.orig/Urel').read_text()
    assert 'seabed\n    {\n        type            SRFWallVelocity;' in u
    assert 'farField\n    {\n        type            SRFVelocity;' in u
    assert 'relative        false;' in u
    assert 'application     SRFSimpleFoam;' in (tmp_path / 'system/controlDict').read_text()
    assert 'pRefPoint' in (tmp_path / 'system/fvSolution').read_text()
    box = domain(spec)
    assert box.low[2] == 0.0 and box.low[0] == pytest.approx(-box.high[0])


def test_module_case_is_free_stream_with_slip_walls(tmp_path):
    spec = CaseSpec(MODULE, MESHES['tiny'], FlowSpec(speed=0.5, direction_deg=90.0))
    write_case(tmp_path, spec)
    u = (tmp_path / '0.orig/U').read_text()
    assert 'seabed' not in u and 'bottom\n    {\n        type            slip;' in u
    box = domain(spec)
    assert box.low[2] < -MODULE.length and box.high[2] > MODULE.length
    with pytest.raises(CfdInputError, match='turning'):
        CaseSpec(MODULE, MESHES['tiny'], FlowSpec(turn_rate=0.1))


def test_domain_sizes_follow_the_mesh_spec():
    spec = CaseSpec(VEHICLE, MESHES['coarse'], FlowSpec())
    box = domain(spec)
    length = VEHICLE.length
    mesh = MESHES['coarse']
    assert box.low[0] == pytest.approx(-length / 2 - mesh.upstream * length)
    assert box.high[0] == pytest.approx(length / 2 + mesh.downstream * length)
    assert box.high[2] == pytest.approx(3.0 - 0.05 + mesh.above * length)
    def cell_size(box):
        return (box.volume / np.prod(box.cells)) ** (1.0 / 3.0)

    assert cell_size(box) == pytest.approx(mesh.base_cell * length, rel=0.05)
    medium = domain(CaseSpec(VEHICLE, MESHES['medium'], FlowSpec()))
    assert cell_size(box) / cell_size(medium) == pytest.approx(REFINEMENT, rel=0.05)
    assert MESHES['fine'].base_cell * REFINEMENT**2 == pytest.approx(mesh.base_cell)


def test_log_layer_meets_the_speed_at_its_top_and_the_wall_law_below():
    layer = LogLayer(speed=0.5, delta=3.0, viscosity=1.6e-6)
    u_star = layer.friction_velocity
    assert u_star * math.log(9.8 * 3.0 * u_star / 1.6e-6) / 0.41 == pytest.approx(0.5)
    z = np.array([1e-6, 0.01, 1.0, 2.999, 3.0, 10.0])
    u = layer.velocity(z)
    assert u[-2:] == pytest.approx([0.5, 0.5])
    assert u[0] == pytest.approx(u_star**2 * 1e-6 / 1.6e-6)  # viscous sublayer
    assert np.all(np.diff(u) >= 0.0)
    assert layer.k(np.array([1.0]), 0.0)[0] == pytest.approx(u_star**2 / 0.3)
    assert layer.omega(np.array([1.0]), 0.0)[0] == pytest.approx(u_star / (0.3 * 0.41))


def test_log_inlet_writes_the_mapped_boundary_data(tmp_path):
    spec = CaseSpec(VEHICLE, MESHES['tiny'], FlowSpec(boundary_layer=3.0))
    write_case(tmp_path, spec)
    base = tmp_path / 'constant/boundaryData/inlet'
    points = (base / 'points').read_text().split('\n')
    count = int(points[0])
    assert points[1] == '(' and len(points) == count + 4
    for name in ('U', 'k', 'omega'):
        assert int((base / '0' / name).read_text().split('\n')[0]) == count
    mapped = 'timeVaryingMappedFixedValue;\n        offset          '
    assert mapped + '(0 0 0);' in (tmp_path / '0.orig/U').read_text()
    for name in ('k', 'omega'):  # the offset has the field's type
        assert mapped + '0;' in (tmp_path / '0.orig' / name).read_text()


def test_bad_specs_are_refused():
    with pytest.raises(CfdInputError, match='speed must be > 0'):
        FlowSpec(speed=0.0)
    with pytest.raises(CfdInputError, match='iterations'):
        SolverSpec(iterations=0)
    with pytest.raises(CfdInputError, match='processes'):
        CaseSpec(VEHICLE, MESHES['tiny'], FlowSpec(), processes=0)


@pytest.mark.openfoam
@pytest.mark.parametrize('flow', [FlowSpec(), FlowSpec(turn_rate=0.1),
                                  FlowSpec(boundary_layer=3.0)], ids=['simple', 'srf', 'log'])
def test_foam_dictionary_parses_every_generated_dictionary(tmp_path, flow):
    write_case(tmp_path, CaseSpec(VEHICLE, MESHES['tiny'], flow, processes=2))
    dictionaries = [p for p in tmp_path.rglob('*') if p.is_file() and p.parent.name != 'inlet'
                    and p.suffix != '.stl' and 'boundaryData' not in str(p)]
    assert len(dictionaries) >= 15
    for path in dictionaries:
        done = subprocess.run(['foamDictionary', str(path)], cwd=tmp_path, text=True,
                              capture_output=True, env=openfoam_environment('foamDictionary',
                                                                            tmp_path))
        assert done.returncode == 0, f'{path}: {done.stdout[-500:]} {done.stderr[-500:]}'


@pytest.mark.openfoam
@pytest.mark.slow
def test_tiny_vehicle_mesh_is_ok(tmp_path):
    case = write_case(tmp_path, CaseSpec(VEHICLE, MESHES['tiny'], FlowSpec()))
    check, version = mesh_case(case)
    assert check.ok, check.failed
    assert 1000 < check.cells < 50000
    assert version.startswith('v')
    assert (tmp_path / '0' / 'U').is_file() and (tmp_path / 'log.snappyHexMesh').is_file()
    boundary = (tmp_path / 'constant/polyMesh/boundary').read_text()
    assert 'body' in boundary and 'seabed' in boundary


@pytest.mark.openfoam
@pytest.mark.slow
@pytest.mark.parametrize('flow', [FlowSpec(turn_rate=0.1), FlowSpec(boundary_layer=3.0)],
                         ids=['srf', 'log'])
def test_turning_and_log_inlet_cases_solve_in_parallel(tmp_path, flow):
    """A few iterations on 2 ranks: v1912 accepts every boundary condition (SRFVelocity,
    SRFWallVelocity; the mapped inlet reading constant/boundaryData from the processors)."""
    spec = CaseSpec(VEHICLE, MESHES['tiny'], flow, SolverSpec(iterations=5), processes=2)
    case = write_case(tmp_path, spec)
    mesh_case(case)
    assert solve_case(case, 2) == 5
    moments = (tmp_path / 'postProcessing/forces/0/moment.dat').read_text().splitlines()
    assert moments[-1].startswith('5')
