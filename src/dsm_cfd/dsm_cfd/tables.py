"""The coefficient tables for the simulator, in the format of dsm_sim's
``data/vehicle_drag.csv``: '#' comment lines (here the provenance), a header, one row per
converged run. Runs that did not converge are left out and listed in the comments.

Per-row provenance columns: mesh cells, y+ of the body's wall cells (min / mean / max),
iterations run, the largest initial residual averaged over the averaging window, the largest
relative spread of a coefficient's block means over the window (the convergence test), and
the largest relative swing of a coefficient over the window (``reduce.ConvergenceLimits``).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .errors import CfdInputError
from .reduce import Convergence, YPlus

PROVENANCE_COLUMNS = ('cells', 'yplus_min', 'yplus_mean', 'yplus_max', 'iterations',
                      'residual_max', 'spread', 'oscillation')
VEHICLE_DRAG = ('speed', 'reynolds', 'direction_deg', 'c_x', 'c_y', 'c_n')
VEHICLE_TURNING = ('turn_rate', 'c_n')
MODULE_DRAG = ('module', 'diameter', 'length', 'c_d_normal', 'c_d_axial')


@dataclass(frozen=True)
class RunRecord:
    """What one run leaves for the table: its label, mesh cells, y+ on the body, iterations,
    the verdict (residuals, spread, oscillation, reason) and its coefficients."""

    label: str
    cells: int
    yplus: YPlus | None
    iterations: int
    convergence: Convergence
    coefficients: dict[str, float]

    def provenance(self) -> dict[str, float | int]:
        residuals = [v for v in self.convergence.residuals.values()]
        y = self.yplus or YPlus(math.nan, math.nan, math.nan)
        return {'cells': self.cells, 'yplus_min': y.min, 'yplus_mean': y.mean,
                'yplus_max': y.max, 'iterations': self.iterations,
                'residual_max': max(residuals, default=math.nan),
                'spread': self.convergence.spread,
                'oscillation': self.convergence.oscillation}


@dataclass(frozen=True)
class Row:
    """A table row: the key and coefficient columns, and the runs it is made of (one, or a
    module's broadside and end-on runs)."""

    values: dict[str, float | str]
    runs: tuple[RunRecord, ...]

    @property
    def converged(self) -> bool:
        return all(run.convergence.converged for run in self.runs)

    def provenance(self) -> dict[str, float | int]:
        """The run's provenance; of several runs the least favourable of each (fewest
        cells, lowest y+ min, highest y+ max, ...) and the mean of the y+ means."""
        records = [run.provenance() for run in self.runs]
        if len(records) == 1:
            return records[0]
        pick = {'cells': min, 'yplus_min': min, 'yplus_max': max, 'iterations': max,
                'residual_max': max, 'spread': max, 'oscillation': max}
        out: dict[str, float | int] = {k: f([r[k] for r in records]) for k, f in pick.items()}
        out['yplus_mean'] = sum(float(r['yplus_mean']) for r in records) / len(records)
        return {k: out[k] for k in PROVENANCE_COLUMNS}


@dataclass(frozen=True)
class Provenance:
    """The table's header: the command line, the OpenFOAM version, the date, the geometry
    ((name, value) pairs) and the settings (mesh, flow, limits) as text lines."""

    command: str
    openfoam: str
    date: str
    geometry: tuple[tuple[str, str], ...]
    settings: tuple[str, ...]


def _cell(value: float | int | str) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, int):
        return str(value)
    return f'{value:.6g}'


def table_text(title: str, definition: Sequence[str], columns: Sequence[str],
               rows: Sequence[Row], provenance: Provenance) -> str:
    """The CSV text: comments (title, coefficient definition, provenance, runs left out),
    header (``columns`` then the provenance columns), the converged rows."""
    lines = [f'# {title}', '#', *(f'# {line}' for line in definition), '#',
             f'# command: {provenance.command}', f'# OpenFOAM: {provenance.openfoam}',
             f'# date: {provenance.date}',
             '# geometry: ' + ', '.join(f'{k} = {v}' for k, v in provenance.geometry),
             *(f'# {line}' for line in provenance.settings)]
    left_out = [(run, row) for row in rows for run in row.runs if not run.convergence.converged]
    if left_out:
        lines.append('# not converged (rows left out):')
        lines += [f'#   {run.label}: {run.convergence.reason}' for run, _ in left_out]
    if any(len(row.runs) > 1 for row in rows):
        lines.append('# runs of combined rows:')
        for row in rows:
            if len(row.runs) > 1:
                for run in row.runs:
                    p = run.provenance()
                    lines.append(f'#   {run.label}: ' + ', '.join(
                        f'{k} {_cell(p[k])}' for k in PROVENANCE_COLUMNS))
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator='\n')
    writer.writerow([*columns, *PROVENANCE_COLUMNS])
    for row in rows:
        if row.converged:
            p = row.provenance()
            writer.writerow([_cell(row.values[c]) for c in columns]
                            + [_cell(p[c]) for c in PROVENANCE_COLUMNS])
    return '\n'.join(lines) + '\n' + buffer.getvalue()


def write_table(path: Path, title: str, definition: Sequence[str], columns: Sequence[str],
                rows: Sequence[Row], provenance: Provenance) -> None:
    """Write :func:`table_text` to ``path`` (directories created)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(table_text(title, definition, columns, rows, provenance), encoding='utf-8')


def _key(value: str) -> tuple[int, float, str]:
    """A key cell that sorts numbers by value before names ('modules[0]')."""
    try:
        return (0, float(value), '')
    except ValueError:
        return (1, 0.0, value)


def merge_tables(paths: Sequence[Path]) -> str:
    """One table from several of the same kind (the same columns): the rows of a later
    table replace those of an earlier one with the same key (the columns before the first
    coefficient ``c_*``), so a run repeated with other settings, or a table computed in
    parts, makes one table. Every table's comments are kept, in order, each under the line
    naming its file; the rows a later table replaced or added are listed. Rows in key order."""
    if len(paths) < 2:
        raise CfdInputError('dsm cfd merge: give two tables or more')
    header: list[str] | None = None
    comments: list[str] = []
    rows: dict[tuple[tuple[int, float, str], ...], list[str]] = {}
    changes: list[str] = []
    for number, path in enumerate(paths, start=1):
        try:
            lines = path.read_text(encoding='utf-8').splitlines()
        except OSError as err:
            raise CfdInputError(f"table '{path}': cannot read ({err.strerror})") from None
        comments += [f'# table {number} of {len(paths)}: {path}',
                     *(f'#   {line[1:].lstrip()}' if line.strip() != '#' else '#'
                       for line in lines if line.startswith('#'))]
        data = list(csv.reader(line for line in lines if line.strip()
                               and not line.startswith('#')))
        if not data:
            raise CfdInputError(f"table '{path}': no header")
        if header is None:
            header = data[0]
            width = next((i for i, c in enumerate(header) if c.startswith('c_')), 0)
            if width == 0:
                raise CfdInputError(f"table '{path}': no coefficient column (c_...)")
        elif data[0] != header:
            raise CfdInputError(f"table '{path}': its columns differ from those of "
                                f"'{paths[0]}' ({','.join(data[0])})")
        for n, row in enumerate(data[1:], start=1):
            if len(row) != len(header):
                raise CfdInputError(f"table '{path}': data row {n} has {len(row)} values, "
                                    f'not {len(header)}')
            key = tuple(_key(v) for v in row[:width])
            if number > 1:
                verb = 'replaces' if key in rows else 'adds'
                changes.append(f'#   table {number} {verb} ' + ', '.join(
                    f'{c} {v}' for c, v in zip(header[:width], row[:width], strict=True)))
            rows[key] = row
    assert header is not None
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator='\n')
    writer.writerow(header)
    writer.writerows(rows[key] for key in sorted(rows))
    merged = ['# merged by dsm cfd merge: the rows of a later table replace those of an '
              'earlier one', *comments]
    if changes:
        merged += ['# rows from the later tables:', *changes]
    return '\n'.join(merged) + '\n' + buffer.getvalue()


VEHICLE_DRAG_DEFINITION = (
    'Vehicle in translation at speed V in direction beta (its motion through the water,',
    'from +x towards +y, body frame x forward, y port, z up), RANS k-omega SST:',
    '  F_x = 1/2 rho V^2 (W H) c_x, F_y = 1/2 rho V^2 (L H) c_y,',
    '  N = 1/2 rho V^2 (L H) L c_n (about the vertical axis through the body origin);',
    '  signed (c_x < 0 at beta = 0); reynolds = V L / nu. beta 0..180 deg (left-right',
    '  symmetric vehicle).',
)
STL_DRAG_DEFINITION = (
    'STL body in translation at speed V in direction beta (its motion through the water,',
    'from +x towards +y, body frame x forward, y port, z up), RANS k-omega SST:',
    '  F_x = 1/2 rho V^2 A_x c_x, F_y = 1/2 rho V^2 A_y c_y, N = 1/2 rho V^2 A_y L c_n',
    '  (about the vertical axis through the body origin); signed; reynolds = V L / nu;',
    '  L, A_x, A_y: the reference line below.',
)
VEHICLE_TURNING_DEFINITION = (
    'Vehicle turning on the spot at yaw rate r (rad/s) in still water (rotating frame,',
    'SRFSimpleFoam), RANS k-omega SST:',
    '  N = -1/2 rho (L H) L c_n (r L/2)|r L/2|  (c_n > 0 resists the turn,',
    '  dsm_sim.hydrodynamics).',
)
MODULE_DRAG_DEFINITION = (
    'Buoyancy module (cylinder, axis along x) in free stream, RANS k-omega SST:',
    '  broadside F = 1/2 rho V^2 (D L) c_d_normal, end-on F = 1/2 rho V^2 (pi D^2/4)',
    '  c_d_axial; both positive.',
)
