"""config/control.yaml builds every parameter set and documents the library defaults."""

import dataclasses
import inspect
import pathlib

import pytest
import yaml

from dsm_control.kinematic import KinematicVehicleParams
from dsm_control.path import PathParams
from dsm_control.ratio import RatioControllerParams
from dsm_control.speed import SpeedControllerParams
from dsm_control.tracking import PathTracker
from dsm_control.validation import ParameterError
from dsm_control.vessel_planner import VesselPlannerParams

CONFIG = pathlib.Path(__file__).resolve().parents[3] / "config" / "control.yaml"


@pytest.fixture(scope="module")
def sections():
    with CONFIG.open() as handle:
        return {name: body["ros__parameters"] for name, body in yaml.safe_load(handle).items()}


def test_config_sections_build_the_defaults(sections):
    tracker = dict(sections["path_tracker"])
    assert tracker.pop("track_gauge") == 4.0
    preview = inspect.signature(PathTracker).parameters["preview_distance"].default
    assert tracker.pop("preview_distance") == preview
    assert PathParams.from_dict(tracker) == PathParams()
    assert SpeedControllerParams.from_dict(sections["speed_controller"]) == SpeedControllerParams()
    assert RatioControllerParams.from_dict(sections["ratio_controller"]) == RatioControllerParams()
    planner = dict(sections["vessel_planner"])
    assert planner.pop("use_buffer_feedback") is False  # node parameters, not the planner's
    assert planner.pop("pair_by_stamp") is True
    assert VesselPlannerParams.from_dict(planner) == VesselPlannerParams()


@pytest.mark.parametrize("cls", [PathParams, SpeedControllerParams, RatioControllerParams,
                                 VesselPlannerParams, KinematicVehicleParams])
def test_every_field_rejects_a_non_number_by_name(cls):
    for field in dataclasses.fields(cls):
        if field.type in ("float", "int"):
            with pytest.raises(ParameterError, match=f"'{field.name}'"):
                cls(**{field.name: "x"})
