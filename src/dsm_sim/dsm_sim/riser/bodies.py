"""Rigid-body properties of pipe elements, pump, buffer and buoyancy modules (eqs. 9, 10)."""

from __future__ import annotations

import math

import numpy as np

from dsm_sim.riser.chain import BodyTable
from dsm_sim.riser.loads import slurry_friction_per_length
from dsm_sim.riser.params import (
    BufferParams,
    ModuleParams,
    OceanParams,
    PumpParams,
    RiserSectionParams,
    SlurryParams,
    module_volume,
)


def _cylinder(
    n: int, length: float, diameter: float, mass: float, wet_weight: float,
    ocean: OceanParams, drag_normal_coefficient: float, added_mass_coefficient: float,
    inner_diameter: float = 0.0, axial_load: float = 0.0,
) -> BodyTable:
    """n equal cylinder bodies of ``length``: mass and wet weight each, axial drag by skin
    friction, normal drag and normal added mass C_m rho pi d^2 / 4 l (eq. 9)."""
    rho = ocean.water_density
    r2 = (diameter**2 + inner_diameter**2) / 4.0
    added = added_mass_coefficient * rho * math.pi * diameter**2 / 4.0 * length
    ones = np.ones(n)
    return BodyTable(
        mass=mass * ones,
        inertia=np.tile([mass * r2 / 2.0, mass * (3.0 * r2 + length**2) / 12.0,
                         mass * (3.0 * r2 + length**2) / 12.0], (n, 1)),
        added_mass=np.tile([0.0, added, added], (n, 1)),
        added_inertia=np.tile([0.0, added * length**2 / 12.0, added * length**2 / 12.0], (n, 1)),
        wet_weight=wet_weight * ones,
        drag_normal=0.5 * rho * drag_normal_coefficient * diameter * length * ones,
        drag_axial=0.5 * rho * ocean.drag_tangential * math.pi * diameter * length * ones,
        axial_load=axial_load * ones,
    )


def pipe_bodies(section: RiserSectionParams, ocean: OceanParams,
                slurry: SlurryParams) -> BodyTable:
    """The DEM elements of a pipe string: Table-1 weights shared equally, eq.-(10) friction."""
    n = section.n_elements
    l_e = section.element_length
    friction = slurry_friction_per_length(slurry.friction_factor, slurry.density,
                                          slurry.velocity, section.inner_diameter) * l_e
    return _cylinder(
        n, l_e, section.outer_diameter, section.mass_in_air / n,
        section.mass_in_water * ocean.gravity / n, ocean, ocean.drag_normal,
        ocean.added_mass_coefficient, section.inner_diameter, friction,
    )


def pump_body(pump: PumpParams, ocean: OceanParams) -> BodyTable:
    """The lift pump as one cylinder body (solid-cylinder inertia)."""
    return _cylinder(1, pump.length, pump.diameter, pump.mass_in_air,
                     pump.mass_in_water * ocean.gravity, ocean, pump.drag_coefficient,
                     pump.added_mass_coefficient)


def buffer_body(buffer: BufferParams, ocean: OceanParams) -> BodyTable:
    """The buffer box (x along ``height``): drag on the projected faces, added mass C_a rho V."""
    w, b, h, m = buffer.width, buffer.breadth, buffer.height, buffer.mass_in_air
    rho = ocean.water_density
    added = buffer.added_mass_coefficient * rho * w * b * h
    return BodyTable(
        mass=np.array([m]),
        inertia=np.array([[m * (w**2 + b**2) / 12.0, m * (h**2 + b**2) / 12.0,
                           m * (h**2 + w**2) / 12.0]]),
        added_mass=np.array([[added, added, added]]),
        added_inertia=np.zeros((1, 3)),
        wet_weight=np.array([buffer.mass_in_water * ocean.gravity]),
        drag_normal=np.array([0.5 * rho * buffer.drag_coefficient * h * max(w, b)]),
        drag_axial=np.array([0.5 * rho * buffer.drag_coefficient * w * b]),
        axial_load=np.zeros(1),
    )


def add_module(table: BodyTable, index: int, module: ModuleParams, ocean: OceanParams,
               drag: tuple[float, float]) -> BodyTable:
    """``table`` with the buoyancy module clamped on body ``index`` (its mass, added mass,
    net buoyancy and drag lumped onto that body); ``drag``: its drag coefficients broadside
    (on D L) and end-on (on pi D^2 / 4)."""
    rho = ocean.water_density
    d, length, m = module.diameter, module.length, module.mass_in_air
    added = module.added_mass_coefficient * rho * module_volume(module, ocean)
    r2 = d**2 / 4.0
    fields = {
        "mass": table.mass.copy(), "inertia": table.inertia.copy(),
        "added_mass": table.added_mass.copy(), "added_inertia": table.added_inertia.copy(),
        "wet_weight": table.wet_weight.copy(), "drag_normal": table.drag_normal.copy(),
        "drag_axial": table.drag_axial.copy(), "axial_load": table.axial_load.copy(),
    }
    fields["mass"][index] += m
    fields["inertia"][index] += [m * r2 / 2.0, m * (3 * r2 + length**2) / 12.0,
                                 m * (3 * r2 + length**2) / 12.0]
    fields["added_mass"][index] += added
    fields["wet_weight"][index] -= module.buoyancy
    fields["drag_normal"][index] += 0.5 * rho * drag[0] * d * length
    fields["drag_axial"][index] += 0.5 * rho * drag[1] * math.pi * r2
    return BodyTable(**fields)
