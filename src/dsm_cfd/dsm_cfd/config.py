"""The vehicle's and the buoyancy modules' parameters from the project's ROS parameter files,
read as the simulator node ``sim`` would read them (``dsm_runtime.parameter_set``), checked
by the parameter dataclasses themselves."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from dsm_bringup.config_files import MissionError, layered_config_files
from dsm_runtime.node_support import declare_dataclass
from dsm_runtime.parameter_set import ParameterSet
from dsm_sim.riser import RiserParams
from dsm_sim.riser.params import ModuleParams
from dsm_sim.vehicle_params import VehicleParams

from .errors import CfdInputError

NODE = 'sim'  # the node whose parameters hold the vehicle and the riser


def config_files(extra: Sequence[Path]) -> list[Path]:
    """The mission's shipped parameter files with ``extra`` layered over them, as
    ``dsm run --config`` layers them (``dsm_bringup.config_files``)."""
    try:
        return layered_config_files(list(extra))
    except MissionError as exc:
        raise CfdInputError(str(exc)) from None


def vehicle_params(files: Sequence[Path]) -> VehicleParams:
    """``sim``'s ``vehicle.*`` parameters."""
    try:
        return declare_dataclass(ParameterSet(NODE, files), 'vehicle', VehicleParams)
    except ValueError as exc:
        raise CfdInputError(str(exc)) from None


def module_params(files: Sequence[Path]) -> tuple[ModuleParams, ...]:
    """``sim``'s ``riser.modules.*`` parameters (the whole riser is read and checked)."""
    try:
        return declare_dataclass(ParameterSet(NODE, files), 'riser', RiserParams).modules
    except ValueError as exc:
        raise CfdInputError(str(exc)) from None
