"""Compiled eq.-(8) connector wrench (of ``connector.connector_wrench``, the numpy reference)
and the connectors' Jacobian blocks (of ``ChainModel.connector_jacobians``), one connector
at a time on 3-vectors held as tuples (no allocation in the loops). The helpers, called
only from kernels, are compiled without a CPython wrapper (``no_cpython_wrapper``: the
wrappers, which box and unbox their tuples, were a sixth of the kernels' first compile)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_SMALL = 1e-8

Vec = tuple[float, float, float]
Mat = tuple[Vec, Vec, Vec]  # rows


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def load_mat(m: np.ndarray) -> Mat:
    """A 3 x 3 array as a tuple of rows."""
    return ((m[0, 0], m[0, 1], m[0, 2]), (m[1, 0], m[1, 1], m[1, 2]),
            (m[2, 0], m[2, 1], m[2, 2]))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def load_vec(x: np.ndarray) -> Vec:
    return (x[0], x[1], x[2])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def mv(m: Mat, x: Vec) -> Vec:
    """m @ x."""
    return (m[0][0] * x[0] + m[0][1] * x[1] + m[0][2] * x[2],
            m[1][0] * x[0] + m[1][1] * x[1] + m[1][2] * x[2],
            m[2][0] * x[0] + m[2][1] * x[1] + m[2][2] * x[2])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def mtv(m: Mat, x: Vec) -> Vec:
    """m^T @ x."""
    return (m[0][0] * x[0] + m[1][0] * x[1] + m[2][0] * x[2],
            m[0][1] * x[0] + m[1][1] * x[1] + m[2][1] * x[2],
            m[0][2] * x[0] + m[1][2] * x[1] + m[2][2] * x[2])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def mm(a: Mat, b: Mat) -> Mat:
    """a @ b."""
    return (mtv(b, a[0]), mtv(b, a[1]), mtv(b, a[2]))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def column(m: Mat, j: int) -> Vec:
    return (m[0][j], m[1][j], m[2][j])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def cross3(a: Vec, b: Vec) -> Vec:
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def transpose(m: Mat) -> Mat:
    return (column(m, 0), column(m, 1), column(m, 2))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def log_rel(rot_i: Mat, rot_j: Mat) -> Vec:
    """log(R_i^T R_j)."""
    return log_mat(mm(transpose(rot_i), rot_j))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def log_mat(r: Mat) -> Vec:
    """The rotation vector of a rotation by less than pi, as ``rotation.log_so3``."""
    e0 = 0.5 * (r[2][1] - r[1][2])
    e1 = 0.5 * (r[0][2] - r[2][0])
    e2 = 0.5 * (r[1][0] - r[0][1])
    s = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    c = 0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0)
    theta = math.atan2(s, c)
    factor = 1.0 + theta * theta / 6.0 if s < _SMALL else theta / s
    return (e0 * factor, e1 * factor, e2 * factor)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def wrench(k: np.ndarray, c: np.ndarray, a_prev: Vec, a_next: Vec,
           r_i: Vec, rot_i: Mat, v_i: Vec, w_i: Vec, r_j: Vec, rot_j: Mat, v_j: Vec, w_j: Vec,
           springs: bool, dampers: bool) -> tuple[Vec, Vec, Vec, Vec, Vec, Vec]:
    """One connector's wrench: force and torque on the previous body, force and torque on
    the next body (world frame), local force and moment."""
    pa = mv(rot_i, a_prev)
    pb = mv(rot_j, a_next)
    d = sub(add(r_j, pb), add(r_i, pa))
    arm = add(pa, d)
    lf = (0.0, 0.0, 0.0)
    lm = (0.0, 0.0, 0.0)
    if springs:
        dl = mtv(rot_i, d)
        phi = log_rel(rot_i, rot_j)
        lf = (k[0] * dl[0], k[1] * dl[1], k[2] * dl[2])
        lm = (k[3] * phi[0], k[4] * phi[1], k[5] * phi[2])
    if dampers:
        vrel = mtv(rot_i, sub(add(v_j, cross3(w_j, pb)), add(v_i, cross3(w_i, arm))))
        wrel = mtv(rot_i, sub(w_j, w_i))
        lf = (lf[0] + c[0] * vrel[0], lf[1] + c[1] * vrel[1], lf[2] + c[2] * vrel[2])
        lm = (lm[0] + c[3] * wrel[0], lm[1] + c[4] * wrel[1], lm[2] + c[5] * wrel[2])
    force = mv(rot_i, lf)
    moment = mv(rot_i, lm)
    neg = (-force[0], -force[1], -force[2])
    return (force, add(cross3(arm, force), moment), neg,
            sub(cross3(force, pb), moment), lf, lm)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _store_column(rows: tuple[Vec, Vec, Vec, Vec, Vec, Vec], rot_i: Mat, rot_j: Mat,
                  out: np.ndarray, j: int, scale: float) -> None:
    """Add ``scale`` times a wrench, torques in the body frames, to column j of ``out``."""
    ti = mtv(rot_i, rows[1])
    tj = mtv(rot_j, rows[3])
    for a in range(3):
        out[a, j] += scale * rows[0][a]
        out[3 + a, j] += scale * ti[a]
        out[6 + a, j] += scale * rows[2][a]
        out[9 + a, j] += scale * tj[a]


@njit(cache=True, error_model="numpy")
def connector_jacobian_kernel(
    stiffness: np.ndarray, damping: np.ndarray, anchor_prev: np.ndarray, anchor_next: np.ndarray,
    position: np.ndarray, rotation: np.ndarray, connectors: np.ndarray, fd_rotation: np.ndarray,
    fd_step: float, stiff_out: np.ndarray, damp_out: np.ndarray, in_place: bool,
) -> None:
    """Stiffness (central differences of step ``fd_step``; ``fd_rotation`` (2, 3, 3, 3): the
    body-frame perturbation rotations for the signs +, - and each axis) and damping (exact,
    unit velocities) 12 x 12 blocks of the connectors ``connectors`` (connector k joins
    bodies k and k + 1) into ``stiff_out`` / ``damp_out``: (len(connectors), 12, 12), or
    ``in_place`` the blocks of all connectors, of which those of ``connectors`` are
    replaced."""
    zero = (0.0, 0.0, 0.0)
    units = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    for m in range(connectors.shape[0]):
        n = connectors[m]
        k, c = stiffness[n], damping[n]
        ap, an = load_vec(anchor_prev[n]), load_vec(anchor_next[n])
        r_i, r_j = load_vec(position[n]), load_vec(position[n + 1])
        rot_i, rot_j = load_mat(rotation[n]), load_mat(rotation[n + 1])
        out_k, out_d = (stiff_out[n], damp_out[n]) if in_place else (stiff_out[m], damp_out[m])
        out_k[:] = 0.0
        out_d[:] = 0.0
        for j in range(12):
            side, dof = j // 6, j % 6
            for sign_index in range(2):
                sign = 1.0 if sign_index == 0 else -1.0
                ri, rj, qi, qj = r_i, r_j, rot_i, rot_j
                if dof < 3:
                    step = (sign * fd_step * units[dof][0], sign * fd_step * units[dof][1],
                            sign * fd_step * units[dof][2])
                    if side == 0:
                        ri = add(r_i, step)
                    else:
                        rj = add(r_j, step)
                elif side == 0:
                    qi = mm(rot_i, load_mat(fd_rotation[sign_index, dof - 3]))
                else:
                    qj = mm(rot_j, load_mat(fd_rotation[sign_index, dof - 3]))
                rows = wrench(k, c, ap, an, ri, qi, zero, zero, rj, qj, zero, zero, True, False)
                _store_column(rows, rot_i, rot_j, out_k, j, sign / (2.0 * fd_step))
            vi, wi, vj, wj = zero, zero, zero, zero
            if j < 3:
                vi = units[j]
            elif j < 6:
                wi = column(rot_i, j - 3)
            elif j < 9:
                vj = units[j - 6]
            else:
                wj = column(rot_j, j - 9)
            rows = wrench(k, c, ap, an, r_i, rot_i, vi, wi, r_j, rot_j, vj, wj, False, True)
            _store_column(rows, rot_i, rot_j, out_d, j, 1.0)



@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def skew_mat(v: Vec) -> Mat:
    """[v]x."""
    return ((0.0, -v[2], v[1]), (v[2], 0.0, -v[0]), (-v[1], v[0], 0.0))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def madd(a: Mat, b: Mat, scale: float) -> Mat:
    """a + scale b."""
    return (add(a[0], (scale * b[0][0], scale * b[0][1], scale * b[0][2])),
            add(a[1], (scale * b[1][0], scale * b[1][1], scale * b[1][2])),
            add(a[2], (scale * b[2][0], scale * b[2][1], scale * b[2][2])))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def scale_rows(gains: np.ndarray, first: int, m: Mat) -> Mat:
    """diag(gains[first:first + 3]) m."""
    g0, g1, g2 = gains[first], gains[first + 1], gains[first + 2]
    return ((g0 * m[0][0], g0 * m[0][1], g0 * m[0][2]), (g1 * m[1][0], g1 * m[1][1], g1 * m[1][2]),
            (g2 * m[2][0], g2 * m[2][1], g2 * m[2][2]))


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def log_jacobians(phi: Vec) -> tuple[Mat, Mat]:
    """The inverse right and left Jacobians of SO(3) at phi: log(exp(phi) exp(d)) = phi +
    J_r^-1 d, log(exp(d) exp(phi)) = phi + J_l^-1 d to first order in d, J^-1 = I +- [phi]x / 2
    + (1 / theta^2 - (1 + cos theta) / (2 theta sin theta)) [phi]x^2 (1/12 + theta^2 / 720
    for small theta = |phi|)."""
    t2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]
    if t2 < 1e-6:
        coefficient = 1.0 / 12.0 + t2 / 720.0
    else:
        t = math.sqrt(t2)
        coefficient = 1.0 / t2 - (1.0 + math.cos(t)) / (2.0 * t * math.sin(t))
    w = skew_mat(phi)
    base = madd(((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), mm(w, w), coefficient)
    return madd(base, w, 0.5), madd(base, w, -0.5)



@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _store_block(out: np.ndarray, row: int, col: int, m: Mat, scale: float) -> None:
    """out[row:row + 3, col:col + 3] = scale m."""
    for i in range(3):
        for j in range(3):
            out[row + i, col + j] = scale * m[i][j]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _tangent_columns(out: np.ndarray, col: int, gains: np.ndarray, grad: Mat, turn: Mat,
                     rot_i: Mat, qt: Mat, arm: Vec, b: Vec, f: Vec,
                     extra: tuple[Mat, Mat, Mat, Mat, Mat]) -> None:
    """Columns col..col + 2 of a connector's 12 x 12 block (``connector_tangent_kernel``)
    from dl / dx = ``grad`` and dphi / dx = ``turn``: with F = k_t dl, M = k_r dphi, the rows
    R_i (F + e_f) on i and their negative on j, [a + l]x F + M - [f]x dl + e_i on i and
    -[b]x (Q^T F + e_fj) - (Q^T M + e_mj) + e_j on j; ``extra`` = (e_f, e_i, e_fj, e_mj, e_j),
    the terms of a turn of either body's frame."""
    e_f, e_i, e_fj, e_mj, e_j = extra
    lf = scale_rows(gains, 0, grad)
    lm = scale_rows(gains, 3, turn)
    force = mm(rot_i, madd(lf, e_f, 1.0))
    _store_block(out, 0, col, force, 1.0)
    _store_block(out, 6, col, force, -1.0)
    torque_i = madd(madd(mm(skew_mat(arm), lf), lm, 1.0), mm(skew_mat(f), grad), -1.0)
    _store_block(out, 3, col, madd(torque_i, e_i, 1.0), 1.0)
    torque_j = madd(mm(skew_mat(b), madd(mm(qt, lf), e_fj, 1.0)), madd(mm(qt, lm), e_mj, 1.0),
                    1.0)
    _store_block(out, 9, col, madd(torque_j, e_j, -1.0), -1.0)


@njit(cache=True, error_model="numpy")
def connector_tangent_kernel(
    stiffness: np.ndarray, damping: np.ndarray, anchor_prev: np.ndarray, anchor_next: np.ndarray,
    position: np.ndarray, rotation: np.ndarray, connectors: np.ndarray,
    stiff_out: np.ndarray, damp_out: np.ndarray, in_place: bool,
) -> None:
    """The blocks of ``connector_jacobian_kernel``, into the outputs as it writes them (one
    per connector, or ``in_place`` at the connectors' own rows), by the derivatives in
    closed form, not by differences (the spring blocks then differ by the differences'
    truncation error). With
    Q = R_i^T R_j, the local stretch l = R_i^T d and phi = log Q, the local force
    f = k_t l and moment m = k_r phi: dl = -R_i^T dr_i + [a + l]x dth_i + R_i^T dr_j
    - [Q b]x Q dth_j and dphi = -J_l^-1 dth_i + J_r^-1 dth_j (``log_jacobians``); the force
    on i is R_i f, its body-frame torque t_i = (a + l) x f + m, on j -R_i f and
    t_j = (Q^T f) x b - Q^T m, and the torque rows hold R_i^T dT_i = dt_i - [t_i]x dth_i
    (the frame of the torque kept, as the differences keep it). The dampers' blocks take
    dl's matrices for the velocities and -I, Q for the relative angular velocity. A
    translation of both bodies changes nothing: the columns of dr_i are those of dr_j
    negated."""
    zero = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    none = (zero, zero, zero, zero, zero)
    for m in range(connectors.shape[0]):
        n = connectors[m]
        k, c = stiffness[n], damping[n]
        a, b = load_vec(anchor_prev[n]), load_vec(anchor_next[n])
        rot_i, rot_j = load_mat(rotation[n]), load_mat(rotation[n + 1])
        q = mm(transpose(rot_i), rot_j)
        qt = transpose(q)
        d = sub(add(load_vec(position[n + 1]), mv(rot_j, b)),
                add(load_vec(position[n]), mv(rot_i, a)))
        stretch = mtv(rot_i, d)
        arm = add(a, stretch)
        phi = log_mat(q)
        f = (k[0] * stretch[0], k[1] * stretch[1], k[2] * stretch[2])
        mo = (k[3] * phi[0], k[4] * phi[1], k[5] * phi[2])
        t_i = add(cross3(arm, f), mo)
        f_j, m_j = mv(qt, f), mv(qt, mo)
        t_j = sub(cross3(f_j, b), m_j)
        right, left = log_jacobians(phi)
        grad_j = transpose(rot_i)
        grad_ti = skew_mat(arm)
        grad_tj = madd(zero, mm(skew_mat(mv(q, b)), q), -1.0)
        spin_i = (madd(zero, skew_mat(f), -1.0), madd(zero, skew_mat(t_i), -1.0),
                  madd(zero, mm(qt, skew_mat(f)), -1.0), madd(zero, mm(qt, skew_mat(mo)), -1.0),
                  zero)
        spin_j = (zero, zero, skew_mat(f_j), skew_mat(m_j), madd(zero, skew_mat(t_j), -1.0))
        row = n if in_place else m
        out = stiff_out[row]
        _tangent_columns(out, 6, k, grad_j, zero, rot_i, qt, arm, b, f, none)
        _tangent_columns(out, 3, k, grad_ti, madd(zero, left, -1.0), rot_i, qt, arm, b, f,
                         spin_i)
        _tangent_columns(out, 9, k, grad_tj, right, rot_i, qt, arm, b, f, spin_j)
        out = damp_out[row]
        _tangent_columns(out, 6, c, grad_j, zero, rot_i, qt, arm, b, (0.0, 0.0, 0.0), none)
        _tangent_columns(out, 3, c, grad_ti, ((-1.0, 0.0, 0.0), (0.0, -1.0, 0.0),
                                              (0.0, 0.0, -1.0)), rot_i, qt, arm, b,
                         (0.0, 0.0, 0.0), none)
        _tangent_columns(out, 9, c, grad_tj, q, rot_i, qt, arm, b, (0.0, 0.0, 0.0), none)
        for block in (stiff_out[row], damp_out[row]):
            for i in range(12):
                for j in range(3):
                    block[i, j] = -block[i, 6 + j]
