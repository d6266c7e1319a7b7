"""Vectorised rotation algebra on stacks of 3-vectors and 3x3 matrices (last axes)."""

from __future__ import annotations

import math

import numpy as np

_SMALL = 1e-8


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product a x b along the last axis (broadcasting)."""
    out = np.empty(a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def matvec(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    """m @ x for stacks: m (..., 3, 3), x (..., 3)."""
    return np.einsum("...ij,...j->...i", m, x)


def tmatvec(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    """m^T @ x for stacks: m (..., 3, 3), x (..., 3)."""
    return np.einsum("...ji,...j->...i", m, x)


def skew(x: np.ndarray) -> np.ndarray:
    """[x]_x, the matrix of the cross product x x (.), for a stack of vectors."""
    out = np.zeros((*x.shape[:-1], 3, 3))
    out[..., 0, 1] = -x[..., 2]
    out[..., 0, 2] = x[..., 1]
    out[..., 1, 0] = x[..., 2]
    out[..., 1, 2] = -x[..., 0]
    out[..., 2, 0] = -x[..., 1]
    out[..., 2, 1] = x[..., 0]
    return out


def exp_so3(phi: np.ndarray) -> np.ndarray:
    """Rotation matrices exp([phi]_x) of rotation vectors phi (..., 3) (Rodrigues' formula,
    with [phi]_x^2 = phi phi^T - |phi|^2 I)."""
    theta2 = np.einsum("...i,...i->...", phi, phi)
    theta = np.sqrt(theta2)
    small = theta < _SMALL
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(safe)) / (safe * safe))
    out = (b[..., None, None] * phi[..., :, None]) * phi[..., None, :]
    diag = 1.0 - b * theta2
    ax, ay, az = (a[..., None] * phi).T if phi.ndim == 1 else np.moveaxis(a[..., None] * phi, -1, 0)
    out[..., 0, 0] += diag
    out[..., 1, 1] += diag
    out[..., 2, 2] += diag
    out[..., 0, 1] -= az
    out[..., 1, 0] += az
    out[..., 0, 2] += ay
    out[..., 2, 0] -= ay
    out[..., 1, 2] -= ax
    out[..., 2, 1] += ax
    return out


def log_so3(r: np.ndarray) -> np.ndarray:
    """Rotation vectors phi with exp([phi]_x) = r, for rotations by less than pi."""
    vee = 0.5 * np.stack(
        (r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]),
        axis=-1,
    )
    s = np.sqrt(np.einsum("...i,...i->...", vee, vee))
    c = 0.5 * (r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2] - 1.0)
    theta = np.arctan2(s, c)
    small = s < _SMALL
    factor = np.where(small, 1.0 + theta * theta / 6.0, theta / np.where(small, 1.0, s))
    return vee * factor[..., None]


def quaternion_xyzw(r: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w), w >= 0, of rotation matrices r (..., 3, 3)."""
    if r.ndim == 2:
        return _quaternion_xyzw_one(r)
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    q = np.stack(
        (
            np.sqrt(np.maximum(0.0, 1.0 + m00 - m11 - m22)) * 0.5,
            np.sqrt(np.maximum(0.0, 1.0 - m00 + m11 - m22)) * 0.5,
            np.sqrt(np.maximum(0.0, 1.0 - m00 - m11 + m22)) * 0.5,
            np.sqrt(np.maximum(0.0, 1.0 + m00 + m11 + m22)) * 0.5,
        ),
        axis=-1,
    )
    q[..., 0] = np.copysign(q[..., 0], r[..., 2, 1] - r[..., 1, 2])
    q[..., 1] = np.copysign(q[..., 1], r[..., 0, 2] - r[..., 2, 0])
    q[..., 2] = np.copysign(q[..., 2], r[..., 1, 0] - r[..., 0, 1])
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _quaternion_xyzw_one(r: np.ndarray) -> np.ndarray:
    """``quaternion_xyzw`` of one matrix (3, 3), in scalar arithmetic."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = r.tolist()
    x = math.copysign(0.5 * math.sqrt(max(0.0, 1.0 + m00 - m11 - m22)), m21 - m12)
    y = math.copysign(0.5 * math.sqrt(max(0.0, 1.0 - m00 + m11 - m22)), m02 - m20)
    z = math.copysign(0.5 * math.sqrt(max(0.0, 1.0 - m00 - m11 + m22)), m10 - m01)
    w = 0.5 * math.sqrt(max(0.0, 1.0 + m00 + m11 + m22))
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    return np.array([x / norm, y / norm, z / norm, w / norm])


def frame_from_axis(axis: np.ndarray) -> np.ndarray:
    """Right-handed frames (..., 3, 3) whose first column is the unit vector ``axis``.

    The second column is the horizontal direction closest to world +x that is normal to
    the axis (world +y if the axis is along x).
    """
    t = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    ref = np.zeros_like(t)
    ref[..., 0] = 1.0
    along_x = np.abs(t[..., 0]) > 0.9
    ref[along_x] = (0.0, 1.0, 0.0)
    n1 = ref - np.einsum("...i,...i->...", ref, t)[..., None] * t
    n1 /= np.linalg.norm(n1, axis=-1, keepdims=True)
    n2 = cross(t, n1)
    return np.stack((t, n1, n2), axis=-1)


def transported_frames(axes: np.ndarray) -> np.ndarray:
    """Frames (n, 3, 3) with first columns along ``axes`` (n, 3), each obtained from the
    previous one by the smallest rotation taking its axis to the next (no twist between
    neighbours); the first is ``frame_from_axis``."""
    t = axes / np.linalg.norm(axes, axis=-1, keepdims=True)
    frames = np.empty((t.shape[0], 3, 3))
    frames[0] = frame_from_axis(t[0])
    for k in range(1, t.shape[0]):
        c = cross(t[k - 1], t[k])
        s = float(np.linalg.norm(c))
        angle = float(np.arctan2(s, float(t[k - 1] @ t[k])))
        phi = c * (angle / s) if s > _SMALL else np.zeros(3)
        frames[k] = exp_so3(phi) @ frames[k - 1]
    return frames
