"""Parameters of the lifting system (Table 1 of the paper, PARAMETERS.md) with validation.

Every dataclass validates itself through ``validate(prefix)``, called by ``RiserParams``, so
an error names the full key, e.g. ``riser.flexible.element_length``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from dsm_sim.riser.section import PipeSection
from dsm_sim.validation import (
    ParameterError,
    finite,
    in_range,
    non_negative,
    positive,
    positive_int,
)
from dsm_sim.waves import WaveParams

# a module's cylinder may fall short of its displaced volume by rounding of its diameter only
_ENVELOPE_TOLERANCE = 0.99


@dataclass(frozen=True)
class RiserSectionParams:
    """A pipe string of Table 1: geometry, material, weights, DEM discretisation and damping.

    ``mass_in_air`` / ``mass_in_water`` are the string's totals (kg, Table 1). Connector
    dampers act in parallel with the eq.-(8) springs, stiffness-proportional: each damping
    constant is its spring's constant times a time (s), so the dampers keep their effect when
    the element length changes. ``axial_stiffness`` (N/m) overrides eq. (8)'s EA/l.
    The limits of the stress check (``stress.py``): a steel pipe's ``yield_strength`` (SMYS,
    Pa) and the ``design_factor`` of its von Mises allowable (API RP 2RD: C_a C_f), a hose's
    ``minimum_bend_radius`` (m).
    """

    length: float
    element_length: float
    outer_diameter: float
    inner_diameter: float
    youngs_modulus: float
    poisson_ratio: float
    mass_in_air: float
    mass_in_water: float
    axial_damping_time: float
    shear_damping_time: float
    torsion_damping_time: float
    bending_damping_time: float
    axial_stiffness: float | None = None
    yield_strength: float | None = None
    design_factor: float | None = None
    minimum_bend_radius: float | None = None

    def validate(self, prefix: str) -> None:
        for name in ("length", "element_length", "outer_diameter", "inner_diameter",
                     "youngs_modulus", "mass_in_air"):
            positive(f"{prefix}.{name}", getattr(self, name))
        finite(f"{prefix}.mass_in_water", self.mass_in_water)
        in_range(f"{prefix}.poisson_ratio", self.poisson_ratio, 0.0, 0.5)
        if self.inner_diameter >= self.outer_diameter:
            raise ParameterError(
                f"parameter '{prefix}.inner_diameter' must be < outer_diameter, "
                f"got {self.inner_diameter!r}"
            )
        for name in ("axial_damping_time", "shear_damping_time", "torsion_damping_time",
                     "bending_damping_time"):
            non_negative(f"{prefix}.{name}", getattr(self, name))
        for name in ("axial_stiffness", "yield_strength", "minimum_bend_radius"):
            if getattr(self, name) is not None:
                positive(f"{prefix}.{name}", getattr(self, name))
        if self.design_factor is not None:
            positive(f"{prefix}.design_factor", self.design_factor)
            in_range(f"{prefix}.design_factor", self.design_factor, 0.0, 1.0)
        ratio = self.length / self.element_length
        if abs(ratio - round(ratio)) > 1e-6 * ratio or round(ratio) < 1:
            raise ParameterError(
                f"parameter '{prefix}.element_length' must divide length {self.length!r} "
                f"into whole elements, got {self.element_length!r}"
            )

    @property
    def n_elements(self) -> int:
        return round(self.length / self.element_length)

    @property
    def section(self) -> PipeSection:
        return PipeSection(self.outer_diameter, self.inner_diameter, self.youngs_modulus,
                           self.poisson_ratio)

    def stiffness(self, length: float | None = None) -> list[float]:
        """Connector stiffness (k_x, k_y, k_z, k_rx, k_ry, k_rz) of eq. (8) for ``length``."""
        elem = self.element_length if length is None else length
        k = self.section.connector_stiffness(elem)
        if self.axial_stiffness is not None:
            k[0] = self.axial_stiffness * self.element_length / elem
        return [float(x) for x in k]

    def damping(self, length: float | None = None) -> list[float]:
        """Connector damping (N s/m, N m s/rad) in the order of ``stiffness``."""
        times = [self.axial_damping_time, self.shear_damping_time, self.shear_damping_time,
                 self.torsion_damping_time, self.bending_damping_time, self.bending_damping_time]
        return [t * k for t, k in zip(times, self.stiffness(length), strict=True)]


def _rigid_default() -> RiserSectionParams:
    # PARAMETERS.md: Table 1 rigid riser; steel pipe 0.219 x 12.7 mm, E 207 GPa, nu 0.29.
    # Damping times: companion damping / eq.-(8) stiffness (4e7 / 1.70e8, 1e5 / 7.05e5,
    # 2e5 / 9.10e5); shear as axial (the companion's 2.5e6 / 1.09e5 = 23 s is a dashpot).
    # Steel: API 5L PSL 2 grade X80 (L555), SMYS 555 MPa; von Mises allowable 2/3 of it
    # (API RP 2RD: C_a = 2/3, C_f = 1 for the operating case; riser.md).
    return RiserSectionParams(
        length=900.0, element_length=10.0, outer_diameter=0.219,
        inner_diameter=0.219 - 2 * 0.0127, youngs_modulus=207e9, poisson_ratio=0.29,
        mass_in_air=75.0e3, mass_in_water=46.3e3, axial_damping_time=0.235,
        shear_damping_time=0.235, torsion_damping_time=0.142, bending_damping_time=0.220,
        yield_strength=555.0e6, design_factor=2.0 / 3.0,
    )


def _flexible_default() -> RiserSectionParams:
    # PARAMETERS.md: Table 1 flexible riser; hose 0.205 / 0.150 m, E 2.32 GPa, nu 0.4.
    # Damping times: companion damping / eq.-(8) stiffness (4e3 / 1.78e7, 2.5e4 / 2.15e5,
    # 1.2e3 / 5.12e4, 2.2e4 / 7.17e4). Minimum bend radius: the outer fibre at the 7.7 %
    # bending strain API Spec 17J allows a polyethylene or polyamide layer, 0.1025 m / 0.077
    # (riser.md).
    return RiserSectionParams(
        length=300.0, element_length=2.0, outer_diameter=0.205, inner_diameter=0.150,
        youngs_modulus=2.32e9, poisson_ratio=0.4, mass_in_air=12.0e3, mass_in_water=7.2e3,
        axial_damping_time=2.25e-4, shear_damping_time=0.116, torsion_damping_time=0.0234,
        bending_damping_time=0.307, minimum_bend_radius=1.33,
    )


@dataclass(frozen=True)
class PumpParams:
    """Lift pump: a cylinder in the riser line (Table 1)."""

    length: float = 6.4
    diameter: float = 0.75
    mass_in_air: float = 7.5e3
    mass_in_water: float = 6.5e3
    drag_coefficient: float = 1.2
    added_mass_coefficient: float = 1.0

    def validate(self, prefix: str) -> None:
        for name in ("length", "diameter", "mass_in_air"):
            positive(f"{prefix}.{name}", getattr(self, name))
        finite(f"{prefix}.mass_in_water", self.mass_in_water)
        non_negative(f"{prefix}.drag_coefficient", self.drag_coefficient)
        non_negative(f"{prefix}.added_mass_coefficient", self.added_mass_coefficient)


@dataclass(frozen=True)
class BufferParams:
    """Buffer: a box, ``height`` along the riser axis (Table 1)."""

    width: float = 4.0
    breadth: float = 4.0
    height: float = 6.0
    mass_in_air: float = 25.0e3
    mass_in_water: float = 22.7e3
    drag_coefficient: float = 1.2
    added_mass_coefficient: float = 1.0

    def validate(self, prefix: str) -> None:
        for name in ("width", "breadth", "height", "mass_in_air"):
            positive(f"{prefix}.{name}", getattr(self, name))
        finite(f"{prefix}.mass_in_water", self.mass_in_water)
        non_negative(f"{prefix}.drag_coefficient", self.drag_coefficient)
        non_negative(f"{prefix}.added_mass_coefficient", self.added_mass_coefficient)


@dataclass(frozen=True)
class ModuleParams:
    """A buoyancy module clamped on the flexible riser.

    ``buoyancy`` is the net upward force in water (N); ``arc_position`` its distance along
    the flexible riser from the buffer (m); diameter / length size its drag, a cylinder that
    must hold the volume its buoyancy displaces (``module_volume``). The handbook drag
    coefficients: ``drag_coefficient`` broadside on D L, ``axial_drag_coefficient`` end-on
    on pi D^2 / 4 (``ModuleDragParams`` may take both from CFD instead).
    """

    buoyancy: float
    arc_position: float
    mass_in_air: float
    diameter: float = 2.0
    length: float = 3.0
    drag_coefficient: float = 1.2
    axial_drag_coefficient: float = 1.2
    added_mass_coefficient: float = 1.0

    def validate(self, prefix: str) -> None:
        positive(f"{prefix}.buoyancy", self.buoyancy)
        non_negative(f"{prefix}.arc_position", self.arc_position)
        for name in ("mass_in_air", "diameter", "length"):
            positive(f"{prefix}.{name}", getattr(self, name))
        non_negative(f"{prefix}.drag_coefficient", self.drag_coefficient)
        non_negative(f"{prefix}.axial_drag_coefficient", self.axial_drag_coefficient)
        non_negative(f"{prefix}.added_mass_coefficient", self.added_mass_coefficient)


MODULE_DRAG_SOURCES = ("handbook", "cfd")


@dataclass(frozen=True)
class ModuleDragParams:
    """Where the buoyancy modules' drag coefficients come from: ``handbook``, each module's
    own ``drag_coefficient`` and ``axial_drag_coefficient``; ``cfd``, the row of ``table``
    (written by ``dsm cfd module``; '' = the shipped table) with the module's diameter and
    length (``dsm_sim.riser.module_drag``)."""

    source: str = "cfd"
    table: str = ""

    def validate(self, prefix: str) -> None:
        if self.source not in MODULE_DRAG_SOURCES:
            raise ParameterError(f"parameter '{prefix}.source' must be one of "
                                 f"{', '.join(MODULE_DRAG_SOURCES)}, got {self.source!r}")
        if not isinstance(self.table, str):
            raise ParameterError(f"parameter '{prefix}.table' must be a file path or empty, "
                                 f"got {self.table!r}")


def _modules_default() -> tuple[ModuleParams, ...]:
    # PARAMETERS.md: 126 kN of buoyant force in total, 1/3 on the first and 2/3 on the second
    # module, read as rho g V of syntactic foam of 550 kg/m^3 (riser.md): net lift
    # 42 kN (1 - 550/1025) and 84 kN (1 - 550/1025). Each is a cylinder of the foam's volume
    # (4.18 and 8.35 m^3), 3 m and 4 m long.
    return (
        ModuleParams(buoyancy=19462.0, arc_position=210.0, mass_in_air=2297.0, diameter=1.33,
                     length=3.0),
        ModuleParams(buoyancy=38926.0, arc_position=230.0, mass_in_air=4595.0, diameter=1.63,
                     length=4.0),
    )


@dataclass(frozen=True)
class OceanParams:
    """Sea water, current profile v_c(z) = base + amplitude ((D + z) / D)^exponent, the waves
    (``dsm_sim.waves``) and the Morison coefficients of eq. (9) for the pipes; the seabed (at
    -water_depth) as a penalty contact of seabed_stiffness (N/m per m of riser resting on it,
    per m of penetration) and seabed_damping (N s/m per m); 0 stiffness switches the contact
    off."""

    water_density: float = 1025.0
    gravity: float = 9.81
    water_depth: float = 1000.0
    current_base: float = 0.15
    current_amplitude: float = 0.622
    current_exponent: float = 12.0
    current_direction_deg: float = 0.0
    waves: WaveParams = field(default_factory=WaveParams)
    drag_normal: float = 1.2
    drag_tangential: float = 0.008
    added_mass_coefficient: float = 1.0
    seabed_stiffness: float = 1.0e4
    seabed_damping: float = 1.0e3

    def validate(self, prefix: str) -> None:
        for name in ("water_density", "gravity", "water_depth"):
            positive(f"{prefix}.{name}", getattr(self, name))
        for name in ("current_base", "current_amplitude", "current_exponent", "drag_normal",
                     "drag_tangential", "added_mass_coefficient", "seabed_stiffness",
                     "seabed_damping"):
            non_negative(f"{prefix}.{name}", getattr(self, name))
        finite(f"{prefix}.current_direction_deg", self.current_direction_deg)
        if not isinstance(self.waves, WaveParams):
            raise ParameterError(f"parameter '{prefix}.waves' must be a wave table")
        self.waves.validate(f"{prefix}.waves")


@dataclass(frozen=True)
class TowJointParams:
    """The ball joint of the hose end at the vehicle's tow point: a spring-damper between the
    last hose body's end and the tow point, stiffness (N/m) and damping (N s/m)."""

    stiffness: float = 1.0e6
    damping: float = 8.0e3

    def validate(self, prefix: str) -> None:
        positive(f"{prefix}.stiffness", self.stiffness)
        non_negative(f"{prefix}.damping", self.damping)


FRICTION_REACTIONS = ("pump", "none")


@dataclass(frozen=True)
class SlurryParams:
    """Internal mixture flow of eq. (10): Darcy friction factor, density (kg/m^3), speed (m/s),
    and where the reaction of the wall friction goes: ``pump`` (the lift pump, which drives
    the flow, is pushed back along its axis by the friction of every pipe element, so the
    pipe feels no net friction along the riser) or ``none`` (the paper's way: the friction
    lifts the pipe unopposed)."""

    friction_factor: float = 0.02
    density: float = 1150.0
    velocity: float = 4.0
    friction_reaction: str = "pump"

    def validate(self, prefix: str) -> None:
        non_negative(f"{prefix}.friction_factor", self.friction_factor)
        positive(f"{prefix}.density", self.density)
        non_negative(f"{prefix}.velocity", self.velocity)
        if self.friction_reaction not in FRICTION_REACTIONS:
            raise ParameterError(
                f"parameter '{prefix}.friction_reaction' must be one of "
                f"{', '.join(FRICTION_REACTIONS)}, got {self.friction_reaction!r}")


@dataclass(frozen=True)
class IntegratorParams:
    """theta of the linearly implicit theta-method (0.5 trapezoidal, 1 backward Euler), the
    iteration matrix's refresh rule (at most ``jacobian_interval`` steps, at most
    ``jacobian_rotation`` rad of body rotation), and the static solver's limits."""

    theta: float = 0.6
    jacobian_interval: int = 100
    jacobian_rotation: float = 0.01
    static_tolerance: float = 0.1
    static_max_iterations: int = 400

    def validate(self, prefix: str) -> None:
        in_range(f"{prefix}.theta", self.theta, 0.5, 1.0)
        positive_int(f"{prefix}.jacobian_interval", self.jacobian_interval)
        in_range(f"{prefix}.jacobian_rotation", self.jacobian_rotation, 1e-6, 1.0)
        positive(f"{prefix}.static_tolerance", self.static_tolerance)
        positive_int(f"{prefix}.static_max_iterations", self.static_max_iterations)


@dataclass(frozen=True)
class RiserParams:
    """The lifting system of Table 1: vessel hang-off, rigid riser, pump, buffer, flexible riser
    with buoyancy modules, vehicle tow point."""

    rigid: RiserSectionParams = field(default_factory=_rigid_default)
    pump: PumpParams = field(default_factory=PumpParams)
    buffer: BufferParams = field(default_factory=BufferParams)
    flexible: RiserSectionParams = field(default_factory=_flexible_default)
    modules: tuple[ModuleParams, ...] = field(default_factory=_modules_default)
    module_drag: ModuleDragParams = field(default_factory=ModuleDragParams)
    ocean: OceanParams = field(default_factory=OceanParams)
    slurry: SlurryParams = field(default_factory=SlurryParams)
    tow_joint: TowJointParams = field(default_factory=TowJointParams)
    integrator: IntegratorParams = field(default_factory=IntegratorParams)

    def __post_init__(self) -> None:
        for name in ("rigid", "pump", "buffer", "flexible", "module_drag", "ocean", "slurry",
                     "tow_joint", "integrator"):
            getattr(self, name).validate(f"riser.{name}")
        _check_limits(self.rigid, self.flexible)
        for i, module in enumerate(self.modules):
            if not isinstance(module, ModuleParams):
                raise ParameterError(f"parameter 'riser.modules[{i}]' must be a module table")
            module.validate(f"riser.modules[{i}]")
            envelope = 0.25 * math.pi * module.diameter**2 * module.length
            displaced = module_volume(module, self.ocean)
            if envelope < _ENVELOPE_TOLERANCE * displaced:
                raise ParameterError(
                    f"parameter 'riser.modules[{i}].diameter': a cylinder of "
                    f"{module.diameter!r} m x {module.length!r} m holds {envelope:.2f} m^3, "
                    f"less than the {displaced:.2f} m^3 its buoyancy and mass displace"
                )
            if module.arc_position > self.flexible.length:
                raise ParameterError(
                    f"parameter 'riser.modules[{i}].arc_position' must be <= the flexible "
                    f"riser length {self.flexible.length!r}, got {module.arc_position!r}"
                )

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RiserParams:
        """Defaults overridden by the nested mapping ``data``; unknown keys are rejected by name."""
        base = cls()
        if not isinstance(data, dict):
            raise ParameterError(f"parameter 'riser' must be a mapping, got {data!r}")
        changes: dict[str, Any] = {}
        for key, value in data.items():
            if key == "modules":
                changes[key] = _modules_from_list(value, base.modules)
            elif key in {f.name for f in dataclasses.fields(cls)}:
                changes[key] = _merge(getattr(base, key), value, f"riser.{key}")
            else:
                raise ParameterError(f"unknown parameter 'riser.{key}'")
        return dataclasses.replace(base, **changes)


def _check_limits(rigid: RiserSectionParams, flexible: RiserSectionParams) -> None:
    """The stress check's limits: the steel pipe's yield strength and design factor, the
    hose's minimum bend radius; each only where it applies."""
    for section, key, needed in ((rigid, "rigid", ("yield_strength", "design_factor")),
                                 (flexible, "flexible", ("minimum_bend_radius",))):
        for name in ("yield_strength", "design_factor", "minimum_bend_radius"):
            value = getattr(section, name)
            if name in needed and value is None:
                raise ParameterError(f"parameter 'riser.{key}.{name}' is required")
            if name not in needed and value is not None:
                raise ParameterError(
                    f"parameter 'riser.{key}.{name}' does not apply to the {key} riser "
                    f"(its limit is {' and '.join(needed)}), got {value!r}")


def _merge(base: Any, data: Any, prefix: str) -> Any:
    if not isinstance(data, dict):
        raise ParameterError(f"parameter '{prefix}' must be a mapping, got {data!r}")
    names = {f.name for f in dataclasses.fields(base)}
    for key in data:
        if key not in names:
            raise ParameterError(f"unknown parameter '{prefix}.{key}'")
    return dataclasses.replace(base, **{
        key: _merge(getattr(base, key), value, f"{prefix}.{key}")
        if dataclasses.is_dataclass(getattr(base, key)) else value
        for key, value in data.items()})


def _modules_from_list(data: Any, base: tuple[ModuleParams, ...]) -> tuple[ModuleParams, ...]:
    """Modules from a list of mappings; entries merge into the default modules of the same
    index. (In a ROS 2 parameter file the modules are one list per field, see riser.yaml.)"""
    if not isinstance(data, list):
        raise ParameterError(f"parameter 'riser.modules' must be a list, got {data!r}")
    modules = []
    for i, item in enumerate(data):
        prefix = f"riser.modules[{i}]"
        if i < len(base):
            modules.append(_merge(base[i], item, prefix))
            continue
        if not isinstance(item, dict):
            raise ParameterError(f"parameter '{prefix}' must be a mapping, got {item!r}")
        names = {f.name for f in dataclasses.fields(ModuleParams)}
        for key in item:
            if key not in names:
                raise ParameterError(f"unknown parameter '{prefix}.{key}'")
        for key in ("buoyancy", "arc_position", "mass_in_air"):
            if key not in item:
                raise ParameterError(f"parameter '{prefix}.{key}' is required")
        modules.append(ModuleParams(**item))
    return tuple(modules)


def module_volume(module: ModuleParams, ocean: OceanParams) -> float:
    """Displaced volume (m^3) that gives the module its net ``buoyancy`` in this sea water."""
    return (module.buoyancy + module.mass_in_air * ocean.gravity) / (
        ocean.water_density * ocean.gravity
    )
