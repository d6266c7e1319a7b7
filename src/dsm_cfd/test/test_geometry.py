"""The solids from the simulator's parameters and from a user's STL: closed, outward, with
the volumes and boxes of the parameters."""

import dataclasses
import math

import numpy as np
import pytest

from dsm_cfd.errors import CfdInputError
from dsm_cfd.geometry import SINKAGE, module_body, prism, stl_body, vehicle_body
from dsm_cfd.stl import Surface, check_closed, write_stl
from dsm_sim.riser.params import ModuleParams
from dsm_sim.vehicle_params import VehicleParams


def box_volume_of(p, sinkage=SINKAGE):
    """Hull box over the tracks plus the two track boxes (sinkage only lowers them)."""
    track_height = 2.0 * p.sprocket_radius
    return (p.length * p.width * (p.height - track_height)
            + 2.0 * p.length * p.track_width * track_height)


@pytest.mark.parametrize('changes', [{}, {'track_gauge': 3.0, 'track_width': 1.0},
                                     {'width': 6.0, 'sprocket_radius': 0.6}])
def test_vehicle_is_closed_and_matches_its_parameters(changes):
    params = dataclasses.replace(VehicleParams(), **changes)
    body = vehicle_body(params)
    check_closed(body.surface, 'vehicle')
    assert body.surface.volume() == pytest.approx(box_volume_of(params), rel=1e-12)
    low, high = body.surface.bounding_box()
    assert low == pytest.approx([-params.length / 2, -params.width / 2, -SINKAGE])
    assert high == pytest.approx([params.length / 2, params.width / 2,
                                  params.height - SINKAGE])
    assert body.length == params.length
    assert body.frontal_area == pytest.approx(params.width * params.height)
    assert body.side_area == pytest.approx(params.length * params.height)
    assert body.on_seabed


def test_vehicle_tracks_stand_apart_under_the_hull():
    params = VehicleParams()
    surface = vehicle_body(params).surface
    # on the bottom plane (z = -sinkage) only the track footprints: y in the tracks' spans
    bottom = surface.vertices[np.isclose(surface.vertices[:, 2], -SINKAGE)]
    inner = 0.5 * (params.track_gauge - params.track_width)
    assert np.all(np.abs(bottom[:, 1]) >= inner - 1e-12)
    assert {round(abs(y), 9) for y in bottom[:, 1]} == {inner, params.width / 2}


def test_sinkage_must_leave_the_tracks_above_the_seabed():
    with pytest.raises(CfdInputError, match='sinkage must be in'):
        vehicle_body(VehicleParams(), sinkage=1.0)


def test_module_is_a_closed_faceted_cylinder_along_x():
    params = ModuleParams(buoyancy=1.0, arc_position=0.0, mass_in_air=1.0, diameter=1.33,
                          length=3.0)
    for segments in (8, 48):
        body = module_body(params, segments)
        check_closed(body.surface, 'module')
        radius = params.diameter / 2
        prism_volume = 0.5 * segments * radius**2 * math.sin(2 * math.pi / segments)
        assert body.surface.volume() == pytest.approx(prism_volume * params.length)
        low, high = body.surface.bounding_box()
        assert low[0] == pytest.approx(-1.5) and high[0] == pytest.approx(1.5)
        assert high[1] == pytest.approx(radius) and high[2] <= radius
    assert body.frontal_area == pytest.approx(math.pi * 1.33**2 / 4)
    assert body.side_area == pytest.approx(1.33 * 3.0)
    assert not body.on_seabed


def test_prism_refuses_a_clockwise_section():
    square = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], dtype=float)
    with pytest.raises(CfdInputError, match='counter-clockwise'):
        prism('p', square, 1.0)


def test_stl_body_takes_reference_sizes_from_its_extent_and_silhouettes(tmp_path):
    path = tmp_path / 'block.stl'
    block = prism('block', np.array([[-1, 0], [1, 0], [1, 0.5], [-1, 0.5]], dtype=float), 4.0)
    write_stl(path, [block])
    body = stl_body(path, on_seabed=True)
    assert body.length == pytest.approx(4.0)
    assert body.frontal_area == pytest.approx(1.0, rel=0.01)  # 2 m x 0.5 m
    assert body.side_area == pytest.approx(2.0, rel=0.01)  # 4 m x 0.5 m
    named = stl_body(path, on_seabed=False, length=3.0, frontal_area=0.9, side_area=1.8)
    assert (named.length, named.frontal_area, named.side_area) == (3.0, 0.9, 1.8)
    assert dict(body.provenance)['sha256'] == dict(named.provenance)['sha256']


def test_stl_body_refuses_an_open_surface_naming_the_file(tmp_path):
    path = tmp_path / 'hull.stl'
    block = prism('hull', np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float), 1.0)
    write_stl(path, [Surface('hull', block.vertices, block.faces[:-2])])  # two side triangles
    with pytest.raises(CfdInputError) as err:
        stl_body(path, on_seabed=True)
    assert str(err.value) == f"'{path}': not closed: 6 edges belong to one face only"


def test_stl_body_below_the_seabed_is_refused(tmp_path):
    path = tmp_path / 'sunk.stl'
    write_stl(path, [prism('s', np.array([[0, -2], [1, -2], [1, -1], [0, -1]], float), 1.0)])
    with pytest.raises(CfdInputError, match='below the seabed'):
        stl_body(path, on_seabed=True)
