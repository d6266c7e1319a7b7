"""The solids a case puts in the flow, built from the simulator's own parameters (the tracked
vehicle, a buoyancy module) or read from a user's STL, with the reference sizes of their
coefficients.

Body frame: x forward, y to port (left), z up. The vehicle's and a seabed body's origin is
on the seabed plane (z = 0) under the centre of the footprint; a module's origin is its
centre, its axis along x.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dsm_sim.riser.params import ModuleParams
from dsm_sim.vehicle_params import VehicleParams

from .errors import CfdInputError
from .stl import Surface, check_closed, join, projected_area, read_stl

SINKAGE = 0.05  # m the tracks sink into the sediment (also no zero-thickness gap for snappy)
SEGMENTS = 48  # facets around a module's cylinder


@dataclass(frozen=True)
class Body:
    """A closed solid in the body frame, ``name`` ('vehicle', 'modules[0]', an STL's file
    stem), and the reference sizes of its coefficients: ``length`` L (m), ``frontal_area``
    A_x seen along x and ``side_area`` A_y seen along y (m^2); ``on_seabed``: the seabed is
    the domain's bottom (else free stream);
    ``provenance``: (name, value) pairs describing where the geometry came from."""

    name: str
    surface: Surface
    length: float
    frontal_area: float
    side_area: float
    on_seabed: bool
    provenance: tuple[tuple[str, str], ...]

    def __post_init__(self) -> None:
        for name in ('length', 'frontal_area', 'side_area'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise CfdInputError(f'{self.name}: reference {name.replace("_", " ")} must be '
                                    f'> 0, got {value!r}')


def prism(name: str, section: np.ndarray, length: float) -> Surface:
    """A closed prism along x from -length/2 to +length/2 over the simple polygon
    ``section`` (k, 2) of (y, z) points, counter-clockwise seen from +x; outward normals."""
    section = _without_collinear(np.asarray(section, dtype=float))
    k = len(section)
    if _signed_area(section) <= 0.0:
        raise CfdInputError(f"solid '{name}': the section must be counter-clockwise seen "
                            f'from +x')
    half = 0.5 * length
    back = np.column_stack([np.full(k, -half), section])
    front = np.column_stack([np.full(k, half), section])
    vertices = np.concatenate([back, front])
    caps = _ear_clip(section)
    faces = [caps + k, caps[:, ::-1]]  # front cap normal +x, back cap normal -x
    i = np.arange(k)
    j = (i + 1) % k
    faces.append(np.column_stack([i, j, j + k]))  # side quads split in two, outward normals
    faces.append(np.column_stack([i, j + k, i + k]))
    return Surface(name, vertices, np.concatenate(faces))


def vehicle_section(params: VehicleParams, sinkage: float = SINKAGE) -> np.ndarray:
    """The vehicle's cross-section in the (y, z) plane, counter-clockwise seen from +x: two
    tracks of track_width x 2 sprocket_radius centred at y = +-track_gauge/2 under a hull of
    the full width from the tracks' top to ``height``, all lowered by ``sinkage``."""
    if not (math.isfinite(sinkage) and 0.0 <= sinkage < 2.0 * params.sprocket_radius):
        raise CfdInputError(f'sinkage must be in [0, 2 sprocket_radius = '
                            f'{2.0 * params.sprocket_radius:g}) m, got {sinkage!r}')
    track_top = 2.0 * params.sprocket_radius
    if track_top >= params.height:
        raise CfdInputError(f"vehicle: the tracks' height 2 sprocket_radius = {track_top:g} m "
                            f'leaves no hull below height {params.height:g} m')
    w, h, z_t = 0.5 * params.width, params.height, track_top
    outer = min(0.5 * (params.track_gauge + params.track_width), w)
    inner = 0.5 * (params.track_gauge - params.track_width)
    # seen from +x, y (port) points right: down the starboard side, along the track
    # bottoms, up the port side, back along the roof
    points = [(-w, h), (-w, z_t), (-outer, z_t), (-outer, 0.0), (-inner, 0.0), (-inner, z_t),
              (inner, z_t), (inner, 0.0), (outer, 0.0), (outer, z_t), (w, z_t), (w, h)]
    section = np.array(points)
    section[:, 1] -= sinkage
    keep = [not np.allclose(section[n], section[n - 1]) for n in range(len(section))]
    return section[keep]  # a track flush with the hull's side repeats a corner


def vehicle_body(params: VehicleParams, sinkage: float = SINKAGE) -> Body:
    """The tracked vehicle as one closed polyhedron (tracks and hull united, no internal
    faces: the tracks and the hull run the full length, so the union is a prism), with the
    simulator's reference sizes W H and L H (dsm_sim.hydrodynamics)."""
    surface = prism('body', vehicle_section(params, sinkage), params.length)
    names = ('length', 'width', 'height', 'track_width', 'track_gauge', 'sprocket_radius')
    described = tuple((f'vehicle.{n}', f'{getattr(params, n):g} m') for n in names)
    return Body('vehicle', surface, params.length, params.width * params.height,
                params.length * params.height, True,
                (*described, ('sinkage', f'{sinkage:g} m')))


def module_body(params: ModuleParams, segments: int = SEGMENTS, name: str = 'module') -> Body:
    """A buoyancy module: a closed cylinder of ``segments`` facets, axis along x; reference
    sizes pi D^2 / 4 (end-on) and D L (broadside)."""
    if segments < 3:
        raise CfdInputError(f'a cylinder needs at least 3 segments, got {segments}')
    angles = 2.0 * math.pi * np.arange(segments) / segments
    radius = 0.5 * params.diameter
    section = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    surface = prism('body', section, params.length)
    return Body(name, surface, params.length, 0.25 * math.pi * params.diameter**2,
                params.diameter * params.length, False,
                (('module', name), ('diameter', f'{params.diameter:g} m'),
                 ('length', f'{params.length:g} m'), ('segments', str(segments))))


def stl_body(path: Path, *, on_seabed: bool, length: float | None = None,
             frontal_area: float | None = None, side_area: float | None = None) -> Body:
    """A user's STL (body frame, metres), every solid checked closed; reference length from
    its extent along x and areas from its silhouettes along x and y unless given."""
    solids = read_stl(path)
    for solid in solids:
        where = f"'{path}'" if len(solids) == 1 else f"'{path}' solid '{solid.name}'"
        check_closed(solid, where)
    surface = join('body', solids)
    low, high = surface.bounding_box()
    if on_seabed and high[2] <= 0.0:
        raise CfdInputError(f"'{path}': the body lies below the seabed plane z = 0")
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return Body(path.stem, surface,
                float(high[0] - low[0]) if length is None else length,
                projected_area(surface, (1.0, 0.0, 0.0)) if frontal_area is None
                else frontal_area,
                projected_area(surface, (0.0, 1.0, 0.0)) if side_area is None else side_area,
                on_seabed,
                (('stl', str(path)), ('sha256', digest), ('solids', str(len(solids)))))


def _signed_area(polygon: np.ndarray) -> float:
    """Shoelace area, positive counter-clockwise."""
    y, z = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(y * np.roll(z, -1) - np.roll(y, -1) * z))


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _without_collinear(polygon: np.ndarray) -> np.ndarray:
    """The polygon without vertices on the straight line between their neighbours."""
    scale = float(np.ptp(polygon, axis=0).max())
    keep = [n for n in range(len(polygon))
            if abs(_cross(polygon[n - 1], polygon[n], polygon[(n + 1) % len(polygon)]))
            > 1e-12 * scale * scale]
    return polygon[keep]


def _ear_clip(polygon: np.ndarray) -> np.ndarray:
    """Triangles (k - 2, 3) of a simple counter-clockwise polygon, by ear clipping."""
    remaining = list(range(len(polygon)))
    triangles = []
    while len(remaining) > 3:
        for n in range(len(remaining)):
            a, b, c = remaining[n - 1], remaining[n], remaining[(n + 1) % len(remaining)]
            if _cross(polygon[a], polygon[b], polygon[c]) <= 0.0:
                continue  # reflex corner
            others = [m for m in remaining if m not in (a, b, c)]
            if any(_in_triangle(polygon[m], polygon[a], polygon[b], polygon[c])
                   for m in others):
                continue
            triangles.append((a, b, c))
            remaining.pop(n)
            break
        else:
            raise CfdInputError('polygon is not simple: no ear to clip')
    triangles.append(tuple(remaining))
    return np.array(triangles, dtype=np.int64)


def _in_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> bool:
    return _cross(a, b, p) >= 0.0 and _cross(b, c, p) >= 0.0 and _cross(c, a, p) >= 0.0
