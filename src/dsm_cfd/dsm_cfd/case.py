"""An OpenFOAM v1912 case directory from dataclasses: the mesh (blockMesh background box,
snappyHexMesh around the body's STL with boundary layers), the flow (sea water, k-omega SST)
and the solver settings.

Translation (``FlowSpec.turn_rate == 0``): simpleFoam. The domain is aligned with the flow,
inlet at -x, and the body is turned about z by 180 deg - direction: the vehicle moving in
direction beta (from +x towards +y) through still water sees the water come from beta, so at
beta = 0 its bow faces the inlet. Forces are turned back into the body frame when reduced
(:mod:`.reduce`). A seabed body has the domain's bottom as the seabed, a no-slip wall at
rest (wall functions nutkWallFunction, kqRWallFunction, omegaWallFunction) the water flows
over from the inlet; the inlet velocity is uniform by default (``boundary_layer = 0``: the
water outside the seabed's own, developing boundary layer moves at the vehicle's speed, as
for a vehicle driving through still water), or a smooth-wall log-law layer of the given
thickness (U+ = ln(E z+)/kappa, k = u*^2/sqrt(C_mu), omega = u*/(sqrt(C_mu) kappa z), the
wall functions' law) mapped onto the inlet with timeVaryingMappedFixedValue from
constant/boundaryData (v1912 has no atmBoundaryLayerInletOmega, and this needs no coded
condition). Top and sides slip, outlet fixed pressure. A free-stream body (a module) has
slip walls all round.

Turning (``turn_rate`` r != 0, no translation): SRFSimpleFoam, the whole domain in a frame
rotating at r about the vertical axis through the body origin. v1912 supports this case
cleanly: the body is a plain no-slip wall in the rotating frame, the seabed an
SRFWallVelocity wall (at rest in the inertial frame) and the far field (sides and top)
SRFVelocity with inletValue 0, relative no: the water at rest in the inertial frame, which
in the rotating frame is the rigid rotation -r x x, prescribed on the whole far field (its
net flux through the box is zero) with zero-gradient pressure and the pressure level fixed
at a point (pRefPoint); no cell zone, no AMI and no interface inside the domain, which an
MRF zone in simpleFoam would need (a cellZone made by snappyHexMesh and nonRotatingPatches
for the seabed). The velocity field is Urel. (SRFFreestreamVelocity with UInf 0 and a fixed
far-field pressure, an inletOutlet switch on a box the rotation crosses, did not converge
on a tiny mesh: the flux through the top swung and the moments reached 1e8 N m.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import CfdInputError
from .foamdict import Entries, Named, Quoted, foam_file, uniform
from .geometry import Body
from .stl import stl_text

BODY = 'body'  # the body's patch (and STL solid)
FORCES = 'forces'  # the forces function object: postProcessing/forces/0/
SOLVER_INFO = 'solverInfo'
YPLUS = 'yPlus'
KAPPA = 0.41  # von Karman constant of v1912's wall functions
WALL_E = 9.8  # smooth-wall log-law constant E of v1912's wall functions
C_MU = 0.09


@dataclass(frozen=True)
class MeshSpec:
    """The mesh; lengths in body lengths L. The domain reaches ``upstream``,
    ``downstream``, ``sideways`` and ``above`` (in free stream also below) beyond the box
    around the placed body; ``base_cell`` is the background cell; snappyHexMesh refines to
    ``surface_levels`` (min, max) at the body, ``feature_level`` at its edges and
    ``box_level`` in a box reaching the ``box_*`` distances around the body and its wake
    (each level halves the cell); ``layers`` boundary layers grow at ``expansion`` with
    ``final_thickness`` and ``min_thickness`` relative to the local cell size (v1912's
    relativeSizes)."""

    name: str
    base_cell: float
    surface_levels: tuple[int, int]
    feature_level: int
    box_level: int
    layers: int
    expansion: float = 1.2
    final_thickness: float = 0.4
    min_thickness: float = 0.1
    upstream: float = 2.0
    downstream: float = 5.0
    sideways: float = 2.0
    above: float = 2.0
    box_upstream: float = 0.25
    box_downstream: float = 1.5
    box_sideways: float = 0.25
    box_above: float = 0.25

    def __post_init__(self) -> None:
        for name in ('base_cell', 'expansion', 'final_thickness', 'min_thickness', 'upstream',
                     'downstream', 'sideways', 'above'):
            if not getattr(self, name) > 0.0:
                raise CfdInputError(f"mesh '{self.name}': {name} must be > 0")
        low, high = self.surface_levels
        if not 0 <= low <= high or min(self.feature_level, self.box_level, self.layers) < 0:
            raise CfdInputError(f"mesh '{self.name}': levels and layers must be >= 0, "
                                f'surface levels (min, max) with min <= max')

    def refined(self, name: str, factor: float) -> MeshSpec:
        """The same mesh with every cell ``factor`` times smaller."""
        return replace(self, name=name, base_cell=self.base_cell / factor)


REFINEMENT = 1.5  # cell size ratio between coarse, medium and fine
# fine: about 93,000 cells around the vehicle, what the full table affords (26 runs in
# under 3 h on 2 cores); medium and coarse 1.5 and 2.25 times coarser; finer 1.5 times
# finer, for mesh studies of single cases
_FINE = MeshSpec('fine', base_cell=1.0 / 8.0, surface_levels=(2, 3), feature_level=3,
                 box_level=1, layers=3)
_COARSE = _FINE.refined('coarse', 1.0 / REFINEMENT**2)
MESHES: dict[str, MeshSpec] = {
    'tiny': MeshSpec('tiny', base_cell=1.0 / 5.0, surface_levels=(1, 2), feature_level=2,
                     box_level=1, layers=2, upstream=1.0, downstream=2.0, sideways=1.0,
                     above=1.0, box_upstream=0.2, box_downstream=0.6, box_sideways=0.2,
                     box_above=0.2),
    'coarse': _COARSE,
    'medium': _COARSE.refined('medium', REFINEMENT),
    'fine': _FINE,
    'finer': _FINE.refined('finer', REFINEMENT),
}
STUDY_LADDER = ('coarse', 'medium', 'fine', 'finer')
"""The presets refined by ``REFINEMENT`` one after the other."""


@dataclass(frozen=True)
class FlowSpec:
    """The motion and the water. Translation at ``speed`` (m/s) in ``direction_deg`` (the
    body's motion through the water, from +x towards +y), or, with ``turn_rate`` (rad/s,
    positive counter-clockwise seen from above) not 0, turning on the spot. Sea water at
    2 degC (density kg/m^3, kinematic viscosity m^2/s, as the handbook table); inlet (far
    field) turbulence from ``turbulence_intensity`` and ``length_scale`` (m):
    k = 3/2 (I V)^2, omega = sqrt(k) / (C_mu^(1/4) l); ``boundary_layer`` (m) > 0 gives a
    seabed body a log-law inlet layer of that thickness, 0 a uniform inlet."""

    speed: float = 0.5
    direction_deg: float = 0.0
    turn_rate: float = 0.0
    density: float = 1025.0
    viscosity: float = 1.6e-6
    turbulence_intensity: float = 0.02
    length_scale: float = 0.3
    boundary_layer: float = 0.0

    def __post_init__(self) -> None:
        for name in ('density', 'viscosity', 'turbulence_intensity', 'length_scale'):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0.0):
                raise CfdInputError(f'flow: {name} must be > 0, got {getattr(self, name)!r}')
        if not (math.isfinite(self.turn_rate) and math.isfinite(self.direction_deg)):
            raise CfdInputError('flow: turn rate and direction must be finite')
        if self.turn_rate == 0.0 and not (math.isfinite(self.speed) and self.speed > 0.0):
            raise CfdInputError(f'flow: speed must be > 0 m/s, got {self.speed!r}')
        if not (math.isfinite(self.boundary_layer) and self.boundary_layer >= 0.0):
            raise CfdInputError(f'flow: boundary layer must be >= 0 m, got '
                                f'{self.boundary_layer!r}')

    @property
    def turning(self) -> bool:
        return self.turn_rate != 0.0

    def reference_speed(self, length: float) -> float:
        """V of the Reynolds number: the speed, or the end speed |r| L / 2 when turning."""
        return 0.5 * abs(self.turn_rate) * length if self.turning else self.speed

    def reynolds(self, length: float) -> float:
        """Re = V L / nu."""
        return self.reference_speed(length) * length / self.viscosity

    def turbulence(self, length: float) -> tuple[float, float]:
        """Free-stream (k, omega) from the intensity and length scale."""
        k = 1.5 * (self.turbulence_intensity * self.reference_speed(length)) ** 2
        return k, math.sqrt(k) / (C_MU**0.25 * self.length_scale)


@dataclass(frozen=True)
class SolverSpec:
    """SIMPLEC iterations and the residual targets at which the solver stops early
    (fvSolution residualControl); under-relaxation of U and of k, omega."""

    iterations: int = 1000
    residual_p: float = 1e-4
    residual_u: float = 1e-5
    residual_turbulence: float = 1e-5
    relax_u: float = 0.9
    relax_turbulence: float = 0.7

    def __post_init__(self) -> None:
        if self.iterations < 1:
            raise CfdInputError(f'iterations must be >= 1, got {self.iterations}')


TURNING_SOLVER = SolverSpec(iterations=2000, relax_u=0.6, relax_turbulence=0.5)
"""The rotating-frame case's settings. At the translation's 0.9 / 0.7 SRFSimpleFoam's
residuals level out at p 0.12 and Urel 0.22 (tiny and coarse meshes, 0.1 rad/s) and the
moment swings by 20 %. At 0.6 / 0.5 they fall below 1e-2 and 1e-4; the moment settles
slowly: on the coarse mesh it drifts by 2 % over iterations 1200-1500 and by 0.4 % over
2700-3000."""


@dataclass(frozen=True)
class CaseSpec:
    """One run: a body in a flow on a mesh, solved on ``processes`` MPI ranks."""

    body: Body
    mesh: MeshSpec
    flow: FlowSpec
    solver: SolverSpec = field(default_factory=SolverSpec)
    processes: int = 1

    def __post_init__(self) -> None:
        if self.processes < 1:
            raise CfdInputError(f'processes must be >= 1, got {self.processes}')
        if self.flow.turning and not self.body.on_seabed:
            raise CfdInputError('the turning case is a seabed body turning on the spot')

    @property
    def application(self) -> str:
        return 'SRFSimpleFoam' if self.flow.turning else 'simpleFoam'

    @property
    def velocity(self) -> str:
        """The velocity field's name: Urel in the rotating frame."""
        return 'Urel' if self.flow.turning else 'U'

    @property
    def rotation_deg(self) -> float:
        """The angle the body is turned about z from the body frame into the domain."""
        return 0.0 if self.flow.turning else 180.0 - self.flow.direction_deg


@dataclass(frozen=True)
class Domain:
    """The background box (m), its cell counts and a point in the water."""

    low: tuple[float, float, float]
    high: tuple[float, float, float]
    cells: tuple[int, int, int]
    inside: tuple[float, float, float]
    box_low: tuple[float, float, float]
    box_high: tuple[float, float, float]

    @property
    def volume(self) -> float:
        return float(np.prod(np.subtract(self.high, self.low)))


@dataclass(frozen=True)
class Case:
    """A written case: where it is, what it was written from, its domain."""

    directory: Path
    spec: CaseSpec
    domain: Domain


def domain(spec: CaseSpec) -> Domain:
    """The background box around the body as placed in the domain (turned by
    ``rotation_deg``); a seabed body's box stands on z = 0."""
    mesh, body = spec.mesh, spec.body
    length = body.length
    low, high = body.surface.rotated_z(spec.rotation_deg).bounding_box()
    if spec.flow.turning:
        reach = float(np.max(np.hypot(body.surface.vertices[:, 0], body.surface.vertices[:, 1])))
        span = reach + mesh.sideways * length
        d_low = np.array([-span, -span, 0.0])
        d_high = np.array([span, span, high[2] + mesh.above * length])
        b_low = np.array([-reach, -reach, 0.0]) - mesh.box_sideways * length
        b_high = np.array([reach, reach, high[2]]) + mesh.box_above * length
    else:
        d_low = low - length * np.array([mesh.upstream, mesh.sideways, mesh.above])
        d_high = high + length * np.array([mesh.downstream, mesh.sideways, mesh.above])
        b_low = low - length * np.array([mesh.box_upstream, mesh.box_sideways, mesh.box_above])
        b_high = high + length * np.array([mesh.box_downstream, mesh.box_sideways,
                                           mesh.box_above])
    if body.on_seabed:
        d_low[2] = 0.0
        b_low[2] = 0.0
    size = mesh.base_cell * length
    cells = tuple(max(1, round(float(e) / size)) for e in d_high - d_low)
    # upstream of the refinement box, at irrational fractions: never on a cell face
    inside = d_low + np.array([0.318309886, 0.414213562, 0.577215665]) * (b_low - d_low)
    if body.on_seabed:
        inside[2] = high[2] + 0.414213562 * (d_high[2] - high[2])
    return Domain(_point(d_low), _point(d_high), cells, _point(inside), _point(b_low),
                  _point(b_high))


def _point(values: np.ndarray) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in values)
    return (x, y, z)


def write_case(directory: Path, spec: CaseSpec) -> Case:
    """Write every file of the case into ``directory`` (created); the initial fields go to
    0.orig (copied to 0 after meshing, as snappyHexMesh would rewrite 0)."""
    box = domain(spec)
    directory.mkdir(parents=True, exist_ok=True)
    for relative, text in all_files(spec, box).items():
        path = directory / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding='ascii')
    return Case(directory, spec, box)


def written_case(directory: Path, spec: CaseSpec) -> Case | None:
    """The case ``directory`` already holds, if every file ``write_case`` would write there
    is there with the same text (the same body, mesh, flow and solver); else None."""
    box = domain(spec)
    for relative, text in all_files(spec, box).items():
        try:
            if (directory / relative).read_text(encoding='ascii') != text:
                return None
        except (OSError, UnicodeDecodeError):
            return None
    return Case(directory, spec, box)


def all_files(spec: CaseSpec, box: Domain) -> dict[str, str]:
    """``case_files`` and the body's surface, placed in the domain."""
    surface = spec.body.surface.rotated_z(spec.rotation_deg).renamed(BODY)
    return {**case_files(spec, box), f'constant/triSurface/{BODY}.stl': stl_text([surface])}


def case_files(spec: CaseSpec, box: Domain) -> dict[str, str]:
    """The text of each dictionary by its path in the case."""
    patches = _patches(spec)
    files = {
        'system/controlDict': foam_file('controlDict', control_dict(spec)),
        'system/blockMeshDict': foam_file('blockMeshDict', block_mesh_dict(box, patches)),
        'system/surfaceFeatureExtractDict': foam_file('surfaceFeatureExtractDict',
                                                      feature_dict()),
        'system/snappyHexMeshDict': foam_file('snappyHexMeshDict',
                                              snappy_dict(spec, box, patches)),
        'system/meshQualityDict': foam_file('meshQualityDict', MESH_QUALITY),
        'system/fvSchemes': foam_file('fvSchemes', fv_schemes(spec)),
        'system/fvSolution': foam_file('fvSolution', fv_solution(spec, box)),
        'system/decomposeParDict': foam_file('decomposeParDict', decompose_dict(spec)),
        'constant/transportProperties': foam_file('transportProperties', {
            'transportModel': 'Newtonian', 'nu': spec.flow.viscosity}),
        'constant/turbulenceProperties': foam_file('turbulenceProperties', {
            'simulationType': 'RAS',
            'RAS': {'RASModel': 'kOmegaSST', 'turbulence': 'on', 'printCoeffs': 'on'}}),
    }
    if spec.flow.turning:
        files['constant/SRFProperties'] = foam_file('SRFProperties', {
            'SRFModel': 'rpm', 'origin': (0.0, 0.0, 0.0), 'axis': (0.0, 0.0, 1.0),
            'rpmCoeffs': {'rpm': spec.flow.turn_rate * 60.0 / (2.0 * math.pi)}})
    for name, (foam_class, dimensions, internal, boundary) in initial_fields(spec,
                                                                             patches).items():
        files[f'0.orig/{name}'] = foam_file(name, {
            'dimensions': dimensions, 'internalField': internal, 'boundaryField': boundary},
            foam_class)
    if _log_inlet(spec):
        files.update(inlet_profile_files(spec, box))
    return files


@dataclass(frozen=True)
class _Patch:
    """A background-box patch: its name, type and role (inlet, outlet, slip, seabed,
    farfield) and the box faces (x-, x+, y-, y+, z-, z+) it holds."""

    name: str
    kind: str
    role: str
    sides: tuple[str, ...]


def _patches(spec: CaseSpec) -> tuple[_Patch, ...]:
    bottom = (_Patch('seabed', 'wall', 'seabed', ('z-',)) if spec.body.on_seabed
              else _Patch('bottom', 'patch', 'slip', ('z-',)))
    if spec.flow.turning:
        return (_Patch('farField', 'patch', 'farfield', ('x-', 'x+', 'y-', 'y+', 'z+')), bottom)
    return (_Patch('inlet', 'patch', 'inlet', ('x-',)),
            _Patch('outlet', 'patch', 'outlet', ('x+',)),
            _Patch('sides', 'patch', 'slip', ('y-', 'y+')),
            _Patch('top', 'patch', 'slip', ('z+',)), bottom)


# the box's corners 0..7 as blockMesh numbers them, and each face outward-oriented
_BOX_FACES = {'x-': (0, 4, 7, 3), 'x+': (1, 2, 6, 5), 'y-': (0, 1, 5, 4), 'y+': (3, 7, 6, 2),
              'z-': (0, 3, 2, 1), 'z+': (4, 5, 6, 7)}


def block_mesh_dict(box: Domain, patches: tuple[_Patch, ...]) -> Entries:
    """One hex block of near-cubic cells over the domain."""
    (x0, y0, z0), (x1, y1, z1) = box.low, box.high
    corners = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
               (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    return {
        'scale': 1,
        'vertices': corners,
        'blocks': [f'hex (0 1 2 3 4 5 6 7) ({box.cells[0]} {box.cells[1]} {box.cells[2]}) '
                   'simpleGrading (1 1 1)'],
        'edges': [],
        'boundary': [Named(p.name, {'type': p.kind,
                                    'faces': [_BOX_FACES[s] for s in p.sides]})
                     for p in patches],
        'mergePatchPairs': [],
    }


def decompose_dict(spec: CaseSpec) -> Entries:
    """Equal cell counts in slabs along the flow (hierarchical): Debian's v1912 build ships
    only the stub libraries of scotch, metis and kahip ("Attempted to use <scotch> without
    the scotchDecomp library loaded")."""
    return {'numberOfSubdomains': spec.processes, 'method': 'hierarchical',
            'hierarchicalCoeffs': {'n': (spec.processes, 1, 1), 'order': 'xyz'}}


def feature_dict() -> Entries:
    """surfaceFeatureExtract: the body's edges sharper than 30 deg (included angle 150)."""
    return {f'{BODY}.stl': {
        'extractionMethod': 'extractFromSurface',
        'includedAngle': 150,
        'subsetFeatures': {'nonManifoldEdges': False, 'openEdges': True},
        'writeObj': False,
    }}


def snappy_dict(spec: CaseSpec, box: Domain, patches: tuple[_Patch, ...]) -> Entries:
    """Castellate around the body's STL, snap to it and its feature edges, add layers on
    the body (and the seabed)."""
    mesh = spec.mesh
    walls = [BODY] + [p.name for p in patches if p.kind == 'wall']
    return {
        'castellatedMesh': True,
        'snap': True,
        'addLayers': mesh.layers > 0,
        'geometry': {
            f'{BODY}.stl': {'type': 'triSurfaceMesh', 'name': BODY},
            'refinementBox': {'type': 'searchableBox', 'min': box.box_low,
                              'max': box.box_high},
        },
        'castellatedMeshControls': {
            'maxLocalCells': 2_000_000,
            'maxGlobalCells': 20_000_000,
            'minRefinementCells': 0,
            'maxLoadUnbalance': 0.10,
            'nCellsBetweenLevels': 3,
            'features': [{'file': Quoted(f'{BODY}.eMesh'), 'level': mesh.feature_level}],
            'refinementSurfaces': {BODY: {'level': mesh.surface_levels,
                                          'patchInfo': {'type': 'wall'}}},
            'resolveFeatureAngle': 30,
            'refinementRegions': {'refinementBox': {'mode': 'inside',
                                                    'levels': ((1e15, mesh.box_level),)}},
            'locationInMesh': box.inside,
            'allowFreeStandingZoneFaces': True,
        },
        'snapControls': {
            'nSmoothPatch': 3,
            'tolerance': 2.0,
            'nSolveIter': 50,
            'nRelaxIter': 5,
            'nFeatureSnapIter': 10,
            'implicitFeatureSnap': False,
            'explicitFeatureSnap': True,
            'multiRegionFeatureSnap': False,
        },
        'addLayersControls': {
            'relativeSizes': True,
            'layers': {Quoted(f'({"|".join(walls)})'): {'nSurfaceLayers': mesh.layers}},
            'expansionRatio': mesh.expansion,
            'finalLayerThickness': mesh.final_thickness,
            'minThickness': mesh.min_thickness,
            'nGrow': 0,
            'featureAngle': 60,
            'slipFeatureAngle': 30,
            'nRelaxIter': 3,
            'nSmoothSurfaceNormals': 1,
            'nSmoothNormals': 3,
            'nSmoothThickness': 10,
            'maxFaceThicknessRatio': 0.5,
            'maxThicknessToMedialRatio': 0.3,
            'minMedialAxisAngle': 90,
            'nBufferCellsNoExtrude': 0,
            'nLayerIter': 50,
        },
        'meshQualityControls': {
            '#include': Quoted('meshQualityDict'),
            'nSmoothScale': 4,
            'errorReduction': 0.75,
        },
        'mergeTolerance': 1e-6,
    }


MESH_QUALITY: Entries = {
    'maxNonOrtho': 65,
    'maxBoundarySkewness': 20,
    'maxInternalSkewness': 4,
    'maxConcave': 80,
    'minVol': 1e-13,
    'minTetQuality': 1e-15,
    'minArea': -1,
    'minTwist': 0.02,
    'minDeterminant': 0.001,
    'minFaceWeight': 0.02,
    'minVolRatio': 0.01,
    'minTriangleTwist': -1,
}


def control_dict(spec: CaseSpec) -> Entries:
    """The solver, the iterations (steady: one time step each, written at the end), and
    the function objects: forces on the body about the body origin every iteration,
    solverInfo (the initial residuals of U, p, k, omega every iteration) and yPlus on the
    walls at the final write."""
    iterations = spec.solver.iterations
    return {
        'application': spec.application,
        'startFrom': 'startTime',
        'startTime': 0,
        'stopAt': 'endTime',
        'endTime': iterations,
        'deltaT': 1,
        'writeControl': 'timeStep',
        'writeInterval': iterations,
        'purgeWrite': 0,
        'writeFormat': 'ascii',
        'writePrecision': 8,
        'writeCompression': 'off',
        'timeFormat': 'general',
        'timePrecision': 8,
        'runTimeModifiable': False,
        'functions': {
            FORCES: {
                'type': 'forces',
                'libs': (Quoted('libforces.so'),),
                'writeControl': 'timeStep',
                'writeInterval': 1,
                'log': False,
                'patches': (BODY,),
                'p': 'p',
                'U': spec.velocity,
                'rho': 'rhoInf',
                'rhoInf': spec.flow.density,
                'CofR': (0.0, 0.0, 0.0),
            },
            SOLVER_INFO: {
                'type': 'solverInfo',
                'libs': (Quoted('libutilityFunctionObjects.so'),),
                'fields': (spec.velocity, 'p', 'k', 'omega'),
                'writeResidualFields': False,
                'writeControl': 'timeStep',
                'writeInterval': 1,
            },
            YPLUS: {
                'type': 'yPlus',
                'libs': (Quoted('libfieldFunctionObjects.so'),),
                'U': spec.velocity,
                'writeControl': 'writeTime',
            },
        },
    }


def fv_schemes(spec: CaseSpec) -> Entries:
    """Second-order upwind (limited) momentum, first-order upwind turbulence."""
    u = spec.velocity
    return {
        'ddtSchemes': {'default': 'steadyState'},
        'gradSchemes': {'default': 'Gauss linear', f'grad({u})': 'cellLimited Gauss linear 1',
                        'grad(k)': 'cellLimited Gauss linear 1',
                        'grad(omega)': 'cellLimited Gauss linear 1'},
        'divSchemes': {
            'default': 'none',
            f'div(phi,{u})': f'bounded Gauss linearUpwindV grad({u})',
            'div(phi,k)': 'bounded Gauss upwind',
            'div(phi,omega)': 'bounded Gauss upwind',
            'div((nuEff*dev2(T(grad(' + u + ')))))': 'Gauss linear',
        },
        'laplacianSchemes': {'default': 'Gauss linear limited corrected 0.5'},
        'interpolationSchemes': {'default': 'linear'},
        'snGradSchemes': {'default': 'limited corrected 0.5'},
        'wallDist': {'method': 'meshWave'},
    }


def fv_solution(spec: CaseSpec, box: Domain) -> Entries:
    """GAMG for p, Gauss-Seidel for the rest, SIMPLEC with residualControl; the turning
    case, without a fixed-pressure boundary, fixes p = 0 at the point in the water."""
    solver = spec.solver
    smooth = {'solver': 'smoothSolver', 'smoother': 'GaussSeidel', 'tolerance': 1e-8,
              'relTol': 0.1, 'nSweeps': 1}
    u = spec.velocity
    return {
        'solvers': {
            'p': {'solver': 'GAMG', 'smoother': 'GaussSeidel', 'tolerance': 1e-7,
                  'relTol': 0.01},
            Quoted(f'({u}|k|omega)'): smooth,
        },
        'SIMPLE': {
            'nNonOrthogonalCorrectors': 1,
            'consistent': True,
            **({'pRefPoint': box.inside, 'pRefValue': 0.0} if spec.flow.turning else {}),
            'residualControl': {'p': solver.residual_p, u: solver.residual_u,
                                Quoted('(k|omega)'): solver.residual_turbulence},
        },
        'relaxationFactors': {
            'equations': {u: solver.relax_u, Quoted('(k|omega)'): solver.relax_turbulence},
        },
    }


def _log_inlet(spec: CaseSpec) -> bool:
    return spec.body.on_seabed and not spec.flow.turning and spec.flow.boundary_layer > 0.0


def initial_fields(spec: CaseSpec, patches: tuple[_Patch, ...]
                   ) -> dict[str, tuple[str, str, str, Entries]]:
    """(class, dimensions, internal field, boundary conditions) of U (Urel), p, k, omega,
    nut."""
    flow = spec.flow
    k_inf, omega_inf = flow.turbulence(spec.body.length)
    speed = 0.0 if flow.turning else flow.speed
    u_inf = (speed, 0.0, 0.0)
    mapped_vector = {'type': 'timeVaryingMappedFixedValue', 'offset': (0.0, 0.0, 0.0),
                     'setAverage': False}
    mapped = {**mapped_vector, 'offset': 0.0}  # the offset has the field's type
    log_inlet = _log_inlet(spec)
    u: Entries = {BODY: {'type': 'noSlip'}}
    p: Entries = {BODY: {'type': 'zeroGradient'}}
    k: Entries = {BODY: {'type': 'kqRWallFunction', 'value': uniform(k_inf)}}
    omega: Entries = {BODY: {'type': 'omegaWallFunction',
                                      'value': uniform(omega_inf)}}
    nut: Entries = {BODY: {'type': 'nutkWallFunction', 'value': uniform(0.0)}}
    for patch in patches:
        name = patch.name
        nut[name] = {'type': 'calculated', 'value': uniform(0.0)}
        if patch.role == 'inlet':
            u[name] = (mapped_vector if log_inlet
                       else {'type': 'fixedValue', 'value': uniform(u_inf)})
            p[name] = {'type': 'zeroGradient'}
            k[name] = mapped if log_inlet else {'type': 'fixedValue', 'value': uniform(k_inf)}
            omega[name] = (mapped if log_inlet
                           else {'type': 'fixedValue', 'value': uniform(omega_inf)})
        elif patch.role == 'outlet':
            u[name] = {'type': 'inletOutlet', 'inletValue': uniform((0.0, 0.0, 0.0)),
                       'value': uniform(u_inf)}
            p[name] = {'type': 'fixedValue', 'value': uniform(0.0)}
            k[name] = {'type': 'inletOutlet', 'inletValue': uniform(k_inf),
                       'value': uniform(k_inf)}
            omega[name] = {'type': 'inletOutlet', 'inletValue': uniform(omega_inf),
                           'value': uniform(omega_inf)}
        elif patch.role == 'slip':
            for entries in (u, p, k, omega, nut):
                entries[name] = {'type': 'slip'}
        elif patch.role == 'farfield':
            u[name] = {'type': 'SRFVelocity', 'inletValue': uniform((0.0, 0.0, 0.0)),
                       'relative': False, 'value': uniform((0.0, 0.0, 0.0))}
            p[name] = {'type': 'zeroGradient'}
            k[name] = {'type': 'inletOutlet', 'inletValue': uniform(k_inf),
                       'value': uniform(k_inf)}
            omega[name] = {'type': 'inletOutlet', 'inletValue': uniform(omega_inf),
                           'value': uniform(omega_inf)}
        else:  # the seabed: a no-slip wall at rest (in the inertial frame when turning)
            u[name] = ({'type': 'SRFWallVelocity', 'value': uniform((0.0, 0.0, 0.0))}
                       if flow.turning else {'type': 'noSlip'})
            p[name] = {'type': 'zeroGradient'}
            k[name] = {'type': 'kqRWallFunction', 'value': uniform(k_inf)}
            omega[name] = {'type': 'omegaWallFunction', 'value': uniform(omega_inf)}
            nut[name] = {'type': 'nutkWallFunction', 'value': uniform(0.0)}
    vector, scalar = 'volVectorField', 'volScalarField'
    return {
        spec.velocity: (vector, '[0 1 -1 0 0 0 0]', uniform(u_inf), u),
        'p': (scalar, '[0 2 -2 0 0 0 0]', uniform(0.0), p),
        'k': (scalar, '[0 2 -2 0 0 0 0]', uniform(k_inf), k),
        'omega': (scalar, '[0 0 -1 0 0 0 0]', uniform(omega_inf), omega),
        'nut': (scalar, '[0 2 -1 0 0 0 0]', uniform(0.0), nut),
    }


@dataclass(frozen=True)
class LogLayer:
    """A smooth-wall log-law layer of thickness ``delta`` (m) with speed ``speed`` at and
    above its top: U(z) = u*/kappa ln(E z u*/nu) (U+ = z+ below z+ = 11.53), k = u*^2 /
    sqrt(C_mu), omega = u*/(sqrt(C_mu) kappa z); free-stream k, omega above where larger."""

    speed: float
    delta: float
    viscosity: float

    @property
    def friction_velocity(self) -> float:
        """u* from U(delta) = speed, by Newton's method on u* (ln(E delta u*/nu)) = kappa U."""
        u_star = self.speed / 25.0
        for _ in range(50):
            log = math.log(WALL_E * self.delta * u_star / self.viscosity)
            step = (u_star * log - KAPPA * self.speed) / (log + 1.0)
            u_star -= step
            if abs(step) < 1e-12 * u_star:
                break
        return u_star

    def velocity(self, z: np.ndarray) -> np.ndarray:
        u_star = self.friction_velocity
        z_plus = np.maximum(z, 0.0) * u_star / self.viscosity
        law = np.where(z_plus > 11.53, np.log(WALL_E * np.maximum(z_plus, 1e-300)) / KAPPA,
                       z_plus)
        return np.where(z >= self.delta, self.speed, u_star * law)

    def k(self, z: np.ndarray, k_inf: float) -> np.ndarray:
        return np.where(z >= self.delta, k_inf,
                        np.maximum(self.friction_velocity**2 / math.sqrt(C_MU), k_inf))

    def omega(self, z: np.ndarray, omega_inf: float) -> np.ndarray:
        wall = self.friction_velocity / (math.sqrt(C_MU) * KAPPA * np.maximum(z, 1e-6))
        return np.where(z >= self.delta, omega_inf, np.maximum(wall, omega_inf))


def inlet_profile_files(spec: CaseSpec, box: Domain) -> dict[str, str]:
    """constant/boundaryData/inlet: points on the inlet plane (two columns across it,
    heights clustered at the seabed) and U, k, omega there, for
    timeVaryingMappedFixedValue."""
    layer = LogLayer(spec.flow.speed, spec.flow.boundary_layer, spec.flow.viscosity)
    k_inf, omega_inf = spec.flow.turbulence(spec.body.length)
    x0, y0, _ = box.low
    _, y1, z1 = box.high
    heights = np.unique(np.concatenate([[0.0], np.geomspace(1e-4, z1, 80), [z1]]))
    heights = np.unique(np.concatenate([heights, [spec.flow.boundary_layer]]))
    heights = heights[heights <= z1]
    points = [(x0, y, z) for y in (y0, y1) for z in heights]
    z = np.array([p[2] for p in points])
    u = layer.velocity(z)
    base = 'constant/boundaryData/inlet'
    return {
        f'{base}/points': _foam_list([_vector(p) for p in points]),
        f'{base}/0/U': _foam_list([_vector((v, 0.0, 0.0)) for v in u]),
        f'{base}/0/k': _foam_list([repr(float(v)) for v in layer.k(z, k_inf)]),
        f'{base}/0/omega': _foam_list([repr(float(v)) for v in layer.omega(z, omega_inf)]),
    }


def _vector(values: Sequence[float]) -> str:
    return '(' + ' '.join(repr(float(v)) for v in values) + ')'


def _foam_list(items: list[str]) -> str:
    """A bare OpenFOAM list (the boundaryData format): the count, then the items."""
    return '\n'.join([f'{len(items)}', '(', *items, ')', ''])
