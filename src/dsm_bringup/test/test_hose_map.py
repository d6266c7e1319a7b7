"""The hose force map's inputs: the riser of config/riser.yaml, as the simulator reads it."""

from pathlib import Path

from dsm_bringup.hose_map import riser_params

CONFIG = Path(__file__).resolve().parents[3] / 'config'


def test_riser_params_are_those_of_the_parameter_file() -> None:
    params = riser_params(CONFIG / 'riser.yaml')
    assert [m.arc_position for m in params.modules] == [210.0, 230.0]
    assert [m.buoyancy for m in params.modules] == [19462.0, 38926.0]
    assert params.flexible.length == 300.0
