"""Compiled assembly of the integrator's iteration matrix M - a D - b K from the connectors'
12 x 12 blocks (``connector_kernel.connector_jacobian_kernel``): the stiffness K and damping
D of ``ChainModel.jacobians`` (connectors, Morison drag, seabed contact, the turning axial
load and body-frame torques, end joints) and the mass blocks of ``ChainModel.mass_matrix``,
whose numpy code is the reference; the connectors' part kept between refreshes and updated
where their blocks are (``connector_assembly_kernel``). Written for a short first compile:
few statements (numba's compile time grows with them), loops over arrays rather than over
tuples, the helper without a CPython wrapper."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dsm_sim.riser.chain_kernel import NO_JOINT, current_velocity

_SLOW = 1e-9  # a normal relative speed below which its direction is not divided out


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _add_end_joint(rotation: np.ndarray, position: np.ndarray, anchor: np.ndarray,
                   spring: np.ndarray, clamp: np.ndarray, ground: np.ndarray,
                   stiff: np.ndarray, damp: np.ndarray) -> None:
    """Adds an end joint's stiffness and damping (``ChainModel._end_jacobian`` with
    ``_to_body``) to the 6 x 6 blocks ``stiff`` and ``damp`` of its body (``rotation``,
    ``position``; ``ground``: the ground point's position; ``clamp``: the world-frame
    matrices C of its rotational springs and dampers), in the body frame: with a the anchor
    and g = R^T f of the spring force f = -k (r + R a - ground),
    K = [[-k I, k R [a]x], [(k R [a]x)^T, k [a]x [a]x + [g]x [a]x - R^T C_k R]]
    ([u]x [a]x = a u^T - (u . a) I); D alike with the dampers and without the [g]x term."""
    aa, ga = 0.0, 0.0  # a . a, g . a = -k ((r - ground) . R a + a . a)
    for i in range(3):
        aa += anchor[i] * anchor[i]
        ga += (position[i] - ground[i]) * (rotation[i, 0] * anchor[0] + rotation[i, 1] * anchor[1]
                                           + rotation[i, 2] * anchor[2])
    ga = -spring[0] * (ga + aa)
    for which in range(2):
        block = stiff if which == 0 else damp
        s = spring[which]
        for i in range(3):
            block[i, i] -= s
            for j in range(3):
                j1, j2 = (j + 1) % 3, (j + 2) % 3
                r_sa = s * (rotation[i, j1] * anchor[j2] - rotation[i, j2] * anchor[j1])
                block[i, 3 + j] += r_sa
                block[3 + j, i] += r_sa
                rr = s * (anchor[i] * anchor[j] - (aa if i == j else 0.0))
                if which == 0:  # g_j = -k (R^T (r - ground) + a)_j
                    g_j = -spring[0] * ((position[0] - ground[0]) * rotation[0, j]
                                        + (position[1] - ground[1]) * rotation[1, j]
                                        + (position[2] - ground[2]) * rotation[2, j] + anchor[j])
                    rr += anchor[i] * g_j - (ga if i == j else 0.0)
                for m in range(3):
                    for n in range(3):
                        rr -= rotation[m, i] * clamp[which, m, n] * rotation[n, j]
                block[3 + i, 3 + j] += rr


@njit(cache=True, error_model="numpy")
def connector_assembly_kernel(
    connector_stiffness: np.ndarray, connector_damping: np.ndarray, connectors: np.ndarray,
    a: float, b: float, connector_diag: np.ndarray, stiffness_off: np.ndarray,
    matrix_off: np.ndarray,
) -> None:
    """The connectors' part of the iteration matrix from their blocks (n - 1, 12, 12),
    updated at the connectors ``connectors`` (connector m joins bodies m and m + 1): the
    upper and lower blocks of K and of M - a D - b K as ``BlockMatrix`` has them into
    ``*_off`` (2, n - 1, 6, 6), and the sums of the connectors' K and D blocks at bodies m
    and m + 1 into ``connector_diag`` (2, n, 6, 6), each the block of connector m - 1 then
    that of connector m added to zero."""
    n = connector_diag.shape[1]
    for index in range(connectors.shape[0]):
        m = connectors[index]
        for i in range(6):
            for j in range(6):
                for side in range(2):  # the upper block (rows of body m), the lower one
                    row, col = 6 * side + i, 6 - 6 * side + j
                    k = connector_stiffness[m, row, col]
                    stiffness_off[side, m, i, j] = k
                    matrix_off[side, m, i, j] = -a * connector_damping[m, row, col] - b * k
        for body in range(m, m + 2):
            for which in range(2):
                blocks = connector_stiffness if which == 0 else connector_damping
                for i in range(6):
                    for j in range(6):
                        acc = 0.0
                        if body > 0:
                            acc += blocks[body - 1, 6 + i, 6 + j]
                        if body < n - 1:
                            acc += blocks[body, i, j]
                        connector_diag[which, body, i, j] = acc


@njit(cache=True, error_model="numpy")
def iteration_matrix_kernel(
    connector_diag: np.ndarray, position: np.ndarray,
    rotation: np.ndarray, velocity: np.ndarray, body_rate: np.ndarray, generalized: np.ndarray,
    current: np.ndarray, current_direction: np.ndarray, mass: np.ndarray,
    added_mass: np.ndarray, inertia_total: np.ndarray, drag_normal: np.ndarray,
    drag_axial: np.ndarray, axial_load: np.ndarray, seabed: bool, seabed_level: float,
    seabed_stiffness: np.ndarray, seabed_damping: np.ndarray, seabed_clearance: np.ndarray,
    end_kind: np.ndarray, end_anchor: np.ndarray, end_spring: np.ndarray,
    end_clamp: np.ndarray, end_motion: np.ndarray, a: float, b: float,
    stiffness_diag: np.ndarray, matrix_diag: np.ndarray,
) -> None:
    """The diagonal blocks (n, 6, 6) of the stiffness K and of the iteration matrix
    M - a D - b K into ``stiffness_diag`` and ``matrix_diag`` (which holds D's on the way):
    the connectors' sums ``connector_diag`` (``connector_assembly_kernel``) and the bodies'
    own terms at the state. ``generalized``: the loads at the state
    (``chain_forces_kernel``), whose torques the body-frame rotations turn; the drag is
    taken in the current (``current_velocity``); ``end_clamp`` (2, 2, 3, 3): the end joints'
    rotational springs and dampers as world-frame matrices (zero for a ball joint); the
    other tables as ``chain_forces_kernel`` takes them."""
    n = position.shape[0]
    u = np.empty(3)  # the water's velocity relative to a body, then its normal part
    for k in range(n):
        stiff, damp, rot = stiffness_diag[k], matrix_diag[k], rotation[k]
        for i in range(6):  # the connectors' sums, body by body (while in cache)
            for j in range(6):
                stiff[i, j] = connector_diag[0, k, i, j]
                damp[i, j] = connector_diag[1, k, i, j]
        # Morison drag c_n |u_n| u_n + c_t |u_t| u_t, u = v_water - v, t = R e_x: d/dv
        u[0], u[1], u[2] = current_velocity(position[k, 2], current, current_direction)
        ut = 0.0
        for i in range(3):
            u[i] -= velocity[k, i]
            ut += u[i] * rot[i, 0]
        un_mag = 0.0
        for i in range(3):
            u[i] = u[i] - ut * rot[i, 0]
            un_mag += u[i] * u[i]
        un_mag = math.sqrt(un_mag)
        safe = un_mag if un_mag > _SLOW else 1.0
        for i in range(3):
            for j in range(3):
                damp[i, j] += -(drag_normal[k] * (
                    un_mag * ((1.0 if i == j else 0.0) - rot[i, 0] * rot[j, 0])
                    + u[i] * u[j] / safe) + drag_axial[k] * (2.0 * abs(ut) * rot[i, 0] * rot[j, 0]))
        if seabed and seabed_level - (position[k, 2] - seabed_clearance[k]) > 0.0:
            stiff[2, 2] -= seabed_stiffness[k]
            damp[2, 2] -= seabed_damping[k]
        for i in range(3):
            # the axial load -a R e_x turns with the body: a R [e_x]x
            stiff[i, 4] += axial_load[k] * rot[i, 2]
            stiff[i, 5] -= axial_load[k] * rot[i, 1]
            # body-frame torques turn with their frame: [torque + W x (I W)]x
            j, m = (i + 1) % 3, (i + 2) % 3
            w, it = body_rate[k], inertia_total[k]
            t = generalized[k, 3 + i] + (w[j] * (it[m] * w[m]) - w[m] * (it[j] * w[j]))
            stiff[3 + m, 3 + j] += t
            stiff[3 + j, 3 + m] -= t
        for j in range(2):
            if end_kind[j] != NO_JOINT and k == (0 if j == 0 else n - 1):
                _add_end_joint(rot, position[k], end_anchor[j], end_spring[j], end_clamp[j],
                               end_motion[j, 0], stiff, damp)
        # M - a D - b K, M of ``mass_matrix``: R diag(added mass) R^T + m I, the inertia
        for i in range(6):
            for j in range(6):
                mij = 0.0
                if i < 3 and j < 3:
                    for m in range(3):
                        mij += rot[i, m] * added_mass[k, m] * rot[j, m]
                if i == j:
                    mij += mass[k] if i < 3 else inertia_total[k, i - 3]
                damp[i, j] = mij - a * damp[i, j] - b * stiff[i, j]


@njit(cache=True, error_model="numpy")
def load_stiffness_kernel(
    position: np.ndarray, rotation: np.ndarray, velocity: np.ndarray, current: np.ndarray,
    current_direction: np.ndarray, drag_normal: np.ndarray, drag_axial: np.ndarray,
    axial_load: np.ndarray, friction_reaction: int, out: np.ndarray,
) -> None:
    """``ChainModel.load_stiffness`` into ``out`` (n, 6, 6; its other entries left as they
    are): the drag's derivatives by the body's turn (columns 4, 5) and depth (column 2) in
    the current (``current_velocity``), the friction reaction's by the pump's turn."""
    n = position.shape[0]
    u = np.empty(3)
    turn = np.empty((3, 3))  # dF / dt, then A of the reaction
    for k in range(n):
        rot = rotation[k]
        speed = current_velocity(position[k, 2], current, current_direction)
        ut = 0.0
        for i in range(3):
            u[i] = speed[i] - velocity[k, i]
            ut += u[i] * rot[i, 0]
        un_mag = 0.0
        for i in range(3):
            un_mag += (u[i] - ut * rot[i, 0]) ** 2
        un_mag = math.sqrt(un_mag)
        safe = un_mag if un_mag > _SLOW else 1.0
        amplitude, exponent, depth = current[1], current[2], current[3]
        s = (depth + position[k, 2]) / depth
        shear = amplitude * exponent * s ** (exponent - 1.0) / depth \
            if 0.0 < s < 1.0 and exponent != 0.0 else 0.0
        for i in range(3):
            un_i = u[i] - ut * rot[i, 0]
            for j in range(3):
                un_j = u[j] - ut * rot[j, 0]
                eye = 1.0 if i == j else 0.0
                normal = drag_normal[k] * (un_mag * eye + un_i * un_j / safe)  # A_n
                # dF/dt = -A_n (t u^T + u_t I) + c_t (2 |u_t| t u^T + |u_t| u_t I)
                acc = drag_axial[k] * (2.0 * abs(ut) * rot[i, 0] * u[j] + abs(ut) * ut * eye)
                for m in range(3):
                    a_im = drag_normal[k] * (un_mag * (1.0 if i == m else 0.0)
                                             + un_i * (u[m] - ut * rot[m, 0]) / safe)
                    acc -= a_im * (rot[m, 0] * u[j] + ut * (1.0 if m == j else 0.0))
                turn[i, j] = acc
                # dF/du = A_n (I - t t^T) + 2 c_t |u_t| t t^T, times dv_c/dz
                du = normal - drag_normal[k] * un_mag * rot[i, 0] * rot[j, 0] \
                    + 2.0 * drag_axial[k] * abs(ut) * rot[i, 0] * rot[j, 0]
                out[k, i, 2] += du * shear * current_direction[j]
        for i in range(3):  # dt = -R e_z dth_y + R e_y dth_z
            for m in range(3):
                out[k, i, 4] -= turn[i, m] * rot[m, 2]
                out[k, i, 5] += turn[i, m] * rot[m, 1]
    if friction_reaction < 0:
        return
    p = friction_reaction
    total = np.zeros(3)  # S = sum_b a_b t_b
    for k in range(n):
        for i in range(3):
            total[i] += axial_load[k] * rotation[k, i, 0]
    along = 0.0
    for i in range(3):
        along += total[i] * rotation[p, i, 0]
    for i in range(3):  # A = t_p S^T + (S . t_p) I
        for j in range(3):
            turn[i, j] = rotation[p, i, 0] * total[j] + (along if i == j else 0.0)
    for i in range(3):
        for m in range(3):
            out[p, i, 4] -= turn[i, m] * rotation[p, m, 2]
            out[p, i, 5] += turn[i, m] * rotation[p, m, 1]
