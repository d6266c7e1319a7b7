"""Linearly implicit theta-method for the DEM chain with a banded (block-tridiagonal) solve.

For M du/dt = F(q, u, t), dq/dt = u, one step of size h with Du = u_{n+1} - u_n and
Dq = h (u_n + theta Du) (rotations in the body frame: R_{n+1} = R_n exp([Dq_rot]_x)) is

    M Du = h [(1 - theta) F_n + theta F_{n+1}],   F_{n+1} ~ F_n + K Dq + D Du + B Dg,

    (M - h theta D - h^2 theta^2 K) Du = h F_n + h^2 theta K u_n + h theta B Dg,

with K = dF/dq, D = dF/du of the connectors and end joints and B Dg the change of the end
joints' wrench as the vessel and vehicle move by Dg over the step. The iteration matrix is
banded with 11 sub- and super-diagonals; its LU factors (LAPACK dgbtrf) are kept and reused
for ``jacobian_interval`` steps, so a step costs one load evaluation and one banded
back-substitution (dgbtrs), O(n) (with the compiled kernels: the block Thomas algorithm,
``BlockThomasSolver``, and the whole step in two kernels: ``step_kernel.theta_step_kernel``
and the new state's loads; a rebuild of the matrix in four: the connectors' blocks, their
part of the matrix (``jacobian_kernel.connector_assembly_kernel``, kept and updated where
the blocks are new), the assembly ``jacobian_kernel.iteration_matrix_kernel`` and the block
factorisation; ``closed_form``, which ``RiserSystem`` sets in waves, takes the connectors'
stiffness blocks in closed form instead of by central differences). The
matrix is rebuilt after ``jacobian_interval`` steps, when the step size changes, or when a
connector tension has changed by a quarter (the geometric stiffness follows it). As soon
as a body axis has turned by more than ``jacobian_rotation`` since its connectors' blocks
were computed, the blocks at every body turned by more than half that are recomputed, and
the matrix refactored: a stale block points a stiff spring the old way, and the part of it
the matrix no longer holds is integrated explicitly (riser.md).
theta = 1/2 is the trapezoidal rule (second order, non-dissipative; use it with a fresh
matrix every step); theta > 1/2 damps the unresolved stiff modes (amplification
(1 - theta) / theta as omega h -> infinity) at a low-frequency damping ratio of about
(theta - 1/2) omega h.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.riser.chain import (
    BlockMatrix,
    ChainForces,
    ChainModel,
    ChainState,
    ConnectorAssembly,
    EndMotion,
    connectors_at,
)
from dsm_sim.riser.step_kernel import (
    block_factor_kernel,
    block_solve_kernel,
    staleness_kernel,
    theta_step_kernel,
    turned_connectors_kernel,
)
from dsm_sim.validation import in_range, positive, positive_int

_BAND = 11  # 6 x 6 blocks coupling neighbours: 11 sub- and 11 super-diagonals
_TENSION_CHANGE = 0.25  # relative change of a connector tension that refreshes the matrix


class BandedBlockSolver:
    """LU factorisation and solves of a block-tridiagonal matrix (6 x 6 blocks)."""

    def __init__(self, n_bodies: int) -> None:
        self.n_bodies = n_bodies
        n = 6 * n_bodies
        self._rows = 3 * _BAND + 1
        self._n = n
        a = np.arange(6)
        k = np.arange(n_bodies)

        def flat(row0: np.ndarray, col0: np.ndarray) -> np.ndarray:
            i = row0[:, None, None] + a[None, :, None]
            j = col0[:, None, None] + a[None, None, :]
            band_row = 2 * _BAND + i - j
            return (band_row * n + j).ravel()

        self._idx_diag = flat(6 * k, 6 * k)
        self._idx_upper = flat(6 * k[:-1], 6 * k[1:])
        self._idx_lower = flat(6 * k[1:], 6 * k[:-1])
        self._lu: np.ndarray | None = None
        self._piv: np.ndarray | None = None

    def factor(self, mat: BlockMatrix) -> None:
        ab = np.zeros(self._rows * self._n)
        ab[self._idx_diag] = mat.diag.ravel()
        ab[self._idx_upper] = mat.upper.ravel()
        ab[self._idx_lower] = mat.lower.ravel()
        lu, piv, info = lapack.dgbtrf(ab.reshape(self._rows, self._n), _BAND, _BAND)
        if info != 0:
            raise PhysicsDivergenceError("riser", f"singular iteration matrix (dgbtrf info {info})")
        self._lu, self._piv = lu, piv

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        if self._lu is None:
            raise RuntimeError("BandedBlockSolver.solve called before factor")
        x, info = lapack.dgbtrs(self._lu, _BAND, _BAND, rhs.reshape(-1, 1), self._piv)
        if info != 0:
            raise PhysicsDivergenceError("riser", f"banded solve failed (dgbtrs info {info})")
        return x.reshape(self.n_bodies, 6)


class BlockThomasSolver:
    """The same factorisation and solves by the compiled block Thomas algorithm
    (``step_kernel``): block elimination without pivoting between blocks (within each 6 x 6
    block with partial pivoting), for the integrator's and the statics' matrices, whose mass
    and stiffness blocks dominate their rows (``statics._solver``)."""

    def __init__(self, n_bodies: int) -> None:
        self.n_bodies = n_bodies
        self._inverse = np.empty((n_bodies, 6, 6))
        self._gain = np.empty((max(n_bodies - 1, 0), 6, 6))
        self._upper: np.ndarray | None = None

    def factor(self, mat: BlockMatrix) -> None:
        self._upper = np.ascontiguousarray(mat.upper)
        singular = block_factor_kernel(np.ascontiguousarray(mat.diag), self._upper,
                                       np.ascontiguousarray(mat.lower), self._inverse,
                                       self._gain)
        if singular >= 0:
            self._upper = None
            raise PhysicsDivergenceError(
                "riser", f"singular iteration matrix (block {singular} of the elimination)")

    @property
    def factors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The inverses D'_k^-1, gains G_k and upper blocks U_k that ``block_solve_kernel``
        solves with."""
        if self._upper is None:
            raise RuntimeError("BlockThomasSolver used before factor")
        return self._inverse, self._gain, self._upper

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        out = np.empty((self.n_bodies, 6))
        block_solve_kernel(*self.factors, np.ascontiguousarray(rhs.reshape(self.n_bodies, 6)),
                           out)
        return out


class ThetaIntegrator:
    """Steps a ChainModel with the linearly implicit theta-method (see the module docstring)."""

    def __init__(self, model: ChainModel, theta: float = 0.6, jacobian_interval: int = 100,
                 jacobian_rotation: float = 0.01, *, closed_form: bool = False) -> None:
        """``closed_form``: the connectors' stiffness blocks in closed form
        (``ChainModel.connector_jacobians``), a fifth of the differences' cost."""
        self.model = model
        self.closed_form = closed_form
        self.theta = in_range("theta", theta, 0.5, 1.0)
        self.jacobian_interval = positive_int("jacobian_interval", jacobian_interval)
        limit = in_range("jacobian_rotation", jacobian_rotation, 1e-6, 1.0)
        self._cos_limit = float(np.cos(limit))
        self._cos_batch = float(np.cos(0.5 * limit))
        self._axes: np.ndarray | None = None
        self._alignment = np.empty(model.n_bodies)
        self.solver: BandedBlockSolver | BlockThomasSolver = (
            BlockThomasSolver(model.n_bodies) if model.compiled
            else BandedBlockSolver(model.n_bodies))
        self._stiffness: BlockMatrix | None = None
        self._blocks: tuple[np.ndarray, np.ndarray] | None = None
        self._assembly = ConnectorAssembly.empty(model.n_bodies)  # compiled: kept, updated
        self._changed = np.empty(max(model.n_bodies - 1, 0), dtype=np.int64)
        self._h: float | None = None
        self._age = 0
        self._forces: ChainForces | None = None
        self.factorizations = 0
        self.partial_refreshes = 0

    def reset(self) -> None:
        """Forget the cached loads and iteration matrix (after the state was changed outside)."""
        self._forces = None
        self._stiffness = None
        self._h = None

    def forces(self, state: ChainState, t: float, top: EndMotion | None,
               bottom: EndMotion | None) -> ChainForces:
        """The loads at the current state (cached from the end of the last step)."""
        if self._forces is None:
            self._forces = self.model.forces(state, t, top, bottom)
        return self._forces

    def _refresh(self, state: ChainState, h: float, top: EndMotion | None,
                 bottom: EndMotion | None, partial: bool = False) -> None:
        """Rebuild the iteration matrix: every connector block, or (``partial``) only the
        blocks of the connectors at the bodies turned by more than half the limit (their
        cosines in ``_alignment``); compiled, the connectors' blocks,
        ``ChainModel.compiled_iteration_matrix`` (its connectors' part updated at those
        connectors only) and the factorisation are four kernel calls (five when partial:
        ``step_kernel.turned_connectors_kernel`` finds the connectors)."""
        forces = self.forces(state, 0.0, top, bottom)
        changed = None  # the connectors whose blocks are new: all
        if not partial or self._blocks is None:
            self._blocks = self.model.connector_jacobians(state, closed_form=self.closed_form)
            self._axes = state.rotation[:, :, 0].copy()
            tension = forces.tension
            self._tension = tension.copy()
            self._tension_scale = np.abs(tension) + 0.01 * float(np.max(np.abs(tension))) + 1.0
            self._age = 0
        else:
            if self.model.compiled:
                count = turned_connectors_kernel(self._alignment, self._cos_batch,
                                                 np.ascontiguousarray(state.rotation),
                                                 self._axes, self._changed)
                changed = self._changed[:count]
            else:
                turned = self._alignment < self._cos_batch
                changed = connectors_at(turned)
                self._axes[turned] = state.rotation[turned, :, 0]
            self.model.update_connector_jacobians(state, self._blocks, changed,
                                                  closed_form=self.closed_form)
            self.partial_refreshes += 1
        th = self.theta
        a, b = h * th, (h * th) ** 2
        if self.model.compiled:
            matrix, stiff = self.model.compiled_iteration_matrix(
                state, top, bottom, self._blocks, forces.generalized, a, b, self._assembly,
                changed)
        else:
            mass = self.model.mass_matrix(state)
            stiff, damp = self.model.jacobians(state, top, bottom, self._blocks)
            matrix = BlockMatrix(
                mass - a * damp.diag - b * stiff.diag,
                -a * damp.upper - b * stiff.upper,
                -a * damp.lower - b * stiff.lower,
            )
        self.solver.factor(matrix)
        self.factorizations += 1
        self._stiffness = stiff
        self._h = h

    def step(
        self,
        state: ChainState,
        h: float,
        t: float,
        start: tuple[EndMotion | None, EndMotion | None],
        end: tuple[EndMotion | None, EndMotion | None],
    ) -> ChainState:
        """Advance from t to t + h; ``start`` / ``end`` are the (top, bottom) end motions."""
        positive("dt", h)
        forces = self.forces(state, t, *start)
        if self._stiffness is None or self._h != h or self._age >= self.jacobian_interval:
            self._refresh(state, h, *start)
        else:
            change, aligned = self._staleness(forces.tension, state.rotation)
            if change > _TENSION_CHANGE:
                self._refresh(state, h, *start)
            elif aligned < self._cos_limit:  # with it, the bodies half as far turned
                self._refresh(state, h, *start, partial=True)
        self._age += 1
        if self.model.compiled:
            return self._compiled_step(state, h, t, forces, start, end)
        return self._numpy_step(state, h, t, forces, start, end)

    def _staleness(self, tension: np.ndarray, rotation: np.ndarray) -> tuple[float, float]:
        """The largest relative change of a connector tension since the matrix was built and
        the smallest cosine of a body axis' turn since its blocks were (the cosines into
        ``_alignment``), by ``step_kernel.staleness_kernel`` when compiled."""
        if self.model.compiled:
            return staleness_kernel(tension, self._tension, self._tension_scale, self._axes,
                                    rotation, self._alignment)
        np.einsum("ij,ij->i", self._axes, rotation[:, :, 0], out=self._alignment)
        return (float(np.max(np.abs(tension - self._tension) / self._tension_scale)),
                float(np.min(self._alignment)))

    def _numpy_step(self, state: ChainState, h: float, t: float, forces: ChainForces,
                    start: tuple[EndMotion | None, EndMotion | None],
                    end: tuple[EndMotion | None, EndMotion | None]) -> ChainState:
        """The theta step (module docstring) in numpy, the reference of ``_compiled_step``."""
        model = self.model
        th = self.theta
        u = np.concatenate((state.velocity, state.angular_velocity), axis=1)
        rhs = h * forces.generalized + (h * h * th) * self._stiffness.matvec(u)
        for joint, m0, m1, k in ((model.top, start[0], end[0], 0),
                                 (model.bottom, start[1], end[1], model.n_bodies - 1)):
            if joint is not None and m0 is not None and m1 is not None:
                rhs[k] += (h * th) * model.end_forcing(
                    state, k, joint, m1.position - m0.position, m1.velocity - m0.velocity)
        du = self.solver.solve(rhs)
        new = state.advanced(h * (u + th * du))
        u1 = u + du
        new.velocity = u1[:, :3]
        new.angular_velocity = u1[:, 3:]
        self._forces = model.forces(new, t + h, *end)
        return new

    def _compiled_step(self, state: ChainState, h: float, t: float, forces: ChainForces,
                       start: tuple[EndMotion | None, EndMotion | None],
                       end: tuple[EndMotion | None, EndMotion | None]) -> ChainState:
        """The theta step by ``step_kernel.theta_step_kernel`` and the new state's loads by
        ``ChainModel.compiled_forces``: two kernel calls, no numpy arithmetic around them."""
        model = self.model
        stiff = self._stiffness
        start_kind, start_motion = model.end_motions(*start)
        end_kind, end_motion = model.end_motions(*end)
        # one memory layout for the kernel (a state set from outside may hold column slices)
        arrays = [np.ascontiguousarray(a) for a in (
            state.position, state.rotation, state.velocity, state.angular_velocity)]
        new = ChainState(*(np.empty_like(a) for a in arrays))
        theta_step_kernel(*arrays, forces.generalized, *self.solver.factors, stiff.diag,
                          stiff.upper, stiff.lower, *model.end_tables[1:3], start_kind,
                          start_motion, end_kind, end_motion, h, self.theta, new.position,
                          new.rotation, new.velocity, new.angular_velocity)
        self._forces = model.compiled_forces(new, t + h, end_kind, end_motion)
        return new
