"""Built-in meshes: plane, box, sphere, column. Small, exact, and UV-mapped for tiling."""

from __future__ import annotations

import math

import numpy as np

from tessera.scene.mesh import Mesh
from tessera.scene.mesh_ops import generate_tangents


def _mesh(name, positions, normals, uvs, indices) -> Mesh:
    positions = np.asarray(positions, np.float32)
    normals = np.asarray(normals, np.float32)
    uvs = np.asarray(uvs, np.float32)
    indices = np.asarray(indices, np.uint32).ravel()
    return Mesh(name, positions, normals, uvs, generate_tangents(positions, normals, uvs, indices), indices)


def plane(size: float = 1.0, divisions: int = 1, name: str = "plane") -> Mesh:
    """A square in XZ facing +Y, `divisions` quads per side, UV 0..1 across it."""
    n = max(1, int(divisions))
    s = np.linspace(-0.5 * size, 0.5 * size, n + 1)
    u = np.linspace(0.0, 1.0, n + 1)
    xs, zs = np.meshgrid(s, s)  # row = z
    us, vs = np.meshgrid(u, u)
    positions = np.stack([xs.ravel(), np.zeros(xs.size), zs.ravel()], axis=1)
    normals = np.tile([0.0, 1.0, 0.0], (xs.size, 1))
    uvs = np.stack([us.ravel(), 1.0 - vs.ravel()], axis=1)  # v grows towards -z
    i = np.arange(n)
    a = (i[:, None] * (n + 1) + i[None, :]).ravel()  # (row, col) -> vertex
    b, c, d = a + 1, a + n + 1, a + n + 2
    indices = np.stack([a, c, b, b, c, d], axis=1)  # counter-clockwise seen from +Y
    return _mesh(name, positions, normals, uvs, indices)


def box(size: tuple[float, float, float] = (1.0, 1.0, 1.0), name: str = "box") -> Mesh:
    """An axis-aligned box centred on the origin, one UV square per face."""
    hx, hy, hz = (0.5 * s for s in size)
    faces = [  # (normal, u axis, v axis)
        ((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
        ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
        ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
    ]
    half = np.array([hx, hy, hz])
    positions, normals, uvs, indices = [], [], [], []
    for n, u, v in faces:
        n, u, v = (np.array(x, float) for x in (n, u, v))
        base = len(positions)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            positions.append((n + su * u + sv * v) * half)
            normals.append(n)
            uvs.append(((su + 1) / 2, (sv + 1) / 2))
        indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return _mesh(name, positions, normals, uvs, indices)


def sphere(radius: float = 0.5, segments: int = 32, rings: int = 16, name: str = "sphere") -> Mesh:
    positions, normals, uvs = [], [], []
    for r in range(rings + 1):
        theta = math.pi * r / rings
        for s in range(segments + 1):
            phi = 2.0 * math.pi * s / segments
            n = (math.sin(theta) * math.sin(phi), math.cos(theta), math.sin(theta) * math.cos(phi))
            positions.append(tuple(radius * c for c in n))
            normals.append(n)
            uvs.append((s / segments, 1.0 - r / rings))
    indices = []
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b = a + segments + 1
            # At the poles one of the two has no area (its two pole corners are one point), and
            # it is kept on purpose: those corners carry different u, so a height map displaces
            # them apart and the sliver closes the gap between them (without it
            # tests/gl/test_contour.py's crack test sees the sky through the pole).
            indices += [a, b, a + 1, a + 1, b, b + 1]
    return _mesh(name, positions, normals, uvs, indices)


def column(radius: float = 0.3, height: float = 3.0, flutes: int = 12, segments: int = 48, rings: int = 8,
           flute_depth: float = 0.04, name: str = "column") -> Mesh:
    """A fluted column standing on y = 0: a cylinder whose radius dips `flutes` times around,
    closed by a flat cap at each end (a solid: nothing of its inside can show)."""
    outline = _FluteOutline(radius, flute_depth, flutes)
    positions, normals, uvs = [], [], []
    for r in range(rings + 1):
        y = height * r / rings
        for s in range(segments + 1):
            phi = 2.0 * math.pi * s / segments
            (x, z), (nx, nz) = outline.point(phi), outline.normal(phi)
            positions.append((x, y, z))
            normals.append((nx, 0.0, nz))
            uvs.append((s / segments, y / height))
    indices = []
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s  # a + 1 is one step round (towards +X from +Z), b one ring up
            b = a + segments + 1
            indices += [a, a + 1, b, a + 1, b + 1, b]  # counter-clockwise seen from outside
    circumference = 2.0 * math.pi * radius
    for y, up in ((0.0, -1.0), (height, 1.0)):
        _add_cap(positions, normals, uvs, indices, y, up, [outline.point(2.0 * math.pi * s / segments)
                                                          for s in range(segments)], circumference)
    return _mesh(name, positions, normals, uvs, indices)


class _FluteOutline:
    """The column's cross-section: radius(phi) = radius - depth * (1 - cos(flutes * phi)) / 2,
    phi = 0 on +Z and growing towards +X."""

    def __init__(self, radius: float, depth: float, flutes: int):
        self.radius, self.depth, self.flutes = radius, depth, flutes

    def point(self, phi: float) -> tuple[float, float]:
        rad = self.radius - self.depth * (0.5 - 0.5 * math.cos(self.flutes * phi))
        return rad * math.sin(phi), rad * math.cos(phi)

    def normal(self, phi: float) -> tuple[float, float]:
        """The outward unit normal (x, z): the tangent d point / d phi turned a quarter away from the axis."""
        rad = self.radius - self.depth * (0.5 - 0.5 * math.cos(self.flutes * phi))
        drad = -self.depth * 0.5 * self.flutes * math.sin(self.flutes * phi)  # d rad / d phi
        tx = drad * math.sin(phi) + rad * math.cos(phi)
        tz = drad * math.cos(phi) - rad * math.sin(phi)
        length = math.hypot(tx, tz)
        return -tz / length, tx / length


def _add_cap(positions, normals, uvs, indices, y: float, up: float, ring: list[tuple[float, float]],
             uv_span: float) -> None:
    """A flat fan closing the outline `ring` (x, z points in order of growing phi) at height y,
    facing +Y (up = 1) or -Y (up = -1). UVs are planar with one repeat per `uv_span` metres
    (the shaft's circumference, so texels keep the shaft's size); u, v and the normal are
    right-handed on both caps, so neither shows its texture mirrored."""
    centre = len(positions)
    for x, z in [(0.0, 0.0), *ring]:
        positions.append((x, y, z))
        normals.append((0.0, up, 0.0))
        uvs.append((0.5 + up * x / uv_span, 0.5 - z / uv_span))
    for s in range(len(ring)):
        here, following = centre + 1 + s, centre + 1 + (s + 1) % len(ring)
        indices += [centre, here, following] if up > 0 else [centre, following, here]


PRIMITIVES = {"plane": plane, "box": box, "sphere": sphere, "column": column}
