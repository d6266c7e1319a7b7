"""Static equilibrium of a DEM chain: damped dynamic relaxation, then Newton's method.

Phase 1 (far from equilibrium: a slack hose, an unstretched chain) integrates the chain's
own dynamics with backward Euler, an extra mass-proportional damping alpha M and kinetic
damping, from rest, until the largest generalised force residual is below
``relax_tolerance``: the path follows the physics, so it ends near the stable
equilibrium. Phase 2 solves F(q) = 0 by Newton's method with the same banded Jacobian
K = dF/dq (a small diagonal shift keeps nearly free modes regular), falling back to
relaxation if a Newton step increases the residual.

``method="continuation"`` (``solve_static``) reaches the same residual tolerance at about a
quarter of the cost from ``RiserSystem.initial_shape`` (a tenth from the equilibrium in
another current), by another path, so to another point within the tolerance: the same
pseudo-dynamics with a pseudo-time step that grows as the residual falls (switched
evolution relaxation: h = h_0 max(1, F_ref / |F|), at most ``_SER_GROWTH`` h_0), each step's
rotations and translations capped (a trust region: the linearised step of a turning stiff
element stretches it), the connectors' blocks in closed form and refreshed only at the
bodies that turned, and Newton's method with the loads' full derivatives
(``ChainModel.load_stiffness``) and no shift beyond the mass M / h_N^2 tried as soon as the
residual is below ``_NEWTON_START``: the soft modes of the hose on the seabed (about 1 N/m)
converge in two or three Newton steps, where relaxation takes hundreds. It keeps the
relaxation's first pseudo-time step, its blow-up test and its restarts with half the step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.riser.chain import (
    BlockMatrix,
    ChainForces,
    ChainModel,
    ChainState,
    EndMotion,
    connectors_at,
)
from dsm_sim.riser.integrator import BandedBlockSolver, BlockThomasSolver
from dsm_sim.riser.rotation import log_so3
from dsm_sim.riser.step_kernel import advance_kernel
from dsm_sim.validation import ParameterError

_RELAX_STEP = 0.8  # s, pseudo-time step of the relaxation (halved while it blows up)
_RELAX_DAMPING = 0.1  # 1/s, alpha
_REFRESH_ROTATION = 0.02  # rad a body may turn before the relaxation refreshes K
_NEWTON_SHIFT = 1e-9
_KINETIC = True  # relative diagonal shift of Newton's matrix

STATIC_METHODS = ("relaxation", "continuation")
# method="continuation": the pseudo-time step grows below _SER_REFERENCE (N) of residual as
# 1 / residual, up to _SER_GROWTH times the first; a step turns no body by more than
# _TURN_CAP (rad) and moves none by more than _MOVE_CAP (m)
_SER_REFERENCE = 3000.0
_SER_GROWTH = 10.0
_TURN_CAP = 0.1
_MOVE_CAP = 1.0
_STEP_CHANGE = 0.25  # relative change of the pseudo-time step that refactors the matrix
_TENSION_CHANGE = 0.25  # relative change of a connector tension that refreshes every block
_STALL = 10  # steps without a new least residual that refresh every block
_NEWTON_START = 20.0  # N, residual below which Newton's method is tried (again below half)
_NEWTON_STEP = 1e3  # s, h_N of Newton's matrix M / h_N^2 - K
_NEWTON_ITERATIONS = 8
_NEWTON_GROWTH = 100.0  # a Newton attempt whose residual grows by this much is abandoned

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
    method: str = "relaxation",
) -> StaticResult:
    """Equilibrium near ``state`` (velocities zero) with the ends held at ``top`` / ``bottom``.

    ``tolerance`` bounds the largest generalised force residual (N or N m);
    ``max_iterations`` bounds the Newton iterations (the relaxation runs at most 20 times as
    many steps). ``method``: "relaxation", then Newton's method (the module docstring), or
    "continuation" (there too; it takes no ``relax_tolerance``, and at most 20
    ``max_iterations`` pseudo-time steps). Raises PhysicsDivergenceError('riser', ...) if
    it does not converge.
    """
    if method not in STATIC_METHODS:
        raise ParameterError(f"static method must be one of {', '.join(STATIC_METHODS)}, "
                             f"got {method!r}")
    if method == "continuation":
        return _continuation(model, state, top, bottom, tolerance, 20 * max_iterations)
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
    return _halving(lambda h: _relax_with_step(model, state, top, bottom, solver, target,
                                               max_steps, h), "relaxation")


def _halving(attempt: Callable[[float], Any], what: str) -> Any:
    """``attempt(h)`` from the first pseudo-time step ``_RELAX_STEP``, with half the step
    while it blows up (returns None), down to 1/32 of it."""
    h = _RELAX_STEP
    while h >= _RELAX_STEP / 32.0:
        result = attempt(h)
        if result is not None:
            return result
        h *= 0.5
    raise PhysicsDivergenceError("riser", f"static {what} diverged at every step size")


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


def _at_rest(state: ChainState) -> ChainState:
    rest = state.copy()
    rest.velocity[:] = 0.0
    rest.angular_velocity[:] = 0.0
    return rest


def _moved(model: ChainModel, state: ChainState, dq: np.ndarray, u: np.ndarray) -> ChainState:
    """The state moved by dq (n, 6) (``ChainState.advanced``; compiled:
    ``step_kernel.advance_kernel``) with the velocities u (n, 6)."""
    if model.compiled:
        moved = ChainState(np.empty_like(state.position), np.empty_like(state.rotation),
                           u[:, :3].copy(), u[:, 3:].copy())
        advance_kernel(np.ascontiguousarray(state.position), np.ascontiguousarray(state.rotation),
                       np.ascontiguousarray(dq), moved.position, moved.rotation)
        return moved
    moved = state.advanced(dq)
    moved.velocity, moved.angular_velocity = u[:, :3].copy(), u[:, 3:].copy()
    return moved


def _solver(model: ChainModel) -> BandedBlockSolver | BlockThomasSolver:
    """The block Thomas algorithm when compiled (the matrices here keep a mass term, which
    keeps the elimination regular), else LAPACK's banded solver."""
    n = model.n_bodies
    return BlockThomasSolver(n) if model.compiled else BandedBlockSolver(n)


def _assemble(model: ChainModel, state: ChainState, top: EndMotion | None,
              bottom: EndMotion | None, blocks: tuple[np.ndarray, np.ndarray],
              generalized: np.ndarray, a: float, b: float) -> tuple[BlockMatrix, BlockMatrix]:
    """M - a D - b K and K, K with ``ChainModel.load_stiffness`` (compiled:
    ``ChainModel.compiled_iteration_matrix``), from the connectors' ``blocks`` and the
    static loads ``generalized`` at the state."""
    if model.compiled:
        matrix, stiff = model.compiled_iteration_matrix(state, top, bottom, blocks, generalized,
                                                        a, b)
    else:
        mass = model.mass_matrix(state)
        stiff, damp = model.jacobians(state, top, bottom, blocks)
        matrix = BlockMatrix(mass - a * damp.diag - b * stiff.diag,
                             -a * damp.upper - b * stiff.upper, -a * damp.lower - b * stiff.lower)
    extra = model.load_stiffness(state)
    stiff.diag += extra
    matrix.diag -= b * extra
    return matrix, stiff


class _PseudoTimeMatrix:
    """The continuation's iteration matrix (1 + h alpha) M - h D - h^2 K, held divided by
    (1 + h alpha) (``_assemble``'s form), and factored (``_solver``). Its connector blocks
    (closed form) are kept: all refreshed when a connector's tension has changed by
    ``_TENSION_CHANGE`` or the caller reports a stall, those at the bodies turned by more
    than half ``_REFRESH_ROTATION`` when one has turned by more; the matrix is refactored
    then or when the pseudo-time step has changed by ``_STEP_CHANGE``."""

    def __init__(self, model: ChainModel, top: EndMotion | None,
                 bottom: EndMotion | None) -> None:
        self.model, self.top, self.bottom = model, top, bottom
        n = model.n_bodies
        self.solver = _solver(model)
        self._blocks: tuple[np.ndarray, np.ndarray] | None = None
        self._frames = np.empty((n, 3, 3))
        self._tension = self._tension_scale = np.empty(n - 1)
        self._cos_limit = float(np.cos(_REFRESH_ROTATION))
        self._cos_batch = float(np.cos(0.5 * _REFRESH_ROTATION))
        self.h = 0.0
        self.scale = 1.0
        self.mass = np.empty((n, 6, 6))
        self.stiffness: BlockMatrix | None = None

    def update(self, state: ChainState, loads: ChainForces, h: float, stalled: bool) -> None:
        """Refresh and refactor as the class docstring says; ``h`` is then the step the
        factors are for."""
        if not self._refresh_blocks(state, loads.tension, stalled) \
                and abs(h - self.h) <= _STEP_CHANGE * self.h:
            return
        scale = 1.0 + h * _RELAX_DAMPING
        matrix, self.stiffness = _assemble(self.model, state, self.top, self.bottom,
                                           self._blocks, loads.generalized, h / scale,
                                           h * h / scale)
        self.solver.factor(matrix)
        self.mass = self.model.mass_matrix(state)
        self.h, self.scale = h, scale

    def _refresh_blocks(self, state: ChainState, tension: np.ndarray, stalled: bool) -> bool:
        """Whether the connector blocks were refreshed (some or all)."""
        model = self.model
        if self._blocks is None or stalled or float(np.max(
                np.abs(tension - self._tension) / self._tension_scale)) > _TENSION_CHANGE:
            self._blocks = model.connector_jacobians(state, closed_form=True)
            self._frames[:] = state.rotation
            self._tension = tension.copy()
            self._tension_scale = np.abs(tension) + 0.01 * float(np.max(np.abs(tension))) + 1.0
            return True
        # the cosine of each body's turn since its blocks: (trace(R_0^T R) - 1) / 2
        cosine = 0.5 * (np.einsum("nij,nij->n", self._frames, state.rotation) - 1.0)
        if float(np.min(cosine)) >= self._cos_limit:
            return False
        turned = cosine < self._cos_batch
        model.update_connector_jacobians(state, self._blocks, connectors_at(turned),
                                         closed_form=True)
        self._frames[turned] = state.rotation[turned]
        return True


def _continuation(model: ChainModel, state: ChainState, top: EndMotion | None,
                  bottom: EndMotion | None, tolerance: float, max_steps: int) -> StaticResult:
    """``solve_static``'s "continuation", restarted with half the first pseudo-time step
    while it blows up."""
    return _halving(lambda h: _continue_with_step(model, state, top, bottom, tolerance,
                                                  max_steps, h), "continuation")


def _continue_with_step(model: ChainModel, state: ChainState, top: EndMotion | None,
                        bottom: EndMotion | None, tolerance: float, max_steps: int,
                        h0: float) -> StaticResult | None:
    """The pseudo-dynamics of ``_relax_with_step`` from rest with the growing, capped steps
    of the module docstring and Newton's method (``_newton``) below ``_NEWTON_START`` (again
    below half the residual it last failed from); None if it blows up."""
    alpha = _RELAX_DAMPING
    matrix = _PseudoTimeMatrix(model, top, bottom)
    current = _at_rest(state)
    kinetic = 0.0
    limit = None
    newton_below = max(_NEWTON_START, tolerance)
    best, best_step = math.inf, 0
    for step in range(1, max_steps + 1):
        loads = model.forces(current, 0.0, top, bottom, waves=False)
        norm = float(np.max(np.abs(loads.generalized)))
        if limit is None:
            limit = 100.0 * max(norm, 1e4)
        if not math.isfinite(norm) or norm > limit:
            return None
        if norm <= newton_below:
            result = _newton(model, current, top, bottom, tolerance)
            if result is not None:
                return StaticResult(result.state, step + result.iterations, result.residual)
            newton_below = 0.5 * norm
        stalled = step - best_step > _STALL
        if norm < best or stalled:
            best, best_step = norm, step
        matrix.update(current, loads, h0 * min(max(_SER_REFERENCE / norm, 1.0), _SER_GROWTH),
                      stalled)
        h = matrix.h
        u = np.concatenate((current.velocity, current.angular_velocity), axis=1)
        momentum = np.einsum("nij,nj->ni", matrix.mass, u)
        u = u + matrix.solver.solve(
            (h * (loads.generalized - alpha * momentum) + h * h * matrix.stiffness.matvec(u))
            / matrix.scale)
        u *= min(1.0, _TURN_CAP / max(h * float(np.max(np.abs(u[:, 3:]))), 1e-300),
                 _MOVE_CAP / max(h * float(np.max(np.abs(u[:, :3]))), 1e-300))
        new_kinetic = 0.5 * float(np.einsum("ni,nij,nj->", u, matrix.mass, u))
        if new_kinetic < kinetic:
            u[:] = 0.0
            new_kinetic = 0.0
        kinetic = new_kinetic
        current = _moved(model, current, h * u, u)
    raise PhysicsDivergenceError(
        "riser", f"static equilibrium not reached in {max_steps} pseudo-time steps")


def _newton(model: ChainModel, state: ChainState, top: EndMotion | None,
            bottom: EndMotion | None, tolerance: float) -> StaticResult | None:
    """Newton's method from ``state`` at rest, (M / h_N^2 - K) dq = F with K of ``_assemble``
    (fresh closed-form connector blocks every iteration): the result once the residual is
    below ``tolerance``, None if it is not within ``_NEWTON_ITERATIONS`` or grows by
    ``_NEWTON_GROWTH`` (its steps may raise it on the way: a soft mode's first step
    stretches the stiff elements it turns)."""
    current = _at_rest(state)
    solver = _solver(model)
    gain = _NEWTON_STEP * _NEWTON_STEP
    loads = model.forces(current, 0.0, top, bottom, waves=False).generalized
    norm = start = float(np.max(np.abs(loads)))
    for iteration in range(_NEWTON_ITERATIONS + 1):
        if norm <= tolerance:
            return StaticResult(current, iteration, norm)
        if iteration == _NEWTON_ITERATIONS or not math.isfinite(norm) \
                or norm > _NEWTON_GROWTH * start:
            break
        blocks = model.connector_jacobians(current, closed_form=True)
        matrix, _ = _assemble(model, current, top, bottom, blocks, loads, 0.0, gain)
        try:
            solver.factor(matrix)
        except PhysicsDivergenceError:
            break
        zero = np.zeros((model.n_bodies, 6))
        current = _moved(model, current, solver.solve(gain * loads), zero)
        loads = model.forces(current, 0.0, top, bottom, waves=False).generalized
        norm = float(np.max(np.abs(loads)))
    return None
