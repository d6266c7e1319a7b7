"""Static equilibrium of a DEM chain: damped dynamic relaxation, then Newton's method.

Phase 1 (far from equilibrium: a slack hose, an unstretched chain) integrates the chain's
own dynamics with backward Euler, an extra mass-proportional damping alpha M and kinetic
damping, from rest, until the largest generalised force residual is below
``relax_tolerance``: the path follows the physics, so it ends near the stable
equilibrium. Phase 2 solves F(q) = 0 by Newton's method with the same banded Jacobian
K = dF/dq (a small diagonal shift keeps nearly free modes regular), falling back to
relaxation if a Newton step increases the residual.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.riser.chain import BlockMatrix, ChainModel, ChainState, EndMotion
from dsm_sim.riser.integrator import BandedBlockSolver
from dsm_sim.riser.rotation import log_so3

_RELAX_STEP = 0.8  # s, pseudo-time step of the relaxation (halved while it blows up)
_RELAX_DAMPING = 0.1  # 1/s, alpha
_REFRESH_ROTATION = 0.02  # rad a body may turn before the relaxation refreshes K
_NEWTON_SHIFT = 1e-9
_KINETIC = True  # relative diagonal shift of Newton's matrix

Memo = Callable[[Callable[..., Any]], Callable[..., Any]]  # a caching decorator


@dataclass
class StaticResult:
    state: ChainState
    iterations: int
    residual: float


def solve_static(
    model: ChainModel,
    state: ChainState,
    top: EndMotion | None,
    bottom: EndMotion | None,
    *,
    tolerance: float = 10.0,
    max_iterations: int = 400,
    relax_tolerance: float = 200.0,
) -> StaticResult:
    """Equilibrium near ``state`` (velocities zero) with the ends held at ``top`` / ``bottom``.

    ``tolerance`` bounds the largest generalised force residual (N or N m);
    ``max_iterations`` bounds the Newton iterations (the relaxation runs at most 20 times as
    many steps). Raises PhysicsDivergenceError('riser', ...) if it does not converge.
    """
    solver = BandedBlockSolver(model.n_bodies)
    current = state.copy()
    current.velocity[:] = 0.0
    current.angular_velocity[:] = 0.0
    steps = 0
    norm = _norm(model, current, top, bottom)
    if norm > relax_tolerance:
        current, steps = _relax(model, current, top, bottom, solver, relax_tolerance,
                                20 * max_iterations)
        norm = _norm(model, current, top, bottom)
    for iteration in range(1, max_iterations + 1):
        if norm <= tolerance:
            return StaticResult(current, steps + iteration - 1, norm)
        residual = model.forces(current, 0.0, top, bottom, waves=False).generalized
        stiff, _ = model.jacobians(current, top, bottom)
        diag = -stiff.diag.copy()
        scale = np.max(np.abs(np.diagonal(diag, axis1=1, axis2=2)))
        diag[:, range(6), range(6)] += _NEWTON_SHIFT * scale
        solver.factor(BlockMatrix(diag, -stiff.upper, -stiff.lower))
        trial = current.advanced(solver.solve(residual))
        trial_norm = _norm(model, trial, top, bottom)
        if not np.isfinite(trial_norm):
            raise PhysicsDivergenceError("riser", "static solution produced non-finite loads")
        if trial_norm > norm:
            current, more = _relax(model, current, top, bottom, solver, 0.5 * norm,
                                   20 * max_iterations)
            steps += more
            norm = _norm(model, current, top, bottom)
            continue
        current, norm = trial, trial_norm
    if norm <= tolerance:
        return StaticResult(current, steps + max_iterations, norm)
    raise PhysicsDivergenceError(
        "riser", f"static equilibrium not reached in {max_iterations} Newton iterations "
        f"(residual {norm:.3g} > {tolerance:.3g})")


def _norm(model: ChainModel, state: ChainState, top: EndMotion | None,
          bottom: EndMotion | None) -> float:
    """Largest static residual: the loads with the bodies at rest."""
    rest = state.copy()
    rest.velocity[:] = 0.0
    rest.angular_velocity[:] = 0.0
    return float(np.max(np.abs(model.forces(rest, 0.0, top, bottom, waves=False).generalized)))


def _relax(model: ChainModel, state: ChainState, top: EndMotion | None, bottom: EndMotion | None,
           solver: BandedBlockSolver, target: float, max_steps: int) -> tuple[ChainState, int]:
    """Relaxation until the residual is below target; restarted with half the pseudo-time
    step if it blows up (too large rotations per step for the linearised step)."""
    h = _RELAX_STEP
    while h >= _RELAX_STEP / 32.0:
        result = _relax_with_step(model, state, top, bottom, solver, target, max_steps, h)
        if result is not None:
            return result
        h *= 0.5
    raise PhysicsDivergenceError("riser", "static relaxation diverged at every step size")


def _relax_with_step(model: ChainModel, state: ChainState, top: EndMotion | None,
                     bottom: EndMotion | None, solver: BandedBlockSolver, target: float,
                     max_steps: int, h: float) -> tuple[ChainState, int] | None:
    """Damped backward-Euler pseudo-dynamics from rest (kinetic damping: the velocities are
    zeroed whenever the kinetic energy passes a maximum); None if it blows up."""
    alpha = _RELAX_DAMPING
    current = state.copy()
    current.velocity[:] = 0.0
    current.angular_velocity[:] = 0.0
    reference = None
    mass = stiff = None
    kinetic = 0.0
    limit = None
    steps = 0
    while steps < max_steps:
        steps += 1
        forces = model.forces(current, 0.0, top, bottom, waves=False).generalized
        norm = float(np.max(np.abs(forces)))
        if limit is None:
            limit = 100.0 * max(norm, 1e4)
        if not np.isfinite(norm) or norm > limit:
            return None
        if norm <= target and _norm(model, current, top, bottom) <= target:
            break
        if reference is None or np.max(np.abs(
                log_so3(np.matmul(np.swapaxes(reference, -1, -2), current.rotation)))) \
                > _REFRESH_ROTATION:
            mass = model.mass_matrix(current)
            stiff, damp = model.jacobians(current, top, bottom)
            solver.factor(BlockMatrix(
                (1.0 + h * alpha) * mass - h * damp.diag - h * h * stiff.diag,
                -h * damp.upper - h * h * stiff.upper,
                -h * damp.lower - h * h * stiff.lower))
            reference = current.rotation.copy()
        u = np.concatenate((current.velocity, current.angular_velocity), axis=1)
        momentum = np.matmul(mass, u[..., None])[..., 0]
        du = solver.solve(h * (forces - alpha * momentum) + h * h * stiff.matvec(u))
        u = u + du
        new_kinetic = 0.5 * float(np.einsum("ni,nij,nj->", u, mass, u))
        if new_kinetic < kinetic:
            u[:] = 0.0
            new_kinetic = 0.0
        kinetic = new_kinetic
        current = current.advanced(h * u)
        current.velocity = u[:, :3]
        current.angular_velocity = u[:, 3:]
    rest = current.copy()
    rest.velocity[:] = 0.0
    rest.angular_velocity[:] = 0.0
    return rest, steps
