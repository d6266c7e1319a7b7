"""The ``dsm cfd`` verb: ``dsm cfd vehicle|turning|module|stl FILE|mesh-study|merge``.

Cases run one after another, each on ``--processes`` MPI ranks, under ``--out`` (default
bags/cfd/<what>, as ``dsm sweep`` puts its studies under bags/sweeps/); the table goes to
``--table`` (default in the output directory). Progress and results go to stdout; bad input
(a non-closed STL, OpenFOAM missing, a diverged case, a bad range) is one line on stderr
and exit status 2.
"""

from __future__ import annotations

import argparse
import datetime
import math
import re
import shlex
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from dsm_sim.riser.params import ModuleParams

from .case import (
    MESHES,
    REFINEMENT,
    STUDY_LADDER,
    TURNING_SOLVER,
    CaseSpec,
    FlowSpec,
    MeshSpec,
    SolverSpec,
    domain,
)
from .config import config_files, module_params, vehicle_params
from .errors import CfdError, CfdInputError
from .geometry import Body, module_body, stl_body, vehicle_body
from .pipeline import Outcome, run_and_reduce
from .reduce import (
    Coefficient,
    ConvergenceLimits,
    drag_coefficient,
    translation_coefficients,
    turning_coefficient,
)
from .study import mesh_study, study_text
from .tables import (
    MODULE_DRAG,
    MODULE_DRAG_DEFINITION,
    STL_DRAG_DEFINITION,
    VEHICLE_DRAG,
    VEHICLE_DRAG_DEFINITION,
    VEHICLE_TURNING,
    VEHICLE_TURNING_DEFINITION,
    Provenance,
    Row,
    merge_tables,
    write_table,
)

EXIT_BAD_INPUT = 2
_RANGE = re.compile(r'^([^:]+):([^:]+):([^:]+)$')


class CfdVerb:
    """CFD (OpenFOAM v1912) of the vehicle's and the buoyancy modules' fluid resistance."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        common = argparse.ArgumentParser(add_help=False)
        common.add_argument('--mesh', choices=tuple(MESHES), default='fine',
                            help='mesh preset (default fine; tiny is for tests)')
        common.add_argument('--processes', default='1', metavar='N',
                            help='MPI ranks per case (default 1)')
        common.add_argument('--iterations', default=None, metavar='N',
                            help='SIMPLEC iterations at most (default '
                                 f'{SolverSpec().iterations}, turning '
                                 f'{TURNING_SOLVER.iterations})')
        common.add_argument('--relaxation', nargs=2, default=None, metavar=('U', 'K'),
                            help='under-relaxation of U and of k, omega, each in (0, 1] '
                                 f'(default {SolverSpec().relax_u:g} '
                                 f'{SolverSpec().relax_turbulence:g}, turning '
                                 f'{TURNING_SOLVER.relax_u:g} '
                                 f'{TURNING_SOLVER.relax_turbulence:g})')
        common.add_argument('--window', default=str(ConvergenceLimits().window), metavar='N',
                            help='iterations averaged for the coefficients (default '
                                 f'{ConvergenceLimits().window})')
        common.add_argument('--out', type=Path, default=None,
                            help='directory of the cases (default bags/cfd/<what>)')
        common.add_argument('--table', type=Path, default=None,
                            help='the table to write (default in --out)')
        common.add_argument('--config', type=Path, nargs='+', default=None, metavar='FILE',
                            help="ROS parameter files of node 'sim' layered over the "
                                 "project's config/ files, as dsm run --config")
        translation = argparse.ArgumentParser(add_help=False)
        translation.add_argument('--directions', nargs='+', default=['0:180:15'],
                                 metavar='DEG|START:STOP:STEP',
                                 help='directions of motion, 0..180 deg (default 0:180:15)')
        translation.add_argument('--speeds', nargs='+', default=['0.5', '1.0'],
                                 metavar='M/S', help='speeds (default 0.5 1.0)')
        translation.add_argument('--boundary-layer', default='0', metavar='M',
                                 help='log-law inlet layer over the seabed, m (default 0: '
                                      'uniform inlet)')
        cases = parser.add_subparsers(dest='what', required=True, metavar='WHAT')
        cases.add_parser('vehicle', parents=[common, translation],
                         help='vehicle in translation: vehicle_drag_cfd.csv')
        turning = cases.add_parser('turning', parents=[common],
                                   help='vehicle turning on the spot: vehicle_turning_cfd.csv')
        turning.add_argument('--turn-rates', nargs='+', default=['0.05', '0.1', '0.2'],
                             metavar='RAD/S|START:STOP:STEP',
                             help='yaw rates, rad/s > 0 (default 0.05 0.1 0.2)')
        module = cases.add_parser('module', parents=[common],
                                  help='buoyancy modules broadside and end-on: '
                                       'module_drag_cfd.csv')
        module.add_argument('--speed', default='0.5', metavar='M/S',
                            help='free-stream speed (default 0.5)')
        stl = cases.add_parser('stl', parents=[common, translation],
                               help='a closed STL body (body frame, m): stl_drag_cfd.csv')
        stl.add_argument('file', type=Path, help='ASCII or binary STL')
        stl.add_argument('--free-stream', action='store_true',
                         help='no seabed (default: the body stands on z = 0, the seabed)')
        stl.add_argument('--length', default=None, metavar='M',
                         help='reference length L (default: extent along x)')
        stl.add_argument('--frontal-area', default=None, metavar='M2',
                         help='reference area A_x (default: silhouette seen along x)')
        stl.add_argument('--side-area', default=None, metavar='M2',
                         help='reference area A_y (default: silhouette seen along y)')
        study = cases.add_parser('mesh-study', parents=[common],
                                 help='the vehicle or a module on three meshes refined by 1.5, '
                                      'Richardson extrapolation: mesh_study.csv')
        study.add_argument('--direction', default=None, metavar='DEG',
                           help='direction of motion (default 0; a module 90)')
        study.add_argument('--speed', default=None, metavar='M/S', help='speed (default 0.5)')
        study.add_argument('--turn-rate', default=None, metavar='RAD/S',
                           help='study the vehicle turning on the spot at this yaw rate '
                                'instead of in translation')
        study.add_argument('--module', default=None, metavar='N',
                           help='study buoyancy module N (riser.modules, from 0) instead of '
                                'the vehicle: --direction 90 broadside (default) or 0 end-on')
        study.add_argument('--boundary-layer', default='0', metavar='M',
                           help='log-law inlet layer over the seabed, m (default 0)')
        merge = cases.add_parser('merge', help='one table from several of the same kind: '
                                               "a later table's rows replace an earlier's")
        merge.add_argument('tables', type=Path, nargs='+', metavar='TABLE')
        merge.add_argument('--table', type=Path, required=True, help='the table to write')

    def main(self, args: argparse.Namespace) -> int:
        try:
            return _run(args)
        except CfdError as err:
            print(f'dsm cfd: {err}', file=sys.stderr)
            return EXIT_BAD_INPUT


def parse_values(items: Sequence[str], option: str, low: float, high: float,
                 positive: bool = False) -> tuple[float, ...]:
    """Numbers and START:STOP:STEP ranges (STOP included) in [low, high], sorted, each once;
    a bad item is refused in one line naming ``option``."""
    values: list[float] = []
    for item in items:
        found = _RANGE.match(item)
        parts = found.groups() if found else (item,)
        numbers = [_number(part, option, item) for part in parts]
        if found:
            start, stop, step = numbers
            if not step > 0.0:
                raise CfdInputError(f"{option}: '{item}': the step must be > 0")
            if stop < start:
                raise CfdInputError(f"{option}: '{item}': STOP is below START")
            count = math.floor((stop - start) / step + 1e-9)
            values += [start + n * step for n in range(count + 1)]
        else:
            values += numbers
    for value in values:
        if not low <= value <= high or (positive and value <= 0.0):
            bound = f'> 0 and <= {high:g}' if positive else f'in {low:g}..{high:g}'
            raise CfdInputError(f'{option}: {value:g} is not {bound}')
    return tuple(sorted({round(v, 9) for v in values}))


def _number(text: str, option: str, item: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise CfdInputError(f"{option}: '{item}' is not a number or START:STOP:STEP") from None
    if not math.isfinite(value):
        raise CfdInputError(f"{option}: '{item}' is not finite")
    return value


def _one(text: str, option: str, positive: bool = True) -> float:
    """One number, > 0 (or >= 0 with ``positive`` False), refused in one line."""
    value = _number(text, option, text)
    if positive and not value > 0.0:
        raise CfdInputError(f'{option}: must be > 0, got {value:g}')
    if not positive and value < 0.0:
        raise CfdInputError(f'{option}: must be >= 0, got {value:g}')
    return value


def _fraction(text: str, option: str) -> float:
    """An under-relaxation factor, in (0, 1], refused in one line."""
    try:
        value = float(text)
    except ValueError:
        raise CfdInputError(f"{option}: '{text}' is not a number") from None
    if not 0.0 < value <= 1.0:
        raise CfdInputError(f"{option}: '{text}' must be in (0, 1]")
    return value


def _module_index(text: str, option: str, count: int) -> int:
    """An index into the ``count`` modules of riser.modules, refused in one line."""
    try:
        value = int(text)
    except ValueError:
        raise CfdInputError(f"{option}: '{text}' is not a whole number") from None
    if not 0 <= value < count:
        raise CfdInputError(f'{option}: {value} is not in 0..{count - 1} (riser.modules has '
                            f'{count})')
    return value


def _optional(text: str | None, option: str) -> float | None:
    return None if text is None else _one(text, option)


def _count(text: str, option: str, least: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise CfdInputError(f"{option}: '{text}' is not a whole number") from None
    if value < least:
        raise CfdInputError(f'{option}: must be >= {least}, got {value}')
    return value


def _run(args: argparse.Namespace) -> int:
    if args.what == 'merge':
        text = merge_tables(args.tables)
        args.table.parent.mkdir(parents=True, exist_ok=True)
        args.table.write_text(text, encoding='utf-8')
        print(f'table written to {args.table}', flush=True)
        return 0
    processes = _count(args.processes, '--processes', 1)
    turning = args.what == 'turning' or getattr(args, 'turn_rate', None) is not None
    default = TURNING_SOLVER if turning else SolverSpec()
    solver = (default if args.iterations is None
              else replace(default, iterations=_count(args.iterations, '--iterations', 1)))
    if args.relaxation is not None:
        relax_u, relax_turbulence = (_fraction(v, '--relaxation') for v in args.relaxation)
        solver = replace(solver, relax_u=relax_u, relax_turbulence=relax_turbulence)
    limits = ConvergenceLimits(window=_count(args.window, '--window', 2))
    out = args.out or Path('bags') / 'cfd' / args.what
    files = config_files(args.config or [])
    settings = _Settings(MESHES[args.mesh], solver, limits, processes, out, _command(args))
    if args.what in ('vehicle', 'stl'):
        directions = parse_values(args.directions, '--directions', 0.0, 180.0)
        speeds = parse_values(args.speeds, '--speeds', 0.0, math.inf, positive=True)
        layer = _one(args.boundary_layer, '--boundary-layer', positive=False)
        if args.what == 'vehicle':
            body = vehicle_body(vehicle_params(files))
            name = 'vehicle_drag_cfd.csv'
            title = ('Fluid-resistance coefficients of the seabed mining vehicle in '
                     'translation (dsm cfd vehicle)')
            definition = VEHICLE_DRAG_DEFINITION
        else:
            body = stl_body(args.file, on_seabed=not args.free_stream,
                            length=_optional(args.length, '--length'),
                            frontal_area=_optional(args.frontal_area, '--frontal-area'),
                            side_area=_optional(args.side_area, '--side-area'))
            name = 'stl_drag_cfd.csv'
            title = f"Fluid-resistance coefficients of '{args.file}' in translation (dsm cfd stl)"
            definition = STL_DRAG_DEFINITION
        return _translation((title, *definition), body, directions, speeds, layer, settings,
                            args.table or out / name)
    if args.what == 'turning':
        rates = parse_values(args.turn_rates, '--turn-rates', 0.0, math.inf, positive=True)
        return _turning(vehicle_body(vehicle_params(files)), rates, settings,
                        args.table or out / 'vehicle_turning_cfd.csv')
    if args.what == 'module':
        return _modules(module_params(files), _one(args.speed, '--speed'), settings,
                        args.table or out / 'module_drag_cfd.csv')
    body, flow, coefficients = _study_case(args, files)
    return _mesh_study(body, flow, coefficients, settings, args.table or out / 'mesh_study.csv')


def _study_case(args: argparse.Namespace,
                files: Sequence[Path]) -> tuple[Body, FlowSpec, Sequence[Coefficient]]:
    """The body, flow and coefficients of ``dsm cfd mesh-study``: the vehicle in
    translation (the default), turning (``--turn-rate``) or a module (``--module``)."""
    layer = _one(args.boundary_layer, '--boundary-layer', positive=False)
    speed = _one(args.speed or '0.5', '--speed')
    if args.turn_rate is not None and args.module is not None:
        raise CfdInputError('--turn-rate and --module: a study is of one case')
    if args.turn_rate is not None:
        if args.direction is not None or args.speed is not None or layer > 0.0:
            raise CfdInputError('--turn-rate studies the turning case: --direction, --speed '
                                'and --boundary-layer are for translation')
        body = vehicle_body(vehicle_params(files))
        return body, *_turning_case(body, _one(args.turn_rate, '--turn-rate'))
    if args.module is not None:
        modules = module_params(files)
        if not modules:
            raise CfdInputError('--module: no buoyancy modules in the parameters '
                                '(riser.modules)')
        index = _module_index(args.module, '--module', len(modules))
        direction = parse_values([args.direction or '90'], '--direction', 0.0, 180.0)[0]
        kind = next((k for k, d in MODULE_RUNS.items() if d == direction), None)
        if kind is None or layer > 0.0:
            raise CfdInputError('--module: a module is studied broadside (--direction 90) or '
                                'end-on (--direction 0), in free stream (no --boundary-layer)')
        body = module_body(modules[index], name=f'modules[{index}]')
        return body, *_module_case(body, kind, speed)
    direction = parse_values([args.direction or '0'], '--direction', 0.0, 180.0)[0]
    body = vehicle_body(vehicle_params(files))
    return body, *_translation_case(body, speed, direction, layer)


@dataclass
class _Settings:
    """What every case of one command shares, and the outcomes so far."""

    mesh: MeshSpec
    solver: SolverSpec
    limits: ConvergenceLimits
    processes: int
    out: Path
    command: str
    outcomes: list[Outcome] = field(default_factory=list)

    def run(self, name: str, label: str, body: Body, flow: FlowSpec,
            coefficients: Sequence[Coefficient], mesh: MeshSpec | None = None) -> Outcome:
        spec = CaseSpec(body, mesh or self.mesh, flow, self.solver, self.processes)
        outcome = run_and_reduce(self.out / name, spec, coefficients, self.limits, label)
        self.outcomes.append(outcome)
        record = outcome.record
        values = ', '.join(f'{k} {v:.4g}' for k, v in record.coefficients.items())
        verdict = ('converged' if record.convergence.converged
                   else f'not converged: {record.convergence.reason}')
        checks = '' if outcome.mesh.ok else f", checkMesh failed: {'; '.join(outcome.mesh.failed)}"
        took = 'finished before, reused' if outcome.reused else f'{outcome.seconds:.0f} s'
        print(f'{label}: {record.cells} cells{checks}, {record.iterations} iterations, '
              f'{values}; {verdict} ({took}, {self.out / name})', flush=True)
        return outcome

    def provenance(self, body: Body, flow: FlowSpec, reference: bool = True) -> Provenance:
        """The table's header; ``reference``: with the body's reference sizes."""
        version = next((o.openfoam for o in self.outcomes), 'not run')
        mesh = self.mesh
        sizes = (f'reference: L = {body.length:g} m, A_x = {body.frontal_area:.6g} m^2, A_y = '
                 f'{body.side_area:.6g} m^2',) if reference else ()
        settings = (
            *sizes,
            f'mesh {mesh.name}: base cell {mesh.base_cell:g} L, surface levels '
            f'{mesh.surface_levels}, box level {mesh.box_level}, {mesh.layers} layers '
            f'(expansion {mesh.expansion:g}, final {mesh.final_thickness:g}); domain '
            f'{mesh.upstream:g} L up, {mesh.downstream:g} L down, {mesh.sideways:g} L '
            f'sideways, {mesh.above:g} L above',
            f'water: density {flow.density:g} kg/m^3, nu {flow.viscosity:g} m^2/s; '
            f'turbulence intensity {flow.turbulence_intensity:g}, length scale '
            f'{flow.length_scale:g} m; inlet '
            + (f'log-law layer {flow.boundary_layer:g} m' if flow.boundary_layer > 0
               else 'uniform'),
            f'solver: k-omega SST, SIMPLEC, {self.solver.iterations} iterations at most, '
            f'under-relaxation U {self.solver.relax_u:g}, k and omega '
            f'{self.solver.relax_turbulence:g}, '
            f'{self.processes} process(es); converged: over the last '
            f'{self.limits.window} iterations, initial residuals averaged <= '
            f'{self.limits.residual:g} and the means of {self.limits.blocks} blocks within '
            f'{100 * self.limits.spread:g} %',
        )
        checks = [f'checkMesh of {o.record.label}: failed {"; ".join(o.mesh.failed)}'
                  for o in self.outcomes if not o.mesh.ok]
        return Provenance(self.command, version,
                          datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d'),
                          body.provenance, (*settings, *checks))

    def finish(self, table: Path) -> int:
        """Report the table; a diverged case is then one line and exit status 2."""
        print(f'table written to {table}', flush=True)
        diverged = [o for o in self.outcomes if o.diverged is not None]
        if diverged:
            first = diverged[0]
            log = first.case.directory / f'log.{first.case.spec.application}'
            raise CfdError(f"case '{first.record.label}': {first.diverged} (log '{log}')")
        return 0


def _translation_case(body: Body, speed: float, direction: float,
                      layer: float) -> tuple[FlowSpec, Sequence[Coefficient]]:
    """The flow and coefficients of the body in translation."""
    flow = FlowSpec(speed=speed, direction_deg=direction, boundary_layer=layer)
    return flow, translation_coefficients(flow.density, speed, body.length, body.frontal_area,
                                          body.side_area)


def _turning_case(body: Body, rate: float) -> tuple[FlowSpec, Sequence[Coefficient]]:
    """The flow and coefficient of the vehicle turning on the spot at ``rate``."""
    flow = FlowSpec(turn_rate=rate)
    return flow, (turning_coefficient(flow.density, rate, body.length, body.side_area),)


MODULE_RUNS = {'normal': 90.0, 'axial': 0.0}
"""A module's two runs: broadside and end-on, by flow direction (deg)."""


def _module_case(body: Body, kind: str,
                 speed: float) -> tuple[FlowSpec, Sequence[Coefficient]]:
    """The flow and drag coefficient of a module's ``kind`` run (``MODULE_RUNS``): on D L
    broadside, on pi D^2 / 4 end-on."""
    direction = MODULE_RUNS[kind]
    area = body.side_area if kind == 'normal' else body.frontal_area
    flow = FlowSpec(speed=speed, direction_deg=direction)
    return flow, (drag_coefficient(f'c_d_{kind}', flow.density, speed, area, direction),)


def _translation(heading: tuple[str, ...], body: Body, directions: Sequence[float],
                 speeds: Sequence[float], layer: float, settings: _Settings,
                 table: Path) -> int:
    rows = []
    for speed in speeds:
        for direction in directions:
            flow, coefficients = _translation_case(body, speed, direction, layer)
            name = f'{body.name}_v{speed:g}_d{direction:g}'
            outcome = settings.run(name, f'speed {speed:g} m/s, direction {direction:g} deg',
                                   body, flow, coefficients)
            c = outcome.record.coefficients
            rows.append(Row({'speed': speed, 'reynolds': flow.reynolds(body.length),
                             'direction_deg': direction, 'c_x': c.get('c_x', math.nan),
                             'c_y': c.get('c_y', math.nan), 'c_n': c.get('c_n', math.nan)},
                            (outcome.record,)))
    write_table(table, heading[0], heading[1:], VEHICLE_DRAG, rows,
                settings.provenance(body, FlowSpec(boundary_layer=layer)))
    return settings.finish(table)


def _turning(body: Body, rates: Sequence[float], settings: _Settings, table: Path) -> int:
    rows = []
    for rate in rates:
        flow, coefficients = _turning_case(body, rate)
        outcome = settings.run(f'turning_r{rate:g}', f'turn rate {rate:g} rad/s', body, flow,
                               coefficients)
        rows.append(Row({'turn_rate': rate,
                         'c_n': outcome.record.coefficients.get('c_n', math.nan)},
                        (outcome.record,)))
    write_table(table, 'Yaw resistance of the seabed mining vehicle turning on the spot '
                '(dsm cfd turning)', VEHICLE_TURNING_DEFINITION, VEHICLE_TURNING, rows,
                settings.provenance(body, FlowSpec()))
    return settings.finish(table)


def _modules(modules: Sequence[ModuleParams], speed: float, settings: _Settings,
             table: Path) -> int:
    if not modules:
        raise CfdInputError('no buoyancy modules in the parameters (riser.modules)')
    rows = []
    bodies = [module_body(params, name=f'modules[{n}]') for n, params in enumerate(modules)]
    for index, (params, body) in enumerate(zip(modules, bodies, strict=True)):
        records = []
        for kind in MODULE_RUNS:
            flow, coefficients = _module_case(body, kind, speed)
            outcome = settings.run(f'module{index}_{kind}', f'{body.name} {kind}', body, flow,
                                   coefficients)
            records.append(outcome.record)
        c = {k: v for r in records for k, v in r.coefficients.items()}
        rows.append(Row({'module': body.name, 'diameter': params.diameter,
                         'length': params.length, 'c_d_normal': c.get('c_d_normal', math.nan),
                         'c_d_axial': c.get('c_d_axial', math.nan)}, tuple(records)))
    merged = tuple(item for body in bodies for item in body.provenance)
    provenance = settings.provenance(replace(bodies[0], provenance=merged), FlowSpec(speed),
                                     reference=False)
    write_table(table, f"Drag of the riser's buoyancy modules at {speed:g} m/s "
                '(dsm cfd module)', MODULE_DRAG_DEFINITION, MODULE_DRAG, rows, provenance)
    return settings.finish(table)


def _study_meshes(base: MeshSpec) -> list[MeshSpec]:
    """The three meshes of a study, coarsest first: a preset of the ladder
    coarse-medium-fine-finer and the two below it (coarse and medium: the ladder's first
    three); another mesh refined twice by 1.5."""
    if base.name in STUDY_LADDER:
        top = max(STUDY_LADDER.index(base.name), 2)
        return [MESHES[name] for name in STUDY_LADDER[top - 2:top + 1]]
    return [base, base.refined(f'{base.name}/{REFINEMENT:g}', REFINEMENT),
            base.refined(f'{base.name}/{REFINEMENT**2:g}', REFINEMENT**2)]


def _mesh_study(body: Body, flow: FlowSpec, coefficients: Sequence[Coefficient],
                settings: _Settings, table: Path) -> int:
    meshes = _study_meshes(settings.mesh)
    outcomes = []
    for n, mesh in enumerate(meshes):
        outcomes.append(settings.run(f'mesh{n}_{mesh.name.replace("/", "_")}',
                                     f'mesh {mesh.name}', body, flow, coefficients, mesh))
    if any(o.diverged for o in outcomes):
        return settings.finish(table)
    # h = (V / N)^(1/3) with V the domain box: the same for the three meshes, so the
    # body's volume left in cancels in the refinement ratios
    sizes = [(domain(o.case.spec).volume / o.record.cells) ** (1.0 / 3.0) for o in outcomes]
    order = [2, 1, 0]  # fine first
    values = {c.name: [outcomes[i].record.coefficients[c.name] for i in order]
              for c in coefficients}
    results = mesh_study(values, [sizes[i] for i in order])
    text = study_text(results, [meshes[i].name for i in order])
    notes = [f'# {o.record.label}: {o.record.cells} cells, '
             + ('converged' if o.record.convergence.converged
                else f'not converged: {o.record.convergence.reason}') for o in outcomes]
    table.parent.mkdir(parents=True, exist_ok=True)
    table.write_text(f'# command: {settings.command}\n' + '\n'.join(notes) + '\n' + text,
                     encoding='utf-8')
    for r in results:
        extra = (f', order {r.order:.3g}, extrapolated {r.extrapolated:.4g}, GCI '
                 f'{100 * r.gci:.3g} %' if r.order is not None else '')
        print(f'{r.name}: {" -> ".join(f"{v:.4g}" for v in r.values[::-1])} '
              f'(change {100 * r.change:.3g} %{" FLAGGED" if r.flagged else ""}, '
              f'{r.behaviour}{extra})', flush=True)
    return settings.finish(table)


def _command(args: argparse.Namespace) -> str:
    """The command line with every option's effective value (defaults included)."""
    words = ['dsm', 'cfd', args.what]
    if args.what == 'stl':
        words.append(str(args.file))
    for key, value in sorted(vars(args).items()):
        if key in ('what', 'file') or value is None or value is False:
            continue
        option = '--' + key.replace('_', '-')
        if value is True:
            words.append(option)
        elif isinstance(value, list):
            words += [option, *(str(v) for v in value)]
        else:
            words += [option, str(value)]
    return shlex.join(words)
