"""The mesh study: one case on three meshes refined by about 1.5 in cell size, the relative
change of each coefficient between the two finest meshes, and Richardson extrapolation with
the grid convergence index of Celik et al. (2008), "Procedure for estimation and reporting
of uncertainty due to discretization in CFD applications", J. Fluids Eng. 130(7) 078001
(pure numpy)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

CHANGE_LIMIT = 0.05  # a coefficient changing more than this between the finest two is flagged
_SAFETY = 1.25  # Celik et al. eq. (7): GCI = 1.25 e_a / (r^p - 1)


@dataclass(frozen=True)
class GridConvergence:
    """One coefficient on three meshes, fine first: values phi_1..3 at cell sizes h_1..3.

    ``change``: |phi_1 - phi_2| relative to max(|phi_1|, ``scale``); ``flagged``: it is
    above CHANGE_LIMIT. ``behaviour``: 'monotonic' (0 < R < 1, R = e_21/e_32, e_21 = phi_2 -
    phi_1, e_32 = phi_3 - phi_2), 'oscillatory' (R < 0), 'divergent' (R >= 1) or 'converged'
    (no change at all). For monotonic convergence the observed order ``order``, the
    extrapolated value ``extrapolated`` and the fine-grid ``gci``; otherwise None.
    """

    name: str
    values: tuple[float, float, float]
    sizes: tuple[float, float, float]
    change: float
    flagged: bool
    behaviour: str
    order: float | None
    extrapolated: float | None
    gci: float | None


def observed_order(e21: float, e32: float, r21: float, r32: float) -> float:
    """p of Celik et al. eqs. (3a-c): p = |ln|e32/e21| + q(p)| / ln r21,
    q(p) = ln((r21^p - s) / (r32^p - s)), s = sign(e32/e21), by fixed-point iteration."""
    s = math.copysign(1.0, e32 / e21)
    ratio = math.log(abs(e32 / e21))
    p = abs(ratio) / math.log(r21)
    for _ in range(200):
        q = math.log((r21**p - s) / (r32**p - s))
        updated = abs(ratio + q) / math.log(r21)
        if abs(updated - p) < 1e-12:
            return updated
        p = updated
    return p


def grid_convergence(name: str, values: Sequence[float], sizes: Sequence[float],
                     scale: float = 0.0) -> GridConvergence:
    """The study of one coefficient: ``values`` and cell ``sizes`` ordered fine, medium,
    coarse (h_1 < h_2 < h_3); ``scale`` a floor for the relative change of a coefficient
    near zero (e.g. the largest coefficient of the run)."""
    phi1, phi2, phi3 = (float(v) for v in values)
    h1, h2, h3 = (float(h) for h in sizes)
    if not 0.0 < h1 < h2 < h3:
        raise ValueError(f'cell sizes must grow from fine to coarse, got {h1}, {h2}, {h3}')
    e21, e32 = phi2 - phi1, phi3 - phi2
    magnitude = max(abs(phi1), scale)
    change = abs(e21) / magnitude if magnitude > 0.0 else 0.0
    order = extrapolated = gci = None
    if e21 == 0.0 and e32 == 0.0:
        behaviour = 'converged'
    elif e32 == 0.0 or e21 / e32 >= 1.0:
        behaviour = 'divergent'
    elif e21 / e32 < 0.0:
        behaviour = 'oscillatory'
    elif e21 == 0.0:
        behaviour = 'converged'
    else:
        behaviour = 'monotonic'
        r21, r32 = h2 / h1, h3 / h2
        order = observed_order(e21, e32, r21, r32)
        growth = r21**order
        extrapolated = (growth * phi1 - phi2) / (growth - 1.0)
        relative = abs(e21 / phi1) if phi1 != 0.0 else math.inf
        gci = _SAFETY * relative / (growth - 1.0)
    return GridConvergence(name, (phi1, phi2, phi3), (h1, h2, h3), change,
                           change > CHANGE_LIMIT, behaviour, order, extrapolated, gci)


def mesh_study(coefficients: dict[str, Sequence[float]],
               sizes: Sequence[float]) -> tuple[GridConvergence, ...]:
    """Every coefficient's study; the change of each is relative to the larger of its own
    and the largest fine-mesh coefficient magnitude (a side force near zero in a symmetric
    flow is judged against the drag, as the convergence test judges it)."""
    largest = max((abs(float(v[0])) for v in coefficients.values()), default=0.0)
    return tuple(grid_convergence(name, values, sizes, largest)
                 for name, values in coefficients.items())


def study_text(results: Sequence[GridConvergence], meshes: Sequence[str]) -> str:
    """The study as CSV text (one row per coefficient), '#' lines explaining it."""
    fine, medium, coarse = meshes
    lines = ['# Mesh study (Celik et al. 2008, J. Fluids Eng. 130(7) 078001): phi_1 on the '
             'finest mesh,',
             f'# meshes {fine} (h_1), {medium} (h_2), {coarse} (h_3); change = |phi_1 - '
             f'phi_2| relative, flagged above {100 * CHANGE_LIMIT:g} %;',
             '# order, extrapolated and gci (fine-grid convergence index) for monotonic '
             'convergence only.',
             'coefficient,phi_1,phi_2,phi_3,h_1,h_2,h_3,change,flagged,behaviour,order,'
             'extrapolated,gci']

    def cell(value: float | None) -> str:
        return '' if value is None else f'{value:.6g}'

    for r in results:
        lines.append(','.join([r.name, *(cell(v) for v in r.values),
                               *(cell(h) for h in r.sizes), cell(r.change),
                               'yes' if r.flagged else 'no', r.behaviour, cell(r.order),
                               cell(r.extrapolated), cell(r.gci)]))
    return '\n'.join(lines) + '\n'
