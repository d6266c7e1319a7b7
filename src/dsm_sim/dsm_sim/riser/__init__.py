"""Rigid-flexible DEM riser (eqs. 6-10): pipe strings, pump, buffer, buoyancy modules."""

from dsm_sim.riser.params import (
    BufferParams,
    IntegratorParams,
    ModuleParams,
    OceanParams,
    PumpParams,
    RiserParams,
    RiserSectionParams,
    SlurryParams,
    TowJointParams,
)
from dsm_sim.riser.section import PipeSection
from dsm_sim.riser.system import RiserOutputs, RiserSamples, RiserSystem

__all__ = [
    "BufferParams",
    "IntegratorParams",
    "ModuleParams",
    "OceanParams",
    "PipeSection",
    "PumpParams",
    "RiserOutputs",
    "RiserParams",
    "RiserSamples",
    "RiserSectionParams",
    "RiserSystem",
    "SlurryParams",
    "TowJointParams",
]
