"""The buoyancy modules' drag coefficients, from each module's handbook values or from the
CFD table of ``dsm cfd module`` (columns diameter, length, c_d_normal, c_d_axial: broadside
on D L and end-on on pi D^2 / 4; further columns, the runs' provenance, are ignored)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

from dsm_sim.csv_table import read_columns
from dsm_sim.riser.params import ModuleDragParams, ModuleParams
from dsm_sim.validation import ParameterError

COLUMNS = ("diameter", "length", "c_d_normal", "c_d_axial")
_SIZE_TOLERANCE = 1e-6  # relative: a row is a module's when its diameter and length are


class ModuleDragTableError(ParameterError):
    """A module drag table is missing, malformed or has no row for a module (named)."""


def default_module_table_path() -> Path:
    """The shipped CFD table of the default modules (provenance in the file)."""
    return Path(str(resources.files("dsm_sim") / "data" / "module_drag_cfd.csv"))


def read_module_table(path: Path) -> list[tuple[float, float, float, float]]:
    """The rows (diameter, length, c_d_normal, c_d_axial) of a module drag table."""
    where = f"module drag table '{path}'"
    rows = [tuple(row) for row in
            read_columns(path, COLUMNS, where, ModuleDragTableError).tolist()]
    if not rows:
        raise ModuleDragTableError(f"{where}: no data rows")
    for n, row in enumerate(rows, start=1):
        if not all(math.isfinite(v) for v in row) or min(row[:2]) <= 0.0 or min(row[2:]) < 0.0:
            raise ModuleDragTableError(f"{where}: data row {n} has a non-positive size, a "
                                       "negative coefficient or a non-finite value")
    return rows


def module_drag_coefficients(modules: Sequence[ModuleParams],
                             source: ModuleDragParams) -> list[tuple[float, float]]:
    """(broadside, end-on) drag coefficients of each module, from ``source``."""
    if source.source == "handbook":
        return [(m.drag_coefficient, m.axial_drag_coefficient) for m in modules]
    path = Path(source.table) if source.table else default_module_table_path()
    rows = read_module_table(path)
    found = []
    for i, module in enumerate(modules):
        match = [row for row in rows
                 if math.isclose(row[0], module.diameter, rel_tol=_SIZE_TOLERANCE)
                 and math.isclose(row[1], module.length, rel_tol=_SIZE_TOLERANCE)]
        if not match:
            raise ModuleDragTableError(
                f"module drag table '{path}': no row for riser.modules[{i}] (diameter "
                f"{module.diameter} m, length {module.length} m): run dsm cfd module for it")
        found.append((match[0][2], match[0][3]))
    return found
