"""STL surfaces: ASCII and binary round trips, vertex merging, the closedness check and its
one-line messages, transforms and measures."""

import math
import struct

import numpy as np
import pytest

from dsm_cfd.errors import CfdInputError
from dsm_cfd.stl import (
    Surface,
    check_closed,
    join,
    projected_area,
    read_stl,
    rotation_z,
    write_stl,
)

# a unit cube [0, 1]^3, faces counter-clockwise seen from outside
CUBE_VERTICES = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                          [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)
CUBE_FACES = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                       [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]])


def cube(name='cube', scale=1.0):
    return Surface(name, CUBE_VERTICES * scale, CUBE_FACES)


def write_binary(path, surface):
    """A binary STL written independently of the package (80-byte header, count, records)."""
    records = [struct.pack('<3f9fH', 0.0, 0.0, 0.0, *tri.reshape(-1), 0)
               for tri in surface.triangles()]
    path.write_bytes(b'solid looks like ascii but is binary'.ljust(80, b' ')
                     + struct.pack('<I', len(records)) + b''.join(records))


def same_triangles(a, b):
    key = lambda s: sorted(tuple(np.round(t, 9).reshape(-1)) for t in s.triangles())  # noqa: E731
    return key(a) == key(b)


def test_ascii_round_trip_keeps_triangles_names_and_shares_vertices(tmp_path):
    path = tmp_path / 'two.stl'
    second = cube('second', 2.0).translated((5.0, 0.0, 0.0))
    write_stl(path, [cube(), second])
    text = path.read_text()
    assert text.startswith('solid cube\n') and 'endsolid second' in text
    solids = read_stl(path)
    assert [s.name for s in solids] == ['cube', 'second']
    assert same_triangles(solids[0], cube()) and same_triangles(solids[1], second)
    assert len(solids[0].vertices) == 8  # 36 corners merged into the cube's 8 vertices
    check_closed(solids[0], 'cube')


def test_binary_stl_is_read_even_with_a_header_starting_with_solid(tmp_path):
    path = tmp_path / 'cube.stl'
    write_binary(path, cube(scale=0.5))
    (solid,) = read_stl(path)
    assert solid.name == 'cube' and len(solid.faces) == 12 and len(solid.vertices) == 8
    assert same_triangles(solid, cube(scale=0.5))
    assert solid.volume() == pytest.approx(0.125)


def test_truncated_binary_stl_is_refused_naming_the_sizes(tmp_path):
    path = tmp_path / 'cut.stl'
    write_binary(path, cube())
    path.write_bytes(path.read_bytes()[:-10])
    with pytest.raises(CfdInputError, match=r"'.*cut.stl': binary STL of 12 facets should be"):
        read_stl(path)


def test_closed_cube_passes_and_measures():
    surface = cube(scale=2.0)
    check_closed(surface, "'cube.stl'")
    assert surface.volume() == pytest.approx(8.0)
    assert surface.area() == pytest.approx(24.0)
    low, high = surface.bounding_box()
    assert low.tolist() == [0, 0, 0] and high.tolist() == [2, 2, 2]


def test_cube_without_a_face_is_refused_in_one_line_naming_the_file():
    open_cube = Surface('cube', CUBE_VERTICES, CUBE_FACES[1:])
    with pytest.raises(CfdInputError) as err:
        check_closed(open_cube, "'hull.stl'")
    assert str(err.value) == "'hull.stl': not closed: 3 edges belong to one face only"
    assert '\n' not in str(err.value)


def test_cube_with_a_flipped_face_is_refused():
    faces = CUBE_FACES.copy()
    faces[4] = faces[4][::-1]
    with pytest.raises(CfdInputError) as err:
        check_closed(Surface('cube', CUBE_VERTICES, faces), "'cube.stl'")
    assert str(err.value) == ("'cube.stl': not consistently oriented: 3 edges are run the "
                              "same way by both their faces (flipped faces)")


def test_inside_out_cube_and_degenerate_and_non_manifold_surfaces_are_refused():
    with pytest.raises(CfdInputError, match=r"^'c': normals point inwards: enclosed volume "
                                            r"-1 m\^3, expected > 0$"):
        check_closed(Surface('c', CUBE_VERTICES, CUBE_FACES[:, ::-1]), "'c'")
    degenerate = np.vstack([CUBE_FACES, [[0, 0, 1]]])
    with pytest.raises(CfdInputError, match='1 faces have a repeated vertex'):
        check_closed(Surface('c', CUBE_VERTICES, degenerate), "'c'")
    two = join('two', [cube(), cube()])  # two cubes sharing all edges: four faces an edge
    merged = two.merged()
    with pytest.raises(CfdInputError, match='edges belong to more than two faces'):
        check_closed(merged, "'c'")


def test_merge_joins_vertices_closer_than_the_tolerance_only():
    noisy = CUBE_VERTICES[CUBE_FACES].reshape(-1, 3) + 1e-9
    soup = Surface('s', noisy, np.arange(36).reshape(-1, 3))
    assert len(soup.merged().vertices) == 8
    apart = Surface('s', np.array([[0, 0, 0], [1e-3, 0, 0], [1, 1, 1]]), [[0, 1, 2]])
    assert len(apart.merged().vertices) == 3


def test_rotation_and_translation():
    assert rotation_z(90.0) @ np.array([1.0, 0.0, 0.0]) == pytest.approx([0.0, 1.0, 0.0])
    moved = cube().translated((-0.5, -0.5, 0.0)).rotated_z(45.0)
    low, high = moved.bounding_box()
    assert high[:2] == pytest.approx([math.sqrt(0.5)] * 2)
    assert low[:2] == pytest.approx([-math.sqrt(0.5)] * 2)
    assert moved.volume() == pytest.approx(1.0)


def test_projected_area_of_a_cube_along_the_axes_and_a_diagonal():
    surface = cube().translated((-0.5, -0.5, -0.5))
    for direction in ((1, 0, 0), (0, 1, 0), (0, 0, -1)):
        assert projected_area(surface, direction) == pytest.approx(1.0, rel=0.01)
    assert projected_area(surface, (1, 1, 0)) == pytest.approx(math.sqrt(2.0), rel=0.01)
    # the silhouette, not the sum of faces: a cube seen along a body diagonal is a hexagon
    assert projected_area(surface, (1, 1, 1)) == pytest.approx(math.sqrt(3.0), rel=0.01)


def test_unreadable_and_empty_files_are_refused(tmp_path):
    with pytest.raises(CfdInputError, match='cannot read'):
        read_stl(tmp_path / 'absent.stl')
    empty = tmp_path / 'empty.stl'
    empty.write_text('solid nothing\n')
    with pytest.raises(CfdInputError, match=r"no 'solid \.\.\. endsolid' block"):
        read_stl(empty)
