"""The six-spring DEM connector of eqs. (6)-(8) between neighbouring rigid elements.

Body i (``prev``) and body j (``next``) carry the attachment points a_i and b_j (body
frames). The connector's frame is body i's: d_l = R_i^T (p_j - p_i) is the relative
displacement of the attachment points and phi = log(R_i^T R_j) the relative rotation,
both resisted by diagonal springs (k_x, k_y, k_z) and (k_rx, k_ry, k_rz) of eq. (8) with
parallel dampers. The force acts at p_j on both bodies, which makes the springs
conservative (they derive from V = d_l^T K_t d_l / 2 + phi^T K_r phi / 2 to first order
in phi) and keeps the wrench pair free of a spurious couple.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dsm_sim.riser.rotation import cross, log_so3, matvec, tmatvec
from dsm_sim.validation import ParameterError


@dataclass(frozen=True)
class ConnectorTable:
    """Connectors k = 0..n-2 joining body k to body k+1.

    stiffness / damping: (n_c, 6) in the order (x, y, z, rx, ry, rz) of eq. (8);
    anchor_prev / anchor_next: (n_c, 3) attachment points in body k's / body k+1's frame.
    """

    stiffness: np.ndarray
    damping: np.ndarray
    anchor_prev: np.ndarray
    anchor_next: np.ndarray

    def __post_init__(self) -> None:
        n = self.stiffness.shape[0]
        for name, shape in (("stiffness", (n, 6)), ("damping", (n, 6)),
                            ("anchor_prev", (n, 3)), ("anchor_next", (n, 3))):
            if getattr(self, name).shape != shape:
                raise ParameterError(f"connector table '{name}' must have shape {shape}")
        if np.any(self.stiffness < 0) or np.any(self.damping < 0):
            raise ParameterError("connector table 'stiffness' and 'damping' must be >= 0")

    @property
    def count(self) -> int:
        return self.stiffness.shape[0]


@dataclass
class ConnectorWrench:
    """Forces and torques (world frame, (n_c, 3) each) on the two bodies of every connector,
    and the connector's local force / moment (body-i frame; force x > 0 is tension)."""

    force_prev: np.ndarray
    torque_prev: np.ndarray
    force_next: np.ndarray
    torque_next: np.ndarray
    local_force: np.ndarray
    local_moment: np.ndarray


def connector_wrench(
    table: ConnectorTable,
    r_i: np.ndarray, rot_i: np.ndarray, v_i: np.ndarray, w_i: np.ndarray,
    r_j: np.ndarray, rot_j: np.ndarray, v_j: np.ndarray, w_j: np.ndarray,
    *, springs: bool = True, dampers: bool = True,
) -> ConnectorWrench:
    """Eq. (8) spring and damper wrench of every connector (vectorised over connectors)."""
    pa = matvec(rot_i, table.anchor_prev)
    pb = matvec(rot_j, table.anchor_next)
    d = (r_j + pb) - (r_i + pa)
    arm_i = pa + d
    local_force = np.zeros_like(d)
    local_moment = np.zeros_like(d)
    if springs:
        k = table.stiffness
        local_force += k[:, :3] * tmatvec(rot_i, d)
        rel = np.matmul(np.swapaxes(rot_i, -1, -2), rot_j)
        local_moment += k[:, 3:] * log_so3(rel)
    if dampers:
        c = table.damping
        vrel = (v_j + cross(w_j, pb)) - (v_i + cross(w_i, arm_i))
        local_force += c[:, :3] * tmatvec(rot_i, vrel)
        local_moment += c[:, 3:] * tmatvec(rot_i, w_j - w_i)
    force = matvec(rot_i, local_force)
    moment = matvec(rot_i, local_moment)
    return ConnectorWrench(
        force_prev=force,
        torque_prev=cross(arm_i, force) + moment,
        force_next=-force,
        torque_next=-cross(pb, force) - moment,
        local_force=local_force,
        local_moment=local_moment,
    )
