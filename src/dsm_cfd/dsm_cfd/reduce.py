"""From the files OpenFOAM v1912's function objects write to coefficients and a convergence
verdict (pure numpy).

v1912's ``forces`` object writes ``postProcessing/<name>/0/force.dat`` and ``moment.dat``:
'#' header lines, then per iteration ``time (total_x total_y total_z) (pressure_x ...)
(viscous_x ...)``, tab separated; ``solverInfo`` writes ``solverInfo.dat`` with a
``# Time <field>_solver <component>_initial <component>_final <component>_iters ...
<field>_converged`` header; ``yPlus`` writes ``yPlus.dat`` rows ``time patch min max
average``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import CfdError
from .stl import rotation_z

_VECTOR = re.compile(r'\(([^()]*)\)')


@dataclass(frozen=True)
class ForceHistory:
    """Total (pressure + viscous) force (N) and moment (N m, about the body origin) on the
    body per iteration, (n, 3) each, in the domain frame."""

    iterations: np.ndarray
    force: np.ndarray
    moment: np.ndarray


@dataclass(frozen=True)
class ResidualHistory:
    """The initial residual of each solved field per iteration (a vector field: the largest
    of its components)."""

    iterations: np.ndarray
    initial: dict[str, np.ndarray]

    def final(self) -> dict[str, float]:
        return {name: float(values[-1]) for name, values in self.initial.items()}


@dataclass(frozen=True)
class YPlus:
    """y+ of the wall cells of one patch at the last write: min, mean, max."""

    min: float
    mean: float
    max: float


@dataclass(frozen=True)
class Coefficient:
    """c = (force . F + moment . M) / scale with F, M the body-frame force and moment."""

    name: str
    force: tuple[float, float, float]
    moment: tuple[float, float, float]
    scale: float


@dataclass(frozen=True)
class ConvergenceLimits:
    """When a run counts as converged. A bluff body's separated wake keeps a steady solver's
    forces oscillating about their mean (the residuals level out above 1e-3 and the
    iteration-to-iteration forces swing by several per cent), so the test is on the mean:
    the last ``window`` iterations are split into ``blocks`` equal blocks, and every
    coefficient's block means lie within ``spread`` of its mean's magnitude, that magnitude
    taken no smaller than ``spread_floor`` times the run's largest coefficient magnitude
    (by default the largest itself: a side force near zero in a symmetric flow, whose sign
    the wake flips, is judged against the drag), and every field's initial residual,
    averaged over the window, is at most ``residual``. The swing of the iterations
    themselves (max - min over the window) is reported beside it as the oscillation."""

    window: int = 300
    blocks: int = 3
    residual: float = 0.1
    spread: float = 0.02
    spread_floor: float = 1.0

    def __post_init__(self) -> None:
        if self.blocks < 2 or self.window < self.blocks:
            raise CfdError(f'convergence window must hold at least {max(self.blocks, 2)} '
                           f'iterations in {self.blocks} blocks (at least 2), got '
                           f'{self.window}')


@dataclass(frozen=True)
class Convergence:
    """The verdict on a run; ``reason`` says why it did not converge ('' if it did);
    ``residuals`` the initial residuals averaged over the window, ``spread`` the largest
    spread of a coefficient's block means, ``oscillation`` the largest swing of one over
    the window (both relative)."""

    converged: bool
    reason: str
    residuals: dict[str, float]
    spread: float
    oscillation: float


@dataclass(frozen=True)
class Reduction:
    """Coefficients (means over the window) with their spreads, and the verdict."""

    coefficients: dict[str, float]
    spreads: dict[str, float]
    convergence: Convergence
    iterations: int


def _vectors(line: str) -> list[list[float]]:
    return [[float(v) for v in group.split()] for group in _VECTOR.findall(line)]


def read_vector_history(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(iterations (n,), total (n, 3)) of a v1912 force.dat or moment.dat file."""
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise CfdError(f"'{path}': cannot read ({exc.strerror or exc})") from None
    times, totals = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith('#'):
            continue
        vectors = _vectors(line)
        if not vectors or len(vectors[0]) != 3:
            raise CfdError(f"'{path}': line {number} is not 'time (x y z) ...'")
        times.append(float(line.split(None, 1)[0]))
        totals.append(vectors[0])
    if not times:
        raise CfdError(f"'{path}': no data rows")
    return np.array(times), np.array(totals, dtype=float)


def read_forces(directory: Path) -> ForceHistory:
    """The history in ``directory`` (postProcessing/<forces>/0) from force.dat and
    moment.dat."""
    iterations, force = read_vector_history(directory / 'force.dat')
    moment_iterations, moment = read_vector_history(directory / 'moment.dat')
    n = min(len(iterations), len(moment_iterations))
    if not np.array_equal(iterations[:n], moment_iterations[:n]):
        raise CfdError(f"'{directory}': force.dat and moment.dat have different iterations")
    return ForceHistory(iterations[:n], force[:n], moment[:n])


def read_residuals(path: Path) -> ResidualHistory:
    """The initial residuals of a v1912 solverInfo.dat, by field (Ux, Uy, Uz -> U)."""
    try:
        lines = path.read_text(encoding='utf-8').splitlines()
    except OSError as exc:
        raise CfdError(f"'{path}': cannot read ({exc.strerror or exc})") from None
    header = next((ln[1:].split() for ln in lines if ln.startswith('#') and 'Time' in ln), None)
    if header is None:
        raise CfdError(f"'{path}': no '# Time ...' header")
    owner: dict[int, str] = {}
    field = ''
    for column, name in enumerate(header):
        if name.endswith('_solver'):
            field = name[:-len('_solver')]
        elif name.endswith('_initial') and field:
            owner[column] = field
    rows = [ln.split() for ln in lines if ln.strip() and not ln.startswith('#')]
    rows = [row for row in rows if len(row) == len(header)]
    if not rows or not owner:
        raise CfdError(f"'{path}': no residual rows")
    iterations = np.array([float(row[0]) for row in rows])
    initial: dict[str, np.ndarray] = {}
    for column, name in owner.items():
        values = np.array([_float(row[column]) for row in rows])
        initial[name] = values if name not in initial else np.maximum(initial[name], values)
    return ResidualHistory(iterations, initial)


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def read_yplus(path: Path, patch: str) -> YPlus:
    """y+ of ``patch`` at the last time in a v1912 yPlus.dat."""
    try:
        lines = path.read_text(encoding='utf-8').splitlines()
    except OSError as exc:
        raise CfdError(f"'{path}': cannot read ({exc.strerror or exc})") from None
    rows = [ln.split() for ln in lines if ln.strip() and not ln.startswith('#')]
    mine = [row for row in rows if len(row) == 5 and row[1] == patch]
    if not mine:
        raise CfdError(f"'{path}': no y+ of patch '{patch}'")
    low, high, mean = (float(v) for v in mine[-1][2:5])
    return YPlus(low, mean, high)


def translation_coefficients(density: float, speed: float, length: float,
                             frontal_area: float, side_area: float) -> tuple[Coefficient, ...]:
    """Signed body-frame coefficients in translation at V = ``speed``:
    F_x = q A_x c_x, F_y = q A_y c_y, N = q A_y L c_n, q = rho V^2 / 2 (the vehicle:
    A_x = W H, A_y = L H; so c_x < 0 moving ahead)."""
    q = 0.5 * density * speed**2
    return (Coefficient('c_x', (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), q * frontal_area),
            Coefficient('c_y', (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), q * side_area),
            Coefficient('c_n', (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), q * side_area * length))


def turning_coefficient(density: float, turn_rate: float, length: float,
                        side_area: float) -> Coefficient:
    """c_n of the yaw moment when turning at r: N = -1/2 rho (L H) L c_n (r L/2)|r L/2|
    (dsm_sim.hydrodynamics.FluidResistance; c_n > 0 resists the turn)."""
    end = 0.5 * turn_rate * length
    return Coefficient('c_n', (0.0, 0.0, 0.0), (0.0, 0.0, 1.0),
                       -0.5 * density * side_area * length * end * abs(end))


def drag_coefficient(name: str, density: float, speed: float, area: float,
                     direction_deg: float) -> Coefficient:
    """Positive drag coefficient F_D = 1/2 rho V^2 A c_d, F_D the force against the motion
    in ``direction_deg`` (body frame)."""
    beta = math.radians(direction_deg)
    return Coefficient(name, (-math.cos(beta), -math.sin(beta), 0.0), (0.0, 0.0, 0.0),
                       0.5 * density * speed**2 * area)


def body_frame(history: ForceHistory, rotation_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Force and moment turned back from the domain (the body turned by ``rotation_deg``
    about z) into the body frame."""
    back = rotation_z(-rotation_deg)
    return history.force @ back.T, history.moment @ back.T


def coefficient_history(history: ForceHistory, rotation_deg: float,
                        coefficients: Sequence[Coefficient]) -> dict[str, np.ndarray]:
    """Each coefficient per iteration."""
    force, moment = body_frame(history, rotation_deg)
    return {c.name: (force @ np.array(c.force) + moment @ np.array(c.moment)) / c.scale
            for c in coefficients}


def reduce(history: ForceHistory, residuals: ResidualHistory, rotation_deg: float,
           coefficients: Sequence[Coefficient],
           limits: ConvergenceLimits | None = None) -> Reduction:
    """The mean of each coefficient over the last ``limits.window`` iterations and the
    convergence verdict (``ConvergenceLimits``: block means, residuals, enough iterations,
    finite forces)."""
    limits = limits or ConvergenceLimits()
    series = coefficient_history(history, rotation_deg, coefficients)
    n = len(history.iterations)
    window = {name: values[-limits.window:] for name, values in series.items()}
    means = {name: float(np.mean(values)) for name, values in window.items()}
    largest = max((abs(m) for m in means.values() if math.isfinite(m)), default=0.0)
    spreads, swings = {}, {}
    for name, values in window.items():
        magnitude = max(abs(means[name]), limits.spread_floor * largest)
        blocks = [float(np.mean(b)) for b in np.array_split(values, limits.blocks)]
        spreads[name] = ((max(blocks) - min(blocks)) / magnitude if magnitude > 0.0
                         else math.inf)
        swings[name] = float(np.ptp(values)) / magnitude if magnitude > 0.0 else math.inf
    averaged = {name: float(np.mean(values[-limits.window:]))
                for name, values in residuals.initial.items()}
    reasons = []
    if n < limits.window:
        reasons.append(f'ran {n} iterations, fewer than the window of {limits.window}')
    if not all(math.isfinite(m) for m in means.values()):
        reasons.append('forces are not finite')
    for name, value in averaged.items():
        if not value <= limits.residual:
            reasons.append(f'{name} residual {value:.3g} above {limits.residual:g}')
    for name, value in spreads.items():
        if not value <= limits.spread:
            reasons.append(f'{name} block means {100 * value:.3g} % apart, above '
                           f'{100 * limits.spread:g} % over the last {limits.window} '
                           f'iterations')
    convergence = Convergence(not reasons, '; '.join(reasons), averaged,
                              max(spreads.values(), default=0.0),
                              max(swings.values(), default=0.0))
    return Reduction(means, spreads, convergence, int(history.iterations[-1]) if n else 0)
