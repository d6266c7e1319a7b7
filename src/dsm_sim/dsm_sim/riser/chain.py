"""A chain of rigid bodies (6 DOF each) joined by eq.-(8) connectors, with end joints.

Generalised coordinates per body: centre position r (world) and orientation R (body x axis
along the chain, pointing from the vessel end to the vehicle end); velocities: v (world) and
the angular velocity W in the body frame. Perturbations of R are body-frame rotation vectors,
R -> R exp([dtheta]_x), and generalised torques are body-frame torques, so every body has
the 6 DOF (dx, dy, dz, dtheta_x, dtheta_y, dtheta_z) and the Jacobians are block-tridiagonal
(6 x 6 blocks). Body-frame rotations keep the rotational blocks of the Jacobian nearly
invariant when the riser turns as a whole: a reused (stale) Jacobian then does not mix
the stiff bending of an element into its light, nearly free spin about its own axis.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from dsm_sim import kernels
from dsm_sim.riser.chain_kernel import BALL, CLAMP, NO_JOINT, chain_forces_kernel
from dsm_sim.riser.connector import ConnectorTable, ConnectorWrench, connector_wrench
from dsm_sim.riser.connector_kernel import connector_jacobian_kernel, connector_tangent_kernel
from dsm_sim.riser.jacobian_kernel import (
    connector_assembly_kernel,
    iteration_matrix_kernel,
    load_stiffness_kernel,
)
from dsm_sim.riser.loads import CurrentProfile, SeabedContact, SeaState, morison_drag
from dsm_sim.riser.rotation import cross, exp_so3, log_so3, matvec, skew, tmatvec
from dsm_sim.riser.step_kernel import joint_gaps_kernel
from dsm_sim.validation import ParameterError

_FD_STEP = 1e-6


@dataclass(frozen=True)
class BodyTable:
    """Per-body properties (arrays of length n, principal values in the body frame, x axial).

    wet_weight: weight minus buoyancy (N, > 0 sinks); drag_normal / drag_axial: (1/2) rho C_d A
    of eq. (9) (N s^2/m^2); axial_load: a constant force along -x (N, eq. (10) friction; its
    reaction, if any, is the ChainModel's ``friction_reaction``).
    """

    mass: np.ndarray
    inertia: np.ndarray
    added_mass: np.ndarray
    added_inertia: np.ndarray
    wet_weight: np.ndarray
    drag_normal: np.ndarray
    drag_axial: np.ndarray
    axial_load: np.ndarray

    def __post_init__(self) -> None:
        n = self.mass.shape[0]
        for name in ("mass", "wet_weight", "drag_normal", "drag_axial", "axial_load"):
            if getattr(self, name).shape != (n,):
                raise ParameterError(f"body table '{name}' must have shape ({n},)")
        for name in ("inertia", "added_mass", "added_inertia"):
            if getattr(self, name).shape != (n, 3):
                raise ParameterError(f"body table '{name}' must have shape ({n}, 3)")
        if np.any(self.mass <= 0) or np.any(self.inertia <= 0):
            raise ParameterError("body table 'mass' and 'inertia' must be > 0")

    @property
    def count(self) -> int:
        return self.mass.shape[0]

    @classmethod
    def concatenate(cls, tables: list[BodyTable]) -> BodyTable:
        """The bodies of ``tables`` in order, as one table."""
        return cls(**{
            f.name: np.concatenate([getattr(t, f.name) for t in tables])
            for f in dataclasses.fields(cls)
        })


@dataclass(frozen=True)
class EndJoint:
    """Joint of an end body to a moving ground point (ball joint; a clamp if rotational
    stiffness is given). Translational spring / damper isotropic; rotational springs in the
    ``reference`` frame, against a non-rotating ground."""

    anchor: np.ndarray
    stiffness: float
    damping: float
    rotational_stiffness: np.ndarray | None = None
    rotational_damping: np.ndarray | None = None
    reference: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.anchor.shape != (3,):
            raise ParameterError("end joint 'anchor' must have shape (3,)")
        if self.stiffness <= 0 or self.damping < 0:
            raise ParameterError("end joint 'stiffness' must be > 0 and 'damping' >= 0")
        if self.rotational_stiffness is not None and (
            self.reference is None or self.rotational_damping is None
        ):
            raise ParameterError("end joint 'reference' and 'rotational_damping' are required")


@dataclass
class EndMotion:
    """Position and velocity (world, m and m/s) of the ground point an end joint follows."""

    position: np.ndarray
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass
class ChainState:
    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray

    def copy(self) -> ChainState:
        return ChainState(self.position.copy(), self.rotation.copy(), self.velocity.copy(),
                          self.angular_velocity.copy())

    def advanced(self, dq: np.ndarray) -> ChainState:
        """The state moved by dq (n, 6): translation + body-frame rotation vector (the
        reference of ``step_kernel.advance_kernel``)."""
        return ChainState(self.position + dq[:, :3],
                          np.matmul(self.rotation, exp_so3(dq[:, 3:])),
                          self.velocity.copy(), self.angular_velocity.copy())


@dataclass
class ChainForces:
    """Generalised forces (n, 6): [force (world), torque (body frame)], and their parts."""

    generalized: np.ndarray
    tension: np.ndarray
    top_force: np.ndarray
    bottom_force: np.ndarray
    connector_local_force: np.ndarray
    connector_local_moment: np.ndarray


@dataclass
class BlockMatrix:
    """A symmetric-pattern block-tridiagonal matrix: diag (n,6,6), upper (n-1,6,6) with rows of
    body k and columns of body k+1, lower (n-1,6,6) with rows of body k+1, columns of body k."""

    diag: np.ndarray
    upper: np.ndarray
    lower: np.ndarray

    def matvec(self, x: np.ndarray) -> np.ndarray:
        """A x for x (n, 6) (the reference of ``step_kernel.block_matvec_kernel``)."""
        y = np.einsum("nij,nj->ni", self.diag, x)
        y[:-1] += np.einsum("nij,nj->ni", self.upper, x[1:])
        y[1:] += np.einsum("nij,nj->ni", self.lower, x[:-1])
        return y


@dataclass
class ConnectorAssembly:
    """The connectors' part of the compiled iteration matrix, kept between refreshes
    (``jacobian_kernel.connector_assembly_kernel``): the sums of their K and D blocks in the
    diagonal blocks (2, n, 6, 6) and the upper and lower blocks of K and of M - a D - b K
    (2, n - 1, 6, 6 each), for the a, b they were assembled with."""

    diag: np.ndarray
    stiffness_off: np.ndarray
    matrix_off: np.ndarray

    @classmethod
    def empty(cls, n_bodies: int) -> ConnectorAssembly:
        n = n_bodies
        return cls(np.zeros((2, n, 6, 6)), np.empty((2, n - 1, 6, 6)),
                   np.empty((2, n - 1, 6, 6)))


class ChainModel:
    """Loads and Jacobians of a DEM body chain in a sea state."""

    def __init__(
        self,
        bodies: BodyTable,
        connectors: ConnectorTable,
        sea: SeaState,
        top: EndJoint | None = None,
        bottom: EndJoint | None = None,
        seabed: SeabedContact | None = None,
        *,
        friction_reaction: int | None = None,
        compiled: bool | None = None,
    ) -> None:
        """``friction_reaction``: the body (the lift pump) that takes, along its own axis,
        the reaction of the axial (eq.-10 slurry friction) loads of all bodies: their sum's
        component along that axis, so that they have no net force along it; None: no
        reaction. ``compiled``: the compiled kernels or (False) the
        numpy reference; None: as ``dsm_sim.kernels`` selects."""
        if connectors.count != bodies.count - 1:
            raise ParameterError(
                f"chain needs {bodies.count - 1} connectors for {bodies.count} bodies, "
                f"got {connectors.count}"
            )
        self.bodies = bodies
        self.connectors = connectors
        self.sea = sea
        self.top = top
        self.bottom = bottom
        self.seabed = seabed
        self.friction_reaction = friction_reaction
        self.compiled = kernels.compiled() if compiled is None else compiled
        self._inertia_total = bodies.inertia + bodies.added_inertia
        self._has_waves = sea.wave is not None and bool(np.any(sea.wave.amplitude > 0.0))
        self._fd_rot = {
            (axis, sign): exp_so3(sign * _FD_STEP * np.eye(3)[axis])
            for axis in range(3) for sign in (1.0, -1.0)
        }
        self.end_tables = _end_tables(top, bottom)  # as the kernels take the end joints
        self._end_clamp = _clamp_matrices(*self.end_tables[3:])
        self._current = _current_tables(sea.current)
        self._no_acceleration = np.zeros((bodies.count, 3))
        self._seabed_tables = (np.zeros(bodies.count),) * 3
        self._fd_rotations = np.array([[self._fd_rot[(axis, sign)] for axis in range(3)]
                                       for sign in (1.0, -1.0)])
        self._table24 = self._tiled_table(24)
        self._table12 = self._tiled_table(12)

    @property
    def n_bodies(self) -> int:
        return self.bodies.count

    # -- loads --------------------------------------------------------------------------------
    def forces(
        self,
        state: ChainState,
        t: float,
        top_motion: EndMotion | None = None,
        bottom_motion: EndMotion | None = None,
        *,
        waves: bool = True,
    ) -> ChainForces:
        """Generalised forces of connectors, end joints and fluid / gravity loads
        (``waves=False``: current only, for the static shape)."""
        if self.compiled:
            return self.compiled_forces(state, t, *self.end_motions(top_motion, bottom_motion),
                                        waves=waves)
        b = self.bodies
        r, rot, v = state.position, state.rotation, state.velocity
        w = matvec(rot, state.angular_velocity)
        gen = np.zeros((b.count, 6))
        cw = connector_wrench(self.connectors, r[:-1], rot[:-1], v[:-1], w[:-1],
                              r[1:], rot[1:], v[1:], w[1:])
        gen[:-1, :3] += cw.force_prev
        gen[:-1, 3:] += cw.torque_prev
        gen[1:, :3] += cw.force_next
        gen[1:, 3:] += cw.torque_next

        axis = rot[:, :, 0]
        if waves:
            water_v, water_a = self.sea.kinematics(r, t)
        else:
            water_v, water_a = self.sea.current.velocity(r[:, 2]), None
        gen[:, :3] += morison_drag(water_v - v, axis, b.drag_normal, b.drag_axial)
        gen[:, 2] -= b.wet_weight
        if self.seabed is not None:
            gen[:, 2] += self.seabed.force(r[:, 2], v[:, 2])[0]
        friction = b.axial_load[:, None] * axis
        gen[:, :3] -= friction
        if self.friction_reaction is not None:
            pump_axis = axis[self.friction_reaction]
            gen[self.friction_reaction, :3] += (friction.sum(axis=0) @ pump_axis) * pump_axis
        if water_a is not None and self._has_waves:
            gen[:, :3] += matvec(rot, b.added_mass * tmatvec(rot, water_a))
        top_force = np.zeros(3)
        bottom_force = np.zeros(3)
        if self.top is not None and top_motion is not None:
            top_force = self._end_wrench(self.top, state, w, 0, top_motion, gen)
        if self.bottom is not None and bottom_motion is not None:
            bottom_force = self._end_wrench(self.bottom, state, w, -1, bottom_motion, gen)
        gen[:, 3:] = tmatvec(rot, gen[:, 3:])
        big_w = state.angular_velocity
        gen[:, 3:] -= cross(big_w, self._inertia_total * big_w)
        return ChainForces(gen, cw.local_force[:, 0], top_force, bottom_force,
                           cw.local_force, cw.local_moment)

    def end_motions(self, top_motion: EndMotion | None, bottom_motion: EndMotion | None
                    ) -> tuple[np.ndarray, np.ndarray]:
        """The end joints' kinds (NO_JOINT also where the motion is None) and their ground
        points' motions (2, 2, 3: position, velocity), as the kernels take them."""
        kind = self.end_tables[0].copy()
        motion = np.zeros((2, 2, 3))
        for j, m in enumerate((top_motion, bottom_motion)):
            if m is None:
                kind[j] = NO_JOINT
            else:
                motion[j, 0], motion[j, 1] = m.position, m.velocity
        return kind, motion

    def compiled_forces(self, state: ChainState, t: float, end_kind: np.ndarray,
                        end_motion: np.ndarray, *, waves: bool = True) -> ChainForces:
        """``forces`` by ``chain_kernel.chain_forces_kernel``, the end motions as
        ``end_motions`` gives them (without waves the kernel evaluates the current)."""
        b, n = self.bodies, self.n_bodies
        # one memory layout for the kernel (the statics' velocities are column slices)
        r, rot, v, big_w = (np.ascontiguousarray(a) for a in (
            state.position, state.rotation, state.velocity, state.angular_velocity))
        waves = waves and self._has_waves
        if waves:
            water_v, water_a = self.sea.kinematics(r, t)
        else:
            water_v = water_a = self._no_acceleration  # not read
        _, anchor, spring, rotational, reference = self.end_tables
        sb = self.seabed
        c = self.connectors
        gen = np.empty((n, 6))
        local = np.empty((2, n - 1, 3))
        end_force = np.empty((2, 3))
        chain_forces_kernel(
            r, rot, v, big_w, c.stiffness, c.damping,
            c.anchor_prev, c.anchor_next, water_v, water_a, waves, *self._current,
            b.drag_normal, b.drag_axial, b.wet_weight, b.axial_load, b.added_mass,
            self._inertia_total, sb is not None, sb.level if sb is not None else 0.0,
            *(self._seabed_tables if sb is None else (sb.stiffness, sb.damping, sb.clearance)),
            -1 if self.friction_reaction is None else self.friction_reaction,
            end_kind, anchor, spring, rotational, reference, end_motion, gen, local, end_force)
        return ChainForces(gen, local[0, :, 0], end_force[0], end_force[1], local[0], local[1])

    @staticmethod
    def _end_wrench(joint: EndJoint, state: ChainState, w: np.ndarray, k: int,
                    motion: EndMotion, gen: np.ndarray) -> np.ndarray:
        """Adds the end joint's wrench (world torque) on body k to gen; returns the force on
        the ground. ``w``: world-frame angular velocities."""
        rot = state.rotation[k]
        arm = rot @ joint.anchor
        p = state.position[k] + arm
        vp = state.velocity[k] + _cross3(w[k], arm)
        f = -joint.stiffness * (p - motion.position) - joint.damping * (vp - motion.velocity)
        gen[k, :3] += f
        gen[k, 3:] += _cross3(arm, f)
        if joint.rotational_stiffness is not None:
            ref = joint.reference
            phi = log_so3(rot @ ref.T)
            local = joint.rotational_stiffness * (ref.T @ phi) + joint.rotational_damping * (
                ref.T @ w[k]
            )
            gen[k, 3:] -= ref @ local
        return -f

    # -- matrices -----------------------------------------------------------------------------
    def mass_matrix(self, state: ChainState) -> np.ndarray:
        """Per-body 6 x 6 mass blocks (with added mass of eq. (9)), (n, 6, 6): translation in
        the world frame, rotation in the body frame."""
        b = self.bodies
        rot = state.rotation
        rt = np.swapaxes(rot, -1, -2)
        m = np.zeros((b.count, 6, 6))
        m[:, :3, :3] = np.matmul(rot * b.added_mass[:, None, :], rt)
        idx = np.arange(3)
        m[:, idx, idx] += b.mass[:, None]
        m[:, idx + 3, idx + 3] = self._inertia_total
        return m

    def jacobians(
        self,
        state: ChainState,
        top_motion: EndMotion | None = None,
        bottom_motion: EndMotion | None = None,
        connector_blocks: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[BlockMatrix, BlockMatrix]:
        """Stiffness K = dF/dq and damping D = dF/du of connectors and end joints.

        Connector springs by central differences (vectorised over connectors), dampers
        exactly from unit velocities (the damper wrench is linear in the velocities), the
        Morison drag's velocity derivative and the turning of the axial (slurry) load per
        body, and the seabed contact. The remaining load derivatives (of drag and added mass on
        orientation and depth) are left to the explicit part of the scheme.
        ``connector_blocks``: the connectors' (stiffness, damping) blocks to use, as from
        ``connector_jacobians`` (all of them computed here when None).
        """
        n = self.n_bodies
        kd, ku, kl = np.zeros((n, 6, 6)), np.zeros((n - 1, 6, 6)), np.zeros((n - 1, 6, 6))
        dd, du, dl = np.zeros((n, 6, 6)), np.zeros((n - 1, 6, 6)), np.zeros((n - 1, 6, 6))
        r = state.position
        jk, jd = connector_blocks or self.connector_jacobians(state)
        for jac, diag, up, low in ((jk, kd, ku, kl), (jd, dd, du, dl)):
            diag[:-1] += jac[:, :6, :6]
            diag[1:] += jac[:, 6:, 6:]
            up[:] = jac[:, :6, 6:]
            low[:] = jac[:, 6:, :6]
        dd[:, :3, :3] += self._drag_damping(state)
        if self.seabed is not None:
            touching = self.seabed.penetration(r[:, 2]) > 0.0
            kd[:, 2, 2] -= self.seabed.stiffness * touching
            dd[:, 2, 2] -= self.seabed.damping * touching
        # the axial (slurry) load -a R e_x turns with the body: dF/dtheta = a R [e_x]_x (its
        # reaction's change, on the pump from every body, is left to the explicit part)
        kd[:, :3, 3:] += self.bodies.axial_load[:, None, None] * np.matmul(
            state.rotation, skew(np.array([1.0, 0.0, 0.0])))
        # torques are body-frame: turning the body turns the frame they are expressed in
        torque = self.forces(state, 0.0, top_motion, bottom_motion, waves=False).generalized[:, 3:]
        big_w = state.angular_velocity
        kd[:, 3:, 3:] += skew(torque + cross(big_w, self._inertia_total * big_w))
        for joint, motion, k in ((self.top, top_motion, 0), (self.bottom, bottom_motion, n - 1)):
            if joint is not None and motion is not None:
                ks, ds = self._end_jacobian(joint, state, k, motion)
                kd[k] += _to_body(ks, state.rotation[k], state.rotation[k])
                dd[k] += _to_body(ds, state.rotation[k], state.rotation[k])
        return BlockMatrix(kd, ku, kl), BlockMatrix(dd, du, dl)

    def compiled_iteration_matrix(
        self,
        state: ChainState,
        top_motion: EndMotion | None,
        bottom_motion: EndMotion | None,
        connector_blocks: tuple[np.ndarray, np.ndarray],
        generalized: np.ndarray,
        a: float,
        b: float,
        assembly: ConnectorAssembly | None = None,
        changed: np.ndarray | None = None,
    ) -> tuple[BlockMatrix, BlockMatrix]:
        """The iteration matrix M - a D - b K of ``mass_matrix`` and ``jacobians`` and the
        stiffness K, by ``jacobian_kernel.connector_assembly_kernel`` and
        ``iteration_matrix_kernel``: ``connector_blocks`` as from ``connector_jacobians``,
        ``generalized`` the loads at the state (``forces``; ``jacobians`` takes their
        torques, which the waves do not change). ``assembly``: the connectors' part to
        update and keep (the matrices' upper and lower blocks are its arrays), assembled
        with the same a, b but for the connectors ``changed`` (all if None); None: a new one."""
        n = self.n_bodies
        r, rot, v, big_w = (np.ascontiguousarray(x) for x in (
            state.position, state.rotation, state.velocity, state.angular_velocity))
        end_kind, end_motion = self.end_motions(top_motion, bottom_motion)
        _, anchor, spring, _, _ = self.end_tables
        bodies, sb = self.bodies, self.seabed
        if assembly is None:
            assembly = ConnectorAssembly.empty(n)
        connector_assembly_kernel(
            *connector_blocks, np.arange(n - 1) if changed is None else changed, a, b,
            assembly.diag, assembly.stiffness_off, assembly.matrix_off)
        stiff_diag, mat_diag = np.empty((n, 6, 6)), np.empty((n, 6, 6))
        iteration_matrix_kernel(
            assembly.diag, r, rot, v, big_w, generalized, *self._current, bodies.mass,
            bodies.added_mass, self._inertia_total, bodies.drag_normal, bodies.drag_axial,
            bodies.axial_load, sb is not None, sb.level if sb is not None else 0.0,
            *(self._seabed_tables if sb is None else (sb.stiffness, sb.damping, sb.clearance)),
            end_kind, anchor, spring, self._end_clamp, end_motion, a, b, stiff_diag, mat_diag)
        return (BlockMatrix(mat_diag, *assembly.matrix_off),
                BlockMatrix(stiff_diag, *assembly.stiffness_off))

    def load_stiffness(self, state: ChainState) -> np.ndarray:
        """The derivatives of the loads in the current (no waves) that ``jacobians`` leaves
        to the explicit part, as diagonal 6 x 6 blocks (n, 6, 6) to add to its stiffness: of
        the drag c_n |u_n| u_n + c_t |u_t| u_t (u = v_c(z) - v) by the turn of the body's
        axis t = R e_x (dt = -R e_z dtheta_y + R e_y dtheta_z; dF/dt = -A_n (t u^T + u_t I)
        + c_t (2 |u_t| t u^T + |u_t| u_t I), A_n = c_n (|u_n| I + u_n u_n^T / |u_n|)) and by
        its depth through the current's profile (dF/du dv_c/dz), and of the friction
        reaction (S . t_p) t_p, S = sum_b a_b t_b, by the pump's own turn ((t_p S^T + S . t_p
        I) dt_p; its dependence on the other bodies' turns, outside the band, left out).
        The static solution's Newton steps need them: the soft modes of the hose on the
        seabed are no stiffer than they are. ``jacobian_kernel.load_stiffness_kernel``
        when compiled."""
        b, n = self.bodies, self.n_bodies
        out = np.zeros((n, 6, 6))
        if self.compiled:
            load_stiffness_kernel(
                np.ascontiguousarray(state.position), np.ascontiguousarray(state.rotation),
                np.ascontiguousarray(state.velocity), *self._current, b.drag_normal,
                b.drag_axial, b.axial_load,
                -1 if self.friction_reaction is None else self.friction_reaction, out)
            return out
        current = self.sea.current
        rot = state.rotation
        t, e_y, e_z = rot[:, :, 0], rot[:, :, 1], rot[:, :, 2]
        z = state.position[:, 2]
        u = current.velocity(z) - state.velocity
        ut = np.einsum("ij,ij->i", u, t)
        un = u - ut[:, None] * t
        un_mag = np.sqrt(np.einsum("ij,ij->i", un, un))
        safe = np.where(un_mag > 1e-9, un_mag, 1.0)
        eye = np.eye(3)
        normal = b.drag_normal[:, None, None] * (
            un_mag[:, None, None] * eye + un[:, :, None] * un[:, None, :] / safe[:, None, None])
        tu = t[:, :, None] * u[:, None, :]
        turn = -np.matmul(normal, tu + ut[:, None, None] * eye) + b.drag_axial[:, None, None] * (
            2.0 * np.abs(ut)[:, None, None] * tu + (np.abs(ut) * ut)[:, None, None] * eye)
        s = (current.depth + z) / current.depth
        inside = (s > 0.0) & (s < 1.0) & (current.exponent != 0.0)
        shear = np.where(inside, current.amplitude * current.exponent
                         * np.where(inside, s, 1.0) ** (current.exponent - 1.0) / current.depth,
                         0.0)
        out[:, :3, 2] = matvec(-self._drag_damping(state), self._current[1]) * shear[:, None]
        out[:, :3, 4] = -matvec(turn, e_z)
        out[:, :3, 5] = matvec(turn, e_y)
        if self.friction_reaction is not None:
            p = self.friction_reaction
            total = (b.axial_load[:, None] * t).sum(axis=0)
            reaction = np.outer(t[p], total) + float(total @ t[p]) * eye
            out[p, :3, 4] -= reaction @ e_z[p]
            out[p, :3, 5] += reaction @ e_y[p]
        return out

    def _drag_damping(self, state: ChainState) -> np.ndarray:
        """d(drag)/dv (n, 3, 3) of c_n |u_n| u_n + c_t |u_t| u_t with u = v_water - v."""
        b = self.bodies
        t = state.rotation[:, :, 0]
        u = self.sea.current.velocity(state.position[:, 2]) - state.velocity
        ut = np.einsum("ij,ij->i", u, t)
        un = u - ut[:, None] * t
        un_mag = np.sqrt(np.einsum("ij,ij->i", un, un))
        normal_proj = np.eye(3) - t[:, :, None] * t[:, None, :]
        safe = np.where(un_mag > 1e-9, un_mag, 1.0)
        d_un = un_mag[:, None, None] * normal_proj + (
            un[:, :, None] * un[:, None, :] / safe[:, None, None])
        d_ut = (2.0 * np.abs(ut))[:, None, None] * t[:, :, None] * t[:, None, :]
        return -(b.drag_normal[:, None, None] * d_un + b.drag_axial[:, None, None] * d_ut)

    def connector_jacobians(self, state: ChainState, subset: np.ndarray | None = None, *,
                            closed_form: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Stiffness (central differences) and damping (exact) 12 x 12 blocks of all
        connectors, or of the connector indices ``subset``; rows and columns are the DOF of
        the connector's two bodies, torques and rotations in their body frames.
        ``closed_form``: compiled, the stiffness from its derivatives in closed form
        (``connector_kernel.connector_tangent_kernel``, a fifth of the differences' cost,
        the same blocks to their truncation error); the numpy reference takes the
        differences."""
        if self.compiled:
            index = np.arange(self.connectors.count) if subset is None else np.asarray(
                subset, dtype=np.int64)
            blocks = (np.empty((index.shape[0], 12, 12)), np.empty((index.shape[0], 12, 12)))
            self._compiled_connector_blocks(state, index, blocks, closed_form, in_place=False)
            return blocks
        if subset is None:
            first, second = slice(0, -1), slice(1, None)
            table24, table12 = self._table24, self._table12
        else:
            first, second = subset, subset + 1
            table24, table12 = self._tiled_table(24, subset), self._tiled_table(12, subset)
        r, rot = state.position, state.rotation
        ends = (r[first], rot[first], r[second], rot[second])
        return (self._connector_stiffness_fd(*ends, table24),
                self._connector_damping(*ends, table12))

    def update_connector_jacobians(self, state: ChainState, blocks: tuple[np.ndarray, np.ndarray],
                                   subset: np.ndarray, *, closed_form: bool = False) -> None:
        """Replace the blocks of the connectors ``subset`` in ``blocks`` (all connectors', as
        ``connector_jacobians`` gives them) by those at ``state``; compiled, written by the
        kernel in place."""
        if self.compiled:
            self._compiled_connector_blocks(state, subset, blocks, closed_form, in_place=True)
            return
        stiff, damp = self.connector_jacobians(state, subset, closed_form=closed_form)
        blocks[0][subset] = stiff
        blocks[1][subset] = damp

    def _compiled_connector_blocks(self, state: ChainState, index: np.ndarray,
                                   blocks: tuple[np.ndarray, np.ndarray], closed_form: bool,
                                   in_place: bool) -> None:
        """``connector_jacobians``' kernel call: the blocks of the connectors ``index`` into
        ``blocks``, one per connector or (``in_place``) at their own rows."""
        c = self.connectors
        r, rot = np.ascontiguousarray(state.position), np.ascontiguousarray(state.rotation)
        if closed_form:
            connector_tangent_kernel(c.stiffness, c.damping, c.anchor_prev, c.anchor_next,
                                     r, rot, index, *blocks, in_place)
        else:
            connector_jacobian_kernel(c.stiffness, c.damping, c.anchor_prev, c.anchor_next,
                                      r, rot, index, self._fd_rotations, _FD_STEP, *blocks,
                                      in_place)

    def _tiled_table(self, copies: int, subset: np.ndarray | None = None) -> ConnectorTable:
        """The connector table (or its rows ``subset``) repeated ``copies`` times."""
        c = self.connectors
        rows = slice(None) if subset is None else subset
        return ConnectorTable(*(np.tile(a[rows], (copies, 1)) for a in (
            c.stiffness, c.damping, c.anchor_prev, c.anchor_next)))

    @staticmethod
    def _stacked(cw: ConnectorWrench, copies: int, rot_i: np.ndarray,
                 rot_j: np.ndarray) -> np.ndarray:
        """(copies * nc, 12) wrench rows -> (nc, 12, copies) Jacobian columns, torques in the
        body frames."""
        nc = rot_i.shape[0]
        ri = np.tile(rot_i, (copies, 1, 1))
        rj = np.tile(rot_j, (copies, 1, 1))
        out = np.concatenate((cw.force_prev, tmatvec(ri, cw.torque_prev), cw.force_next,
                              tmatvec(rj, cw.torque_next)), axis=1)
        return out.reshape(copies, nc, 12).transpose(1, 2, 0)

    def _connector_stiffness_fd(self, r_i: np.ndarray, rot_i: np.ndarray, r_j: np.ndarray,
                                rot_j: np.ndarray, table: ConnectorTable) -> np.ndarray:
        """Central differences of the spring wrench, all 24 perturbations in one call."""
        nc = r_i.shape[0]
        ri = np.tile(r_i, (24, 1, 1))
        rj = np.tile(r_j, (24, 1, 1))
        qi = np.tile(rot_i, (24, 1, 1, 1))
        qj = np.tile(rot_j, (24, 1, 1, 1))
        for sgn_index, sign in enumerate((1.0, -1.0)):
            for col in range(12):
                block = 12 * sgn_index + col
                side, dof = divmod(col, 6)
                if dof < 3:
                    (ri if side == 0 else rj)[block, :, dof] += sign * _FD_STEP
                else:
                    q = qi if side == 0 else qj
                    q[block] = np.matmul(q[block], self._fd_rot[(dof - 3, sign)])
        zero = np.zeros((24 * nc, 3))
        cw = connector_wrench(table, ri.reshape(-1, 3), qi.reshape(-1, 3, 3), zero, zero,
                              rj.reshape(-1, 3), qj.reshape(-1, 3, 3), zero, zero, dampers=False)
        cols = self._stacked(cw, 24, rot_i, rot_j)
        return (cols[:, :, :12] - cols[:, :, 12:]) / (2.0 * _FD_STEP)

    def _connector_damping(self, r_i: np.ndarray, rot_i: np.ndarray, r_j: np.ndarray,
                           rot_j: np.ndarray, table: ConnectorTable) -> np.ndarray:
        """The damper wrench for the 12 unit velocities, in one call (it is linear in them);
        angular velocities are body-frame unit vectors."""
        nc = r_i.shape[0]
        vel = np.zeros((4, 12, nc, 3))
        for col in range(12):
            vel[col // 3, col, :, col % 3] = 1.0
        vel[1] = np.einsum("nij,knj->kni", rot_i, vel[1])
        vel[3] = np.einsum("nij,knj->kni", rot_j, vel[3])
        vel = vel.reshape(4, 12 * nc, 3)
        cw = connector_wrench(table, np.tile(r_i, (12, 1)), np.tile(rot_i, (12, 1, 1)),
                              vel[0], vel[1], np.tile(r_j, (12, 1)), np.tile(rot_j, (12, 1, 1)),
                              vel[2], vel[3], springs=False)
        return self._stacked(cw, 12, rot_i, rot_j)

    @staticmethod
    def _end_jacobian(joint: EndJoint, state: ChainState, k: int,
                      motion: EndMotion) -> tuple[np.ndarray, np.ndarray]:
        """World-frame stiffness and damping (6 x 6) of an end joint on body k."""
        rot = state.rotation[k]
        arm = rot @ joint.anchor
        sa = skew(arm)
        # The spring force's moment arm turns with the body: the [f]_x [arm]_x term.
        f = -joint.stiffness * (state.position[k] + arm - motion.position)
        stiff = np.zeros((6, 6))
        damp = np.zeros((6, 6))
        ks, cs = joint.stiffness, joint.damping
        eye = np.eye(3)
        stiff[:3, :3] = -ks * eye
        stiff[:3, 3:] = ks * sa
        stiff[3:, :3] = -ks * sa
        stiff[3:, 3:] = ks * sa @ sa + skew(f) @ sa
        damp[:3, :3] = -cs * eye
        damp[:3, 3:] = cs * sa
        damp[3:, :3] = -cs * sa
        damp[3:, 3:] = cs * sa @ sa
        if joint.rotational_stiffness is not None:
            ref = joint.reference
            stiff[3:, 3:] -= ref @ np.diag(joint.rotational_stiffness) @ ref.T
            damp[3:, 3:] -= ref @ np.diag(joint.rotational_damping) @ ref.T
        return stiff, damp

    def end_forcing(self, state: ChainState, k: int, joint: EndJoint, dp: np.ndarray,
                    dv: np.ndarray) -> np.ndarray:
        """Change (6,) of body k's wrench when its ground point moves by dp, dv."""
        f = joint.stiffness * dp + joint.damping * dv
        return np.concatenate((f, _cross3(joint.anchor, state.rotation[k].T @ f)))

    def joint_gaps(self, state: ChainState) -> np.ndarray:
        """How far each connector's anchor points on its two bodies have come apart (m)."""
        c = self.connectors
        if self.compiled:
            gaps = np.empty(self.n_bodies - 1)
            joint_gaps_kernel(state.position, state.rotation, c.anchor_prev, c.anchor_next, gaps)
            return gaps
        d = (state.position[1:] + np.einsum("nij,nj->ni", state.rotation[1:], c.anchor_next)
             - state.position[:-1] - np.einsum("nij,nj->ni", state.rotation[:-1], c.anchor_prev))
        return np.sqrt(np.einsum("ij,ij->i", d, d))

    # -- energy (for checks) ------------------------------------------------------------------
    def kinetic_energy(self, state: ChainState) -> float:
        m = self.mass_matrix(state)
        u = np.concatenate((state.velocity, state.angular_velocity), axis=1)
        return 0.5 * float(np.einsum("ni,nij,nj->", u, m, u))

    def potential_energy(self, state: ChainState, top_motion: EndMotion | None = None,
                         bottom_motion: EndMotion | None = None) -> float:
        """Spring energy of connectors, end joints and seabed plus the wet-weight potential."""
        c = self.connectors
        r, rot = state.position, state.rotation
        pa = matvec(rot[:-1], c.anchor_prev)
        pb = matvec(rot[1:], c.anchor_next)
        dl = tmatvec(rot[:-1], (r[1:] + pb) - (r[:-1] + pa))
        phi = log_so3(np.matmul(np.swapaxes(rot[:-1], -1, -2), rot[1:]))
        energy = 0.5 * float(np.sum(c.stiffness[:, :3] * dl**2)
                             + np.sum(c.stiffness[:, 3:] * phi**2))
        energy += float(np.sum(self.bodies.wet_weight * r[:, 2]))
        if self.seabed is not None:
            energy += self.seabed.energy(r[:, 2])
        for joint, motion, k in ((self.top, top_motion, 0), (self.bottom, bottom_motion, -1)):
            if joint is None or motion is None:
                continue
            gap = r[k] + rot[k] @ joint.anchor - motion.position
            energy += 0.5 * joint.stiffness * float(gap @ gap)
            if joint.rotational_stiffness is not None:
                phi_k = joint.reference.T @ log_so3(rot[k] @ joint.reference.T)
                energy += 0.5 * float(np.sum(joint.rotational_stiffness * phi_k**2))
        return energy


def connectors_at(turned: np.ndarray) -> np.ndarray:
    """The connectors, in order, at the bodies of the mask ``turned`` (connector k joins
    bodies k and k + 1; compiled, ``step_kernel.turned_connectors_kernel``)."""
    return np.flatnonzero(turned[:-1] | turned[1:])


def _to_body(block: np.ndarray, rot_row: np.ndarray, rot_col: np.ndarray) -> np.ndarray:
    """A world-frame 6 x 6 Jacobian block with torque rows and rotation columns in the body
    frames (rows of the body with orientation rot_row, columns of rot_col)."""
    out = block.copy()
    out[3:, :] = rot_row.T @ out[3:, :]
    out[:, 3:] = out[:, 3:] @ rot_col
    return out


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for two 3-vectors (cheaper than the stacked version for single vectors)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _current_tables(current: CurrentProfile) -> tuple[np.ndarray, np.ndarray]:
    """The current as ``chain_kernel.current_velocity`` takes it: (base, amplitude, exponent,
    depth) and the horizontal unit vector of ``direction_deg``."""
    a = math.radians(current.direction_deg)
    return (np.array([current.base, current.amplitude, current.exponent, current.depth]),
            np.array([math.cos(a), math.sin(a), 0.0]))


def _clamp_matrices(rotational: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """The end joints' rotational springs and dampers as ``iteration_matrix_kernel`` takes
    them, (2, 2, 3, 3): reference diag(k) reference^T of the springs and of the dampers (zero
    for a ball joint), their world-frame stiffness and damping in ``_end_jacobian``."""
    return np.einsum("jab,jsb,jcb->jsac", reference, rotational, reference)


def _end_tables(top: EndJoint | None, bottom: EndJoint | None) -> tuple[np.ndarray, ...]:
    """The end joints as ``chain_forces_kernel`` takes them: kind, anchor, spring,
    rotational spring and reference frame of the top and the bottom joint."""
    kind = np.zeros(2, dtype=np.int64)
    anchor, spring = np.zeros((2, 3)), np.zeros((2, 2))
    rotational, reference = np.zeros((2, 2, 3)), np.tile(np.eye(3), (2, 1, 1))
    for j, joint in enumerate((top, bottom)):
        if joint is None:
            continue
        kind[j] = BALL if joint.rotational_stiffness is None else CLAMP
        anchor[j], spring[j] = joint.anchor, (joint.stiffness, joint.damping)
        if joint.rotational_stiffness is not None:
            rotational[j] = joint.rotational_stiffness, joint.rotational_damping
            reference[j] = joint.reference
    return kind, anchor, spring, rotational, reference
