"""Compiled pieces of the integrator's step: the block-tridiagonal product, the state
update with body-frame rotation vectors, the block Thomas algorithm, the whole theta step
and its checks of the iteration matrix, and the connectors' gaps and the tests of the
divergence check (the numpy references are ``BlockMatrix.matvec``, ``ChainState.advanced``
with ``rotation.exp_so3``, the LAPACK banded solver, ``ThetaIntegrator`` without the
compiled kernels, ``ChainModel.joint_gaps`` and ``RiserSystem.check_finite`` without
them)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dsm_sim.riser.chain_kernel import NO_JOINT
from dsm_sim.riser.connector_kernel import Vec, cross3, load_mat, load_vec, mtv, sub

_SMALL = 1e-8


@njit(cache=True, error_model="numpy")
def block_matvec_kernel(diag: np.ndarray, upper: np.ndarray, lower: np.ndarray,
                        x: np.ndarray, out: np.ndarray) -> None:
    """out = A x for the block-tridiagonal A (6 x 6 blocks) and x (n, 6)."""
    n = diag.shape[0]
    for k in range(n):
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += diag[k, i, j] * x[k, j]
            out[k, i] = acc
    for k in range(n - 1):
        for i in range(6):
            acc_up = 0.0
            acc_low = 0.0
            for j in range(6):
                acc_up += upper[k, i, j] * x[k + 1, j]
                acc_low += lower[k, i, j] * x[k, j]
            out[k, i] += acc_up
            out[k + 1, i] += acc_low


@njit(cache=True, error_model="numpy")
def joint_gaps_kernel(position: np.ndarray, rotation: np.ndarray, anchor_prev: np.ndarray,
                      anchor_next: np.ndarray, out: np.ndarray) -> None:
    """out[k] = |(r_k+1 + R_k+1 b_k) - (r_k + R_k a_k)|: how far connector k's two anchor
    points have come apart."""
    for k in range(position.shape[0] - 1):
        acc = 0.0
        for i in range(3):
            d = position[k + 1, i] - position[k, i]
            for j in range(3):
                d += (rotation[k + 1, i, j] * anchor_next[k, j]
                      - rotation[k, i, j] * anchor_prev[k, j])
            acc += d * d
        out[k] = math.sqrt(acc)


@njit(cache=True, error_model="numpy")
def state_sum_kernel(position: np.ndarray, rotation: np.ndarray, velocity: np.ndarray,
                     body_rate: np.ndarray) -> float:
    """The sum of every entry of the state, finite only if every entry is: the first test of
    ``RiserSystem.check_finite``."""
    total = 0.0
    for k in range(position.shape[0]):
        for i in range(3):
            total += position[k, i] + velocity[k, i] + body_rate[k, i]
            for j in range(3):
                total += rotation[k, i, j]
    return total


@njit(cache=True, error_model="numpy")
def worst_gap_kernel(position: np.ndarray, rotation: np.ndarray, anchor_prev: np.ndarray,
                     anchor_next: np.ndarray, limits: np.ndarray,
                     generalized: np.ndarray) -> tuple[int, float, float]:
    """The rest of ``RiserSystem.check_finite``'s tests: the connector whose gap
    (``joint_gaps_kernel``) is the largest part of its limit (the first of equal ones, a NaN
    first, as numpy's argmax), that part, and the sum of the loads ``generalized``."""
    gaps = np.empty(position.shape[0] - 1)
    joint_gaps_kernel(position, rotation, anchor_prev, anchor_next, gaps)
    worst, largest = 0, -math.inf
    for k in range(gaps.shape[0]):
        ratio = gaps[k] / limits[k]
        if ratio != ratio:
            worst, largest = k, ratio
            break
        if ratio > largest:
            worst, largest = k, ratio
    total = 0.0
    for k in range(generalized.shape[0]):
        for i in range(6):
            total += generalized[k, i]
    return worst, largest, total


@njit(cache=True, error_model="numpy")
def advance_kernel(position: np.ndarray, rotation: np.ndarray, dq: np.ndarray,
                   new_position: np.ndarray, new_rotation: np.ndarray) -> None:
    """r + dq[:, :3] and R exp([dq[:, 3:]]_x) (Rodrigues' formula, as ``exp_so3``)."""
    e = np.empty((3, 3))
    for k in range(position.shape[0]):
        for a in range(3):
            new_position[k, a] = position[k, a] + dq[k, a]
        p0, p1, p2 = dq[k, 3], dq[k, 4], dq[k, 5]
        theta2 = p0 * p0 + p1 * p1 + p2 * p2
        theta = math.sqrt(theta2)
        if theta < _SMALL:
            sa, cb = 1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0
        else:
            sa, cb = math.sin(theta) / theta, (1.0 - math.cos(theta)) / (theta * theta)
        p = (p0, p1, p2)
        for a in range(3):
            for b in range(3):
                e[a, b] = (cb * p[a]) * p[b]
        diag = 1.0 - cb * theta2
        e[0, 0] += diag
        e[1, 1] += diag
        e[2, 2] += diag
        e[0, 1] -= sa * p2
        e[1, 0] += sa * p2
        e[0, 2] += sa * p1
        e[2, 0] -= sa * p1
        e[1, 2] -= sa * p0
        e[2, 1] += sa * p0
        for a in range(3):
            for b in range(3):
                new_rotation[k, a, b] = (rotation[k, a, 0] * e[0, b] + rotation[k, a, 1] * e[1, b]
                                         + rotation[k, a, 2] * e[2, b])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _invert6(a: np.ndarray, rows: np.ndarray, out: np.ndarray) -> bool:
    """out = a^-1 for a 6 x 6 matrix (Gauss-Jordan in place, partial pivoting: the pivot
    rows go into ``rows``, an int64 scratch of 6, and their swaps are undone on the columns
    at the end); False if singular."""
    for i in range(6):
        for j in range(6):
            out[i, j] = a[i, j]
    for col in range(6):
        pivot = col
        for row in range(col + 1, 6):
            if abs(out[row, col]) > abs(out[pivot, col]):
                pivot = row
        p = out[pivot, col]
        if p == 0.0 or not math.isfinite(p):
            return False
        rows[col] = pivot
        if pivot != col:
            for j in range(6):
                out[col, j], out[pivot, j] = out[pivot, j], out[col, j]
        scale = 1.0 / p
        out[col, col] = 1.0
        for j in range(6):
            out[col, j] *= scale
        for row in range(6):
            if row != col and out[row, col] != 0.0:
                f = out[row, col]
                out[row, col] = 0.0
                for j in range(6):
                    out[row, j] -= f * out[col, j]
    for col in range(5, -1, -1):
        q = rows[col]
        if q != col:
            for i in range(6):
                out[i, col], out[i, q] = out[i, q], out[i, col]
    return True


@njit(cache=True, error_model="numpy")
def block_factor_kernel(diag: np.ndarray, upper: np.ndarray, lower: np.ndarray,
                        inverse: np.ndarray, gain: np.ndarray) -> int:
    """Block LU of the block-tridiagonal matrix (block Thomas algorithm): the inverses of
    the eliminated diagonal blocks D'_k (D'_0 = D_0, D'_{k+1} = D_{k+1} - G_k U_k) and the
    gains G_k = L_k D'_k^-1. Returns -1, or the first block that is singular. (The products
    run along rows, each sum in the order of its terms.)"""
    n = diag.shape[0]
    pivot, rows = diag[0].copy(), np.empty(6, dtype=np.int64)
    for k in range(n):
        inv = inverse[k]
        if not _invert6(pivot, rows, inv):
            return k
        if k == n - 1:
            break
        _multiply6(lower[k], inv, gain[k])
        _multiply6(gain[k], upper[k], pivot)
        for i in range(6):
            for j in range(6):
                pivot[i, j] = diag[k + 1, i, j] - pivot[i, j]
    return -1


@njit(cache=True, error_model="numpy", forceinline=True, no_cpython_wrapper=True)
def _multiply6(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """out = a b for 6 x 6 matrices, along the rows of b (each sum in the order of its
    terms, as ``a @ b`` written out)."""
    for i in range(6):
        for j in range(6):
            out[i, j] = 0.0
        for m in range(6):
            f = a[i, m]
            for j in range(6):
                out[i, j] += f * b[m, j]


@njit(cache=True, error_model="numpy")
def block_solve_kernel(inverse: np.ndarray, gain: np.ndarray, upper: np.ndarray,
                       rhs: np.ndarray, out: np.ndarray) -> None:
    """x with A x = rhs (n, 6) from ``block_factor_kernel``'s factors."""
    n = rhs.shape[0]
    y = rhs.copy()
    for k in range(n - 1):
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += gain[k, i, j] * y[k, j]
            y[k + 1, i] -= acc
    r = np.empty(6)
    for k in range(n - 1, -1, -1):
        for i in range(6):
            r[i] = y[k, i]
        if k < n - 1:
            for i in range(6):
                acc = 0.0
                for j in range(6):
                    acc += upper[k, i, j] * out[k + 1, j]
                r[i] -= acc
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += inverse[k, i, j] * r[j]
            out[k, i] = acc


@njit(cache=True, error_model="numpy")
def staleness_kernel(tension: np.ndarray, reference: np.ndarray, scale: np.ndarray,
                     axes: np.ndarray, rotation: np.ndarray,
                     alignment: np.ndarray) -> tuple[float, float]:
    """The iteration matrix's age in the loads and the bodies' turns: max_k |T_k - T'_k| / s_k
    over the connectors (T' the tensions it was built with) and min_k of the cosines
    a_k . R_k e_x of the body axes' turns since ``axes``, which go into ``alignment``; NaN
    if a term is, as numpy's max and min."""
    change = 0.0
    for k in range(tension.shape[0]):
        d = abs(tension[k] - reference[k]) / scale[k]
        if d > change or d != d:
            change = d
    aligned = math.inf
    for k in range(rotation.shape[0]):
        a = (axes[k, 0] * rotation[k, 0, 0] + axes[k, 1] * rotation[k, 1, 0]
             + axes[k, 2] * rotation[k, 2, 0])
        alignment[k] = a
        if a < aligned or a != a:
            aligned = a
    return change, aligned


@njit(cache=True, error_model="numpy")
def turned_connectors_kernel(alignment: np.ndarray, limit: float, rotation: np.ndarray,
                             axes: np.ndarray, connectors: np.ndarray) -> int:
    """The connectors at the bodies turned beyond ``limit`` (a cosine of ``alignment``, as
    ``staleness_kernel`` leaves it) into ``connectors`` (connector k joins bodies k and
    k + 1), in order, and those bodies' axes R_k e_x into ``axes``. Returns their count."""
    count = 0
    previous = False
    for k in range(alignment.shape[0]):
        turned = alignment[k] < limit
        if turned:
            for i in range(3):
                axes[k, i] = rotation[k, i, 0]
        if k > 0 and (turned or previous):
            connectors[count] = k - 1
            count += 1
        previous = turned
    return count


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def end_forcing(rotation: np.ndarray, anchor: np.ndarray, spring: np.ndarray,
                dp: Vec, dv: Vec) -> tuple[Vec, Vec]:
    """B Dg of an end joint (``ChainModel.end_forcing``): the change of its force
    f = k dp + c dv and of its body-frame torque a x (R^T f) as its ground point moves."""
    f = (spring[0] * dp[0] + spring[1] * dv[0], spring[0] * dp[1] + spring[1] * dv[1],
         spring[0] * dp[2] + spring[1] * dv[2])
    return f, cross3(load_vec(anchor), mtv(load_mat(rotation), f))


@njit(cache=True, error_model="numpy")
def theta_step_kernel(
    position: np.ndarray, rotation: np.ndarray, velocity: np.ndarray, body_rate: np.ndarray,
    generalized: np.ndarray, inverse: np.ndarray, gain: np.ndarray, upper: np.ndarray,
    stiffness_diag: np.ndarray, stiffness_upper: np.ndarray, stiffness_lower: np.ndarray,
    end_anchor: np.ndarray, end_spring: np.ndarray, start_kind: np.ndarray,
    start_motion: np.ndarray, end_kind: np.ndarray, end_motion: np.ndarray, h: float,
    theta: float, new_position: np.ndarray, new_rotation: np.ndarray,
    new_velocity: np.ndarray, new_body_rate: np.ndarray,
) -> None:
    """One step of the linearly implicit theta-method (``integrator``): with u = (v, W),
    (M - h theta D - (h theta)^2 K) Du = h F + h^2 theta K u + h theta B Dg solved by the
    block Thomas factors (``block_factor_kernel``), r, R moved by Dq = h (u + theta Du) and
    u + Du the new velocities. B Dg of end joint j (``end_forcing``; ``end_anchor``,
    ``end_spring`` as ``chain_forces_kernel`` takes them) where it has a ground point both at
    the start and at the end of the step (``start_kind``, ``end_kind`` not NO_JOINT)."""
    n = position.shape[0]
    u = np.empty((n, 6))
    for k in range(n):
        for i in range(3):
            u[k, i] = velocity[k, i]
            u[k, 3 + i] = body_rate[k, i]
    rhs = np.empty((n, 6))
    block_matvec_kernel(stiffness_diag, stiffness_upper, stiffness_lower, u, rhs)
    c = h * h * theta
    for k in range(n):
        for i in range(6):
            rhs[k, i] = h * generalized[k, i] + c * rhs[k, i]
    for j in range(2):
        if start_kind[j] == NO_JOINT or end_kind[j] == NO_JOINT:
            continue
        k = 0 if j == 0 else n - 1
        f, torque = end_forcing(rotation[k], end_anchor[j], end_spring[j],
                                sub(load_vec(end_motion[j, 0]), load_vec(start_motion[j, 0])),
                                sub(load_vec(end_motion[j, 1]), load_vec(start_motion[j, 1])))
        for i in range(3):
            rhs[k, i] += (h * theta) * f[i]
            rhs[k, 3 + i] += (h * theta) * torque[i]
    du = np.empty((n, 6))
    block_solve_kernel(inverse, gain, upper, rhs, du)
    dq = np.empty((n, 6))
    for k in range(n):
        for i in range(6):
            dq[k, i] = h * (u[k, i] + theta * du[k, i])
    advance_kernel(position, rotation, dq, new_position, new_rotation)
    for k in range(n):
        for i in range(3):
            new_velocity[k, i] = u[k, i] + du[k, i]
            new_body_rate[k, i] = u[k, 3 + i] + du[k, 3 + i]


@njit(cache=True, error_model="numpy")
def output_geometry_kernel(position: np.ndarray, rotation: np.ndarray,
                           half_lengths: np.ndarray, tension: np.ndarray, top_force: np.ndarray,
                           bottom_force: np.ndarray, rigid_count: int, buffer: int,
                           joints: np.ndarray, axes: np.ndarray,
                           joint_tension: np.ndarray) -> tuple[float, float, float]:
    """The geometry of ``RiserSystem.outputs`` in the numpy reference's arithmetic: the body
    axes R_k e_x into ``axes`` (n, 3), the joints r_k - (l_k / 2) R_k e_x and the far end
    of the last body into ``joints`` (n + 1, 3), the axial forces at the joints into
    ``joint_tension`` (n + 1: the connectors' ``tension`` between the end joints' forces
    along the end bodies' axes). Returns |top_force|, the largest vertical component of the
    first ``rigid_count`` axes (NaN if one is) and the cosine of the chord from the first
    joint to the centre of body ``buffer`` with the downward vertical."""
    n = position.shape[0]
    for k in range(n):
        for i in range(3):
            axes[k, i] = rotation[k, i, 0]
            joints[k, i] = position[k, i] - half_lengths[k, 0] * axes[k, i]
    for i in range(3):
        joints[n, i] = position[n - 1, i] + half_lengths[n - 1, 0] * axes[n - 1, i]
    for k in range(tension.shape[0]):
        joint_tension[k + 1] = tension[k]
    t0, t1, t2 = top_force[0], top_force[1], top_force[2]
    b0, b1, b2 = bottom_force[0], bottom_force[1], bottom_force[2]
    joint_tension[0] = t0 * axes[0, 0] + t1 * axes[0, 1] + t2 * axes[0, 2]
    joint_tension[n] = -(b0 * axes[n - 1, 0] + b1 * axes[n - 1, 1] + b2 * axes[n - 1, 2])
    highest = -math.inf
    for k in range(rigid_count):
        if axes[k, 2] > highest or axes[k, 2] != axes[k, 2]:
            highest = axes[k, 2]
    cx = position[buffer, 0] - joints[0, 0]
    cy = position[buffer, 1] - joints[0, 1]
    cz = position[buffer, 2] - joints[0, 2]
    return (math.sqrt(t0 * t0 + t1 * t1 + t2 * t2), highest,
            -cz / math.sqrt(cx * cx + cy * cy + cz * cz))

