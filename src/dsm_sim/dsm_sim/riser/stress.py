"""Stresses along the riser at its joints: pressures, effective and true wall tension, bending
moment and curvature, the steel pipe's von Mises stress and the hose's bend radius.

Effective tension (Sparks; API RP 2RD Sec. 3.3, DNV-OS-F201 Sec. 4 C200): with the buoyancy
applied as a body force (each body's wet weight), the axial force a chain of bodies carries is
the effective tension T_e = T_w - p_i A_i + p_e A_e, so T_e is what ``RiserOutputs.tension``
holds and the true wall tension follows from the pressures. Joint index j runs from the
hang-off (0) to the tow point (n); joint j (0 < j < n) is connector j - 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dsm_sim import kernels
from dsm_sim.riser.loads import slurry_friction_per_length
from dsm_sim.riser.params import RiserParams
from dsm_sim.riser.section import PipeSection
from dsm_sim.riser.stress_kernel import stress_kernel


def external_pressure(z: np.ndarray, density: float, gravity: float) -> np.ndarray:
    """Hydrostatic sea pressure p_e = rho_w g (-z) (gauge, Pa; 0 above the surface z = 0)."""
    return density * gravity * np.maximum(-z, 0.0)


def wall_tension(effective: np.ndarray, p_i: np.ndarray, p_e: np.ndarray, area_inner: np.ndarray,
                 area_outer: np.ndarray) -> np.ndarray:
    """True wall tension T_w = T_e + p_i A_i - p_e A_e (API RP 2RD eq. 3; DNV-OS-F201
    Sec. 4 C200), N."""
    return effective + p_i * area_inner - p_e * area_outer


def von_mises_stress(wall: np.ndarray, moment: np.ndarray, p_i: np.ndarray, p_e: np.ndarray,
                     section: PipeSection) -> np.ndarray:
    """Largest von Mises stress (Pa) over the pipe's wall, API RP 2RD Sec. 4.2 (plain pipe,
    torsion and transverse shear neglected): the principal stresses are the axial
    T_w / A +- M r / I and Lame's thick-walled radial and hoop stresses
    sigma_r,h = A -+ B / r^2, A = (p_i a^2 - p_e b^2) / (b^2 - a^2),
    B = (p_i - p_e) a^2 b^2 / (b^2 - a^2). Their von Mises combination is
    sqrt((sigma_a - A)^2 + 3 (B / r^2)^2), largest at r = a or b with the bending's sign
    that moves sigma_a away from A."""
    a, b = 0.5 * section.inner_diameter, 0.5 * section.outer_diameter
    span = b * b - a * a
    lame_a = (p_i * a * a - p_e * b * b) / span
    lame_b = (p_i - p_e) * (a * a * b * b / span)
    offset = np.abs(wall / section.area - lame_a)
    bending = np.abs(moment) / section.second_moment
    inner = np.hypot(offset + a * bending, math.sqrt(3.0) / (a * a) * lame_b)
    outer = np.hypot(offset + b * bending, math.sqrt(3.0) / (b * b) * lame_b)
    return np.maximum(inner, outer)


def joint_curvature(axes: np.ndarray, centre_distance: np.ndarray) -> np.ndarray:
    """Curvature (1/m) at each connector: the angle between the axes (n, 3, unit) of the two
    bodies it joins, 2 asin(|x_k+1 - x_k| / 2), over the distance of their centres (n - 1)."""
    chord = np.linalg.norm(axes[1:] - axes[:-1], axis=1)
    return 2.0 * np.arcsin(np.minimum(0.5 * chord, 1.0)) / centre_distance


@dataclass(frozen=True)
class RiserStresses:
    """Stresses at the joints (hang-off 0 .. tow point n).

    wall_tension, bending_moment, curvature: (n + 1,) N, N m, 1/m (0 at the two ball joints);
    von_mises, utilisation: at the steel pipe's joints 0 .. n_rigid (the last one on the pump),
    Pa and von Mises / allowable; hose_bend_radius: 1 / curvature at the hose's joints, from
    the buffer to the tow point (m, inf where straight); von_mises_allowable (Pa) and
    hose_minimum_bend_radius (m) their limits.
    """

    wall_tension: np.ndarray
    bending_moment: np.ndarray
    curvature: np.ndarray
    von_mises: np.ndarray
    utilisation: np.ndarray
    hose_bend_radius: np.ndarray
    von_mises_allowable: float
    hose_minimum_bend_radius: float


class StressModel:
    """The riser's stress check: the joints' sections, pressures and limits from RiserParams.

    Internal pressure of the lifted mixture (density rho_i): above the pump (the steel pipe
    up to the outlet at the surface) the slurry column plus the eq.-(10) friction head from
    the joint to the outlet, p_i = rho_i g (-z) + (dF_i/dl / A_i) s; below it, from the
    pump's suction at the buffer (open to the sea: the sea pressure at the buffer's hose end,
    z_b) down the hose, p_i = rho_w g (-z_b) + rho_i g (z_b - z) + (dF_i/dl / A_i)(s - s_b).
    """

    def __init__(self, params: RiserParams, lengths: np.ndarray, *,
                 compiled: bool | None = None) -> None:
        """``lengths``: the bodies' lengths from the hang-off (RiserSystem.lengths);
        ``compiled``: ``stress_kernel`` or (False) the numpy reference; None: as
        ``dsm_sim.kernels`` selects."""
        rigid, flex, ocean, slurry = params.rigid, params.flexible, params.ocean, params.slurry
        n = len(lengths)
        self.pipe_joints = rigid.n_elements + 1  # joints 0 .. n_rigid lie on the steel pipe
        self.hose_start = rigid.n_elements + 2  # the buffer's hose end
        self.centre_distance = 0.5 * (lengths[:-1] + lengths[1:])
        arc = np.concatenate([[0.0], np.cumsum(lengths)])
        on_rigid = np.arange(n + 1) < self.hose_start  # the junctions carry the rigid section
        self.area_inner = np.where(on_rigid, 0.25 * math.pi * rigid.inner_diameter**2,
                                   0.25 * math.pi * flex.inner_diameter**2)
        self.area_outer = np.where(on_rigid, 0.25 * math.pi * rigid.outer_diameter**2,
                                   0.25 * math.pi * flex.outer_diameter**2)

        def friction_gradient(section_inner: float) -> float:
            return slurry_friction_per_length(
                slurry.friction_factor, slurry.density, slurry.velocity, section_inner,
            ) / (0.25 * math.pi * section_inner**2)

        discharge = np.arange(n + 1) < self.pipe_joints
        self.friction_pressure = np.where(
            discharge, friction_gradient(rigid.inner_diameter) * arc,
            friction_gradient(flex.inner_diameter) * np.maximum(arc - arc[self.hose_start], 0.0))
        self.suction = (~discharge).astype(float)
        self.slurry_weight = slurry.density * ocean.gravity
        self.sea_weight = ocean.water_density * ocean.gravity
        self.section = rigid.section
        self.allowable = rigid.design_factor * rigid.yield_strength
        self.minimum_bend_radius = flex.minimum_bend_radius
        self.water_density, self.gravity = ocean.water_density, ocean.gravity
        self.compiled = kernels.compiled() if compiled is None else compiled
        section = self.section
        self._constants = np.array([
            self.slurry_weight, self.sea_weight, 0.5 * section.inner_diameter,
            0.5 * section.outer_diameter, section.area, section.second_moment, self.allowable])

    def pressures(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Internal and external pressure (Pa, gauge) at the joints of heights ``z`` (n + 1)."""
        p_e = external_pressure(z, self.water_density, self.gravity)
        z_b = float(z[self.hose_start])
        p_i = self.friction_pressure - self.slurry_weight * z + self.suction * (
            (self.slurry_weight - self.sea_weight) * z_b)
        return np.maximum(p_i, 0.0), p_e

    def evaluate(self, z: np.ndarray, effective: np.ndarray, connector_moment: np.ndarray,
                 axes: np.ndarray, out: RiserStresses | None = None) -> RiserStresses:
        """Stresses from the joints' heights z and effective tension (n + 1), the connectors'
        local moments (n - 1, 3: twist, bending y, z; spring and damper, as the chain's loads
        give them) and the bodies' axes (n, 3). The bending moment is the connector's: EI/l
        times the relative rotation, EI kappa between equal elements. ``out``: the arrays to
        write them into (as ``empty`` gives them), returned; None: new ones."""
        if self.compiled:
            return self._compiled_evaluate(z, effective, connector_moment, axes,
                                           self.empty() if out is None else out)
        p_i, p_e = self.pressures(z)
        wall = wall_tension(effective, p_i, p_e, self.area_inner, self.area_outer)
        moment = np.zeros_like(effective)
        moment[1:-1] = np.hypot(connector_moment[:, 1], connector_moment[:, 2])
        curvature = np.zeros_like(effective)
        curvature[1:-1] = joint_curvature(axes, self.centre_distance)
        k = self.pipe_joints
        von_mises = von_mises_stress(wall[:k], moment[:k], p_i[:k], p_e[:k], self.section)
        with np.errstate(divide="ignore"):
            bend_radius = 1.0 / curvature[self.hose_start:]
        stresses = RiserStresses(wall, moment, curvature, von_mises, von_mises / self.allowable,
                                 bend_radius, self.allowable, self.minimum_bend_radius)
        if out is None:
            return stresses
        for name in _ARRAYS:
            getattr(out, name)[:] = getattr(stresses, name)
        return out

    def empty(self) -> RiserStresses:
        """Arrays for ``evaluate`` to write, with the limits."""
        n1 = self.centre_distance.shape[0] + 2
        joints, pipe = np.empty((3, n1)), np.empty((2, self.pipe_joints))
        return RiserStresses(joints[0], joints[1], joints[2], pipe[0], pipe[1],
                             np.empty(n1 - self.hose_start), self.allowable,
                             self.minimum_bend_radius)

    def _compiled_evaluate(self, z: np.ndarray, effective: np.ndarray,
                           connector_moment: np.ndarray, axes: np.ndarray,
                           out: RiserStresses) -> RiserStresses:
        stress_kernel(np.ascontiguousarray(z), effective, connector_moment,
                      np.ascontiguousarray(axes), self.centre_distance, self.area_inner,
                      self.area_outer, self.friction_pressure, self.suction, self._constants,
                      self.pipe_joints, self.hose_start,
                      *(getattr(out, name) for name in _ARRAYS))
        return out


# RiserStresses' arrays, in the order stress_kernel writes them
_ARRAYS = ('wall_tension', 'bending_moment', 'curvature', 'von_mises', 'utilisation',
           'hose_bend_radius')


@dataclass(frozen=True)
class CompressionChange:
    """The riser entered (``entered``) or left compression: an event's code and text."""

    entered: bool
    code: str
    text: str


class CompressionWatch:
    """Effective tension below zero anywhere along the riser: one change on entering
    compression (where and how much), one when it ends, that is once the riser has been out
    of compression for ``hold`` updates in a row (10: a second of the simulator's 0.1 s
    states), so a tension hovering about zero is one episode, not one per crossing."""

    ENTERED = "riser_compression"
    ENDED = "riser_compression_end"

    def __init__(self, hold: int = 10) -> None:
        if hold < 1:
            raise ValueError(f"hold must be >= 1, got {hold}")
        self.hold = hold
        self.compressed = False
        self.least = 0.0
        self.least_arc = 0.0
        self._clear = 0  # updates out of compression since the last one in it

    def update(self, arc_length: np.ndarray, effective: np.ndarray) -> CompressionChange | None:
        k = int(np.argmin(effective))
        lowest = float(effective[k])
        if lowest < 0.0:
            self._clear = 0
            if lowest < self.least:
                self.least, self.least_arc = lowest, float(arc_length[k])
            if not self.compressed:
                self.compressed = True
                return CompressionChange(True, self.ENTERED,
                                         f"effective tension {lowest:.4g} N at arc length "
                                         f"{arc_length[k]:.1f} m: the riser is in compression")
            return None
        self._clear += 1
        if self.compressed and self._clear >= self.hold:
            self.compressed = False
            text = (f"the riser is out of compression; least effective tension "
                    f"{self.least:.4g} N at arc length {self.least_arc:.1f} m")
            self.least = 0.0
            return CompressionChange(False, self.ENDED, text)
        return None
