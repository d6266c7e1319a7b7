"""Fluid resistance of the vehicle: quadratic drag force and yaw torque from the velocity
relative to the water (the role of the paper's CFD step, section II-B), from one of two
kinds of table: a handbook grid of coefficients versus speed and turn rate
(``DragTable``; the default, ``data/vehicle_drag.csv``), or CFD's coefficients versus speed
and the direction of motion through the water with the yaw resistance of pure turning
(``DirectionalDragTable``, written by ``dsm cfd vehicle`` and ``dsm cfd turning``).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .csv_table import read_columns
from .validation import ParameterError

COLUMNS = ("speed", "turn_rate", "c_x", "c_y", "c_n")
DIRECTIONAL_COLUMNS = ("speed", "direction_deg", "c_x", "c_y", "c_n")
TURNING_COLUMNS = ("turn_rate", "c_n")
Grid = tuple[tuple[float, ...], ...]  # coefficients [speed][second axis]


class DragTableError(ParameterError):
    """A drag-coefficient table file is missing or malformed (the message names the file)."""


def default_table_path() -> Path:
    """The packaged default table (Hoerner bluff-body values, provenance in the file)."""
    return Path(str(resources.files("dsm_sim") / "data" / "vehicle_drag.csv"))


def default_cfd_paths() -> tuple[Path, Path]:
    """The shipped CFD tables of the default vehicle (``dsm cfd``; provenance in the files):
    translation, turning."""
    data = resources.files("dsm_sim") / "data"
    return (Path(str(data / "vehicle_drag_cfd.csv")),
            Path(str(data / "vehicle_turning_cfd.csv")))


@dataclass(frozen=True)
class DragTable:
    """Drag coefficients on a rectangular grid of relative speed (m/s) and |turn rate| (rad/s).

    c_x: surge, on the frontal area W H; c_y: sway, on the side area L H; c_n: yaw, on
    L H and lever L with the end speed r L / 2 (see ``FluidResistance``).
    Grid values are interpolated bilinearly and held constant beyond the grid's edges.
    """

    speeds: tuple[float, ...]
    turn_rates: tuple[float, ...]
    c_x: tuple[tuple[float, ...], ...]
    c_y: tuple[tuple[float, ...], ...]
    c_n: tuple[tuple[float, ...], ...]
    # the coefficients if they are the same at every grid point (no interpolation needed)
    uniform: tuple[float, float, float] | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        values = [{v for row in col for v in row} for col in (self.c_x, self.c_y, self.c_n)]
        uniform = (tuple(v.pop() for v in values) if all(len(v) == 1 for v in values)
                   else None)
        object.__setattr__(self, "uniform", uniform)

    @classmethod
    def from_csv(cls, path: str | Path) -> DragTable:
        """Read a CSV file: '#' comment lines, a header naming the columns
        speed, turn_rate, c_x, c_y, c_n, one row per grid point of a full grid."""
        path = Path(path)
        where = f"drag table '{path}'"

        def check(n: int, vals: list[float]) -> None:
            if not all(math.isfinite(v) and v >= 0.0 for v in vals):
                raise DragTableError(f"{where}: data row {n} has a negative or non-finite value")

        speeds, rates, columns = _full_grid(
            read_columns(path, COLUMNS, where, DragTableError), where, "turn_rate", check)
        return cls(speeds, rates, *columns)

    def coefficients(self, speed: float, turn_rate: float) -> tuple[float, float, float]:
        """(c_x, c_y, c_n) at relative speed ``speed`` and |turn rate| ``turn_rate``."""
        if self.uniform is not None:
            return self.uniform
        i, fs = _bracket(self.speeds, speed)
        k, fr = _bracket(self.turn_rates, abs(turn_rate))
        return (
            _bilinear(self.c_x, i, k, fs, fr),
            _bilinear(self.c_y, i, k, fs, fr),
            _bilinear(self.c_n, i, k, fs, fr),
        )

    def forces(self, u_rel: float, v_rel: float, yaw_rate: float, q: float, length: float,
               width: float) -> tuple[float, float, float]:
        """(F_x, F_y, N) of ``FluidResistance`` with q = rho H / 2."""
        c_x, c_y, c_n = self.coefficients(math.hypot(u_rel, v_rel), yaw_rate)
        end_speed = 0.5 * yaw_rate * length
        return (
            -q * width * c_x * u_rel * abs(u_rel),
            -q * length * c_y * v_rel * abs(v_rel),
            -q * length * length * c_n * end_speed * abs(end_speed),
        )


@dataclass(frozen=True)
class DirectionalDragTable:
    """Coefficients from CFD: signed body-frame coefficients of the force and yaw moment in
    translation over relative speed V and the direction beta of the vehicle's motion through
    the water (deg from +x towards +y, tabulated over 0..180 and mirrored for the other
    side: c_x(-beta) = c_x(beta), c_y and c_n change sign), and the yaw resistance of pure
    turning over |turn rate|:

        F_x = 1/2 rho V^2 (W H) c_x(V, beta)
        F_y = 1/2 rho V^2 (L H) c_y(V, beta)
        N   = 1/2 rho V^2 (L H) L c_n(V, beta) - 1/2 rho (L H) L c_t(|r|) (r L/2)|r L/2|

    (translation and turning superposed). Linear in speed and direction, linear in turn rate,
    held constant beyond the speeds and turn rates tabulated.
    """

    speeds: tuple[float, ...]
    directions: tuple[float, ...]
    c_x: tuple[tuple[float, ...], ...]
    c_y: tuple[tuple[float, ...], ...]
    c_n: tuple[tuple[float, ...], ...]
    turn_rates: tuple[float, ...]
    c_turn: tuple[float, ...]

    @classmethod
    def from_csv(cls, path: str | Path, turning_path: str | Path) -> DirectionalDragTable:
        """Read the translation table (columns speed, direction_deg, c_x, c_y, c_n: a full
        grid with directions from 0 to 180 deg) and the turning table (turn_rate, c_n);
        further columns (the CFD runs' provenance) are ignored. The vehicle is symmetric
        port to starboard, so c_y and c_n, odd in the direction, are 0 at 0 and 180 deg:
        those of the table there (a CFD mesh's asymmetry, 0.02 % and 0.2 % of the drag for
        the default vehicle) are set to 0, else a straight run would yaw."""
        path, turning_path = Path(path), Path(turning_path)
        where = f"drag table '{path}'"

        def check(n: int, vals: list[float]) -> None:
            if not all(math.isfinite(v) for v in vals) or vals[0] < 0.0:
                raise DragTableError(f"{where}: data row {n} has a negative speed or a "
                                     "non-finite value")
            if not 0.0 <= vals[1] <= 180.0:
                raise DragTableError(f"{where}: data row {n}: direction_deg {vals[1]} is not "
                                     "in 0..180 (the other side is mirrored)")

        def check_directions(directions: tuple[float, ...]) -> None:
            if directions[0] != 0.0 or directions[-1] != 180.0:
                raise DragTableError(f"{where}: the directions must run from 0 to 180 deg, "
                                     f"got {directions[0]}..{directions[-1]}")

        speeds, directions, columns = _full_grid(
            read_columns(path, DIRECTIONAL_COLUMNS, where, DragTableError), where,
            "direction_deg", check, check_directions)
        rates, c_turn = _turning_table(turning_path)
        c_x, c_y, c_n = columns
        return cls(speeds, directions, c_x, _zero_on_the_axis(c_y), _zero_on_the_axis(c_n),
                   rates, c_turn)

    def coefficients(self, speed: float, direction_deg: float) -> tuple[float, float, float]:
        """(c_x, c_y, c_n) in translation at ``speed`` and direction (deg, any sign)."""
        side = -1.0 if direction_deg < 0.0 else 1.0
        i, fs = _bracket(self.speeds, speed)
        k, fb = _bracket(self.directions, abs(direction_deg))
        return (
            _bilinear(self.c_x, i, k, fs, fb),
            side * _bilinear(self.c_y, i, k, fs, fb),
            side * _bilinear(self.c_n, i, k, fs, fb),
        )

    def turning(self, turn_rate: float) -> float:
        """c_t at |turn rate|."""
        k, fr = _bracket(self.turn_rates, abs(turn_rate))
        k1 = min(k + 1, len(self.c_turn) - 1)
        return self.c_turn[k] + fr * (self.c_turn[k1] - self.c_turn[k])

    def forces(self, u_rel: float, v_rel: float, yaw_rate: float, q: float, length: float,
               width: float) -> tuple[float, float, float]:
        """(F_x, F_y, N) of the class docstring with q = rho H / 2."""
        speed = math.hypot(u_rel, v_rel)
        c_x, c_y, c_n = self.coefficients(speed, math.degrees(math.atan2(v_rel, u_rel)))
        pressure = q * speed * speed
        end_speed = 0.5 * yaw_rate * length
        return (
            pressure * width * c_x,
            pressure * length * c_y,
            pressure * length * length * c_n
            - q * length * length * self.turning(yaw_rate) * end_speed * abs(end_speed),
        )


def _zero_on_the_axis(grid: Grid) -> Grid:
    """``grid`` (speed by direction 0..180 deg) with its first and last directions 0."""
    return tuple((0.0, *row[1:-1], 0.0) for row in grid)


def _full_grid(values: np.ndarray, where: str, axis: str,
               check: Callable[[int, list[float]], None],
               check_axis: Callable[[tuple[float, ...]], None] | None = None,
               ) -> tuple[tuple[float, ...], tuple[float, ...], tuple[Grid, Grid, Grid]]:
    """The speeds, the second axis and the (c_x, c_y, c_n) grids of a table's rows
    (speed, ``axis``, c_x, c_y, c_n): each row passed to ``check``, no grid point twice, the
    axis to ``check_axis``, every point of the full grid there; one line naming ``where``."""
    grid: dict[tuple[float, float], tuple[float, float, float]] = {}
    for n, vals in enumerate(values.tolist(), start=1):
        check(n, vals)
        key = (vals[0], vals[1])
        if key in grid:
            raise DragTableError(f"{where}: grid point speed={key[0]}, {axis}={key[1]} twice")
        grid[key] = (vals[2], vals[3], vals[4])
    if not grid:
        raise DragTableError(f"{where}: no data rows")
    speeds = tuple(sorted({k[0] for k in grid}))
    second = tuple(sorted({k[1] for k in grid}))
    if check_axis is not None:
        check_axis(second)
    absent = [(v, b) for v in speeds for b in second if (v, b) not in grid]
    if absent:
        v, b = absent[0]
        raise DragTableError(f"{where}: not a full grid, no row for speed={v}, {axis}={b}")

    def column(k: int) -> Grid:
        return tuple(tuple(grid[(v, b)][k] for b in second) for v in speeds)

    return speeds, second, (column(0), column(1), column(2))


def _turning_table(path: Path) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The turn rates and c_t of a turning table, sorted by turn rate."""
    where = f"turning table '{path}'"
    values = read_columns(path, TURNING_COLUMNS, where, DragTableError)
    if not values.size:
        raise DragTableError(f"{where}: no data rows")
    for n, (rate, c_t) in enumerate(values.tolist(), start=1):
        if not (math.isfinite(rate) and math.isfinite(c_t)) or rate < 0.0 or c_t < 0.0:
            raise DragTableError(f"{where}: data row {n} has a negative or non-finite value")
    order = np.argsort(values[:, 0], kind="stable")
    rates = tuple(float(r) for r in values[order, 0])
    if len(set(rates)) != len(rates):
        raise DragTableError(f"{where}: a turn rate appears twice")
    return rates, tuple(float(c) for c in values[order, 1])


def _bracket(grid: tuple[float, ...], value: float) -> tuple[int, float]:
    """Lower grid index and fraction towards the next point, clamped to the grid."""
    if len(grid) == 1 or value <= grid[0]:
        return 0, 0.0
    if value >= grid[-1]:
        return len(grid) - 2, 1.0
    i = bisect.bisect_right(grid, value) - 1
    return i, (value - grid[i]) / (grid[i + 1] - grid[i])


def _bilinear(
    values: tuple[tuple[float, ...], ...], i: int, k: int, fs: float, fr: float
) -> float:
    i1 = min(i + 1, len(values) - 1)
    k1 = min(k + 1, len(values[0]) - 1)
    low = values[i][k] + fr * (values[i][k1] - values[i][k])
    high = values[i1][k] + fr * (values[i1][k1] - values[i1][k])
    return low + fs * (high - low)


@dataclass(frozen=True)
class FluidResistance:
    """Quadratic fluid resistance of a vehicle of length L, width W, height H.

    With (u_r, v_r) the horizontal velocity relative to the water in the heading frame and
    r the yaw rate, from a handbook grid (``DragTable``):
        F_x = -1/2 rho (W H) c_x u_r |u_r|
        F_y = -1/2 rho (L H) c_y v_r |v_r|
        N   = -1/2 rho (L H) L c_n (r L/2) |r L/2|
    c_x, c_y, c_n from the table at |(u_r, v_r)| and |r|; or from CFD's directional table
    (``DirectionalDragTable``, its docstring).
    """

    table: DragTable | DirectionalDragTable
    length: float
    width: float
    height: float
    water_density: float

    def forces(self, u_rel: float, v_rel: float, yaw_rate: float) -> tuple[float, float, float]:
        """(F_x, F_y, N) in the heading frame, N and N m."""
        return self.table.forces(u_rel, v_rel, yaw_rate, 0.5 * self.water_density * self.height,
                                 self.length, self.width)
