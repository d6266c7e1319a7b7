"""Triangle surfaces: STL files (ASCII and binary), the closedness check snappyHexMesh needs,
and the measures a case takes from a body (bounding box, volume, projected area)."""

from __future__ import annotations

import math
import re
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import CfdInputError

# one facet of an ASCII STL: three 'vertex x y z' lines inside 'outer loop' / 'endloop'
_NUMBER = r'[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?'
_VERTEX = re.compile(rf'vertex\s+({_NUMBER})\s+({_NUMBER})\s+({_NUMBER})')
_SOLID = re.compile(r'^\s*solid[ \t]*([^\r\n]*)$(.*?)^\s*endsolid\b[^\r\n]*$',
                    re.MULTILINE | re.DOTALL)
_BINARY_HEADER = 80
_BINARY_RECORD = np.dtype([('normal', '<f4', (3,)), ('vertices', '<f4', (3, 3)),
                           ('attribute', '<u2')])
MERGE_TOLERANCE = 1e-6  # coincident vertices: closer than this fraction of the diagonal


@dataclass(frozen=True)
class Surface:
    """A triangulated surface: ``vertices`` (n, 3) in m, ``faces`` (m, 3) vertex indices,
    counter-clockwise seen from outside (outward normals by the right-hand rule)."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray

    def __post_init__(self) -> None:
        vertices = np.asarray(self.vertices, dtype=float).reshape(-1, 3)
        faces = np.asarray(self.faces, dtype=np.int64).reshape(-1, 3)
        if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise CfdInputError(f"surface '{self.name}': a face refers to a missing vertex")
        object.__setattr__(self, 'vertices', vertices)
        object.__setattr__(self, 'faces', faces)

    def triangles(self) -> np.ndarray:
        """The corner coordinates, (m, 3, 3)."""
        return self.vertices[self.faces]

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """(lowest corner, highest corner) of the axis-aligned box around the vertices."""
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    def volume(self) -> float:
        """Enclosed volume by the divergence theorem, V = 1/6 sum a . (b x c); positive for a
        closed surface with outward normals."""
        a, b, c = (self.triangles()[:, i] for i in range(3))
        return float(np.einsum('ij,ij->i', a, np.cross(b, c)).sum() / 6.0)

    def area(self) -> float:
        """Total surface area."""
        t = self.triangles()
        return float(0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]),
                                          axis=1).sum())

    def rotated_z(self, angle_deg: float) -> Surface:
        """The surface turned about the z axis by ``angle_deg`` (counter-clockwise seen from
        above)."""
        return Surface(self.name, self.vertices @ rotation_z(angle_deg).T, self.faces)

    def translated(self, offset: Sequence[float]) -> Surface:
        """The surface moved by ``offset`` (m)."""
        return Surface(self.name, self.vertices + np.asarray(offset, dtype=float), self.faces)

    def renamed(self, name: str) -> Surface:
        """The same triangles under another solid name."""
        return Surface(name, self.vertices, self.faces)

    def merged(self, tolerance: float = MERGE_TOLERANCE) -> Surface:
        """Coincident vertices (closer than ``tolerance`` times the bounding-box diagonal)
        joined into one, unused vertices dropped."""
        if not len(self.vertices):
            return self
        low, high = self.bounding_box()
        step = max(float(np.linalg.norm(high - low)), 1e-300) * tolerance
        keys = np.round((self.vertices - low) / step).astype(np.int64)
        used = np.unique(self.faces)
        _, first, inverse = np.unique(keys[used], axis=0, return_index=True,
                                      return_inverse=True)
        remap = np.zeros(len(self.vertices), dtype=np.int64)
        remap[used] = inverse.reshape(-1)
        return Surface(self.name, self.vertices[used][first], remap[self.faces])


def rotation_z(angle_deg: float) -> np.ndarray:
    """The 3 x 3 rotation matrix about z by ``angle_deg``, counter-clockwise seen from +z."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def join(name: str, surfaces: Sequence[Surface]) -> Surface:
    """Several surfaces as one triangle set named ``name``."""
    vertices, faces, offset = [], [], 0
    for surface in surfaces:
        vertices.append(surface.vertices)
        faces.append(surface.faces + offset)
        offset += len(surface.vertices)
    return Surface(name, np.concatenate(vertices), np.concatenate(faces))


def write_stl(path: Path, surfaces: Sequence[Surface]) -> None:
    """An ASCII STL with one ``solid NAME ... endsolid NAME`` block per surface."""
    path.write_text(stl_text(surfaces), encoding='ascii')


def stl_text(surfaces: Sequence[Surface]) -> str:
    """The text of ``write_stl``."""
    lines: list[str] = []
    for surface in surfaces:
        lines.append(f'solid {surface.name}')
        for tri in surface.triangles():
            normal = np.cross(tri[1] - tri[0], tri[2] - tri[0])
            length = float(np.linalg.norm(normal))
            n = normal / length if length > 0.0 else normal
            lines.append(f'  facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}')
            lines.append('    outer loop')
            lines.extend(f'      vertex {p[0]:.12e} {p[1]:.12e} {p[2]:.12e}' for p in tri)
            lines.append('    endloop')
            lines.append('  endfacet')
        lines.append(f'endsolid {surface.name}')
    return '\n'.join(lines) + '\n'


def read_stl(path: Path) -> tuple[Surface, ...]:
    """The solids of an ASCII or binary STL file, vertices merged (a binary file holds one
    solid, named after the file)."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise CfdInputError(f"'{path}': cannot read ({exc.strerror or exc})") from None
    if _is_binary(data):
        return (_read_binary(path, data),)
    return _read_ascii(path, data)


def _is_binary(data: bytes) -> bool:
    """Binary if the size matches the facet count of the header (an ASCII file starts with
    'solid', but so may a binary header)."""
    if len(data) >= _BINARY_HEADER + 4:
        (count,) = struct.unpack_from('<I', data, _BINARY_HEADER)
        if len(data) == _BINARY_HEADER + 4 + count * _BINARY_RECORD.itemsize:
            return True
    return data.lstrip()[:5].lower() != b'solid'


def _read_binary(path: Path, data: bytes) -> Surface:
    if len(data) < _BINARY_HEADER + 4:
        raise CfdInputError(f"'{path}': not an STL file (too short for a binary STL)")
    (count,) = struct.unpack_from('<I', data, _BINARY_HEADER)
    expected = _BINARY_HEADER + 4 + count * _BINARY_RECORD.itemsize
    if len(data) != expected:
        raise CfdInputError(f"'{path}': binary STL of {count} facets should be {expected} "
                            f"bytes, is {len(data)}")
    records = np.frombuffer(data, dtype=_BINARY_RECORD, count=count, offset=_BINARY_HEADER + 4)
    corners = records['vertices'].astype(float).reshape(-1, 3)
    return Surface(path.stem, corners, np.arange(len(corners)).reshape(-1, 3)).merged()


def _read_ascii(path: Path, data: bytes) -> tuple[Surface, ...]:
    try:
        text = data.decode('ascii')
    except UnicodeDecodeError:  # a binary file whose header starts with 'solid'
        return (_read_binary(path, data),)
    solids = []
    for n, match in enumerate(_SOLID.finditer(text)):
        name = match.group(1).strip() or f'{path.stem}_{n}'
        corners = np.array([[float(v) for v in m.groups()]
                            for m in _VERTEX.finditer(match.group(2))]).reshape(-1, 3)
        if len(corners) % 3:
            raise CfdInputError(f"'{path}': solid '{name}' has {len(corners)} vertices, not "
                                f'three per facet')
        solids.append(Surface(name, corners, np.arange(len(corners)).reshape(-1, 3)).merged())
    if not solids:
        raise CfdInputError(f"'{path}': no 'solid ... endsolid' block")
    return tuple(solids)


def check_closed(surface: Surface, where: str) -> None:
    """Refuse a surface that does not enclose a volume with outward normals: every edge must
    belong to exactly two faces that run it in opposite directions, no face may be
    degenerate, and the enclosed volume must be positive. ``where`` names the surface in
    the one-line message (e.g. "'hull.stl'")."""
    faces = surface.faces
    if not len(faces):
        raise CfdInputError(f'{where}: no faces')
    degenerate = int(np.sum((faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2])
                            | (faces[:, 2] == faces[:, 0])))
    if degenerate:
        raise CfdInputError(f'{where}: not closed: {degenerate} faces have a repeated vertex')
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    undirected = np.sort(directed, axis=1)
    _, index, counts = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
    index = index.reshape(-1)
    open_edges = int(np.sum(counts == 1))
    if open_edges:
        raise CfdInputError(f'{where}: not closed: {open_edges} edges belong to one face only')
    shared = int(np.sum(counts > 2))
    if shared:
        raise CfdInputError(f'{where}: not closed: {shared} edges belong to more than two '
                            f'faces')
    forward = (directed[:, 0] < directed[:, 1]).astype(np.int64)
    same_way = int(np.sum(np.bincount(index, weights=forward) != 1))
    if same_way:
        raise CfdInputError(f'{where}: not consistently oriented: {same_way} edges are run '
                            f'the same way by both their faces (flipped faces)')
    volume = surface.volume()
    if not volume > 0.0:
        raise CfdInputError(f'{where}: normals point inwards: enclosed volume {volume:.6g} '
                            f'm^3, expected > 0')


def projected_area(surface: Surface, direction: Sequence[float],
                   resolution: int = 400) -> float:
    """The area of the surface's silhouette seen along ``direction`` (m^2): the triangles
    projected on the plane normal to it and rasterised on ``resolution`` pixels across the
    larger extent (pixel centres inside any triangle count; the error is of the order of
    the outline's length times a pixel)."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(d, helper)
    u /= np.linalg.norm(u)
    v = np.cross(d, u)
    flat = np.stack([surface.vertices @ u, surface.vertices @ v], axis=1)
    low, high = flat.min(axis=0), flat.max(axis=0)
    pixel = float((high - low).max()) / resolution
    if pixel <= 0.0:
        return 0.0
    shape = np.ceil((high - low) / pixel).astype(int) + 1
    covered = np.zeros(shape, dtype=bool)
    for tri in (flat[surface.faces] - low) / pixel - 0.5:  # pixel (i, j) centre at (i, j)
        _cover(covered, tri)
    return float(covered.sum()) * pixel * pixel


def _cover(covered: np.ndarray, tri: np.ndarray) -> None:
    """Mark the pixel centres inside the triangle ``tri`` (3, 2), in pixel coordinates."""
    (x0, y0), (x1, y1), (x2, y2) = tri
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if area == 0.0:
        return
    i_low, j_low = np.maximum(np.floor(tri.min(axis=0)).astype(int), 0)
    i_high, j_high = np.minimum(np.ceil(tri.max(axis=0)).astype(int), np.array(covered.shape) - 1)
    if i_high < i_low or j_high < j_low:
        return
    x, y = np.meshgrid(np.arange(i_low, i_high + 1), np.arange(j_low, j_high + 1),
                       indexing='ij')
    w0 = ((x1 - x) * (y2 - y) - (x2 - x) * (y1 - y)) / area
    w1 = ((x2 - x) * (y0 - y) - (x0 - x) * (y2 - y)) / area
    w2 = 1.0 - w0 - w1
    inside = (w0 >= 0.0) & (w1 >= 0.0) & (w2 >= 0.0)
    covered[i_low:i_high + 1, j_low:j_high + 1] |= inside
